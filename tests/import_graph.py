"""The import graph of fricxr, read with the standard library's :mod:`ast` (nothing is imported).

Every ``import``/``from ... import`` statement counts, at module level or inside a function (a function-level
import is still an import: it only postpones the dependency).  ``python tests/import_graph.py`` prints the
figures used in docs/ARCHITECTURE.md: modules, layers, imports going back up and circles, for
``fricxr/friction/`` alone and for the whole package grouped by folder.

Definitions
-----------
- *circle*: a strongly connected component of more than one node (Tarjan);
- *layers*: the longest import chain through the graph with each circle collapsed to one node, plus one;
- *imports going back up*: the imports that close a circle, i.e. the back edges of a depth-first search
  that visits the nodes in name order (removing them leaves a graph without circles);
- *upward import* (declared architecture, :data:`FRICTION_LAYERS`): an import from a module of a lower
  layer of ``friction/`` into a higher one, or from one wing into the other.
"""
from __future__ import annotations

import ast
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "fricxr"

# declared layers of fricxr/friction/ (lowest first): a module may import from its own folder and from
# lower layers only; the two wings share a rank, so neither may import the other
FRICTION_LAYERS = {
    "base": 0,        # friction/options.py (the shared option mechanism), friction/_numba.py
    "material": 1,    # friction/material/: resolving a material, inputs, modulus tables
    "contact": 2,     # friction/contact/: PSD on a grid, Persson's mean separation
    "dik": 3,         # friction/dik/: the DIK wing
    "persson": 3,     # friction/persson/: Persson's wing
    "fitting": 4,     # friction/fitting/: fits of the DIK model
    "compare": 5,     # friction/compare.py: both wings side by side
    "top": 6,         # friction/__init__.py: the public face
}


# the stages of the package (docs/ARCHITECTURE.md, highest first): a module imports only from its own stage
# or lower ones; dma/ and surface/ share a rank and do not import each other; everything not listed is the
# data model and the leaves (schema, constructors, ranges, quantity, units, errors, flags, provenance, ...)
STAGES = [
    ("fricxr.cli", 9), ("fricxr._cli_", 9),     # cli.py and its helper modules _cli_*.py
    ("fricxr.pipeline", 8),
    ("fricxr.plot", 7),
    ("fricxr.uncertainty", 6),
    ("fricxr.datasets.virtual_lab", 5),
    ("fricxr.friction", 4),
    ("fricxr.dma", 3), ("fricxr.surface", 3),
    ("fricxr.datasets", 2), ("fricxr", 2),     # bundled data by name; the package face (__init__.py) only
    ("fricxr.io", 1),
]


#: entries that belong to another entry's stage (the command line's helper modules belong to the command line)
SAME_STAGE = {"fricxr._cli_": "fricxr.cli"}


def stage(module: str) -> tuple[int, str]:
    """(rank, stage name) of a module of fricxr (see :data:`STAGES`)."""
    for prefix, rank in STAGES:
        inside = prefix if prefix.endswith("_") else prefix + "."     # "fricxr._cli_" names a family of modules
        if module == prefix or (prefix != "fricxr" and module.startswith(inside)):
            return rank, SAME_STAGE.get(prefix, prefix)
    return 0, "data model"


def stage_violations(edges: dict) -> list[tuple[str, str, int]]:
    """Imports from a lower stage into a higher one, or between two different stages of one rank."""
    out = []
    for src, targets in edges.items():
        rs, ns = stage(src)
        for t, line, _ in targets:
            rt, nt = stage(t)
            if rt > rs or (rt == rs and nt != ns and rs > 0):
                out.append((src, t, line))
    return out


def module_name(path: Path, root: Path = PACKAGE) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _statements(body):
    """Every statement, nested ones included (imports are statements: expressions need no visit)."""
    for node in body:
        yield node
        for field in ("body", "orelse", "finalbody", "handlers", "cases"):
            inner = getattr(node, field, None)
            if isinstance(inner, list):
                yield from _statements(inner)


def imports(root: Path = PACKAGE) -> dict[str, list[tuple[str, int, bool]]]:
    """Each module of the package -> its imports of the package, as (module, line, at module level)."""
    modules = {module_name(p, root): p for p in sorted(root.rglob("*.py"))}
    out = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        top = {id(n) for n in tree.body}
        found = []
        for node in _statements(tree.body):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(name, path.name == "__init__.py", node)
                # `from . import kernel` names a module; `from .kernel import x` names a name
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            else:
                continue
            for t in targets:
                while t and t not in modules:       # `import fricxr.friction.kernel.x` -> the module
                    t = t.rpartition(".")[0]
                if t and t.startswith(root.name) and t != name:
                    found.append((t, node.lineno, id(node) in top))
        out[name] = sorted(set(found), key=lambda f: (f[1], f[0]))
    return out


def graph(edges: dict, group=lambda m: m) -> dict[str, set[str]]:
    g: dict[str, set[str]] = {}
    for src, targets in edges.items():
        s = group(src)
        g.setdefault(s, set())
        for t, _, _ in targets:
            d = group(t)
            g.setdefault(d, set())
            if d != s:
                g[s].add(d)
    return g


