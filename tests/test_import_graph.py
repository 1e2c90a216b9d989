"""The package's module-level imports form no cycle (issue 20).

A cycle works only while every module in it imports the others lazily or in a lucky order;
it breaks when one of them gains a module-level import. Imports inside functions (deferred
on purpose) and under ``if TYPE_CHECKING:`` are not executed on import and are left out;
``from package import submodule`` depends on the submodule, not on the package's
``__init__``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _modules(root: Path = ROOT) -> dict[str, Path]:
    out = {}
    for f in (root / "repro").rglob("*.py"):
        rel = f.relative_to(root).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        out[".".join(parts)] = f
    return out


def _executed(body: list[ast.stmt]):
    """Statements run at import: the module body, into if/try/with blocks, not into
    function or class bodies' functions, and not into ``if TYPE_CHECKING:``."""
    for node in body:
        if isinstance(node, ast.If):
            test = node.test
            if (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
                    isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"):
                yield from _executed(node.orelse)
                continue
            yield from _executed(node.body)
            yield from _executed(node.orelse)
        elif isinstance(node, ast.Try):
            for b in (node.body, node.orelse, node.finalbody, *[h.body for h in node.handlers]):
                yield from _executed(b)
        elif isinstance(node, ast.With):
            yield from _executed(node.body)
        elif isinstance(node, ast.ClassDef):
            yield from _executed([n for n in node.body
                                  if not isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)])
        else:
            yield node


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    """Module -> the package modules it imports at module level."""
    mods = _modules(root)
    graph: dict[str, set[str]] = {}
    for name, f in mods.items():
        is_pkg = f.name == "__init__.py"
        deps: set[str] = set()
        for node in _executed(ast.parse(f.read_text(encoding="utf-8")).body):
            if isinstance(node, ast.Import):
                deps.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = name.split(".") if is_pkg else name.split(".")[:-1]
                    base = base[:len(base) - (node.level - 1)]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                subs = {f"{mod}.{a.name}" for a in node.names} & mods.keys()
                deps.update(subs)
                if len(subs) < len(node.names):  # some name comes from the module itself
                    deps.add(mod)
        graph[name] = {d for d in deps if d in mods and d != name
                       and not name.startswith(d + ".")}  # a parent package is already running
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on.add(start)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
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
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


def test_the_package_imports_form_no_cycle():
    assert cycles(import_graph()) == []


@pytest.mark.parametrize("graph, expect", [
    ({"a": {"b"}, "b": {"a"}, "c": set()}, [["a", "b"]]),
    ({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}, [["a", "b", "c"]]),
    ({"a": {"b"}, "b": set()}, []),
])
def test_cycles_finds_a_planted_cycle(graph, expect):
    assert cycles(graph) == expect


def test_the_graph_sees_a_planted_module_level_cycle(tmp_path):
    pkg = tmp_path / "repro"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from repro.sub import x\n")
    (pkg / "sub" / "x.py").write_text("from repro import y\n")
    (pkg / "y.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                              "    from repro.sub import x\nfrom repro.sub.x import f\n"
                              "def g():\n    from repro import z\n")
    (pkg / "z.py").write_text("import repro.y\n")
    g = import_graph(tmp_path)
    assert g["repro.sub"] == {"repro.sub.x"} and g["repro.sub.x"] == {"repro.y"}
    assert g["repro.y"] == {"repro.sub.x"} and g["repro.z"] == {"repro.y"}
    assert cycles(g) == [["repro.sub.x", "repro.y"]]
