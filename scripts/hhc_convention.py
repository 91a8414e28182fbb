#!/usr/bin/env python3
"""Which sign convention do the report's transfer matrices (Tables 8.1, 8.2) follow?

Usage: python3 scripts/hhc_convention.py QS.json UNSTEADY.json
  where each JSON is `hhcsim hhc-open CASE --mu 0.3 --aero quasisteady|unsteady --study transfer --json`
  in the PRINTED convention (the default).

For every one-sided conjugation (negate the sine or the cosine harmonics, or swap them, on the input
or the output side) it converts our T, takes the reflection part [[a, b], [b, -a]] of each 2x2 block,
and prints the circular spread, within each load row, of the phase of our block relative to the
report's (a row may carry its own physical phase offset), the row offsets, and the magnitude ratios.
docs/validation-hhc.md section 1.1 quotes its output.
"""
import json
import sys

import numpy as np

# Report Table 8.1 (quasisteady) and Table 8.2 (unsteady), transcribed; rows Eqn 6.93, columns 6.92.
TABLE_8_1 = [[0.3145325, -0.2224358, -0.0447006, 0.0600985, -0.1066384, -0.2511157],
             [-0.2216286, -0.3188984, 0.0572526, 0.0441021, -0.2526287, 0.1064007],
             [-0.0680207, -0.0575412, 0.0156767, 0.0122215, -0.0879807, 0.0091254],
             [-0.0569284, 0.0649546, 0.0097563, -0.0127674, 0.0093927, 0.0814574],
             [0.0041394, 0.0806664, -0.0532560, 0.0065953, -0.0125365, -0.0249821],
             [0.0734329, -0.0100913, 0.0120377, 0.0480450, -0.0136280, 0.0000364]]
TABLE_8_2 = [[0.3975075, -0.0000851, -0.0326116, 0.0052673, 0.0276221, -0.2291952],
             [0.0018428, -0.3944278, 0.0092679, 0.0358874, -0.2285797, -0.0251755],
             [-0.0298565, -0.0405612, -0.0071383, 0.0244647, -0.0822938, 0.0075192],
             [-0.0408923, 0.0294869, 0.0244328, 0.0068263, 0.0067259, 0.0820623],
             [-0.0094324, 0.0419992, -0.0516340, 0.0210999, 0.0071792, -0.0322288],
             [0.0422244, 0.0102764, 0.0220154, 0.0528939, -0.0321438, -0.0064157]]


def reflection(B):
    return complex(0.5 * (B[0, 0] - B[1, 1]), 0.5 * (B[0, 1] + B[1, 0]))


def circ(a_deg):
    z = np.exp(1j * np.radians(a_deg)).mean()
    return np.degrees(np.angle(z)), np.degrees(np.sqrt(-2.0 * np.log(max(abs(z), 1e-12))))


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    ours = []
    for f in argv[1:]:
        try:
            with open(f) as fh:
                ours.append(np.array(json.load(fh)["T_increments"]))
        except (OSError, KeyError, ValueError) as e:
            print(f"{f}: expected the JSON of hhcsim hhc-open --study transfer --json ({e})", file=sys.stderr)
            return 2
    D = np.diag([1.0, -1.0] * 3)
    P = np.kron(np.eye(3), np.array([[0.0, 1.0], [1.0, 0.0]]))
    S = np.diag([-1.0, 1.0] * 3)
    I = np.eye(6)
    variants = {"input: negate cosine (--convention report)": (I, D), "input: negate sine": (I, S),
                "input: swap sine/cosine": (I, P), "output: negate cosine": (D, I),
                "output: negate sine": (S, I), "output: swap sine/cosine": (P, I)}
    for name, (L, R) in variants.items():
        print(name)
        for label, T, rep in (("QS", ours[0], np.array(TABLE_8_1)), ("unsteady", ours[1], np.array(TABLE_8_2))):
            M = L @ T @ R
            offs, spreads, mags = [], [], []
            for i in range(3):
                d = [np.degrees(np.angle(reflection(M[2*i:2*i+2, 2*j:2*j+2]) / reflection(rep[2*i:2*i+2, 2*j:2*j+2])))
                     for j in range(3)]
                m, sd = circ(d)
                offs.append(m)
                spreads.append(sd)
                mags.append([abs(reflection(M[2*i:2*i+2, 2*j:2*j+2])) / abs(reflection(rep[2*i:2*i+2, 2*j:2*j+2]))
                             for j in range(3)])
            print(f"  {label:9s} row spread {np.round(spreads).astype(int)} deg, row offset {np.round(offs).astype(int)} deg,"
                  f" |ours|/|report| {np.round(np.array(mags), 3).tolist()}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
