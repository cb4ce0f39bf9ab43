"""m2r's import graph points one way: no module imports itself back, and nothing below the CLI imports it.

Read statically with ``ast`` (every ``import`` statement, also those inside functions, which m2r uses to
stay light), so a cycle fails here whether or not Python would trip over it at import time.
"""

from __future__ import annotations

import ast
from pathlib import Path

import m2r

ROOT = Path(m2r.__file__).parent


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = ["m2r", *path.relative_to(ROOT).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The m2r module ``name`` is (``pkg.mod.attr`` -> ``pkg.mod``), None for other packages."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def import_graph() -> dict[str, set[str]]:
    """``{module: the m2r modules it imports}``; the package ``m2r`` itself (which all share) is left out."""
    modules = _modules()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*anchor, base] if base else anchor)
                targets = [base, *(f"{base}.{alias.name}" for alias in node.names)]
            else:
                continue
            for target in targets:
                found = _resolve(target, modules) if target.startswith("m2r.") else None
                if found and found != name and not name.startswith(found + "."):
                    graph[name].add(found)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` (its nodes in order, the first repeated at the end), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def _packages(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """The graph between m2r's top-level parts (``m2r.rl``, ``m2r.checkpoint``, ...)."""
    top = lambda name: ".".join(name.split(".")[:2])  # noqa: E731
    out: dict[str, set[str]] = {}
    for name, targets in graph.items():
        out.setdefault(top(name), set()).update(top(t) for t in targets if top(t) != top(name))
    return out


def test_the_cycle_finder_finds_a_cycle() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_no_module_imports_itself_back() -> None:
    assert _cycle(import_graph()) is None


def test_no_part_of_m2r_imports_itself_back() -> None:
    assert _cycle(_packages(import_graph())) is None


def test_the_cli_is_the_top_layer() -> None:
    """Only the command line (and ``python -m m2r``) imports ``m2r.cli``: the library never needs it."""
    users = {name for name, targets in import_graph().items() if any(t.startswith("m2r.cli") for t in targets)}
    assert {u for u in users if not u.startswith("m2r.cli") and u != "m2r.__main__"} == set()


def test_the_checkpoint_layer_does_not_import_rl() -> None:
    """``m2r.rl`` builds on ``m2r.checkpoint``; the SB3 zip loader is named there, imported on demand."""
    graph = import_graph()
    assert not {t for t in graph["m2r.checkpoint"] if t.startswith("m2r.rl")}


def _reach(graph: dict[str, set[str]], start: str) -> set[str]:
    """Every module ``start`` imports, directly or through others."""
    seen, todo = set(), [start]
    while todo:
        for nxt in graph.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def test_loading_a_run_does_not_import_the_trainer() -> None:
    """Evaluation, rollouts and plots load a run through ``m2r.rl.loading``, which never reaches the training
    loop; the layers below rl (envs, data, nn, viz) import nothing of it."""
    graph = import_graph()
    trainer = {"m2r.rl.train", "m2r.rl.run_dir", "m2r.rl.evaluation", "m2r.rl.training_log"}
    assert not _reach(graph, "m2r.rl.loading") & trainer
    for part in ("m2r.envs", "m2r.data", "m2r.nn", "m2r.viz"):
        for name in (n for n in graph if n == part or n.startswith(part + ".")):
            assert not _reach(graph, name) & trainer, name
