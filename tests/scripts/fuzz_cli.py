#!/usr/bin/python3
"""Command-line fuzzer of hhcsim (docs/fuzzing.md).

fuzz_cli.py HHCSIM CASES_DIR WORK [--count N] [--seed S] [--timeout T]

Generates N command lines (deterministic seed) for hhcsim's subcommands: valid `modes` lines with
random option sets (exit 0, --csv written, --json finite), and mutated lines for every subcommand --
unknown options, missing values, wrong types, out-of-range numbers, NaN/inf, missing, empty,
garbage, folder or bad-key case files, conflicting or repeated options, options of another
subcommand, a flag given a value (`--json=0`, which CLI11 would read as false). Only lines that are rejected before any solver runs are generated for the slow
subcommands (hover, trim, response, hhc, hhc-open, run).

Asserts for every line: no signal, no timeout; the exit code expected (2 for bad input, 0 for
valid); on exit 2 a message on stderr that names the offending option, value or file; on failure
nothing written at the --csv/--out path (and no temporary file left). Exits 1 on any failure.
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fuzz_common import exit_problems, finite_json  # noqa: E402

SLOW = ["hover", "trim", "response", "hhc", "hhc-open", "run"]

# Options per subcommand: name -> kind (flag | int(lo, hi) | float(lo, hi) | enum(values) | path)
COMMON_SIM = {
    "--json": ("flag",), "--verbose": ("flag",),
    "--aero": ("enum", ["quasisteady", "unsteady", "typical-section"]),
    "--apparent-mass": ("enum", ["on", "off"]),
    "--loads": ("enum", ["implicit", "ordered", "ordered-report"]),
    "--jacobian": ("enum", ["analytic", "fd"]),
    "--linearize": ("enum", ["frozen-H", "full"]),
    "--reverse-flow": ("enum", ["4.31", "4.29"]),
    "--axial-displacement": ("enum", ["on", "off"]),
    "--trim": ("enum", ["flap", "full"]),
    "--trim-model": ("enum", ["reported", "reduced"]),
    "--theta0-deg": ("float", None, None), "--lambda": ("float", None, None),
}
FORWARD = {
    "--mu": ("float", 0.0, 1.0), "--theta1s-deg": ("float", None, None), "--theta1c-deg": ("float", None, None),
    "--convergence": ("enum", ["norm", "sum"]), "--tolerance": ("float", 1e-300, None),
    "--harmonics": ("int", 1, 30), "--max-iterations": ("int", 1, 1000), "--tabulate": ("int", 0, 4001),
    "--timing": ("flag",), "--csv": ("path",), "--hub-quadrature": ("enum", ["eom", "report16"]),
    "--hub-history": ("path",), "--hub-harmonics": ("int", 1, 60),
    "--solver": ("enum", ["quasilinearization", "harmonic-balance"]),
}
HHC_COMMON = {
    "--mu": ("float", 0.0, 1.0), "--aero": ("enum", ["quasisteady", "unsteady"]),
    "--apparent-mass": ("enum", ["on", "off"]), "--objective": ("enum", ["shears", "shears-moments"]),
    "--tolerance": ("float", 1e-300, None), "--harmonics": ("int", 1, 30), "--central-step": ("float", 1e-300, None),
    "--csv": ("path",), "--json": ("flag",), "--verbose": ("flag",),
}
OPTIONS = {
    "modes": {"--json": ("flag",), "--csv": ("path",), "--elements": ("int", 2, 200),
              "--collective-deg": ("float", None, None), "--stations": ("int", 2, 10001)},
    "hover": dict(COMMON_SIM),
    "response": dict(COMMON_SIM, **FORWARD),
    "trim": {"--mu": ("float", 0.0, 1.0), "--method": ("enum", ["flap", "full"]),
             "--aero": ("enum", ["quasisteady", "unsteady"]), "--json": ("flag",), "--verbose": ("flag",),
             "--trim-model": ("enum", ["reported", "reduced"])},
    "hhc": dict(HHC_COMMON, **{"--mode": ("enum", ["local", "global"]), "--iterations": ("int", 0, 100),
                               "--step-mu": ("float", 0.0, 1.0), "--step-iterations": ("int", 0, 100),
                               "--lambda": ("float", 1e-300, None), "--noise": ("enum", ["later", "first"]),
                               "--max-amplitude-deg": ("float", 0.0, None),
                               "--transfer": ("enum", ["increments", "central"]), "--timing": ("flag",)}),
    "hhc-open": dict(HHC_COMMON, **{"--study": ("enum", ["transfer", "phase", "linearity"]),
                                    "--channel": ("enum", ["0", "c", "s"]), "--exact": ("flag",),
                                    "--load-step": ("float", 1e-300, None), "--phase-step": ("float", 1.0, 360.0)}),
    "run": {"--out": ("path",), "--quick": ("flag",), "--no-plots": ("flag",)},
}
REQUIRED = {"response": ["--mu"], "trim": ["--mu"], "hhc": ["--mu"], "hhc-open": ["--mu"], "run": ["--out"]}


# Option pairs hhcsim refuses together (runtime/app/hhcsim.cpp `conflicts`): sub -> [(option, predicate of
# the other options given as a dict name -> value or True)]. Valid base lines avoid them; the
# "conflict" mutation adds one.
CONFLICTS = {
    "run": [("--mu", lambda g: "--quick" in g), ("--aero", lambda g: "--quick" in g)],
    "response": [("--trim", lambda g: "--theta0-deg" in g), ("--trim-model", lambda g: "--theta0-deg" in g),
                 ("--trim-model", lambda g: g.get("--trim", "full") != "full")],
    "hover": [("--trim", lambda g: "--theta0-deg" in g), ("--trim-model", lambda g: "--theta0-deg" in g)],
    "trim": [("--trim-model", lambda g: g.get("--method", "full") != "full")],
    "modes": [("--stations", lambda g: "--csv" not in g)],
    "hhc": [("--step-iterations", lambda g: "--step-mu" not in g),
            ("--lambda", lambda g: g.get("--controller", "fixed-gain") not in ("cautious", "dual")),
            ("--mode", lambda g: g.get("--controller", "fixed-gain") in ("fixed-gain", "lms") and g["--mode"] != "local"),
            ("--central-step", lambda g: g.get("--transfer", "increments") != "central")],
    "hhc-open": [("--central-step", lambda g: g.get("--study", "transfer") != "transfer"),
                 ("--exact", lambda g: g.get("--study", "transfer") != "transfer"),
                 ("--load-step", lambda g: "--exact" not in g),
                 ("--channel", lambda g: g.get("--study", "transfer") != "phase"),
                 ("--phase-step", lambda g: g.get("--study", "transfer") != "phase")],
}


def given_options(args):
    g, i = {}, 0
    while i < len(args):
        a = args[i]
        if a.startswith("--"):
            if "=" in a:
                k, v = a.split("=", 1)
                g[k] = v
            elif i + 1 < len(args) and not args[i + 1].startswith("--"):
                g[a] = args[i + 1]
                i += 1
            else:
                g[a] = True
        i += 1
    return g


def conflicting(sub, args):
    g = given_options(args)
    return [o for o, pred in CONFLICTS.get(sub, []) if o in g and pred(g)]


class Line:
    def __init__(self, sub, args, expect, mention, outputs, what):
        self.sub, self.args, self.expect, self.mention, self.outputs, self.what = sub, args, expect, mention, outputs, what


def gen_path(g):
    return g.out_path("")


class Generator:
    def __init__(self, rng, cases, work):
        self.r, self.cases, self.work = rng, cases, work
        self.n = 0

    def out_path(self, ext):
        self.n += 1
        return os.path.join(self.work, "out", "o%d%s" % (self.n, ext))

    def valid_value(self, name, spec):
        kind = spec[0]
        if kind == "int":
            lo, hi = spec[1], spec[2]
            if name == "--elements":
                return str(self.r.randint(2, 8))
            if name == "--stations":
                return str(self.r.randint(2, 60))
            return str(self.r.randint(lo, min(hi, lo + 10)))
        if kind == "float":
            lo, hi = spec[1], spec[2]
            if name == "--collective-deg":
                return self.r.choice(["0", "-5", "8.5", "1e1", "+2", "0.0"])
            if lo is not None and hi is not None:
                return repr(round(self.r.uniform(lo, hi), 3))
            return repr(round(self.r.uniform(0.01, 5.0), 3))
        if kind == "enum":
            return self.r.choice(spec[1])
        if kind == "path":
            return self.out_path(".csv" if name == "--csv" else "")
        return None

    def base(self, sub):
        """A valid line for `sub` (required options included) and its output paths."""
        args = [sub, self.r.choice(self.cases)]
        outputs = []
        for req in REQUIRED.get(sub, []):
            v = self.valid_value(req, OPTIONS[sub][req])
            args += [req, v]
            if OPTIONS[sub][req][0] == "path":
                outputs.append(v)
        opts = [o for o in OPTIONS[sub] if o not in REQUIRED.get(sub, [])]
        for o in self.r.sample(opts, self.r.randint(0, min(3, len(opts)))):
            spec = OPTIONS[sub][o]
            if spec[0] == "flag":
                new = [o]
            else:
                v = self.valid_value(o, spec)
                new = [o, v]
            if conflicting(sub, args + new):  # an option pair hhcsim refuses together: left out
                continue
            args += new
            if spec[0] == "path":
                outputs.append(new[1])
        return args, outputs

    def bad_value(self, name, spec):
        """(value, expect) with a value that must be rejected (2) or may be either (None)."""
        kind = spec[0]
        if kind == "int":
            lo, hi = spec[1], spec[2]
            return self.r.choice([str(lo - 1), str(hi + 1), "abc", "1.5", "nan", "1e400", "-", "0x",
                                  str(2 ** 63), str(-2 ** 63 - 1), "2 3"]), 2
        if kind == "float":
            lo, hi = spec[1], spec[2]
            vals = ["nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e999", "-1e999", "abc", "1.0.0", "0x1g",
                    "1,5"]
            if lo is not None:
                vals += [repr(lo - 0.5) if lo > 0 else "-0.001"]
            if hi is not None:
                vals += [repr(hi + 0.001), repr(hi * 10 + 1)]
            return self.r.choice(vals), 2
        if kind == "enum":
            return self.r.choice(["bogus", "", spec[1][0].upper(), spec[1][0] + " ", "1"]), 2
        return None, None

    def mutate(self, sub, args, outputs):
        """Apply one fatal mutation; returns (args, expect, mention, what)."""
        r = self.r
        kinds = ["unknown_option", "missing_value", "bad_value", "bad_case", "extra_positional", "repeat_option",
                 "foreign_option", "missing_required", "flag_value"]
        if sub in CONFLICTS:
            kinds.append("conflict")
        if sub in ("modes", "run"):
            kinds.append("bad_output")
        k = r.choice(kinds)
        if k == "bad_output":
            folder = os.path.join(self.work, "cases", "folder.toml")
            if sub == "modes":
                bad = r.choice([os.path.join(self.work, "no_such_dir", "m.csv"), folder])
                args = [a for a in args if a not in ("--csv",) and not a.endswith(".csv")]
                return args + ["--csv", bad], 2, bad, "bad output --csv " + os.path.basename(bad)
            i = args.index("--out")
            bad = self.cases[0]  # an existing regular file
            return args[:i] + ["--out", bad] + args[i + 2:], 2, "--out", "bad output --out file"
        if k == "conflict":  # two options hhcsim refuses together: the message names the first
            o, pred = r.choice(CONFLICTS[sub])
            add = []
            for cand in ([], ["--quick"], ["--theta0-deg", "5"]):
                if cand and cand[0] not in OPTIONS[sub]:
                    continue
                g = given_options(args + add + cand + [o, "1"])
                if pred(g):
                    add = cand
                    break
            spec = OPTIONS[sub].get(o, ("float", 0.0, 0.9) if o == "--mu" else ("enum", ["unsteady"]))
            val = [] if spec[0] == "flag" else [self.valid_value(o, spec) if o != "--mode" else "global"]
            new = args + [a for a in add if a not in args] + [o] + val
            if not conflicting(sub, new):
                return self.mutate(sub, args, outputs)
            return new, 2, conflicting(sub, new)[0], "conflict " + o
        if k == "flag_value":  # a flag given a value (CLI11 would read --json=0 as false): refused
            flags = [o for o, s in OPTIONS[sub].items() if s[0] == "flag"]
            o = r.choice(flags)
            v = r.choice(["0", "1", "false", "2", "yes", "", "abc"])
            return args + [o + "=" + v], 2, o, "flag with a value " + o
        if k == "missing_required" and sub not in REQUIRED:
            k = "bad_value"
        if k in ("bad_value", "repeat_option") and not any(s[0] in ("int", "float", "enum") for s in OPTIONS[sub].values()):
            k = "repeat_path" if sub == "run" else "unknown_option"
        if k == "repeat_path":
            return args + ["--out", gen_path(self)], 2, "--out", "repeated --out"
        if k == "unknown_option":
            opt = r.choice(["--bogus", "--Json", "-x", "--mu0", "--elements-count", "--csv-file", "---json", "--"])
            pos = r.choice([2, len(args)])  # not between an option and its value
            if opt == "--":  # everything after -- is positional: an extra case argument
                args = args + ["--", "extra.toml"]
                return args, 2, "extra.toml", "-- extra positional"
            args = args[:pos] + [opt] + args[pos:]
            return args, 2, opt.lstrip("-")[:4] if opt != "-x" else "-x", "unknown option " + opt
        if k == "missing_value":
            opts = [o for o, s in OPTIONS[sub].items() if s[0] != "flag"]
            o = r.choice(opts)
            return args + [o], 2, o, "missing value for " + o
        if k == "bad_value":
            opts = [o for o, s in OPTIONS[sub].items() if s[0] in ("int", "float", "enum")]
            o = r.choice(opts)
            v, expect = self.bad_value(o, OPTIONS[sub][o])
            if v == "":
                expect = None  # CLI11 reads an empty value as the default: 0 or 2
            # drop an existing occurrence of o
            if o in args:
                i = args.index(o)
                args = args[:i] + args[i + 2:]
            if expect is None and sub in SLOW:
                return self.mutate(sub, args, outputs)  # never run a solver
            if r.random() < 0.3:
                args = args + [o + "=" + v]
            else:
                args = args + [o, v]
            return args, expect, o, "bad value %s %r" % (o, v)
        if k == "bad_case":
            bad = r.choice(list(self.bad_cases.items()))
            args = [args[0], bad[1][0]] + args[2:]
            return args, 2, bad[1][1], "bad case " + bad[0]
        if k == "extra_positional":
            extra = r.choice([self.cases[0], "trim", "modes", "x.toml", "0.3"])
            return args + [extra], 2, extra, "extra positional " + extra
        if k == "repeat_option":
            opts = [o for o, s in OPTIONS[sub].items() if s[0] in ("int", "float", "enum")]
            o = r.choice(opts)
            v = self.valid_value(o, OPTIONS[sub][o])
            return args + [o, v, o, v], 2, o, "repeated " + o
        if k == "foreign_option":
            others = [o for s, opts in OPTIONS.items() for o in opts if o not in OPTIONS[sub]]
            o = r.choice(others)
            return args + [o, "1"], 2, o, "option of another subcommand " + o
        # missing_required
        req = REQUIRED[sub][0]
        i = args.index(req)
        return args[:i] + args[i + 2:], 2, req, "missing required " + req

    def line(self):
        r = self.r
        u = r.random()
        if u < 0.35:
            args, outputs = self.base("modes")
            return Line("modes", args, 0, None, outputs, "valid modes")
        if u < 0.40:
            special = r.choice([([], 2, "subcommand", "no subcommand"), (["--help"], 0, None, "--help"),
                                (["modes", "--help"], 0, None, "modes --help"),
                                (["bogus", self.cases[0]], 2, "bogus", "unknown subcommand"),
                                (["modes"], 2, "case", "modes without case"),
                                (["--version"], 2, "--version", "--version")])
            return Line(special[0][0] if special[0] else "", special[0], special[1], special[2], [], special[3])
        sub = r.choice(["modes", "modes"] + SLOW)
        args, outputs = self.base(sub)
        args, expect, mention, what = self.mutate(sub, args, outputs)
        # outputs stay in the line: on failure nothing may be written there
        outputs = [a for a in args if a.startswith(os.path.join(self.work, "out"))]
        return Line(sub, args, expect, mention, outputs, what)


def make_bad_cases(work, cases_dir):
    d = os.path.join(work, "cases")
    os.makedirs(d, exist_ok=True)
    soft = open(os.path.join(cases_dir, "soft_inplane.toml")).read()
    bad = {}
    p = os.path.join(d, "empty.toml")
    open(p, "w").close()
    bad["empty"] = (p, "empty.toml")
    p = os.path.join(d, "garbage.toml")
    with open(p, "wb") as f:
        f.write(bytes(random.Random(5).randrange(256) for _ in range(300)))
    bad["garbage"] = (p, "garbage.toml")
    p = os.path.join(d, "truncated.toml")
    open(p, "w").write(soft[: soft.index("[blade.properties]")])
    bad["truncated"] = (p, "truncated.toml")
    p = os.path.join(d, "zero_blades.toml")
    open(p, "w").write(soft.replace("blades = 4", "blades = 0"))
    bad["bad key"] = (p, "rotor.blades")
    p = os.path.join(d, "nan_mass.toml")
    open(p, "w").write(soft.replace("mass = 1.0", "mass = nan"))
    bad["nan value"] = (p, "blade.properties.mass")
    p = os.path.join(d, "unreachable.toml")  # parses; the frequency tuning rejects it
    open(p, "w").write(soft.replace("torsion = 3.17", "torsion = 0.5"))
    bad["unreachable target"] = (p, "blade.frequency_targets.torsion")
    p = os.path.join(d, "folder.toml")
    os.makedirs(p, exist_ok=True)
    bad["folder"] = (p, "folder.toml")
    bad["missing"] = (os.path.join(d, "no_such_case.toml"), "no_such_case.toml")
    if os.geteuid() != 0:  # root reads any file: an unreadable file cannot be made
        p = os.path.join(d, "unreadable.toml")
        open(p, "w").write(soft)
        os.chmod(p, 0)
        bad["unreadable"] = (p, "unreadable.toml")
    return bad


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("hhcsim")
    ap.add_argument("cases_dir")
    ap.add_argument("work")
    ap.add_argument("--count", type=int, default=300)
    ap.add_argument("--seed", type=int, default=20261215)
    ap.add_argument("--timeout", type=float, default=20.0)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(os.path.join(a.work, "out"))
    cases = [os.path.join(a.cases_dir, c) for c in sorted(os.listdir(a.cases_dir)) if c.endswith(".toml")]
    rng = random.Random(a.seed)
    gen = Generator(rng, cases, a.work)
    gen.bad_cases = make_bad_cases(a.work, a.cases_dir)
    t0 = time.time()
    counts = {"tries": 0, "exit0": 0, "exit2": 0, "failures": 0}
    per_what = {}
    failures = []
    for i in range(a.count):
        ln = gen.line()
        cmd = [a.hhcsim] + ln.args
        counts["tries"] += 1
        key = ln.what.split(" ")[0] + (" " + ln.what.split(" ")[1] if ln.what.startswith(("bad", "missing", "unknown")) else "")
        per_what[key] = per_what.get(key, 0) + 1
        problems = []
        try:
            p = subprocess.run(cmd, capture_output=True, timeout=a.timeout)
            rc, out, err = p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")
        except subprocess.TimeoutExpired:
            rc, out, err = None, "", ""
            problems.append("timeout after %.0f s" % a.timeout)
        if rc is not None:
            problems += exit_problems(rc, ln.expect, err, ln.mention)
            if rc == 2:
                counts["exit2"] += 1
            if rc == 0:
                counts["exit0"] += 1
                if "--json" in ln.args and ln.sub == "modes":
                    try:
                        j = json.loads(out)
                        if not finite_json(j["modes"]) or not finite_json(j["uncoupled_fundamental_per_rev"]):
                            problems.append("--json with non-finite or null numbers")
                    except (ValueError, KeyError) as e:
                        problems.append("--json output not JSON with modes: %s" % e)
                for o in ln.outputs:
                    if not os.path.isfile(o) or os.path.getsize(o) == 0:
                        problems.append("exit 0 but %s not written" % o)
            if rc != 0:
                for o in ln.outputs:
                    if os.path.exists(o):
                        problems.append("failed (exit %d) but wrote %s" % (rc, o))
        leftovers = [f for f in os.listdir(os.path.join(a.work, "out")) if ".tmp." in f]
        if leftovers:
            problems.append("temporary files left: %s" % leftovers)
        if problems:
            counts["failures"] += 1
            failures.append("%s\n    [%s] %s\n    stderr: %s" % (" ".join(cmd), ln.what, "; ".join(problems),
                                                                   err.strip().replace("\n", " | ")[-300:]))
        for o in ln.outputs:  # keep the folder small and paths fresh
            if os.path.isdir(o):
                shutil.rmtree(o, ignore_errors=True)
            elif os.path.exists(o):
                os.remove(o)
    dt = time.time() - t0
    print("fuzz cli: seed %d, %d command lines, %d exit 0, %d exit 2, %d failures, %.1f s" %
          (a.seed, counts["tries"], counts["exit0"], counts["exit2"], counts["failures"], dt))
    for k in sorted(per_what):
        print("  %-28s %4d" % (k, per_what[k]))
    for f in failures[:30]:
        print("FAIL " + f)
    # the generator must produce both outcomes
    if counts["exit0"] < a.count // 10 or counts["exit2"] < a.count // 3:
        print("FAIL generator degenerate: too few valid or invalid lines")
        return 1
    return 1 if counts["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
