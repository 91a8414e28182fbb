#!/usr/bin/python3
"""Independent rigid-blade model of the HHC transfer matrix (vertical hub shear row).

An articulated rigid flapping blade (no hinge offset, uniform mass, no flap spring, lag and
torsion rigid) with the quasisteady aerodynamics of hhc (derive/src/loads.cpp, apparent mass off):

    U_T = x + mu sin psi                       (tangential velocity, small-angle kinematics)
    U_P = lambda + x beta* + mu beta cos psi   (normal velocity, positive up through the disk)
    Q   = U_T theta - U_P + b theta*           (3/4-chord downwash, x_A = 0, Eqn 4.18)
    L   = U_T Q                                (quasisteady circulatory lift, H = Q/2, Eqn 4.23)
    F   = L s U_T / |U|,  |U| = sqrt(U_T^2 + U_P^2)   (normal force, Eqn 4.31: s = 1;
                                                       Eqn 4.29: s = sign U_T)

(* = d/dpsi, b = semichord / R, lengths by R = l, forces per span by a rho b (Omega R)^2.)
Flap equation (moment about the hinge, I_b = 1/3):   beta** + beta = (gamma/2) int_0^1 x F dx
Vertical shear of one blade (by m0 Omega^2 R^2):     S = (gamma/6) int_0^1 F dx - beta**/2
(gamma/6 = gamma I_b / 2, the factor Gamma of hhc's Eqn 5.36.) With --kinematics exact the rigid
rotation is kept exact: U_T = x cos beta + mu sin psi, U_P = lambda cos beta + x beta* + mu cos psi
sin beta, beta** + sin beta cos beta = (gamma/2) int x F dx, S = (gamma/6) cos beta int F dx
- (beta** cos beta - beta*^2 sin beta)/2.
Hub vertical shear normalized by I_b (Eqn 5.59), 4 blades: only the N_b/rev harmonics of S
survive the blade sum, Z_s4 = N_b S_s4 / I_b, Z_c4 = N_b S_c4 / I_b.

HHC input: Eqn 6.88 with omega = N_b, theta ordered as Eqn 6.92, in degrees.
T = dZ/dtheta per degree by central differences of the periodic nonlinear response, found by
shooting: classical RK4 over one revolution (fixed step), Newton on beta(0) = beta(2 pi) with a
finite-difference monodromy matrix. The 4/rev harmonics by the trapezoidal rule (Eqn 5.56). Spanwise integrals by Gauss-Legendre on [0, x*] and [x*, 1], split at the
reverse-flow boundary x* = -mu sin psi (exact for the polynomial integrands of the zero base).

This file shares no code with hhc. Usage:
    rigid_blade_hhc.py [--mu 0.3 --lambda 0 --theta0-deg 0 ...] [--json]
    rigid_blade_hhc.py --self-test      (closed form in hover vs the shooting solution; exit 1 on failure)
Exit codes: 0 ok, 1 a self-test check failed, 2 bad input, 3 the response did not become periodic.
"""
import argparse
import json
import math
import sys

import numpy as np

IB = 1.0 / 3.0  # flapping inertia of the uniform blade, int_0^1 x^2 dx
NAMES = ["theta_0s", "theta_0c", "theta_cs", "theta_cc", "theta_ss", "theta_sc"]


class InputError(Exception):
    pass


def closed_form_hover(gamma, semichord, blades, omega=None):
    """Closed-form 2x2 block T[vertical shear, collective] per degree in hover at the zero base
    (theta0 = lambda = 0, so |U| = |U_T| = x), derived in docs/validation-hhc-rigid.md:
        beta** + (gamma/8) beta* + beta = (gamma/8) (theta + (4/3) b theta*)
        S = (gamma/6) [theta/3 + b theta*/2 - beta*/3] - beta**/2.
    With theta = Re(Th e^{i w psi}), Th = theta_0c - i theta_0s: beta = Re(B e^{i w psi}),
    B = G_beta Th, S = Re(G_S Th e^{i w psi}). Returns (T 2x2 in rows [s4, c4], cols [0s, 0c],
    G_beta, G_S per radian)."""
    w = float(blades if omega is None else omega)
    g, b = gamma, semichord
    G_beta = (g / 8.0) * (1 + 4.0 / 3.0 * b * 1j * w) / (1 - w * w + 1j * w * g / 8.0)
    G_S = (g / 6.0) * ((1 + 1.5 * b * 1j * w) / 3.0 - 1j * w * G_beta / 3.0) + 0.5 * w * w * G_beta
    G_Z = blades * G_S / IB * math.pi / 180.0  # hub, normalized by I_b, per degree
    # Z = Re(G_Z Th e^{i w psi}) = Zc cos + Zs sin with Zc - i Zs = G_Z Th; Th = c - i s.
    # theta_0s = 1: Th = -i -> Zc - i Zs = -i G_Z: Zc = Im G_Z, Zs = Re G_Z.
    # theta_0c = 1: Th = 1  -> Zc = Re G_Z, Zs = -Im G_Z.
    T = np.array([[G_Z.real, -G_Z.imag], [G_Z.imag, G_Z.real]])
    return T, G_beta, G_S


