#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer run of the whole default test suite (ctest -LE long).
# Builds into build-asan (override with HHC_ASAN_BUILD_DIR) with -DHHC_SANITIZE=ON, -O1 -g1 and the
# assertions kept (no -DNDEBUG, so Eigen's index checks run too), warnings as errors, no benchmarks.
# Any sanitizer report fails: halt_on_error=1, leaks detected, and every report is also written to
# $BUILD/sanitizer-logs/ -- the script fails when that folder holds a report even if the test that
# produced it passed (a CLI test expecting a non-zero exit code would otherwise hide one).
# Suppressions (third-party code only) and the measured times: docs/robustness.md, section Sanitizers.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
bash scripts/install-deps.sh
BUILD=${HHC_ASAN_BUILD_DIR:-build-asan}
JOBS=${HHC_JOBS:-$(nproc)}
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DHHC_SANITIZE=ON -DHHC_WERROR=ON -DHHC_BUILD_BENCH=OFF "${launcher[@]}"

LOGS="$ROOT/$BUILD/sanitizer-logs"
[ "${BUILD#/}" != "$BUILD" ] && LOGS="$BUILD/sanitizer-logs"
rm -rf "$LOGS"
mkdir -p "$LOGS"
SUPP="$ROOT/scripts/sanitizer"
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:log_path=$LOGS/asan:log_exe_name=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1:log_path=$LOGS/ubsan:log_exe_name=1"
export LSAN_OPTIONS="suppressions=$SUPP/lsan.supp:print_suppressions=0"

# The build runs the gtest executables too (test discovery), so it is under the same options.
cmake --build "$BUILD" -j "$JOBS"
status=0
# The golden outputs (docs/golden.md) are the Release build's bytes; this -O1 build without NDEBUG is
# another build whose last bits need not match them, so the golden tests run in the Release stage only.
# Kept within CI's budget (docs/robustness.md, section Sanitizers, "CI budget"): the case fuzzer runs
# 2,000 of its 20,000 default mutations here (the same generator and oracle; the Release stage runs
# all 20,000), and the two finite-difference checks of the exact HHC sensitivities, which repeat the
# code of HhcSensitivity.ParameterJacobians* (run here) on more harmonics, are left to the Release stage,
# and so are the two harmonic-balance vs quasilinearization sweeps over the cases (52 s in Release; the
# same Newton code runs here in HarmonicBalance.ConvergesQuadratically and ...FailsCleanly), and the
# IBC finite-difference check and the four-trim continuation test (160 s and 179 s here; their code
# runs here in hhcIbc.HhcEqualsIbcOnTheNonlinearModel and trim_ordered_report_mu04).
export HHC_FUZZ_ITERATIONS=${HHC_FUZZ_ITERATIONS:-2000}
ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS" -LE 'long|golden' \
  -E '^HhcSensitivity\.ExactTransferMatchesCentralDifferences|^HarmonicBalance\.ConvergesTo|^HarmonicBalance\.ConvergesForQuasisteady|^hhcIbc\.ExactTransferOfIbcMatchesCentralDifferences$|^trim_continuation$' || status=$?

reports=$(find "$LOGS" -type f | sort)
if [ -n "$reports" ]; then
  echo "sanitize: sanitizer reports were written:" >&2
  for f in $reports; do
    echo "==== $f" >&2
    cat "$f" >&2
  done
  exit 1
fi
if [ "$status" -ne 0 ]; then
  echo "sanitize: ctest failed (exit $status)" >&2
  exit "$status"
fi
echo "sanitize: all default tests passed under ASan+UBSan, no sanitizer report"
