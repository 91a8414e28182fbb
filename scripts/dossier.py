#!/usr/bin/python3
"""Generate docs/validation.md (the validation dossier) and its figures from runs of our tools.

Usage: /usr/bin/python3 scripts/dossier.py --bin build/bin --out docs [--quick] [--work DIR] [--jobs N]

--jobs N (default: os.cpu_count()) runs N of the independent commands at once (a thread pool, each
command its own process); their results are kept in one fixed order, so docs/validation.md and the
figures are the same for every N apart from the timings (meta.elapsed, meta.date). `hhcsim run`
inside it uses its own default --jobs.

Runs hhcsim (modes, response, trim, run, hhc-open, hhc) and hhc-verify with --json, and, when they
are built in --bin, the gtest binaries that carry the external checks (with --gtest_filter). Fills
docs/validation.md.in: a placeholder {{group.name}} is replaced by a value computed from those
runs; report values come from scripts/dossier_report_values.json (transcribed, with their section).
Figures (PNG) go to OUT/figures/dossier/. Every number in the output comes from this run.

--quick runs a small subset (modes, the two transfer matrices, the cheap hhc-verify checks) and
fills the placeholders of the studies it skips with "(not run: --quick)"; it is what the ctest
tests/cli/dossier.cmake runs. The full run is labelled "long".

--reuse (development only) rebuilds the document from the runs saved in --work/results.json by an
earlier run, without running anything; the committed dossier is always from a fresh full run.

Exit codes: 0 written; 1 a placeholder without a value or an unknown one, or a failed write;
2 bad arguments or a missing binary/template; 4 matplotlib missing; 3 a study failed (non-converged studies are reported
in the dossier as such, the dossier is still written, and the exit code is 3).
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.stderr.write("dossier.py: matplotlib is not installed for " + sys.executable + "\n")
    sys.exit(4)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHEARS = ["vertical_shear", "lateral_shear", "longitudinal_shear"]
MOMENTS = ["pitching_moment", "rolling_moment", "yawing_moment"]
LOADS = SHEARS + MOMENTS
QUICK_MARK = "(not run: --quick)"
QUICK_GROUPS = {"meta", "modes", "ch8t", "ext"}


def case(name):
    return os.path.join("cases", name + ".toml")


# --------------------------------------------------------------------------------------------
# Jobs
# --------------------------------------------------------------------------------------------
class Jobs:
    def __init__(self, bindir, work):
        self.bindir, self.work = bindir, work
        self.jobs, self.res, self.may_fail = {}, {}, set()

    def add(self, name, tool, args, csv=None, parse_json=True, may_fail=False):
        """may_fail: a non-zero exit is a result of the study (e.g. exit 3, no periodic solution),
        reported in the dossier, not a failure of the dossier."""
        argv = [os.path.join(self.bindir, tool)] + args
        if csv:
            argv += ["--csv", os.path.join(self.work, csv)]
        self.jobs[name] = (argv, parse_json)
        if may_fail:
            self.may_fail.add(name)

    def csv(self, name):
        return os.path.join(self.work, name)

    def _run(self, name):
        argv, pj = self.jobs[name]
        t0 = time.time()
        p = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
        r = {"rc": p.returncode, "time": time.time() - t0, "argv": argv, "stderr": p.stderr[-2000:],
             "stdout": p.stdout}
        if pj and p.returncode == 0:
            try:
                r["json"] = json.loads(p.stdout)
            except json.JSONDecodeError as e:
                r["rc"] = 1
                r["stderr"] += f"\ndossier.py: output is not JSON: {e}"
        elif pj and p.returncode == 3:  # converged false: keep the diagnostics (J.failure), never as a result
            try:
                r["failure"] = json.loads(p.stdout).get("diagnostics", {}).get("failure", "")
            except (json.JSONDecodeError, AttributeError):
                pass
        return name, r

    def run_all(self, nproc):
        """Every command, nproc at a time (each its own process; they share nothing but the
        read-only case files and write only their own --csv / --out under the work folder). The
        results are stored in one fixed order whatever the order they finish in, so the dossier is
        the same for every nproc apart from its timings; progress lines come as commands finish."""
        # longest first: a rough order by tool
        order = sorted(self.jobs, key=lambda n: 0 if ("consistency" in n or "phase" in n or n.startswith("run")) else 1)
        done = {}
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, nproc)) as ex:
            futures = [ex.submit(self._run, n) for n in order]
            for k, fut in enumerate(concurrent.futures.as_completed(futures), 1):
                name, r = fut.result()
                done[name] = r
                tag = "ok" if r["rc"] == 0 else f"exit {r['rc']}"
                sys.stderr.write(f"dossier.py: [{k}/{len(order)}] {name}: {tag} ({r['time']:.1f} s)\n")
        for name in order:
            self.res[name] = done[name]

    def ok(self, name):
        return name in self.res and self.res[name]["rc"] == 0

    def j(self, name):
        r = self.res.get(name)
        return r.get("json") if r else None

    def failure(self, name):
        """The diagnostics' failure text of a run that exited 3 ('' otherwise)."""
        r = self.res.get(name)
        return r.get("failure", "") if r else ""


# --------------------------------------------------------------------------------------------
# Small helpers
# --------------------------------------------------------------------------------------------
def f(x, d=3):
    if x is None:
        return "n/a"
    if isinstance(x, str):
        return x
    if x != 0 and (abs(x) < 10 ** (-d) or abs(x) >= 1e5):
        return f"{x:.{max(d - 1, 1)}e}"
    return f"{x:.{d}f}"


def g(x, s=3):
    """s significant digits."""
    if x is None:
        return "n/a"
    if x == 0:
        return "0"
    return f"{x:.{s}g}"


def pct(x, d=1):
    return "n/a" if x is None else f"{x:+.{d}f} %"


def vacuum_names(modes_json):
    """{coordinate index: name} of the case's vacuum modes: lag1, flap1, torsion1, flap2, ... in
    the order of the coordinates (by frequency)."""
    count, out = {}, {}
    for m in sorted(modes_json["modes"], key=lambda m: m["index"]):
        d = m["dominant"]
        count[d] = count.get(d, 0) + 1
        out[m["index"]] = f"{d}{count[d]}"
    return out


def named_reals(floquet, vac):
    """mode name -> largest real part among the exponents the solver labels with that coordinate
    (the coordinate with the largest stiffness-weighted amplitude in the eigenvector,
    docs/response.md section 5; a coupled exponent can carry another mode's label)."""
    out = {}
    for e in floquet:
        name = vac.get(e["mode"], f"mode{e['mode']}")
        if name not in out or e["real"] > out[name]:
            out[name] = e["real"]
    return out


def pp(hl, load):
    return hl[load]["peak_to_peak"]


def tip_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    psi = [float(r["psi_deg"]) for r in rows]
    return psi, {k: [float(r[k]) for r in rows] for k in ("flap_w", "lag_v", "torsion_phi")}


def harmonic_amp(psi_deg, y, n):
    """amplitude of the n/rev harmonic of samples on [0, 360) (uniform)."""
    pts = [(p, v) for p, v in zip(psi_deg, y) if p < 360.0 - 1e-9]
    N = len(pts)
    c = sum(v * math.cos(n * math.radians(p)) for p, v in pts) * 2 / N
    s = sum(v * math.sin(n * math.radians(p)) for p, v in pts) * 2 / N
    return math.hypot(c, s)


def save(fig, path, produced):
    tmp = path + ".tmp.%d.png" % os.getpid()
    fig.tight_layout()
    fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)
    os.replace(tmp, path)
    produced.append(os.path.basename(path))


def blocks(T):
    """2x2 blocks (rows shears, columns channels): (|rotation|, |reflection|)."""
    out = []
    for i in range(3):
        row = []
        for k in range(3):
            a, b = T[2 * i][2 * k], T[2 * i][2 * k + 1]
            c, d = T[2 * i + 1][2 * k], T[2 * i + 1][2 * k + 1]
            p, q = (a + d) / 2, (b - c) / 2
            r, s = (a - d) / 2, (b + c) / 2
            row.append((math.hypot(p, q) * math.sqrt(2), math.hypot(r, s) * math.sqrt(2)))
        out.append(row)
    return out


def block_mag(T, i, k):
    """Frobenius norm / sqrt 2 of block (i, k): the gain magnitude of a pure rotation or reflection."""
    e = [T[2 * i + a][2 * k + b] for a in range(2) for b in range(2)]
    return math.sqrt(sum(x * x for x in e) / 2)


def matrix_md(T, d=6):
    return "\n".join("    " + " ".join(f"{x:+.{d}f}" for x in row) for row in T)


def max_theta(iters):
    return max(max(abs(x) for x in it["theta_deg"]) for it in iters)


def shear_pct(iters, k, load):
    b = pp(iters[0]["hub_loads"], load)
    return 100 * pp(iters[k]["hub_loads"], load) / b


def load_ratio(iters, k, load):
    return pp(iters[k]["hub_loads"], load) / pp(iters[0]["hub_loads"], load)


def floquet_change(iters, vac):
    """per mode name: (min, max) over iterations >= 1 of the damping change in % of baseline,
    positive = more stable: 100 (Re_0 - Re_i) / |Re_0|."""
    base = named_reals(iters[0]["floquet"], vac)
    out = {}
    for it in iters[1:]:
        cur = named_reals(it["floquet"], vac)
        for nm, re0 in base.items():
            if nm in cur and re0 != 0:
                ch = 100 * (re0 - cur[nm]) / abs(re0)
                lo, hi = out.get(nm, (ch, ch))
                out[nm] = (min(lo, ch), max(hi, ch))
    return out


def arcs(phases, step):
    """contiguous arcs of a sorted list of phases in [0, 360] (360 = 0), as 'a-b' strings."""
    ph = sorted(set(p % 360 for p in phases))
    if not ph:
        return "none"
    groups, cur = [], [ph[0]]
    for p in ph[1:]:
        if p - cur[-1] <= step + 1e-9:
            cur.append(p)
        else:
            groups.append(cur)
            cur = [p]
    groups.append(cur)
    wrap = len(groups) > 1 and groups[0][0] == 0 and 360 - groups[-1][-1] <= step + 1e-9
    if wrap:
        groups[0] = groups[-1] + [p + 360 for p in groups[0]]
        groups.pop()
    return ", ".join(f"{g_[0]:.0f}-{g_[-1]:.0f} deg" if len(g_) > 1 else f"{g_[0]:.0f} deg" for g_ in groups)


# --------------------------------------------------------------------------------------------
# Study definitions
# --------------------------------------------------------------------------------------------
MU_SWEEP = [0.0, 0.1, 0.2, 0.3, 0.4]
MU_TS = [0.30, 0.35, 0.40, 0.42, 0.44, 0.45, 0.46, 0.47, 0.48, 0.50]
MODE_CASES = ["soft_inplane", "stiff_inplane", "torsionally_stiff", "hingeless_offset5", "articulated_offset5", "oh6a"]
GTESTS = [
    ("test_structure_beam", "structure_beam.RotatingCantileverMatchesHamzaCherifHoumat"),
    ("test_structure_beam", "structure_beam.NonrotatingCantileverEulerBernoulli"),
    ("test_structure_beam", "structure_beam.ArticulatedRigidBladeMatchesHingeOffsetFormulas"),
    ("test_structure_beam", "structure_beam.ArticulatedHingeSpringAddsToCentrifugalStiffness"),
    ("test_structure_beam", "structure_beam.UniformTorsionMatchesClosedForm"),
    ("test_response", "ResponseFloquet.RigidFlapGammaOver16"),
    ("test_response", "ResponseFloquet.ReverseFlowRaisesTheMeanDamping"),
    ("test_response", "ResponseFloquet.HoverLimit"),
    ("test_response", "ResponseUnsteady.HarmonicSolutionMatchesDirectIntegration"),
    ("test_hubloads", "HubLoads.HoverThrustMatchesBladeElementTheory"),
    ("test_hubloads", "HubLoads.ArticulatedZeroOffsetFlapMomentIsTheElasticTermOnly"),
    ("test_trim_flap", "FlapTrimClassical.ArticulatedRigidBladeMatchesJohnsonAndGessowMyers"),
    ("test_trim_flap", "FlapTrimReverseFlow.ThrustDecrementMatchesClosedForm"),
]
CLOSED = [  # name, case, mu, aero, controller, mode, extra
    ("fixed_qs", "soft_inplane", 0.3, "quasisteady", "fixed-gain", "local", []),
    ("fixed_u", "soft_inplane", 0.3, "unsteady", "fixed-gain", "local", []),
    ("detg_qs", "soft_inplane", 0.3, "quasisteady", "deterministic", "global", []),
    ("detl_qs", "soft_inplane", 0.3, "quasisteady", "deterministic", "local", []),
    ("detg_u", "soft_inplane", 0.3, "unsteady", "deterministic", "global", []),
    ("detl_u", "soft_inplane", 0.3, "unsteady", "deterministic", "local", []),
    ("caug_qs", "soft_inplane", 0.3, "quasisteady", "cautious", "global", []),
    ("caul_qs", "soft_inplane", 0.3, "quasisteady", "cautious", "local", []),
    ("caug_u", "soft_inplane", 0.3, "unsteady", "cautious", "global", []),
    ("caul_u", "soft_inplane", 0.3, "unsteady", "cautious", "local", []),
    ("caug_u_raw", "soft_inplane", 0.3, "unsteady", "cautious", "global", ["--noise-scale", "1"]),
    ("lms_u", "soft_inplane", 0.3, "unsteady", "lms", "local", []),
    ("stepg_u", "soft_inplane", 0.3, "unsteady", "cautious", "global", ["--step-mu", "0.35", "--step-iterations", "5"]),
    ("stepl_u", "soft_inplane", 0.3, "unsteady", "cautious", "local", ["--step-mu", "0.35", "--step-iterations", "6"]),
    ("hl6", "hingeless_offset5", 0.3, "unsteady", "cautious", "global", []),
    ("ar6", "articulated_offset5", 0.3, "unsteady", "cautious", "global", []),
    ("hl12", "hingeless_offset5", 0.3, "unsteady", "cautious", "global", ["--objective", "shears-moments"]),
    ("ar12", "articulated_offset5", 0.3, "unsteady", "cautious", "global", ["--objective", "shears-moments"]),
    ("hl6d", "hingeless_offset5", 0.3, "unsteady", "deterministic", "global", []),
    ("ar6d", "articulated_offset5", 0.3, "unsteady", "deterministic", "global", []),
    ("oh_cau", "oh6a", 0.253, "unsteady", "cautious", "global", []),
    ("oh_det", "oh6a", 0.253, "unsteady", "deterministic", "global", []),
]

# Closed loops whose Floquet tracking (10.5, 11.5) is also run with the frozen-H linearization.
FROZEN_TOO = ("hl6", "ar6", "oh_cau")


