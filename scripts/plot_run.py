#!/usr/bin/python3
"""Figures of `hhcsim run CASE --out DIR`: reads DIR/trim.csv, DIR/response.csv, DIR/floquet.csv.

Usage: /usr/bin/python3 scripts/plot_run.py DIR

Writes (each through a temporary name, renamed when complete):
  DIR/trim.png       theta0, theta1s, theta1c (deg), lambda, alpha (deg) vs mu, full and flap trim
  DIR/stability.png  Floquet real parts (per rev) vs mu, one series per generalized coordinate
  DIR/stability_map.png  the stability map (DIR/stability_map.csv): damping (real part) and frequency
                     (imaginary part, per rev) vs mu, one colour per tracked structural branch, one
                     line style per analysis (quasisteady, unsteady full, unsteady frozen H)
  DIR/hubloads.png   N_b/rev peak-to-peak of the six hub loads (/ I_b), C_T and C_P vs mu
  DIR/hub_history.png  hub-load time history at the HHC advance ratio (DIR/hub_history.csv): the six fixed-frame
                     hub loads and the rotating root loads of one blade vs psi, per aerodynamic model
  DIR/phase.png      peak-to-peak shears (% of baseline) vs HHC phase, per channel (section 8.2)
  DIR/linearity.png  N_b/rev shear harmonics vs theta_cc from -1/3 to 3 deg (section 8.3)
  DIR/loops.png      closed loops: shears (% of baseline) and HHC angles vs iteration (chapter IX)
  DIR/formulations.png  only when DIR/formulations.json exists (hhcsim run --formulations): per
                     aerodynamic model and advance ratio, the N_b/rev peak-to-peak hub shears of each
                     formulation and its HHC closed loop |Z|/|Z0| vs iteration (docs/ordering.md 6)
Points that did not converge (converged = false) are left out. Exit 4 when matplotlib is missing.
"""
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("plot_run.py: matplotlib is not installed for " + sys.executable + "\n")
    sys.exit(4)

HUB = ["vertical_shear", "lateral_shear", "longitudinal_shear", "pitching_moment", "rolling_moment", "yawing_moment"]


def rows(folder, name):
    with open(os.path.join(folder, name), newline="") as f:
        return [r for r in csv.DictReader(f) if r.get("converged", "true") == "true"]


def series(rs, keys):
    """Group rows by the values of `keys`, sorted by mu."""
    out = {}
    for r in rs:
        out.setdefault(tuple(r[k] for k in keys), []).append(r)
    return {k: sorted(v, key=lambda r: float(r["mu"])) for k, v in sorted(out.items())}


def save(fig, folder, name):
    path = os.path.join(folder, name)
    tmp = path + ".tmp.%d" % os.getpid()
    fig.tight_layout()
    fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    os.replace(tmp, path)
    sys.stderr.write("plot_run.py: wrote " + path + "\n")


def plot_trim(folder):
    rs = rows(folder, "trim.csv")
    fig, ax = plt.subplots(2, 3, figsize=(13, 7))
    cols = [("theta0_deg", "theta0 (deg)"), ("theta1s_deg", "theta1s (deg)"), ("theta1c_deg", "theta1c (deg)"),
            ("lambda", "lambda"), ("alpha_deg", "alpha (deg)")]
    for (method, aero), s in series(rs, ["method", "aero"]).items():
        mu = [float(r["mu"]) for r in s]
        for a, (c, label) in zip(ax.flat, cols):
            a.plot(mu, [float(r[c]) for r in s], marker="o", label=f"{method} trim ({aero})")
            a.set_ylabel(label)
    ax.flat[5].axis("off")
    for a in list(ax.flat)[:5]:
        a.set_xlabel("mu")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    save(fig, folder, "trim.png")


def plot_stability(folder):
    rs = rows(folder, "response.csv")
    modes = [c for c in (rs[0].keys() if rs else []) if c.startswith("floquet_max_real_mode")]
    groups = series(rs, ["aero"])
    fig, ax = plt.subplots(1, max(1, len(groups)), figsize=(6 * max(1, len(groups)), 4.5), squeeze=False)
    for a, ((aero,), s) in zip(ax[0], groups.items()):
        for c in modes:
            pts = [(float(r["mu"]), float(r[c])) for r in s if r[c] != ""]
            if pts:
                a.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label="mode " + c.rsplit("mode", 1)[1])
        a.axhline(0.0, color="k", lw=0.8)
        a.set_title(f"Floquet: largest real part per dominant mode ({aero})")
        a.set_xlabel("mu")
        a.set_ylabel("real part (per rev)")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    save(fig, folder, "stability.png")


# Line style per analysis of the stability map (aero, linearization).
MAP_STYLES = {("quasisteady", "none"): ("-", "o", "quasisteady"),
              ("unsteady", "full"): ("--", "s", "unsteady, full"),
              ("unsteady", "frozen-H"): (":", "^", "unsteady, frozen H")}


