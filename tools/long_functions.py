#!/usr/bin/env python3
"""Lists functions longer than a limit (default 100 lines, signature to closing brace,
comments included) outside test code in the three crates; exit 1 if any.

    python3 tools/long_functions.py [LIMIT]

Test code is a `#[cfg(test)]` module and everything in `tests/`, `benches/`, `examples/`.
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DIRS = ["src", "continuation/src", "uq/src"]
FN = re.compile(r"^\s*(pub(\([^)]*\))?\s+)?(const\s+)?(async\s+)?(unsafe\s+)?(extern\s+\"C\"\s+)?fn\s+(\w+)")


def strip_strings(line):
    # Enough for brace counting: drop string and char literals and line comments.
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return line.split("//")[0]


def functions(path):
    lines = open(path).read().split("\n")
    out = []
    test_depth = None
    depth = 0
    stack = []  # (name, start line, depth at open)
    pending = None
    cfg_test = False
    for i, raw in enumerate(lines):
        line = strip_strings(raw)
        if re.match(r"\s*#\[cfg\(test\)\]", raw):
            cfg_test = True
            continue
        if cfg_test and re.match(r"\s*(pub(\([^)]*\))?\s+)?mod\s+\w+\s*\{", line):
            test_depth = depth
            cfg_test = False
        elif cfg_test and line.strip() and not line.strip().startswith("#"):
            cfg_test = False
        m = FN.match(line)
        if m and test_depth is None:
            pending = (m.group(7), i)
        for ch in line:
            if ch == "{":
                if pending is not None:
                    stack.append((pending[0], pending[1], depth))
                    pending = None
                depth += 1
            elif ch == "}":
                depth -= 1
                if stack and stack[-1][2] == depth:
                    name, start, _ = stack.pop()
                    out.append((name, start + 1, i - start + 1))
                if test_depth is not None and depth == test_depth:
                    test_depth = None
            elif ch == ";" and pending is not None and depth >= 0:
                # A declaration without a body (trait method).
                pending = None
    return out


def main():
    limit = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    long = []
    for d in DIRS:
        for dirpath, _, files in os.walk(os.path.join(ROOT, d)):
            for f in files:
                if f.endswith(".rs"):
                    p = os.path.join(dirpath, f)
                    for name, start, n in functions(p):
                        if n > limit:
                            long.append((n, os.path.relpath(p, ROOT), start, name))
    for n, p, start, name in sorted(long, reverse=True):
        print(f"{n:4} lines  {p}:{start}  {name}")
    if long:
        print(f"{len(long)} functions over {limit} lines", file=sys.stderr)
        sys.exit(1)
    print(f"no function outside tests over {limit} lines")


if __name__ == "__main__":
    main()
