#!/usr/bin/env bash
# The performance suite (docs/performance.md, Targets): one command builds the benchmarks (Release), runs every
# benchmark of bench/ in one session with JSON output, times `hhc-derive` and the whole report
# (`hhcsim run CASE --out DIR` for every case, serial, and --jobs 1 vs --jobs 2 without the figures),
# and writes docs/performance.md through
# scripts/perf_report.py. Each ratio is measured side by side inside one benchmark executable's run.
#
#   scripts/perf.sh [BUILD_DIR]          (default: build; configured here as Release if it does not exist)
#
# Environment (defaults in brackets):
#   PERF_REPS            repetitions of the response, trim and HHC benchmarks [3]
#   PERF_KERNEL_REPS     repetitions of the kernel benchmarks [1]
#   PERF_KERNEL_MIN_TIME minimum seconds per kernel benchmark (plain number: benchmark 1.7 ignores "0.2s") [0.2]
#   PERF_CASES           case files timed with `hhcsim run` [every cases/*.toml]
#   PERF_OUT             the document written [docs/performance.md]
#   PERF_RESULTS         also keep the combined raw JSON here [not kept]
#   PERF_JOBS            build jobs [2]
#   PERF_CPU             CPU the measurements are pinned to with taskset, "none" to not pin [0]
#   PERF_STUDY_JOBS      --jobs of the parallel `hhcsim run` timings, beside --jobs 1 [2]
# Exit: 0 written; 1 a benchmark program or the report script failed; 2 bad build directory.
# A study or benchmark that does not converge is recorded as such in the document (not an exit code).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-build}"
[[ "$build" = /* ]] || build="$here/$build"
reps="${PERF_REPS:-3}"
kreps="${PERF_KERNEL_REPS:-1}"
kmin="${PERF_KERNEL_MIN_TIME:-0.2}"
out="${PERF_OUT:-$here/docs/performance.md}"
jobs="${PERF_JOBS:-2}"
cpu="${PERF_CPU:-0}"
py=/usr/bin/python3
[[ -x "$py" ]] || py="$(command -v python3)"

study_jobs="${PERF_STUDY_JOBS:-2}"
for v in "$reps" "$kreps" "$jobs" "$study_jobs"; do
  [[ "$v" =~ ^[1-9][0-9]*$ ]] || { echo "perf.sh: PERF_REPS, PERF_KERNEL_REPS, PERF_JOBS and PERF_STUDY_JOBS must be positive integers, got '$v'" >&2; exit 2; }
done
[[ "$kmin" =~ ^[0-9]*\.?[0-9]+$ ]] || { echo "perf.sh: PERF_KERNEL_MIN_TIME must be a number of seconds (e.g. 0.2), got '$kmin'" >&2; exit 2; }

work="$(mktemp -d /tmp/hhc_perf.XXXXXX)"
trap 'rm -rf "$work"' EXIT
cut -d' ' -f1-3 /proc/loadavg > "$work/loadavg_start" 2>/dev/null || echo unknown > "$work/loadavg_start"
date -u +%Y-%m-%dT%H:%M:%SZ > "$work/date_start"
date +%s > "$work/epoch_start"

# 1. Build (Release) the benchmarks, hhcsim and, when the GiNaC front end is configured, hhc-derive.
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  launcher=()
  command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DHHC_BUILD_BENCH=ON "${launcher[@]}" >&2
fi
build_type="$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt" | head -1)"
if [[ "$build_type" != "Release" ]]; then
  echo "perf.sh: $build/CMakeCache.txt: CMAKE_BUILD_TYPE is '$build_type', expected Release (use another BUILD_DIR)" >&2
  exit 2
fi
if grep -q '^HHC_BUILD_BENCH:BOOL=OFF' "$build/CMakeCache.txt"; then
  echo "perf.sh: $build/CMakeCache.txt: HHC_BUILD_BENCH is OFF, expected ON (cmake -DHHC_BUILD_BENCH=ON)" >&2
  exit 2
fi
targets=(hhc_bench hhcsim)
grep -q '^HHC_BUILD_DERIVE:BOOL=OFF' "$build/CMakeCache.txt" || targets+=(hhc-derive)
echo "perf.sh: building ${targets[*]} in $build" >&2
cmake --build "$build" --target "${targets[@]}" -j "$jobs" >&2

# 2. Every benchmark, one executable after the other, pinned to one CPU (they are single-threaded).
runner=()
if [[ "$cpu" != none ]] && command -v taskset > /dev/null; then runner=(taskset -c "$cpu"); fi
echo "${runner[*]:-none}" > "$work/runner"
mkdir -p "$work/bench"
for exe in "$build"/bin/bench_*; do
  name="$(basename "$exe")"
  args=(--benchmark_out="$work/bench/$name.json" --benchmark_out_format=json)
  if [[ "$name" == bench_kernels ]]; then
    args+=(--benchmark_min_time="$kmin" --benchmark_repetitions="$kreps")
  else
    args+=(--benchmark_repetitions="$reps")
  fi
  echo "perf.sh: $name ${args[*]:2}" >&2
  if ! "${runner[@]}" "$exe" "${args[@]}" > "$work/bench/$name.log" 2>&1; then
    echo "perf.sh: $name failed:" >&2
    tail -20 "$work/bench/$name.log" >&2
    exit 1
  fi
done

# 3. Commands timed end to end (wall, user, system seconds; exit code).
mkdir -p "$work/commands"
n=0
timed() {  # timed NAME OUTDIR CMD... : one JSON file per command
  local name="$1" outdir="$2" rc t
  shift 2
  n=$((n + 1))
  echo "perf.sh: timing $name" >&2
  local TIMEFORMAT='%R %U %S'
  set +e
  { time "${runner[@]}" "$@" > "$work/commands/$n.log" 2>&1; } 2> "$work/commands/$n.time"
  rc=$?
  set -e
  t="$(tail -1 "$work/commands/$n.time")"
  "$py" - "$work/commands/$n.json" "$name" "$rc" "$t" "$outdir" "$@" <<'PY'
import json, sys
path, name, rc, t, outdir, *argv = sys.argv[1:]
wall, user, sys_s = (float(x) for x in t.split())
json.dump({"name": name, "argv": argv, "exit_code": int(rc), "wall_s": wall, "user_s": user, "sys_s": sys_s,
           "out_dir": outdir}, open(path, "w"))
PY
}
if [[ -x "$build/bin/hhc-derive" ]]; then
  timed "hhc-derive" "$work/derive" "$build/bin/hhc-derive" --out "$work/derive"
fi
if [[ -n "${PERF_CASES:-}" ]]; then read -r -a cases <<< "$PERF_CASES"; else cases=("$here"/cases/*.toml); fi
for c in "${cases[@]}"; do
  [[ -f "$c" ]] || { echo "perf.sh: PERF_CASES: no such case file '$c'" >&2; exit 2; }
  stem="$(basename "$c" .toml)"
  # The report studied the OH-6A at mu = 0.253 only (chapter XI); the others over mu 0-0.4 (README).
  extra=()
  [[ "$stem" == oh6a ]] && extra=(--mu 0 0.1 0.2 0.253 --hhc-mu 0.253 --aero unsteady)
  # --jobs 1: pinned to one CPU, the serial run (the studies on several cores are timed below).
  timed "hhcsim run $stem" "$work/run_$stem" "$build/bin/hhcsim" run "$c" --out "$work/run_$stem" "${extra[@]}" --jobs 1
done
# 3b. The studies on several cores (docs/performance.md, "Studies on several cores"): each case's
# plan as above and the soft-in-plane --quick plan, without the figures, with --jobs 1 and with
# --jobs PERF_STUDY_JOBS, one run each, not pinned (the parallel run needs the cores; the serial one
# is timed the same way). perf_report.py compares each pair's output folders (timings masked).
pinned=("${runner[@]}")
runner=()
for c in "${cases[@]}"; do
  stem="$(basename "$c" .toml)"
  extra=()
  [[ "$stem" == oh6a ]] && extra=(--mu 0 0.1 0.2 0.253 --hhc-mu 0.253 --aero unsteady)
  plans=(default)
  [[ "$stem" == soft_inplane ]] && plans+=(quick)
  for plan in "${plans[@]}"; do
    args=("${extra[@]}")
    [[ "$plan" == quick ]] && args=(--quick)
    for j in 1 "$study_jobs"; do
      timed "studies $stem $plan jobs $j" "$work/studies_${stem}_${plan}_$j" \
        "$build/bin/hhcsim" run "$c" --out "$work/studies_${stem}_${plan}_$j" "${args[@]}" --no-plots --jobs "$j"
    done
  done
done
runner=("${pinned[@]}")
cut -d' ' -f1-3 /proc/loadavg > "$work/loadavg_end" 2>/dev/null || echo unknown > "$work/loadavg_end"

# 4. The document.
results="$work/results.json"
"$py" "$here/scripts/perf_report.py" collect --work "$work" --build "$build" --source "$here" \
  --kernel-reps "$kreps" --kernel-min-time "$kmin" --reps "$reps" -o "$results"
[[ -z "${PERF_RESULTS:-}" ]] || cp "$results" "$PERF_RESULTS"
"$py" "$here/scripts/perf_report.py" render "$results" -o "$out"
echo "perf.sh: wrote $out" >&2