def plot_stability_map(folder):
    path = os.path.join(folder, "stability_map.csv")
    if not os.path.exists(path):
        return
    rs = rows(folder, "stability_map.csv")
    branches = []
    for r in rs:
        if r["branch"] not in branches:
            branches.append(r["branch"])
    colour = {b: "C%d" % (i % 10) for i, b in enumerate(branches)}
    fig, ax = plt.subplots(1, 2, figsize=(14, 5.5))
    for (aero, lin, branch), s in series(rs, ["aero", "linearization", "branch"]).items():
        ls, mk, name = MAP_STYLES.get((aero, lin), ("-.", "x", f"{aero}, {lin}"))
        mu = [float(r["mu"]) for r in s]
        for a, col in zip(ax, ["real", "imag"]):
            a.plot(mu, [float(r[col]) for r in s], ls=ls, marker=mk, ms=4, color=colour[branch], label=f"{branch} ({name})")
    ax[0].axhline(0.0, color="k", lw=0.8)
    ax[0].set_ylabel("real part (per rev): damping, > 0 unstable")
    ax[1].set_ylabel("imaginary part (per rev): frequency")
    for a in ax:
        a.set_xlabel("mu")
        a.grid(True, alpha=0.3)
    ax[1].legend(fontsize=6, ncol=2)
    fig.suptitle("Stability map: structural branches tracked over mu (- quasisteady, -- unsteady full, : unsteady frozen H)")
    save(fig, folder, "stability_map.png")


def plot_hubloads(folder):
    rs = rows(folder, "response.csv")
    fig, ax = plt.subplots(2, 4, figsize=(16, 7))
    for (aero,), s in series(rs, ["aero"]).items():
        mu = [float(r["mu"]) for r in s]
        for a, c in zip(ax.flat, ["pp_" + h for h in HUB] + ["CT", "CP"]):
            a.plot(mu, [float(r[c]) for r in s], marker="o", label=aero)
            a.set_title(c.replace("pp_", "N_b/rev peak-to-peak: ").replace("_", " "), fontsize=9)
    for a in ax.flat:
        a.set_xlabel("mu")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    save(fig, folder, "hubloads.png")


ROOT = ["axial_shear", "chordwise_shear", "vertical_shear", "feathering_moment", "flapping_moment", "lagging_moment"]


def plot_hub_history(folder):
    path = os.path.join(folder, "hub_history.csv")
    if not os.path.exists(path):
        return
    rs = rows(folder, "hub_history.csv")
    if not rs:
        return
    fig, ax = plt.subplots(2, 3, figsize=(14, 7), sharex=True)
    for aero, ls in zip(sorted({r["aero"] for r in rs}), ["-", "--"]):
        s = [r for r in rs if r["aero"] == aero]
        ps = [float(r["psi_deg"]) for r in s]
        for k in range(3):
            a = ax[0, k]
            for name, col in ((HUB[k], "C0"), (HUB[k + 3], "C1")):
                a.plot(ps, [float(r["hub_" + name]) for r in s], ls, color=col, label=f"{name.replace('_', ' ')} ({aero})")
            a.set_title(f"hub: {HUB[k].replace('_', ' ')}, {HUB[k + 3].replace('_', ' ')}", fontsize=9)
            b = ax[1, k]
            for name, col in ((ROOT[k], "C2"), (ROOT[k + 3], "C3")):
                b.plot(ps, [float(r["root_" + name]) for r in s], ls, color=col, label=f"{name.replace('_', ' ')} ({aero})")
            b.set_title(f"blade root (rotating): {ROOT[k].replace('_', ' ')}, {ROOT[k + 3].replace('_', ' ')}", fontsize=9)
            b.set_xlabel("psi (deg) of the reference blade")
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=6)
        a.set_xticks([0, 90, 180, 270, 360])
    ax[0, 0].set_ylabel("hub load / I_b (Eqn 5.59)")
    ax[1, 0].set_ylabel("root load / I_b")
    fig.suptitle("Hub-load time history, trimmed, at the HHC advance ratio")
    save(fig, folder, "hub_history.png")


def plot_phase(folder):
    rs = rows(folder, "phase.csv")
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2), sharey=True)
    # Channels by harmonic; the report's labels: sin psi "lateral", cos psi "longitudinal" (docs/hhc.md).
    channels = {"0": "collective theta_0", "c": "cos psi theta_c (report: longitudinal)",
                "s": "sin psi theta_s (report: lateral)"}
    for a, (ch, name) in zip(ax, channels.items()):
        for aero in sorted({r["aero"] for r in rs}):
            s = [r for r in rs if r["channel"] == ch and r["aero"] == aero]
            ph = [float(r["phase_deg"]) for r in s]
            for h, ls in zip(HUB[:3], ["-", "--", ":"]):
                a.plot(ph, [float(r["pct_" + h]) for r in s], ls, marker="o", label=f"{h.replace('_', ' ')} ({aero})")
        a.axhline(100.0, color="k", lw=0.8)
        a.set_title(f"1/3 deg sin(4 psi - phi), {name} channel", fontsize=9)
        a.set_xlabel("HHC phase phi (deg), printed convention")
        a.set_xticks([0, 90, 180, 270, 360])
        a.grid(True, alpha=0.3)
    ax[0].set_ylabel("N_b/rev peak-to-peak, % of baseline")
    ax[0].legend(fontsize=7)
    save(fig, folder, "phase.png")


