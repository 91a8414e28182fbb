#!/usr/bin/env python3
"""hhcsim hhc / hhc-open --inputs (individual blade control, docs/hhc-ibc.md) and --objective root-shears.

  ibc_cli.py HHCSIM CASE

1. Bad input sets exit 2 naming --inputs; the amplitude limit, --noise-scale auto and the phase study
   with IBC inputs exit 2 naming the option.
2. Quasisteady, one fixed-gain iteration with --inputs hhc+ibc:2: T_initial is 6 x 8, the inputs are
   named, the first command is the minimum-norm step (T theta_1 = -Z_0 for the linearized plant:
   the residual of T theta_1 + Z_0 is round-off relative to |Z_0|), status rank-deficient.
3. --objective root-shears with --inputs ibc:3-5: 18 named measurements.
4. --retrim (the full trim on the reported model with the commanded pitch before every response):
   refused with --step-mu (exit 2); quasisteady, --inputs ibc:2, one iteration: the re-trim at
   theta = 0 is the baseline trim (it starts there, already converged), the 2/rev command moves the
   trim, and the thrust stays trimmed (without --retrim the same loop changes it).
5. The deterministic, cautious and LMS controllers with hhc+ibc:2 reduce the 4/rev shears; the dual
   controller at its default lambda holds theta and hhcsim warns so.
"""
import json
import subprocess
import sys

hhcsim, case = sys.argv[1], sys.argv[2]
base = [hhcsim, "hhc", case, "--mu", "0.3", "--aero", "quasisteady", "--controller", "fixed-gain", "--json"]
fail = []
for extra, opt in [(["--inputs", "ibc:0"], "--inputs"), (["--inputs", "ibc:3-2"], "--inputs"), (["--inputs", "xyz"], "--inputs"),
                   (["--inputs", "ibc:2", "--max-amplitude-deg", "1"], "--max-amplitude-deg"),
                   (["--inputs", "ibc:2", "--noise-scale", "auto"], "--noise-scale")]:
    p = subprocess.run(base + ["--iterations", "1"] + extra, capture_output=True, text=True)
    if p.returncode != 2 or opt not in p.stderr:
        fail.append(f"{extra}: exit {p.returncode}, stderr {p.stderr.strip()!r} (expected 2 naming {opt})")
p = subprocess.run([hhcsim, "hhc-open", case, "--mu", "0.3", "--study", "phase", "--inputs", "ibc:2"], capture_output=True, text=True)
if p.returncode != 2 or "--inputs" not in p.stderr:
    fail.append(f"hhc-open phase with IBC: exit {p.returncode}, {p.stderr.strip()!r}")

p = subprocess.run(base + ["--iterations", "1", "--inputs", "hhc+ibc:2"], capture_output=True, text=True)
if p.returncode != 0:
    sys.exit(f"hhc+ibc:2 failed ({p.returncode}): {p.stderr}")
j = json.loads(p.stdout)
T = j["T_initial"]
if len(T) != 6 or len(T[0]) != 8:
    fail.append(f"T_initial is {len(T)} x {len(T[0])}, expected 6 x 8")
if j["inputs"]["names"] != ["theta_0s", "theta_0c", "theta_cs", "theta_cc", "theta_ss", "theta_sc", "ibc_2s", "ibc_2c"]:
    fail.append(f"inputs.names {j['inputs']['names']}")
it1 = j["iterations"][1]
if it1["control_status"] != "rank-deficient":
    fail.append(f"8 inputs, 6 measurements: status {it1['control_status']}, expected rank-deficient")
Z0, th = j["iterations"][0]["Z"], it1["theta_deg"]
res = [Z0[i] + sum(T[i][k] * th[k] for k in range(8)) for i in range(6)]
rel = max(abs(r) for r in res) / max(abs(z) for z in Z0)
# The minimum-norm step zeroes the linear prediction; eigen-solve round-off of T'T (cond^2 ~ 1e4) ~ 1e-12.
if rel > 1e-9:
    fail.append(f"first step does not zero Z0 + T theta: {rel:.2e}")

p = subprocess.run(base + ["--iterations", "0", "--inputs", "ibc:3-5", "--objective", "root-shears"], capture_output=True, text=True)
if p.returncode != 0:
    sys.exit(f"root-shears failed ({p.returncode}): {p.stderr}")
