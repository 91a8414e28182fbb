#!/usr/bin/python3
"""Command-line fuzzer of hhc-verify and hhc-derive, and of `hhc-verify eval`'s input files (docs/fuzzing.md).

fuzz_tools.py BIN_DIR SOURCE_DIR WORK [--count N] [--seed S] [--timeout T] [--jobs J] [--derive-runs D]

Generates N command lines (deterministic seed; hhcsim has its own fuzzer, fuzz_cli.py) and runs each
by exec with an argument vector (subprocess without a shell). Every line knows its documented outcome:

* hhc-verify: valid `list`, `list --json`, `eval KERNEL --input FILE` (a valid file written here),
  `velocities`, `jacobians --kernel K --samples 1|2 [--seed S] [--tolerance T] [--json]` and
  `SUB --help` (exit 0; JSON on stdout parsed, every number finite); mutated lines for every
  subcommand (unknown option or subcommand, missing value, bad --samples/--seed/--tolerance, unknown
  kernel, extra positional, repeated option, option of another subcommand, eval without --input, and
  eval inputs that are missing, a folder, a FIFO, a device, over 1 MiB, empty, malformed, with a
  duplicate, extra or missing key, a number that overflows a double): exit 2 with a message naming
  the option, kernel, file or key. The slow checks (consistency, ordering, report-equations,
  fingerprints) only get lines rejected before any check runs; `fingerprints --update` never occurs.
* hhc-derive: `--help` (0), mutated lines (unknown option, missing value, a template folder that does
  not exist, an extra positional, a repeated option, a flag given a value): exit 2 naming it; and
  --derive-runs D full derivations into a fresh --out folder (exit 0, files written, then `--check`
  of that folder exit 0). generated/ of the source tree is never written: every derivation has --out.

For every line: no signal, no timeout, the expected exit code, on exit 2 a message on stderr naming
what was wrong, nothing on stdout after a failure, no temporary *.tmp.* file left in the work folder.
Prints the counts by tool (inputs, accepted = exit 0, rejected = exit 2, failures); exits 1 on any failure.
"""
import argparse
import concurrent.futures
import json
import os
import random
import shutil
import stat
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fuzz_common import exit_problems, finite_json  # noqa: E402

FAST_VERIFY = ["list", "eval", "jacobians", "velocities"]
SLOW_VERIFY = ["consistency", "ordering", "report-equations", "fingerprints"]
CHECK_OPTS = {"--json": ("flag",), "--samples": ("int",), "--seed": ("uint",), "--tolerance": ("tol",),
              "--kernel": ("kernel",)}
VERIFY_OPTS = {  # each check has only the options it uses (verify/hhc_verify.cpp)
    "list": {"--json": ("flag",)},
    "eval": {"--input": ("file",)},
    "jacobians": CHECK_OPTS, "consistency": CHECK_OPTS, "ordering": CHECK_OPTS,
    "velocities": {"--json": ("flag",)},
    "fingerprints": {"--json": ("flag",), "--tolerance": ("tol",), "--kernel": ("kernel",), "--update": ("flag",)},
    "report-equations": {"--json": ("flag",), "--kernel": ("kernel",), "--terms": ("flag",), "--accept-open": ("flag",)},
}
DERIVE_OPTS = {"--out": ("path",), "--templates": ("path",), "--check": ("flag",), "--ordering-log": ("flag",)}


class Line:
    def __init__(self, tool, args, expect, mention, what, outputs=(), json_out=False, after=None):
        self.tool, self.args, self.expect, self.mention, self.what = tool, args, expect, mention, what
        self.outputs, self.json_out, self.after = list(outputs), json_out, after


