"""The repository's own guarantees: its layout, its words, its lint and its docs build.

These check what a maintainer relies on when changing the project: the packages import
each other in one direction only (no cycles, also none hidden inside functions), the
trainer never imports the baselines, the command line or the benchmarks, the text speaks
of the project only, ``ruff`` is clean and the docs site builds with warnings as errors.
"""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("mentor_envs", "mentor_trainer", "baselines")


def _tracked_files() -> list[Path]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs a git checkout")
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return [ROOT / line for line in out.splitlines() if (ROOT / line).is_file()]


def _modules(package: str) -> dict[str, Path]:
    modules = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        modules[name] = path
    return modules


def _imports(path: Path, module: str) -> set[str]:
    """Every module ``path`` imports anywhere (top level, functions, TYPE_CHECKING blocks)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)
    return found


def _graph() -> dict[str, set[str]]:
    modules = {}
    for package in PACKAGES:
        modules.update(_modules(package))
    graph = {}
    for name, path in modules.items():
        # An import of a package's __init__ counts as an edge to it; "from pkg import mod"
        # as an edge to the submodule.
        graph[name] = {target for target in _imports(path, name) if target in modules and target != name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str]:
    """One import cycle of ``graph`` (first == last), or ``[]``."""
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(node: str, stack: list[str]) -> bool:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                cycle.extend(stack[stack.index(nxt):] + [nxt])
                return True
            if nxt not in state and visit(nxt, stack):
                return True
        stack.pop()
        state[node] = 2
        return False

    for node in sorted(graph):
        if node not in state and visit(node, []):
            break
    return cycle


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_modules_import_each_other_without_cycles():
    # A package's __init__ re-exports its modules; an import of the package from one of
    # its own modules is an edge into the __init__ like any other.
    graph = _graph()
    assert {"mentor_trainer.algorithm", "mentor_trainer.serialization", "mentor_envs.navigation"} <= set(graph)
    cycle = find_cycle(graph)
    assert not cycle, "import cycle: " + " -> ".join(cycle)


def test_serialization_and_the_tensorboard_figures_know_nothing_of_the_trainer():
    graph = _graph()
    assert not {"mentor_trainer", "mentor_trainer.algorithm"} & graph["mentor_trainer.serialization"]
    assert graph["mentor_trainer.figures.drawing"] == {"mentor_envs.figure_files"}


def test_the_trainer_knows_no_env_by_name():
    # What an env is, what it reports and what it draws are asked of the catalog; the
    # figure files are the env-neutral canvas every figure is drawn on.
    allowed = {"mentor_envs", "mentor_envs.catalog", "mentor_envs.figure_files"}
    offenders = {name: sorted(targets - allowed) for name, targets in _graph().items()
                 if name.startswith("mentor_trainer") and {t for t in targets if t.startswith("mentor_envs")} - allowed}
    assert not offenders, offenders


@pytest.mark.parametrize("forbidden", ["baselines", "benchmarks", "examples"])
def test_the_trainer_and_the_envs_do_not_import_the_layers_above_them(forbidden):
    offenders = {}
    for package in ("mentor_trainer", "mentor_envs"):
        for name, path in _modules(package).items():
            hits = {t for t in _imports(path, name) if t == forbidden or t.startswith(forbidden + ".")}
            if hits:
                offenders[name] = sorted(hits)
    assert not offenders, offenders


def test_library_code_imports_no_command_line_module():
    offenders = {}
    for package in ("baselines", "benchmarks", "examples", "mentor_envs"):
        for path in (ROOT / package).rglob("*.py"):
            name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            hits = {t for t in _imports(path, name) if t.startswith("mentor_trainer.cli")}
            if hits:
                offenders[name] = sorted(hits)
    assert not offenders, offenders


# The words the project never uses about itself. Built from pieces so that this file
# does not match its own patterns.
_ORDINALS = "eleventh|twelfth|thirteenth|fourteenth|fifteenth|sixteenth|seventeenth|eighteenth|nineteenth|twentieth|twenty-[a-z]+"
_PROCESS_WORDS = re.compile(
    "|".join([
        r"\bsess" + r"ions?\b",
        r"\bwork[ -]peri" + r"ods?\b",
        r"\bis" + r"sue\s*#?\d+",
        r"\(is" + r"sues? \d",
        r"\btrack" + r"ers?\b",
        r"\b(?:" + _ORDINALS + r")\b",
        r"DES" + r"IGN\.md",
        r"STY" + r"LE\.md",
    ]),
    re.IGNORECASE,
)
# The method's reconstruction is cited as the thesis or docs/method.md; in capitals only,
# since "spec" is Gymnasium's word for an env's registration.
_UPPER_CASE_WORDS = re.compile(r"\bSP" + r"EC\b")
_TEXT_SUFFIXES = {".py", ".md", ".txt", ".toml", ".yml", ".yaml", ".cfg", ".json", ".csv", ".jsonl", ""}


def test_the_project_speaks_only_of_itself():
    hits = []
    this = Path(__file__).resolve()
    for path in _tracked_files():
        if path.resolve() == this or path.suffix not in _TEXT_SUFFIXES:
            continue
        rel = str(path.relative_to(ROOT))
        if _PROCESS_WORDS.search(rel):
            hits.append(f"{rel}: file name")
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for number, line in enumerate(text.splitlines(), 1):
            match = _PROCESS_WORDS.search(line) or _UPPER_CASE_WORDS.search(line)
            if match:
                hits.append(f"{rel}:{number}: {match.group(0)!r}")
    assert not hits, "words about how the project was made:\n" + "\n".join(hits[:50])


def test_ruff_is_clean():
    pytest.importorskip("ruff", reason="ruff comes with the dev extra")
    result = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(ROOT)],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr


def test_the_docs_site_builds_with_warnings_as_errors(tmp_path):
    pytest.importorskip("mkdocs", reason="mkdocs comes with the dev extra")
    if not (ROOT / "mkdocs.yml").exists():
        pytest.fail("mkdocs.yml is missing")
    result = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                            cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert (tmp_path / "site" / "index.html").exists()


def test_docstrings_are_in_the_style_the_docs_parse():
    # mkdocs.yml parses Sphinx fields (:param x:, :returns:, :raises E:); a Google-style
    # section header would show as plain text on the API pages.
    google = re.compile(r"^\s+(Args|Arguments|Returns|Raises|Yields|Parameters):\s*$")
    hits = [f"{path.relative_to(ROOT)}:{number}" for package in PACKAGES for path in sorted((ROOT / package).rglob("*.py"))
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1) if google.match(line)]
    assert not hits, hits
