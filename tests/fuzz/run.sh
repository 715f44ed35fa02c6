#!/usr/bin/env bash
# Builds the libFuzzer targets in a clang sub-build and runs each: first every kept crash
# (regressions/<target>/*, must pass), then fuzzing for SECONDS from the seed corpus.
#   tests/fuzz/run.sh BUILD_DIR [SECONDS]      (ctest: fuzz.short_run, 10 s each)
# Longer run (by hand): tests/fuzz/run.sh /tmp/magtensor-fuzz 1800
# A crash leaves BUILD_DIR/crash-<target>-*: copy it into regressions/<target>/ with the fix.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:?usage: run.sh BUILD_DIR [SECONDS]}
secs=${2:-10}
cxx=${MAGTENSOR_FUZZ_CXX:-clang++-14}
command -v "$cxx" >/dev/null || { echo "run.sh: $cxx not found (deploy/setup.sh installs clang-14)"; exit 1; }
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$src" -B "$out" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMAGTENSOR_FUZZ=ON \
  "${launcher[@]}" >"$out.configure.log" 2>&1 || { cat "$out.configure.log"; exit 1; }
cmake --build "$out" -j2 --target fuzz >"$out.build.log" 2>&1 || { tail -50 "$out.build.log"; exit 1; }
# libfastrtps 2.9.1 is not instrumented; its own reports are suppressed by name (sanitizers.supp).
supp="$src/tests/fuzz/sanitizers.supp"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:suppressions=$supp"
export LSAN_OPTIONS="suppressions=$src/tests/fuzz/lsan.supp"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
status=0
for t in fuzz_scenario_xml fuzz_sample_line fuzz_calibration_check fuzz_config fuzz_calibration_msg; do
  bin="$out/bin/$t"
  reg="$src/tests/fuzz/regressions/$t"
  if [ -d "$reg" ] && [ -n "$(ls -A "$reg")" ]; then
    "$bin" "$reg"/* >"$out/$t.regressions.log" 2>&1 || { echo "$t: a kept crash fails again"; tail -30 "$out/$t.regressions.log"; status=1; }
  fi
  corpus="$out/corpus/$t"
  mkdir -p "$corpus"
  if "$bin" -max_total_time="$secs" -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$out/crash-$t-" "$corpus" "$src/tests/fuzz/corpus/$t" >"$out/$t.log" 2>&1; then
    echo "$t: $(grep -Eo '#[0-9]+ +DONE.*' "$out/$t.log" | tail -1 || tail -1 "$out/$t.log")"
  else
    echo "$t: FAILED (see $out/$t.log)"; tail -40 "$out/$t.log"; status=1
  fi
done
exit $status
