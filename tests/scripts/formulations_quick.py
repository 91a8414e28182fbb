#!/usr/bin/env python3
"""ctest verify_formulations_quick: the guard of docs/ordering.md "End to end" in its quick form.

Runs `hhc-verify formulations cases/soft_inplane.toml --mu 0.3 --aero quasisteady --json --expect
verify/formulations/soft_inplane_quick.json` and checks:
  - exit 0: every point converged and every recorded value (the differences of each formulation to
    the implicit one: trim angles in deg, relative N_b/rev peak-to-peak of the six hub loads,
    relative C_T, largest change of a tracked Floquet real part) is within the file's tolerance;
  - every recorded value was compared (nothing silently missing);
  - the implicit point's differences to itself are exactly zero (the reference is the implicit run);
  - the ordered formulations differ from the implicit one (the comparison is not vacuous): some
    hub-load difference of each exceeds 1e-3, ten times the file's tolerance.
Usage: formulations_quick.py VERIFY SOURCE_DIR
"""
import json
import os
import subprocess
import sys


def fail(msg):
    print("verify_formulations_quick: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    verify, src = sys.argv[1], sys.argv[2]
    expect = os.path.join(src, "verify", "formulations", "soft_inplane_quick.json")
    cmd = [verify, "formulations", os.path.join(src, "cases", "soft_inplane.toml"), "--mu", "0.3", "--aero",
           "quasisteady", "--json", "--expect", expect]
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
    print("verify_formulations_quick: passed ({} values within {:g})".format(len(recorded), r["expectation"]["tolerance"]))


if __name__ == "__main__":
    main()