def define_jobs(J, quick):
    for c in MODE_CASES:
        J.add(f"modes_{c}", "hhcsim", ["modes", case(c), "--json"])
    for a in ("quasisteady", "unsteady"):
        J.add(f"transfer_{a}", "hhcsim", ["hhc-open", case("soft_inplane"), "--mu", "0.3", "--aero", a,
                                           "--study", "transfer", "--exact", "--convention", "report", "--json"])
    J.add("verify_velocities", "hhc-verify", ["velocities", "--json"])
    J.add("verify_jacobians", "hhc-verify", ["jacobians", "--samples", "300" if quick else "3000", "--json"])
    J.add("verify_ordering", "hhc-verify", ["ordering", "--json"])
    if quick:
        return
    # Section 8 (implicit vs ordered): the committed study is read from docs/formulations/study.json;
    # one of its points is run again here, to show that the study still describes this tree.
    J.add("ord_fresh", "hhc-verify", ["formulations", case("soft_inplane"), "--mu", "0.3", "--aero", "quasisteady",
                                      "--transfer", "--closed-loop", "5", "--json"])
    J.add("verify_consistency", "hhc-verify", ["consistency", "--json"])
    for exe, flt in GTESTS:
        if os.path.exists(os.path.join(J.bindir, exe)):
            J.add("gtest_" + flt, exe, ["--gtest_filter=" + flt], parse_json=False)
    J.add("run_soft", "hhcsim", ["run", case("soft_inplane"), "--out", os.path.join(J.work, "run_soft")], parse_json=False)
    # Chapter VII, flap trim (7.1: "all results in this chapter except those comparing the trim
    # procedures were calculated using the flap trim procedure").
    for c in ("soft_inplane", "stiff_inplane"):
        for a in ("quasisteady", "unsteady"):
            for mu in MU_SWEEP:
                csvname = f"tip_{c}_{a}_{mu:.1f}.csv" if mu in (0.2, 0.3, 0.4) else None
                J.add(f"r73_{c}_{a}_{mu:.1f}", "hhcsim", ["response", case(c), "--mu", str(mu), "--trim", "flap",
                                                        "--aero", a, "--json"], csv=csvname)
    # The same unsteady sweeps with the other linearization (frozen H; the default is full,
    # docs/stability.md): the chapter VII stability statements with both side by side.
    for c in ("soft_inplane", "stiff_inplane"):
        for mu in MU_SWEEP:
            J.add(f"r73_{c}_unsteady_{mu:.1f}_frozen", "hhcsim", ["response", case(c), "--mu", str(mu), "--trim", "flap",
                                                                "--aero", "unsteady", "--linearize", "frozen-H", "--json"])
    J.add("r73_am_off", "hhcsim", ["response", case("soft_inplane"), "--mu", "0.4", "--trim", "flap", "--aero",
                                   "quasisteady", "--apparent-mass", "off", "--json"], csv="tip_am_off.csv")
    for mu in (0.1, 0.2, 0.3, 0.4):
        J.add(f"r715_{mu:.1f}", "hhcsim", ["response", case("soft_inplane"), "--mu", str(mu), "--trim", "flap",
                                           "--aero", "quasisteady", "--convergence", "sum", "--json"])
    for c in ("torsionally_stiff", "soft_inplane"):
        for a in ("typical-section", "unsteady"):
            for mu in MU_TS:
                csvname = f"tip72_{c}_{a}.csv" if abs(mu - 0.4) < 1e-9 else None
                J.add(f"r72_{c}_{a}_{mu:.2f}", "hhcsim", ["response", case(c), "--mu", str(mu), "--trim", "flap",
                                                        "--aero", a, "--json"], csv=csvname, may_fail=True)
                if a == "typical-section":  # the typical station's states frozen (H_TS, Q_TS held)
                    J.add(f"r72_{c}_{a}_{mu:.2f}_frozen", "hhcsim", ["response", case(c), "--mu", str(mu), "--trim", "flap",
                                                                   "--aero", a, "--linearize", "frozen-H", "--json"],
                          may_fail=True)
    # candidates for the unsteady/QS vertical-shear ratio (9.3): QS without apparent mass, and
    # copies of the soft-in-plane case with another (unstated) section inertia k_m2
    J.add("r3_qs_0.3", "hhcsim", ["response", case("soft_inplane"), "--mu", "0.3", "--aero", "quasisteady", "--json"])
    J.add("r3_amoff_0.3", "hhcsim", ["response", case("soft_inplane"), "--mu", "0.3", "--aero", "quasisteady",
                                     "--apparent-mass", "off", "--json"])
    with open(os.path.join(ROOT, case("soft_inplane"))) as fh:
        text = fh.read()
    for km2 in ("0.010", "0.025"):
        new, n = re.subn(r"(?m)^km2 = 0\.0165\b", f"km2 = {km2}", text)
        if n != 1:
            sys.stderr.write("dossier.py: cases/soft_inplane.toml: key km2: expected one line 'km2 = 0.0165' "
                             "(the value the k_m2 candidates vary)\n")
            raise SystemExit(2)
        path = os.path.join(J.work, f"soft_inplane_km2_{km2}.toml")
        with open(path, "w") as fh:
            fh.write(new)
        for a in ("quasisteady", "unsteady"):
            J.add(f"r3_km2_{km2}_{a}", "hhcsim", ["response", path, "--mu", "0.3", "--aero", a, "--json"])
    J.add("r74_full_u_0.3", "hhcsim", ["response", case("soft_inplane"), "--mu", "0.3", "--json"], csv="tip_full_u_0.3.csv")
    J.add("r94_base_0.35", "hhcsim", ["response", case("soft_inplane"), "--mu", "0.35", "--json"])
    for a in ("quasisteady", "unsteady"):
        J.add(f"phase_{a}", "hhcsim", ["hhc-open", case("soft_inplane"), "--mu", "0.3", "--aero", a, "--study", "phase",
                                        "--phase-step", "10", "--convention", "report", "--json"])
        J.add(f"linearity_{a}", "hhcsim", ["hhc-open", case("soft_inplane"), "--mu", "0.3", "--aero", a,
                                            "--study", "linearity", "--json"])
    J.add("phase_oh6a", "hhcsim", ["hhc-open", case("oh6a"), "--mu", "0.253", "--study", "phase", "--phase-step", "10",
                                   "--convention", "report", "--json"])
    for name, c, mu, a, ctl, mode, extra in CLOSED:
        # cautious and dual: the report's Kalman variances carried into our units (--noise-scale auto,
        # docs/validation-hhc.md section 3) unless the entry says otherwise
        noise = ["--noise-scale", "auto"] if ctl in ("cautious", "dual") and "--noise-scale" not in extra else []
        J.add("cl_" + name, "hhcsim", ["hhc", case(c), "--mu", str(mu), "--aero", a, "--controller", ctl, "--mode", mode,
                                        "--iterations", "5", "--json"] + noise + extra)
        if name in FROZEN_TOO:  # the stability tracking of chapters X and XI with frozen H as well
            J.add("cl_" + name + "_frozen", "hhcsim", ["hhc", case(c), "--mu", str(mu), "--aero", a, "--controller", ctl,
                                                        "--mode", mode, "--iterations", "5", "--json", "--linearize",
                                                        "frozen-H"] + noise + extra)


# --------------------------------------------------------------------------------------------
# Values
# --------------------------------------------------------------------------------------------
class Values(dict):
    def __init__(self):
        super().__init__()
        self.failed = []

    def fail(self, group, what):
        self.failed.append(f"{group}: {what}")


def v_modes(J, V, R):
    def fr(c):
        d = J.j(f"modes_{c}")
        return d
    soft = fr("soft_inplane")
    rows = []
    for c, key, labels in (("soft_inplane", "freq_soft", ["lag", "flap", "torsion"]),
                           ("hingeless_offset5", "freq_hingeless5", ["lag", "flap", "torsion"]),
                           ("articulated_offset5", "freq_articulated5", ["lag", "flap", "torsion"])):
        d = fr(c)
        if not d:
            V.fail("modes", c)
            continue
        u = d.get("uncoupled_fundamental_per_rev", {})
        for lab, rep in zip(labels, R[key]["value"]):
            ours = u.get(lab)
            rows.append(f"| {c} uncoupled {lab} | {rep} ({R[key]['source']}) | {f(ours, 4)} | "
                        f"{pct(100 * (ours - rep) / rep, 2) if ours else 'n/a'} | "
                        + ("tuned target (case file), reached exactly" if c == "soft_inplane" else
                           "not tuned: follows from the 7.1 blade plus the 5 % offset; docs/structure.md, docs/cases.md") + " |")
    st = fr("stiff_inplane")
    ts = fr("torsionally_stiff")
    if st:
        rows.append(f"| stiff_inplane uncoupled lag | {R['freq_stiff_lag']['value']} (7.1) | "
                    f"{f(st.get('uncoupled_fundamental_per_rev', {}).get('lag'), 4)} | - | tuned target |")
    if ts:
        rows.append(f"| torsionally_stiff uncoupled torsion | {R['freq_torsionally_stiff']['value']} (7.2) | "
                    f"{f(ts.get('uncoupled_fundamental_per_rev', {}).get('torsion'), 4)} | - | tuned target |")
    oh = fr("oh6a")
    if oh:
        ours = [m["frequency_per_rev"] for m in oh["modes"]][:6]
        dom = [m["dominant"] for m in oh["modes"]][:6]
        for k in range(6):
            rep = R["freq_oh6a_model"]["value"][k]
            rows.append(f"| OH-6A coupled mode {k + 1} ({R['freq_oh6a_model']['labels'][k]} in the report; ours {dom[k]}) | "
                        f"{rep} (Table 11.2, simplified model) | {f(ours[k], 3)} | {pct(100 * (ours[k] - rep) / rep, 1)} | "
                        "docs/cases.md (OH-6A: tuned 1L, 1T; the rest from our reading of the MDHC data) |")
    V["modes.table"] = "\n".join(rows)
    V["modes.soft_list"] = ", ".join(f"{m['frequency_per_rev']:.4f} ({m['dominant']})" for m in soft["modes"]) if soft else "n/a"


def v_ch72(J, V, R, figs, figdir):
    rows = []
    onset = {}
    data = {}
    for c in ("torsionally_stiff", "soft_inplane"):
        for a in ("typical-section", "unsteady"):
            pts = []
            for mu in MU_TS:
                n = f"r72_{c}_{a}_{mu:.2f}"
                d = J.j(n)
                if d and d.get("converged"):
                    vac = vacuum_names(J.j(f"modes_{c}"))
                    nr = named_reals(d["floquet"], vac)
                    f1, l1 = nr.get("flap1"), nr.get("lag1")
                    fl = [e["real"] for e in d["floquet"] if vac.get(e["mode"]) == "flap1"]
                    imag0 = len(fl) > 1 and max(fl) - min(fl) > 1e-9  # split into a real pair
                    pts.append((mu, f1, l1, imag0, max(e["real"] for e in d["floquet"])))
                else:
                    # A converged periodic response whose Floquet analysis failed is not "no periodic solution".
                    fail = J.failure(n)
                    lost = "augmented transition matrix" in fail or "structural exponents" in fail
                    pts.append((mu, None, None, "floquet" if lost else None, None))
            data[(c, a)] = pts
            first = next((p for p in pts if p[1] is None or p[1] >= 0), None)
            onset[(c, a)] = first[0] if first else None
    for mu_i, mu in enumerate(MU_TS):
        cells = []
        for key in (("torsionally_stiff", "typical-section"), ("torsionally_stiff", "unsteady"),
                    ("soft_inplane", "typical-section"), ("soft_inplane", "unsteady")):
            p = data[key][mu_i]
            cells.append(("Floquet analysis failed" if p[3] == "floquet" else "no periodic solution") if p[1] is None
                         else f"{p[1]:+.4f}{' (real)' if p[3] else ''}")
        rows.append(f"| {mu:.2f} | " + " | ".join(cells) + " |")
    V["ch72.table"] = "\n".join(rows)

    # The first mu with any unstable structural exponent (not only the first flap), typical section,
    # with each linearization: (mu, label) or None.
    def any_onset(c, suffix):
        vac = vacuum_names(J.j(f"modes_{c}"))
        for mu in MU_TS:
            d = J.j(f"r72_{c}_typical-section_{mu:.2f}{suffix}")
            if not (d and d.get("converged")):
                fail = J.failure(f"r72_{c}_typical-section_{mu:.2f}{suffix}")
                lost = "augmented transition matrix" in fail or "structural exponents" in fail
                return f"{mu:.2f} ({'Floquet analysis failed' if lost else 'no periodic solution'})"
            e = max(d["floquet"], key=lambda x: x["real"])
            if e["real"] >= 0:
                return f"{mu:.2f} ({vac.get(e['mode'], 'mode %d' % e['mode'])}, {e['real']:+.4f} + {abs(e['imag']):.2f} i)"
        return "none up to 0.50"
    for c, key in (("torsionally_stiff", "stiff"), ("soft_inplane", "soft")):
        V[f"ch72.any_ts_{key}"] = any_onset(c, "")
        V[f"ch72.any_ts_{key}_frozen"] = any_onset(c, "_frozen")

    def on(k):
        return "none up to 0.50" if onset[k] is None else f"{onset[k]:.2f}"
    V["ch72.onset_ts_stiff"] = on(("torsionally_stiff", "typical-section"))
    V["ch72.onset_ts_soft"] = on(("soft_inplane", "typical-section"))
    V["ch72.onset_u_stiff"] = on(("torsionally_stiff", "unsteady"))
    V["ch72.onset_u_soft"] = on(("soft_inplane", "unsteady"))
    V["ch72.report_onset"] = f"{R['ts_onset_mu']['value']}"
    V["ch72.nosol"] = "; ".join(f"{c}, {a}: " + (", ".join(f"{p[0]:.2f}" + (" (Floquet analysis failed)" if p[3] == "floquet" else "")
                                                          for p in pts if p[1] is None) or "none")
                                for (c, a), pts in data.items())
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for (c, a), pts in data.items():
        x = [p[0] for p in pts if p[1] is not None]
        ax[0].plot(x, [p[1] for p in pts if p[1] is not None], marker="o", label=f"{c}, {a}")
        ax[1].plot(x, [p[2] for p in pts if p[1] is not None], marker="o", label=f"{c}, {a}")
    for a_, t in zip(ax, ("first flap", "first lag")):
        a_.axhline(0, color="k", lw=0.5)
        a_.axvline(R["ts_onset_mu"]["value"], color="grey", ls=":", label="report: onset mu = 0.45 (Ref. 13)")
        a_.set_xlabel("advance ratio mu")
        a_.set_ylabel(f"Re(exponent), {t} (per rev)")
        a_.set_title(f"7.2 (Figs. 7.2, 7.4): {t}, flap trim")
    ax[0].legend(fontsize=7)
    save(fig, os.path.join(figdir, "ch7_2_typical_section_stability.png"), figs)
    # Fig 7.3 analogue: soft-in-plane at mu 0.4, typical section vs present formulation
    try:
        fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
        for a in ("typical-section", "unsteady"):
            psi, y = tip_csv(J.csv(f"tip72_soft_inplane_{a}.csv"))
            for k, (key, lab) in enumerate((("flap_w", "tip flap w/l"), ("lag_v", "tip lag v/l"), ("torsion_phi", "tip torsion phi (rad)"))):
                ax[k].plot(psi, y[key], label=a)
                ax[k].set_xlabel("azimuth psi (deg)")
                ax[k].set_ylabel(lab)
        ax[0].legend(fontsize=8)
        fig.suptitle("7.2 (Fig. 7.3): soft-in-plane, mu = 0.4, flap trim: Ref. 13 typical section vs present unsteady")
        save(fig, os.path.join(figdir, "ch7_3_tip_typical_section_mu0.4.png"), figs)
    except (OSError, KeyError, ValueError):
        V.fail("ch72", "tip response CSV at mu 0.4 missing")


