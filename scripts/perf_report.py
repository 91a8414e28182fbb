#!/usr/bin/python3
"""Performance report of hhc (scripts/perf.sh; the targets of docs/performance.md).

    perf_report.py collect --work DIR --build BUILD --source SRC --reps N --kernel-reps N
                           --kernel-min-time S -o results.json
        Gather what scripts/perf.sh measured in DIR (bench/*.json: Google Benchmark output,
        commands/*.json: timed commands, loadavg_start/_end, date_start, runner) with the machine
        (/proc/cpuinfo), the compiler and build type (BUILD/CMakeCache.txt) and the source commit
        into one JSON file.
    perf_report.py render results.json -o docs/performance.md
        Write the Markdown document: machine, every benchmark's time, the ratios measured side by
        side, each target met / not met. The prose of the document lives here.

Exit codes: 0 written; 2 bad input (the message names the file, the key and what was expected).
Targets are judged on CPU time (the benchmarks are single-threaded and the machine is shared, so the
wall time includes waiting for a core); wall times are shown beside them.
"""
import argparse
import glob
import json
import os
import re
import statistics
import subprocess
import sys
import time

SCHEMA = "hhc-perf/1"


class InputError(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# collect

def read_text(path, default=None):
    try:
        with open(path) as f:
            return f.read().strip()
    except OSError:
        if default is None:
            raise InputError(f"{path}: cannot read (expected the file written by scripts/perf.sh)")
        return default


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}")
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: not valid JSON ({e}); expected the output of scripts/perf.sh")


def cmake_cache(build, key):
    text = read_text(os.path.join(build, "CMakeCache.txt"))
    m = re.search(rf"^{re.escape(key)}:[A-Z]+=(.*)$", text, re.M)
    return m.group(1).strip() if m else ""


def cpu_info():
    model, processors = "unknown", 0
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("processor"):
                    processors += 1
                elif line.startswith("model name") and model == "unknown":
                    model = line.split(":", 1)[1].strip()
    except OSError:
        pass
    return model, processors or (os.cpu_count() or 0)


def run(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return ""


def collect(a):
    work = a.work
    model, cores = cpu_info()
    cxx = cmake_cache(a.build, "CMAKE_CXX_COMPILER")
    build_type = cmake_cache(a.build, "CMAKE_BUILD_TYPE")
    flags = cmake_cache(a.build, f"CMAKE_CXX_FLAGS_{build_type.upper()}") if build_type else ""
    status = run(["git", "-C", a.source, "status", "--porcelain", "--untracked-files=no"])
    context = {
        "date_utc": read_text(os.path.join(work, "date_start"), "unknown"),
        "cpu_model": model,
        "cores": cores,
        "loadavg_start": read_text(os.path.join(work, "loadavg_start"), "unknown"),
        "loadavg_end": read_text(os.path.join(work, "loadavg_end"), "unknown"),
        "compiler": cxx,
        "compiler_version": run([cxx or "c++", "--version"]).splitlines()[0] if cxx else "unknown",
        "build_type": build_type,
        "build_flags": flags,
        "git_commit": run(["git", "-C", a.source, "rev-parse", "--short=12", "HEAD"]) or "unknown",
        "git_modified_files": len([l for l in status.splitlines() if l.strip()]),
        "runner": read_text(os.path.join(work, "runner"), "none"),
        "repetitions": a.reps,
        "kernel_repetitions": a.kernel_reps,
        "kernel_min_time_s": a.kernel_min_time,
    }
    try:  # the whole suite so far: build, benchmarks, commands
        context["suite_wall_s"] = time.time() - float(read_text(os.path.join(work, "epoch_start")))
    except (InputError, ValueError):
        pass
    benchmarks = {}
    for path in sorted(glob.glob(os.path.join(work, "bench", "*.json"))):
        benchmarks[os.path.basename(path)[:-5]] = load_json(path)
    if not benchmarks:
        raise InputError(f"{work}/bench: no benchmark JSON (expected bench_*.json from scripts/perf.sh)")
    commands = []
    paths = glob.glob(os.path.join(work, "commands", "*.json"))
    loaded = [load_json(p) for p in sorted(paths, key=lambda p: int(os.path.basename(p)[:-5]))]
    serial = {}  # "studies STEM PLAN": the output folder of its --jobs 1 run
    for c in loaded:
        m = STUDIES.match(c.get("name", ""))
        if m and m.group(3) == "1":
            serial[(m.group(1), m.group(2))] = c.get("out_dir", "")
    for c in loaded:
        m = STUDIES.match(c.get("name", ""))
        if m:
            c["case"], c["plan"], c["jobs"] = m.group(1), m.group(2), int(m.group(3))
            ref = serial.get((m.group(1), m.group(2)))
            if c["jobs"] != 1 and ref and c["exit_code"] == 0:
                c["differences"] = output_differences(ref, c.get("out_dir", ""))
        summary = os.path.join(c.get("out_dir", ""), "summary.json")
        if (c["name"].startswith("hhcsim run") or m) and os.path.exists(summary):
            s = load_json(summary)
            studies = s.get("studies", {})
            c["studies"] = {k: bool(v.get("converged")) for k, v in studies.items()}
            points = [p for v in studies.values() for p in v.get("points", [])]
            c["points"] = len(points)
            c["points_converged"] = sum(1 for p in points if p.get("converged"))
            c["converged"] = bool(s.get("converged"))
        c.pop("out_dir", None)
        c["argv"] = [os.path.relpath(x, a.source) if x.startswith(a.source + "/") else x for x in c["argv"]]
        c["argv"] = [re.sub(r"^/tmp/hhc_perf\.[^/]+/", "TMP/", x) for x in c["argv"]]
        commands.append(c)
    out = {"schema": SCHEMA, "context": context, "benchmarks": benchmarks, "commands": commands}
    tmp = a.output + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1)
    os.replace(tmp, a.output)