j = json.loads(p.stdout)
if len(j["measurement_names"]) != 18 or j["measurement_names"][0] != "r_ax_s3" or len(j["T_initial"]) != 18:
    fail.append(f"root-shears: names {j['measurement_names'][:3]}..., T rows {len(j['T_initial'])}")
p = subprocess.run(base + ["--iterations", "1", "--inputs", "ibc:2", "--retrim", "--step-mu", "0.2"], capture_output=True, text=True)
if p.returncode != 2 or "--retrim" not in p.stderr:
    fail.append(f"--retrim with --step-mu: exit {p.returncode}, {p.stderr.strip()!r} (expected 2 naming --retrim)")
p = subprocess.run(base + ["--iterations", "1", "--inputs", "ibc:2", "--retrim"], capture_output=True, text=True)
if p.returncode != 0:
    sys.exit(f"--retrim failed ({p.returncode}): {p.stderr}")
j = json.loads(p.stdout)
if j["inputs"]["retrim"] is not True or any("trim" not in it for it in j["iterations"]):
    fail.append("--retrim: inputs.retrim and iterations[].trim expected")
else:
    keys = ("theta0_deg", "theta1s_deg", "theta1c_deg")
    d0 = max(abs(j["iterations"][0]["trim"][k] - j["trim"][k]) for k in keys)
    d1 = max(abs(j["iterations"][-1]["trim"][k] - j["trim"][k]) for k in keys)
    # theta = 0: the re-trim starts at the converged baseline trim (residual 4e-8 < 0.1 of the 1e-6
    # tolerance, no step): observed 5e-10 deg; 1e-6 deg allows a last Broyden step.
    if d0 > 1e-6:
        fail.append(f"--retrim at theta = 0 moved the trim by {d0:.2e} deg (expected the baseline trim)")
    # The 2/rev command (~0.7 deg) moves the trim (observed 0.34 deg in theta_1c): 0.01 deg shows the
    # re-trim is active.
    if d1 < 1e-2:
        fail.append(f"--retrim: the 2/rev command moved the trim by only {d1:.2e} deg")
    # Trimmed: C_T stays at the trim's (FT4 < 1e-6 C_W; observed -3e-4 %); without --retrim the same
    # loop changes it by 1.0 %.
    if abs(j["thrust_change_percent"]) > 1e-2:
        fail.append(f"--retrim: thrust changed by {j['thrust_change_percent']:.3e} % (expected trimmed)")
# 5. The other controllers with a mixed input set (hhc+ibc:2: 8 inputs, 6 shears; quasisteady, three
# iterations): the minimum-variance controllers and the LMS inverse reduce the vibration index. Observed
# |Z_3| / |Z_0|: deterministic 4e-4, cautious 0.051, lms < 1e-4; a working loop is below 0.1, an
# inactive one stays at 1 (the dual controller at its default lambda is not positive definite and
# holds theta = 0 with HHC inputs as with these, so it is not checked here).
def norm(z):
    return sum(x * x for x in z) ** 0.5


for ctl in ("deterministic", "cautious", "lms"):
    argv = [hhcsim, "hhc", case, "--mu", "0.3", "--aero", "quasisteady", "--controller", ctl, "--json",
            "--inputs", "hhc+ibc:2", "--iterations", "3"]
    p = subprocess.run(argv, capture_output=True, text=True)
    if p.returncode != 0:
        fail.append(f"{ctl} with hhc+ibc:2: exit {p.returncode}: {p.stderr.strip()[-300:]}")
        continue
    its = json.loads(p.stdout)["iterations"]
    ratio = norm(its[-1]["Z"]) / norm(its[0]["Z"])
    if len(its[-1]["theta_deg"]) != 8 or not ratio < 0.1:
        fail.append(f"{ctl} with hhc+ibc:2: |Z_3|/|Z_0| = {ratio:.3g}, {len(its[-1]['theta_deg'])} inputs")
# ... and the dual controller at its default lambda holds theta, which hhcsim says on stderr.
p = subprocess.run([hhcsim, "hhc", case, "--mu", "0.3", "--aero", "quasisteady", "--controller", "dual", "--json",
                    "--inputs", "hhc+ibc:2", "--iterations", "1"], capture_output=True, text=True)
if p.returncode != 0 or "held theta in 1 of 1 iterations" not in p.stderr or "smaller --lambda" not in p.stderr:
    fail.append(f"dual at the default lambda: exit {p.returncode}, no held-theta warning: {p.stderr.strip()[-300:]!r}")
if fail:
    print("\n".join(fail))
    sys.exit(1)
print("IBC CLI: ok")