def v_ch73(J, V, R, figs, figdir):
    def d(c, a, mu):
        return J.j(f"r73_{c}_{a}_{mu:.1f}")
    # hub-load ratios unsteady / QS
    rows = []
    for c in ("soft_inplane", "stiff_inplane"):
        for mu in MU_SWEEP[1:]:
            q, u = d(c, "quasisteady", mu), d(c, "unsteady", mu)
            if not (q and u):
                rows.append(f"| {c} | {mu:.1f} | " + " | ".join(["n/a"] * 6) + " | |")
                V.fail("ch73", f"{c} mu {mu}")
                continue
            rat = {L: pp(u["hub_loads"], L) / pp(q["hub_loads"], L) for L in LOADS}
            most = max(LOADS, key=lambda L: abs(math.log(rat[L])))
            rows.append(f"| {c} | {mu:.1f} | " + " | ".join(f"{rat[L]:.2f}" for L in LOADS) + f" | {most.replace('_', ' ')} |")
    V["ch73.hub_ratio_table"] = "\n".join(rows)
    vmost = all(r.endswith("| vertical shear |") for r in rows)
    soft = [pp(d("soft_inplane", "unsteady", mu)["hub_loads"], "vertical_shear") / pp(d("soft_inplane", "quasisteady", mu)["hub_loads"], "vertical_shear")
            for mu in MU_SWEEP[1:] if d("soft_inplane", "unsteady", mu) and d("soft_inplane", "quasisteady", mu)]
    trend = "grows" if soft and abs(1 - soft[-1]) > abs(1 - soft[0]) else "shrinks"
    V["ch73.v_hub"] = (("the vertical shear differs most at every mu (agrees)" if vmost else "the vertical shear does not differ most at every mu (differs)")
                       + f"; for the soft blade the vertical difference {trend} with mu (unsteady/QS {soft[0]:.2f} at mu 0.1, {soft[-1]:.2f} at 0.4)"
                       + (" (agrees)" if trend == "grows" else " (differs)"))
    q, u = d("soft_inplane", "quasisteady", 0.3), d("soft_inplane", "unsteady", 0.3)
    if q and u:
        V["ch73.vert_ratio_03"] = f"{pp(u['hub_loads'], 'vertical_shear') / pp(q['hub_loads'], 'vertical_shear'):.2f}"
    else:
        V["ch73.vert_ratio_03"] = "n/a"
    # stability table
    rows = []
    stab = {}
    for c in ("soft_inplane", "stiff_inplane"):
        for mu in MU_SWEEP:
            for a in ("quasisteady", "unsteady", "frozen"):
                x = J.j(f"r73_{c}_unsteady_{mu:.1f}_frozen") if a == "frozen" else d(c, a, mu)
                if x and x.get("converged"):
                    stab[(c, a, mu)] = named_reals(x["floquet"], vacuum_names(J.j(f"modes_{c}")))
                elif a == "frozen":
                    V.fail("ch73", f"{c} unsteady frozen-H mu {mu}")
    names = list(vacuum_names(J.j("modes_soft_inplane")).values())
    for c in ("soft_inplane", "stiff_inplane"):
        for mu in MU_SWEEP:
            cells = []
            for nm in names:
                qv = stab.get((c, "quasisteady", mu), {}).get(nm)
                uv = stab.get((c, "unsteady", mu), {}).get(nm)
                fv = stab.get((c, "frozen", mu), {}).get(nm)
                cells.append(f"{f(qv, 4)} / {f(uv, 4)} / {f(fv, 4)}")
            rows.append(f"| {c} | {mu:.1f} | " + " | ".join(cells) + " |")
    V["ch73.stability_table"] = "\n".join(rows)
    V["ch73.stab_header"] = " | ".join(f"{n} QS / full / frozen" for n in names)
    V["ch73.stab_sep"] = "|" + "|".join(["---"] * (len(names) + 2)) + "|"

    # The damping ratios unsteady / QS of the first flap, lag and torsion modes with each
    # linearization (issue 16 item 4), and which linearization the report's statements fit.
    def ratio(c, a, mu, nm):
        u, q = stab.get((c, a, mu), {}).get(nm), stab.get((c, "quasisteady", mu), {}).get(nm)
        return u / q if (u is not None and q) else None

    lrows = []
    for c in ("soft_inplane", "stiff_inplane"):
        for nm in ("flap1", "lag1", "torsion1"):
            cells = []
            for mu in MU_SWEEP:
                rf, rz = ratio(c, "unsteady", mu, nm), ratio(c, "frozen", mu, nm)
                cells.append(f"{f(rf, 2)} / {f(rz, 2)}")
            lrows.append(f"| {c} | {nm} | " + " | ".join(cells) + " |")
    V["ch73.lin_table"] = "\n".join(lrows)
    V["ch73.lin_header"] = " | ".join(f"mu {mu:.1f}" for mu in MU_SWEEP)
    V["ch73.lin_sep"] = "|" + "|".join(["---"] * (len(MU_SWEEP) + 2)) + "|"

    def spread(c, a, nm, mus):
        v = [ratio(c, a, mu, nm) for mu in mus]
        v = [x for x in v if x is not None]
        return (min(v), max(v)) if v else (None, None)

    def rng(t):
        return f"{f(t[0], 2)}-{f(t[1], 2)}"

    for a, key in (("unsteady", "full"), ("frozen", "frozen")):
        V[f"ch73.hover_{key}"] = ", ".join(f"{nm} {f(ratio('soft_inplane', a, 0.0, nm), 2)}" for nm in ("flap1", "lag1", "torsion1"))
        V[f"ch73.flap1_{key}"] = rng(spread("soft_inplane", a, "flap1", MU_SWEEP[1:]))
        V[f"ch73.lag1_{key}"] = rng(spread("soft_inplane", a, "lag1", MU_SWEEP[1:]))
        V[f"ch73.stiff_lag1_{key}"] = rng(spread("stiff_inplane", a, "lag1", MU_SWEEP))
        V[f"ch73.tors1_{key}"] = rng(spread("soft_inplane", a, "torsion1", MU_SWEEP))
    # The sanity bar of the full linearization: soft-in-plane first flap in hover within 10 % of QS.
    hf = ratio("soft_inplane", "unsteady", 0.0, "flap1")
    V["ch73.sanity"] = (f"{f(hf, 3)}: within 10 % of quasisteady (passes)" if hf is not None and abs(hf - 1) <= 0.1
                        else f"{f(hf, 3)}: NOT within 10 % of quasisteady")
    if hf is None or abs(hf - 1) > 0.1:
        V.fail("ch73", "sanity bar: soft-in-plane hover flap1 full/QS not within 10 %")
    unstable = []
    for c in ("soft_inplane", "stiff_inplane"):
        vac = vacuum_names(J.j(f"modes_{c}"))
        for a in ("quasisteady", "unsteady"):
            for mu in MU_SWEEP:
                x = d(c, a, mu)
                if x and x.get("converged"):
                    seen = set()
                    for e in x["floquet"]:
                        if e["real"] > 0 and e["imag"] >= 0 and (e["real"], abs(e["imag"])) not in seen:
                            seen.add((e["real"], abs(e["imag"])))
                            unstable.append(f"{c}, {a}, mu {mu:.1f}: {e['real']:+.4f} + {e['imag']:.3f} i (label {vac.get(e['mode'])})")
    V["ch73.unstable"] = "; ".join(unstable) if unstable else "none"
    # apparent mass
    try:
        rows = []
        sets = [("QS without apparent mass", "tip_am_off.csv"), ("QS with apparent mass", "tip_soft_inplane_quasisteady_0.4.csv"),
                ("unsteady", "tip_soft_inplane_unsteady_0.4.csv")]
        fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
        for lab, fn in sets:
            psi, y = tip_csv(J.csv(fn))
            tor = [harmonic_amp(psi, y["torsion_phi"], n) for n in (1, 2, 3)]
            rows.append(f"| {lab} | " + " | ".join(f"{t:.4f}" for t in tor) +
                        f" | {harmonic_amp(psi, y['flap_w'], 1):.4f} | {harmonic_amp(psi, y['lag_v'], 1):.4f} |")
            for k, key in enumerate(("flap_w", "lag_v", "torsion_phi")):
                ax[k].plot(psi, y[key], label=lab)
        for k, lab in enumerate(("tip flap w/l", "tip lag v/l", "tip torsion phi (rad)")):
            ax[k].set_xlabel("azimuth psi (deg)")
            ax[k].set_ylabel(lab)
        ax[0].legend(fontsize=8)
        fig.suptitle("7.3.1 (Figs. 7.9-7.10): soft-in-plane, mu = 0.4, flap trim: apparent-mass terms")
        save(fig, os.path.join(figdir, "ch7_apparent_mass_mu0.4.png"), figs)
        V["ch73.am_table"] = "\n".join(rows)
    except (OSError, KeyError, ValueError):
        V["ch73.am_table"] = "| n/a | | | | | |"
        V.fail("ch73", "apparent-mass CSVs")
    # figures: tip responses QS vs U (7.5-7.8)
    try:
        fig, ax = plt.subplots(4, 3, figsize=(13, 12))
        for r_i, (c, mu) in enumerate((("soft_inplane", 0.2), ("soft_inplane", 0.4), ("stiff_inplane", 0.2), ("stiff_inplane", 0.4))):
            for a in ("quasisteady", "unsteady"):
                psi, y = tip_csv(J.csv(f"tip_{c}_{a}_{mu:.1f}.csv"))
                for k, key in enumerate(("flap_w", "lag_v", "torsion_phi")):
                    ax[r_i, k].plot(psi, y[key], label=a)
            for k, lab in enumerate(("tip flap w/l", "tip lag v/l", "tip torsion phi (rad)")):
                ax[r_i, k].set_ylabel(lab)
                ax[r_i, k].set_title(f"{c}, mu = {mu}", fontsize=9)
                ax[r_i, k].set_xlabel("azimuth psi (deg)")
        ax[0, 0].legend(fontsize=8)
        fig.suptitle("7.3.1 (Figs. 7.5-7.8): tip response, quasisteady vs unsteady, flap trim")
        save(fig, os.path.join(figdir, "ch7_tip_qs_vs_unsteady.png"), figs)
    except (OSError, KeyError, ValueError):
        V.fail("ch73", "tip CSVs")
    # stability figure (7.11-7.14)
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    for k, c in enumerate(("soft_inplane", "stiff_inplane")):
        for n_i, nm in enumerate(names):
            for a, ls in (("quasisteady", "--"), ("unsteady", "-")):
                xs = [mu for mu in MU_SWEEP if nm in stab.get((c, a, mu), {})]
                ax[k].plot(xs, [stab[(c, a, mu)][nm] for mu in xs], ls=ls, marker="o", ms=3, color=f"C{n_i}",
                           label=f"{nm} {a}")
        ax[k].axhline(0, color="k", lw=0.5)
        ax[k].set_xlabel("advance ratio mu")
        ax[k].set_ylabel("Re(characteristic exponent) (per rev)")
        ax[k].set_title(f"7.3.1 (Figs. 7.11-7.14): {c}, flap trim; dashed QS, solid unsteady; solver labels", fontsize=9)
    ax[0].legend(fontsize=6, ncol=2)
    save(fig, os.path.join(figdir, "ch7_stability_qs_vs_unsteady.png"), figs)
    # hub loads figure (7.16-7.21)
    fig, ax = plt.subplots(2, 3, figsize=(13, 7))
    for L_i, L in enumerate(LOADS):
        a_ = ax.flat[L_i]
        for c, mk in (("soft_inplane", "o"), ("stiff_inplane", "s")):
            for a, ls in (("quasisteady", "--"), ("unsteady", "-")):
                xs = [mu for mu in MU_SWEEP[1:] if d(c, a, mu)]
                a_.plot(xs, [pp(d(c, a, mu)["hub_loads"], L) for mu in xs], ls=ls, marker=mk, label=f"{c} {a}")
        a_.set_yscale("log")
        a_.set_xlabel("advance ratio mu")
        a_.set_ylabel(f"4/rev {L.replace('_', ' ')}, peak-to-peak / I_b")
    ax.flat[0].legend(fontsize=7)
    fig.suptitle("7.3.2 (Figs. 7.16-7.21): 4/rev hub loads (nondimensional by m0 Omega^2 l^2 (l^3 moments) and I_b), flap trim")
    save(fig, os.path.join(figdir, "ch7_hubloads_qs_vs_unsteady.png"), figs)


