#!/usr/bin/python3
"""Fails when the folders of src/sinterdem/ (and app/, python/) include each other in a cycle.

Every `#include "sinterdem/<folder>/..."` in a file of src/sinterdem/<from>/ (or app/, folder
"app"; python/src/, folder "python") is an edge from -> folder. The folders must form a directed acyclic graph, so that they
stack in layers (docs/design.md, "Layers"). On a cycle the script prints it, with one include
that makes each of its edges, and exits 1; otherwise it prints the layers it found and exits 0.

Usage: check_layers.py [REPOSITORY_ROOT]   (default: the parent of this script's folder)
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"sinterdem/([^/"]+)/[^"]*"', re.MULTILINE)
SOURCES = (".hpp", ".cpp", ".inc", ".h")


def edges(root):
    """{(from, to): "file:line" of one include making it}, for from != to."""
    found = {}
    places = [(root / "src" / "sinterdem", None), (root / "app", "app"), (root / "python" / "src", "python")]
    for base, fixed in places:
        if not base.is_dir():
            continue
        for path in sorted(base.rglob("*")):
            if path.suffix not in SOURCES or not path.is_file():
                continue
            folder = fixed or path.relative_to(base).parts[0]
            if folder == path.name:  # a file directly in src/sinterdem/
                folder = "."
            text = path.read_text(encoding="utf-8", errors="replace")
            for m in INCLUDE.finditer(text):
                to = m.group(1)
                if to != folder:
                    line = text.count("\n", 0, m.start()) + 1
                    found.setdefault((folder, to), f"{path.relative_to(root)}:{line}")
    return found


def find_cycle(graph):
    """A list of folders [a, b, ..., a] forming a cycle, or None."""
    state = {}  # 1 on the stack, 2 done
    stack = []

    def visit(u):
        state[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if state.get(v) == 1:
                return stack[stack.index(v):] + [v]
            if v not in state:
                c = visit(v)
                if c:
                    return c
        stack.pop()
        state[u] = 2
        return None

    for u in sorted(graph):
        if u not in state:
            c = visit(u)
            if c:
                return c
    return None


def layers(graph, nodes):
    """Folders by layer, lowest first: a folder's layer is one above its highest include."""
    level = {}

    def depth(u):
        if u not in level:
            level[u] = 1 + max((depth(v) for v in graph.get(u, ())), default=-1)
        return level[u]

    for u in nodes:
        depth(u)
    out = {}
    for u, d in level.items():
        out.setdefault(d, []).append(u)
    return [sorted(out[d]) for d in sorted(out)]


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    found = edges(root)
    if not found:
        print(f"check_layers: no includes found under {root}/src/sinterdem", file=sys.stderr)
        return 1
    graph, nodes = {}, set()
    for a, b in found:
        graph.setdefault(a, set()).add(b)
        nodes.update((a, b))
    cycle = find_cycle(graph)
    if cycle:
        print("check_layers: the folders include each other in a cycle: " + " -> ".join(cycle), file=sys.stderr)
        for a, b in zip(cycle, cycle[1:]):
            print(f"  {a} -> {b}: {found[(a, b)]}", file=sys.stderr)
        return 1
    for k, names in enumerate(layers(graph, sorted(nodes))):
        print(f"layer {k}: {' '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
