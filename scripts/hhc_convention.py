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
import os
import sys

import numpy as np

# Report Tables 8.1 (quasisteady) and 8.2 (unsteady), transcribed once in the dossier's data file.
_VALUES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "dossier_report_values.json")
with open(_VALUES) as _fh:
    _REPORT = json.load(_fh)
TABLE_8_1 = _REPORT["T_qs"]["value"]
TABLE_8_2 = _REPORT["T_u"]["value"]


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
