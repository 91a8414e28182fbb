#!/usr/bin/python3
"""Independent model: stability of a rigid flapping blade with finite-state unsteady aerodynamics
at every spanwise station (Eqn 4.21 of the report), linearized about the zero base.

The blade: articulated at the rotor centre (no offset), uniform mass, flap frequency nu (the rigid
mode of a blade without hinge spring has nu = 1), lag and torsion absent, C_d0 = 0, no apparent
mass, no axial displacement. Lengths by R, velocities by Omega R, time psi, * = d/dpsi. At the
zero base (theta = lambda = 0, no cyclic) the periodic response is beta = 0 and the
perturbation equations are exactly linear:

    U_T = x + mu sin psi                       tangential velocity at station x
    dU_P = x beta* + mu beta cos psi           normal velocity (up through the disk)
    dQ  = -dU_P                                3/4-chord downwash (Eqn 4.18, theta = 0, x_A = 0)
    dF  = |U_T| (dH + dQ/2)                    normal force per span: L_c = U_T (H + Q/2) (4.23)
                                               times U_T/|U| (4.31), |U| = |U_T| at the base
    beta** + nu^2 beta = (gamma/2) sum_i w_i x_i dF_i     (flap moment over I_b = 1/3; the
                                                          aerodynamic factor gamma I_b/2, Eqn 5.36)
    X_i* = [0 1; A21 A22] X_i + [0; dQ_i],     A21 = -0.01365 k^2, A22 = -0.3455 k   (4.21, 4.57)
    dH_i = 0.006825 k^2 X1_i + 0.10805 k X2_i  (4.22),    k = x_i / b (reduced frequency, U_y0''/bR)

with (x_i, w_i) the Gauss-Legendre points of `elements` equal spanwise elements, `gauss` points
each (the runtime's default is 5 x 8 = 40 stations). Linearizations:

    full       the state [beta, beta*, X_1, ..., X_ns] (2 + 2 ns)
    frozen     H held at its base value: dH = 0 (lift deficiency 1/2 for every perturbation)
    quasisteady dH = dQ/2 (lift deficiency 1)
    fast(s)    the aerodynamic states s times faster (X* -> s X*): the quasisteady limit as s -> inf

Hover (mu = 0): eigenvalues of the constant matrix. Forward flight: Floquet exponents from the
transition matrix over one period by scipy's DOP853 (rtol 1e-12), split at every azimuth where a
station's U_T changes sign (the force is |U_T| times a smooth function: a kink there).

Written from the equations above only; shares no code with hhc (numpy, scipy).
Usage:
    rigid_blade_unsteady.py [--gamma 5.5 --nu 1.123 --semichord 0.0275 --elements 5 --gauss 8]
                            [--mu 0.3] [--json]
    rigid_blade_unsteady.py --compare-hhcsim BIN CASE [--mu-list 0.1,0.3,0.5]
        run BIN/hhcsim hover (and response at each mu) on CASE (a rigid flapping blade matching
        the options) and compare; exit 1 if hover differs by more than 1e-8 or forward flight
        by more than 1e-6.
    rigid_blade_unsteady.py --self-test
Exit codes: 0 ok, 1 a check failed, 2 bad input.
"""
import argparse
import json
import math
import subprocess
import sys

import numpy as np
from scipy.integrate import solve_ivp

A1, A2 = 0.006825, 0.10805      # H = A1 k^2 X1 + A2 k X2
B1, B2 = 0.01365, 0.3455        # X2* = -B1 k^2 X1 - B2 k X2 + Q


class InputError(Exception):
    pass


def stations(elements, gauss):
    g, wg = np.polynomial.legendre.leggauss(gauss)
    x = np.concatenate([(e + 0.5 * (g + 1.0)) / elements for e in range(elements)])
    w = np.tile(0.5 * wg / elements, elements)
    return x, w


