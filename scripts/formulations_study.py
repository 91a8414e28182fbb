#!/usr/bin/env python3
"""Implicit vs ordered end to end (docs/ordering.md, "End to end"): runs
`hhc-verify formulations CASE --json` for each case, writes the JSON, a Markdown side-by-side table
and figures (N_b/rev peak-to-peak hub shears, trim and largest Floquet real part vs mu, per
formulation and aerodynamic model).

  python3 scripts/formulations_study.py --bin build/bin --out docs/figures/formulations \
      --cases soft_inplane hingeless_offset5 --mu 0.1 0.2 0.3 0.4

Also DIR/CASE_doc_tables.md: the two tables of docs/ordering.md section 6 in its compact form;
DIR/closed_loop.md: the HHC closed loop per formulation (with --closed-loop); DIR/study.json: every
case's result without the per-exponent lists and matrices (what the dossier reads, scripts/dossier.py
group "ord"; docs/formulations/ holds the committed one) with the run's command, date and commit. A point
that does not converge is listed as not converged; the
script exits 0 when every run produced its JSON (exit 0 or 3 of hhc-verify), 1 otherwise.
"""
import argparse
import json
import os
import subprocess
import sys

SHEARS = ["vertical_shear", "lateral_shear", "longitudinal_shear"]
MOMENTS = ["pitching_moment", "rolling_moment", "yawing_moment"]


def run_case(bin_dir, case, mu, aero, formulations, transfer, closed_loop=0, closed_loop_formulations=None):
    cmd = [os.path.join(bin_dir, "hhc-verify"), "formulations", case, "--json", "--mu"] + [str(m) for m in mu]
    cmd += ["--aero"] + aero + ["--formulations"] + formulations
    if transfer:
        cmd.append("--transfer")
    if closed_loop:
        cmd += ["--closed-loop", str(closed_loop)]
        if closed_loop_formulations:
            cmd += ["--closed-loop-formulations"] + closed_loop_formulations
    print("formulations_study: " + " ".join(cmd), file=sys.stderr)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
    if p.returncode not in (0, 3):
        raise RuntimeError(f"hhc-verify formulations exited {p.returncode} for {case}")
    return json.loads(p.stdout)


def pct(v):
    return "—" if v is None else f"{100 * v:+.1f}"