def v_ch715(J, V, R, figs, figdir):
    rows, worst = [], 0.0
    xs, vn, vs, ln, ls_ = [], [], [], [], []
    for mu in (0.1, 0.2, 0.3, 0.4):
        n, s = J.j(f"r73_soft_inplane_quasisteady_{mu:.1f}"), J.j(f"r715_{mu:.1f}")
        if not (n and s):
            V.fail("ch715", f"mu {mu}")
            continue
        a, b = pp(n["hub_loads"], "vertical_shear"), pp(s["hub_loads"], "vertical_shear")
        c, e = pp(n["hub_loads"], "lateral_shear"), pp(s["hub_loads"], "lateral_shear")
        worst = max(worst, abs(b - a) / a, abs(e - c) / c)
        rows.append(f"| {mu:.1f} | {n['iterations']} / {s['iterations']} | {a:.6e} / {b:.6e} | {c:.6e} / {e:.6e} |")
        xs.append(mu); vn.append(a); vs.append(b); ln.append(c); ls_.append(e)
    V["ch715.table"] = "\n".join(rows)
    V["ch715.worst"] = g(worst, 2)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    for k, (yn, ys, t) in enumerate(((vn, vs, "vertical"), (ln, ls_, "lateral"))):
        ax[k].plot(xs, yn, marker="o", label="norm criterion (3.38, 1e-6)")
        ax[k].plot(xs, ys, marker="x", ls="--", label="old sum criterion (3.35-3.37, 0.5 %)")
        ax[k].set_xlabel("advance ratio mu")
        ax[k].set_ylabel(f"4/rev {t} shear, peak-to-peak / I_b")
    ax[0].legend(fontsize=8)
    fig.suptitle("7.3.2 (Fig. 7.15): soft-in-plane, quasisteady, flap trim: convergence criteria")
    save(fig, os.path.join(figdir, "ch7_15_convergence_criterion.png"), figs)


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def v_ch74(J, V, R, figs, figdir):
    try:
        trim = read_csv(os.path.join(J.work, "run_soft", "trim.csv"))
        floq = read_csv(os.path.join(J.work, "run_soft", "floquet.csv"))
        resp = read_csv(os.path.join(J.work, "run_soft", "response.csv"))
    except OSError:
        V.fail("ch74", "hhcsim run output missing")
        for k in ("trim_table", "qs_u", "stab_well", "stab_lag1", "hub_table", "theta0_range"):
            V["ch74." + k] = "n/a"
        return
    t = {(float(r["mu"]), r["method"], r["aero"]): r for r in trim if r["converged"] == "true"}
    rows = []
    d0 = []
    for mu in MU_SWEEP:
        fl, fu = t.get((mu, "flap", "quasisteady")), t.get((mu, "full", "quasisteady"))
        if not (fl and fu):
            continue
        vals = [(float(fl[k]), float(fu[k])) for k in ("theta0_deg", "theta1s_deg", "theta1c_deg", "lambda", "alpha_deg")]
        d0.append(vals[0][1] - vals[0][0])
        rows.append(f"| {mu:.1f} | " + " | ".join(f"{a:.3f} / {b:.3f}" if i != 3 else f"{a:.5f} / {b:.5f}"
                                                  for i, (a, b) in enumerate(vals)) + " |")
    V["ch74.trim_table"] = "\n".join(rows)
    V["ch74.theta0_range"] = f"{min(d0):.2f}-{max(d0):.2f}" if d0 else "n/a"
    worst, worst_k = 0.0, ""
    for mu in MU_SWEEP[1:]:
        q, u = t.get((mu, "full", "quasisteady")), t.get((mu, "full", "unsteady"))
        if q and u:
            for k in ("theta0_deg", "theta1s_deg", "theta1c_deg", "lambda", "alpha_deg"):
                rel = abs(float(u[k]) - float(q[k])) / abs(float(q[k]))
                if rel > worst:
                    worst, worst_k = rel, f"{k} at mu {mu:.1f}"
    V["ch74.qs_u"] = f"{100 * worst:.1f} % ({worst_k})"
    other = 0.0
    for mu in MU_SWEEP[1:]:
        q, u = t.get((mu, "full", "quasisteady")), t.get((mu, "full", "unsteady"))
        if q and u:
            for k in ("theta0_deg", "theta1s_deg", "lambda", "alpha_deg"):
                other = max(other, abs(float(u[k]) - float(q[k])) / abs(float(q[k])))
    V["ch74.qs_u_other"] = f"{100 * other:.1f} %"
    # stability flap (r73, unsteady) vs full (run floquet.csv, unsteady)
    vac = vacuum_names(J.j("modes_soft_inplane"))
    well, lag1, lag2, wname = 0.0, 0.0, 0.0, ""
    for mu in MU_SWEEP[1:]:
        x = J.j(f"r73_soft_inplane_unsteady_{mu:.1f}")
        fe = [{"real": float(r["real"]), "imag": float(r["imag"]), "mode": int(r["mode"])} for r in floq
              if r["aero"] == "unsteady" and abs(float(r["mu"]) - mu) < 1e-9]
        if not (x and fe):
            continue
        a_, b_ = named_reals(x["floquet"], vac), named_reals(fe, vac)
        for nm, re_ in a_.items():
            if nm in b_:
                rel = abs(re_ - b_[nm]) / abs(b_[nm])
                if nm == "lag1":
                    lag1 = max(lag1, rel)
                elif nm == "lag2":
                    lag2 = max(lag2, rel)
                elif rel > well:
                    well, wname = rel, f"{nm} at mu {mu:.1f}"
    V["ch74.stab_well"] = f"{100 * well:.1f} % ({wname})"
    V["ch74.stab_lag1"] = f"{100 * lag1:.1f} %"
    V["ch74.stab_lag2"] = f"{100 * lag2:.1f} %"
    # hub loads full / flap, unsteady
    rs = {float(r["mu"]): r for r in resp if r["aero"] == "unsteady" and r["converged"] == "true"}
    rows = []
    for mu in MU_SWEEP[1:]:
        x = J.j(f"r73_soft_inplane_unsteady_{mu:.1f}")
        if x and mu in rs:
            rows.append(f"| {mu:.1f} | " + " | ".join(f"{float(rs[mu]['pp_' + L]) / pp(x['hub_loads'], L):.2f}" for L in LOADS) + " |")
    V["ch74.hub_table"] = "\n".join(rows)
    rat = {L: [float(rs[mu]["pp_" + L]) / pp(J.j(f"r73_soft_inplane_unsteady_{mu:.1f}")["hub_loads"], L)
               for mu in MU_SWEEP[1:] if J.j(f"r73_soft_inplane_unsteady_{mu:.1f}") and mu in rs] for L in LOADS}
    if rat["vertical_shear"]:
        sh = [x for L in SHEARS for x in rat[L]]
        mo = [x for L in MOMENTS for x in rat[L]]
        dev = {L: max(abs(x - 1) for x in rat[L]) for L in LOADS}
        V["ch74.v_hub"] = (f"full/flap: shears {min(sh):.2f}-{max(sh):.2f} ({'higher, agrees' if min(sh) > 1 else 'not uniformly higher'}), "
                           f"moments {min(mo):.2f}-{max(mo):.2f} ({'lower, agrees' if max(mo) < 1 else 'not lower, differs'}); "
                           f"largest difference in the {max(dev, key=dev.get).replace('_', ' ')}"
                           + (" (agrees)" if max(dev, key=dev.get) == "vertical_shear" else " (the report: vertical shear)"))
    else:
        V["ch74.v_hub"] = "n/a"
    # figures: trim vs mu (7.22-7.23), tip flap vs full (7.24), hub loads flap vs full (7.25-7.27)
    fig, ax = plt.subplots(1, 5, figsize=(16, 3.4))
    for (method, aero), ls in ((("flap", "quasisteady"), "--"), (("full", "quasisteady"), "-"), (("full", "unsteady"), ":")):
        xs = [mu for mu in MU_SWEEP if (mu, method, aero) in t]
        for k, (key, lab) in enumerate((("theta0_deg", "theta0 (deg)"), ("theta1s_deg", "theta1s (deg)"), ("theta1c_deg", "theta1c (deg)"),
                                        ("lambda", "inflow ratio lambda"), ("alpha_deg", "alpha_R (deg, nose down)"))):
            ax[k].plot(xs, [float(t[(mu, method, aero)][key]) for mu in xs], ls=ls, marker="o", ms=3, label=f"{method} trim, {aero}")
            ax[k].set_xlabel("advance ratio mu")
            ax[k].set_ylabel(lab)
    ax[0].legend(fontsize=7)
    fig.suptitle("7.4 (Figs. 7.22-7.23): flap vs full trim, soft-in-plane")
    save(fig, os.path.join(figdir, "ch7_trim_flap_vs_full.png"), figs)
    try:
        fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
        for lab, fn in (("flap trim", "tip_soft_inplane_unsteady_0.3.csv"), ("full trim", "tip_full_u_0.3.csv")):
            psi, y = tip_csv(J.csv(fn))
            for k, key in enumerate(("flap_w", "lag_v", "torsion_phi")):
                ax[k].plot(psi, y[key], label=lab)
        for k, lab in enumerate(("tip flap w/l", "tip lag v/l", "tip torsion phi (rad)")):
            ax[k].set_xlabel("azimuth psi (deg)")
            ax[k].set_ylabel(lab)
        ax[0].legend(fontsize=8)
        fig.suptitle("7.4 (Fig. 7.24): soft-in-plane, mu = 0.3, unsteady: tip response with the two trims")
        save(fig, os.path.join(figdir, "ch7_tip_flap_vs_full_trim.png"), figs)
    except (OSError, KeyError, ValueError):
        V.fail("ch74", "tip CSVs")
    fig, ax = plt.subplots(2, 3, figsize=(13, 7))
    for L_i, L in enumerate(LOADS):
        xs = [mu for mu in MU_SWEEP[1:] if J.j(f"r73_soft_inplane_unsteady_{mu:.1f}") and mu in rs]
        ax.flat[L_i].plot(xs, [pp(J.j(f"r73_soft_inplane_unsteady_{mu:.1f}")["hub_loads"], L) for mu in xs], marker="o", label="flap trim")
        ax.flat[L_i].plot(xs, [float(rs[mu]["pp_" + L]) for mu in xs], marker="s", label="full trim")
        ax.flat[L_i].set_yscale("log")
        ax.flat[L_i].set_xlabel("advance ratio mu")
        ax.flat[L_i].set_ylabel(f"4/rev {L.replace('_', ' ')}, p-p / I_b")
    ax.flat[0].legend(fontsize=8)
    fig.suptitle("7.4 (Figs. 7.25-7.27): soft-in-plane, unsteady: hub loads with flap vs full trim")
    save(fig, os.path.join(figdir, "ch7_hubloads_flap_vs_full_trim.png"), figs)


def v_ch8t(J, V, R, figs, figdir):
    for a, key, tag in (("quasisteady", "T_qs", "qs"), ("unsteady", "T_u", "u")):
        d = J.j(f"transfer_{a}")
        if not d:
            V.fail("ch8t", a)
            for k in ("T", "vc", "vc_ratio", "scaled", "rot", "refl_report", "exact", "Tmax"):
                V[f"ch8t.{tag}_{k}"] = "n/a"
            continue
        T = d["T_increments"]
        Rt = R[key]["value"]
        V[f"ch8t.{tag}_T"] = matrix_md(T)
        ours_vc, rep_vc = block_mag(T, 0, 0), block_mag(Rt, 0, 0)
        V[f"ch8t.{tag}_vc"] = f"{ours_vc:.5f}"
        V[f"ch8t.{tag}_vc_report"] = f"{rep_vc:.4f}"
        V[f"ch8t.{tag}_vc_ratio"] = f"{rep_vc / ours_vc:.1f}"
        V[f"ch8t.{tag}_scaled"] = f"{ours_vc * 180 / math.pi / 3:.3f}"  # per radian, times I_b = 1/3
        bo, br = blocks(T), blocks(Rt)
        V[f"ch8t.{tag}_rot"] = f"{max(b[0] / b[1] for row in bo for b in row) * 100:.2f} %"
        V[f"ch8t.{tag}_refl_report"] = f"{max(b[0] / b[1] for row in br for b in row) * 100:.1f} %"
        V[f"ch8t.{tag}_blocks"] = " ".join(f"{b[1]:.5f}" for row in bo for b in row)
        V[f"ch8t.{tag}_block_ratios"] = " ".join(f"{ob[1] / rb[1]:.3f}" for orow, rrow in zip(bo, br)
                                                 for ob, rb in zip(orow, rrow))
        V[f"ch8t.{tag}_blocks_report"] = " ".join(f"{b[1]:.4f}" for row in br for b in row)
        V[f"ch8t.{tag}_Tmax"] = f"{max(abs(x) for row in T for x in row):.5f}"
        Te = d.get("T_exact")
        if Te:
            m = max(abs(x) for row in Te for x in row)
            V[f"ch8t.{tag}_exact"] = g(max(abs(Te[i][k] - T[i][k]) for i in range(6) for k in range(6)) / m, 2)
        else:
            V[f"ch8t.{tag}_exact"] = "n/a (no T_exact in the JSON)"
        tc = d.get("T_central")
        V[f"ch8t.{tag}_central"] = g(max(abs(tc[i][k] - T[i][k]) for i in range(6) for k in range(6)) /
                                     max(abs(x) for row in T for x in row), 2) if tc else "n/a"
    # Fig 8.13 analogue: block magnitudes ours vs report, normalized by the largest of each
    if J.j("transfer_quasisteady") and J.j("transfer_unsteady"):
        fig, ax = plt.subplots(1, 2, figsize=(12, 4))
        labs = [f"{s}/{c}" for s in ("vert", "lat", "long") for c in ("coll", "C", "S")]
        for k, (a, key) in enumerate((("quasisteady", "T_qs"), ("unsteady", "T_u"))):
            T = J.j(f"transfer_{a}")["T_increments"]
            o = [block_mag(T, i, c) for i in range(3) for c in range(3)]
            r = [block_mag(R[key]["value"], i, c) for i in range(3) for c in range(3)]
            x = range(9)
            ax[k].bar([i - 0.2 for i in x], [v / max(o) for v in o], width=0.4, label="ours")
            ax[k].bar([i + 0.2 for i in x], [v / max(r) for v in r], width=0.4, label=f"report {R[key]['source']}")
            ax[k].set_xticks(list(x))
            ax[k].set_xticklabels(labs, rotation=45, fontsize=8)
            ax[k].set_ylabel("2x2 block gain / largest block")
            ax[k].set_title(f"8.4 (Fig. 8.13 analogue), {a}: ours max {max(o):.4f}/deg, report max {max(r):.3f}", fontsize=9)
        ax[0].legend(fontsize=8)
        save(fig, os.path.join(figdir, "ch8_transfer_blocks.png"), figs)