class RigidBlade:
    def __init__(self, gamma, semichord, blades, mu, lam, th0, th1s, th1c, reverse_flow="4.31",
                 steps=1440, gauss=16, omega=None, elements=0, kinematics="small"):
        if not (gamma > 0):
            raise InputError("--lock: expected a Lock number > 0 (got %r)" % gamma)
        if not (semichord >= 0 and semichord < 0.5):
            raise InputError("--chord: expected c/R in [0, 1) (got %r)" % (2 * semichord))
        if blades < 1:
            raise InputError("--blades: expected an integer >= 1 (got %r)" % blades)
        if not (mu >= 0 and mu < 1):
            raise InputError("--mu: expected an advance ratio in [0, 1) (got %r)" % mu)
        for name, v in (("--lambda", lam), ("--theta0-deg", th0), ("--theta1s-deg", th1s), ("--theta1c-deg", th1c)):
            if not math.isfinite(v):
                raise InputError("%s: expected a finite number (got %r)" % (name, v))
        if gauss < 1:
            raise InputError("--gauss: expected >= 1 points (got %r)" % gauss)
        if reverse_flow not in ("4.31", "4.29"):
            raise InputError("--reverse-flow: expected 4.31 or 4.29 (got %r)" % reverse_flow)
        if steps < 64 or steps % blades:
            raise InputError("--steps: expected >= 64 RK4 steps per rev, a multiple of N_b (got %r)" % steps)
        self.g, self.b, self.nb = gamma, semichord, blades
        self.mu, self.lam, self.th0, self.th1s, self.th1c = mu, lam, th0, th1s, th1c
        self.rf = reverse_flow
        if kinematics not in ("small", "exact"):
            raise InputError("--kinematics: expected small or exact (got %r)" % kinematics)
        self.exact = kinematics == "exact"
        self.N = steps
        self.w = float(blades if omega is None else omega)
        self.xg, self.wg = np.polynomial.legendre.leggauss(gauss)
        self.elements = elements
        if elements < 0:
            raise InputError("--elements: expected >= 0 (got %r)" % elements)
        if elements > 0:  # fixed stations: `gauss` points on each of `elements` equal pieces, no split
            e = np.arange(elements)[:, None]
            self.fixed_x = ((e + 0.5 * (self.xg[None, :] + 1)) / elements).ravel()
            self.fixed_w = np.tile(0.5 * self.wg / elements, elements)

    def nodes(self, psi):
        """Spanwise nodes and weights on [0, 1], split at the reverse-flow boundary."""
        if self.elements > 0:
            return self.fixed_x, self.fixed_w
        xs = -self.mu * math.sin(psi)
        pieces = [(0.0, xs), (xs, 1.0)] if 0.0 < xs < 1.0 else [(0.0, 1.0)]
        x = np.concatenate([0.5 * (b - a) * self.xg + 0.5 * (a + b) for a, b in pieces])
        wt = np.concatenate([0.5 * (b - a) * self.wg for a, b in pieces])
        return x, wt

    def pitch(self, psi, hhc):
        """Root pitch and its psi derivative; hhc: (K, 6) in radians, Eqn 6.88 with omega = w."""
        w = self.w
        s, c = math.sin(w * psi), math.cos(w * psi)
        cp, sp = math.cos(psi), math.sin(psi)
        a = hhc[:, 0] * s + hhc[:, 1] * c
        A = hhc[:, 2] * s + hhc[:, 3] * c
        B = hhc[:, 4] * s + hhc[:, 5] * c
        ad = w * (hhc[:, 0] * c - hhc[:, 1] * s)
        Ad = w * (hhc[:, 2] * c - hhc[:, 3] * s)
        Bd = w * (hhc[:, 4] * c - hhc[:, 5] * s)
        th = self.th0 + self.th1c * cp + self.th1s * sp + a + A * cp + B * sp
        thd = -self.th1c * sp + self.th1s * cp + ad + (Ad + B) * cp + (Bd - A) * sp
        return th, thd

    def integrals(self, psi, beta, betad, th, thd):
        """int F dx and int x F dx for each of the K systems."""
        x, wt = self.nodes(psi)
        if self.exact:  # rigid rotation beta about the hinge, exact (radial velocity component ignored)
            cb, sb = np.cos(beta)[:, None], np.sin(beta)[:, None]
            UT = np.outer(np.ones_like(beta), x) * cb + self.mu * math.sin(psi)              # (K, nq)
            UP = self.lam * cb + np.outer(betad, x) + (self.mu * math.cos(psi)) * sb
        else:
            UT = x + self.mu * math.sin(psi)                                        # (nq,)
            UP = self.lam + np.outer(betad, x) + (self.mu * math.cos(psi)) * beta[:, None]  # (K, nq)
        Q = UT * th[:, None] - UP + self.b * thd[:, None]
        L = UT * Q
        Umag = np.sqrt(UT * UT + UP * UP)
        s = 1.0 if self.rf == "4.31" else np.sign(UT)
        with np.errstate(invalid="ignore", divide="ignore"):
            F = np.where(Umag > 0, L * s * UT / np.where(Umag > 0, Umag, 1.0), 0.0)
        return F @ wt, (F * x) @ wt

    def rhs(self, psi, z, hhc):
        th, thd = self.pitch(psi, hhc)
        I0, I1 = self.integrals(psi, z[:, 0], z[:, 1], th, thd)
        if self.exact:
            b, bd = z[:, 0], z[:, 1]
            bdd = -np.sin(b) * np.cos(b) + 0.5 * self.g * I1
            # vertical shear: normal force F cos(beta), inertia -m z** with z = x sin(beta)
            Sv = (self.g / 6.0) * np.cos(b) * I0 - 0.5 * (bdd * np.cos(b) - bd * bd * np.sin(b))
        else:
            bdd = -z[:, 0] + 0.5 * self.g * I1
            Sv = (self.g / 6.0) * I0 - 0.5 * bdd
        return np.stack([z[:, 1], bdd], axis=1), Sv, bdd

    def march(self, z0, hhc, samples=False):
        """One revolution of RK4 from z0 (K, 2); optionally the samples of beta and S."""
        K = hhc.shape[0]
        z = z0.copy()
        h = 2 * math.pi / self.N
        beta = np.empty((K, self.N)) if samples else None
        S = np.empty((K, self.N)) if samples else None
        for j in range(self.N):
            psi = j * h
            k1, Sv, bdd = self.rhs(psi, z, hhc)
            if samples:
                beta[:, j] = z[:, 0]
                S[:, j] = Sv
            k2 = self.rhs(psi + h / 2, z + h / 2 * k1, hhc)[0]
            k3 = self.rhs(psi + h / 2, z + h / 2 * k2, hhc)[0]
            k4 = self.rhs(psi + h, z + h * k3, hhc)[0]
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return z, beta, S

    def periodic(self, hhc, max_newton=12, tol=1e-14):
        """Periodic response by shooting: Newton on z(0) = z(2 pi) with a finite-difference
        monodromy matrix (the K systems, each perturbed in beta and beta*, marched together).
        Returns the samples of beta and S over the periodic revolution and the Newton count."""
        K = hhc.shape[0]
        z0 = np.zeros((K, 2))
        H3 = np.concatenate([hhc, hhc, hhc])
        eps = 1e-7
        for it in range(max_newton):
            Z0 = np.concatenate([z0, z0 + [eps, 0.0], z0 + [0.0, eps]])
            Z1 = self.march(Z0, H3)[0]
            r = Z1[:K] - z0                                   # periodicity defect
            J = np.stack([(Z1[K:2 * K] - Z1[:K]) / eps, (Z1[2 * K:] - Z1[:K]) / eps], axis=2)  # (K, 2, 2) d z1/d z0
            A = J - np.eye(2)[None, :, :]
            dz = -np.linalg.solve(A, r[:, :, None])[:, :, 0]
            z0 = z0 + dz
            scale = max(1e-300, np.max(np.abs(z0)))
            if np.max(np.abs(dz)) <= tol * scale and it >= 1:
                z1, beta, S = self.march(z0, hhc, samples=True)
                defect = np.max(np.abs(z1 - z0))
                if defect > 1e-10 * scale:
                    break
                return beta, S, it + 1
        raise RuntimeError("the periodic response did not converge (Newton shooting, %d iterations)" % (it + 1))

    def harmonic(self, f, n):
        """(sine, cosine) coefficients of harmonic n of samples f (K, N) on a uniform grid (Eqn 5.56)."""
        psi = 2 * math.pi * np.arange(self.N) / self.N
        return (2.0 / self.N) * (f @ np.sin(n * psi)), (2.0 / self.N) * (f @ np.cos(n * psi))

    def transfer(self, h_deg=0.01):
        """Z = [s_vt_s4, s_vt_c4] at theta = 0 and the 2x6 row block dZ/dtheta per degree."""
        if not (h_deg > 0 and h_deg < 1):
            raise InputError("--h-deg: expected a central-difference step in (0, 1) deg (got %r)" % h_deg)
        h = math.radians(h_deg)
        hhc = np.zeros((13, 6))
        for k in range(6):
            hhc[1 + 2 * k, k] = h
            hhc[2 + 2 * k, k] = -h
        beta, S, revs = self.periodic(hhc)
        nb = self.nb
        Ss, Sc = self.harmonic(S, nb)
        Z = np.stack([nb * Ss / IB, nb * Sc / IB], axis=0)  # (2, 13)
        T = np.empty((2, 6))
        for k in range(6):
            T[:, k] = (Z[:, 1 + 2 * k] - Z[:, 2 + 2 * k]) / (2 * h_deg)
        b0 = beta[0]
        b1s, b1c = self.harmonic(beta[:1], 1)
        return {"Z0": Z[:, 0].tolist(), "T": T.tolist(), "newton_iterations": revs,
                "beta0": float(np.mean(b0)), "beta1s": float(b1s[0]), "beta1c": float(b1c[0])}


