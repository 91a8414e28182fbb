#!/usr/bin/python3
"""ctest run_jobs_identical: `hhcsim run --jobs 2` writes the same files and stdout as `--jobs 1`.

Usage: run_jobs_identical.py HHCSIM CASE WORK [PLAN ...]

PLAN: "quick" (--quick: mu 0.3, quasisteady; the HHC study's trim is the trim study's) and/or
"sweep" (--mu 0.2 0.1 --aero quasisteady: two trims and responses per list, in the list's order,
and the HHC and open-loop trims at mu 0.3 computed apart); default both.

For each plan, hhcsim run CASE --out out --no-plots runs with --jobs 1 and --jobs 2 (each in its
own folder, so the paths on stdout agree) and the test fails unless
  - both exit 0 and write the same set of files;
  - every file is byte-identical, apart from the timing (summary.json: the value of "wall_s");
  - stdout is identical apart from the seconds of its last line ("(12.3 s; summary.json)");
  - stderr is whole lines, each a progress line "hhcsim run: [k/N] ..." or a warning, with one
    start and one done line per step k = 1..N, and with --jobs 2 the done lines count 1/N .. N/N.
The comparison must be able to fail: it is run on a copy of the serial output with two data rows of
trim.csv swapped and with one digit of hhc.json changed (each must be reported), and on one with
only "wall_s" changed (which must not).
"""
import os
import re
import shutil
import subprocess
import sys

PLANS = {"quick": ["--quick"], "sweep": ["--mu", "0.2", "0.1", "--aero", "quasisteady"]}
WALL = re.compile(rb'^(\s*"wall_s": )[-+0-9.eE]+(,?)$', re.M)
SECONDS = re.compile(rb"\(\d+(\.\d+)? s; summary\.json\)")
START = re.compile(r"^hhcsim run: \[(\d+)/(\d+)\] .* \.\.\.$")
DONE = re.compile(r"^hhcsim run: \[(\d+)/(\d+)\] .*: (done|NOT CONVERGED) \(\d+\.\d s(; (\d+)/(\d+) finished)?\)$")
WARNING = re.compile(r"^hhcsim run: warning: .*$")


def fail(msg):
    sys.stderr.write("run_jobs_identical: FAIL: " + msg + "\n")
    sys.exit(1)


def masked(name, data):
    if name == "summary.json":
        data, n = WALL.subn(rb"\1<timing>\2", data)
        if n != 1:
            raise AssertionError(f"summary.json: expected one wall_s line, found {n}")
    return data


def differences(a, b):
    """The differences between output folders a and b (timings excluded), as strings."""
    fa, fb = sorted(os.listdir(a)), sorted(os.listdir(b))
    if fa != fb:
        return [f"file sets differ: {fa} vs {fb}"]
    out = []
    for name in fa:
        with open(os.path.join(a, name), "rb") as fh:
            da = fh.read()
        with open(os.path.join(b, name), "rb") as fh:
            db = fh.read()
        ma, mb = masked(name, da), masked(name, db)
        if ma != mb:
            la, lb = ma.split(b"\n"), mb.split(b"\n")
            first = next((i for i in range(min(len(la), len(lb))) if la[i] != lb[i]), min(len(la), len(lb)))
            out.append(f"{name}: differs from line {first + 1}: {la[first:first + 1]} vs {lb[first:first + 1]}")
    return out


def check_stderr(text, parallel):
    lines = text.split("\n")
    if lines[-1] != "":
        fail("stderr does not end with a newline")
    starts, dones, counts = {}, {}, []
    total = None
    for line in lines[:-1]:
        m = START.match(line)
        d = DONE.match(line)
        if m:
            k, n = int(m.group(1)), int(m.group(2))
            starts[k] = starts.get(k, 0) + 1
        elif d:
            k, n = int(d.group(1)), int(d.group(2))
            dones[k] = dones.get(k, 0) + 1
            if parallel != (d.group(4) is not None):
                fail(f"done line {'without' if parallel else 'with'} a finished count: {line!r}")
            if parallel:
                counts.append(int(d.group(5)))
                if int(d.group(6)) != n:
                    fail(f"finished count of another total: {line!r}")
        elif WARNING.match(line):
            continue
        else:
            fail(f"stderr line is not a whole progress or warning line: {line!r}")
        if total is None:
            total = n
        elif n != total:
            fail(f"[k/N] with two totals ({total}, {n}): {line!r}")
        if not 1 <= k <= n:
            fail(f"step outside 1..N: {line!r}")
    want = {k: 1 for k in range(1, (total or 0) + 1)}
    if not total or starts != want or dones != want:
        fail(f"expected one start and one done line per step 1..{total}: starts {starts}, dones {dones}")
    if parallel and counts != list(range(1, total + 1)):
        fail(f"finished counts are not 1..{total} in order: {counts}")
    for line in lines[:-1]:
        if DONE.match(line) and START.match(line):
            fail(f"a line matches both forms: {line!r}")


