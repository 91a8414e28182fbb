#!/usr/bin/python3
"""Write the option tables of docs/cli.md from the tools' own --help (CLI11).

    python3 scripts/gen_cli_doc.py build/bin                  # update docs/cli.md in place
    python3 scripts/gen_cli_doc.py build/bin --out /tmp/x.md  # write elsewhere (the ctest does this)
    python3 scripts/gen_cli_doc.py build/bin --lint README.md # also check the options other files cite

For each tool (hhcsim, hhc-derive, hhc-verify) and, recursively, each of its subcommands, the
script runs `TOOL [SUB...] --help` and replaces the text between

    <!-- cli:begin TOOL [SUB...] -->
    <!-- cli:end TOOL [SUB...] -->

with the usage line and a table of positionals and options. Everything outside the markers is
hand-written prose and is kept byte for byte.

* A subcommand that has no block yet gets a new `### TOOL SUB` section (with a placeholder for its
  prose) at the end of the TOOL's part of the document: adding an option or a subcommand to the
  C++ code needs only a rerun of this script.
* A block whose command no longer exists is replaced by a visible notice to delete the section.
* Every option that the prose outside the blocks (and every --lint file) cites after a tool's
  name, or alone in backticks, must exist in some tool; otherwise the script names it and exits 1 (the file is still written).

Exit codes: 0 written; 1 the prose cites an option no tool has; 2 bad input (missing binary or
document, a --help that fails or that this parser does not understand, unbalanced markers).
"""
import argparse
import os
import re
import subprocess
import sys

TOOLS = ["hhcsim", "hhc-derive", "hhc-verify"]
WIDTH = 30  # CLI11's default column width: descriptions start at this column
BEGIN = re.compile(r"^<!-- cli:begin (.+?) -->\s*$")
END = re.compile(r"^<!-- cli:end (.+?) -->\s*$")


class BadInput(Exception):
    pass


# --------------------------------------------------------------------------------------------
# Parsing CLI11 --help.