class Blade:
    def __init__(self, gamma=5.5, nu=1.0, semichord=0.0275, elements=5, gauss=8):
        if not gamma > 0:
            raise InputError("--gamma: expected > 0 (got %r)" % gamma)
        if not nu > 0:
            raise InputError("--nu: expected > 0 (got %r)" % nu)
        if not 0 < semichord < 0.5:
            raise InputError("--semichord: expected in (0, 0.5) (got %r)" % semichord)
        if elements < 1 or gauss < 1:
            raise InputError("--elements, --gauss: expected >= 1")
        self.g, self.nu, self.b = gamma, nu, semichord
        self.x, self.w = stations(elements, gauss)
        self.k = self.x / self.b
        self.ns = len(self.x)

    def matrix(self, psi, mu, lin="full", speed=1.0, sg=None):
        """A(psi) of z* = A z, z = [beta, beta*, X1_1, X2_1, ...] (X absent unless lin is full).
        sg: per-station sign of U_T to use instead of |U_T| (fixed on a piece between kinks)."""
        x, w, k, ns = self.x, self.w, self.k, self.ns
        UT = x + mu * math.sin(psi)
        UT = np.abs(UT) if sg is None else sg * UT
        c = 0.5 * self.g * w * x * UT            # flap moment per unit (dH + dQ/2) at station i
        dQ_b = -mu * math.cos(psi) * np.ones(ns)  # dQ / d beta
        dQ_bd = -x                               # dQ / d beta*
        n = 2 if lin != "full" else 2 + 2 * ns
        A = np.zeros((n, n))
        A[0, 1] = 1.0
        A[1, 0] = -self.nu ** 2
        fac = {"full": 0.5, "frozen": 0.5, "quasisteady": 1.0}[lin]
        A[1, 0] += fac * c @ dQ_b
        A[1, 1] += fac * c @ dQ_bd
        if lin == "full":
            i1 = 2 + 2 * np.arange(ns)
            i2 = i1 + 1
            A[1, i1] = c * A1 * k * k
            A[1, i2] = c * A2 * k
            A[i1, i2] = speed
            A[i2, i1] = -speed * B1 * k * k
            A[i2, i2] = -speed * B2 * k
            A[i2, 0] = speed * dQ_b
            A[i2, 1] = speed * dQ_bd
        return A

    def hover(self, lin="full", speed=1.0):
        return np.linalg.eigvals(self.matrix(0.0, 0.0, lin, speed))

    def monodromy(self, mu, lin="full"):
        n = self.matrix(0.0, mu, lin).shape[0]
        cuts = {0.0, 2 * math.pi}
        for xi in self.x:
            if xi < mu:  # x + mu sin psi = 0: sin psi = -x/mu, two roots in (pi, 2 pi)
                a = math.asin(xi / mu)
                cuts.update({math.pi + a, 2 * math.pi - a})
        cuts = sorted(cuts)
        Z = np.eye(n)
        for a, b in zip(cuts[:-1], cuts[1:]):
            if b - a < 1e-14:
                continue
            mid = 0.5 * (a + b)
            # |U_T| on (a, b) has the sign it has at the midpoint: integrate the smooth piece.
            sg = np.sign(self.x + mu * math.sin(mid))
            def f(t, z, sg=sg):
                Zm = z.reshape(n, n)
                A = self.matrix(t, mu, lin, sg=sg)
                return (A @ Zm).ravel()
            sol = solve_ivp(f, (a, b), Z.ravel(), method="DOP853", rtol=1e-12, atol=1e-14)
            if not sol.success:
                raise RuntimeError("integration failed: " + sol.message)
            Z = sol.y[:, -1].reshape(n, n)
        return Z

    def floquet(self, mu, lin="full"):
        """Floquet exponents (per rev) from the multipliers; imaginary parts in (-1/2, 1/2]."""
        L = np.linalg.eigvals(self.monodromy(mu, lin))
        return np.log(L.astype(complex)) / (2 * math.pi), L


def structural_pair(ev):
    """The flap pair: the two eigenvalues with the largest |imag| (or, overdamped, the ... )."""
    return sorted(ev, key=lambda z: (-abs(z.imag), z.real))[:2]


def report(bl, mu_list):
    out = {"gamma": bl.g, "nu": bl.nu, "semichord": bl.b, "stations": bl.ns, "hover": {}, "forward": {}}
    for lin in ("quasisteady", "frozen", "full"):
        ev = bl.hover(lin)
        out["hover"][lin] = [[z.real, z.imag] for z in sorted(ev, key=lambda z: (z.real, z.imag))]
    fast = {}
    for s in (1e2, 1e4, 1e6):
        fl = structural_pair(bl.hover("full", s))[0]
        fast["%g" % s] = [fl.real, fl.imag]
    out["hover"]["fast_states"] = fast
    for mu in mu_list:
        ex, L = bl.floquet(mu, "full")
        out["forward"]["%g" % mu] = {"multipliers": [[z.real, z.imag] for z in L],
                                     "exponents_real": sorted(float(z.real) for z in ex)}
    return out


