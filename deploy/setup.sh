#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine: installs the missing Debian packages,
# configures, builds and then runs either the demo or the whole test suite.
#   bash deploy/setup.sh demo    # the main job
#   bash deploy/setup.sh test    # every test (what CI runs)
#   bash deploy/setup.sh three-hosts [multicast|unicast|server]   # the three-host example in namespaces
# Run as root, or as a user with sudo.
set -euo pipefail

mode=${1:-}
case "$mode" in
  demo|test|three-hosts) ;;
  *) echo "usage: $0 demo|test|three-hosts [multicast|unicast|server]" >&2; exit 2 ;;
esac

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${MAGTENSOR_BUILD_DIR:-$here/build}

packages=(
  build-essential cmake pkg-config python3
  libeigen3-dev coinor-libipopt-dev libtinyxml2-dev
  libceres-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  cyclonedds-dev cyclonedds-tools
  iproute2 procps
  libxml2-utils nlohmann-json3-dev python3-matplotlib
  openssl tcpdump util-linux
  clang-14 libclang-rt-14-dev
)

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$jobs"

if [ "$mode" = test ]; then
  exec ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 600
elif [ "$mode" = three-hosts ]; then
  # Three network namespaces on a bridge as the sensor, mission and payload computers, each
  # running its deploy/hosts/three-host*/ manifest under magtensor-launch (needs root).
  as_root python3 "$here/tests/deployment/netns_harness.py" demo --bin "$build/bin" --source "$here" \
    --work "$build/three-hosts" --discovery "${2:-multicast}"
else
  exec "$here/deploy/demo.sh" "$build"
fi
