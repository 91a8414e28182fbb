#!/usr/bin/python3
"""Reliability tests of the three tools (docs/robustness.md, issue "Reliability and security").

    reliability.py BIN_DIR SOURCE_DIR WORK_DIR TEST

TEST is one of the functions named test_* below (ctest reliability_<TEST>). Each reproduces one
failure class of the issue and checks the fixed behaviour: exit code, message with the system's
reason, no temporary file left, nothing half written, and a rerun that succeeds.
"""
import json
import os
import shutil
import signal
import stat
import subprocess
import sys

BIN, SRC, WORK, TEST = [os.path.abspath(a) for a in sys.argv[1:4]] + [sys.argv[4]]
HHCSIM = os.path.join(BIN, "hhcsim")
DERIVE = os.path.join(BIN, "hhc-derive")
VERIFY = os.path.join(BIN, "hhc-verify")
CASE = os.path.join(SRC, "cases", "soft_inplane.toml")


def run(argv, env=None, stdout=subprocess.PIPE, cwd=None):
    e = dict(os.environ)
    e.pop("HHC_TEST_FAULT", None)
    if env:
        e.update(env)
    return subprocess.run(argv, stdout=stdout, stderr=subprocess.PIPE, env=e, cwd=cwd, timeout=600)


def check(cond, what):
    if not cond:
        raise SystemExit("FAIL: " + what)


def temporaries(folder):
    return [f for f in os.listdir(folder) if ".tmp." in f]


