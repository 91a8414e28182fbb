#!/usr/bin/env python3
"""HHC vs HHC + 2/rev IBC vs IBC 2-6/rev on the nonlinear model (beyond the report; docs/hhc-ibc.md).

Soft-in-plane rotor, mu = 0.3, unsteady aerodynamics; fixed-gain closed loops (T by 1/3-degree
increments, the minimum-norm step where there are more inputs than measurements) to convergence,
for the 4/rev hub shears (Eqn 6.93) and for shears + moments (Eqn 10.2), without and with re-trim
(--retrim: the full trim with the commanded pitch before every response). Every number comes from
one `hhcsim hhc ... --json` run per row; the commands are printed with the table.

  scripts/hhc_ibc_compare.py --bin build/bin [--iterations 6] [--no-retrim] [--json OUT] [--markdown OUT]

Columns: |Z| and the three 4/rev shear peak-to-peaks at the last iteration in % of the baseline;
the iteration at which |Z| first is within 5 % of its final value (loop convergence); the
rotating-frame higher-harmonic pitch: peak |theta_HH(psi)| and its rms (deg; HHC inputs converted to
their 3, 4, 5/rev content); the blade-root feathering (pitch-link) moment, max - min of its history in
% of the baseline; the power and (with re-trim) the trim change.
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = os.path.join(HERE, "..", "cases", "soft_inplane.toml")
CONFIGS = [("HHC", "hhc"), ("HHC + 2/rev IBC", "hhc+ibc:2"), ("IBC 2-6/rev", "ibc:2-6")]
OBJECTIVES = [("4/rev shears", "shears"), ("shears + moments", "shears-moments")]


def rotating_harmonics(names, theta, nb=4):
    """{order: (s, c)} of the rotating-frame pitch of theta (HHC of 6.88 at N_b/rev by product to sum)."""
    h = {}
    val = dict(zip(names, theta))
    if "theta_0s" in val:
        cs, cc, ss, sc = val["theta_cs"], val["theta_cc"], val["theta_ss"], val["theta_sc"]
        h[nb - 1] = ((cs - sc) / 2, (cc + ss) / 2)
        h[nb] = (val["theta_0s"], val["theta_0c"])
        h[nb + 1] = ((cs + sc) / 2, (cc - ss) / 2)
    for n, v in val.items():
        if n.startswith("ibc_"):
            order, sc_ = int(n[4:-1]), n[-1]
            s, c = h.get(order, (0.0, 0.0))
            h[order] = (s + v, c) if sc_ == "s" else (s, c + v)
    return h


def pitch_stats(h):
    peak = 0.0
    for j in range(720):
        psi = 2 * math.pi * j / 720
        peak = max(peak, abs(sum(s * math.sin(n * psi) + c * math.cos(n * psi) for n, (s, c) in h.items())))
    rms = math.sqrt(sum(0.5 * (s * s + c * c) for s, c in h.values()))
    return peak, rms


def run(bins, spec, objective, retrim, iterations):
    cmd = [os.path.join(bins, "hhcsim"), "hhc", CASE, "--mu", "0.3", "--aero", "unsteady", "--controller", "fixed-gain",
           "--iterations", str(iterations), "--objective", objective, "--json"]
    if spec != "hhc":
        cmd += ["--inputs", spec]
    if retrim:
        cmd += ["--retrim"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    shown = "hhcsim " + " ".join(cmd[1:]).replace(CASE, "cases/soft_inplane.toml")
    if p.returncode != 0:
        return shown, None, p.stderr.strip()
    return shown, json.loads(p.stdout), ""


def summarize(j):
    its = j["iterations"]
    names = j["inputs"]["names"] if "inputs" in j else ["theta_0s", "theta_0c", "theta_cs", "theta_cc", "theta_ss", "theta_sc"]
    z = [math.sqrt(sum(v * v for v in it["Z"])) for it in its]
    final = z[-1]
    conv = next(i for i, v in enumerate(z) if abs(v - final) <= 0.05 * z[0])
    peak, rms = pitch_stats(rotating_harmonics(names, its[-1]["theta_deg"]))
    root_key = "feathering_moment"  # blade-root torsion: the pitch-link load
    f0 = its[0]["root_loads"][root_key]["peak_to_peak_total"]
    f1 = its[-1]["root_loads"][root_key]["peak_to_peak_total"]
    out = {
        "Z_percent": 100 * final / z[0],
        "pp_percent": {k: j["final_percent_of_baseline"][k] for k in ("vertical_shear", "lateral_shear", "longitudinal_shear")},
        "converged_at": conv,
        "pitch_peak_deg": peak,
        "pitch_rms_deg": rms,
        "root_torsion_percent": 100 * f1 / f0,
        "root_torsion_key": root_key,
        "power_change_percent": j["power_change_percent"],
        "control_status": its[-1]["control_status"],
        "theta_final_deg": dict(zip(names, its[-1]["theta_deg"])),
        "Z_history_percent": [100 * v / z[0] for v in z],
    }
    if "trim" in its[-1] and "trim" in its[0]:
        out["trim_change_deg"] = {k: its[-1]["trim"][k] - its[0]["trim"][k] for k in ("theta0_deg", "theta1s_deg", "theta1c_deg")}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--iterations", type=int, default=6)
    ap.add_argument("--no-retrim", action="store_true")
    ap.add_argument("--only", help="run only this objective (shears | shears-moments)")
    ap.add_argument("--json")
    ap.add_argument("--markdown")
    ap.add_argument("--from-json", help="print the table of an earlier --json instead of running")
    a = ap.parse_args()
    rows = []
    if a.from_json:
        with open(a.from_json) as f:
            rows = json.load(f)
    for retrim in ([] if a.from_json else ([False] if a.no_retrim else [False, True])):
        for olabel, obj in OBJECTIVES:
            if a.only and obj != a.only:
                continue
            for clabel, spec in CONFIGS:
                cmd, j, err = run(a.bin, spec, obj, retrim, a.iterations)
                row = {"config": clabel, "inputs": spec, "objective": olabel, "retrim": retrim, "command": cmd}
                if j is None:
                    row["failure"] = err
                else:
                    row.update(summarize(j))
                rows.append(row)
                print(f"done: {cmd}", file=sys.stderr)
                if a.json:
                    with open(a.json, "w") as f:
                        json.dump(rows, f, indent=1)
    lines = ["| objective | inputs | re-trim | \\|Z\\| % | pp vt / lt / ln % | conv. it | peak pitch deg | rms pitch deg "
             "| root torsion pp % | power % | trim change deg (th0, th1s, th1c) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "failure" in r:
            lines.append(f"| {r['objective']} | {r['config']} | {'yes' if r['retrim'] else 'no'} | failed: {r['failure'][:80]} |||||||")
            continue
        pp = r["pp_percent"]
        tc = r.get("trim_change_deg")
        tcs = f"{tc['theta0_deg']:+.3f}, {tc['theta1s_deg']:+.3f}, {tc['theta1c_deg']:+.3f}" if tc else "-"
        lines.append(f"| {r['objective']} | {r['config']} | {'yes' if r['retrim'] else 'no'} | {r['Z_percent']:.1f} | "
                     f"{pp['vertical_shear']:.1f} / {pp['lateral_shear']:.1f} / {pp['longitudinal_shear']:.1f} | "
                     f"{r['converged_at']} | {r['pitch_peak_deg']:.3f} | {r['pitch_rms_deg']:.3f} | "
                     f"{r['root_torsion_percent']:.1f} | {r['power_change_percent']:+.2f} | {tcs} |")
    table = "\n".join(lines)
    print(table)
    print("\nCommands:")
    for r in rows:
        print("  " + r["command"])
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(table + "\n")
    if any("failure" in r for r in rows):
        sys.exit(3)


if __name__ == "__main__":
    main()