def table(result):
    """Markdown: one row per (aero, mu, formulation)."""
    cols = ["aero", "mu", "formulation", "theta0 deg", "theta1s deg", "theta1c deg", "max Re(Floquet) /rev"]
    cols += ["pp " + s.split("_")[0] for s in SHEARS + MOMENTS]
    cols += ["d vert %", "d lat %", "d long %", "d pitch %", "d roll %", "d yaw %", "d Re max"]
    has_T = any("transfer" in p for p in result["points"])
    if has_T:
        cols += ["d T %"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for p in result["points"]:
        row = [p["aero"], f"{p['mu']:g}", p["formulation"]]
        if not p["converged"]:
            row += [f"not converged ({p['diagnostics']['stage']})"] + [""] * (len(cols) - 4)
        else:
            t = p["trim"]
            row += [f"{t['theta0_deg']:.3f}", f"{t['theta1s_deg']:.3f}", f"{t['theta1c_deg']:.3f}",
                    f"{p['floquet_max_real']:.4f}"]
            row += [f"{p['hub_loads'][k]['peak_to_peak']:.3e}" for k in SHEARS + MOMENTS]
            d = p.get("relative_to_implicit")
            if d:
                row += [pct(d["hub_pp_relative"][k]) for k in SHEARS + MOMENTS]
                row += [f"{d['floquet_real_max_abs_difference']:.4f}"]
                if has_T:
                    row += [pct(d.get("T_relative"))]
            else:
                row += [""] * (7 + (1 if has_T else 0))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


# Attribution (docs/ordering.md "Attribution"): for a base formulation B and a variant V that is B
# with one part made exact (or, for the report's steps, done the consistent way), the share of B's
# difference to implicit that the part closes: 1 - m(V) / m(B), for each measure m below.
ATTRIBUTION = [
    # (base, variant, what the variant restores)
    ("ordered", "inertia-ordered", "aerodynamic loads exact (inertia ordered)"),
    ("ordered", "aero-ordered", "inertia loads exact (aero ordered)"),
    ("ordered-report", "inertia-ordered-report", "aerodynamic loads exact (inertia report-ordered)"),
    ("ordered-report", "aero-ordered-report", "inertia loads exact (aero report-ordered)"),
    ("ordered-report", "ordered", "the report's steps replaced by the consistent rule"),
    # The restore kernels (docs/ordering.md 6.5): the consistent ordered kernels with one group of
    # their dropped terms exact (`--loads ordered+GROUP`).
    ("ordered", "ordered+foreshortening", "inertia: foreshortening u, u*, u** exact"),
    ("ordered", "ordered+cg", "inertia: c.g. offset x_I exact"),
    ("ordered", "ordered+section-inertia", "inertia: section inertia I_m2, I_m3 exact"),
    ("ordered", "ordered+pitch-trig", "inertia: sin, cos theta_G exact"),
    ("ordered", "ordered+inertia-all", "inertia: the four groups exact"),
    ("ordered", "ordered+inertia-other", "inertia: the dropped terms of no group exact"),
    ("ordered", "ordered+drag", "aero: drag C_d0 exact"),
    ("ordered", "ordered+apparent-mass", "aero: apparent mass (k_nc) exact"),
    ("ordered", "ordered+incidence-trig", "aero: sin, cos (theta_G + phi) exact"),
    ("ordered", "ordered+torsion-trig", "aero: sin, cos phi of 4.13 exact"),
    ("ordered", "ordered+aero-all", "aero: the four groups exact"),
    ("ordered", "ordered+aero-other", "aero: the dropped terms of no group exact"),
    ("ordered", "ordered+all", "all eight groups exact (inertia-all and aero-all)"),
]
MEASURES = [
    ("Z", "N_b/rev shear vector", lambda d: d["Z_relative"]),
    ("pp", "largest |relative| pp of the 6 hub loads", lambda d: d["hub_pp_max_abs_relative"]),
    ("trim", "largest |trim angle change| (deg)",
     lambda d: max(abs(d["trim_deg"][k]) for k in ("theta0", "theta1s", "theta1c"))),
    ("alpha", "|shaft angle change| (deg)", lambda d: abs(d["trim_deg"]["alpha"])),
    ("Floquet", "largest |change of a tracked real part| (/rev)", lambda d: d["floquet_real_max_abs_difference"]),
    ("T", "||T - T_implicit|| / ||T_implicit||", lambda d: d.get("T_relative")),
    ("HHC", "relative change of the linear-optimal HHC command -T^+ Z0", lambda d: d.get("theta_opt_relative")),
]


def attribution(result):
    pts = {(p["aero"], p["mu"], p["formulation"]): p for p in result["points"]}
    cols = ["aero", "mu", "base", "restored"] + [f"share of {m[0]}" for m in MEASURES]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for aero in result["aero"]:
        for mu in result["mu"]:
            for base, var, what in ATTRIBUTION:
                b, v = pts.get((aero, mu, base)), pts.get((aero, mu, var))
                if not b or not v:
                    continue
                row = [aero, f"{mu:g}", base, what]
                if not (b["converged"] and v["converged"]) or "relative_to_implicit" not in b:
                    row += ["not converged"] + [""] * (len(MEASURES) - 1)
                else:
                    for _, _, m in MEASURES:
                        mb, mv = m(b["relative_to_implicit"]), m(v["relative_to_implicit"])
                        row.append("—" if mb is None or mv is None or mb == 0 else f"{100 * (1 - mv / mb):.0f} %")
                lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def doc_tables(result):
    """The two tables of docs/ordering.md section 6 (6.1 side by side, 6.2 attribution) in its compact
    form: DIR/doc_tables.md. Only formulations of the side-by-side table appear in 6.1."""
    def rel(v):
        return "—" if v is None else f"{100 * v:+.0f}%"
    cols = ["aero", "mu", "formulation", "theta0 / theta1s / theta1c / alpha (deg)", "max Re /rev",
            "pp vert / lat / long (/I_b)", "d pp vert / lat / long", "d pp pitch / roll / yaw", "d Re max (/rev)", "d T"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for p in result["points"]:
        if p["formulation"] not in ("implicit", "ordered", "ordered-report"):
            continue
        row = [p["aero"], f"{p['mu']:g}", p["formulation"]]
        if not p["converged"]:
            row += [f"not converged ({p['diagnostics']['stage']}; exit 3)"] + [""] * 6
        else:
            t, d = p["trim"], p.get("relative_to_implicit")
            row += [" / ".join(f"{t[k + '_deg']:.2f}" for k in ("theta0", "theta1s", "theta1c", "alpha")),
                    f"{p['floquet_max_real']:.4f}",
                    " / ".join(f"{p['hub_loads'][k]['peak_to_peak']:.2e}" for k in SHEARS)]
            if d and p["formulation"] != "implicit":
                row += [" / ".join(rel(d["hub_pp_relative"][k]) for k in g) for g in (SHEARS, MOMENTS)]
                row += [f"{d['floquet_real_max_abs_difference']:.4f}", rel(d.get("T_relative"))]
            else:
                row += [""] * 4
        lines.append("| " + " | ".join(row) + " |")
    pts = {(p["aero"], p["mu"], p["formulation"]): p for p in result["points"]}
    keep = [m for m in MEASURES if m[0] != "trim"]
    att = ["| aero | base | restored | " + " | ".join(m[0] for m in keep) + " |", "|" + "---|" * (3 + len(keep))]
    for aero in result["aero"]:
        for base, var, what in ATTRIBUTION:
            cells = [[] for _ in keep]
            for mu in result["mu"]:
                b, v = pts.get((aero, mu, base)), pts.get((aero, mu, var))
                ok = b and v and b["converged"] and v["converged"] and "relative_to_implicit" in b
                for i, (_, _, m) in enumerate(keep):
                    mb, mv = (m(b["relative_to_implicit"]), m(v["relative_to_implicit"])) if ok else (None, None)
                    cells[i].append("—" if mb is None or mv is None or mb == 0 else f"{100 * (1 - mv / mb):.0f}")
            if any(c != "—" for col in cells for c in col):
                att.append(f"| {aero} | {base} | {what} | " + " | ".join(" / ".join(c) for c in cells) + " |")
    mus = " / ".join(f"{m:g}" for m in result["mu"])
    return ("\n".join(lines) + "\n\nShare of the difference to implicit closed (percent, at mu " + mus + "):\n\n"
            + "\n".join(att) + "\n")


def restore_ranking(results, mu_min=0.2):
    """The ranking of the restore groups (docs/ordering.md 6.5): for every ordered+GROUP variant and
    measure, the median and the range of its share of the ordered formulation's difference to
    implicit over the cases, both aerodynamic models and mu >= mu_min; rows sorted by the median
    share of Z. Empty when no restore formulation was run."""
    keep = [m for m in MEASURES if m[0] != "trim"]
    rows = []
    for base, var, what in ATTRIBUTION:
        if not var.startswith("ordered+"):
            continue
        shares = {m[0]: [] for m in keep}
        for r in results:
            pts = {(p["aero"], p["mu"], p["formulation"]): p for p in r["points"]}
            for aero in r["aero"]:
                for mu in r["mu"]:
                    if mu < mu_min - 1e-12:
                        continue
                    b, v = pts.get((aero, mu, base)), pts.get((aero, mu, var))
                    if not (b and v and b["converged"] and v["converged"] and "relative_to_implicit" in b):
                        continue
                    for name, _, m in keep:
                        mb, mv = m(b["relative_to_implicit"]), m(v["relative_to_implicit"])
                        if mb is not None and mv is not None and mb != 0:
                            shares[name].append(100 * (1 - mv / mb))
        if not shares["Z"]:
            continue
        rows.append((var, what, shares))
    if not rows:
        return ""
    med = lambda v: sorted(v)[len(v) // 2] if len(v) % 2 else 0.5 * sum(sorted(v)[len(v) // 2 - 1:len(v) // 2 + 1])
    rows.sort(key=lambda r: -med(r[2]["Z"]))
    lines = ["| --loads | restored | " + " | ".join(f"{m[0]}: median (range)" for m in keep) + " |",
             "|" + "---|" * (2 + len(keep))]
    for var, what, sh in rows:
        cells = [f"{med(v):.0f} ({min(v):.0f} .. {max(v):.0f})" if v else "—" for v in (sh[m[0]] for m in keep)]
        lines.append(f"| `{var}` | {what} | " + " | ".join(cells) + " |")
    n = max(len(r[2]["Z"]) for r in rows)
    return (f"Share (percent) of the ordered formulation's difference to implicit closed, over {n} points "
            f"(cases x aerodynamic models x mu >= {mu_min:g}):\n\n" + "\n".join(lines) + "\n")


def compact(result):
    """The result without what the tables do not read (Floquet lists, T, Z0, the loop's command
    history): per point the trim, the largest Floquet real part, the six peak-to-peak hub loads, the
    scalar differences to implicit and the closed loop's scalars."""
    pts = []
    for p in result["points"]:
        q = {k: p[k] for k in ("aero", "mu", "formulation", "converged")}
        if not p["converged"]:
            q["diagnostics"] = {"stage": p["diagnostics"]["stage"]}
            pts.append(q)
            continue
        q["trim"] = p["trim"]
        q["floquet_max_real"] = p["floquet_max_real"]
        q["hub_loads"] = {k: {"peak_to_peak": v["peak_to_peak"]} for k, v in p["hub_loads"].items()}
        if "transfer" in p:
            q["transfer"] = {"residual_opt": p["transfer"]["residual_opt"]}
        if "closed_loop" in p:
            q["closed_loop"] = {k: v for k, v in p["closed_loop"].items() if k not in ("theta_deg", "control_status")}
        if "relative_to_implicit" in p:
            q["relative_to_implicit"] = {k: v for k, v in p["relative_to_implicit"].items() if k != "floquet"}
        pts.append(q)
    keep = {k: result[k] for k in ("case", "mu", "aero", "formulations", "transfer") if k in result}
    if "closed_loop" in result:
        keep["closed_loop"] = result["closed_loop"]
    keep["points"] = pts
    return keep


def closed_loop_table(result):
    """Markdown: the HHC closed loop per formulation (points with closed_loop)."""
    lines = ["| aero | mu | formulation | |Z|/|Z0| after N (settled) | d vs implicit | final command |theta| (deg) | "
             "d command (rel.) | d initial T (rel.) | its command on the implicit plant: |Z|/|Z0| |",
             "|---|---|---|---|---|---|---|---|---|"]
    for p in result["points"]:
        if "closed_loop" not in p and p["converged"]:
            continue
        row = [p["aero"], f"{p['mu']:g}", p["formulation"]]
        if not p["converged"]:
            if p["diagnostics"]["stage"] != "closed loop" and p["formulation"] not in result.get("closed_loop", {}).get(
                    "formulations", []):
                continue
            lines.append("| " + " | ".join(row + [f"not converged ({p['diagnostics']['stage']})"] + [""] * 5) + " |")
            continue
        c = p["closed_loop"]
        d = p.get("relative_to_implicit", {}).get("closed_loop")
        row += [f"{c['final_ratio']:.1e} after {c['iterations']} ({'yes' if c['settled'] else 'no'})"]
        if d and p["formulation"] != "implicit":
            oi = c.get("on_implicit_ratio")
            row += [f"{d['final_ratio_difference']:+.1e}", f"{c['theta_final_norm_deg']:.3f}",
                    f"{100 * d['theta_final_relative']:.0f} %", f"{100 * d['T_initial_relative']:.0f} %",
                    "—" if oi is None else f"{oi:.2f}"]
        else:
            row += ["", f"{c['theta_final_norm_deg']:.3f}", "", "", ""]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def figures(result, name, out):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("formulations_study: matplotlib not installed: no figures", file=sys.stderr)
        return []
    files = []
    aeros = result["aero"]
    forms = result["formulations"]
    fig, axes = plt.subplots(len(aeros), 4, figsize=(16, 3.6 * len(aeros)), squeeze=False)
    for i, aero in enumerate(aeros):
        for f in forms:
            pts = [p for p in result["points"] if p["aero"] == aero and p["formulation"] == f and p["converged"]]
            mu = [p["mu"] for p in pts]
            for j, k in enumerate(SHEARS):
                axes[i][j].semilogy(mu, [p["hub_loads"][k]["peak_to_peak"] for p in pts], "o-", label=f)
                axes[i][j].set_title(f"{aero}: N_b/rev pp {k.replace('_', ' ')} / I_b", fontsize=9)
            axes[i][3].plot(mu, [p["floquet_max_real"] for p in pts], "o-", label=f)
            axes[i][3].set_title(f"{aero}: largest Floquet real part (/rev)", fontsize=9)
        for ax in axes[i]:
            ax.set_xlabel("mu")
            ax.grid(True, alpha=0.3)
        axes[i][0].legend(fontsize=8)
    fig.suptitle(f"{name}: implicit vs ordered formulations (hhc-verify formulations)")
    fig.tight_layout()
    path = os.path.join(out, f"{name}.png")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    files.append(path)
    return files


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--out", required=True)
    ap.add_argument("--cases", nargs="+", default=["soft_inplane", "hingeless_offset5"])
    ap.add_argument("--mu", nargs="+", type=float, default=[0.1, 0.2, 0.3, 0.4])
    ap.add_argument("--aero", nargs="+", default=["quasisteady", "unsteady"])
    ap.add_argument("--formulations", nargs="+", default=["implicit", "ordered", "ordered-report"])
    ap.add_argument("--transfer", action="store_true", help="also T (exact) and the linear-optimal HHC input")
    ap.add_argument("--closed-loop", type=int, default=0,
                    help="also the HHC closed loop per formulation, N iterations (deterministic global controller)")
    ap.add_argument("--closed-loop-formulations", nargs="+",
                    help="the formulations that run the closed loop (default: all)")
    ap.add_argument("--no-plots", action="store_true")
    ap.add_argument("--from-json", action="store_true",
                    help="re-render the tables and figures from the JSON already in --out (no runs)")
    ap.add_argument("--study-json", help="write the compact study.json (all cases) to this file "
                    "(default DIR/study.json)")
    ap.add_argument("--commit", help="with --from-json: the commit the runs were made on (default: git HEAD)")
    ap.add_argument("--date", help="with --from-json: the date of the runs (default: DIR/CASE.json's time)")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    os.makedirs(a.out, exist_ok=True)
    ok = True
    md = []
    results = []
    for name in a.cases:
        case = name if name.endswith(".toml") else os.path.join(root, "cases", name + ".toml")
        stem = os.path.splitext(os.path.basename(case))[0]
        try:
            if a.from_json:
                with open(os.path.join(a.out, f"{stem}.json")) as f:
                    r = json.load(f)
            else:
                r = run_case(a.bin, case, a.mu, a.aero, a.formulations, a.transfer, a.closed_loop,
                             a.closed_loop_formulations)
        except (RuntimeError, json.JSONDecodeError, OSError) as e:
            print(f"formulations_study: {e}", file=sys.stderr)
            ok = False
            continue
        r["case"] = os.path.relpath(case, root)
        results.append(r)
        with open(os.path.join(a.out, f"{stem}.json"), "w") as f:
            json.dump(r, f, indent=1)
        md.append(f"### {stem}\n\n" + table(r))
        with open(os.path.join(a.out, f"{stem}_doc_tables.md"), "w") as f:
            f.write(doc_tables(r))
        if any(v in r["formulations"] for _, v, _ in ATTRIBUTION if v != "ordered"):
            md.append(f"#### {stem}: attribution\n\n" + attribution(r))
        if not a.no_plots:
            figures(r, stem, a.out)
    cl = [f"### {r['case']}\n\n" + closed_loop_table(r) for r in results if "closed_loop" in r]
    if cl:
        with open(os.path.join(a.out, "closed_loop.md"), "w") as f:
            f.write("\n".join(cl))
        md += ["### HHC closed loop per formulation\n\n" + "\n".join(cl)]
    commit = a.commit
    if not commit:
        g = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"], stdout=subprocess.PIPE, text=True)
        commit = g.stdout.strip() if g.returncode == 0 else "unknown"
    date = a.date
    if not date:
        import time
        t = os.path.getmtime(os.path.join(a.out, f"{os.path.splitext(os.path.basename(results[0]['case']))[0]}.json")) \
            if results else time.time()
        date = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(t))
    cmd = ["python3 scripts/formulations_study.py --bin BIN --out DIR --cases"] + a.cases + ["--mu"]
    cmd += [f"{m:g}" for m in a.mu] + ["--aero"] + a.aero + (["--transfer"] if a.transfer else [])
    if a.closed_loop:
        cmd += ["--closed-loop", str(a.closed_loop)]
        if a.closed_loop_formulations:
            cmd += ["--closed-loop-formulations"] + a.closed_loop_formulations
    cmd += ["--formulations"] + a.formulations
    study = {"meta": {"command": " ".join(cmd), "date": date, "commit": commit},
             "results": [compact(r) for r in results]}
    with open(a.study_json or os.path.join(a.out, "study.json"), "w") as f:
        json.dump(study, f, indent=0, sort_keys=False)
        f.write("\n")
    rk = restore_ranking(results)
    if rk:
        with open(os.path.join(a.out, "restore_ranking.md"), "w") as f:
            f.write(rk)
        md.append("### restore kernels: ranking (docs/ordering.md 6.5)\n\n" + rk)
    with open(os.path.join(a.out, "table.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