def run_help(bindir, path):
    exe = os.path.join(bindir, path[0])
    if not os.access(exe, os.X_OK):
        raise BadInput(f"{exe}: no such executable (build it first: cmake --build build --target {path[0]})")
    cmd = [exe] + path[1:] + ["--help"]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise BadInput(f"`{' '.join(path)} --help` exited with {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def split_entry(line, next_line):
    """One CLI11 help entry: (name-and-type text, description or None)."""
    body = line[2:]
    continuation = next_line is not None and next_line.startswith(" " * WIDTH) and next_line.strip()
    if len(line) > WIDTH and line[WIDTH] != " ":
        head = line[:WIDTH]
        # Short name, description on this line: the name column ends in padding (>= 1 space;
        # 2 unless the name is exactly WIDTH-1 characters, which only counts without a continuation).
        if head.endswith("  ") or (head.endswith(" ") and not continuation):
            return head.strip(), line[WIDTH:].rstrip()
    return body.strip(), None


def parse_spec(text):
    """'--mu FLOAT:FLOAT in [0 - 1] REQUIRED' -> dict(names, type, constraint, required, default)."""
    toks = text.split(" ", 1)
    names = toks[0]
    rest = toks[1] if len(toks) > 1 else ""
    e = {"names": names, "type": "", "constraint": "", "required": False, "default": ""}
    m = re.search(r"\s*\bREQUIRED\b", rest)
    if m:
        e["required"] = True
        rest = rest[:m.start()] + rest[m.end():]
    m = re.search(r"\s*\[([^\]]*)\]\s*$", rest)
    if m and not re.search(r"in \[[^\]]*\]\s*$", rest):
        e["default"] = m.group(1)
        rest = rest[:m.start()]
    rest = rest.strip()
    if rest:
        # TYPE[:CHECK[:CHECK...]]: CLI11 appends the description of every validator after a ':'.
        typ, *checks = rest.split(":")
        e["type"] = typ
        e["constraint"] = ", ".join(c for c in (describe_check(c.strip()) for c in checks) if c)
    return e


def describe_check(check):
    """One CLI11 validator description in words: '{a,b}', 'FLOAT in [0 - 1]', 'POSITIVE', ..."""
    if check.startswith("{") and check.endswith("}"):
        return " \\| ".join(f"`{c}`" for c in check[1:-1].split(","))
    m = re.fullmatch(r"(?:\w+ )?in \[(\S+) - (\S+)\]", check)
    if m:
        return f"in [{m.group(1)}, {m.group(2)}]"
    words = {"POSITIVE": "> 0", "NONNEGATIVE": ">= 0", "FINITE": "finite"}
    return words.get(check, check)


def parse_help(text, path):
    lines = text.rstrip("\n").split("\n")
    desc, usage, i = [], None, 0
    while i < len(lines) and not lines[i].startswith("Usage:"):
        if lines[i].strip():
            desc.append(lines[i].strip())
        i += 1
    if i == len(lines):
        raise BadInput(f"`{' '.join(path)} --help`: no 'Usage:' line (not CLI11 help?)")
    usage_toks = lines[i].split()[1:]
    if not usage_toks:
        raise BadInput(f"`{' '.join(path)} --help`: empty usage line")
    usage_toks[0] = os.path.basename(usage_toks[0])  # the build directory is not part of the doc
    usage = " ".join(usage_toks)
    sections, cur, entry = {}, None, None
    for k in range(i + 1, len(lines)):
        line = lines[k]
        nxt = lines[k + 1] if k + 1 < len(lines) else None
        if not line.strip():
            entry = None
            continue
        if re.fullmatch(r"[A-Z][A-Za-z ]*:", line):
            cur = line[:-1]
            sections[cur] = []
            entry = None
            continue
        if line.startswith(" " * WIDTH) and entry is not None:
            entry["desc"] = (entry["desc"] + " " if entry["desc"] else "") + line.strip()
            continue
        if line.startswith("  ") and line[2] != " " and cur is not None:
            spec, d = split_entry(line, nxt)
            entry = {"spec": spec, "desc": d or ""}
            sections[cur].append(entry)
            continue
        raise BadInput(f"`{' '.join(path)} --help`: cannot parse line {k + 1}: {line!r}")
    return {"path": path, "description": " ".join(desc), "usage": usage, "sections": sections}


def collect(bindir):
    """Every command (tool and subcommand paths), depth first, in --help order."""
    out = []

    def visit(path):
        h = parse_help(run_help(bindir, path), path)
        out.append(h)
        for e in h["sections"].get("Subcommands", []):
            visit(path + [e["spec"].split()[0]])

    for t in TOOLS:
        visit([t])
    return out


# --------------------------------------------------------------------------------------------
# Rendering.


def md(s):
    return s.replace("|", "\\|")


def anchor(title):
    return re.sub(r"[^a-z0-9 _-]", "", title.lower()).replace(" ", "-")


def render(h):
    key = " ".join(h["path"])
    lines = [f"<!-- cli:begin {key} -->",
             f"<!-- generated by scripts/gen_cli_doc.py from `{key} --help`: do not edit by hand -->", ""]
    if h["description"]:
        lines += [f"*{md(h['description'])}*", ""]
    lines += ["```", h["usage"], "```", ""]
    subs = h["sections"].get("Subcommands", [])
    if subs:
        lines += ["| subcommand | what it does |", "|---|---|"]
        for e in subs:
            name = e["spec"].split()[0]
            lines.append(f"| [`{name}`](#{anchor(key + ' ' + name)}) | {md(e['desc'])} |")
        lines.append("")
    rows = []
    for sec in ("Positionals", "Options"):
        for e in h["sections"].get(sec, []):
            p = parse_spec(e["spec"])
            if p["names"] in ("-h,--help", "--help"):
                continue
            names = ", ".join(f"`{n}`" for n in p["names"].split(","))
            if p["required"]:
                names += " (required)"
            if p["type"]:
                arg = f"`{p['type']}`" + (f" {p['constraint']}" if p["constraint"] else "")
            else:
                arg = "flag"
            d = md(e["desc"])
            if p["default"]:
                d += f" (default `{p['default']}`)"
            rows.append(f"| {names} | {arg} | {d} |")
    if rows:
        lines += ["| argument | value | meaning |", "|---|---|---|"] + rows + [""]
    elif not subs:
        lines += ["No options besides `--help`.", ""]
    lines.append(f"<!-- cli:end {key} -->")
    return lines


# --------------------------------------------------------------------------------------------
# Merging into the document.


def split_doc(text, doc):
    """[('text', lines) | ('block', key, lines)] with the markers checked."""
    parts, cur, key, start = [], [], None, 0
    for n, line in enumerate(text.split("\n"), 1):
        b, e = BEGIN.match(line), END.match(line)
        if b:
            if key is not None:
                raise BadInput(f"{doc}:{n}: cli:begin {b.group(1)} inside the block of {key} (line {start})")
            parts.append(("text", cur))
            cur, key, start = [line], b.group(1), n
        elif e:
            if key is None or e.group(1) != key:
                raise BadInput(f"{doc}:{n}: cli:end {e.group(1)} without its cli:begin")
            cur.append(line)
            parts.append(("block", key, cur))
            cur, key = [], None
        else:
            cur.append(line)
    if key is not None:
        raise BadInput(f"{doc}:{start}: cli:begin {key} is never closed")
    parts.append(("text", cur))
    return parts


def merge(parts, helps):
    by_key = {" ".join(h["path"]): h for h in helps}
    seen = set()
    out = []
    for p in parts:
        if p[0] == "text":
            out.append(p)
            continue
        key = p[1]
        if key in seen:
            raise BadInput(f"two blocks for `{key}`")
        seen.add(key)
        if key in by_key:
            out.append(("block", key, render(by_key[key])))
        else:
            print(f"gen_cli_doc: `{key}` no longer exists: delete its section of the document", file=sys.stderr)
            out.append(("block", key, [f"<!-- cli:begin {key} -->", "",
                                       f"> **`{key}` no longer exists** (scripts/gen_cli_doc.py): delete this section.",
                                       "", f"<!-- cli:end {key} -->"]))
    # Commands without a block: a new section after the last block of the same tool (before the
    # next top-level "## " heading), or at the end of the document.
    for h in helps:
        key = " ".join(h["path"])
        if key in seen:
            continue
        print(f"gen_cli_doc: new command `{key}`: added a section; describe it, its outputs and an example",
              file=sys.stderr)
        new = ["", f"### {key}", "", "*(New command: describe what it does, its JSON/CSV outputs and an example.)*",
               ""] + render(h) + [""]
        tool = h["path"][0]
        last = max((i for i, p in enumerate(out) if p[0] == "block" and p[1].split()[0] == tool), default=None)
        if last is None:
            out.append(("text", new))
        else:
            # Insert into the text that follows the tool's last block, before its next "## " heading.
            if last + 1 < len(out) and out[last + 1][0] == "text":
                t = out[last + 1][1]
                cut = next((j for j, line in enumerate(t) if line.startswith("## ")), len(t))
                out[last + 1] = ("text", t[:cut] + new[1:] + t[cut:])
            else:
                out.insert(last + 1, ("text", new))
        seen.add(key)
    lines = []
    for p in out:
        lines += p[1] if p[0] == "text" else p[2]
    return "\n".join(lines)


def cited_options(text, skip_blocks):
    """--options cited as a command of one of TOOLS (after the tool's name on the line) or alone in
    backticks (`--aero`, `--aero unsteady`); options of other programs (cmake --build) are not."""
    tool = re.compile(r"(?<![\w-])(?:" + "|".join(re.escape(t) for t in TOOLS) + r")(?![\w-])")
    opt = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")
    found = set()
    in_block = False
    for line in text.split("\n"):
        if BEGIN.match(line):
            in_block = skip_blocks
            continue
        if END.match(line):
            in_block = False
            continue
        if in_block:
            continue
        m = tool.search(line)
        if m:
            found.update(opt.findall(line[m.end():]))
        for span in re.findall(r"`([^`]*)`", line):
            if span.startswith("--"):
                found.update(opt.findall(span))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bindir", help="directory holding hhcsim, hhc-derive, hhc-verify (e.g. build/bin)")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--doc", default=os.path.join(root, "docs", "cli.md"), help="document to read")
    ap.add_argument("--out", help="where to write (default: --doc, in place)")
    ap.add_argument("--lint", nargs="*", default=[], help="other files whose --options must exist")
    a = ap.parse_args()
    try:
        if not os.path.isdir(a.bindir):
            raise BadInput(f"{a.bindir}: not a directory (expected the build's bin/, e.g. build/bin)")
        try:
            with open(a.doc, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise BadInput(f"{a.doc}: {e.strerror}")
        helps = collect(a.bindir)
        result = merge(split_doc(text, a.doc), helps)
    except BadInput as e:
        print(f"gen_cli_doc: error: {e}", file=sys.stderr)
        return 2
    out = a.out or a.doc
    tmp = out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(result)
    os.replace(tmp, out)
    known = {"--help"}
    for h in helps:
        for sec in ("Options",):
            for e in h["sections"].get(sec, []):
                known.update(n for n in parse_spec(e["spec"])["names"].split(",") if n.startswith("--"))
    bad, sources = [], [(a.doc, result, True)]
    for p in a.lint:
        try:
            with open(p, encoding="utf-8") as f:
                sources.append((p, f.read(), False))
        except OSError as e:
            print(f"gen_cli_doc: error: {p}: {e.strerror}", file=sys.stderr)
            return 2
    for path, text_, skip in sources:
        for opt in sorted(cited_options(text_, skip) - known):
            bad.append(f"{path}: cites {opt}, which no tool accepts")
    for b in bad:
        print(f"gen_cli_doc: {b}", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
