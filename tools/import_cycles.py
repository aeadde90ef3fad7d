#!/usr/bin/env python3
"""Reports cycles in the module import graphs that docs/architecture.md keeps one-way.

    python3 tools/import_cycles.py          # exit 1 and the cycles, if any

Graphs checked (test modules, `#[cfg(test)]` onwards, excluded):
- the top-level modules of each crate (`continuation`, `uq`, `bifur`): an edge A -> B
  where a file of module A names `crate::B` (or re-exports of B used as `crate::name`);
- the files of `src/critical/` and `src/studies/`: an edge where one names the other
  through `super::` or `crate::critical::` / `crate::studies::`.
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def code(path):
    text = open(path).read()
    cut = re.search(r"^#\[cfg\(test\)\]\s*\n\s*(pub(\(crate\))? )?mod \w+", text, re.M)
    text = text[: cut.start()] if cut else text
    # Drop comments (doc links name modules without importing them).
    return "\n".join(line.split("//")[0] for line in text.split("\n"))


def top_modules(src):
    mods = {}
    for name in os.listdir(src):
        full = os.path.join(src, name)
        if name.endswith(".rs") and name not in ("lib.rs", "main.rs"):
            mods[name[:-3]] = [full]
        elif os.path.isdir(full):
            mods[name] = [
                os.path.join(d, f)
                for d, _, fs in os.walk(full)
                for f in fs
                if f.endswith(".rs")
            ]
    return mods


def reexports(src):
    """Names that lib.rs re-exports from a module: `pub use m::{A, B}` maps A, B to m."""
    names = {}
    lib = os.path.join(src, "lib.rs")
    if not os.path.exists(lib):
        return names
    for m, items in re.findall(r"pub use (\w+)::\{?([\w, \n]+)\}?;", open(lib).read()):
        for item in re.split(r"[,\s]+", items):
            if item:
                names[item] = m
    return names


def crate_graph(src):
    mods = top_modules(src)
    alias = reexports(src)
    graph = {m: set() for m in mods}
    for m, files in mods.items():
        for f in files:
            c = code(f)
            for name in re.findall(r"crate::(\w+)", c):
                target = name if name in mods else alias.get(name)
                if target and target != m:
                    graph[m].add(target)
            # `use crate::{a, b::c}` groups.
            for group in re.findall(r"use crate::\{([^}]*)\}", c):
                for name in re.findall(r"(?:^|[,{\s])(\w+)", group):
                    target = name if name in mods else alias.get(name)
                    if target and target != m:
                        graph[m].add(target)
    return graph


def folder_graph(folder, crate_path):
    files = {f[:-3]: os.path.join(folder, f) for f in os.listdir(folder) if f.endswith(".rs")}
    files.pop("mod", None)
    graph = {m: set() for m in files}
    for m, f in files.items():
        c = code(f)
        for name in re.findall(r"(?:super|%s)::(\w+)" % re.escape(crate_path), c):
            if name in files and name != m:
                graph[m].add(name)
        for group in re.findall(r"use (?:super|%s)::\{([^}]*)\}" % re.escape(crate_path), c):
            for name in re.findall(r"(?:^|[,{\s])(\w+)", group):
                if name in files and name != m:
                    graph[m].add(name)
    return graph


def cycles(graph):
    """Every elementary cycle's nodes, found by DFS from each node (small graphs)."""
    found = set()
    def dfs(start, node, path):
        for nxt in graph.get(node, ()):
            if nxt == start:
                cyc = path[:]
                i = cyc.index(min(cyc))
                found.add(tuple(cyc[i:] + cyc[:i]))
            elif nxt not in path and nxt > start:
                dfs(start, nxt, path + [nxt])
    for n in graph:
        dfs(n, n, [n])
    return sorted(found)


def main():
    graphs = {
        "continuation": crate_graph(os.path.join(ROOT, "continuation/src")),
        "uq": crate_graph(os.path.join(ROOT, "uq/src")),
        "bifur": crate_graph(os.path.join(ROOT, "src")),
        "bifur::critical": folder_graph(os.path.join(ROOT, "src/critical"), "crate::critical"),
        "bifur::studies": folder_graph(os.path.join(ROOT, "src/studies"), "crate::studies"),
    }
    bad = 0
    for name, g in graphs.items():
        cs = cycles(g)
        for c in cs:
            print(f"{name}: cycle {' -> '.join(c + (c[0],))}")
        bad += len(cs)
    if bad:
        sys.exit(1)
    print("no import cycles in: " + ", ".join(graphs))


if __name__ == "__main__":
    main()
