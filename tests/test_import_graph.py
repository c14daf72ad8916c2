"""The modules of mentor_trainer import one another without cycles, counting every import
statement (also those inside functions and under ``TYPE_CHECKING``)."""

import ast
from pathlib import Path

import mentor_trainer

PACKAGE = Path(mentor_trainer.__file__).parent


def import_graph() -> dict[str, set[str]]:
    """Module name (``algorithm``, ``__init__`` for the package) -> the package's modules it imports."""
    modules = {p.stem for p in PACKAGE.glob("*.py")}
    graph = {}
    for path in PACKAGE.glob("*.py"):
        edges = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                # ``from . import x`` inside the package is ``from mentor_trainer import x``.
                module = node.module or "" if node.level == 0 else ".".join(filter(None, ["mentor_trainer", node.module]))
                # ``from mentor_trainer import plotting`` imports the package and a module.
                names = [module] + [f"{module}.{alias.name}" for alias in node.names]
            else:
                continue
            for name in names:
                parts = name.split(".")
                if parts[0] != "mentor_trainer":
                    continue
                if len(parts) == 1:
                    edges.add("__init__")
                elif parts[1] in modules:
                    edges.add(parts[1])
        edges.discard(path.stem)
        graph[path.stem] = edges
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as a list of modules (first == last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_mentor_trainer_has_no_import_cycles():
    graph = import_graph()
    assert {"algorithm", "serialization", "plotting", "generation"} <= set(graph)
    assert find_cycle(graph) is None


def test_serialization_and_the_tensorboard_figures_know_nothing_of_the_trainer():
    graph = import_graph()
    assert "algorithm" not in graph["serialization"] and "__init__" not in graph["serialization"]
    assert graph["figures"] == set()
