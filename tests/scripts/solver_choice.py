#!/usr/bin/env python3
"""The periodic solver chosen on the command line is the solver of the trim too (docs/trim.md, "Trim
model": the trim converges the model the response reports).

Usage: solver_choice.py HHCSIM CASE GOLDEN_RUN_SUMMARY WORK

1. `hhcsim response CASE --mu 0.3 --solver S --json` for both solvers (unsteady, full trim): exit 0,
   `options.solver` is S, the trim's reported residuals (the response's own loads in the trim
   equations) are below the trim criterion 1e-6 C_W, and the two trims are not the same: the
   harmonic-balance trim moved the controls by more than 1e-7 deg (a run is deterministic: the same
   trim gives the same bytes, tests/golden; the measured move is about 1e-5 deg) and by less than
   0.01 deg (a sanity bound: both solve the same equations, truncated differently, docs/response.md 4a).
   Before the fix the trim always used quasilinearization and the two runs had identical controls.
2. `hhcsim hhc CASE --mu 0.3 --solver harmonic-balance --iterations 1 --json`: exit 0,
   `options.solver`, and its full trim is the harmonic-balance trim of 1. (the same trim options:
   the same controls to 1e-12 deg), not the quasilinearization one.
3. `hhcsim run CASE --quick --solver harmonic-balance`: exit 0, summary.json `solver`, its full trim
   against the recorded quasilinearization run (tests/golden, `run_quick/summary.json`): the same
   two bounds.
Exit 0 when every check holds, 1 otherwise (each failure printed).
"""
import json
import os
import shutil
import subprocess
import sys

CONTROLS = ("theta0_deg", "theta1s_deg", "theta1c_deg", "alpha_deg")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def run(args):
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        print(p.stderr)
    return p


def compare(a, b, what):
    d = max(abs(a[k] - b[k]) for k in CONTROLS)
    print(f"{what}: largest control difference {d:.3e} deg")
    check(d > 1e-7, f"{what}: the harmonic-balance trim has the controls of the quasilinearization trim ({d:.3e} deg)")
    check(d < 1e-2, f"{what}: the two trims differ by {d:.3e} deg (> 0.01)")


def main():
    hhcsim, case, golden_summary, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    trims = {}
    for solver in ("quasilinearization", "harmonic-balance"):
        p = run([hhcsim, "response", case, "--mu", "0.3", "--solver", solver, "--json"])
        check(p.returncode == 0, f"response --solver {solver}: exit {p.returncode}")
        if p.returncode != 0:
            continue
        j = json.loads(p.stdout)
        check(j["options"]["solver"] == solver, f"response --solver {solver}: options.solver is {j['options']['solver']}")
        t = j["trim"]
        check(t["converged"], f"response --solver {solver}: trim not converged")
        rr = t["reported_residuals"]["max_abs"]
        print(f"response --solver {solver}: trim residual of the reported loads {rr:.3e} C_W")
        check(rr < 1e-6, f"response --solver {solver}: reported residual {rr:.3e} >= 1e-6")
        trims[solver] = t
    if len(trims) == 2:
        compare(trims["quasilinearization"], trims["harmonic-balance"], "response mu 0.3 unsteady")

    p = run([hhcsim, "hhc", case, "--mu", "0.3", "--solver", "harmonic-balance", "--iterations", "1", "--json"])
    check(p.returncode == 0, f"hhc --solver harmonic-balance: exit {p.returncode}")
    if p.returncode == 0 and len(trims) == 2:
        j = json.loads(p.stdout)
        check(j["options"]["solver"] == "harmonic-balance", f"hhc: options.solver is {j['options'].get('solver')}")
        d = max(abs(j["trim"][k] - trims["harmonic-balance"][k]) for k in CONTROLS)
        print(f"hhc: its trim against the harmonic-balance response's trim {d:.3e} deg")
        check(d < 1e-12, f"hhc --solver harmonic-balance: its trim differs from the response's by {d:.3e} deg")
        compare(trims["quasilinearization"], j["trim"], "hhc mu 0.3 unsteady")

    out = os.path.join(work, "run_hb")
    p = run([hhcsim, "run", case, "--quick", "--no-plots", "--jobs", "1", "--solver", "harmonic-balance", "--out", out])
    check(p.returncode == 0, f"run --quick --solver harmonic-balance: exit {p.returncode}")
    if p.returncode == 0:
        check("(harmonic balance)" in p.stdout.splitlines()[0], "run: the summary table's first line does not name the solver")
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        with open(golden_summary) as f:
            g = json.load(f)
        check(s["solver"] == "harmonic-balance", f"run: summary.json solver is {s.get('solver')}")
        check(g["solver"] == "quasilinearization", f"golden run: summary.json solver is {g.get('solver')}")
        full = lambda d: next(t for t in d["studies"]["trim"]["points"] if t["method"] == "full")
        compare(full(g), full(s), "run --quick full trim (quasisteady)")
    print("solver_choice:", "FAILED" if failures else "passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
