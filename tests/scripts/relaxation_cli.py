#!/usr/bin/env python3
"""hhcsim hhc --relaxation / --t-hat-rotation-deg / --t-hat-gain (relaxed HHC, docs/hhc.md section 10).

  relaxation_cli.py HHCSIM CASE

1. Bad values exit 2 naming the option, before any work: --relaxation 0, -0.5, 1.5, nan; --t-hat-gain 0.
2. From theta = 0 the relaxed first command is alpha times the unrelaxed one (theta(1) = alpha
   theta_opt(1), same baseline and T): quasisteady, fixed gain, alpha 0.5, to 1e-12 relative.
3. The prediction block: with T_hat = 0.6 T R(50 deg), alpha_max = 2 (0.6) cos 50 deg = 0.771345,
   and rho(I - 0.5 K T) = |1 - 0.5 e^(i 50 deg) / 0.6|.
"""
import cmath
import json
import math
import subprocess
import sys

hhcsim, case = sys.argv[1], sys.argv[2]
base = [hhcsim, "hhc", case, "--mu", "0.3", "--aero", "quasisteady", "--controller", "fixed-gain", "--json"]
fail = []

for opt, val in [("--relaxation", "0"), ("--relaxation", "-0.5"), ("--relaxation", "1.5"), ("--relaxation", "nan"),
                 ("--t-hat-gain", "0"), ("--t-hat-rotation-deg", "inf")]:
    p = subprocess.run(base + ["--iterations", "1", opt, val], capture_output=True, text=True)
    if p.returncode != 2 or opt not in p.stderr:
        fail.append(f"{opt} {val}: exit {p.returncode}, stderr {p.stderr.strip()!r} (expected 2 naming {opt})")


def run(*extra):
    p = subprocess.run(base + list(extra), capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(extra)}: exit {p.returncode}: {p.stderr}")
    return json.loads(p.stdout)


full = run("--iterations", "1")
half = run("--iterations", "1", "--relaxation", "0.5")
t1, t2 = full["iterations"][1]["theta_deg"], half["iterations"][1]["theta_deg"]
err = max(abs(b - 0.5 * a) for a, b in zip(t1, t2)) / max(abs(a) for a in t1)
# Same baseline and increments (deterministic runs), so the two commands differ by round-off only.
if err > 1e-12:
    fail.append(f"relaxed first command is not 0.5 x the unrelaxed one: rel. error {err:.3e}")
if "relaxation" in full:
    fail.append("the default run (alpha 1, exact T_hat) should carry no relaxation block")
pred = half["relaxation"]["prediction"]
if abs(pred["spectral_radius"] - 0.5) > 1e-9:  # K T = I: rho = 1 - alpha
    fail.append(f"exact T_hat, alpha 0.5: rho {pred['spectral_radius']} != 0.5")

rot = run("--iterations", "1", "--relaxation", "0.5", "--t-hat-rotation-deg", "50", "--t-hat-gain", "0.6")
pred = rot["relaxation"]["prediction"]
amax = 2 * 0.6 * math.cos(math.radians(50))
rho = abs(1 - 0.5 * cmath.rect(1 / 0.6, math.radians(50)))
# Eigenvalues of a 6x6 built from T (cond ~10-100) by least squares: round-off ~1e-12.
if abs(pred["alpha_max"] - amax) > 1e-9 or abs(pred["spectral_radius"] - rho) > 1e-9 or not pred["converges"]:
    fail.append(f"prediction {pred} != alpha_max {amax}, rho {rho}")
T = rot["T_initial"]
Th = rot["relaxation"]["T_hat"]
c, s = math.cos(math.radians(50)), math.sin(math.radians(50))
for i in range(6):
    for k in (0, 2, 4):  # T_hat = 0.6 T R: column pair (k, k+1)
        a = 0.6 * (T[i][k] * c + T[i][k + 1] * s)
        b = 0.6 * (-T[i][k] * s + T[i][k + 1] * c)
        if abs(Th[i][k] - a) > 1e-12 * (1 + abs(a)) or abs(Th[i][k + 1] - b) > 1e-12 * (1 + abs(b)):
            fail.append(f"T_hat[{i}][{k}:{k + 2}] = {Th[i][k:k + 2]} != {a}, {b}")
if fail:
    print("\n".join(fail))
    sys.exit(1)
print("relaxation CLI: ok")
