#!/usr/bin/env python3
"""Checks that each crate's module graph has no cycle: the root package's (`src/`) and
each workspace crate's (`crates/*/src/`), one at a time (between crates Cargo forbids one).

The graph is drawn at each level of the module tree: for the children of one
module (the crate's top-level modules, or the files under `src/task/`), an edge
A -> B means some code in A's subtree names something in B's subtree. A parent
module's own file may use its children and they may use it (that is the usual
Rust layout of a module and its parts); siblings may not go round in a loop.
A name that the parent re-exports (`pub use b::Thing;`) counts as a use of b.

    python3 scripts/module_cycles.py            # exit 1 and the cycles if any
    python3 scripts/module_cycles.py --graph    # also print every edge
"""

import re
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SRCS = [ROOT / "src"] + sorted(p for p in (ROOT / "crates").glob("*/src") if p.is_dir())


def module_of(path, src):
    rel = path.relative_to(src).with_suffix("")
    parts = list(rel.parts)
    if parts in (["lib"], ["main"]):
        return ()
    if parts[-1] == "mod":
        parts = parts[:-1]
    return tuple(parts)


def strip_comments(text):
    """The code without comments and with every string and char literal emptied (a message
    can hold `crate::`, and a URL in a string holds `//`)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            i = text.find("\n", i)
            i = n if i < 0 else i
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
        elif c == "r" and re.match(r'r#*"', text[i:]) and not (i and (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = re.match(r"r(#*)", text[i:]).group(1)
            end = text.find('"' + hashes, i + 2 + len(hashes))
            out.append('""')
            i = n if end < 0 else end + 1 + len(hashes)
        elif c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            out.append('""')
            i += 1
        elif c == "'":
            # A char literal ('x', '\n', '\u{..}') or a lifetime ('a): only the former is skipped.
            m = re.match(r"'(?:\\.[^']*|[^\\'])'", text[i:])
            if m:
                out.append("' '")
                i += len(m.group(0))
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def expand_use(tree):
    """`a::{b, c::{d, e}}` -> [a::b, a::c::d, a::c::e]."""
    tree = tree.strip()
    depth, brace = 0, None
    for i, ch in enumerate(tree):
        if ch == "{":
            if depth == 0:
                brace = i
            depth += 1
        elif ch == "}":
            depth -= 1
    if brace is None:
        return [re.sub(r"\s+as\s+\w+$", "", tree).strip()]
    prefix, inner = tree[:brace], tree[brace + 1 : tree.rfind("}")]
    items, depth, start = [], 0, 0
    for i, ch in enumerate(inner):
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(inner[start:i])
            start = i + 1
    items.append(inner[start:])
    out = []
    for item in items:
        if item.strip():
            out.extend(prefix + p for p in expand_use(item))
    return out


def paths_in(text):
    """Every path the file names, as written (`crate::x::y`, `super::z`)."""
    found = []
    for m in re.finditer(r"\buse\s+([^;]+);", text):
        found.extend(expand_use(m.group(1)))
    body = re.sub(r"\buse\s+[^;]+;", "", text)
    found.extend(re.findall(r"\b(?:crate|super|self)(?:::\w+)+", body))
    return found


def main():
    worst = 0
    for src in SRCS:
        print(f"{src.relative_to(ROOT)}: ", end="")
        worst = max(worst, check(src))
    return worst


def check(src):
    files = sorted(src.rglob("*.rs"))
    modules = {module_of(f, src) for f in files}
    texts = {module_of(f, src): strip_comments(f.read_text()) for f in files}

    # Re-exports: (module, name) -> the module the name comes from.
    reexports = {}
    for mod, text in texts.items():
        for m in re.finditer(r"\bpub(?:\([^)]*\))?\s+use\s+([^;]+);", text):
            for path in expand_use(m.group(1)):
                target = resolve(mod, path, modules, {})
                last = path.split("::")[-1].strip()
                if target is not None and last not in ("*", "self"):
                    reexports[(mod, last)] = target

    edges = defaultdict(set)  # module -> modules it names
    why = defaultdict(set)  # (module, target) -> paths as written
    for mod, text in texts.items():
        for path in paths_in(text):
            target = resolve(mod, path, modules, reexports)
            if target is not None and target != mod:
                edges[mod].add(target)
                why[(mod, target)].add(" ".join(path.split()))

    if "--why" in sys.argv:
        # --why A B: what in A's subtree names B's subtree.
        i = sys.argv.index("--why")
        a, b = (tuple(x.split("::")) for x in sys.argv[i + 1 : i + 3])
        for (src, dst), paths in sorted(why.items()):
            if src[: len(a)] == a and dst[: len(b)] == b:
                print(f"{name(src)} -> {name(dst)}: {', '.join(sorted(paths))}")
        return 0

    cycles, graph_lines, level_of = [], [], {}
    parents = {m[:-1] for m in modules if m} | {()}
    for parent in sorted(parents):
        children = sorted(m for m in modules if len(m) == len(parent) + 1 and m[: len(parent)] == parent)
        if len(children) < 2:
            continue
        level = defaultdict(set)
        for src, targets in edges.items():
            a = child_under(parent, src)
            for dst in targets:
                b = child_under(parent, dst)
                if a and b and a != b:
                    level[a].add(b)
        for a in children:
            for b in sorted(level[a]):
                graph_lines.append(f"{name(a)} -> {name(b)}")
        cycles.extend(find_cycles(children, level))
        level_of[parent] = level

    if "--graph" in sys.argv:
        print("\n".join(graph_lines))
    if cycles:
        print(f"{len(cycles)} group(s) of modules that go round in a loop:")
        for comp in cycles:
            print(f"  {{{', '.join(name(m) for m in comp)}}}")
            members = set(comp)
            for a in comp:
                for b in sorted(level_of[comp[0][:-1]][a] & members):
                    loop = shortest_loop(b, a, level_of[comp[0][:-1]], members)
                    if loop:
                        print("    " + " -> ".join(name(m) for m in [a] + loop))
        return 1
    print(f"no module cycles ({len(modules)} modules, {len(graph_lines)} sibling edges)")
    return 0


def name(mod):
    return "::".join(mod) or "crate"


def child_under(parent, mod):
    if len(mod) > len(parent) and mod[: len(parent)] == parent:
        return mod[: len(parent) + 1]
    return None


def resolve(mod, path, modules, reexports):
    parts = [p.strip() for p in path.split("::") if p.strip()]
    if not parts:
        return None
    if parts[0] == "crate":
        base, rest = (), parts[1:]
    elif parts[0] in ("super", "self"):
        base = mod
        while parts and parts[0] in ("super", "self"):
            if parts[0] == "super":
                base = base[:-1]
            parts = parts[1:]
        rest = parts
    else:
        # A path relative to this module (`child::x`), if it names a child.
        if mod + (parts[0],) in modules:
            base, rest = mod, parts
        else:
            return None
    best = base
    for i in range(len(rest)):
        cand = base + tuple(rest[: i + 1])
        if cand in modules:
            best = cand
        else:
            # A name the module re-exports from elsewhere.
            hop = reexports.get((best, rest[i]))
            if hop is not None:
                best = hop
            break
    return best


def find_cycles(nodes, graph):
    """One cycle per strongly connected component of more than one node."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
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

    sys.setrecursionlimit(10000)
    for v in nodes:
        if v not in index:
            strong(v)
    return out


def shortest_loop(start, goal, graph, members):
    """The shortest path start -> ... -> goal inside members, or None."""
    prev, frontier = {start: None}, [start]
    while frontier:
        nxt = []
        for v in frontier:
            if v == goal:
                path = [v]
                while prev[path[-1]] is not None:
                    path.append(prev[path[-1]])
                return list(reversed(path))
            for w in sorted(graph[v]):
                if w in members and w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    return None


if __name__ == "__main__":
    sys.exit(main())