# ---------------------------------------------------------------------------------------------
# render: benchmark statistics

UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
SUFFIX = re.compile(r"/(min_time|iterations|repeats|real_time|manual_time|process_time)(:[^/]*)?")


class Stat:
    """One benchmark over its repetitions: median, min, max of wall and CPU time in seconds."""

    def __init__(self, runs):
        self.runs = runs
        self.error = next((r.get("error_message", "error") for r in runs if r.get("error_occurred")), None)
        ok = [r for r in runs if not r.get("error_occurred")]
        self.reps = len(ok)
        self.iterations = ok[0]["iterations"] if ok else 0
        if ok:
            wall = [r["real_time"] * UNIT[r["time_unit"]] for r in ok]
            cpu = [r["cpu_time"] * UNIT[r["time_unit"]] for r in ok]
            self.wall, self.cpu = statistics.median(wall), statistics.median(cpu)
            self.wall_range, self.cpu_range = (min(wall), max(wall)), (min(cpu), max(cpu))
        else:
            self.wall = self.cpu = None

    def counter(self, key):
        vals = [r[key] for r in self.runs if key in r and not r.get("error_occurred")]
        return statistics.median(vals) if vals else None

    @property
    def ok(self):
        return self.error is None and self.cpu is not None


class Results:
    def __init__(self, data, path):
        self.path = path
        for key in ("schema", "context", "benchmarks", "commands"):
            if key not in data:
                raise InputError(f"{path}: missing key '{key}' (expected the output of perf_report.py collect)")
        if data["schema"] != SCHEMA:
            raise InputError(f"{path}: schema is '{data['schema']}', expected '{SCHEMA}'")
        self.context = data["context"]
        for key in ("date_utc", "cpu_model", "cores", "loadavg_start", "compiler_version", "build_type"):
            if key not in self.context:
                raise InputError(f"{path}: context: missing key '{key}'")
        self.commands = data["commands"]
        self.bench = {}
        self.bench_context = {}
        for exe, j in data["benchmarks"].items():
            if not isinstance(j, dict) or "benchmarks" not in j:
                raise InputError(f"{path}: benchmarks.{exe}: expected Google Benchmark JSON with key 'benchmarks'")
            self.bench_context[exe] = j.get("context", {})
            groups = {}
            for b in j["benchmarks"]:
                for key in ("name", "real_time", "cpu_time", "time_unit", "iterations"):
                    if key not in b and not b.get("error_occurred"):
                        raise InputError(f"{path}: benchmarks.{exe}: entry {b.get('name', '?')}: missing key '{key}'")
                if b.get("run_type", "iteration") != "iteration":
                    continue  # aggregates: recomputed here from the repetitions
                if b.get("time_unit") not in UNIT and not b.get("error_occurred"):
                    raise InputError(f"{path}: benchmarks.{exe}: {b['name']}: time_unit '{b.get('time_unit')}', "
                                     f"expected one of {sorted(UNIT)}")
                groups.setdefault(SUFFIX.sub("", b.get("run_name", b["name"])), []).append(b)
            self.bench[exe] = {k: Stat(v) for k, v in groups.items()}

    def get(self, exe, name):
        return self.bench.get(exe, {}).get(name)


# ---------------------------------------------------------------------------------------------
# render: formatting

