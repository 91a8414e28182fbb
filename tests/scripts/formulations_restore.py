#!/usr/bin/env python3
"""ctest verify_formulations_restore: the restore kernels of docs/ordering.md 6.5 end to end.

Runs `hhc-verify formulations cases/soft_inplane.toml --mu 0.3 --aero quasisteady --formulations
implicit ordered ordered+cg ordered+all --json` (each formulation trimmed, its response solved, its
hub loads integrated) and checks:
  - every point converged (exit 0);
  - ordered+cg reproduces ordered: soft_inplane has x_I = 0, so the c.g.-offset group is empty and
    its restore kernel, K(0) + f(1) - f(0), must give the ordered result; every hub-load
    peak-to-peak, the Z vector and the trim angles agree within 5e-4 (relative, deg: the tolerance of
    verify_formulations_quick, 50 times what the trim and response tolerances move them);
  - ordered+all (every inertia and aerodynamic group exact) is much closer to implicit than ordered:
    the relative Z difference and the largest relative pp difference at most a quarter of the
    ordered formulation's (the groups carry most of the dropped terms that matter), and ordered
    differs from implicit by more than 1e-2 in some hub load (the comparison is not vacuous).
Usage: formulations_restore.py VERIFY SOURCE_DIR
"""
import json
import os
import subprocess
import sys


def fail(msg):
    print("verify_formulations_restore: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    verify, src = sys.argv[1], sys.argv[2]
    cmd = [verify, "formulations", os.path.join(src, "cases", "soft_inplane.toml"), "--mu", "0.3", "--aero",
           "quasisteady", "--formulations", "implicit", "ordered", "ordered+cg", "ordered+all", "--json"]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
    if p.returncode != 0:
        fail(f"exit {p.returncode} (expected 0): {' '.join(cmd)}")
    pts = {q["formulation"]: q for q in json.loads(p.stdout)["points"]}
    for f in ("implicit", "ordered", "ordered+cg", "ordered+all"):
        if f not in pts or not pts[f]["converged"]:
            fail(f"{f} missing or not converged")
    o, cg, al = (pts[f]["relative_to_implicit"] for f in ("ordered", "ordered+cg", "ordered+all"))
    tol = 5e-4
    for k, v in o["hub_pp_relative"].items():
        if abs(cg["hub_pp_relative"][k] - v) > tol:
            fail(f"ordered+cg {k} {cg['hub_pp_relative'][k]:.6g} vs ordered {v:.6g} (x_I = 0: must agree)")
    for k, v in o["trim_deg"].items():
        if abs(cg["trim_deg"][k] - v) > tol:
            fail(f"ordered+cg trim {k} {cg['trim_deg'][k]:.6g} vs ordered {v:.6g} deg")
    if abs(cg["Z_relative"] - o["Z_relative"]) > tol:
        fail(f"ordered+cg Z {cg['Z_relative']:.6g} vs ordered {o['Z_relative']:.6g}")
    if o["hub_pp_max_abs_relative"] <= 1e-2:
        fail(f"ordered differs from implicit by only {o['hub_pp_max_abs_relative']:.3g}: the check is vacuous")
    for m in ("Z_relative", "hub_pp_max_abs_relative"):
        if not abs(al[m]) <= 0.25 * abs(o[m]):
            fail(f"ordered+all {m} {al[m]:.4g} is not below a quarter of ordered's {o[m]:.4g}")
    print(f"verify_formulations_restore: ordered Z {o['Z_relative']:.4f} pp {o['hub_pp_max_abs_relative']:.4f}; "
          f"ordered+cg Z {cg['Z_relative']:.4f}; ordered+all Z {al['Z_relative']:.4f} pp {al['hub_pp_max_abs_relative']:.4f}")


if __name__ == "__main__":
    main()
