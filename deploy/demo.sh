#!/usr/bin/env bash
# The main job. Until the DDS suite lands: the offline evaluation of the reference scenario.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}
exec "$build/bin/magtensor-eval" --scenario "$here/deploy/scenarios/paper.xml"
