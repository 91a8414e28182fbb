#!/usr/bin/env python3
"""ctest verify_formulations_quick: the guard of docs/ordering.md "End to end" in its quick form.

Runs `hhc-verify formulations cases/soft_inplane.toml --mu 0.3 --aero quasisteady --transfer
--closed-loop 5 --json --expect verify/formulations/soft_inplane_quick.json` and checks:
  - exit 0: every point converged and every recorded value (the differences of each formulation to
    the implicit one: trim angles in deg, relative N_b/rev peak-to-peak of the six hub loads,
    relative C_T, largest change of a tracked Floquet real part, relative change of the exact T, the
    closed loop's final |Z|/|Z0|, its difference to implicit, the relative change of the final HHC
    command and of the loop's initial T) is within the file's tolerance;
  - every recorded value was compared (nothing silently missing);
  - the implicit point's differences to itself are exactly zero (the reference is the implicit run);
  - the ordered formulations differ from the implicit one (the comparison is not vacuous): some
    hub-load difference of each exceeds 1e-3, ten times the file's tolerance;
  - the closed loop is the product's: the implicit loop's |Z(i)|/|Z(0)| and final command equal those
    of `hhcsim hhc ... --controller deterministic --mode global --iterations 5` (the same trim, plant
    and controller: equal to 1e-12, they are bit-identical today);
  - every formulation's loop converged, settled (last step < 1 % of the command) and ends below
    1e-3 of its baseline |Z| (the recorded final ratios, 3e-5 .. 2e-4, are below the file's
    absolute tolerance 5e-4: this bound is what checks them).
Usage: formulations_quick.py VERIFY SOURCE_DIR HHCSIM
"""
import json
import math
import os
import subprocess
import sys


def fail(msg):
    print("verify_formulations_quick: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    verify, src, hhcsim = sys.argv[1], sys.argv[2], sys.argv[3]
    expect = os.path.join(src, "verify", "formulations", "soft_inplane_quick.json")
    cmd = [verify, "formulations", os.path.join(src, "cases", "soft_inplane.toml"), "--mu", "0.3", "--aero",
           "quasisteady", "--transfer", "--closed-loop", "5", "--json", "--expect", expect]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
    try:
        r = json.loads(p.stdout)
    except json.JSONDecodeError:
        fail(f"no JSON on stdout (exit {p.returncode})")
    if p.returncode != 0:
        fail(f"exit {p.returncode}: {json.dumps(r.get('expectation', {}), indent=1)}")
    with open(expect) as f:
        recorded = json.load(f)["values"]
    if r["expectation"]["compared"] != len(recorded):
        fail(f"compared {r['expectation']['compared']} of {len(recorded)} recorded values")
    pts = {pt["formulation"]: pt for pt in r["points"]}
    for f in ("implicit", "ordered", "ordered-report"):
        if f not in pts or not pts[f]["converged"]:
            fail(f"formulation {f} missing or not converged")
    d = pts["implicit"]["relative_to_implicit"]
    zeros = list(d["trim_deg"].values()) + list(d["hub_pp_relative"].values()) + [d["floquet_real_max_abs_difference"]]
    if any(v != 0.0 for v in zeros):
        fail(f"implicit vs implicit is not zero: {zeros}")
    for f in ("ordered", "ordered-report"):
        m = pts[f]["relative_to_implicit"]["hub_pp_max_abs_relative"]
        if not m > 1e-3:
            fail(f"{f}: largest hub-load difference {m} <= 1e-3: the formulations are not compared")
    for f in ("implicit", "ordered", "ordered-report"):
        c = pts[f].get("closed_loop")
        if not c:
            fail(f"{f}: no closed_loop")
        if len(c["Z_ratio"]) != 6 or not c["settled"] or not c["final_ratio"] < 1e-3:
            fail(f"{f}: closed loop did not settle below 1e-3: Z_ratio {c['Z_ratio']}, last step {c['last_step_relative']}")
    case = os.path.join(src, "cases", "soft_inplane.toml")
    # The study's closed loop sets the Kalman variances in the report's units (noise_in_report_units),
    # which is `--noise-scale auto`; hhcsim hhc's default is 1 (units of Z^2). The deterministic loop is
    # scale-invariant only in exact arithmetic, so the same configuration is compared.
    q = subprocess.run([hhcsim, "hhc", case, "--mu", "0.3", "--aero", "quasisteady", "--controller", "deterministic",
                        "--mode", "global", "--iterations", "5", "--noise-scale", "auto", "--json"],
                       stdout=subprocess.PIPE, text=True)
    if q.returncode != 0:
        fail(f"hhcsim hhc exited {q.returncode}")
    its = json.loads(q.stdout)["iterations"]
    norm = lambda v: math.sqrt(sum(x * x for x in v))
    ratios = [norm(it["Z"]) / norm(its[0]["Z"]) for it in its]
    c = pts["implicit"]["closed_loop"]
    dz = max(abs(a - b) for a, b in zip(ratios, c["Z_ratio"]))
    dth = max(abs(a - b) for a, b in zip(its[-1]["theta_deg"], c["theta_final_deg"]))
    if len(ratios) != len(c["Z_ratio"]) or dz > 1e-12 or dth > 1e-12:
        fail(f"implicit closed loop differs from hhcsim hhc: |Z| ratios by {dz}, final theta by {dth} deg")
    print("verify_formulations_quick: passed ({} values within {:g})".format(len(recorded), r["expectation"]["tolerance"]))


if __name__ == "__main__":
    main()