def ftime(s):
    if s is None:
        return "n/a"
    if s < 1e-6:
        return f"{s * 1e9:.0f} ns"
    if s < 1e-3:
        return f"{s * 1e6:.3g} us"
    if s < 1.0:
        return f"{s * 1e3:.3g} ms"
    return f"{s:.3g} s"


def fstat(st, which="cpu"):
    """Median, and the range when there are several repetitions."""
    if st is None:
        return "not run"
    if not st.ok:
        return f"error: {st.error}"
    med = getattr(st, which)
    lo, hi = getattr(st, which + "_range")
    if st.reps > 1 and hi > lo:
        return f"{ftime(med)} ({ftime(lo)}-{ftime(hi)})"
    return ftime(med)


def ratio(a, b):
    if a is None or b is None or not a.ok or not b.ok or b.cpu <= 0:
        return None
    return a.cpu / b.cpu


def fratio(r, digits=1):
    return "n/a" if r is None else f"{r:.{digits}f}x"


def verdict(ok):
    return "not measured" if ok is None else ("**met**" if ok else "**not met**")


# ---------------------------------------------------------------------------------------------
# render: sections

INTRO = """# Performance

Measured numbers against the performance targets (section "Targets"), written by `scripts/perf.sh` (one command: it builds the
benchmarks in Release, runs every Google Benchmark program of `bench/` with JSON output, times
`hhc-derive` and `hhcsim run` on every case, and renders this file with `scripts/perf_report.py`).
Do not edit the numbers by hand; the explanations are in `scripts/perf_report.py`. To reproduce:

```sh
bash scripts/perf.sh build            # any Release build directory (configured as Release if new)
PERF_REPS=5 PERF_RESULTS=perf.json bash scripts/perf.sh build   # more repetitions, keep the raw JSON
```

How to read it. Every benchmark is single-threaded and pinned to one CPU (`taskset`). Times are
the median over the repetitions (the range in parentheses). The machine is shared with other jobs,
so the wall time of a benchmark includes the time it waited for a core; **targets and ratios are
judged on CPU time** (the time the benchmark actually ran on one core, roughly what a 2-core CI
machine running nothing else would show as wall time), and the wall time is given beside it. Each
ratio compares two benchmarks of the same executable measured one after the other in the same run,
at the same accuracy (same kernels, same tolerances); on a shared machine single runs still vary by
tens of percent between runs.
"""


def section_machine(R):
    c = R.context
    lib = sorted({bc.get("library_build_type", "?") for bc in R.bench_context.values()})
    mod = c.get("git_modified_files", 0)
    commit = c.get("git_commit", "unknown") + (f" with {mod} modified tracked files" if mod else "")
    reps = c.get("repetitions", "?")
    lines = ["## Machine and build", "",
             "| | |", "|---|---|",
             f"| date (UTC, start) | {c['date_utc']} |",
             f"| CPU | {c['cpu_model']} ({c['cores']} logical cores, shared with other jobs) |",
             f"| load average (1, 5, 15 min) | {c['loadavg_start']} at the start, {c.get('loadavg_end', 'unknown')} at the end |",
             f"| compiler | {c['compiler_version']} (`{c.get('compiler', '')}`) |",
             f"| build type | {c['build_type']} (`{c.get('build_flags', '')}`; generated/ at -O2) |",
             f"| source | commit {commit} |",
             f"| pinning | `{c.get('runner', 'none')}` |",
             f"| this run of scripts/perf.sh | {ftime(c['suite_wall_s']) if 'suite_wall_s' in c else 'unknown'} wall "
             "(build, benchmarks and commands) |",
             f"| repetitions | {reps} of each response, trim and HHC benchmark; kernels: "
             f"{c.get('kernel_repetitions', '?')} x at least {c.get('kernel_min_time_s', '?')} s each; commands: 1 |",
             f"| Google Benchmark library | {', '.join(lib)} build (Debian's package; its timer overhead is "
             "negligible beside the nanoseconds measured) |", ""]
    load = c["loadavg_start"].split()[0] if c["loadavg_start"] not in ("", "unknown") else None
    if load is not None:
        try:
            if float(load) > float(c["cores"]):
                lines += [f"The load average at the start ({load}) exceeds the {c['cores']} cores: other jobs were "
                          "running, so wall times here are pessimistic and CPU times are the measure.", ""]
        except ValueError:
            pass
    return lines


def kernel_rows(R):
    rows = {}
    for name, st in R.bench.get("bench_kernels", {}).items():
        if "/" not in name:
            continue
        kind, kernel = name.split("/", 1)
        rows.setdefault(kernel, {})[kind] = st
    return rows


