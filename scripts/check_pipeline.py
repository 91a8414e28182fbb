#!/usr/bin/env python3
"""One analysis pipeline (docs/architecture.md): fail if modes or blade models are assembled outside
the files allowed to.

Searches runtime/, tests/, bench/ and verify/ (*.cpp, *.hpp; comments stripped) for
  - a call of structure::compute_modes  (`compute_modes(`), and
  - a construction of response::BladeModel  (`BladeModel(`, `BladeModel>(` as in make_unique /
    make_shared, `BladeModel name(` or `BladeModel name{`),
outside the allow-list below. Everything else builds them through hhc::analysis::RotorAnalysis
(or, below the analysis layer, asks a response::ModelSource).

Usage: check_pipeline.py SOURCE_DIR      (exit 1 with the offending lines)
       check_pipeline.py --self-test     (a planted violation must be found, the allowed files not)
"""
import os
import re
import sys
import tempfile

# Keep this short; each entry says why it may build modes or models by hand.
ALLOWED = {
    # The analysis module: the one place the chain is built.
    "runtime/src/analysis/rotor_analysis.cpp",
    # The structure module defines compute_modes (and uses it for the frequency tuning).
    "runtime/include/hhc/structure/modes.hpp",
    "runtime/src/structure/modes.cpp",
    # The response module declares and defines BladeModel.
    "runtime/include/hhc/response/model.hpp",
    "runtime/src/response/model.cpp",
    # Unit tests of the finite-element beam: hand-built blades without a case (no tuning, meshes of
    # 5-40 elements, collectives up to 90 deg), below the analysis layer by design.
    "tests/test_structure_beam.cpp",
    "tests/test_structure_range.cpp",  # the eigenproblem accuracy sweep of compute_modes itself (hand-built blades)
    # The analysis's own unit test: its cached modes against a direct compute_modes call.
    "tests/test_analysis.cpp",
}

ROOTS = ("runtime", "tests", "bench", "verify")
PATTERNS = [
    ("structure::compute_modes call", re.compile(r"\bcompute_modes\s*\(")),
    ("BladeModel construction", re.compile(r"\bBladeModel\s*>?\s*\(")),
    ("BladeModel construction", re.compile(r"\bBladeModel\s+[A-Za-z_]\w*\s*[({]")),
]


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def violations(src):
    found = []
    for root in ROOTS:
        top = os.path.join(src, root)
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d != "build")
            for name in sorted(filenames):
                if not name.endswith((".cpp", ".hpp")):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, src).replace(os.sep, "/")
                if rel in ALLOWED:
                    continue
                with open(path, encoding="utf-8", errors="replace") as f:
                    lines = strip_comments(f.read()).split("\n")
                for i, line in enumerate(lines, 1):
                    for what, rx in PATTERNS:
                        if rx.search(line):
                            found.append(f"{rel}:{i}: {what}: {line.strip()}")
                            break
    return found


def self_test():
    with tempfile.TemporaryDirectory() as d:
        def put(rel, text):
            p = os.path.join(d, rel)
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with open(p, "w") as f:
                f.write(text)
        put("runtime/src/analysis/rotor_analysis.cpp", "auto m = structure::compute_modes(b, 5, 6, 0.0);\n")
        put("tests/test_ok.cpp", "// compute_modes(b, 5, 6, 0.0) in a comment\nconst BladeModel& m = *mm.model;\n")
        put("runtime/app/bad.cpp", "const auto ms = structure::compute_modes(b, 5, 6, 0.0);\n")
        put("bench/bad.cpp", "response::BladeModel model(c, b, ms, mo);\n")
        put("tests/bad.hpp", "auto p = std::make_unique<BladeModel>(c, b, ms, mo);\n")
        got = violations(d)
        want = {"runtime/app/bad.cpp:1", "bench/bad.cpp:1", "tests/bad.hpp:1"}
        have = {":".join(v.split(":")[:2]) for v in got}
        if have != want:
            print("self-test FAILED: expected", sorted(want), "got", got)
            return 1
    print("self-test: the planted violations are found, the allowed file and the comment are not")
    return 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 2:
        print(__doc__)
        return 2
    found = violations(argv[1])
    if found:
        print("modes or models assembled outside hhc::analysis::RotorAnalysis (docs/architecture.md):")
        print("\n".join(found))
        return 1
    print("pipeline guard: no compute_modes call or BladeModel construction outside the allow-list")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
