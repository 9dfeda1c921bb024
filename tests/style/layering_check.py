#!/usr/bin/env python3
"""Fails when the include graph between col's top-level folders breaks the layering
(docs/architecture.md, "Layering"): a cycle between folders (two roles that include
each other, directly or through others), idl/ including a role, learner/ including
actors/, or a folder other than the composition roots (deploy/) seeing every role.

Usage: layering_check.py SOURCE_DIR [--print]
"""
import collections
import os
import re
import sys

FOLDERS = ["idl", "envsim", "replay", "learner", "actors", "deploy", "python"]
ROLES = {"envsim", "replay", "learner", "actors"}
COMPOSITION_ROOTS = {"deploy", "python"}  # python/: the col package binds every role
FORBIDDEN = {("learner", "actors"): "the learner must not see the actors (actors may use learner/nn)"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/([^"]+)"', re.M)


def include_graph(root):
    """folder -> {included folder -> first file:line that includes it}"""
    graph = collections.defaultdict(dict)
    for top in FOLDERS:
        for dirpath, dirnames, filenames in os.walk(os.path.join(root, top)):
            dirnames[:] = [d for d in dirnames if d != "build"]
            for name in filenames:
                if not name.endswith((".h", ".cc")):
                    continue
                path = os.path.join(dirpath, name)
                text = open(path, encoding="utf-8", errors="replace").read()
                for m in INCLUDE.finditer(text):
                    dep = m.group(1)
                    if dep in FOLDERS and dep != top and dep not in graph[top]:
                        line = text.count("\n", 0, m.start()) + 1
                        graph[top][dep] = f"{os.path.relpath(path, root)}:{line}"
    return graph


def cycles(graph):
    """Strongly connected components with more than one folder (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in FOLDERS:
        if v not in index:
            visit(v)
    return out


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    graph = include_graph(root)
    if "--print" in sys.argv:
        for a in FOLDERS:
            print(f"{a:8s} -> {', '.join(sorted(graph.get(a, {}))) or '(nothing)'}")
    errors = []
    for comp in cycles(graph):
        edges = [f"{a} -> {b} ({graph[a][b]})" for a in comp for b in comp if b in graph.get(a, {})]
        errors.append("include cycle between " + ", ".join(comp) + ": " + "; ".join(edges))
    for role in sorted(ROLES & set(graph.get("idl", {}))):
        errors.append(f"idl/ includes the role {role}/ ({graph['idl'][role]}): idl is below every role")
    for (a, b), why in FORBIDDEN.items():
        if b in graph.get(a, {}):
            errors.append(f"{a}/ includes {b}/ ({graph[a][b]}): {why}")
    for a in FOLDERS:
        if a not in COMPOSITION_ROOTS and ROLES - {a} <= set(graph.get(a, {})):
            errors.append(f"{a}/ sees every other role: only {', '.join(sorted(COMPOSITION_ROOTS))}/ may")
    if errors:
        print("layering_check: " + str(len(errors)) + " problem(s):")
        for e in errors:
            print("  " + e)
        return 1
    print("layering_check: no include cycle between folders; idl below every role; "
          "learner does not see actors; only deploy sees every role")
    return 0


if __name__ == "__main__":
    sys.exit(main())