class Generator:
    def __init__(self, rng, work, kernels):
        self.r, self.work, self.kernels = rng, work, kernels  # kernels: name -> input names
        self.n = 0
        self.inputs = self.make_inputs()

    def fresh(self, name):
        self.n += 1
        return os.path.join(self.work, "out", "%s%d" % (name, self.n))

    def make_inputs(self):
        """Input files for eval: one valid file per kernel, and bad ones (path, key the message must name)."""
        d = os.path.join(self.work, "inputs")
        os.makedirs(d, exist_ok=True)
        good, bad = {}, []
        for k, names in self.kernels.items():
            vals = {n: round(0.1 + 0.8 * ((i * 7919) % 97) / 97.0, 6) for i, n in enumerate(names)}
            p = os.path.join(d, "%s.json" % k)
            with open(p, "w") as f:
                json.dump({"inputs": vals} if len(good) % 2 else vals, f)
            good[k] = p
            first = names[0]
            text = json.dumps(vals)
            cases = {
                "dup": (text[:-1] + ', "%s": 1}' % first, first),
                "extra": (text[:-1] + ', "bogus_key": 1}', "bogus_key"),
                "extra_top": (json.dumps({"inputs": vals, "kernel": k}), "kernel"),
                "missing": (json.dumps({n: v for n, v in vals.items() if n != first}), first),
                "overflow": (text.replace('"%s": %s' % (first, json.dumps(vals[first])), '"%s": 1e400' % first, 1),
                             first),
                "string": (text.replace('"%s": %s' % (first, json.dumps(vals[first])), '"%s": "1"' % first, 1), first),
                "nested": (json.dumps({"inputs": dict(vals, **{first: {"value": 1}})}), first),
            }
            for c, (t, key) in cases.items():
                p = os.path.join(d, "%s_%s.json" % (k, c))
                with open(p, "w") as f:
                    f.write(t)
                bad.append((k, p, key, c))
        # file-level problems (any kernel)
        p = os.path.join(d, "empty.json")
        open(p, "w").close()
        bad.append((None, p, "empty.json", "empty file"))
        p = os.path.join(d, "malformed.json")
        open(p, "w").write('{"a": 1,,}')
        bad.append((None, p, "malformed.json", "malformed"))
        p = os.path.join(d, "big.json")
        with open(p, "w") as f:
            f.write(" " * (1 << 20) + "{}")
        bad.append((None, p, "big.json", "over 1 MiB"))
        p = os.path.join(d, "folder.json")
        os.makedirs(p, exist_ok=True)
        bad.append((None, p, "folder.json", "folder"))
        p = os.path.join(d, "fifo.json")
        if not os.path.exists(p):
            os.mkfifo(p)
        bad.append((None, p, "fifo.json", "FIFO"))
        bad.append((None, "/dev/zero", "/dev/zero", "device"))
        bad.append((None, os.path.join(d, "no_such.json"), "no_such.json", "missing file"))
        if os.geteuid() != 0:
            p = os.path.join(d, "unreadable.json")
            open(p, "w").write("{}")
            os.chmod(p, 0)
            bad.append((None, p, "unreadable.json", "unreadable"))
        self.good, self.bad = good, bad
        return good

    def kernel(self):
        return self.r.choice(sorted(self.kernels))

    def check_value(self, name):
        spec = CHECK_OPTS[name][0]
        if spec == "int":
            return str(self.r.randint(1, 2))
        if spec == "uint":
            return str(self.r.choice([0, 1, 7, 12345, 2 ** 32 - 1]))
        if spec == "tol":
            return self.r.choice(["1e-3", "0.5", "1", "1e-2", "2.5e-1"])
        if spec == "kernel":
            return self.kernel()
        return None

    def bad_check_value(self, name):
        spec = CHECK_OPTS[name][0]
        if spec == "int":
            return self.r.choice(["0", "-1", "abc", "1.5", "nan", "1e99", str(2 ** 63), "", "0x", "1 2"])
        if spec == "uint":
            return self.r.choice(["-1", "abc", "1.5", str(2 ** 32), str(2 ** 64), "nan", "", "1e3x"])
        if spec == "tol":
            return self.r.choice(["nan", "inf", "-inf", "0", "-0", "-1e-3", "abc", "1e999", "", "-nan", "0x"])
        if spec == "kernel":
            return self.r.choice(["bogus", "", "Kinematics", "kinematics ", "aero", "*"])
        return None

    # ---- hhc-verify ----
    def verify_valid(self):
        r = self.r
        u = r.random()
        if u < 0.25:
            j = r.random() < 0.6
            return Line("hhc-verify", ["list"] + (["--json"] if j else []), 0, None, "valid list", json_out=j)
        if u < 0.65:
            k = self.kernel()
            args = ["eval", k, "--input", self.good[k]]
            if r.random() < 0.5:
                args = ["eval", "--input", self.good[k], k]
            return Line("hhc-verify", args, 0, None, "valid eval", json_out=True)
        if u < 0.75:
            sub = r.choice(sorted(VERIFY_OPTS))
            return Line("hhc-verify", [sub, r.choice(["--help", "-h"])], 0, None, "valid --help")
        sub = r.choice(["jacobians", "velocities"]) if u < 0.97 else "velocities"
        args = [sub, "--kernel", self.kernel(), "--samples", str(r.randint(1, 2))]
        if sub == "velocities":
            args = [sub] + (["--json"] if r.random() < 0.5 else [])
        else:
            for o in r.sample(["--seed", "--tolerance", "--json"], r.randint(0, 2)):
                args += [o] if o == "--json" else [o, self.check_value(o)]
        return Line("hhc-verify", args, 0, None, "valid " + sub, json_out="--json" in args)

    def verify_bad(self):
        r = self.r
        sub = r.choice(FAST_VERIFY + SLOW_VERIFY)
        k = self.kernel()
        # a valid base line for sub, then one fatal mutation
        if sub == "list":
            base = ["list"]
        elif sub == "eval":
            base = ["eval", k, "--input", self.good[k]]
        elif sub == "velocities":
            base = [sub]
        elif sub in ("fingerprints", "report-equations"):
            base = [sub, "--kernel", k]
        else:
            base = [sub, "--kernel", k, "--samples", "1"]
        kinds = ["unknown_option", "missing_value", "extra_positional", "repeat_option", "foreign_option",
                 "unknown_subcommand"]
        if sub == "eval":
            kinds += ["bad_input"] * 6 + ["no_input", "unknown_kernel", "no_kernel"]
        elif sub not in ("list", "velocities"):
            kinds += ["bad_value"] * 3
        kind = r.choice(kinds)
        if kind == "unknown_subcommand":
            w = r.choice(["bogus", "List", "jacobian", "eval2", "check", "lis"])
            return Line("hhc-verify", [w] + base[1:], 2, w, "unknown subcommand")
        if kind == "unknown_option":
            o = r.choice(["--bogus", "--JSON", "-x", "--sample", "--kernels", "---json", "--tol"])
            return Line("hhc-verify", base[:1] + [o] + base[1:], 2, o.lstrip("-")[:4] if o != "-x" else "-x",
                        "unknown option")
        if kind == "missing_value":
            opts = [o for o, s in VERIFY_OPTS[sub].items() if s[0] != "flag"]
            if not opts:
                return Line("hhc-verify", base + ["--samples", "1"], 2, "--samples", "foreign option")
            o = r.choice(opts)
            return Line("hhc-verify", base + [o], 2, o, "missing value")
        if kind == "extra_positional":
            w = r.choice(["extra", "1", k, "list", "x.json"])
            if sub == "eval" and w == k:
                w = "extra"
            return Line("hhc-verify", base + [w], 2, w, "extra positional")
        if kind == "repeat_option":
            if sub in ("list", "velocities"):
                return Line("hhc-verify", base + ["--kernel", k], 2, "--kernel", "foreign option")
            o = "--input" if sub == "eval" else r.choice([o for o in ["--samples", "--seed", "--tolerance", "--kernel"]
                                                          if o in VERIFY_OPTS[sub]])
            v = self.good[k] if sub == "eval" else self.check_value(o)
            return Line("hhc-verify", base + [o, v], 2, o, "repeated option") if o in base else \
                Line("hhc-verify", base + [o, v, o, v], 2, o, "repeated option")
        if kind == "foreign_option":
            foreign = [o for o in ["--samples", "--seed", "--tolerance", "--kernel", "--input", "--update", "--terms",
                                   "--accept-open", "--json"] if o not in VERIFY_OPTS[sub]]
            o = r.choice(foreign)
            flag = o in ("--json", "--update", "--terms", "--accept-open")
            return Line("hhc-verify", base + ([o] if flag else [o, "1"]), 2, o, "foreign option")
        if kind == "bad_value":
            o = r.choice([o for o in ["--samples", "--seed", "--tolerance", "--kernel"] if o in VERIFY_OPTS[sub]])
            v = self.bad_check_value(o)
            b = [a for i, a in enumerate(base) if not (a == o or (i > 0 and base[i - 1] == o))]
            if v == "" and o == "--samples" or (v == "" and o == "--seed"):
                v = "abc"  # CLI11 reads an empty number as the default
            args = b + ([o + "=" + v] if r.random() < 0.3 else [o, v])
            mention = o if o != "--kernel" else (v if v.strip() else "kernel")
            if o == "--kernel" and v == "":
                mention = None  # an empty --kernel means every kernel: must still be refused? documented below
                return Line("hhc-verify", b + ["--kernel", "bogus2"], 2, "bogus2", "bad value --kernel")
            return Line("hhc-verify", args, 2, mention, "bad value " + o)
        if kind == "bad_input":
            choices = [b for b in self.bad if b[0] in (None, k)]
            kk, p, key, c = r.choice(choices)
            return Line("hhc-verify", ["eval", kk or k, "--input", p], 2, key, "bad input " + c)
        if kind == "no_input":
            return Line("hhc-verify", ["eval", k], 2, "--input", "eval without --input")
        if kind == "no_kernel":
            return Line("hhc-verify", ["eval", "--input", self.good[k]], 2, "KERNEL", "eval without kernel")
        w = r.choice(["bogus", "Kinematics", "kinematics_", "", "aero"])
        return Line("hhc-verify", ["eval", w, "--input", self.good[k]], 2, w if w else "''", "unknown kernel")

    # ---- hhc-derive ----
    def derive_line(self):
        r = self.r
        u = r.random()
        if u < 0.1:
            return Line("hhc-derive", [r.choice(["--help", "-h"])], 0, None, "valid --help")
        kind = r.choice(["unknown_option", "missing_value", "bad_templates", "extra_positional", "repeat_option",
                         "flag_value", "subcommand"])
        base = ["--out", self.fresh("gen")] if r.random() < 0.7 else []
        if r.random() < 0.3:
            base.append("--check")
        if kind == "unknown_option":
            o = r.choice(["--bogus", "--output", "-o", "--Check", "--ordering", "---out", "--template"])
            return Line("hhc-derive", base + [o], 2, o.lstrip("-")[:4] if o != "-o" else "-o", "unknown option",
                        outputs=base[1:2])
        if kind == "missing_value":
            o = r.choice(["--out", "--templates"])
            b = [a for i, a in enumerate(base) if not (a == o or (i > 0 and base[i - 1] == o))]
            return Line("hhc-derive", b + [o], 2, o, "missing value", outputs=b[1:2] if "--out" in b else [])
        if kind == "bad_templates":
            t = r.choice([os.path.join(self.work, "no_templates"), os.path.join(self.work, "inputs", "empty.json"),
                          "", "/nonexistent/templates"])
            if t == "":
                return Line("hhc-derive", base + ["--templates="], 2, "--templates", "bad templates",
                            outputs=base[1:2])
            return Line("hhc-derive", base + ["--templates", t], 2, t, "bad templates", outputs=base[1:2])
        if kind == "extra_positional":
            w = r.choice(["generated", "x", "--", "check"])
            if w == "--":
                return Line("hhc-derive", base + ["--", "more"], 2, "more", "extra positional", outputs=base[1:2])
            return Line("hhc-derive", base + [w], 2, w, "extra positional", outputs=base[1:2])
        if kind == "repeat_option":
            o = r.choice(["--out", "--templates"])
            v = self.fresh("gen") if o == "--out" else os.path.join(self.work, "no_templates")
            return Line("hhc-derive", base + [o, v, o, v], 2, o, "repeated option", outputs=[v] if o == "--out" else [])
        if kind == "flag_value":
            o = r.choice(["--check", "--ordering-log"])
            v = r.choice(["abc", "2", "maybe", "-1x"])
            return Line("hhc-derive", base + [o + "=" + v], 2, o, "flag with a value", outputs=base[1:2])
        w = r.choice(["list", "eval", "modes", "check"])
        return Line("hhc-derive", [w] + base, 2, w, "positional word", outputs=base[1:2])

    def derive_run(self):
        out = self.fresh("gen")
        after = ["--check", "--out", out]
        args = ["--out", out] + (["--ordering-log"] if self.r.random() < 0.3 else [])
        return Line("hhc-derive", args, 0, None, "valid derivation", outputs=[out], after=after)

    def line(self):
        u = self.r.random()
        if u < 0.72:
            return self.verify_valid() if self.r.random() < 0.3 else self.verify_bad()
        return self.derive_line()