def v_ch8(J, V, R, figs, figdir):
    # Channels by harmonic; the report's words are labels: sin psi "lateral", cos psi "longitudinal".
    chans = [("theta_0", "collective"), ("theta_c", "cos psi (longitudinal)"), ("theta_s", "sin psi (lateral)")]
    mins = {}
    rows90, rowsf = [], []
    fig, ax = plt.subplots(2, 3, figsize=(14, 7.5))
    for a_i, a in enumerate(("quasisteady", "unsteady")):
        d = J.j(f"phase_{a}")
        if not d:
            V.fail("ch8", f"phase {a}")
            continue
        base = d["baseline"]["hub_loads"]
        for c_i, (ck, cl) in enumerate(chans):
            pts = d["channels"][ck]
            for L in SHEARS:
                ph = [p["phase_deg"] for p in pts]
                y = [100 * pp(p["hub_loads"], L) / pp(base, L) for p in pts]
                ax[a_i, c_i].plot(ph, y, marker=".", label=L.replace("_", " "))
                sub = [v for p_, v in zip(ph, y) if abs(p_ % 90) < 1e-9]
                k = min(range(len(y)), key=lambda i: y[i])
                mins[(a, ck, L)] = (min(sub), min(y), ph[k])
            ax[a_i, c_i].axhline(100, color="k", lw=0.5)
            ax[a_i, c_i].set_xlabel("HHC phase phi (deg), theta = 1/3 deg sin(4 psi - phi)")
            ax[a_i, c_i].set_ylabel("4/rev p-p, % of baseline")
            ax[a_i, c_i].set_title(f"{a}, {cl} input", fontsize=9)
        ax[a_i, 0].legend(fontsize=7)
    fig.suptitle("8.2 (Figs. 8.1-8.9): soft-in-plane, mu = 0.3, full trim: hub shears vs HHC phase (10-deg steps)")
    save(fig, os.path.join(figdir, "ch8_phase_sweeps.png"), figs)
    for ck, cl in chans:
        c90 = []
        cf = []
        for a in ("quasisteady", "unsteady"):
            if (a, ck, SHEARS[0]) in mins:
                c90.append(" / ".join(f"{mins[(a, ck, L)][0]:.0f}" for L in SHEARS))
                cf.append(" / ".join(f"{mins[(a, ck, L)][1]:.0f} at {mins[(a, ck, L)][2]:.0f}" for L in SHEARS))
            else:
                c90.append("n/a")
                cf.append("n/a")
        rows90.append(f"| {cl} | " + " | ".join(c90) + " |")
        rowsf.append(f"| {cl} | " + " | ".join(cf) + " |")
    V["ch8.phase90_table"] = "\n".join(rows90)
    V["ch8.phasefine_table"] = "\n".join(rowsf)
    sh = []
    for ck, cl in chans:
        if ("quasisteady", ck, "vertical_shear") in mins and ("unsteady", ck, "vertical_shear") in mins:
            dphi = (mins[("unsteady", ck, "vertical_shear")][2] - mins[("quasisteady", ck, "vertical_shear")][2] + 180) % 360 - 180
            sh.append(f"{cl} {dphi:+.0f} deg")
    V["ch8.vert_shift"] = ", ".join(sh) if sh else "n/a"

    def vmin(a, ck):
        m = mins.get((a, ck, "vertical_shear"))
        return None if m is None else m[1]
    for ck, key in (("theta_0", "v_coll"), ("theta_s", "v_lat"), ("theta_c", "v_long")):
        q, u = vmin("quasisteady", ck), vmin("unsteady", ck)
        if q is None or u is None:
            V["ch8." + key] = "n/a"
            continue
        V["ch8." + key] = (f"lowest vertical shear QS {q:.0f} %, unsteady {u:.0f} % of baseline (10-deg steps): "
                           f"QS {'below' if q < 100 else 'never below'}, unsteady {'below' if u < 100 else 'never below'} baseline")
    # linearity
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    rows = []
    for a, ls in (("quasisteady", "--"), ("unsteady", "-")):
        d = J.j(f"linearity_{a}")
        if not d:
            V.fail("ch8", f"linearity {a}")
            continue
        sw = d["theta_cc_sweep"]
        x = [p["theta_deg"][3] for p in sw]
        Z = [p["Z"] for p in sw]
        devs, rng = [], []
        allrange = max(max(z[k] for z in Z) - min(z[k] for z in Z) for k in range(6))
        for k in range(6):
            y = [z[k] for z in Z]
            n = len(x)
            mx, my = sum(x) / n, sum(y) / n
            sl = sum((xi - mx) * (yi - my) for xi, yi in zip(x, y)) / sum((xi - mx) ** 2 for xi in x)
            dev = max(abs(yi - (my + sl * (xi - mx))) for xi, yi in zip(x, y))
            devs.append(dev)
            rng.append(100 * dev / (max(y) - min(y)))
            ax[0].plot(x, y, ls=ls, marker="o", ms=3, label=f"{d['measurement_names'][k]} {a}")
        rows.append(f"| {a} | {100 * max(devs) / allrange:.2f} % | " + ", ".join(f"{r:.1f}" for r in rng) + " |")
        for L in SHEARS:
            ax[1 if L == "vertical_shear" else 2].plot(x, [pp(p["hub_loads"], L) for p in sw], ls=ls, marker="o", ms=3,
                                                       label=f"{L.replace('_', ' ')} {a}")
    ax[0].set_ylabel("4/rev shear harmonics / I_b (Eqn 6.93)")
    ax[1].set_ylabel("4/rev vertical shear p-p / I_b")
    ax[2].set_ylabel("4/rev in-plane shears p-p / I_b")
    for a_ in ax:
        a_.set_xlabel("theta_cc (deg)")
        a_.legend(fontsize=6)
    fig.suptitle("8.3 (Figs. 8.10-8.12): linearity, theta_cc from -1/3 to 3 deg, soft-in-plane, mu = 0.3")
    save(fig, os.path.join(figdir, "ch8_linearity.png"), figs)
    V["ch8.linearity_table"] = "\n".join(rows)
    worst = [float(r.split("|")[2].strip().rstrip(" %")) for r in rows]
    V["ch8.v_lin"] = (f"agrees: largest deviation {max(worst):.2f} % of the largest harmonic change" if worst and max(worst) < 2
                      else f"largest deviation {max(worst):.2f} %" if worst else "n/a")


def hist_row(name, d):
    it = d["iterations"]
    cells = []
    for k in (1, 2, 5):
        cells.append(" / ".join(f"{shear_pct(it, k, L):.2f}" for L in SHEARS) if k < len(it) else "-")
    return (f"| {name} | " + " | ".join(cells) + f" | {max_theta(it[1:]):.3f} | "
            + " / ".join(f"{100 * load_ratio(it, len(it) - 1, L):.0f}" for L in MOMENTS)
            + f" | {d['power_change_percent']:+.3f} % |")


def plot_hist(ax, d, label, loads=SHEARS, step=None):
    it = d["iterations"]
    for L in loads:
        ax.plot(range(len(it)), [shear_pct(it, k, L) for k in range(len(it))], marker="o", ms=3,
                label=f"{label} {L.replace('_', ' ')}")


def v_ch9(J, V, R, figs, figdir):
    labels = {"fixed_qs": "fixed gain, QS", "fixed_u": "fixed gain, unsteady", "detg_qs": "deterministic global, QS",
              "detl_qs": "deterministic local, QS", "detg_u": "deterministic global, unsteady",
              "detl_u": "deterministic local, unsteady", "caug_qs": "cautious global, QS", "caul_qs": "cautious local, QS",
              "caug_u": "cautious global, unsteady", "caul_u": "cautious local, unsteady",
              "caug_u_raw": "cautious global, unsteady, report's variances as raw numbers", "lms_u": "LMS, unsteady"}
    rows = []
    for n, lab in labels.items():
        d = J.j("cl_" + n)
        rows.append(hist_row(lab, d) if d else f"| {lab} | did not run or converge | | | | | |")
        if not d:
            V.fail("ch9", n)
    V["ch9.table"] = "\n".join(rows)
    fq, fu, lms = J.j("cl_fixed_qs"), J.j("cl_fixed_u"), J.j("cl_lms_u")
    if fq:
        V["ch9.fixed_qs_5"] = f"{max(shear_pct(fq['iterations'], 5, L) for L in SHEARS):.2f} %"
    if fu:
        V["ch9.fixed_u_2"] = f"{max(shear_pct(fu['iterations'], 2, L) for L in SHEARS):.2f} %"
        V["ch9.fixed_u_vert5"] = f"{shear_pct(fu['iterations'], 5, 'vertical_shear'):.2f} %"
    if fu and lms:
        V["ch9.lms_diff"] = g(max(abs(a - b) for x, y in zip(fu["iterations"], lms["iterations"])
                                  for a, b in zip(x["theta_deg"], y["theta_deg"])), 2) + " deg"
    else:
        V["ch9.lms_diff"] = "n/a"
    for k in ("fixed_qs_5", "fixed_u_2", "fixed_u_vert5"):
        V.setdefault("ch9." + k, "n/a")
    if fq:
        V["ch9.v_fixed_qs"] = "agrees" if max(shear_pct(fq["iterations"], 5, L) for L in SHEARS) < 2 else "differs"
    if fu:
        V["ch9.v_fixed_u2"] = "agrees" if max(shear_pct(fu["iterations"], 2, L) for L in SHEARS) < 5 else "differs"
        v5 = shear_pct(fu["iterations"], 5, "vertical_shear")
        V["ch9.v_fixed_u5"] = ("not reproduced: our vertical shear at iteration 5 is below its iteration-2 value"
                               if v5 < shear_pct(fu["iterations"], 2, "vertical_shear") else "a rise after iteration 2 as in the report")
    if fu and lms:
        dd = max(abs(a - b) for x, y in zip(fu["iterations"], lms["iterations"]) for a, b in zip(x["theta_deg"], y["theta_deg"]))
        V["ch9.v_lms"] = "agrees" if dd < 1e-3 else "differs"
    dl = J.j("cl_detl_u")
    if dl:
        it = dl["iterations"]
        rise = shear_pct(it, 5, "vertical_shear") > shear_pct(it, 2, "vertical_shear")
        V["ch9.v_local"] = (f"vertical {shear_pct(it, 2, 'vertical_shear'):.2f} % at 2, {shear_pct(it, 5, 'vertical_shear'):.2f} % at 5: "
                            + ("rises, as in the report" if rise else "no rise"))
    for k in ("v_fixed_qs", "v_fixed_u2", "v_fixed_u5", "v_lms", "v_local"):
        V.setdefault("ch9." + k, "n/a")
    bq, bu = J.j("cl_fixed_qs"), J.j("cl_fixed_u")
    if bq and bu:
        a = pp(bq["iterations"][0]["hub_loads"], "vertical_shear")
        b = pp(bu["iterations"][0]["hub_loads"], "vertical_shear")
        V["ch9.vert_ratio"] = f"{b / a:.2f} ({b:.4g} vs {a:.4g})"
    else:
        V["ch9.vert_ratio"] = "n/a"
    u, q, am = J.j("r74_full_u_0.3"), J.j("r3_qs_0.3"), J.j("r3_amoff_0.3")
    cells = []
    if u and q and am:
        vu = pp(u["hub_loads"], "vertical_shear")
        cells.append(f"case file (k_m2/l = 0.0165): {vu / pp(q['hub_loads'], 'vertical_shear'):.2f}")
        cells.append(f"against the quasisteady model without apparent mass: {vu / pp(am['hub_loads'], 'vertical_shear'):.2f}")
    for km2 in ("0.010", "0.025"):
        a_, b_ = J.j(f"r3_km2_{km2}_unsteady"), J.j(f"r3_km2_{km2}_quasisteady")
        if a_ and b_:
            cells.append(f"k_m2/l = {km2}: {pp(a_['hub_loads'], 'vertical_shear') / pp(b_['hub_loads'], 'vertical_shear'):.2f}")
    V["ch9.candidates"] = "; ".join(cells) if cells else "n/a"
    # final shears, absolute, global controllers QS vs U
    cg = [(J.j("cl_caug_qs"), J.j("cl_caug_u")), (J.j("cl_detg_qs"), J.j("cl_detg_u"))]
    cells = []
    for q, u in cg:
        if q and u:
            cells.append(f"{pp(q['iterations'][-1]['hub_loads'], 'vertical_shear'):.2e} vs {pp(u['iterations'][-1]['hub_loads'], 'vertical_shear'):.2e}")
    V["ch9.abs_vert"] = "; ".join(cells) if cells else "n/a"
    # step
    rows = []
    base = J.j("r94_base_0.35")
    for n, lab in (("stepg_u", "cautious global"), ("stepl_u", "cautious local")):
        d = J.j("cl_" + n)
        if not (d and base and "step" in d):
            rows.append(f"| {lab} | n/a | | |")
            V.fail("ch9", n)
            continue
        st = d["step"]["iterations"]
        b = base["hub_loads"]
        first = " / ".join(f"{100 * pp(st[0]['hub_loads'], L) / pp(b, L):.1f}" for L in SHEARS)
        last = " / ".join(f"{100 * pp(st[-1]['hub_loads'], L) / pp(b, L):.1f}" for L in SHEARS)
        lat = [100 * pp(s["hub_loads"], "lateral_shear") / pp(b, "lateral_shear") for s in st]
        rows.append(f"| {lab} | {first} | {last} (after {len(st) - 1} iterations) | " + ", ".join(f"{x:.1f}" for x in lat) + " |")
    V["ch9.step_table"] = "\n".join(rows)
    V["ch9.base035"] = (" / ".join(f"{pp(base['hub_loads'], L):.3e}" for L in SHEARS)) if base else "n/a"
    # figures
    fig, ax = plt.subplots(2, 3, figsize=(15, 8))
    groups = [("fixed gain", ["fixed_qs", "fixed_u"]), ("deterministic", ["detg_qs", "detl_qs", "detg_u", "detl_u"]),
              ("cautious", ["caug_qs", "caul_qs", "caug_u", "caul_u"])]
    for gi, (gl, names) in enumerate(groups):
        for n in names:
            d = J.j("cl_" + n)
            if d:
                plot_hist(ax[0, gi], d, labels[n], loads=["vertical_shear"])
                plot_hist(ax[1, gi], d, labels[n], loads=["lateral_shear", "longitudinal_shear"])
        for r in range(2):
            ax[r, gi].set_yscale("log")
            ax[r, gi].set_xlabel("HHC iteration (0 = baseline)")
            ax[r, gi].set_ylabel("4/rev p-p, % of baseline")
            ax[r, gi].legend(fontsize=6)
            ax[r, gi].set_title(f"9.2-9.3: {gl}", fontsize=9)
    fig.suptitle("Chapter IX (Figs. 9.2-9.21): closed-loop shear histories, soft-in-plane, mu = 0.3")
    save(fig, os.path.join(figdir, "ch9_closed_loop_histories.png"), figs)
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    for k, n in enumerate(("caug_u", "caul_u")):
        d = J.j("cl_" + n)
        if d:
            it = d["iterations"]
            for j in range(6):
                ax[k].plot(range(len(it)), [x["theta_deg"][j] for x in it], marker="o", ms=3,
                           label=["theta_0s", "theta_0c", "theta_cs", "theta_cc", "theta_ss", "theta_sc"][j])
        ax[k].set_xlabel("HHC iteration")
        ax[k].set_ylabel("HHC input (deg, Eqn 6.92)")
        ax[k].set_title(f"{labels[n]} (Figs. 9.14-9.19)", fontsize=9)
        ax[k].legend(fontsize=7)
    save(fig, os.path.join(figdir, "ch9_hhc_inputs.png"), figs)
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    for k, (n, lab) in enumerate((("stepg_u", "cautious global"), ("stepl_u", "cautious local"))):
        d = J.j("cl_" + n)
        if d and base and "step" in d:
            st = d["step"]["iterations"]
            for L in SHEARS:
                ax[k].plot(range(len(st)), [pp(s["hub_loads"], L) for s in st], marker="o", label=L.replace("_", " "))
                ax[k].axhline(pp(base["hub_loads"], L), ls=":", color=ax[k].lines[-1].get_color())
        ax[k].set_yscale("log")
        ax[k].set_xlabel("iteration after the step mu 0.3 -> 0.35 (dotted: 0.35 baseline without HHC)")
        ax[k].set_ylabel("4/rev shear p-p / I_b")
        ax[k].set_title(f"9.4 (Figs. 9.25-9.29): {lab}", fontsize=9)
        ax[k].legend(fontsize=7)
    save(fig, os.path.join(figdir, "ch9_step_mu.png"), figs)


ROOT_LOADS = ["axial_shear", "chordwise_shear", "vertical_shear", "feathering_moment", "flapping_moment", "lagging_moment"]


