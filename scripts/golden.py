#!/usr/bin/env python3
"""Golden outputs of the tools: record them, or compare a build against them.

Every hhcsim subcommand on the six report cases (a few flight conditions each, `hhcsim run --quick`)
and `hhc-verify list` are run with an argument vector (no shell) from the repository root; each
command's exit code and standard output, and the JSON/CSV files that `hhcsim run` writes, are kept
under tests/golden/<case>/ (docs/golden.md).

    python3 scripts/golden.py --bin build/bin                 # compare (exit 1 on a difference)
    python3 scripts/golden.py --bin build/bin --case oh6a     # one case (ctest golden_<case>)
    python3 scripts/golden.py --bin build/bin --update        # record (a change of results on purpose)

The comparison is by bytes first. Where bytes differ, both sides are parsed (JSON, or CSV cells) and
every number is compared: the report gives, per file, the largest relative difference and where it
is. The check passes only for byte-identical files, or, with --rtol R (default 0: none allowed),
when every number agrees to R relative (|a - b| <= R max(|a|, |b|)) and everything else is equal.
"""
import argparse
import csv
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CASES = ["soft_inplane", "stiff_inplane", "torsionally_stiff", "hingeless_offset5", "articulated_offset5", "oh6a"]

# The report's advance ratios for each rotor: 0.3 for the chapter VII-X rotors, 0.253 for the OH-6A
# (chapter XI), and a low-speed point.
HHC_MU = {"oh6a": "0.253"}


def commands(case):
    """(name, argv after the tool, tool) for one case; the case path is relative to the root."""
    f = f"cases/{case}.toml"
    mu = HHC_MU.get(case, "0.3")
    sim = "hhcsim"
    return [
        ("modes", [sim, "modes", f, "--json"]),
        ("hover", [sim, "hover", f, "--json"]),
        ("hover_qs", [sim, "hover", f, "--aero", "quasisteady", "--json"]),
        ("trim_full", [sim, "trim", f, "--mu", mu, "--json"]),
        ("trim_flap", [sim, "trim", f, "--mu", mu, "--method", "flap", "--json"]),
        ("response_mu0.1", [sim, "response", f, "--mu", "0.1", "--json"]),
        ("response", [sim, "response", f, "--mu", mu, "--json"]),
        ("response_qs", [sim, "response", f, "--mu", mu, "--aero", "quasisteady", "--json"]),
        ("response_given", [sim, "response", f, "--mu", mu, "--theta0-deg", "8", "--theta1s-deg", "-4",
                            "--theta1c-deg", "1", "--lambda", "0.02", "--aero", "quasisteady", "--json"]),
        ("hhc_open_transfer", [sim, "hhc-open", f, "--mu", mu, "--aero", "quasisteady", "--study", "transfer",
                               "--json"]),
        ("hhc_closed", [sim, "hhc", f, "--mu", mu, "--aero", "quasisteady", "--controller", "deterministic",
                        "--mode", "global", "--iterations", "3", "--json"]),
    ]


def untimed(data):
    """The one thing that changes from run to run: wall-clock times (summary.json, the run's summary line)."""
    data = re.sub(rb'"wall_s": [0-9.eE+-]+', b'"wall_s": "(time)"', data)
    return re.sub(rb"\(([0-9.]+) s; summary.json\)", b"((time) s; summary.json)", data)


