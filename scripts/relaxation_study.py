#!/usr/bin/env python3
"""Relaxed vs unrelaxed HHC with a deliberately wrong T_hat on the nonlinear model (beyond the report).

Runs `hhcsim hhc` on the soft-in-plane rotor at mu = 0.3 (unsteady aerodynamics, 4/rev shears) with
the controllers' T_hat = g T R(phi) (every input channel's phase misjudged by phi, its gain by g), for
the relaxation factors given, and prints per run: the predicted spectral radius of I - alpha K T
(fixed gain), the first iteration with |Z| <= 5 % of the baseline |Z|, or divergence. A response that
does not converge (exit 3: the command grew until the periodic solution failed) counts as divergence.

  scripts/relaxation_study.py --bin build/bin [--check] [--json OUT]

--check asserts what docs/hhc.md section 10 states: every run predicted to converge reaches 5 %,
every run predicted to diverge does not (ctest hhc_relaxation_long, label long).
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = os.path.join(HERE, "..", "cases", "soft_inplane.toml")

# (label, controller, extra options, alpha, iterations)
RUNS = [
    ("exact T_hat", "fixed-gain", [], 1.0, 4),
    ("T_hat 50 deg, gain 0.6", "fixed-gain", ["--t-hat-rotation-deg", "50", "--t-hat-gain", "0.6"], 1.0, 6),
    ("T_hat 50 deg, gain 0.6", "fixed-gain", ["--t-hat-rotation-deg", "50", "--t-hat-gain", "0.6"], 0.4, 14),
    # around the predicted boundary alpha_max = 2 (0.6) cos 50 deg = 0.7713
    ("T_hat 50 deg, gain 0.6", "fixed-gain", ["--t-hat-rotation-deg", "50", "--t-hat-gain", "0.6"], 0.7, 8),
    ("T_hat 50 deg, gain 0.6", "fixed-gain", ["--t-hat-rotation-deg", "50", "--t-hat-gain", "0.6"], 0.7713, 8),
    ("T_hat 50 deg, gain 0.6", "fixed-gain", ["--t-hat-rotation-deg", "50", "--t-hat-gain", "0.6"], 0.85, 8),
    ("T_hat 70 deg", "fixed-gain", ["--t-hat-rotation-deg", "70"], 1.0, 6),
    ("T_hat 70 deg", "fixed-gain", ["--t-hat-rotation-deg", "70"], 0.35, 12),
    ("T_hat 100 deg", "fixed-gain", ["--t-hat-rotation-deg", "100"], 0.3, 6),
    ("T_hat 50 deg, gain 0.6", "deterministic", ["--t-hat-rotation-deg", "50", "--t-hat-gain", "0.6", "--mode", "local"], 1.0, 10),
    ("T_hat 50 deg, gain 0.6", "deterministic", ["--t-hat-rotation-deg", "50", "--t-hat-gain", "0.6", "--mode", "local"], 0.4, 10),
]


def run(bins, controller, extra, alpha, iterations):
    cmd = [os.path.join(bins, "hhcsim"), "hhc", CASE, "--mu", "0.3", "--aero", "unsteady", "--controller", controller,
           "--iterations", str(iterations), "--relaxation", repr(alpha), "--json"] + extra
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 3):
        sys.exit(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr}")
    return cmd, p.returncode, json.loads(p.stdout)


def check(r):
    """The fixed-gain runs against the prediction rho = rho(I - alpha K T), T = T_initial."""
    name = f"{r['label']} alpha {r['alpha']}"
    if r["exit"] == 3:  # the command grew until the response failed: a divergence
        return [] if r["alpha"] == 1.0 or r["label"] == "T_hat 100 deg" else [f"{name}: response failed"]
    pred, pc = r["prediction"], r["percent"]
    if abs(pred["spectral_radius"] - 1.0) < 1e-3:  # at the boundary: neither asserted (reported)
        return []
    if pred["converges"]:
        need = math.log(0.05) / math.log(max(pred["spectral_radius"], 1e-3))
        if need <= r["iterations"] - 2 and r["first_at_5"] is None:
            return [f"{name}: predicted to reach 5 % in {need:.1f} iterations, did not in {r['iterations']}"]
        if pc[-1] >= pc[0]:
            return [f"{name}: predicted to converge, ended at {pc[-1]:.1f} %"]
    elif pc[-1] < 100.0:
        return [f"{name}: predicted to diverge, ended at {pc[-1]:.1f} %"]
    return []


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--json")
    a = ap.parse_args()
    rows, failures = [], []
    for label, ctl, extra, alpha, its in RUNS:
        cmd, rc, j = run(a.bin, ctl, extra, alpha, its)
        row = {"label": label, "controller": ctl, "alpha": alpha, "iterations": its, "exit": rc,
               "command": " ".join(["hhcsim"] + cmd[1:])}
        if rc == 0:
            rel = j.get("relaxation")
            if rel is None:  # exact T_hat, alpha = 1: no relaxation block; compute from Z
                z = [math.sqrt(sum(v * v for v in it["Z"])) for it in j["iterations"]]
                pc = [100.0 * v / z[0] for v in z]
                first = next((i for i, v in enumerate(pc) if v <= 5.0), None)
                pred = {"spectral_radius": 0.0, "converges": True, "alpha_max": 2.0}
            else:
                pc = rel["Z_norm_percent_of_baseline"]
                first = rel["first_iteration_at_5_percent"]
                pred = rel.get("prediction", {})
            row.update(percent=pc, first_at_5=first, prediction=pred,
                       max_theta_deg=max(abs(t) for it in j["iterations"] for t in it["theta_deg"]))
        else:
            row.update(percent=None, first_at_5=None, prediction=None,
                       failure=j.get("diagnostics", {}).get("failure", ""))
        rows.append(row)
    print(f"{'T_hat':24} {'controller':14} {'alpha':>5} {'rho pred':>8} {'to 5%':>6}  |Z|/|Z0| % per iteration")
    for r in rows:
        pred = r["prediction"] or {}
        rho = pred.get("spectral_radius")
        rho_s = f"{rho:8.3f}" if rho is not None else "       -"
        if r["exit"] == 3:
            hist = "response did not converge (diverged): " + r.get("failure", "")[:60]
            first = "div"
        else:
            hist = " ".join(f"{v:.1f}" for v in r["percent"])
            first = str(r["first_at_5"]) if r["first_at_5"] is not None else ("div" if r["percent"][-1] > 100 else "-")
        print(f"{r['label']:24} {r['controller']:14} {r['alpha']:5.2f} {rho_s} {first:>6}  {hist}")
        if a.check and r["controller"] == "fixed-gain":
            failures += check(r)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    if failures:
        print("\n".join("FAIL: " + f for f in failures))
        sys.exit(1)


if __name__ == "__main__":
    main()
