#!/usr/bin/env bash
# The main job: the four processes on this host, over DDS, on the reference scenario
# (deploy/demo.py says what it does and prints), then the offline evaluation for comparison.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
python3 "$here/deploy/demo.py" --build "$build"
echo
echo "== offline, same scenario, no DDS (build/bin/magtensor-eval) =="
exec "$build/bin/magtensor-eval" --scenario "$here/deploy/scenarios/paper.xml" --no-localisation