def flap_of(ev):
    z = structural_pair(ev)[0]
    return complex(z.real, abs(z.imag))


def self_test():
    ok = True

    def check(name, a, b, tol):
        nonlocal ok
        good = abs(a - b) <= tol
        ok &= good
        print("%-58s %s  (%.3e vs %.3e, |diff| %.2e, bound %.0e)" % (name, "ok" if good else "FAIL", abs(a), abs(b),
                                                                    abs(a - b), tol))

    bl = Blade(gamma=5.5, nu=1.0)
    # Quasisteady hover: beta** + gamma/8 beta* + beta = 0 exactly (int_0^1 x^3 by 40-point Gauss).
    g8 = 5.5 / 8
    check("quasisteady hover flap = closed form", flap_of(bl.hover("quasisteady")),
          complex(-g8 / 2, math.sqrt(1 - g8 * g8 / 4)), 1e-13)
    check("frozen hover flap = closed form (gamma/16 damping)", flap_of(bl.hover("frozen")),
          complex(-g8 / 4, math.sqrt(1 - g8 * g8 / 16)), 1e-13)
    # Infinitely fast states: the quasisteady limit (error O(1/s)).
    qs = flap_of(bl.hover("quasisteady"))
    check("fast states (x1e6) -> quasisteady", flap_of(bl.hover("full", 1e6)), qs, 1e-5)
    # Aerodynamic eigenvalues of an uncoupled station: k (-0.17275 +- sqrt(0.17275^2 - 0.01365)).
    k0 = bl.k[0]
    r = k0 * (-B2 / 2 + math.sqrt(B2 * B2 / 4 - B1))
    ev = bl.hover("full")
    check("slowest aerodynamic eigenvalue ~ innermost station", max(z.real for z in ev if abs(z.imag) < 1e-12), r,
          1e-3 * abs(r))
    # mu -> 0 Floquet equals hover (mod 1 in the imaginary part).
    ex, _ = bl.floquet(1e-9, "full")
    hv = bl.hover("full")
    check("Floquet at mu = 1e-9 equals hover (largest real part)", max(ex.real), max(hv.real), 1e-8)
    # Issue 16's small model: gamma 5.5, nu 1.123, 40 stations: -0.344 / -0.172 / -0.337.
    b2 = Blade(gamma=5.5, nu=1.123)
    check("nu 1.123: quasisteady flap real part -0.344", flap_of(b2.hover("quasisteady")).real, -0.344, 5e-4)
    check("nu 1.123: frozen flap real part -0.172", flap_of(b2.hover("frozen")).real, -0.172, 5e-4)
    check("nu 1.123: full flap real part -0.337", flap_of(b2.hover("full")).real, -0.337, 5e-4)
    return 0 if ok else 1


def run_json(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)  # argument list: no shell
    if p.returncode != 0:
        raise RuntimeError("%s exited %d: %s" % (" ".join(cmd), p.returncode, p.stderr.strip()))
    return json.loads(p.stdout)