def run_line(bins, ln, timeout, work):
    cmd = [bins[ln.tool]] + ln.args
    if ln.after:  # a full derivation: about 5 s of CPU, minutes on a loaded machine
        timeout = max(timeout, 900.0)
    problems = []
    try:
        p = subprocess.run(cmd, capture_output=True, timeout=timeout, stdin=subprocess.DEVNULL)
        rc, out, err = p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")
    except subprocess.TimeoutExpired:
        return None, ["timeout after %.0f s" % timeout], ""
    problems += exit_problems(rc, ln.expect, err, ln.mention)
    if rc == 2:
        if out.strip():
            problems.append("exit 2 with output on stdout")
        for o in ln.outputs:
            if os.path.exists(o):
                problems.append("failed but created %s" % o)
    if rc == 0 and ln.json_out:
        try:
            if not finite_json(json.loads(out), null_ok=True):
                problems.append("JSON with a non-finite number")
        except ValueError as e:
            problems.append("stdout is not JSON: %s" % e)
    if rc == 0 and ln.after:
        for o in ln.outputs:
            if not os.path.isdir(o) or len(os.listdir(o)) < 10:
                problems.append("derivation exit 0 but %s not written" % o)
        try:
            q = subprocess.run([bins[ln.tool]] + ln.after, capture_output=True, timeout=timeout,
                               stdin=subprocess.DEVNULL)
            if q.returncode != 0:
                problems.append("--check of the fresh output exit %d" % q.returncode)
        except subprocess.TimeoutExpired:
            problems.append("--check of the fresh output: timeout after %.0f s" % timeout)
    return rc, problems, err


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin_dir")
    ap.add_argument("source_dir")
    ap.add_argument("work")
    ap.add_argument("--count", type=int, default=300)
    ap.add_argument("--seed", type=int, default=20261217)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--derive-runs", type=int, default=0)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(os.path.join(a.work, "out"))
    bins = {t: os.path.join(a.bin_dir, t) for t in ("hhc-verify", "hhc-derive")}
    listing = json.loads(subprocess.run([bins["hhc-verify"], "list", "--json"], capture_output=True, check=True).stdout)
    kernels = {k["name"]: k["inputs"] for k in listing["kernels"]}
    gen = Generator(random.Random(a.seed), a.work, kernels)
    lines = [gen.line() for _ in range(a.count)]
    if a.derive_runs:  # spread through the run
        step = max(1, len(lines) // a.derive_runs)
        for i in range(a.derive_runs):
            lines.insert(min(len(lines), i * step + i), gen.derive_run())
    t0 = time.time()
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        results = list(ex.map(lambda ln: run_line(bins, ln, a.timeout, a.work), lines))
    dt = time.time() - t0
    counts = {t: {"inputs": 0, "accepted": 0, "rejected": 0, "failures": 0} for t in bins}
    per_what, failures = {}, []
    for ln, (rc, problems, err) in zip(lines, results):
        c = counts[ln.tool]
        c["inputs"] += 1
        c["accepted"] += rc == 0
        c["rejected"] += rc == 2
        per_what[(ln.tool, ln.what)] = per_what.get((ln.tool, ln.what), 0) + 1
        if problems:
            c["failures"] += 1
            failures.append("%s %s\n    [%s] %s\n    stderr: %s" % (ln.tool, " ".join(ln.args), ln.what,
                                                                   "; ".join(problems),
                                                                   err.strip().replace("\n", " | ")[-300:]))
    leftovers = []
    for root, _, files in os.walk(a.work):
        leftovers += [os.path.join(root, f) for f in files if ".tmp." in f]
    print("fuzz tools: seed %d, %d command lines, %.1f s, %d jobs" % (a.seed, len(lines), dt, a.jobs))
    for t, c in counts.items():
        print("  %-11s inputs %6d  accepted %6d  rejected %6d  failures %d" %
              (t, c["inputs"], c["accepted"], c["rejected"], c["failures"]))
    for (t, w) in sorted(per_what):
        print("    %-11s %-26s %5d" % (t, w, per_what[(t, w)]))
    for f in failures[:30]:
        print("FAIL " + f)
    if leftovers:
        print("FAIL temporary files left: %s" % leftovers[:10])
    bad = sum(c["failures"] for c in counts.values()) + bool(leftovers)
    v = counts["hhc-verify"]
    if v["accepted"] < v["inputs"] // 10 or v["rejected"] < v["inputs"] // 3:
        print("FAIL generator degenerate: too few valid or invalid hhc-verify lines")
        bad += 1
    # the FIFO and the unreadable file must not stay in the work folder of a later run
    for root, dirs, files in os.walk(a.work):
        for f in files:
            p = os.path.join(root, f)
            if stat.S_ISFIFO(os.lstat(p).st_mode):
                os.remove(p)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