def run(hhcsim, case, folder, plan, jobs):
    if os.path.exists(folder):
        shutil.rmtree(folder)
    os.makedirs(folder)
    argv = [hhcsim, "run", case, "--out", "out", "--no-plots", "--jobs", str(jobs)] + PLANS[plan]
    p = subprocess.run(argv, cwd=folder, capture_output=True)
    if p.returncode != 0:
        fail(f"{' '.join(argv)} exited {p.returncode}:\n{p.stderr.decode(errors='replace')[-2000:]}")
    return p


def negative_controls(serial_out, work):
    """The comparison reports a swapped pair of rows and a changed digit, and ignores wall_s."""
    def copy(tag):
        d = os.path.join(work, "control_" + tag)
        if os.path.exists(d):
            shutil.rmtree(d)
        shutil.copytree(serial_out, d)
        return d

    d = copy("rows")
    path = os.path.join(d, "trim.csv")
    with open(path) as fh:
        rows = fh.read().split("\n")
    if len(rows) < 4 or rows[1] == rows[2]:
        fail(f"negative control: trim.csv needs two different data rows, has {rows}")
    rows[1], rows[2] = rows[2], rows[1]
    with open(path, "w") as fh:
        fh.write("\n".join(rows))
    if not any(s.startswith("trim.csv") for s in differences(serial_out, d)):
        fail("negative control: two swapped rows of trim.csv were not reported")

    d = copy("digit")
    path = os.path.join(d, "hhc.json")
    with open(path) as fh:
        lines = fh.read().split("\n")
    number = re.compile(r"^(\s*-?\d+\.)(\d)(.*)$")
    k = next((i for i, line in enumerate(lines) if number.match(line)), None)
    if k is None:
        fail("negative control: no number on a line of its own in hhc.json")
    m = number.match(lines[k])
    lines[k] = m.group(1) + str((int(m.group(2)) + 1) % 10) + m.group(3)
    with open(path, "w") as fh:
        fh.write("\n".join(lines))
    if not any(s.startswith("hhc.json") for s in differences(serial_out, d)):
        fail("negative control: a changed digit of hhc.json was not reported")

    d = copy("wall")
    path = os.path.join(d, "summary.json")
    with open(path, "rb") as fh:
        data = fh.read()
    with open(path, "wb") as fh:
        fh.write(WALL.sub(rb"\g<1>12345.678\2", data))
    diff = differences(serial_out, d)
    if diff:
        fail(f"negative control: a changed wall_s was reported: {diff}")


def main():
    if len(sys.argv) < 4:
        sys.stderr.write(__doc__)
        return 2
    hhcsim, case, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
    plans = sys.argv[4:] or ["quick", "sweep"]
    for plan in plans:
        if plan not in PLANS:
            sys.stderr.write(f"run_jobs_identical: unknown plan {plan!r} (quick, sweep)\n")
            return 2
    for plan in plans:
        base = os.path.join(work, plan)
        p1 = run(hhcsim, case, os.path.join(base, "jobs1"), plan, 1)
        p2 = run(hhcsim, case, os.path.join(base, "jobs2"), plan, 2)
        o1, o2 = os.path.join(base, "jobs1", "out"), os.path.join(base, "jobs2", "out")
        diff = differences(o1, o2)
        if diff:
            fail(f"plan {plan}: --jobs 2 output differs from --jobs 1:\n  " + "\n  ".join(diff))
        s1, s2 = SECONDS.sub(b"(<timing>)", p1.stdout), SECONDS.sub(b"(<timing>)", p2.stdout)
        if s1 == p1.stdout:
            fail(f"plan {plan}: stdout has no '(S s; summary.json)' to mask: {p1.stdout[-300:]!r}")
        if s1 != s2:
            fail(f"plan {plan}: stdout differs between --jobs 1 and --jobs 2")
        check_stderr(p1.stderr.decode(), parallel=False)
        check_stderr(p2.stderr.decode(), parallel=True)
        negative_controls(o1, base)
        n = len(os.listdir(o1))
        print(f"run_jobs_identical: plan {plan}: {n} files and stdout identical for --jobs 1 and 2 "
              f"(timings masked); negative controls reported")
    return 0


if __name__ == "__main__":
    sys.exit(main())