def run(args):
    blade = RigidBlade(args.lock, 0.5 * args.chord, args.blades, args.mu, args.lam,
                       math.radians(args.theta0_deg), math.radians(args.theta1s_deg),
                       math.radians(args.theta1c_deg), args.reverse_flow, args.steps, args.gauss,
                       elements=args.elements, kinematics=args.kinematics)
    r = blade.transfer(args.h_deg)
    r.update({"mu": args.mu, "lambda": args.lam, "theta0_deg": args.theta0_deg, "theta1s_deg": args.theta1s_deg,
              "theta1c_deg": args.theta1c_deg, "lock": args.lock, "chord": args.chord, "blades": args.blades,
              "reverse_flow": args.reverse_flow, "kinematics": args.kinematics, "elements": args.elements, "steps": args.steps, "h_deg": args.h_deg,
              "rows": ["s_vt_s4", "s_vt_c4"], "columns": NAMES, "units": "per degree, normalized by I_b"})
    if args.mu == 0 and args.theta0_deg == 0 and args.lam == 0:
        T, Gb, GS = closed_form_hover(args.lock, 0.5 * args.chord, args.blades)
        r["closed_form_T_collective"] = T.tolist()
    return r


def self_test():
    """The marching model against the closed form in hover (zero base), and hover symmetry."""
    ok = True

    def check(name, value, bound):
        nonlocal ok
        good = value <= bound
        ok = ok and good
        print("[%s] %s: %.3e (bound %.1e)" % ("ok" if good else "FAIL", name, value, bound))

    for gamma, chord in ((8.0, 0.055), (5.5, 0.055)):
        blade = RigidBlade(gamma, 0.5 * chord, 4, 0.0, 0.0, 0.0, 0.0, 0.0, steps=720)
        T = np.array(blade.transfer()["T"])
        Tc, _, _ = closed_form_hover(gamma, 0.5 * chord, 4)
        scale = np.max(np.abs(Tc))
        # RK4 with 720 steps per rev at 4/rev: relative error ~ (4 h)^4 / 120 ~ 2e-9; central
        # difference of a linear problem: roundoff only. Bound 1e-6 of max|T|.
        check("hover gamma %.1f: marching vs closed form, collective block" % gamma,
              np.max(np.abs(T[:, 0:2] - Tc)) / scale, 1e-6)
        # N_b = 4 in hover: cyclic HHC (3 and 5/rev blade pitch) gives no 4/rev vertical shear.
        check("hover gamma %.1f: cyclic columns / max|T|" % gamma, np.max(np.abs(T[:, 2:6])) / scale, 1e-11)
    # Loaded hover (theta0 8 deg, lambda 0.05): the exact normal-force direction only changes T by
    # O(inflow angle^2); the symmetry still holds.
    blade = RigidBlade(8.0, 0.0275, 4, 0.0, 0.05, math.radians(8.0), 0.0, 0.0, steps=720)
    T = np.array(blade.transfer()["T"])
    Tc, _, _ = closed_form_hover(8.0, 0.0275, 4)
    check("loaded hover: cyclic columns / max|T|", np.max(np.abs(T[:, 2:6])) / np.max(np.abs(T)), 1e-11)
    rel = np.max(np.abs(T[:, 0:2] - Tc)) / np.max(np.abs(Tc))
    print("[info] loaded hover (theta0 8 deg, lambda 0.05) vs zero-base closed form: %.3e of max|T|" % rel)
    return ok


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--lock", type=float, default=8.0, help="Lock number gamma (default 8)")
    p.add_argument("--chord", type=float, default=0.055, help="c/R (default 0.055)")
    p.add_argument("--blades", type=int, default=4)
    p.add_argument("--mu", type=float, default=0.0)
    p.add_argument("--lambda", dest="lam", type=float, default=0.0)
    p.add_argument("--theta0-deg", type=float, default=0.0)
    p.add_argument("--theta1s-deg", type=float, default=0.0)
    p.add_argument("--theta1c-deg", type=float, default=0.0)
    p.add_argument("--reverse-flow", default="4.31")
    p.add_argument("--steps", type=int, default=1440, help="RK4 steps per revolution")
    p.add_argument("--gauss", type=int, default=16, help="Gauss points per spanwise piece")
    p.add_argument("--elements", type=int, default=0,
                   help="> 0: fixed spanwise stations, --gauss points on each of this many equal elements "
                        "(hhc's layout: --elements 4 --gauss 8), no split at the reverse-flow boundary")
    p.add_argument("--kinematics", default="small",
                   help="small: U_T = x + mu sin, U_P = lambda + x beta* + mu beta cos, beta** + beta; "
                        "exact: the rigid rotation beta exactly (cos, sin beta)")
    p.add_argument("--h-deg", type=float, default=0.01, help="central-difference step (deg)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--self-test", action="store_true")
    args = p.parse_args()
    if args.self_test:
        return 0 if self_test() else 1
    try:
        r = run(args)
    except InputError as e:
        print("rigid_blade_hhc.py: bad input: %s" % e, file=sys.stderr)
        return 2
    except RuntimeError as e:
        print("rigid_blade_hhc.py: %s" % e, file=sys.stderr)
        return 3
    if args.json:
        print(json.dumps(r, indent=2))
    else:
        np.set_printoptions(precision=10, suppress=False, linewidth=160, floatmode="fixed")
        print("beta0 %.6f rad, beta1c %.6f, beta1s %.6f" % (r["beta0"], r["beta1c"], r["beta1s"]))
        print("mu %g lambda %g theta0 %g theta1s %g theta1c %g deg, gamma %g, c/R %g, N_b %d (%d Newton iterations)" %
              (args.mu, args.lam, args.theta0_deg, args.theta1s_deg, args.theta1c_deg, args.lock, args.chord,
               args.blades, r["newton_iterations"]))
        print("Z0 [s_vt_s4, s_vt_c4] =", np.array(r["Z0"]))
        print("T (rows s_vt_s4, s_vt_c4; columns %s), per degree:" % " ".join(NAMES))
        print(np.array(r["T"]))
        if "closed_form_T_collective" in r:
            print("closed form, collective block:")
            print(np.array(r["closed_form_T_collective"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