def circles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one node (iterative Tarjan)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for start in sorted(g):
        if start in index:
            continue
        work = [(start, iter(sorted(g[start])))]
        index[start] = low[start] = counter[0]; counter[0] += 1
        stack.append(start); on.add(start)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]; counter[0] += 1
                    stack.append(w); on.add(w)
                    work.append((w, iter(sorted(g[w]))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop(); on.discard(w); comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return sorted(out)


def back_edges(g: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Edges closing a circle: back edges of a depth-first search in name order."""
    state, out = {}, []
    for start in sorted(g):
        if start in state:
            continue
        state[start] = 1
        work = [(start, iter(sorted(g[start])))]
        while work:
            v, it = work[-1]
            for w in it:
                if state.get(w) == 1:
                    out.append((v, w))
                elif w not in state:
                    state[w] = 1
                    work.append((w, iter(sorted(g[w]))))
                    break
            else:
                state[v] = 2
                work.pop()
    return out


def layers(g: dict[str, set[str]]) -> int:
    """Longest import chain (+1) with every circle collapsed into one node."""
    comp = {v: v for v in g}
    for c in circles(g):
        for v in c:
            comp[v] = c[0]
    cg: dict[str, set[str]] = {comp[v]: set() for v in g}
    for v, ws in g.items():
        cg[comp[v]].update(comp[w] for w in ws if comp[w] != comp[v])
    depth: dict[str, int] = {}

    def d(v):
        if v not in depth:
            depth[v] = 0
            depth[v] = 1 + max((d(w) for w in cg[v]), default=0)
        return depth[v]

    sys.setrecursionlimit(max(10_000, sys.getrecursionlimit()))
    return max((d(v) for v in cg), default=0)


def friction_layer(module: str) -> str:
    """The declared layer of a module of fricxr.friction (see :data:`FRICTION_LAYERS`)."""
    parts = module.split(".")[2:]
    if not parts:
        return "top"
    head = parts[0]
    if head in FRICTION_LAYERS:
        return head
    if len(parts) == 1 and head in ("options", "_numba"):
        return "base"
    raise KeyError(f"{module}: no declared layer; add its folder to FRICTION_LAYERS (docs/ARCHITECTURE.md)")


def upward_imports(edges: dict) -> list[tuple[str, str, int]]:
    """Imports inside fricxr.friction from a lower declared layer into a higher one, or between wings."""
    out = []
    for src, targets in edges.items():
        if not src.startswith("fricxr.friction"):
            continue
        ls = friction_layer(src)
        for t, line, _ in targets:
            if not t.startswith("fricxr.friction"):
                continue
            lt = friction_layer(t)
            if lt == ls:
                continue
            if FRICTION_LAYERS[lt] >= FRICTION_LAYERS[ls]:
                out.append((src, t, line))
    return out


def by_folder(module: str, root: Path = PACKAGE) -> str:
    """Group by folder: the modules of a sub-folder are one node; each ``__init__`` (a public face that
    re-exports what its folder holds) is a node of its own; the modules directly in ``fricxr/`` are one
    node each."""
    path = root.parent / Path(*module.split("."))
    if path.is_dir():
        return module + ".__init__"
    if module.count(".") <= 1:
        return module
    return module.rpartition(".")[0]


def by_folder_with_init(module: str, root: Path = PACKAGE) -> str:
    """Coarser grouping: a sub-folder's ``__init__`` joins its folder's node."""
    return by_folder(module, root).removesuffix(".__init__")


def figures(edges: dict, group=lambda m: m, prefix: str = "fricxr") -> dict:
    sub = {k: [t for t in v if t[0].startswith(prefix)] for k, v in edges.items() if k.startswith(prefix)}
    g = graph(sub, group)
    n_imports = sum(len(v) for v in g.values())
    statements = sum(len(v) for v in sub.values())
    in_function = sum(1 for v in sub.values() for t in v if not t[2])
    return {"modules": len(g), "imports": n_imports, "statements": statements, "in_functions": in_function,
            "layers": layers(g), "back": back_edges(g), "circles": circles(g)}


def report(root: Path = PACKAGE) -> str:
    edges = imports(root)
    lines = []
    for title, grp, prefix in (("fricxr/friction/ (modules)", lambda m: m, "fricxr.friction"),
                               ("fricxr (grouped by folder, each __init__ its own node)",
                                lambda m: by_folder(m, root), "fricxr"),
                               ("fricxr (grouped by folder, __init__ inside its folder)",
                                lambda m: by_folder_with_init(m, root), "fricxr")):
        f = figures(edges, grp, prefix)
        lines.append(f"{title}: {f['modules']} nodes, {f['imports']} imports between nodes "
                     f"({f['statements']} import statements' targets, {f['in_functions']} of them inside functions), "
                     f"{f['layers']} layers, {len(f['back'])} imports going back up, {len(f['circles'])} circles")
        for a, b in f["back"]:
            lines.append(f"    back up: {a} -> {b}")
        for c in f["circles"]:
            lines.append(f"    circle: {' <-> '.join(c)}")
    st = stage_violations(edges)
    lines.append(f"imports against the declared stages of the package: {len(st)}")
    lines += [f"    {a} -> {b} (line {n})" for a, b, n in st]
    up = upward_imports(edges)
    lines.append(f"upward imports against the declared friction/ layers: {len(up)}")
    lines += [f"    {a} -> {b} (line {n})" for a, b, n in up]
    return "\n".join(lines)


if __name__ == "__main__":
    print(report(Path(sys.argv[1]) if len(sys.argv) > 1 else PACKAGE))
