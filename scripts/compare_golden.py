#!/usr/bin/env python3
"""Summarize how two golden trees differ, by kind of quantity (for the rows of docs/golden.md).

    python3 scripts/compare_golden.py OLD_DIR NEW_DIR

OLD_DIR and NEW_DIR are two copies of tests/golden (e.g. `git worktree add /tmp/old HEAD~1` and its
tests/golden, against this tree's). For every JSON file that differs, the largest change of each
kind, with where it is:

  trim angles (deg, absolute), lambda (absolute), generalized coordinates and tip response (relative
  to the largest entry of the same key), hub and root loads (relative to the largest value of the
  same load component), C_T / C_P / C_H (relative, values above 1e-6), structural exponents and
  eigenvalues (per rev, absolute; `floquet[]` and `eigenvalues[]`), floquet_max_real (absolute),
  percentages (absolute percentage points), HHC transfer matrices (`T*`, `block_form`, `transfer`:
  relative to the largest entry of the same key), HHC vibration vectors (`Z*`: relative likewise),
  HHC control angles (`theta_deg[]`, `theta*_deg[]`: deg, absolute), and every other number
  (relative to the largest entry of the same key: "other").

Residual norms and timings are left out (they move by up to 100 % of themselves near their floors),
and so are the aerodynamic exponents (`floquet_aerodynamic`, `aerodynamic_eigenvalues`: see
scripts/compare_floquet.py). Also listed: changed strings, flags and nulls, keys only in one tree,
residual-history lengths, and the files (any kind) that differ in bytes or exist in one tree only.
CSV contents are not parsed (the JSON files carry the same numbers). Exit 0: a summary, not a check
(scripts/golden.py is the check); 2 on a usage error.
"""
import json
import os
import re
import sys


def flat(x, p=""):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from flat(v, f"{p}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from flat(v, f"{p}[{i}]")
    else:
        yield p, x


def number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def component(key):
    """The load component a hub/root-load key belongs to: '.hub_loads.lateral_shear'."""
    m = re.match(r"(.*?\.(?:hub_loads|root_loads)\.[^.\[]+)", key)
    return m.group(1) if m else key


def kind(key):
    if "residual" in key or key.endswith("_s") or "floquet_aerodynamic" in key or "aerodynamic_eigenvalues" in key:
        return None
    if re.search(r"theta\w*_deg$", key) or key.endswith("alpha_deg"):
        return "trim angles, deg"
    if key.endswith(".lambda"):
        return "lambda"
    if "generalized_coordinates" in key or "tip_response" in key:
        return "generalized coordinates and tip response, relative"
    if "hub_loads" in key or "root_loads" in key:
        return "hub and root loads, relative to the component"
    if re.search(r"\.(CT|CP|CH)$", key):
        return "C_T, C_P, C_H, relative"
    if re.search(r"(floquet|eigenvalues)\[\d+\]\.(real|imag)$", key):
        return "structural exponents, per rev"
    if key.endswith("floquet_max_real"):
        return "floquet_max_real, per rev"
    if "percent" in key:
        return "percentages, points"
    if key.endswith("iterations") or key.endswith("evaluations") or key.endswith("responses"):
        return "counts"
    if re.search(r"theta\w*_deg\[\d+\]$", key):
        return "HHC control angles, deg"
    if re.search(r"\.(T\w*|block_form|transfer)(\.\w+)*(\[\d+\])+$", key):
        return "HHC transfer matrices, relative"
    if re.search(r"\.Z\w*(\[\d+\])+$", key):
        return "HHC vibration vectors, relative"
    return "other, relative"


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    old, new = argv[1], argv[2]
    worst = {}
    strings, lengths, differing = [], [], []
    for root, _, files in sorted(os.walk(old)):
        for f in sorted(files):
            po = os.path.join(root, f)
            rel = os.path.relpath(po, old)
            pn = os.path.join(new, rel)
            if not os.path.exists(pn):
                differing.append(rel + " (missing in NEW)")
                continue
            with open(po, "rb") as a, open(pn, "rb") as b:
                if a.read() == b.read():
                    continue
            differing.append(rel)
            if not f.endswith(".json"):
                continue
            with open(po) as fa, open(pn) as fb:
                A, B = json.load(fa), json.load(fb)
            a, b = dict(flat(A)), dict(flat(B))
            group_max, comp_max = {}, {}
            for k, v in a.items():
                if number(v):
                    g = re.sub(r"\[\d+\]", "[]", k)
                    group_max[g] = max(group_max.get(g, 0.0), abs(v))
                    c = component(k)
                    comp_max[c] = max(comp_max.get(c, 0.0), abs(v))
            for k in sorted(set(b) - set(a)):
                strings.append(f"{rel}:{k}: only in NEW ({b[k]!r})")
            for k, v in a.items():
                if k not in b:
                    strings.append(f"{rel}:{k}: only in OLD ({v!r})")
                    continue
                w = b[k]
                if not number(v) or not number(w):
                    if v != w:
                        strings.append(f"{rel}:{k}: {v!r} -> {w!r}")
                    continue
                kd = kind(k)
                if kd is None:
                    continue
                d = abs(v - w)
                if kd.startswith("generalized") or kd.endswith("relative") and not kd.startswith("C_T"):
                    d /= max(group_max[re.sub(r"\[\d+\]", "[]", k)], 1e-300)
                elif kd.startswith("hub and root"):
                    cm = comp_max[component(k)]
                    if cm < 1e-8:
                        continue
                    d /= cm
                elif kd.startswith("C_T"):
                    if abs(v) < 1e-6:
                        continue
                    d /= abs(v)
                if d > worst.get(kd, (0.0, ""))[0]:
                    worst[kd] = (d, f"{rel}:{k}: {v!r} -> {w!r}")
            for k in ("residual_history",):
                if isinstance(A, dict) and k in A and k in B and len(A[k]) != len(B[k]):
                    lengths.append(f"{rel}: {len(A[k])} -> {len(B[k])}")
    for root, _, files in sorted(os.walk(new)):
        for f in sorted(files):
            rel = os.path.relpath(os.path.join(root, f), new)
            if not os.path.exists(os.path.join(old, rel)):
                differing.append(rel + " (only in NEW)")
    print(f"{len(differing)} files differ")
    for kd in sorted(worst):
        d, where = worst[kd]
        print(f"  {kd}: {d:.2e}  ({where})")
    print("strings, flags, nulls and keys changed:" if strings else "strings, flags, nulls and keys changed: none")
    for s in strings:
        print("  " + s)
    print("residual_history lengths changed: " + (", ".join(lengths) if lengths else "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
