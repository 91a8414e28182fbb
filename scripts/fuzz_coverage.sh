#!/usr/bin/env bash
# Line coverage of the input code reached by the fuzzers (docs/fuzzing.md).
#   bash scripts/fuzz_coverage.sh [ITERATIONS] [CLI_COUNT]
# Builds hhcsim and test_fuzz_case with --coverage in build-coverage/, runs the case fuzzer
# (ITERATIONS mutations, default 20000) and the command-line fuzzer (CLI_COUNT lines, default 400),
# and reports with gcovr the line coverage of runtime/src/case/ (the case parser) and of
# runtime/app/hhcsim.cpp (the command-line parsing) plus the rest of runtime/app/ for reference.
# Reports: build-coverage/fuzz-coverage.txt and build-coverage/fuzz-coverage.html.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
ITER=${1:-20000}
CLI=${2:-400}
B=$ROOT/build-coverage
command -v gcovr >/dev/null || { echo "fuzz_coverage: gcovr missing (scripts/install-deps.sh installs it)" >&2; exit 2; }
PY=/usr/bin/python3
[ -x $PY ] || PY=python3
LAUNCHER=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR=$ROOT CCACHE_DIR=${CCACHE_DIR:-$HOME/.ccache}
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$ROOT" -B "$B" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DHHC_BUILD_DERIVE=OFF -DHHC_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS_DEBUG="-O0 -g --coverage" -DCMAKE_EXE_LINKER_FLAGS="--coverage" "${LAUNCHER[@]}" >/dev/null
# (stale counters of a previous build would clash with the new objects, e.g. at gtest discovery)
[ -d "$B" ] && find "$B" -name '*.gcda' -delete
cmake --build "$B" --target hhcsim test_fuzz_case -j"${HHC_JOBS:-2}"
find "$B" -name '*.gcda' -delete
echo "fuzz_coverage: case fuzzer, $ITER mutations"
# The -O0 build tunes ~30x slower: frequency tuning + modes on every 200th accepted case only.
rc=0
HHC_FUZZ_ITERATIONS=$ITER HHC_FUZZ_TUNE_EVERY=${HHC_FUZZ_TUNE_EVERY:-200} "$B/bin/test_fuzz_case" \
  >"$B/fuzz_case.log" 2>&1 || rc=1
grep -E '^fuzz case|FAIL|PASSED|FAILED' "$B/fuzz_case.log" || true
echo "fuzz_coverage: command-line fuzzer, $CLI lines"
$PY "$ROOT/tests/scripts/fuzz_cli.py" "$B/bin/hhcsim" "$ROOT/cases" "$B/fuzz_cli" --count "$CLI" \
  >"$B/fuzz_cli.log" 2>&1 || rc=1
grep -E '^fuzz cli|FAIL' "$B/fuzz_cli.log" || true
cd "$B"
COMMON=(--root "$ROOT" --object-directory "$B" --exclude-unreachable-branches)
echo "== line coverage: case parser (runtime/src/case) and hhcsim command line (runtime/app) =="
gcovr "${COMMON[@]}" --filter "$ROOT/runtime/src/case/" --filter "$ROOT/runtime/app/" \
  --txt "$B/fuzz-coverage.txt" --html-details "$B/fuzz-coverage.html"
cat "$B/fuzz-coverage.txt"
echo "== runtime/src/case only =="
gcovr "${COMMON[@]}" --filter "$ROOT/runtime/src/case/" | tail -n 4
[ $rc -eq 0 ] || echo "fuzz_coverage: a fuzzer failed (see $B/fuzz_case.log, $B/fuzz_cli.log)" >&2
exit $rc