def section_kernels(R):
    rows = kernel_rows(R)
    lines = ["## Kernels", "",
             "`bench/bench_kernels.cpp`: every load kernel (implicit and ordered aerodynamic and inertia loads) at",
             "one physical state (mu = 0.3, psi = 60 deg, x0 = 0.75). `load`: outputs only; `load+J`: loads and",
             "analytic Jacobian; `FD J`: central differences of the same kernel (1 + 2 n_jac load calls, relative",
             "step 1e-6 as `hhc-verify jacobians`); `GiNaC`: the same Program evaluated by `hhc::derive::evaluate`",
             "at 16 digits (subs + evalf: the symbolic path the generated code replaces). Operation counts are the",
             "generator's (KernelInfo::ops_load / ops_total); GFLOP/s = ops / CPU time. CPU times:", ""]
    if not rows:
        return lines + ["Not run (bench_kernels missing from this run).", ""]
    lines += ["| kernel | ops load | ops load+J | load | load+J | FD J | FD J / analytic J | GiNaC | GiNaC / load | GFLOP/s load | GFLOP/s load+J |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for k, r in rows.items():
        l, j, fd, g = (r.get(x) for x in ("load", "load_jac", "fd_jac", "ginac"))
        ol = l.counter("ops") if l else None
        oj = j.counter("ops") if j else None
        gl = f"{ol / l.cpu / 1e9:.2f}" if l and l.ok and ol else "n/a"
        gj = f"{oj / j.cpu / 1e9:.2f}" if j and j.ok and oj else "n/a"
        lines.append(f"| {k} | {ol or 0:.0f} | {oj or 0:.0f} | {fstat(l)} | {fstat(j)} | {fstat(fd)} | "
                     f"{fratio(ratio(fd, j))} | {fstat(g)} | {fratio(ratio(g, l), 0)} | {gl} | {gj} |")
    pairs = [k for k in rows if not k.endswith(("_ordered", "_ordered_report")) and k + "_ordered" in rows]
    if pairs:
        lines += ["", "Implicit vs ordered (same packing, `--loads implicit|ordered|ordered-report`), CPU-time ratios "
                  "from the same run:", "",
                  "| implicit kernel | ordered / implicit: ops load | time load | ops load+J | time load+J | ordered-report / implicit: time load+J |",
                  "|---|---:|---:|---:|---:|---:|"]
        for k in pairs:
            a, b, rp = rows[k], rows[k + "_ordered"], rows.get(k + "_ordered_report", {})

            def ops(r, kind):
                return r[kind].counter("ops") if kind in r else None

            def q(x, y):
                return f"{x / y:.2f}" if x is not None and y else "n/a"

            def rt(x, y, kind):
                v = ratio(x.get(kind), y.get(kind))
                return "n/a" if v is None else f"{v:.2f}"
            lines.append(f"| {k} | {q(ops(b, 'load'), ops(a, 'load'))} | {rt(b, a, 'load')} | "
                         f"{q(ops(b, 'load_jac'), ops(a, 'load_jac'))} | {rt(b, a, 'load_jac')} | {rt(rp, a, 'load_jac')} |")
    return lines + [""]


RESPONSE = [("BM_ResponseFloquet_Analytic", "response + Floquet, analytic Jacobians"),
            ("BM_ResponseFloquet_FD", "response + Floquet, `--jacobian fd`"),
            ("BM_ResponseFloquet_Analytic_NoTable", "response + Floquet, analytic, B(psi) not tabulated (`--tabulate 0`)"),
            ("BM_HubLoads", "hub loads of the converged response")]


def section_response(R):
    ex = "bench_response"
    base = R.get(ex, "BM_ResponseFloquet_Analytic")
    lines = ["## Response and Floquet", "",
             "`bench/bench_response.cpp`: the soft-in-plane blade at mu = 0.3, unsteady aerodynamics, given controls",
             "(theta0 8, theta1s -5, theta1c 1.5 deg, lambda 0.02), 6 modes, 5 harmonics, convergence norm 1e-6,",
             "then Floquet; `--jacobian fd` uses central differences of the same kernels with the same tolerances.",
             "Hub loads: 144 azimuths, two model evaluations per azimuth (the equations-of-motion acceleration);",
             "the root-offset loads follow from the center loads. Where the time of a response goes:",
             "docs/response.md section 10.", "",
             "| benchmark | CPU | wall | quasilinearization iterations | CPU time / analytic |",
             "|---|---:|---:|---:|---:|"]
    for name, what in RESPONSE:
        st = R.get(ex, name)
        it = st.counter("qlin_iterations") if st else None
        r = ratio(st, base) if name != "BM_HubLoads" else None
        lines.append(f"| {what} | {fstat(st)} | {fstat(st, 'wall')} | {'' if it is None else f'{it:.0f}'} | "
                     f"{'' if r is None else fratio(r)} |")
    return lines + [""]


def section_trim(R):
    ex = "bench_trim"
    lines = ["## Trim", "",
             "`bench/bench_trim.cpp`: `hhcsim trim cases/soft_inplane.toml --mu 0.3 [--aero quasisteady]` with the",
             "CLI defaults: the full propulsive trim (section 3.3.3) converged on the reported model (5 elements,",
             "6 modes, 5 harmonics; every residual < 1e-6 of C_W), accelerated by a reduced model (Powell start",
             "and first Broyden Jacobian, docs/trim.md); and the report's reduced trim model alone",
             "(`--trim-model reduced`: 2 elements, 4 modes, 2 harmonics). Case setup:",
             "`load_case` + `apply_frequency_targets`, done once per command.", "",
             "| benchmark | CPU | wall | responses per trim (accelerator) | accelerator / reported stage, s |",
             "|---|---:|---:|---:|---:|"]
    for name, what in [("BM_FullTrim_Quasisteady", "full trim, mu = 0.3, quasisteady"),
                       ("BM_FullTrim_Unsteady", "full trim, mu = 0.3, unsteady"),
                       ("BM_ReducedTrim_Quasisteady", "reduced trim model, mu = 0.3, quasisteady"),
                       ("BM_ReducedTrim_Unsteady", "reduced trim model, mu = 0.3, unsteady"),
                       ("BM_CaseSetup", "case setup (read + frequency targets)")]:
        st = R.get(ex, name)
        if st is None and name.startswith("BM_ReducedTrim"):
            continue  # recorded before the reduced-trim benchmarks existed
        n = st.counter("responses") if st else None
        acc = st.counter("accelerator") if st else None
        a_s = st.counter("accel_s") if st else None
        r_s = st.counter("reported_s") if st else None
        resp = "" if n is None else f"{n:.0f}" + ("" if not acc else f" ({acc:.0f})")
        stage = "" if a_s is None or r_s is None else f"{a_s:.2f} / {r_s:.2f}"
        lines.append(f"| {what} | {fstat(st)} | {fstat(st, 'wall')} | {resp} | {stage} |")
    return lines + [""]


HHC = [("BM_HHC_Increments_Quasisteady", "quasisteady", "increments"),
       ("BM_HHC_Exact_Quasisteady", "quasisteady", "exact"),
       ("BM_HHC_Increments_Unsteady", "unsteady", "increments"),
       ("BM_HHC_Exact_Unsteady", "unsteady", "exact")]


def section_hhc(R):
    ex = "bench_hhc"
    lines = ["## HHC: transfer matrix + five closed-loop iterations", "",
             "`bench/bench_hhc.cpp`, soft-in-plane rotor at mu = 0.3, what `hhcsim hhc --mu 0.3` does with its",
             "defaults (fixed-gain controller, global, later-study noise, 5 iterations, the case's 5 harmonics,",
             "response tolerance 1e-6): full trim, the initial T, then the closed loop given that T (baseline +",
             "5 responses with hub loads). T is either the 1/3-degree increments of section 8.4 (baseline + 6",
             "responses) or exact, from the sensitivity of the periodic solution (one response + one linear",
             "periodic solve for the six inputs, iterated on the augmented states for unsteady aerodynamics;",
             "`hhcsim hhc-open --exact`, docs/validation-hhc.md section 7, which shows it agrees with tightly",
             "converged central differences to 2e-5 of max|T|). The split is CPU time per iteration; `final pp`",
             "is the last iteration's N_b/rev peak-to-peak of the vertical / lateral / longitudinal hub shear in",
             "percent of the baseline, so the two T's are compared at their outcome as well as their cost.", "",
             "| aerodynamics | T | total CPU | total wall | trim | plant + T | loop | responses | final pp, % of baseline |",
             "|---|---|---:|---:|---:|---:|---:|---:|---|"]
    for name, aero, t in HHC:
        st = R.get(ex, name)
        if st is None or not st.ok:
            lines.append(f"| {aero} | {t} | {fstat(st)} | | | | | | |")
            continue
        ms = [st.counter(k) for k in ("trim_ms", "transfer_ms", "loop_ms")]
        pct = " / ".join(f"{st.counter(k):.2g}" for k in ("vt_pct", "lt_pct", "ln_pct"))
        lines.append(f"| {aero} | {t} | {fstat(st)} | {fstat(st, 'wall')} | "
                     + " | ".join(ftime(m / 1e3) if m is not None else "n/a" for m in ms)
                     + f" | {st.counter('responses'):.0f} | {pct} |")
    lines += ["", "Exact T vs increments, same run (CPU time):", "",
              "| aerodynamics | total: exact / increments | T alone (plant + T): exact / increments |", "|---|---:|---:|"]
    for aero in ("quasisteady", "unsteady"):
        inc = R.get(ex, f"BM_HHC_Increments_{aero.capitalize()}")
        exa = R.get(ex, f"BM_HHC_Exact_{aero.capitalize()}")
        tot = ratio(exa, inc)
        part = None
        if inc and exa and inc.ok and exa.ok and inc.counter("transfer_ms"):
            part = exa.counter("transfer_ms") / inc.counter("transfer_ms")
        lines.append(f"| {aero} | {'n/a' if tot is None else f'{tot:.2f}'} | {'n/a' if part is None else f'{part:.2f}'} |")
    return lines + [""]


def command_rows(R):
    return [c for c in R.commands if c.get("name", "").startswith("hhcsim run")]


# "studies STEM PLAN jobs N": the timings of hhcsim run --jobs (scripts/perf.sh step 3b).
STUDIES = re.compile(r"^studies (\S+) (default|quick) jobs (\d+)$")
WALL_LINE = re.compile(rb'^(\s*"wall_s": )[-+0-9.eE]+(,?)$', re.M)


def output_differences(a, b):
    """Files of output folders a and b that differ, the timing (summary.json wall_s) masked; the
    same comparison as ctest run_jobs_identical (tests/scripts/run_jobs_identical.py)."""
    try:
        fa, fb = sorted(os.listdir(a)), sorted(os.listdir(b))
    except OSError as e:
        return [f"cannot list: {e}"]
    if fa != fb:
        return [f"file sets differ: {sorted(set(fa) ^ set(fb))}"]
    out = []
    for name in fa:
        with open(os.path.join(a, name), "rb") as f:
            da = f.read()
        with open(os.path.join(b, name), "rb") as f:
            db = f.read()
        if name == "summary.json":
            da, db = WALL_LINE.sub(rb"\1T\2", da), WALL_LINE.sub(rb"\1T\2", db)
        if da != db:
            out.append(name)
    return out


def section_parallel(R):
    lines = ["## Studies on several cores", "",
             "`hhcsim run --jobs N` runs the independent studies on N threads (docs/cli.md, docs/architecture.md",
             "\"Studies\"). Timed by `scripts/perf.sh` (one run each, not pinned, without the figures): each case's",
             "plan of the table below and the soft-in-plane `--quick` plan, with `--jobs 1` and `--jobs N`.",
             "Speed-up = wall(jobs 1) / wall(jobs N); CPU = user + system. \"output\" compares the two output",
             "folders byte for byte with `summary.json`'s `wall_s` masked (as ctest `run_jobs_identical` does).",
             "The machine's load (Machine and build) counts: on a shared machine the parallel run waits for",
             "the second core.", ""]
    runs = [c for c in R.commands if STUDIES.match(c.get("name", ""))]
    if not runs:
        return lines + ["No `studies` timings in this perf.sh run.", ""]
    pairs = {}
    for c in runs:
        pairs.setdefault((c["case"], c["plan"]), {})[c["jobs"]] = c
    n = max((j for p in pairs.values() for j in p), default=1)
    lines += [f"| case | plan | wall, jobs 1 | wall, jobs {n} | speed-up | CPU, jobs 1 / jobs {n} | output |",
              "|---|---|---:|---:|---:|---:|---|"]
    tot1 = totn = 0.0
    k = 0
    for (case, plan), p in pairs.items():
        a, b = p.get(1), p.get(n)
        if not a or not b:
            continue
        cpu = lambda c: c["user_s"] + c["sys_s"]
        if a["exit_code"] or b["exit_code"]:
            out = f"exit {a['exit_code']} / {b['exit_code']}"
        elif "differences" not in b:
            out = "not compared"
        else:
            out = "identical" if not b["differences"] else "DIFFERS: " + ", ".join(b["differences"])
        lines.append(f"| {case} | {plan} | {ftime(a['wall_s'])} | {ftime(b['wall_s'])} | "
                     f"{a['wall_s'] / b['wall_s']:.2f}x | {ftime(cpu(a))} / {ftime(cpu(b))} | {out} |")
        if plan == "default":
            tot1 += a["wall_s"]
            totn += b["wall_s"]
            k += 1
    if totn > 0:
        lines.append(f"| every case, default plan (sum of {k}) | | {ftime(tot1)} | {ftime(totn)} | {tot1 / totn:.2f}x | | |")
    return lines + [""]


def section_commands(R):
    lines = ["## Whole report and code generation", "",
             "Timed end to end by `scripts/perf.sh` (one run each): `hhc-derive --out DIR` (derive and emit every",
             "kernel into a scratch directory) and `hhcsim run CASE --out DIR` for each case: modes, flap and full",
             "trims at mu = 0 ... 0.4 (quasisteady and unsteady), trimmed responses with Floquet and hub loads,",
             "the HHC transfer matrix and a 5-iteration cautious global loop at mu = 0.3, and the figures",
             "(`scripts/plot_run.py`, a separate Python process, included). CPU = user + system time of the command",
             "and its children.", "",
             "| command | CPU | wall | exit code | studies converged |", "|---|---:|---:|---:|---|"]
    for c in R.commands:
        if STUDIES.match(c.get("name", "")):
            continue  # section_parallel
        for key in ("name", "wall_s", "user_s", "sys_s", "exit_code"):
            if key not in c:
                raise InputError(f"{R.path}: commands: entry {c.get('name', '?')}: missing key '{key}'")
        conv = ""
        if "studies" in c:
            n_ok = sum(c["studies"].values())
            conv = f"{n_ok} of {len(c['studies'])} studies ({c.get('points_converged', 0)} of {c.get('points', 0)} points)"
        argv = "`" + " ".join([c["argv"][0].split("/")[-1]] + c["argv"][1:]) + "`" if c.get("argv") else c["name"]
        lines.append(f"| {argv} | {ftime(c['user_s'] + c['sys_s'])} | {ftime(c['wall_s'])} | {c['exit_code']} | {conv} |")
    runs = command_rows(R)
    if runs:
        cpu = sum(c["user_s"] + c["sys_s"] for c in runs)
        wall = sum(c["wall_s"] for c in runs)
        lines.append(f"| every case (sum of {len(runs)}) | {ftime(cpu)} | {ftime(wall)} | | |")
    return lines + [""]


def targets(R):
    """(target, measured CPU, wall, met) rows for the targets."""
    rows = []
    derive = next((c for c in R.commands if c.get("name") == "hhc-derive"), None)
    if derive:
        cpu = derive["user_s"] + derive["sys_s"]
        rows.append(("derive + emit all kernels < 60 s", ftime(cpu), ftime(derive["wall_s"]),
                     derive["exit_code"] == 0 and cpu < 60.0))
    else:
        rows.append(("derive + emit all kernels < 60 s", "not run (no hhc-derive in this build)", "", None))
    rows.append(("clean build of the whole project < 10 min on 2 cores",
                 "not measured by perf.sh (a clean build would occupy the shared machine's both cores)", "", None))
    kr = kernel_rows(R)
    rs = [(k, ratio(r.get("fd_jac"), r.get("load_jac"))) for k, r in kr.items()]
    rs = [(k, x) for k, x in rs if x is not None]
    if rs:
        k, worst = min(rs, key=lambda t: t[1])
        rows.append(("analytic Jacobian of a load kernel > 5x faster than central differences",
                     f"{worst:.1f}x for the slowest ratio ({k}); {sum(1 for _, x in rs if x > 5)} of {len(rs)} kernels > 5x",
                     "", all(x > 5.0 for _, x in rs)))
    else:
        rows.append(("analytic Jacobian of a load kernel > 5x faster than central differences", "not run", "", None))
    a = R.get("bench_response", "BM_ResponseFloquet_Analytic")
    fd = R.get("bench_response", "BM_ResponseFloquet_FD")
    rows.append(("converged forward-flight response + Floquet (6 modes, 5 harmonics, norm < 1e-6) < 0.2 s",
                 fstat(a), fstat(a, "wall"), (a.cpu < 0.2) if a and a.ok else None))
    r = ratio(fd, a)
    rows.append(("same with `--jacobian fd`: analytic at least 3x faster end to end",
                 fratio(r), "", None if r is None else r >= 3.0))
    trims = [R.get("bench_trim", n) for n in ("BM_FullTrim_Quasisteady", "BM_FullTrim_Unsteady")]
    if all(t is not None and t.ok for t in trims):
        rows.append(("full propulsive trim < 1 s",
                     f"{ftime(trims[0].cpu)} quasisteady, {ftime(trims[1].cpu)} unsteady",
                     f"{ftime(trims[0].wall)}, {ftime(trims[1].wall)}", max(t.cpu for t in trims) < 1.0))
    else:
        rows.append(("full propulsive trim < 1 s", "not run or failed", "", None))
    h = [(n, R.get("bench_hhc", n)) for n, _, _ in HHC]
    if all(st is not None and st.ok for _, st in h):
        worst_name, worst = max(h, key=lambda t: t[1].cpu)
        desc = worst_name.replace("BM_HHC_", "").replace("_", ", ").lower()
        rows.append(("transfer matrix + 5 closed-loop HHC iterations < 3 s (here including the full trim)",
                     f"{ftime(worst.cpu)} for the slowest ({desc}); "
                     + ", ".join(f"{ftime(st.cpu)}" for _, st in h) + " (QS incr., QS exact, unst. incr., unst. exact)",
                     ftime(worst.wall), worst.cpu < 3.0))
    else:
        rows.append(("transfer matrix + 5 closed-loop HHC iterations < 3 s", "not run or failed", "", None))
    runs = command_rows(R)
    if runs:
        cpu = sum(c["user_s"] + c["sys_s"] for c in runs)
        wall = sum(c["wall_s"] for c in runs)
        failed = [c for c in runs if c["exit_code"] != 0]
        ok = cpu < 300.0 and not failed
        why = []
        for c in failed:
            st = c.get("studies", {})
            bad = [k for k, v in st.items() if not v]
            why.append(f"{c['name'].replace('hhcsim run ', '')} exits {c['exit_code']}"
                       + (f" (not converged: {', '.join(bad)}; {c.get('points_converged', 0)} of {c.get('points', 0)} points)"
                          if bad else ""))
        verdict_text = verdict(ok)
        if failed:
            verdict_text += (" within 5 min, but " if cpu < 300.0 else ": ") + "; ".join(why)
        rows.append(("every study of the report (`hhcsim run` on all cases) < 5 min", f"{ftime(cpu)} ({len(runs)} cases)",
                     ftime(wall), verdict_text))
    else:
        rows.append(("every study of the report (`hhcsim run` on all cases) < 5 min", "not run", "", None))
    return rows


def section_targets(R):
    lines = ["## Targets", "",
             "Each target of the product (\"on one core of a 2-core CI-class machine\"), judged on CPU time.", "",
             "| target | measured (CPU) | wall | verdict |", "|---|---|---|---|"]
    for t, m, w, ok in targets(R):
        lines.append(f"| {t} | {m} | {w} | {ok if isinstance(ok, str) else verdict(ok)} |")
    return lines + [""]


NOTES = """## Notes

- Previous hand measurements, kept for the record (same machine, other loads): response + Floquet 104 ms,
  `--jacobian fd` 415 ms, without the B(psi) table 763 ms, hub loads 17 ms (52 ms before the root-offset
  loads were derived from the center loads), full trim 498 / 729 ms (quasisteady / unsteady);
  docs/validation-hhc.md section 6 timed `hhcsim hhc` at 0.9-1.3 s (quasisteady) and 1.7 s (unsteady).
- The B(psi) table (`--tabulate`, 65 azimuths per iteration, trigonometric interpolation inside the
  integrator) is the largest single saving of the response; its error is measured in docs/response.md.
- The HHC benchmark's "increments" variant evaluates one response more than `hhcsim hhc --transfer
  increments` (the loop recomputes the baseline, warm-started, as `hhcsim run` does), so that both
  variants share the same loop and differ in T only.
- Ratios are never asserted in tests (timing on a shared machine is not a pass/fail criterion); the
  ctest `perf_report` only checks that this document is complete for a recorded benchmark file.
"""


def render(a):
    R = Results(load_json(a.results), a.results)
    lines = [INTRO]
    for sec in (section_machine, section_targets, section_kernels, section_response, section_trim, section_hhc,
                section_commands, section_parallel):
        lines += sec(R)
    text = "\n".join(lines).rstrip("\n") + "\n\n" + NOTES
    out = a.output
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, out)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("collect")
    c.add_argument("--work", required=True)
    c.add_argument("--build", required=True)
    c.add_argument("--source", required=True)
    c.add_argument("--reps", type=int, required=True)
    c.add_argument("--kernel-reps", type=int, required=True)
    c.add_argument("--kernel-min-time", type=float, required=True)
    c.add_argument("-o", "--output", required=True)
    r = sub.add_parser("render")
    r.add_argument("results")
    r.add_argument("-o", "--output", required=True)
    a = p.parse_args(argv)
    try:
        collect(a) if a.cmd == "collect" else render(a)
    except InputError as e:
        print(f"perf_report.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