def v_ch10(J, V, R, figs, figdir):
    hl, ar, hl12, ar12, hld, ard = (J.j("cl_" + n) for n in ("hl6", "ar6", "hl12", "ar12", "hl6d", "ar6d"))
    rows = []

    def rep3(key, fmt="{}"):
        return " / ".join(fmt.format(v) for v in R[key]["value"])

    def shears(d):
        it = d["iterations"]
        return " / ".join(f"{shear_pct(it, len(it) - 1, L):.2f}" for L in SHEARS)

    def moms(d, k=None):
        it = d["iterations"]
        k = len(it) - 1 if k is None else k
        return " / ".join(f"{load_ratio(it, k, L):.2f}" for L in MOMENTS)

    if not all((hl, ar, hl12, ar12)):
        V.fail("ch10", "closed loops")
        V["ch10.table"] = "| did not run or converge | | | | |"
    else:
        def root(d, kind, keys):
            it = d["iterations"]
            b, e = it[0]["root_loads"], it[-1]["root_loads"]
            return " / ".join(f"{e[k][kind] / b[k][kind]:.2f}" for k in keys)  # rotating frame: max - min, max |.|

        def fl(d, key):
            ch = floquet_change(d["iterations"], vacuum_names(J.j("modes_" + key)))
            lo = min(v[0] for v in ch.values())
            hi = max(v[1] for v in ch.values())
            l2 = ch.get("lag2")
            return f"{lo:+.2f}..{hi:+.2f} %" + (f" (lag2 {l2[0]:+.2f}..{l2[1]:+.2f} %)" if l2 else "")

        def pw(d):
            it = d["iterations"]
            p0, t0 = it[0]["CP"], it[0]["CT"]
            ps = [100 * (x["CP"] - p0) / p0 for x in it[1:]]
            ts = [100 * (x["CT"] - t0) / t0 for x in it[1:]]
            return f"{min(ps):+.3f}..{max(ps):+.3f} %; thrust {ts[-1]:+.3f} %"
        rows += [
            f"| max HHC input component, 6x6 (deg) | {R['hl_max_angle']['value']} | {max_theta(hl['iterations'][1:]):.3f} | {R['ar_max_angle']['value']} (1.1 intermediate) | {max_theta(ar['iterations'][1:]):.3f} |",
            f"| shears v / lat / long at iteration 5 (% of baseline), 6x6 | {rep3('hl_shears')} (lat, long: <) | {shears(hl)} | {rep3('ar_shears')} (lat, long: <) | {shears(ar)} |",
            f"| baseline vertical / mean in-plane shear | {R['hl_vert_over_inplane']['value']} | {pp(hl['iterations'][0]['hub_loads'], 'vertical_shear') / (0.5 * (pp(hl['iterations'][0]['hub_loads'], 'lateral_shear') + pp(hl['iterations'][0]['hub_loads'], 'longitudinal_shear'))):.2f} | 'much lower' | {pp(ar['iterations'][0]['hub_loads'], 'vertical_shear') / (0.5 * (pp(ar['iterations'][0]['hub_loads'], 'lateral_shear') + pp(ar['iterations'][0]['hub_loads'], 'longitudinal_shear'))):.2f} |",
            f"| hub moments pitch / roll / yaw, iteration 1 (x baseline), 6x6 | - | {moms(hl, 1)} | {rep3('ar_moments_first')} | {moms(ar, 1)} |",
            f"| hub moments pitch / roll / yaw, iteration 5 (x baseline), 6x6 | {rep3('hl_moments')} | {moms(hl)} | {rep3('ar_moments')} | {moms(ar)} |",
            f"| max HHC input component, 12x6 (deg) | {R['hl12_max_angle']['value']} | {max_theta(hl12['iterations'][1:]):.3f} | {R['ar12_max_angle']['value']} | {max_theta(ar12['iterations'][1:]):.3f} |",
            f"| shears v / lat / long, 12x6 (%) | {rep3('hl12_shears')} (no reduction / 20-30 % reduction) | {shears(hl12)} | {rep3('ar12_shears')} (about) | {shears(ar12)} |",
            f"| moments pitch / roll / yaw, 12x6 (x) | {rep3('hl12_moments')} | {moms(hl12)} | {rep3('ar12_moments')} | {moms(ar12)} |",
            f"| root loads max - min, iteration 5 (x baseline) axial / chordwise / vertical shear, feathering / flapping / lagging moment | "
            f"1.25 / 1.25 / 1.4, 10 / 1.7 / 1.5 (10.4) | {root(hl, 'peak_to_peak_total', ROOT_LOADS)} | shears < 1.05, feathering 2.5 | {root(ar, 'peak_to_peak_total', ROOT_LOADS)} |",
            f"| root loads max abs, iteration 5 (x baseline), same order | feathering 4, lagging 1.5, flapping 1.15 (10.4) | {root(hl, 'max_abs', ROOT_LOADS)} | shears ~1, feathering 1.5 | {root(ar, 'max_abs', ROOT_LOADS)} |",
            f"| power change iterations 1-5; thrust change at 5 | +0.58 % then +0.90..+1.03 %; thrust +0.2 % (10.5) | {pw(hl)} | +0.19 % then +0.15 %; thrust -0.06 % | {pw(ar)} |",
            f"| Floquet damping change (% of baseline, + = more stable), iterations 1-5, full linearization | -0.34..+0.58 %, lag2 +27..30 % (10.5) | {fl(hl, 'hingeless_offset5')} | -0.05..+0.04 % | {fl(ar, 'articulated_offset5')} |",
        ]
        hlz, arz = J.j("cl_hl6_frozen"), J.j("cl_ar6_frozen")
        if hlz and arz:
            rows.append(f"| the same, frozen-H linearization | -0.34..+0.58 %, lag2 +27..30 % (10.5) | {fl(hlz, 'hingeless_offset5')} | -0.05..+0.04 % | {fl(arz, 'articulated_offset5')} |")
        else:
            V.fail("ch10", "closed loops with frozen H")
            rows.append("| the same, frozen-H linearization | | did not run or converge | | |")
        if hld and ard:
            rows.append(f"| deterministic global 6x6: max input (deg); shears at 5 (%); moments at 5 (x) | (not in the report) | "
                        f"{max_theta(hld['iterations'][1:]):.3f}; {shears(hld)}; {moms(hld)} | | {max_theta(ard['iterations'][1:]):.3f}; {shears(ard)}; {moms(ard)} |")
        th = hl["trim"], ar["trim"]
        rows.append(f"| trim at mu 0.3: hingeless vs articulated alpha_R; theta_1c | +1 %; -10 % (10.1) | "
                    f"alpha {100 * (th[0]['alpha_deg'] - th[1]['alpha_deg']) / abs(th[1]['alpha_deg']):+.1f} %; "
                    f"theta1c {100 * (th[0]['theta1c_deg'] - th[1]['theta1c_deg']) / abs(th[1]['theta1c_deg']):+.1f} %; "
                    f"theta0 {th[0]['theta0_deg']:.3f} vs {th[1]['theta0_deg']:.3f} deg, theta1s {th[0]['theta1s_deg']:.3f} vs {th[1]['theta1s_deg']:.3f} deg | 'almost identical' theta0, theta1s | |")
        V["ch10.table"] = "\n".join(rows)
        V["ch10.hl_angle"] = f"{max_theta(hl['iterations'][1:]):.3f}"
        txt = (f"largest HHC input component, cautious global: hingeless {max_theta(hl['iterations'][1:]):.3f} deg vs articulated "
               f"{max_theta(ar['iterations'][1:]):.3f} deg (report 4 vs 0.9 deg)")
        if hld and ard:
            txt += (f"; deterministic global: hingeless {max_theta(hld['iterations'][1:]):.3f} vs articulated "
                    f"{max_theta(ard['iterations'][1:]):.3f} deg")
        hm = [load_ratio(hl["iterations"], len(hl["iterations"]) - 1, L) for L in MOMENTS]
        am = [load_ratio(ar["iterations"], len(ar["iterations"]) - 1, L) for L in MOMENTS]
        txt += (f"; hub moments at iteration 5, pitch / roll / yaw: hingeless {hm[0]:.2f} / {hm[1]:.2f} / {hm[2]:.2f} x "
                f"(report 4 / 6 / 250), articulated {am[0]:.2f} / {am[1]:.2f} / {am[2]:.2f} x (report 0.8 / 1.3 / 2.2)")
        V["ch10.v_prose"] = txt
        V["ch10.hl_moments"] = " / ".join(f"{x:.2f}" for x in hm)
        V["ch10.ar_angle"] = f"{max_theta(ar['iterations'][1:]):.3f}"
        fig, ax = plt.subplots(2, 4, figsize=(17, 7.5))
        for ci, (d, lab) in enumerate(((hl, "hingeless 6x6"), (ar, "articulated 6x6"), (hl12, "hingeless 12x6"), (ar12, "articulated 12x6"))):
            plot_hist(ax[0, ci], d, "", loads=SHEARS)
            plot_hist(ax[1, ci], d, "", loads=MOMENTS)
            for r in range(2):
                ax[r, ci].set_yscale("log")
                ax[r, ci].set_xlabel("HHC iteration")
                ax[r, ci].set_ylabel("4/rev p-p, % of baseline")
                ax[r, ci].legend(fontsize=6)
                ax[r, ci].set_title(f"{lab}: {'shears' if r == 0 else 'moments'}", fontsize=9)
        fig.suptitle("Chapter X (Figs. 10.2-10.3, 10.5-10.6, 10.8-10.9, 10.12-10.13): cautious global, unsteady, mu = 0.3")
        save(fig, os.path.join(figdir, "ch10_histories.png"), figs)
        fig, ax = plt.subplots(1, 2, figsize=(12, 4))
        for k, (d, lab) in enumerate(((hl, "hingeless"), (ar, "articulated"))):
            it = d["iterations"]
            for L in ROOT_LOADS:
                ax[k].plot(range(len(it)), [x["root_loads"][L]["peak_to_peak_total"] / it[0]["root_loads"][L]["peak_to_peak_total"] for x in it],
                           marker="o", ms=3, label=L.replace("_", " "))
            ax[k].set_xlabel("HHC iteration")
            ax[k].set_ylabel("rotating root load, (max - min) / baseline")
            ax[k].set_title(f"10.4 (Figs. 10.15-10.16): {lab}, 6x6", fontsize=9)
            ax[k].legend(fontsize=7)
        save(fig, os.path.join(figdir, "ch10_root_loads.png"), figs)
    for k in ("hl_angle", "ar_angle", "v_prose", "hl_moments"):
        V.setdefault("ch10." + k, "n/a")


def v_ch11(J, V, R, figs, figdir):
    d = J.j("phase_oh6a")
    cau, det = J.j("cl_oh_cau"), J.j("cl_oh_det")
    rows = []
    if d:
        base = d["baseline"]["hub_loads"]
        fig, ax = plt.subplots(1, 3, figsize=(15, 4))
        mins = {}
        below_all = {}
        for c_i, (ck, cl) in enumerate((("theta_0", "collective"), ("theta_c", "cos psi (longitudinal)"), ("theta_s", "sin psi (lateral)"))):
            pts = d["channels"][ck]
            ph = [p["phase_deg"] for p in pts]
            for L in SHEARS:
                y = [100 * pp(p["hub_loads"], L) / pp(base, L) for p in pts]
                ax[c_i].plot(ph, y, label=L.replace("_", " "))
                k = min(range(len(y)), key=lambda i: y[i])
                mins[(ck, L)] = (ph[k], y[k])
            ok = [p_ for p_, p in zip(ph, pts) if all(pp(p["hub_loads"], L) < pp(base, L) for L in SHEARS)]
            below_all[ck] = arcs(ok, ph[1] - ph[0])
            ax[c_i].axhline(100, color="k", lw=0.5)
            ax[c_i].set_xlabel("HHC phase phi (deg), theta = 1/3 deg sin(4 psi - phi)")
            ax[c_i].set_ylabel("4/rev p-p, % of baseline")
            ax[c_i].set_title(f"OH-6A, {cl} input", fontsize=9)
            ax[c_i].legend(fontsize=7)
        fig.suptitle("11.3 (Figs. 11.3-11.5): OH-6A, mu = 0.253, unsteady, full trim: hub shears vs HHC phase (10-deg steps)")
        save(fig, os.path.join(figdir, "ch11_oh6a_phase.png"), figs)
        rows.append(f"| lateral (sin psi, theta_s) input: phase of minimum lateral shear | {R['oh_phase_lat_min']['value']} deg (11.3) | "
                    f"{mins[('theta_s', 'lateral_shear')][0]:.0f} deg ({mins[('theta_s', 'lateral_shear')][1]:.0f} %) | phase convention (see text) |")
        rows.append(f"| lateral (sin psi, theta_s) input: phase of minimum vertical shear | {R['oh_phase_vert_min']['value']} deg (11.3) | "
                    f"{mins[('theta_s', 'vertical_shear')][0]:.0f} deg ({mins[('theta_s', 'vertical_shear')][1]:.0f} %) | |")
        sep_ours = abs((mins[('theta_s', 'lateral_shear')][0] - mins[('theta_s', 'vertical_shear')][0] + 180) % 360 - 180)
        rows.append(f"| separation of the two minima (convention-free) | {abs(R['oh_phase_lat_min']['value'] - R['oh_phase_vert_min']['value'])} deg | {sep_ours:.0f} deg | |")
        rows.append(f"| collective input: lowest vertical shear | above baseline at every phase (11.3) | {mins[('theta_0', 'vertical_shear')][1]:.0f} % at {mins[('theta_0', 'vertical_shear')][0]:.0f} deg | |")
        rows.append(f"| phases reducing all three shears: lateral; longitudinal | exist for both (11.3) | {below_all['theta_s']}; {below_all['theta_c']} | |")
        rows.append(f"| baseline vertical / mean in-plane shear | {R['oh_vert_over_inplane']['value']} (11.3) | "
                    f"{pp(base, 'vertical_shear') / (0.5 * (pp(base, 'lateral_shear') + pp(base, 'longitudinal_shear'))):.2f} | |")
        V["ch11.sep"] = f"{sep_ours:.0f}"
    else:
        V.fail("ch11", "phase")
        V["ch11.sep"] = "n/a"
    for dd, lab in ((cau, "cautious global"), (det, "deterministic global"), (J.j("cl_oh_cau_frozen"), "cautious global, frozen H")):
        if not dd:
            rows.append(f"| {lab} | | did not run or converge | |")
            V.fail("ch11", lab)
            continue
        if lab.endswith("frozen H"):  # only the stability tracking differs (the loads are the same response)
            ch = floquet_change(dd["iterations"], vacuum_names(J.j("modes_oh6a")))
            l2 = ch.get("lag2")
            others = [v for k, v in ch.items() if k != "lag2"]
            rows.append(f"| {lab}: Floquet damping change (+ = more stable) | lag2 +18 %, others <= 4 % (11.5) | lag2 "
                        + (f"{l2[0]:+.2f}..{l2[1]:+.2f} %" if l2 else "n/a")
                        + f", others {min(v[0] for v in others):+.2f}..{max(v[1] for v in others):+.2f} % | |")
            continue
        it = dd["iterations"]
        rows.append(f"| {lab}, iteration 5: shears v / lat / long (% of baseline) | < {R['oh_shears_pct']['value']} % all three (11.4) | "
                    + " / ".join(f"{shear_pct(it, len(it) - 1, L):.2f}" for L in SHEARS) + " | |")
        rows.append(f"| {lab}: moments pitch / roll / yaw (x baseline) | 5.3 / 2.4 / no increase (11.4) | "
                    + " / ".join(f"{load_ratio(it, len(it) - 1, L):.2f}" for L in MOMENTS) + " | |")
        rows.append(f"| {lab}: max HHC input component; collective inputs theta_0s, theta_0c at 5 | collective 'essentially zero' (11.4) | "
                    f"{max_theta(it[1:]):.3f} deg; {it[-1]['theta_deg'][0]:+.3f}, {it[-1]['theta_deg'][1]:+.3f} deg | |")
        ch = floquet_change(it, vacuum_names(J.j("modes_oh6a")))
        l2 = ch.get("lag2")
        others = [v for k, v in ch.items() if k != "lag2"]
        rows.append(f"| {lab}: power change at 5; Floquet damping change (+ = more stable) | +0.5 %; lag2 +18 %, others <= 4 % (11.5) | "
                    f"{dd['power_change_percent']:+.3f} %; lag2 " + (f"{l2[0]:+.2f}..{l2[1]:+.2f} %" if l2 else "n/a")
                    + f", others {min(v[0] for v in others):+.2f}..{max(v[1] for v in others):+.2f} % | |")
    V["ch11.table"] = "\n".join(rows)
    if cau and det:
        fig, ax = plt.subplots(1, 3, figsize=(15, 4))
        for dd, lab, ls in ((cau, "cautious", "-"), (det, "deterministic", "--")):
            it = dd["iterations"]
            for j in range(6):
                ax[0].plot(range(len(it)), [x["theta_deg"][j] for x in it], ls=ls, marker="o", ms=3,
                           label=f"{['theta_0s', 'theta_0c', 'theta_cs', 'theta_cc', 'theta_ss', 'theta_sc'][j]} {lab}")
            plot_hist(ax[1], dd, lab, loads=SHEARS)
            plot_hist(ax[2], dd, lab, loads=MOMENTS)
        ax[0].set_ylabel("HHC input (deg)")
        for a_ in ax[1:]:
            a_.set_yscale("log")
            a_.set_ylabel("4/rev p-p, % of baseline")
        for a_ in ax:
            a_.set_xlabel("HHC iteration")
            a_.legend(fontsize=5)
        fig.suptitle("11.4 (Figs. 11.6-11.8): OH-6A, mu = 0.253, global controllers, unsteady")
        save(fig, os.path.join(figdir, "ch11_oh6a_closed_loop.png"), figs)


