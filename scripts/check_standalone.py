#!/usr/bin/env python3
"""The product stands alone: nothing in the repository points outside it.

Fails (exit 1, listing file:line) when a tracked source, script, test, case or doc names a path outside
the repository (a parent folder such as ../shared) or a design document that is not in it, and when a
relative Markdown link in docs/ or a README does not resolve to a file of the repository.

    python3 scripts/check_standalone.py [ROOT]
"""
import os
import re
import subprocess
import sys

ROOT = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SKIP_DIRS = {".git", "build", "build-asan", "out", "generated"}
TEXT = (".cpp", ".hpp", ".h", ".py", ".sh", ".cmake", ".txt", ".md", ".toml", ".json", ".in", ".mustache", ".supp")


def files():
    try:
        out = subprocess.run(["git", "-C", ROOT, "ls-files"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                             check=True).stdout.decode().split("\n")
        return [f for f in out if f and f.split("/")[0] not in SKIP_DIRS]
    except (OSError, subprocess.CalledProcessError):  # not a git checkout: walk the tree
        res = []
        for dp, dns, fns in os.walk(ROOT):
            dns[:] = [d for d in dns if d not in SKIP_DIRS and not d.startswith("build")]
            res += [os.path.relpath(os.path.join(dp, f), ROOT) for f in fns]
        return res


def main():
    me = os.path.relpath(os.path.abspath(__file__), ROOT)
    outside = re.compile(r"\.\./shared|shared/reference|\b(DESIGN|STYLE)\.md\b")
    link = re.compile(r"\]\(([^)#\s]+)(#[^)]*)?\)")
    bad = []
    for rel in files():
        if rel == me or not rel.endswith(TEXT) or rel.startswith(".ci/"):
            continue
        path = os.path.join(ROOT, rel)
        if not os.path.isfile(path):
            continue
        with open(path, encoding="utf-8", errors="replace") as fh:
            for n, line in enumerate(fh, 1):
                if outside.search(line):
                    bad.append(f"{rel}:{n}: points outside the repository: {line.strip()[:120]}")
                if rel.endswith(".md"):
                    for m in link.finditer(line):
                        target = m.group(1)
                        if re.match(r"^[a-z]+:", target):
                            continue  # a URL
                        resolved = os.path.normpath(os.path.join(os.path.dirname(path), target))
                        if not resolved.startswith(ROOT + os.sep) and resolved != ROOT:
                            bad.append(f"{rel}:{n}: link leaves the repository: {target}")
                        elif not os.path.exists(resolved):
                            bad.append(f"{rel}:{n}: broken link: {target}")
    for b in bad:
        print(b)
    print(f"check_standalone: {len(bad)} problem(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