def plot_linearity(folder):
    rs = rows(folder, "linearity.csv")
    names = ["s_vt_s4", "s_vt_c4", "s_lt_s4", "s_lt_c4", "s_ln_s4", "s_ln_c4"]
    fig, ax = plt.subplots(2, 3, figsize=(13, 6.5))
    for aero in sorted({r["aero"] for r in rs}):
        s = [r for r in rs if r["aero"] == aero]
        x = [float(r["theta_cc_deg"]) for r in s]
        for a, n in zip(ax.T.flat, names):
            a.plot(x, [float(r[n]) for r in s], marker="o", label=aero)
            a.set_title(n + " (/ I_b)", fontsize=9)
    for a in ax.flat:
        a.set_xlabel("theta_cc (deg)")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    save(fig, folder, "linearity.png")


def plot_loops(folder):
    rs = rows(folder, "loops.csv")
    loops = {}
    for r in rs:
        loops.setdefault((r["aero"], r["controller"]), []).append(r)
    try:
        import json
        with open(os.path.join(folder, "hhc.json")) as f:
            h = json.load(f)
        if h.get("converged"):
            cl = h["closed_loop"]
            base = cl["iterations"][0]["peak_to_peak"]
            key = (h["aero"], cl["controller"] + " " + cl["mode"])
            loops[key] = [dict({"iteration": str(e["index"])},
                               **{"pct_" + k: str(100.0 * e["peak_to_peak"][k] / base[k]) for k in HUB},
                               **{n: str(v) for n, v in zip(["theta_0s", "theta_0c", "theta_cs", "theta_cc",
                                                             "theta_ss", "theta_sc"], e["theta_deg"])})
                          for e in cl["iterations"]]
    except (OSError, KeyError, ValueError):
        pass
    fig, ax = plt.subplots(1, 4, figsize=(17, 4.2))
    for (aero, ctl), s in sorted(loops.items()):
        it = [int(r["iteration"]) for r in s]
        for a, h in zip(ax[:3], HUB[:3]):
            a.semilogy(it, [max(float(r["pct_" + h]), 1e-6) for r in s], marker="o", label=f"{ctl} ({aero})")
            a.set_title(h.replace("_", " ") + ": peak-to-peak, % of baseline", fontsize=9)
        ax[3].plot(it, [max(abs(float(r[n])) for n in ["theta_0s", "theta_0c", "theta_cs", "theta_cc", "theta_ss",
                                                         "theta_sc"]) for r in s], marker="o", label=f"{ctl} ({aero})")
    ax[3].set_title("largest HHC harmonic (deg)", fontsize=9)
    for a in ax:
        a.set_xlabel("iteration")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    save(fig, folder, "loops.png")


def plot_formulations(folder):
    path = os.path.join(folder, "formulations.json")
    if not os.path.exists(path):
        return
    import json
    with open(path) as f:
        r = json.load(f)
    conds = [(a, m) for a in r["aero"] for m in r["mu"]]
    forms = r["formulations"]
    fig, axes = plt.subplots(len(conds), 2, figsize=(11, 3.4 * len(conds)), squeeze=False)
    shears = HUB[:3]
    for i, (aero, mu) in enumerate(conds):
        pts = {p["formulation"]: p for p in r["points"] if p["aero"] == aero and p["mu"] == mu}
        ax = axes[i][0]
        w = 0.8 / max(1, len(forms))
        for k, f in enumerate(forms):
            p = pts.get(f)
            if not p or not p["converged"]:
                continue
            ax.bar([j + k * w for j in range(3)], [p["hub_loads"][s]["peak_to_peak"] for s in shears], w, label=f)
        ax.set_xticks([j + 0.4 - w / 2 for j in range(3)])
        ax.set_xticklabels([s.replace("_", " ") for s in shears])
        ax.set_ylabel("N_b/rev peak-to-peak / I_b")
        ax.set_title(f"{aero}, mu {mu:g}: hub shears per formulation", fontsize=9)
        ax.legend(fontsize=7)
        ax = axes[i][1]
        for f in forms:
            p = pts.get(f)
            if p and p["converged"] and "closed_loop" in p:
                z = p["closed_loop"]["Z_ratio"]
                ax.semilogy(range(len(z)), [max(v, 1e-6) for v in z], "o-", label=f)
        ax.set_xlabel("HHC iteration")
        ax.set_ylabel("|Z| / |Z0|")
        ax.set_title(f"{aero}, mu {mu:g}: deterministic global closed loop", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    save(fig, folder, "formulations.png")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    folder = sys.argv[1]
    plot_trim(folder)
    plot_stability(folder)
    plot_stability_map(folder)
    plot_hubloads(folder)
    plot_hub_history(folder)
    plot_phase(folder)
    plot_linearity(folder)
    plot_loops(folder)
    plot_formulations(folder)


if __name__ == "__main__":
    main()