def fresh(name):
    d = os.path.join(WORK, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


# 1. No shell: hhc-derive --check compares in-process; hostile folder names are only names.
def test_no_shell_hostile_names():
    work = fresh("hostile")
    marker = os.path.join(work, "x")
    # Each --check derives every kernel (about 5 s of CPU): two names carry all the hostile characters.
    for i, name in enumerate(["it's gen", "$(touch x) \"`touch x`\";touch x -rf\nline"]):
        out = os.path.join(work, name)
        shutil.copytree(os.path.join(SRC, "generated"), out)
        if i == 0:
            r = run([DERIVE, "--check", "--out", out], cwd=work)
            check(r.returncode == 0, "%r: up-to-date copy must pass --check, got %d: %s" % (name, r.returncode, r.stderr))
        with open(os.path.join(out, "inertia.cpp"), "a") as f:
            f.write("// stale line\n")
        r = run([DERIVE, "--check", "--out", out], cwd=work)
        err = r.stderr.decode()
        check(r.returncode == 1, "%r: a stale copy must fail --check with 1, got %d" % (name, r.returncode))
        check("-// stale line" in err and "STALE" in err, "%r: the in-process difference is shown: %s" % (name, err))
        check("syntax error" not in err and "sh:" not in err, "%r: no shell involved: %s" % (name, err))
        check(not os.path.exists(marker), "%r: a command in the folder name ran" % name)
    # No std::system or popen in the product (tools, runtime, derive, verify).
    for root in ["runtime", "derive", "verify", "common"]:
        for dirpath, _, files in os.walk(os.path.join(SRC, root)):
            for f in files:
                if f.endswith((".cpp", ".hpp")):
                    text = open(os.path.join(dirpath, f), encoding="utf-8", errors="replace").read()
                    check("std::system(" not in text and "popen(" not in text, "shell call in %s/%s" % (dirpath, f))


# 2. Every write checked: stdout to a full device, unusable user paths, injected write failures.
def test_stdout_full_device():
    for argv in [[HHCSIM, "modes", CASE, "--json"], [VERIFY, "list", "--json"], [VERIFY, "list"],
                 [VERIFY, "eval", "inertia", "--input", os.path.join(WORK, "inertia_in.json")]]:
        if argv[1] == "eval":
            r = run([VERIFY, "list", "--json"])
            k = [k for k in json.loads(r.stdout)["kernels"] if k["name"] == "inertia"][0]
            with open(argv[-1], "w") as f:
                json.dump({n: 0.1 for n in k["inputs"]}, f)
            check(run(argv).returncode == 0, "eval of valid inputs")
        with open("/dev/full", "w") as full:
            r = run(argv, stdout=full)
        err = r.stderr.decode()
        check(r.returncode == 1, "%s > /dev/full: exit 1, got %d" % (" ".join(argv[1:]), r.returncode))
        check("cannot write standard output: No space left on device" in err, "strerror in message: " + err)


def test_unusable_output_paths():
    work = fresh("paths")
    os.makedirs(os.path.join(work, "ro"))
    os.chmod(os.path.join(work, "ro"), 0o500)
    cases = [(os.path.join(work, "no_such_dir", "m.csv"), "No such file or directory"),
             (work, "Is a directory"),
             (os.path.join(work, "x" * 300 + ".csv"), "File name too long")]
    if os.geteuid() != 0:  # root ignores permissions
        cases.append((os.path.join(work, "ro", "m.csv"), "Permission denied"))
    for path, reason in cases:
        r = run([HHCSIM, "modes", CASE, "--csv", path])
        err = r.stderr.decode()
        check(r.returncode == 2, "%s: exit 2, got %d" % (path[-40:], r.returncode))
        check(reason in err, "%s: the system's reason '%s' in: %s" % (path[-40:], reason, err))
    check(temporaries(work) == [], "temporary files left: %s" % temporaries(work))
    open(os.path.join(work, "file.txt"), "w").close()
    r = run([HHCSIM, "run", CASE, "--quick", "--no-plots", "--out", os.path.join(work, "file.txt", "sub")])
    check(r.returncode == 2 and b"Not a directory" in r.stderr, "run --out below a file: exit 2, got %d: %s" % (r.returncode, r.stderr))


def test_injected_write_failure():
    work = fresh("inject")
    csv = os.path.join(work, "m.csv")
    # The first checked write (the CSV file) fails: exit 1, reason, no file, no temporary.
    r = run([HHCSIM, "modes", CASE, "--csv", csv, "--json"], env={"HHC_TEST_FAULT": "write:1"})
    check(r.returncode == 1 and b"No space left on device" in r.stderr, "write:1 -> exit 1 with reason: %r" % r.stderr)
    check(not os.path.exists(csv) and temporaries(work) == [], "nothing half written: %s" % os.listdir(work))
    check(r.stdout == b"", "no JSON printed after a failed file write")
    # The second (stdout) fails: the CSV is complete, stdout empty, exit 1.
    r = run([HHCSIM, "modes", CASE, "--csv", csv, "--json"], env={"HHC_TEST_FAULT": "write:2"})
    check(r.returncode == 1 and r.stdout == b"", "write:2 -> exit 1, nothing on stdout")
    # Rerun without the fault succeeds.
    r = run([HHCSIM, "modes", CASE, "--csv", csv, "--json"])
    check(r.returncode == 0 and json.loads(r.stdout)["modes"], "rerun succeeds")
    # An existing file is never half-overwritten: its previous content stays on failure.
    before = open(csv).read()
    r = run([HHCSIM, "modes", CASE, "--csv", csv, "--stations", "3"], env={"HHC_TEST_FAULT": "write:1"})
    check(r.returncode == 1 and open(csv).read() == before, "previous file kept on failure")


def run_file_size_limited(argv, limit, stdout=subprocess.PIPE, cwd=None):
    """argv with `ulimit -f`: RLIMIT_FSIZE set in the child before exec and SIGXFSZ ignored, so that a
    write past the limit fails with EFBIG (instead of the default SIGXFSZ killing the process)."""
    import resource

    def limited():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    e = dict(os.environ)
    e.pop("HHC_TEST_FAULT", None)
    return subprocess.run(argv, stdout=stdout, stderr=subprocess.PIPE, env=e, cwd=cwd, timeout=600,
                          preexec_fn=limited)


def test_file_size_limit():
    work = fresh("fsize")
    csv = os.path.join(work, "m.csv")
    limit = 4096  # smaller than the CSV (2000 stations x 6 modes, 1.6 MB) and the largest generated file
    argv = [HHCSIM, "modes", CASE, "--csv", csv, "--stations", "2000"]
    # No file before: exit 1 with the system's reason, no file, no temporary, nothing on stdout.
    r = run_file_size_limited(argv + ["--json"], limit)
    check(r.returncode == 1 and b"File too large" in r.stderr, "modes --csv past ulimit -f: exit 1 with EFBIG's reason, "
          "got %d %r" % (r.returncode, r.stderr[-300:]))
    check(os.listdir(work) == [], "no partial file or temporary: %s" % os.listdir(work))
    check(r.stdout == b"", "no JSON printed after the failed file")
    # A previous file is kept whole.
    check(run(argv).returncode == 0, "the rerun without the limit succeeds")
    before = open(csv, "rb").read()
    check(len(before) > limit, "the CSV is larger than the limit (%d bytes)" % len(before))
    r = run_file_size_limited(argv[:-1] + ["3000"], limit)
    check(r.returncode == 1 and open(csv, "rb").read() == before and temporaries(work) == [],
          "previous CSV kept whole, no temporary: %d %s" % (r.returncode, os.listdir(work)))
    # Standard output redirected to a file past the limit: exit 1 with the reason (what the shell's
    # file holds is the tool's to flag, not to remove: it did not create it).
    with open(os.path.join(work, "stdout.json"), "wb") as f:
        r = run_file_size_limited([HHCSIM, "modes", CASE, "--json"], 1024, stdout=f)
    check(r.returncode == 1 and b"cannot write standard output: File too large" in r.stderr,
          "stdout past the limit: exit 1, got %d %r" % (r.returncode, r.stderr[-300:]))
    # hhc-derive: every file is written to a temporary first; one failing leaves the folder unchanged.
    out = os.path.join(work, "gen")
    shutil.copytree(os.path.join(SRC, "generated"), out)
    old = {f: open(os.path.join(out, f), "rb").read() for f in os.listdir(out)}
    with open(os.path.join(out, "inertia.cpp"), "ab") as f:
        f.write(b"// stale\n")
    stale = open(os.path.join(out, "inertia.cpp"), "rb").read()
    r = run_file_size_limited([DERIVE, "--out", out], limit)
    check(r.returncode == 1 and b"File too large" in r.stderr, "hhc-derive past the limit: exit 1, got %d %r" %
          (r.returncode, r.stderr[-300:]))
    check(temporaries(out) == [] and open(os.path.join(out, "inertia.cpp"), "rb").read() == stale,
          "output folder unchanged, no temporary: %s" % temporaries(out))
    r = run([DERIVE, "--out", out])
    check(r.returncode == 0 and temporaries(out) == [], "the rerun without the limit succeeds")
    check({f: open(os.path.join(out, f), "rb").read() for f in os.listdir(out)} == old, "and regenerates every file")


def test_signal_during_write():
    work = fresh("sigwrite")
    csv = os.path.join(work, "m.csv")
    # SIGTERM after the first of several write(2) calls of a large file (10001 stations x 6 modes).
    r = run([HHCSIM, "modes", CASE, "--csv", csv, "--stations", "10001"], env={"HHC_TEST_FAULT": "signal:write"})
    check(r.returncode == -signal.SIGTERM, "killed by SIGTERM, got %d" % r.returncode)
    check(os.listdir(work) == [], "no temporary or partial file after the signal: %s" % os.listdir(work))
    r = run([HHCSIM, "modes", CASE, "--csv", csv, "--stations", "10001"])
    check(r.returncode == 0 and os.path.getsize(csv) > (1 << 20), "rerun succeeds")


def test_derive_interrupted():
    work = fresh("derive_sig")
    out = os.path.join(work, "gen")
    shutil.copytree(os.path.join(SRC, "generated"), out)
    before = {f: open(os.path.join(out, f), "rb").read() for f in os.listdir(out)}
    r = run([DERIVE, "--out", out], env={"HHC_TEST_FAULT": "signal:regenerate:3"})
    check(r.returncode == -signal.SIGTERM, "hhc-derive killed by SIGTERM, got %d" % r.returncode)
    check(temporaries(out) == [], "no temporary files left in the output: %s" % temporaries(out))
    after = {f: open(os.path.join(out, f), "rb").read() for f in os.listdir(out)}
    check(before == after, "output folder unchanged by the interrupted run")
    # A failed write (injected) also leaves it unchanged, with exit 1 and the reason.
    r = run([DERIVE, "--out", out], env={"HHC_TEST_FAULT": "write:4"})
    check(r.returncode == 1 and b"No space left on device" in r.stderr, "write:4: exit 1 with reason: %r" % r.stderr)
    check(temporaries(out) == [], "no temporary after a failed write")
    # A temporary file of a killed run (kill -9 cannot be cleaned up) is reported by --check.
    open(os.path.join(out, "inertia.cpp.tmp.999999999"), "w").write("partial")
    r = run([DERIVE, "--check", "--out", out])
    check(r.returncode == 1 and b"temporary file left by an interrupted run" in r.stderr, "--check reports orphans")
    r = run([DERIVE, "--out", out])
    check(r.returncode == 0 and temporaries(out) == [], "a regeneration removes orphan temporaries")
    check(run([DERIVE, "--check", "--out", out]).returncode == 0, "rerun and check succeed")


def test_run_plotter_killed_with_parent():
    # hhcsim run interrupted while its plotter child runs: the child's process group is terminated,
    # no temporary file stays, the manifest says incomplete, and a rerun replaces everything.
    work = fresh("run_sig")
    out = os.path.join(work, "out")
    r = run([HHCSIM, "run", CASE, "--quick", "--out", out], env={"HHC_TEST_FAULT": "signal:plot"})
    check(r.returncode == -signal.SIGTERM, "hhcsim run killed by SIGTERM, got %d: %s" % (r.returncode, r.stderr[-500:]))
    check(temporaries(out) == [], "no temporary file: %s" % temporaries(out))
    m = json.load(open(os.path.join(out, "manifest.json")))
    check(m["complete"] is False and "summary.json" not in os.listdir(out), "incomplete manifest, no summary")
    # No python3 child of ours survives (its group was signalled; PR_SET_PDEATHSIG as a second line).
    ps = subprocess.run(["ps", "-eo", "pid,args"], stdout=subprocess.PIPE).stdout.decode()
    check(not any("plot_run.py" in l and out in l for l in ps.splitlines()), "plotter still running:\n" + ps)


def test_run_folder_cannot_mix():
    work = fresh("run_mix")
    out = os.path.join(work, "out")
    os.makedirs(out)
    open(os.path.join(out, "notes.txt"), "w").write("mine")
    r = run([HHCSIM, "run", CASE, "--quick", "--no-plots", "--out", out])
    check(r.returncode == 2 and b"notes.txt" in r.stderr, "a foreign non-empty folder is refused: %r" % r.stderr)
    check(os.listdir(out) == ["notes.txt"], "nothing written into the refused folder")
    os.remove(os.path.join(out, "notes.txt"))
    # An interrupted first run (after the modes files), then a complete second one.
    r = run([HHCSIM, "run", CASE, "--quick", "--no-plots", "--out", out], env={"HHC_TEST_FAULT": "signal:study"})
    check(r.returncode == -signal.SIGTERM, "interrupted run: SIGTERM, got %d" % r.returncode)
    first = set(os.listdir(out))
    check("modes.json" in first and "summary.json" not in first and not temporaries(out), "partial run: %s" % first)
    open(os.path.join(out, "stale.png"), "w").close()  # a file the manifest does not list
    r = run([HHCSIM, "run", CASE, "--quick", "--no-plots", "--out", out])
    check(r.returncode == 2 and b"stale.png" in r.stderr, "an unlisted file is refused: %r" % r.stderr)
    os.remove(os.path.join(out, "stale.png"))
    r = run([HHCSIM, "run", CASE, "--quick", "--no-plots", "--out", out])
    check(r.returncode == 0, "the rerun replaces the interrupted one: %d %s" % (r.returncode, r.stderr[-400:]))
    m = json.load(open(os.path.join(out, "manifest.json")))
    check(m["complete"] is True and m["tool"] == "hhcsim run", "complete manifest")
    check(set(os.listdir(out)) == set(m["files"]) | {"manifest.json"}, "the folder holds exactly the manifest's files")


def test_bounded_inputs():
    work = fresh("bounded")
    fifo = os.path.join(work, "case.fifo")
    os.mkfifo(fifo)
    big = os.path.join(work, "big.toml")
    with open(big, "w") as f:
        f.write("#" * ((1 << 20) + 1))
    for path, what in [(fifo, "a FIFO"), ("/dev/zero", "a character device"), (work, "a folder"),
                       (big, "at most 1048576 bytes")]:
        r = run([HHCSIM, "modes", path])  # timeout=600 in run(): a FIFO must not block
        check(r.returncode == 2 and what.encode() in r.stderr, "%s: exit 2 naming '%s': %r" % (path, what, r.stderr))
        r = run([VERIFY, "eval", "inertia", "--input", path])
        check(r.returncode == 2 and what.encode() in r.stderr, "eval %s: exit 2 naming '%s': %r" % (path, what, r.stderr))


def test_eval_json_limits():
    work = fresh("eval_json")
    k = [k for k in json.loads(run([VERIFY, "list", "--json"]).stdout)["kernels"] if k["name"] == "inertia"][0]
    good = {n: 0.1 for n in k["inputs"]}
    def case(name, text, pattern):
        p = os.path.join(work, name + ".json")
        open(p, "w").write(text)
        r = run([VERIFY, "eval", "inertia", "--input", p])
        check(r.returncode == 2 and pattern.encode() in r.stderr and r.stdout == b"",
              "%s: exit 2 with '%s', nothing on stdout: %d %r" % (name, pattern, r.returncode, r.stderr))
    case("overflow", json.dumps(good).replace('"v": 0.1', '"v": 1e400'), "number overflow")
    case("extra_top", json.dumps({"inputs": good, "extra": 1}), "unknown key 'extra'")
    case("extra_inner", json.dumps(dict(good, extra=1)), "unknown key 'extra'")
    # Inputs outside the kernel's domain make an output non-finite: refused, never printed as null.
    p = os.path.join(work, "huge.json")
    json.dump(dict(good, v=1e308, w=1e308, phi=1e308), open(p, "w"))
    r = run([VERIFY, "eval", "inertia", "--input", p])
    check(b"null" not in r.stdout, "a non-finite output printed as null")
    check(r.returncode in (0, 2), "huge inputs: exit 0 (finite) or 2 (domain), got %d" % r.returncode)


def test_tolerances_validated_and_wrong_jacobian_fails():
    for bad in ["nan", "-1", "0", "inf", "-inf", "1e999"]:
        r = run([VERIFY, "jacobians", "--kernel", "inertia", "--samples", "5", "--tolerance", bad])
        check(r.returncode == 2 and b"--tolerance" in r.stderr, "--tolerance %s: exit 2, got %d" % (bad, r.returncode))
    base = [VERIFY, "jacobians", "--kernel", "inertia", "--samples", "20"]
    check(run(base).returncode == 0, "the true Jacobian passes")
    wrong = {"HHC_TEST_FAULT": "jacobian:inertia"}
    r = run(base, env=wrong)
    check(r.returncode == 1 and b"FAIL" in r.stderr, "a wrong Jacobian fails at the default tolerance (1e-6)")
    r = run(base + ["--tolerance", "1e-5"], env=wrong)
    check(r.returncode == 1, "a wrong Jacobian (error 1e-4) fails at --tolerance 1e-5")
    r = run(base + ["--tolerance", "1e-3"], env=wrong)
    check(r.returncode == 0, "the given tolerance is the one used: 1e-4 error passes at 1e-3")


def test_structure_range_cli():
    work = fresh("structure")
    text = open(CASE).read()
    text = text.replace("lag = 0.735\nflap = 1.123\ntorsion = 3.17\n", "")
    text = text.replace("mass = 1.0 ", "lag_stiffness = 0.03044758952\nflap_stiffness = 0.01035335874\n"
                        "torsion_stiffness = 1e10\nmass = 1.0 ")
    p = os.path.join(work, "stiff.toml")
    open(p, "w").write(text)
    for sub in [["modes"], ["response", "--mu", "0.1"]]:
        r = run([HHCSIM] + sub + [p, "--json"])
        check(r.returncode == 2 and b"blade.properties.torsion_stiffness" in r.stderr and b"at most 1000 /rev" in r.stderr,
              "%s: torsion 1e10 refused with exit 2: %d %r" % (sub[0], r.returncode, r.stderr[-300:]))
        check(r.stdout == b"", "no result printed")


# Options that conflict are refused (exit 2) naming the option and what it conflicts with, before any
# file is read or written; a flag given a value is refused naming the flag.
def test_option_conflicts():
    import re
    work = fresh("conflicts")
    out = os.path.join(work, "run_out")
    csv = os.path.join(work, "x.csv")
    lines = [
        (["run", CASE, "--out", out, "--quick", "--mu", "0.2"], "--mu", "--quick"),
        (["run", CASE, "--out", out, "--quick", "--aero", "unsteady"], "--aero", "--quick"),
        (["response", CASE, "--mu", "0.1", "--trim", "flap", "--theta0-deg", "8"], "--trim", "--theta0-deg"),
        (["hover", CASE, "--trim", "full", "--theta0-deg", "8"], "--trim", "--theta0-deg"),
        (["modes", CASE, "--stations", "5"], "--stations", "--csv"),
        (["hhc", CASE, "--mu", "0.3", "--step-iterations", "3", "--csv", csv], "--step-iterations", "--step-mu"),
        (["hhc", CASE, "--mu", "0.3", "--lambda", "2"], "--lambda", "--controller"),
        (["hhc", CASE, "--mu", "0.3", "--controller", "deterministic", "--lambda", "2"], "--lambda", "--controller"),
        (["hhc", CASE, "--mu", "0.3", "--controller", "lms", "--mode", "global"], "--mode", "--controller"),
        (["hhc", CASE, "--mu", "0.3", "--central-step", "0.5"], "--central-step", "--transfer"),
        (["hhc-open", CASE, "--mu", "0.3", "--study", "phase", "--exact"], "--exact", "--study"),
        (["hhc-open", CASE, "--mu", "0.3", "--load-step", "0.1"], "--load-step", "--exact"),
        (["hhc-open", CASE, "--mu", "0.3", "--channel", "1"], "--channel", "--study"),
        (["hhc-open", CASE, "--mu", "0.3", "--study", "linearity", "--phase-step", "10"], "--phase-step", "--study"),
        (["hhc-open", CASE, "--mu", "0.3", "--study", "phase", "--central-step", "0.5"], "--central-step", "--study"),
    ]
    for argv, opt, other in lines:
        r = run([HHCSIM] + argv)
        err = r.stderr.decode()
        check(r.returncode == 2, "%s: exit 2, got %d: %s" % (" ".join(argv[2:]), r.returncode, err[-300:]))
        check(re.search(re.escape(opt) + r":.*" + re.escape(other), err), "%s: names %s and %s: %s" % (argv[0], opt, other, err))
        check(r.stdout == b"" and not os.path.exists(out) and not os.path.exists(csv), "nothing written: %s" % os.listdir(work))
    # The accepted combinations still run their parser path (rejected later only by their own checks).
    for argv in [["hhc", CASE, "--mu", "0.3", "--controller", "fixed-gain", "--mode", "local", "--iterations", "0",
                  "--harmonics", "1", "--bogus"]]:
        r = run([HHCSIM] + argv)
        check(r.returncode == 2 and b"--bogus" in r.stderr, "a parse error is reported before conflicts")
    # Flags take no value (CLI11 would read --json=0 as false and --check=2 as true).
    for tool, argv, flag in [(HHCSIM, ["modes", CASE, "--json=0"], "--json"), (DERIVE, ["--check=2"], "--check"),
                             (VERIFY, ["list", "--json=false"], "--json"), (HHCSIM, ["run", CASE, "--out", out, "--quick=no"], "--quick")]:
        r = run([tool] + argv)
        check(r.returncode == 2 and (flag + ": a flag takes no value").encode() in r.stderr,
              "%s: exit 2 naming %s: %d %r" % (" ".join(argv), flag, r.returncode, r.stderr))
    check(run([HHCSIM, "modes", CASE, "--json=true"]).returncode == 0, "--flag=true is accepted")



# A word that looks like an option but is none of the subcommand's is named, before CLI11 can take it
# for a positional and complain about another word ("--input is required", "not expected: CASE").
# Values that look like options are still values: a negative number, and the value of an option.
def test_unknown_options():
    work = fresh("unknown")
    out = os.path.join(work, "o")
    lines = [
        ([VERIFY, "eval", "---json", "kinematics"], "unknown option '---json' for 'eval'"),
        ([VERIFY, "eval", "--bogus", "kinematics"], "unknown option '--bogus' for 'eval'"),
        ([HHCSIM, "modes", "---json", CASE], "unknown option '---json' for 'modes'"),
        ([HHCSIM, "response", "--mu", "0.1", "--Json", CASE], "unknown option '--Json' for 'response'"),
        ([HHCSIM, "run", CASE, "--out", out, "-q"], "unknown option '-q' for 'run'"),
        ([DERIVE, "---out", out], "unknown option '---out'"),
        ([HHCSIM, "--version"], "unknown option '--version'"),
    ]
    for argv, expected in lines:
        r = run(argv, cwd=work)
        err = r.stderr.decode()
        check(r.returncode == 2 and expected in err, "%s: exit 2 with %r, got %d %r" % (" ".join(argv[1:]), expected, r.returncode, err))
        check(r.stdout == b"" and not os.path.exists(out), "%s: nothing written" % " ".join(argv[1:]))
    # Not options: a negative number as a value, an option's value that starts with '-', after "--".
    r = run([HHCSIM, "response", CASE, "--mu", "0.1", "--theta0-deg", "-1", "--theta1s-deg", "-2", "--max-iterations", "1"])
    check(b"unknown option" not in r.stderr and r.returncode in (0, 3), "negative values: %d %r" % (r.returncode, r.stderr[-300:]))
    r = run([HHCSIM, "modes", CASE, "--csv", "-modes.csv"], cwd=work)
    check(r.returncode == 0 and os.path.exists(os.path.join(work, "-modes.csv")), "a value starting with '-': %d %r" % (r.returncode, r.stderr))


# Range messages give the bounds and the value in %g form: never the 310 digits of DBL_MAX.
def test_range_messages():
    import re
    lines = [
        ([HHCSIM, "response", CASE, "--mu", "0.1", "--tolerance", "-1"], "--tolerance: expected a number > 0, got -1"),
        ([HHCSIM, "hhc", CASE, "--mu", "0.1", "--controller", "cautious", "--lambda", "0"], "--lambda: expected a number > 0, got 0"),
        ([HHCSIM, "hhc", CASE, "--mu", "0.1", "--max-amplitude-deg", "-1e-300"], "--max-amplitude-deg: expected a number >= 0, got -1e-300"),
        ([HHCSIM, "response", CASE, "--mu", "1e300"], "--mu: expected a number in [0, 1], got 1e300"),
        ([HHCSIM, "modes", CASE, "--csv", "x.csv", "--stations", "1"], "--stations: expected an integer in [2, 10001], got 1"),
        ([HHCSIM, "run", CASE, "--out", "o", "--hhc-mu", "2"], "--hhc-mu: expected a number in [0, 0.99], got 2"),
        ([VERIFY, "jacobians", "--samples", "0"], "--samples: expected a number > 0, got 0"),
        ([VERIFY, "jacobians", "--tolerance", "-1"], "--tolerance: a finite number > 0, got -1"),
    ]
    for argv, expected in lines:
        r = run(argv, cwd=WORK)
        err = r.stderr.decode()
        check(r.returncode == 2 and expected in err, "%s: exit 2 with %r, got %d %r" % (" ".join(argv[1:]), expected, r.returncode, err))
        check(not re.search(r"[0-9]{20}", err), "a number of 20 or more digits in: " + err)


# A large discretization is warned on stderr with the estimated cost before anything runs; the
# report's cases are not (stdout, and so the golden files, unchanged).
def test_cost_warning():
    work = fresh("cost")
    text = open(CASE).read()
    def case(elements, modes):
        p = os.path.join(work, "e%dm%d.toml" % (elements, modes))
        open(p, "w").write(text.replace("elements = 5 ", "elements = %d " % elements).replace("modes = 6 ", "modes = %d " % modes))
        return p
    big = case(20, 48)
    # Each line fails fast after the warning (a check of the command itself), so nothing long runs.
    for argv, what in [(["response", big, "--mu", "0.3", "--lambda", "0.03"], "for the periodic response"),
                       (["hhc", big, "--mu", "0.3", "--noise-scale", "bogus"], "per periodic response"),
                       (["run", big, "--out", CASE, "--quick", "--no-plots"], "per periodic response")]:
        r = run([HHCSIM] + argv)
        err = r.stderr.decode()
        check(r.returncode == 2, "%s: exit 2 from its own check, got %d: %s" % (argv[0], r.returncode, err[-300:]))
        check(("hhcsim %s: warning: large discretization (20 elements, 48 modes)" % argv[0]) in err and what in err
              and "docs/cases.md" in err, "%s: the cost warning: %s" % (argv[0], err))
    r = run([HHCSIM, "modes", case(150, 6), "--elements", "150", "--collective-deg", "nan"])
    check(r.returncode == 2 and b"warning" not in r.stderr, "a refused option: no warning, nothing run")
    for argv in [["modes", CASE], ["response", CASE, "--mu", "0.3", "--theta0-deg", "8", "--aero", "quasisteady"],
                 ["modes", case(40, 6)]]:
        r = run([HHCSIM] + argv)
        check(r.returncode == 0 and b"warning: large" not in r.stderr, "%s: no cost warning: %r" % (argv, r.stderr[-300:]))


if __name__ == "__main__":
    os.makedirs(WORK, exist_ok=True)
    globals()["test_" + TEST]()
    print("PASS", TEST)