def theodorsen(k):
    """Theodorsen's C(k) = H1(k) / (H1(k) + i H0(k)), Hankel functions of the second kind."""
    from scipy.special import hankel2
    h1, h0 = hankel2(1, k), hankel2(0, k)
    return h1 / (h1 + 1j * h0)


def v_ext(J, V, R, figs, figdir, quick):
    rows = []
    for n, what in (("verify_velocities", "derived velocities vs printed 4.44-4.47"),
                    ("verify_jacobians", "analytic Jacobians vs Ceres central differences"),
                    ("verify_ordering", "ordered vs implicit kernels: truncation exponents"),
                    ("verify_consistency", "kernels vs GiNaC at 32 digits")):
        d = J.j(n)
        if n not in J.jobs:
            rows.append(f"| {what} | `hhc-verify {n.split('_')[1]}` | {QUICK_MARK} | |")
            continue
        if not d:
            rows.append(f"| {what} | `hhc-verify {n.split('_')[1]}` | FAILED (exit {J.res[n]['rc']}) | |")
            V.fail("ext", n)
            continue
        checks = d["checks"]
        npass = sum(1 for c in checks if c["passed"])
        if n == "verify_velocities":
            det = ", ".join(f"{c['name'].split(':')[1]}: {'identical' if c.get('identical_to_printed') else 'differs only by ' + str(len(c.get('derived_minus_printed_terms', []))) + ' documented OCR terms' if not c.get('unexplained_terms') else 'UNEXPLAINED terms'}" for c in checks)
        elif n == "verify_ordering":
            det = f"worst exponent deficit {max(c.get('worst_exponent_deficit', 0) for c in checks):.3f} (margin {checks[0].get('exponent_margin')})"
        else:
            det = f"max relative error {max(c.get('max_relative_error', 0) for c in checks):.1e} (tolerance {checks[0].get('tolerance')}, {checks[0].get('samples')} samples per kernel)"
        rows.append(f"| {what} | `hhc-verify {n.split('_')[1]}` | {npass} of {len(checks)} checks pass; {det} | {J.res[n]['time']:.1f} s |")
    V["ext.verify_table"] = "\n".join(rows)
    # gtests
    asserted = {
        "structure_beam.RotatingCantileverMatchesHamzaCherifHoumat": "first flap frequency of a uniform rotating cantilever vs Hamza-Cherif & Houmat (ICAS 2004, Table 2), Omega_bar 2-10, 10 elements, within 0.1 % (docs/structure.md records +0.000..+0.002 %)",
        "structure_beam.NonrotatingCantileverEulerBernoulli": "3.5160, 22.0345, 10 elements, 1e-4 relative",
        "structure_beam.ArticulatedRigidBladeMatchesHingeOffsetFormulas": "nu_flap^2 = 1 + 3e/(2(1-e)), nu_lag^2 = 3e/(2(1-e)), e = 0..0.2, 1e-6 in nu^2",
        "structure_beam.ArticulatedHingeSpringAddsToCentrifugalStiffness": "nu^2 gains K/I_b",
        "structure_beam.UniformTorsionMatchesClosedForm": "nu^2 = GJ (pi/2)^2/I_m + (I_m2 - I_m3)/I_m, 40 elements, 1e-6",
        "ResponseFloquet.RigidFlapGammaOver16": "rigid flapping blade, Eqn 4.29: real parts -gamma/16 within 1e-6, sum -gamma/8 within 2e-6, mu = 0, 0.25, 0.5",
        "ResponseFloquet.ReverseFlowRaisesTheMeanDamping": "Eqn 4.31: sum of flap exponents = -(gamma/2)<int x^2 |x + mu sin psi| dx> within 2e-5, mu = 0.25, 0.5",
        "ResponseFloquet.HoverLimit": "Floquet at mu = 0 = hover eigenvalues within 1e-6 (soft and stiff in-plane, QS and unsteady)",
        "ResponseUnsteady.HarmonicSolutionMatchesDirectIntegration": "finite-state H/Q per harmonic vs RK4 integration of Eqn 4.21 within 1e-6 (n = 1, 4, 8); steady H = Q/2 exactly; |H/Q| < 1e-3 at high reduced frequency (Theodorsen C -> 1/2)",
        "HubLoads.HoverThrustMatchesBladeElementTheory": "stiff blade hover C_T / C_T(blade-element theory) = 1 within 1e-3 (docs/hubloads.md records 0.0047472 vs 0.0047453, 4e-4)",
        "HubLoads.ArticulatedZeroOffsetFlapMomentIsTheElasticTermOnly": "articulated, zero offset: root flap moment = elastic terms of the rigid-flap modal equation within 1e-12 of the hinge moment scale; below 1e-4 of the hingeless blade's",
        "FlapTrimClassical.ArticulatedRigidBladeMatchesJohnsonAndGessowMyers": "flap trim vs Johnson / Gessow-Myers closed forms, 8 cases, bound 1e-12 (docs/trim.md records 2.3e-15)",
        "FlapTrimReverseFlow.ThrustDecrementMatchesClosedForm": "reverse-flow thrust decrement vs closed form -(4 mu^3 theta0/(9 pi) + lambda mu^2/4), 1e-9 relative",
    }
    rows = []
    for exe, flt in GTESTS:
        n = "gtest_" + flt
        if quick:
            st = QUICK_MARK
        elif n not in J.jobs:
            st = f"not run: {exe} not built in --bin"
        else:
            r = J.res[n]
            st = ("passed" if r["rc"] == 0 and "[  PASSED  ] 1 test" in r["stdout"] else f"FAILED (exit {r['rc']})") + f" ({r['time']:.1f} s)"
            if r["rc"] != 0:
                V.fail("ext", flt)
        rows.append(f"| `{flt}` ({exe}) | {asserted[flt]} | {st} |")
    V["ext.gtest_table"] = "\n".join(rows)
    # Theodorsen: the finite-state H/Q of response/unsteady.cpp (docs/response.md section 2) as a
    # lift-deficiency function C = 1/2 + H/Q against Theodorsen's exact C(k).
    try:
        kk = [0.01 * 1.12 ** i for i in range(60)]
        kk = [k for k in kk if k <= 5.0]
        kbar = 20.0  # the blade parameter U_y0''/bR; the reduced frequency is n / kbar
        errs = []
        approx, exact = [], []
        for kr in kk:
            n = kr * kbar
            hq = complex(0.006825 * kbar ** 2, 0.10805 * n * kbar) / complex(0.01365 * kbar ** 2 - n ** 2, 0.3455 * n * kbar)
            ca = 0.5 + hq
            ce = complex(theodorsen(kr))
            approx.append(ca)
            exact.append(ce)
            errs.append(abs(ca - ce))
        V["ext.theodorsen_max"] = f"{max(errs):.3f}"
        V["ext.theodorsen_k"] = f"{kk[errs.index(max(errs))]:.2f}"
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        ax[0].semilogx(kk, [c.real for c in exact], label="Re C(k), Theodorsen")
        ax[0].semilogx(kk, [c.real for c in approx], "--", label="Re (1/2 + H/Q), finite state (4.21-4.22)")
        ax[0].semilogx(kk, [c.imag for c in exact], label="Im C(k), Theodorsen")
        ax[0].semilogx(kk, [c.imag for c in approx], "--", label="Im (1/2 + H/Q), finite state")
        ax[0].set_xlabel("reduced frequency k = omega b / U")
        ax[0].set_ylabel("lift deficiency function")
        ax[0].legend(fontsize=7)
        ax[1].semilogx(kk, errs)
        ax[1].set_xlabel("reduced frequency k")
        ax[1].set_ylabel("|C_finite-state - C_Theodorsen|")
        fig.suptitle("External check: the finite-state unsteady model vs Theodorsen's function")
        save(fig, os.path.join(figdir, "ext_theodorsen.png"), figs)
    except ImportError:
        V["ext.theodorsen_max"] = "n/a (scipy missing)"
        V["ext.theodorsen_k"] = "n/a"
    # momentum / blade-element power at mu = 0.3 (full trim, unsteady), from our response
    d = J.j("r74_full_u_0.3")
    if d:
        import tomllib
        with open(os.path.join(ROOT, case("soft_inplane")), "rb") as fh:
            c = tomllib.load(fh)
        mu, lam, CT, CP = d["mu"], d["trim"]["lambda"], d["CT"], d["CP"]
        sig, cd0, fA = c["rotor"]["solidity"], c["rotor"]["cd0"], c["rotor"]["fuselage_drag_area"]
        li = CT / (2 * math.sqrt(mu * mu + lam * lam))
        est = CT * li + sig * cd0 / 8 * (1 + 3 * mu * mu) + 0.5 * fA * mu ** 3
        est465 = CT * li + sig * cd0 / 8 * (1 + 4.65 * mu * mu) + 0.5 * fA * mu ** 3
        V["ext.power"] = (f"C_P = {CP:.4e} vs C_T lambda_i ({CT * li:.2e}) + sigma c_d0/8 (1 + 3 mu^2) ({sig * cd0 / 8 * (1 + 3 * mu * mu):.3e}) "
                          f"+ 1/2 (f/A) mu^3 ({0.5 * fA * mu ** 3:.3e}) = {est:.4e}: {100 * (CP - est) / est:+.1f} % "
                          f"(with 1 + 4.65 mu^2: {est465:.4e}, {100 * (CP - est465) / est465:+.1f} %)")
    else:
        V["ext.power"] = QUICK_MARK if quick else "n/a (response failed)"


# --------------------------------------------------------------------------------------------
# Section 8: implicit vs ordered, end to end (docs/ordering.md section 6)
# --------------------------------------------------------------------------------------------
ORD_STUDY = os.path.join(ROOT, "docs", "formulations", "study.json")
ORD_MAIN = ("implicit", "ordered", "ordered-report")


def ord_module():
    import importlib.util
    spec = importlib.util.spec_from_file_location("formulations_study", os.path.join(ROOT, "scripts", "formulations_study.py"))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def rng(v, fmt="{:.0f}"):
    v = [x for x in v if x is not None]
    if not v:
        return "n/a"
    lo, hi = min(v), max(v)
    return fmt.format(lo) if fmt.format(lo) == fmt.format(hi) else fmt.format(lo) + " to " + fmt.format(hi)


