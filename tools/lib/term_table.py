#!/usr/bin/env python3
"""Prints the first markdown table of FILE whose header starts with HEADER as aligned
plain text for a terminal: escaped pipes (\\|) shown as |, `code` and **bold** marks
dropped, columns padded; --drop NAME leaves out a column (e.g. the long command).

    tools/lib/term_table.py FILE HEADER [--drop NAME ...]

Exit status: 0 printed, 2 usage error or no such table (one line on stderr).
"""
import argparse
import re
import sys


def cells(line):
    # Split on | not preceded by a backslash; the outer pipes give empty ends.
    parts = re.split(r"(?<!\\)\|", line.strip())[1:-1]
    return [re.sub(r"\*\*|`", "", p.strip().replace("\\|", "|")) for p in parts]


def render(rows):
    """rows[0] is the header: the table as aligned text, a rule under the header."""
    width = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    out = []
    for n, r in enumerate(rows):
        out.append("  ".join(v.ljust(w) for v, w in zip(r, width)).rstrip())
        if n == 0:
            out.append("  ".join("-" * w for w in width))
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("file")
    ap.add_argument("header", help="the header row's start, e.g. '| case | paper (figure)'")
    ap.add_argument("--drop", action="append", default=[], help="a column name to leave out")
    a = ap.parse_args()
    try:
        with open(a.file, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as e:
        print(f"term_table.py: {a.file}: {e.strerror}", file=sys.stderr)
        return 2
    start = next((i for i, l in enumerate(lines) if l.startswith(a.header)), None)
    if start is None:
        print(f"term_table.py: {a.file}: no table whose header starts with '{a.header}'", file=sys.stderr)
        return 2
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        if re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", line.strip()):
            continue  # the |---| rule
        rows.append(cells(line))
    keep = [i for i, name in enumerate(rows[0]) if name not in a.drop]
    rows = [[r[i] if i < len(r) else "" for i in keep] for r in rows]
    print(render(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