def run_commands(case, bindir, workdir):
    """Runs every command of one case; returns {relative file name: bytes} of what it recorded."""
    out = {}
    exits = {}
    for name, argv in commands(case):
        exe = os.path.join(bindir, argv[0])
        p = subprocess.run([exe] + argv[1:], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           stdin=subprocess.DEVNULL)
        exits[name] = p.returncode
        out[f"{name}.json"] = p.stdout
    # hhcsim run --quick (mu = the HHC advance ratio, quasisteady): its JSON and CSV files.
    rundir = os.path.join(workdir, f"run_{case}")
    mu = HHC_MU.get(case, "0.3")
    argv = [os.path.join(bindir, "hhcsim"), "run", f"cases/{case}.toml", "--out", rundir, "--quick",
            "--hhc-mu", mu, "--no-plots"]
    p = subprocess.run(argv, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
    exits["run_quick"] = p.returncode
    out["run_quick.stdout"] = untimed(p.stdout.replace(rundir.encode(), b"OUT"))
    if os.path.isdir(rundir):
        for fn in sorted(os.listdir(rundir)):
            # manifest.json lists the files the run wrote (not a result; its content is checked by
            # ctest reliability_run_folder_cannot_mix), so the golden set keeps the results only.
            if fn.endswith((".json", ".csv")) and fn != "manifest.json":
                with open(os.path.join(rundir, fn), "rb") as fh:
                    out[f"run_quick/{fn}"] = untimed(fh.read())
    out["exit_codes.json"] = (json.dumps(exits, indent=1, sort_keys=True) + "\n").encode()
    return out


def run_verify(bindir):
    p = subprocess.run([os.path.join(bindir, "hhc-verify"), "list", "--json"], cwd=ROOT, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
    return {"verify_list.json": p.stdout,
            "exit_codes.json": (json.dumps({"verify_list": p.returncode}, indent=1) + "\n").encode()}


def numbers_differ(a, b, rtol, path, worst):
    """Walks two parsed values; returns a list of non-numeric differences; updates worst numeric."""
    diffs = []
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None or isinstance(a, str) or isinstance(b, str):
        if a != b:
            diffs.append(f"{path}: {a!r} != {b!r}")
        return diffs
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if a == b:
            return diffs
        if not (math.isfinite(a) and math.isfinite(b)):
            diffs.append(f"{path}: {a!r} != {b!r}")
            return diffs
        rel = abs(a - b) / max(abs(a), abs(b))
        if rel > worst[0]:
            worst[0], worst[1] = rel, f"{path}: {a!r} vs {b!r}"
        return diffs
    if isinstance(a, dict) and isinstance(b, dict):
        if list(a.keys()) != list(b.keys()):
            diffs.append(f"{path}: keys {sorted(set(a) ^ set(b))} differ (or their order)")
        for k in a:
            if k in b:
                diffs += numbers_differ(a[k], b[k], rtol, f"{path}.{k}", worst)
        return diffs
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            diffs.append(f"{path}: length {len(a)} != {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            diffs += numbers_differ(x, y, rtol, f"{path}[{i}]", worst)
        return diffs
    diffs.append(f"{path}: type {type(a).__name__} != {type(b).__name__}")
    return diffs


def parse(name, data):
    text = data.decode("utf-8", errors="replace")
    if name.endswith(".json"):
        try:
            return json.loads(text) if text.strip() else None
        except json.JSONDecodeError:
            return text
    if name.endswith(".csv"):
        rows = list(csv.reader(io.StringIO(text)))

        def cell(s):
            try:
                return float(s)
            except ValueError:
                return s
        return [[cell(c) for c in r] for r in rows]
    return text


def compare(name, want, got, rtol):
    """Returns (ok, message)."""
    if want == got:
        return True, None
    worst = [0.0, ""]
    diffs = numbers_differ(parse(name, want), parse(name, got), rtol, name, worst)
    msg = []
    if diffs:
        msg += diffs[:8] + ([f"... {len(diffs) - 8} more"] if len(diffs) > 8 else [])
    if worst[0] > 0:
        msg.append(f"largest relative difference {worst[0]:.3e} at {worst[1]}")
    ok = not diffs and worst[0] <= rtol
    return ok, f"{name}: {'within rtol' if ok else 'DIFFERS'}: " + "; ".join(msg)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "bin"))
    ap.add_argument("--golden", default=os.path.join(ROOT, "tests", "golden"))
    ap.add_argument("--case", action="append", help="only this case (repeatable); 'verify' for hhc-verify list")
    ap.add_argument("--update", action="store_true", help="record instead of compare")
    ap.add_argument("--rtol", type=float, default=0.0, help="accept numbers within this relative difference")
    a = ap.parse_args()
    if not (a.rtol >= 0.0 and math.isfinite(a.rtol)):
        ap.error("--rtol: expected a finite number >= 0")
    bindir = os.path.abspath(a.bin)
    groups = a.case or (CASES + ["verify"])
    for g in groups:
        if g not in CASES and g != "verify":
            ap.error(f"--case: unknown case '{g}': expected one of {', '.join(CASES + ['verify'])}")
    failures = 0
    with tempfile.TemporaryDirectory(prefix="hhc-golden-") as work:
        for g in groups:
            got = run_verify(bindir) if g == "verify" else run_commands(g, bindir, work)
            gdir = os.path.join(a.golden, g)
            if a.update:
                if os.path.isdir(gdir):
                    shutil.rmtree(gdir)
                for rel, data in got.items():
                    path = os.path.join(gdir, rel)
                    os.makedirs(os.path.dirname(path), exist_ok=True)
                    with open(path, "wb") as fh:
                        fh.write(data)
                print(f"golden: {g}: recorded {len(got)} files")
                continue
            want = {}
            for dp, _, fns in os.walk(gdir):
                for fn in fns:
                    p = os.path.join(dp, fn)
                    with open(p, "rb") as fh:
                        want[os.path.relpath(p, gdir)] = fh.read()
            if not want:
                print(f"golden: {g}: no golden files in {gdir} (record them with --update)")
                failures += 1
                continue
            same = 0
            for rel in sorted(set(want) | set(got)):
                if rel not in got:
                    print(f"golden: {g}: {rel}: missing from this run")
                    failures += 1
                    continue
                if rel not in want:
                    print(f"golden: {g}: {rel}: new file, not in the golden set")
                    failures += 1
                    continue
                ok, msg = compare(rel, want[rel], got[rel], a.rtol)
                if msg:
                    print(f"golden: {g}: {msg}")
                if ok and want[rel] == got[rel]:
                    same += 1
                if not ok:
                    failures += 1
            print(f"golden: {g}: {same} of {len(want)} files byte-identical")
    if not a.update:
        print(f"golden: {'OK' if failures == 0 else f'{failures} difference(s)'}")
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
