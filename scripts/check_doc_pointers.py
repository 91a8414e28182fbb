#!/usr/bin/python3
"""Check the code pointers of a document's tables (docs/theory.md): no guessed names.

    python3 scripts/check_doc_pointers.py docs/theory.md [more.md ...]

In every table row (a line starting with '|'), each backticked token containing a '/' is a path
relative to the repository root and must exist. Each backticked token after it on the same row
is a name that must occur in that file as a whole word: `name`, or `Class::member` (occurs as
written, or both parts occur). Links [text](file.md) must point to existing files, relative to
the document. Exit 0 when every pointer resolves, 1 otherwise (each bad pointer is named), 2 for
a missing document.
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def word(name, text):
    return re.search(r"(?<![\w])" + re.escape(name) + r"(?![\w])", text) is not None


def found(name, text):
    if word(name, text):
        return True
    if "::" in name:
        return all(word(part, text) for part in name.split("::") if part)
    return False


def check(doc):
    errors, checked = [], 0
    with open(doc, encoding="utf-8") as f:
        lines = f.read().split("\n")
    cache = {}
    for n, line in enumerate(lines, 1):
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", line):
            if "://" not in target and not os.path.exists(os.path.join(os.path.dirname(doc), target)):
                errors.append(f"{doc}:{n}: link to {target}: no such file")
        if not line.startswith("|"):
            continue
        current = None
        for tok in re.findall(r"`([^`]+)`", line):
            if "/" in tok and re.search(r"\.(cpp|hpp|md|toml|py|json|cmake)$", tok):
                path = os.path.join(ROOT, tok)
                if not os.path.isfile(path):
                    errors.append(f"{doc}:{n}: {tok}: no such file")
                    current = None
                    continue
                if path not in cache:
                    with open(path, encoding="utf-8") as f:
                        cache[path] = f.read()
                current = (tok, cache[path])
                checked += 1
            elif current is not None:
                checked += 1
                if not found(tok, current[1]):
                    errors.append(f"{doc}:{n}: `{tok}` does not occur in {current[0]}")
    return errors, checked


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    bad, total = [], 0
    for doc in sys.argv[1:]:
        if not os.path.isfile(doc):
            print(f"check_doc_pointers: error: {doc}: no such file", file=sys.stderr)
            return 2
        e, c = check(doc)
        bad += e
        total += c
    for e in bad:
        print(f"check_doc_pointers: {e}", file=sys.stderr)
    print(f"check_doc_pointers: {total} pointers checked, {len(bad)} unresolved", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