def compare(bl, bindir, case, mu_list, linearize):
    hh = bindir.rstrip("/") + "/hhcsim"
    common = ["--theta0-deg", "0", "--lambda", "0", "--aero", "unsteady", "--apparent-mass", "off",
              "--axial-displacement", "off", "--linearize", linearize, "--json"]
    ok = True
    j = run_json([hh, "hover", case] + common)
    ours = [complex(e["real"], e["imag"]) for e in j["eigenvalues"] + j.get("aerodynamic_eigenvalues", [])]
    ref = list(bl.hover("full" if linearize == "full" else "frozen"))
    d = match(ours, ref)
    print("hover (%s): %d eigenvalues, largest |difference| %.3e (bound 1e-8)" % (linearize, len(ref), d))
    ok &= d <= 1e-8
    flap = [complex(e["real"], e["imag"]) for e in j["eigenvalues"]]
    print("  hhcsim flap pair %s, independent %s" % (sorted(flap, key=lambda z: z.imag)[-1], flap_of(ref)))
    for mu in mu_list:
        j = run_json([hh, "response", case, "--mu", repr(mu), "--theta1s-deg", "0", "--theta1c-deg", "0",
                      "--tabulate", "0", "--tolerance", "1e-10"] + common)
        ex, L = bl.floquet(mu, "full" if linearize == "full" else "frozen")
        # Our multipliers: exp(2 pi lambda) of the structural exponents, the raw eigenvalues of the
        # transition matrix for the aerodynamic ones (resolved or not).
        ours = [np.exp(2 * math.pi * complex(e["real"], e["imag"])) for e in j["floquet"]]
        ours += [e["multiplier_abs"] * np.exp(1j * e["multiplier_arg"]) for e in j.get("floquet_aerodynamic", [])]
        # Compare the resolved multipliers (|L| > 1e-8: smaller ones are below the round-off of the
        # transition matrix, ~1e-16 of its norm) as exponents log(L)/(2 pi).
        # Multipliers are known to the integration tolerance (1e-10 in hhcsim, 1e-12 here) times
        # |Phi| absolutely: exponents log(L)/(2 pi) are compared to 1e-6 for |L| > 1e-6 (exponent
        # > -2.2/rev: relative error of L below ~1e-4 even at the tolerance; measured 2e-9), shown
        # per band; smaller multipliers are round-off in both programs.
        for lo, hi, bound in ((1e-3, 1e9, 1e-6), (1e-6, 1e-3, 1e-6)):
            sel = [z for z in L if lo < abs(z) <= hi]
            dd = 0.0
            for z in sel:
                zo = min(ours, key=lambda o: abs(np.log(o / z)) if o != 0 else 1e300)
                dd = max(dd, abs(np.log(zo / z)) / (2 * math.pi))
            print("mu %.2f (%s): %2d multipliers with %.0e < |L| <= %.0e, largest exponent difference %.3e (bound %.0e)"
                  % (mu, linearize, len(sel), lo, hi, dd, bound))
            ok &= dd <= bound
    return 0 if ok else 1


def match(ours, ref):
    """Largest distance after greedy nearest matching of two eigenvalue lists."""
    if len(ours) != len(ref):
        return float("inf")
    rest = list(ours)
    d = 0.0
    for z in sorted(ref, key=lambda z: (z.real, z.imag)):
        i = min(range(len(rest)), key=lambda i: abs(rest[i] - z))
        d = max(d, abs(rest[i] - z))
        rest.pop(i)
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--gamma", type=float, default=5.5)
    ap.add_argument("--nu", type=float, default=1.0)
    ap.add_argument("--semichord", type=float, default=0.0275)
    ap.add_argument("--elements", type=int, default=5)
    ap.add_argument("--gauss", type=int, default=8)
    ap.add_argument("--mu-list", default="0.1,0.3,0.5")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--self-test", action="store_true")
    ap.add_argument("--compare-hhcsim", nargs=2, metavar=("BINDIR", "CASE"))
    ap.add_argument("--linearize", default="full", choices=["full", "frozen-H"])
    a = ap.parse_args()
    try:
        mus = [float(s) for s in a.mu_list.split(",") if s]
        if any(not (0 <= m < 1) for m in mus):
            raise InputError("--mu-list: expected advance ratios in [0, 1)")
        if a.self_test:
            return self_test()
        bl = Blade(a.gamma, a.nu, a.semichord, a.elements, a.gauss)
        if a.compare_hhcsim:
            return compare(bl, a.compare_hhcsim[0], a.compare_hhcsim[1], mus, a.linearize)
        r = report(bl, mus)
    except InputError as e:
        print("rigid_blade_unsteady.py: bad input: %s" % e, file=sys.stderr)
        return 2
    if a.json:
        print(json.dumps(r, indent=1))
    else:
        for lin in ("quasisteady", "frozen", "full"):
            ev = [complex(*z) for z in r["hover"][lin]]
            print("hover %-12s flap %s" % (lin, flap_of(ev)))
        print("hover full, aerodynamic states s times faster:", r["hover"]["fast_states"])
        for mu, f in r["forward"].items():
            print("mu %s: largest exponent real parts %s" % (mu, f["exponents_real"][-4:]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
