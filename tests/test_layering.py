"""Import layering of the ``finder`` package, read from the source with ``ast``.

Every import counts: module level, inside functions (lazy imports) and under
``TYPE_CHECKING``. The loop's stages form a stack,

    base (scene, geometry, language) -> plan -> perceive -> evidence -> verify

and a stage may import only its own stage and earlier ones. Everything else (world, bench,
models, report, service, the top-level modules) is outside the stack but must not close a
cycle between subpackages.
"""

from __future__ import annotations

import ast
from functools import cache
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "finder"

# rank of each unit (a direct child of ``finder``) in the loop's stage order
STAGE_RANK = {
    "scene": 0,
    "geometry": 0,
    "pointcloud": 0,
    "language": 0,
    "plan": 1,
    "perceive": 2,
    "evidence": 3,
    "verify": 4,
}
# subpackages outside the stage stack (they may use the stages, never the reverse)
OUTSIDE = {"world", "bench", "models", "report", "service", "harness", "ingest"}
# (importer subpackage, imported subpackage): a cycle edge accepted only with a reason.
# Empty: no exception is needed.
ALLOWED_CYCLE_EDGES: dict[tuple[str, str], str] = {}


@cache
def modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of ``finder``."""
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        parts = p.relative_to(SRC).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


def _resolve(name: str) -> str:
    """The module a dotted name lives in (``finder.language.vocab.canonical`` -> ``finder.language.vocab``)."""
    mods = modules()
    while name and name not in mods:
        name = name.rpartition(".")[0]
    return name


@cache
def imports() -> dict[str, list[tuple[str, int]]]:
    """Module -> the ``finder`` modules it imports, with line numbers (all scopes)."""
    mods = modules()
    out: dict[str, list[tuple[str, int]]] = {}
    for mod, path in mods.items():
        is_pkg = path.name == "__init__.py"
        found = []
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                found += [(_resolve(a.name), node.lineno) for a in node.names if a.name.split(".")[0] == "finder"]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:  # relative: resolve against this module's package
                    pkg = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    pkg = pkg[: len(pkg) - (node.level - 1)]
                    base = ".".join(pkg + ([base] if base else []))
                if base.split(".")[0] != "finder":
                    continue
                for a in node.names:  # "from finder.language import vocab" imports the module finder.language.vocab
                    sub = f"{base}.{a.name}"
                    found.append((sub if sub in mods else _resolve(base), node.lineno))
        out[mod] = found
    return out


def unit(mod: str) -> str:
    """The direct child of ``finder`` a module belongs to ("" for ``finder`` itself)."""
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 else ""


def subpackages() -> set[str]:
    return {p.name for p in PKG.iterdir() if (p / "__init__.py").is_file()}


@cache
def unit_edges() -> dict[tuple[str, str], list[str]]:
    """(importer unit, imported unit) -> the import sites ("module:line") that make the edge."""
    edges: dict[tuple[str, str], list[str]] = {}
    for mod, found in imports().items():
        for target, line in found:
            a, b = unit(mod), unit(target)
            if a != b:
                edges.setdefault((a, b), []).append(f"{mod}:{line}")
    return edges


def subpackage_graph() -> dict[str, dict[str, list[str]]]:
    """Imports between subpackages; a path through top-level modules (``finder.stages``,
    ``finder.loop``, ...) counts as an edge between the subpackages at its two ends."""
    subs = subpackages()
    succ: dict[str, set[str]] = {}
    for a, b in unit_edges():
        succ.setdefault(a, set()).add(b)
    graph: dict[str, dict[str, list[str]]] = {s: {} for s in subs}
    for s in subs:
        seen, todo = set(), [(b, [s, b]) for b in sorted(succ.get(s, ()))]
        while todo:
            u, path = todo.pop()
            if u in seen:
                continue
            seen.add(u)
            if u in subs:
                if u != s:
                    graph[s].setdefault(u, path)
                continue
            todo += [(v, path + [v]) for v in sorted(succ.get(u, ())) if v not in seen]
    return graph


def _cycle(graph: dict[str, dict[str, list[str]]]) -> list[str] | None:
    colour: dict[str, int] = {}
    stack: list[str] = []

    def visit(u: str) -> list[str] | None:
        colour[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, {})):
            if (u, v) in ALLOWED_CYCLE_EDGES:
                continue
            if colour.get(v) == 1:
                return stack[stack.index(v) :] + [v]
            if v not in colour and (found := visit(v)):
                return found
        stack.pop()
        colour[u] = 2
        return None

    for u in sorted(graph):
        if u not in colour and (found := visit(u)):
            return found
    return None


# ---------------------------------------------------------------- tests
def test_the_parser_sees_lazy_and_type_checking_imports():
    found = imports()
    # a function-level import (bench.runner imports the vocabulary inside a function)
    assert "finder.language.vocab" in {t for t, _ in found["finder.bench.runner"]}
    # a TYPE_CHECKING import
    assert "finder.state" in {t for t, _ in found["finder.language.vocab"]}


def test_every_subpackage_has_a_place_in_the_layering():
    placed = {u for u in STAGE_RANK if (PKG / u).is_dir()} | OUTSIDE
    assert subpackages() <= placed, f"classify {sorted(subpackages() - placed)} in tests/test_layering.py"


def test_no_stage_imports_a_later_stage():
    bad = []
    for (a, b), sites in sorted(unit_edges().items()):
        if a in STAGE_RANK and b in STAGE_RANK and STAGE_RANK[b] > STAGE_RANK[a]:
            bad.append(f"{a} -> {b}: {', '.join(sites)}")
        elif a in STAGE_RANK and b in OUTSIDE and b != "models":
            bad.append(f"{a} -> {b} (outside the loop): {', '.join(sites)}")
    # also through top-level modules: a stage reaching a later stage via finder.stages, finder.loop, ...
    for a, targets in sorted(subpackage_graph().items()):
        for b, path in sorted(targets.items()):
            if a in STAGE_RANK and b in STAGE_RANK and STAGE_RANK[b] > STAGE_RANK[a] and len(path) > 2:
                bad.append(f"{a} -> {b} via {' -> '.join(path)}")
    assert not bad, "imports against the stage order:\n" + "\n".join(bad)


def test_base_modules_import_no_stage():
    for mod, found in imports().items():
        if STAGE_RANK.get(unit(mod)) == 0:
            later = [f"{t} (line {line})" for t, line in found if STAGE_RANK.get(unit(t), 0) > 0]
            assert not later, f"{mod} is base but imports {later}"


def test_subpackage_import_graph_is_acyclic():
    graph = subpackage_graph()
    cycle = _cycle(graph)
    if cycle:
        detail = [
            f"{a} -> {b}: {' -> '.join(graph[a][b])} ({', '.join(unit_edges().get((a, graph[a][b][1]), []))})"
            for a, b in zip(cycle, cycle[1:])
        ]
        raise AssertionError("import cycle between subpackages: " + " -> ".join(cycle) + "\n" + "\n".join(detail))
    for edge, reason in ALLOWED_CYCLE_EDGES.items():
        assert reason and edge[1] in graph.get(edge[0], {}), f"stale exception {edge}"


def test_planner_lexicon_is_the_planners_own():
    users = sorted({mod for mod, found in imports().items() for t, _ in found if t == "finder.language.lexicon"})
    assert users and all(m.startswith(("finder.plan.", "finder.language.")) for m in users), users


def test_world_modules_import_no_cycle():
    graph = {
        m: {t: [m, t] for t, _ in found if t.startswith("finder.world.") and t != m}
        for m, found in imports().items()
        if m.startswith("finder.world.")
    }
    assert _cycle(graph) is None, _cycle(graph)


def stage_imports_of(path: Path) -> list[str]:
    """The imports of stage subpackages (plan, perceive, evidence, verify) in a top-level module of
    ``finder``, at any scope (module level, functions, ``TYPE_CHECKING``), as "module (line n)"."""
    stage_units = {u for u, rank in STAGE_RANK.items() if rank > 0}
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = ("finder." + (node.module or "")).rstrip(".") if node.level else (node.module or "")
            names = [base] if base != "finder" else [f"finder.{a.name}" for a in node.names]  # from finder import plan
        else:
            continue
        for n in names:
            parts = n.split(".")
            if parts[0] == "finder" and len(parts) > 1 and parts[1] in stage_units:
                found.append(f"{n} (line {node.lineno})")
    return found


def test_the_stage_interfaces_import_no_stage():
    """``finder.stages`` (the interfaces every stage implements) imports nothing from the stage
    subpackages, at any scope: a lazy import inside a default hook would close a cycle
    (stages -> plan.router -> stages) that only runs when the hook does."""
    found = stage_imports_of(PKG / "stages.py")
    assert not found, f"finder.stages imports stage modules: {found}"
    # the general import table agrees (it reads every scope the same way)
    assert not [t for t, _ in imports()["finder.stages"] if STAGE_RANK.get(unit(t), 0) > 0]
