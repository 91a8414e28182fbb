#!/usr/bin/env python3
"""ctest run_formulations: `hhcsim run --formulations` (docs/ordering.md 6, docs/cli.md).

Runs `hhcsim run cases/soft_inplane.toml --out DIR --quick --hhc-mu 0.3 --no-plots --formulations
ordered` (the golden run_quick command plus the option) and checks:
  - the run's own files are those of the golden run without the option, byte for byte
    (tests/golden/soft_inplane/run_quick/, timings masked as scripts/golden.py masks them), apart from
    summary.json's one added key studies.formulations; its stdout is the golden stdout with the
    comparison's block inserted before the figures line;
  - formulations.json is the comparison of the shared library code: its points equal those of
    `hhc-verify formulations cases/soft_inplane.toml --mu 0.3 --aero quasisteady --formulations
    implicit ordered --transfer --closed-loop 5 --json` (every key but the timings `seconds`);
  - formulations.txt is the table printed on stdout, and the comparison has what it promises:
    implicit added as the reference, exact T and a 5-iteration closed loop per formulation, the
    ordered formulation's differences to implicit non-zero;
  - summary.json records the comparison (converged, files) and a bad formulation name exits 2
    naming --formulations before anything is written.
Usage: run_formulations.py HHCSIM VERIFY SOURCE_DIR WORK_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys


def fail(msg):
    print("run_formulations: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def untimed(data):
    data = re.sub(rb'"wall_s": [0-9.eE+-]+', b'"wall_s": "(time)"', data)
    return re.sub(rb"\(([0-9.]+) s; summary.json\)", b"((time) s; summary.json)", data)


def strip_seconds(x):
    if isinstance(x, dict):
        return {k: strip_seconds(v) for k, v in x.items() if k != "seconds"}
    if isinstance(x, list):
        return [strip_seconds(v) for v in x]
    return x


def main():
    hhcsim, verify, src, work = sys.argv[1:5]
    golden = os.path.join(src, "tests", "golden", "soft_inplane", "run_quick")
    out = os.path.join(work, "run_formulations")
    shutil.rmtree(out, ignore_errors=True)
    bad = subprocess.run([hhcsim, "run", "cases/soft_inplane.toml", "--out", out, "--quick", "--no-plots",
                          "--formulations", "ordered", "no-such-formulation"], cwd=src, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    if bad.returncode != 2 or "--formulations" not in bad.stderr or os.path.exists(out):
        fail(f"bad formulation: exit {bad.returncode}, stderr {bad.stderr!r}, folder written {os.path.exists(out)}")
    p = subprocess.run([hhcsim, "run", "cases/soft_inplane.toml", "--out", out, "--quick", "--hhc-mu", "0.3",
                        "--no-plots", "--formulations", "ordered"], cwd=src, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE)
    if p.returncode != 0:
        fail(f"hhcsim run --formulations exited {p.returncode}: {p.stderr.decode()[-2000:]}")
    for fn in sorted(os.listdir(golden)):
        with open(os.path.join(golden, fn), "rb") as fh:
            want = fh.read()
        with open(os.path.join(out, fn), "rb") as fh:
            got = untimed(fh.read())
        if fn == "summary.json":
            g = json.loads(got)
            if "formulations" not in g["studies"]:
                fail("summary.json: no studies.formulations")
            sf = g["studies"].pop("formulations")
            if sf["converged"] is not True or sf["files"] != ["formulations.json", "formulations.txt"]:
                fail(f"summary.json studies.formulations: {sf}")
            if g != json.loads(want):
                fail("summary.json differs from the golden one beyond studies.formulations")
        elif got != want:
            fail(f"{fn} differs from tests/golden/soft_inplane/run_quick/{fn}")
    with open(os.path.join(src, "tests", "golden", "soft_inplane", "run_quick.stdout"), "rb") as fh:
        want_stdout = fh.read()
    with open(os.path.join(out, "formulations.txt"), "rb") as fh:
        table = fh.read()
    stdout = untimed(p.stdout.replace(out.encode(), b"OUT"))
    block_start = stdout.find(b"\nformulations compared")
    if block_start < 0 or table not in stdout[block_start:]:
        fail("stdout: no comparison block with the table of formulations.txt")
    block_end = stdout.index(table, block_start) + len(table)
    if stdout[:block_start] + stdout[block_end:] != want_stdout:
        fail("stdout without the comparison block differs from tests/golden/soft_inplane/run_quick.stdout")
    with open(os.path.join(out, "formulations.json")) as fh:
        r = json.load(fh)
    if r["formulations"] != ["implicit", "ordered"] or r["aero"] != ["quasisteady"] or r["mu"] != [0.3]:
        fail(f"formulations.json plan: {r['formulations']} {r['aero']} {r['mu']}")
    if not r["converged"] or r["closed_loop"]["iterations"] != 5 or not r["transfer"]:
        fail("formulations.json: not converged, or no exact T / 5-iteration closed loop")
    pts = {x["formulation"]: x for x in r["points"]}
    d = pts["ordered"]["relative_to_implicit"]
    if not (d["hub_pp_max_abs_relative"] > 1e-3 and d["T_relative"] > 1e-3 and
            d["closed_loop"]["theta_final_relative"] > 1e-3):
        fail(f"ordered vs implicit differences are not there: {d['hub_pp_max_abs_relative']} {d['T_relative']}")
    v = subprocess.run([verify, "formulations", "cases/soft_inplane.toml", "--mu", "0.3", "--aero", "quasisteady",
                        "--formulations", "implicit", "ordered", "--transfer", "--closed-loop", "5", "--json"], cwd=src,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if v.returncode != 0:
        fail(f"hhc-verify formulations exited {v.returncode}")
    vr = json.loads(v.stdout)
    if strip_seconds(vr["points"]) != strip_seconds(r["points"]):
        fail("formulations.json points differ from hhc-verify formulations' (the shared code)")
    print("run_formulations: passed (golden files identical, comparison equal to hhc-verify's)")


if __name__ == "__main__":
    main()
