#!/usr/bin/env python3
"""Trim residuals of the reported response (issue 14): for each case, advance ratio and aerodynamic
model, run `hhcsim response CASE --mu M --aero A --json [--trim-model reduced]` and print the
largest |FT_i| / C_W (Eqns 3.18-3.22) computed by hhcsim from the reported response's own loads
(`trim.reported_residuals`), with the vertical-force residual FT4 and C_T.

Usage: python3 scripts/trim_residuals.py --bin build/bin [--trim-model reported|reduced]
       [--cases soft_inplane,oh6a] [--mu 0,0.1,0.2,0.3,0.4] [--aero quasisteady,unsteady]
Prints a markdown table; exit 1 if any response fails.
"""
import argparse
import json
import os
import subprocess
import sys

CASES = ["soft_inplane", "stiff_inplane", "torsionally_stiff", "articulated_offset5", "hingeless_offset5", "oh6a"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--trim-model", default="reported", choices=["reported", "reduced"])
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--mu", default="0,0.1,0.2,0.3,0.4")  # the mu of `hhcsim run` (run.cpp)
    ap.add_argument("--aero", default="quasisteady,unsteady")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    print(f"trim model: {a.trim_model}\n")
    print("| case | aero | mu | max abs FT/C_W | FT4/C_W (3.21) | C_T | trim responses (accelerator) |")
    print("|---|---|---|---|---|---|---|")
    bad = 0
    for c in a.cases.split(","):
        for aero in a.aero.split(","):
            for mu in a.mu.split(","):
                cmd = [os.path.join(a.bin, "hhcsim"), "response", os.path.join(root, "cases", c + ".toml"), "--mu", mu,
                       "--aero", aero, "--json", "--trim-model", a.trim_model]
                p = subprocess.run(cmd, capture_output=True, text=True)
                try:
                    j = json.loads(p.stdout)
                except ValueError:
                    j = {}
                if p.returncode != 0 or "trim" not in j or "reported_residuals" not in j.get("trim", {}):
                    d = j.get("diagnostics", {})
                    rr = d.get("reported_residuals")
                    if rr:
                        print(f"| {c} | {aero} | {mu} | {rr['max_abs']:.1e} (exit {p.returncode}) | {rr['values'][3]:+.1e} | | |")
                    else:
                        print(f"| {c} | {aero} | {mu} | failed (exit {p.returncode}): {d.get('failure', p.stderr.strip()[:80])} | | | |")
                    bad += 1
                    continue
                t = j["trim"]
                r = t["reported_residuals"]
                print(f"| {c} | {aero} | {mu} | {r['max_abs']:.1e} | {r['values'][3]:+.1e} | {j['CT']:.6f} | "
                      f"{t['response_evaluations']} ({t['accelerator_evaluations']}) |")
                sys.stdout.flush()
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