def v_ord(J, V, R, figs, figdir):
    with open(ORD_STUDY) as fh:
        study = json.load(fh)
    fs = ord_module()
    results = study["results"]
    meta = study["meta"]
    V["ord.meta"] = f"commit {meta['commit']}, {meta['date']}:\n\n```\n{meta['command']}\n```"
    # Side by side: per case, aero, mu, the three formulations.
    rows = []
    key = lambda p: (p["aero"], p["mu"], p["formulation"])
    for r in results:
        name = os.path.splitext(os.path.basename(r["case"]))[0]
        pts = {key(p): p for p in r["points"]}
        for aero in r["aero"]:
            for mu in r["mu"]:
                for fm in ORD_MAIN:
                    p = pts.get((aero, mu, fm))
                    if not p:
                        continue
                    if not p["converged"]:
                        rows.append(f"| {name} | {aero} | {mu:g} | {fm} | not converged ({p['diagnostics']['stage']}) |"
                                    + " |" * 6)
                        continue
                    t, h = p["trim"], p["hub_loads"]
                    pp = " / ".join(f"{h[k]['peak_to_peak']:.2e}" for k in SHEARS)
                    c = p.get("closed_loop", {})
                    cl = f"{c['final_ratio']:.1e}" if c else "—"
                    d = p.get("relative_to_implicit")
                    if fm == "implicit" or not d:
                        rows.append(f"| {name} | {aero} | {mu:g} | {fm} | {t['theta0_deg']:.2f} / {t['alpha_deg']:.2f} | "
                                    f"{pp} | | | | {cl} | |")
                        continue
                    dpp = " / ".join(f"{100 * d['hub_pp_relative'][k]:+.0f}" for k in SHEARS)
                    oi = c.get("on_implicit_ratio") if c else None
                    rows.append(f"| {name} | {aero} | {mu:g} | {fm} | {t['theta0_deg']:.2f} / {t['alpha_deg']:.2f} | {pp} | "
                                f"{dpp} | {d['floquet_real_max_abs_difference']:.4f} | "
                                f"{100 * d['T_relative']:+.0f} % | {cl} | {'—' if oi is None else f'{oi:.2f}'} |")
    V["ord.side_table"] = "\n".join(rows)
    rk = fs.restore_ranking(results)
    V["ord.ranking"] = rk.split("\n\n", 1)[1].strip() if "\n\n" in rk else "n/a (no restore formulation in the study)"
    V["ord.ranking_points"] = rk.split(" points")[0].split("over ")[-1] if rk else "0"
    # The numbers of the verdict (mu 0.1-0.4 unless said; both cases and aerodynamic models).
    def pts_of(fm, mu_min=0.0):
        for r in results:
            for p in r["points"]:
                if p["formulation"] == fm and p["converged"] and p["mu"] >= mu_min - 1e-12 and "relative_to_implicit" in p:
                    yield p
    trim_max = lambda fm, mu_max=1.0: max(max(abs(p["relative_to_implicit"]["trim_deg"][k]) for k in ("theta0", "theta1s", "theta1c"))
                                          for p in pts_of(fm) if p["mu"] <= mu_max + 1e-12)
    V["ord.trim_ordered"] = f"{trim_max('ordered'):.2f}"
    V["ord.alpha_ordered"] = f"{max(abs(p['relative_to_implicit']['trim_deg']['alpha']) for p in pts_of('ordered')):.2f}"
    V["ord.trim_report_03"] = f"{trim_max('ordered-report', 0.3):.2f}"
    V["ord.trim_report_04"] = f"{trim_max('ordered-report'):.2f}"
    V["ord.floquet_ordered"] = f"{max(p['relative_to_implicit']['floquet_real_max_abs_difference'] for p in pts_of('ordered')):.4f}"
    V["ord.floquet_report_03"] = f"{max(p['relative_to_implicit']['floquet_real_max_abs_difference'] for p in pts_of('ordered-report') if p['mu'] <= 0.3 + 1e-12):.4f}"
    V["ord.lat_ordered"] = rng([100 * p["relative_to_implicit"]["hub_pp_relative"]["lateral_shear"] for p in pts_of("ordered", 0.2)], "{:+.0f}")
    V["ord.vert_report"] = rng([100 * p["relative_to_implicit"]["hub_pp_relative"]["vertical_shear"] for p in pts_of("ordered-report")], "{:+.0f}")
    V["ord.T_ordered"] = rng([100 * p["relative_to_implicit"]["T_relative"] for p in pts_of("ordered")])
    V["ord.T_report"] = rng([100 * p["relative_to_implicit"]["T_relative"] for p in pts_of("ordered-report")])
    cl = lambda fm, k: [p["closed_loop"][k] for p in pts_of(fm) if "closed_loop" in p and p["closed_loop"][k] is not None]
    V["ord.cl_own"] = rng(cl("implicit", "final_ratio") + cl("ordered", "final_ratio") + cl("ordered-report", "final_ratio"), "{:.0e}")
    V["ord.cl_settled"] = "all" if all(p["closed_loop"]["settled"] for fm in ORD_MAIN for p in pts_of(fm) if "closed_loop" in p) else "not all"
    V["ord.cl_points"] = str(sum(1 for fm in ORD_MAIN for p in pts_of(fm) if "closed_loop" in p))
    V["ord.on_impl_ordered"] = rng(cl("ordered", "on_implicit_ratio"), "{:.2f}")
    V["ord.on_impl_report"] = rng(cl("ordered-report", "on_implicit_ratio"), "{:.2f}")
    th = lambda fm: [100 * p["relative_to_implicit"]["closed_loop"]["theta_final_relative"] for p in pts_of(fm)
                     if "closed_loop" in p["relative_to_implicit"]]
    V["ord.theta_ordered"] = rng(th("ordered"))
    V["ord.theta_report"] = rng(th("ordered-report"))
    nconv = sum(1 for r in results for p in r["points"] if p["converged"])
    V["ord.points"] = f"{nconv} of {sum(len(r['points']) for r in results)}"
    # The fresh point against the study's.
    fresh = J.j("ord_fresh")
    if not fresh:
        V["ord.fresh"] = "the fresh run failed (" + J.failure("ord_fresh") + ")"
    else:
        from_study = {}
        for r in results:
            if r["case"].endswith("soft_inplane.toml"):
                for p in r["points"]:
                    if p["aero"] == "quasisteady" and p["mu"] == 0.3 and p["formulation"] in ORD_MAIN:
                        from_study[p["formulation"]] = p
        worst = 0.0
        n = 0
        for p in fresh["points"]:
            q = from_study.get(p["formulation"])
            if not q:
                continue
            a, b = p["relative_to_implicit"], q["relative_to_implicit"]
            vals = [(a["hub_pp_max_abs_relative"], b["hub_pp_max_abs_relative"]), (a["T_relative"], b["T_relative"]),
                    (p["closed_loop"]["on_implicit_ratio"], q["closed_loop"]["on_implicit_ratio"]),
                    (p["floquet_max_real"], q["floquet_max_real"])]
            for x, y in vals:
                worst = max(worst, abs(x - y))
                n += 1
        V["ord.fresh"] = (f"soft-in-plane, quasisteady, mu 0.3, {len(fresh['points'])} formulations run by this dossier: "
                          f"largest difference to the study over {n} values (largest relative pp change, relative T "
                          f"change, on-implicit |Z|/|Z0|, largest Floquet real part) {worst:.1e}")
    # Figures: the N_b/rev shears per formulation, and the closed loop.
    fig, axes = plt.subplots(len(results), 3, figsize=(14, 3.6 * len(results)), squeeze=False)
    styles = {"quasisteady": "-", "unsteady": "--"}
    for i, r in enumerate(results):
        name = os.path.splitext(os.path.basename(r["case"]))[0]
        for aero in r["aero"]:
            for fm in ORD_MAIN:
                ps = sorted((p for p in r["points"] if p["aero"] == aero and p["formulation"] == fm and p["converged"]),
                            key=lambda p: p["mu"])
                for j, k in enumerate(SHEARS):
                    axes[i][j].semilogy([p["mu"] for p in ps], [p["hub_loads"][k]["peak_to_peak"] for p in ps],
                                        "o" + styles[aero], label=f"{fm} ({aero[:5]})")
        for j, k in enumerate(SHEARS):
            axes[i][j].set_title(f"{name}: 4/rev pp {k.replace('_', ' ')} / I_b", fontsize=9)
            axes[i][j].set_xlabel("mu")
            axes[i][j].grid(True, alpha=0.3)
        axes[i][0].legend(fontsize=7)
    save(fig, os.path.join(figdir, "ord_hub_shears.png"), figs)
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8), squeeze=False)
    for r in results:
        name = os.path.splitext(os.path.basename(r["case"]))[0]
        for aero in r["aero"]:
            for fm in ("ordered", "ordered-report"):
                ps = sorted((p for p in r["points"] if p["aero"] == aero and p["formulation"] == fm and p["converged"]
                             and "closed_loop" in p), key=lambda p: p["mu"])
                lab = f"{name} {aero[:5]} {fm}"
                axes[0][0].plot([p["mu"] for p in ps], [p["closed_loop"]["on_implicit_ratio"] for p in ps], "o" + styles[aero], label=lab)
                axes[0][1].plot([p["mu"] for p in ps], [100 * p["relative_to_implicit"]["T_relative"] for p in ps], "o" + styles[aero], label=lab)
    axes[0][0].set_title("its HHC command on the implicit rotor: |Z| / |Z0|", fontsize=9)
    axes[0][1].set_title("||T - T_implicit|| / ||T_implicit|| (%)", fontsize=9)
    for ax in axes[0]:
        ax.set_xlabel("mu")
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=6)
    save(fig, os.path.join(figdir, "ord_closed_loop.png"), figs)


def v_top(J, V, R):
    """The three largest remaining differences (numbers only; the ranking is in the template)."""
    for k in ("ch8t.qs_vc_ratio", "ch8t.u_vc_ratio", "ch10.hl_angle", "ch73.vert_ratio_03", "ch9.vert_ratio"):
        V.setdefault(k, "n/a")


# --------------------------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------------------------
def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True, help="folder with hhcsim and hhc-verify (e.g. build/bin)")
    ap.add_argument("--out", required=True, help="docs folder: writes OUT/validation.md and OUT/figures/dossier/")
    ap.add_argument("--quick", action="store_true", help="a small subset (for the ctest)")
    ap.add_argument("--work", help="folder for the runs' CSV files and results.json (default: a temporary folder, removed)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="commands run at once (default: os.cpu_count(); 1: one after the other); the dossier is "
                         "the same for every value apart from its timings")
    ap.add_argument("--dump-values", help="also write every computed value to this JSON file")
    ap.add_argument("--reuse", action="store_true",
                    help="development: reuse the runs saved in --work/results.json by an earlier run instead of running")
    ap.add_argument("--template", default=os.path.join(ROOT, "docs", "validation.md.in"))
    ap.add_argument("--report-values", default=os.path.join(ROOT, "scripts", "dossier_report_values.json"))
    a = ap.parse_args()
    if a.jobs < 1:
        sys.stderr.write(f"dossier.py: --jobs {a.jobs}: expected a positive number of commands run at once\n")
        return 2
    t0 = time.time()
    for exe in ("hhcsim", "hhc-verify"):
        if not os.access(os.path.join(a.bin, exe), os.X_OK):
            sys.stderr.write(f"dossier.py: --bin {a.bin}: no executable {exe} (expected the build's bin folder)\n")
            return 2
    for p, what in ((a.template, "--template"), (a.report_values, "--report-values")):
        if not os.path.isfile(p):
            sys.stderr.write(f"dossier.py: {what} {p}: file not found\n")
            return 2
    try:
        with open(a.report_values) as fh:
            R = json.load(fh)
    except json.JSONDecodeError as e:
        sys.stderr.write(f"dossier.py: {a.report_values}: not valid JSON ({e})\n")
        return 2
    with open(a.template) as fh:
        template = fh.read()
    figdir = os.path.join(a.out, "figures", "dossier")
    os.makedirs(figdir, exist_ok=True)
    work = a.work or tempfile.mkdtemp(prefix="hhc-dossier-")
    os.makedirs(work, exist_ok=True)
    J = Jobs(os.path.abspath(a.bin), os.path.abspath(work))
    define_jobs(J, a.quick)
    saved = os.path.join(work, "results.json")
    if a.reuse:
        if not (a.work and os.path.isfile(saved)):
            sys.stderr.write(f"dossier.py: --reuse needs --work with a results.json from an earlier run ({saved})\n")
            return 2
        with open(saved) as fh:
            J.res = json.load(fh)
        missing_runs = [n for n in J.jobs if n not in J.res]
        if missing_runs:
            sys.stderr.write("dossier.py: --reuse: not in results.json, left out: " + ", ".join(missing_runs) + "\n")
            for n in missing_runs:
                del J.jobs[n]
    else:
        J.run_all(a.jobs)
        with open(saved, "w") as fh:
            json.dump(J.res, fh)
    t_runs = time.time() - t0
    V = Values()
    figs = []
    steps = [("modes", lambda: v_modes(J, V, R)), ("ch8t", lambda: v_ch8t(J, V, R, figs, figdir)),
             ("ext", lambda: v_ext(J, V, R, figs, figdir, a.quick))]
    if not a.quick:
        steps += [("ch72", lambda: v_ch72(J, V, R, figs, figdir)), ("ch73", lambda: v_ch73(J, V, R, figs, figdir)),
                  ("ch715", lambda: v_ch715(J, V, R, figs, figdir)), ("ch74", lambda: v_ch74(J, V, R, figs, figdir)),
                  ("ch8", lambda: v_ch8(J, V, R, figs, figdir)), ("ch9", lambda: v_ch9(J, V, R, figs, figdir)),
                  ("ch10", lambda: v_ch10(J, V, R, figs, figdir)), ("ch11", lambda: v_ch11(J, V, R, figs, figdir)),
                  ("ord", lambda: v_ord(J, V, R, figs, figdir))]
    for name, fn in steps:
        try:
            fn()
        except (KeyError, TypeError, ValueError, ZeroDivisionError, IndexError, OSError) as e:
            V.fail(name, f"{type(e).__name__}: {e}")
            sys.stderr.write(f"dossier.py: group {name} failed: {type(e).__name__}: {e}\n")
    v_top(J, V, R)
    if not a.quick:
        for fig in sorted(set(re.findall(r"\(figures/dossier/([A-Za-z0-9_.]+\.png)\)", template))):
            if fig not in figs:
                V.fail("figures", f"{fig} referenced by the template but not written")
    failed_runs = [n for n in J.jobs if not J.ok(n) and n not in J.may_fail]
    expected = [n for n in J.jobs if not J.ok(n) and n in J.may_fail]
    V["meta.command"] = ("/usr/bin/python3 scripts/dossier.py --bin " + a.bin + " --out " + a.out + (" --quick" if a.quick else ""))
    V["meta.runs"] = str(len(J.jobs))
    V["meta.failed_runs"] = ", ".join(f"{n} (exit {J.res[n]['rc']})" for n in failed_runs) if failed_runs else "none"
    V["meta.failed_groups"] = "; ".join(V.failed) if V.failed else "none"
    V["meta.expected_nonzero"] = ", ".join(f"{n} (exit {J.res[n]['rc']})" for n in expected) if expected else "none"
    V["meta.figures"] = str(len(figs))
    V["meta.date"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    V["meta.mode"] = "quick subset" if a.quick else "full"
    if a.dump_values:
        with open(a.dump_values, "w") as fh:
            json.dump(dict(V), fh, indent=1)
    # fill
    names = re.findall(r"\{\{([A-Za-z0-9_]+\.[A-Za-z0-9_]+)\}\}", template)
    missing = []

    def repl(m):
        key = m.group(1)
        if key in V:
            V.__dict__.setdefault("used", set()).add(key)
            return str(V[key])
        group = key.split(".")[0]
        if a.quick and group not in QUICK_GROUPS:
            return QUICK_MARK
        missing.append(key)
        return "n/a"
    V["meta.elapsed"] = "{{meta.elapsed}}"
    out = re.sub(r"\{\{([A-Za-z0-9_]+\.[A-Za-z0-9_]+)\}\}", repl, template)
    elapsed = time.time() - t0
    out = out.replace("{{meta.elapsed}}", f"{elapsed:.0f} s ({t_runs:.0f} s in {len(J.jobs)} runs, {a.jobs} in parallel)")
    leftover = re.findall(r"\{\{[^}]*\}\}", out)
    if missing or leftover:
        sys.stderr.write("dossier.py: placeholders without a value: " + ", ".join(sorted(set(missing))) +
                         (" ; malformed: " + ", ".join(leftover) if leftover else "") + "\n")
        return 1
    if not a.quick:  # the figure folder holds exactly this run's figures
        for old in os.listdir(figdir):
            if old.endswith(".png") and old not in figs:
                os.remove(os.path.join(figdir, old))
                sys.stderr.write(f"dossier.py: removed stale figure {old}\n")
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)
    target = os.path.join(a.out, "validation.md")
    tmp = target + ".tmp.%d" % os.getpid()
    with open(tmp, "w") as fh:
        fh.write(out)
    os.replace(tmp, target)
    sys.stderr.write(f"dossier.py: wrote {target} and {len(figs)} figures in {figdir} ({elapsed:.0f} s; "
                     f"{len(failed_runs)} runs failed; {len(V.failed)} groups incomplete; {len(names)} placeholders)\n")
    if failed_runs or V.failed:
        for n in failed_runs:
            sys.stderr.write(f"dossier.py: {n}: exit {J.res[n]['rc']}: {' '.join(J.res[n]['argv'])}\n{J.res[n]['stderr'][-400:]}\n")
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
