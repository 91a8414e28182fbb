#!/usr/bin/env python3
"""Compare the Floquet results of two `hhcsim response --json` outputs (e.g. a golden file before a
change of the Floquet integrator and the output after it).

    python3 scripts/compare_floquet.py OLD.json NEW.json [OLD2.json NEW2.json ...]

Per pair: the largest change of the structural exponents (real and imaginary parts, per rev) and
whether their branch labels and modes are the same; the number of resolved aerodynamic exponents and
the largest change of those resolved in both; the change of floquet_max_real and `stable`; the largest
relative change of the averaged-system estimates of the aerodynamic exponents unresolved in both; and
the largest relative change of every other number in the file, and how many other fields (strings,
integers, flags, keys, list lengths) differ outside the floquet* keys. Exit 1 if a label, mode,
station, `stable` or any such other field differs.
"""
import json
import sys


def other_numbers(a, b, worst, differ):
    """Largest relative change of the floats outside the floquet* keys (worst[0]); differ[0] counts
    everything else that is not equal there (other types, keys, lengths)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            differ[0] += 1
        for k in a:
            if not k.startswith("floquet") and k != "stable" and k in b:
                other_numbers(a[k], b[k], worst, differ)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            differ[0] += 1
        for x, y in zip(a, b):
            other_numbers(x, y, worst, differ)
    elif isinstance(a, float) and isinstance(b, float):
        if a != b:
            worst[0] = max(worst[0], abs(a - b) / max(abs(a), abs(b)))
    elif a != b or type(a) is not type(b):
        differ[0] += 1


def largest(pairs, key):
    return max([abs(x[key] - y[key]) for x, y in pairs] + [0.0])


def compare(old_path, new_path):
    old, new = json.load(open(old_path)), json.load(open(new_path))
    so, sn = old["floquet"], new["floquet"]
    ao, an = old.get("floquet_aerodynamic", []), new.get("floquet_aerodynamic", [])
    same = len(so) == len(sn) and len(ao) == len(an)
    ds = max([max(abs(x["real"] - y["real"]), abs(x["imag"] - y["imag"])) for x, y in zip(so, sn)] + [0.0])
    labels = all(x["branch"] == y["branch"] and x["mode"] == y["mode"] for x, y in zip(so, sn))
    stations = all(x["station"] == y["station"] for x, y in zip(ao, an))
    both = [(x, y) for x, y in zip(ao, an) if x["resolved"] and y["resolved"]]
    da = max([max(abs(x["real"] - y["real"]), abs(x["imag"] - y["imag"])) for x, y in both] + [0.0])
    un = [(x, y) for x, y in zip(ao, an) if not x["resolved"] and not y["resolved"]]
    du = max([abs(x["real"] - y["real"]) / max(abs(x["real"]), 1e-300) for x, y in un] + [0.0])
    flips = sum(x["resolved"] != y["resolved"] for x, y in zip(ao, an))
    worst, differ = [0.0], [0]
    other_numbers(old, new, worst, differ)
    print(f"{new_path}: structural max |d| {ds:.1e} per rev, participation {largest(list(zip(so, sn)), 'participation'):.1e}, "
          f"labels {'same' if labels else 'DIFFER'}; "
          f"resolved aerodynamic {sum(x['resolved'] for x in ao)} -> {sum(y['resolved'] for y in an)} ({flips} flags changed), "
          f"in both max |d| {da:.1e}, |multiplier| {largest(both, 'multiplier_abs'):.1e}; unresolved estimates max rel {du:.1e}; "
          f"floquet_max_real {new['floquet_max_real'] - old['floquet_max_real']:+.1e}, "
          f"stable {'same' if old['stable'] == new['stable'] else 'DIFFERS'}; "
          f"other numbers max rel {worst[0]:.1e}, other fields differing {differ[0]}")
    return same and labels and stations and old["stable"] == new["stable"] and differ[0] == 0


def main(argv):
    if len(argv) < 3 or len(argv) % 2 == 0:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    ok = True
    for i in range(1, len(argv), 2):
        ok = compare(argv[i], argv[i + 1]) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
