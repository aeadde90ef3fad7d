#!/usr/bin/env python3
"""Checks that the relative links of README.md and docs/*.md resolve: the file exists,
and a `#anchor` names a heading of it (GitHub's slugs). Exit 1 with each broken link.

    python3 tools/check_links.py
"""
import glob
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def slug(heading):
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def anchors(path):
    text = open(path).read()
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    return {slug(h) for h in re.findall(r"^#+\s+(.*)$", text, re.M)}


def main():
    files = [os.path.join(ROOT, "README.md")] + sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))
    broken = []
    for f in files:
        text = re.sub(r"```.*?```", "", open(f).read(), flags=re.S)
        for target in LINK.findall(text):
            if re.match(r"^[a-z]+://", target) or target.startswith("mailto:"):
                continue
            path, _, anchor = target.partition("#")
            full = os.path.normpath(os.path.join(os.path.dirname(f), path)) if path else f
            if not os.path.exists(full):
                broken.append(f"{os.path.relpath(f, ROOT)}: {target}: no such file")
            elif anchor and full.endswith(".md") and anchor not in anchors(full):
                broken.append(f"{os.path.relpath(f, ROOT)}: {target}: no such heading")
    for b in broken:
        print(b)
    if broken:
        sys.exit(1)
    print(f"every link of {len(files)} files resolves")


if __name__ == "__main__":
    main()
