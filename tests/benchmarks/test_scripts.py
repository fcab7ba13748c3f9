"""Every name a benchmark script imports from insertbench (or from a sibling script) exists.

The scripts run outside CI, so a rename in the package breaks them silently: this reads
their import statements (those inside functions too) from the source and resolves each one,
without running the scripts or importing what they import from elsewhere (torch, say)."""

import ast
import importlib
import importlib.util
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"
SCRIPTS = sorted(BENCHMARKS.glob("*.py"))


def _project_imports(path: Path) -> list[tuple[str, str]]:
    """(module, name) of every ``from M import name`` where M is insertbench's or a sibling's."""
    siblings = {p.stem for p in SCRIPTS}
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.module and not node.level:
            root = node.module.split(".")[0]
            if root == "insertbench" or root in siblings:
                found += [(node.module, alias.name) for alias in node.names]
        elif isinstance(node, ast.Import):
            found += [(alias.name, "") for alias in node.names if alias.name.split(".")[0] == "insertbench"]
    return found


def _top_level_names(path: Path) -> set[str]:
    names = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            names |= {t.id for t in (node.targets if isinstance(node, ast.Assign) else [node.target])
                      if isinstance(t, ast.Name)}
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names |= {(alias.asname or alias.name).split(".")[0] for alias in node.names}
    return names


def test_the_scripts_are_found():
    assert len(SCRIPTS) >= 10 and all(_project_imports(p) for p in SCRIPTS if p.stem != "map_cells")


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_every_project_import_of_a_script_resolves(script):
    for module_name, name in _project_imports(script):
        if module_name.split(".")[0] != "insertbench":
            # A sibling script: resolve its names from its source, not by running its imports.
            defined = _top_level_names(BENCHMARKS / f"{module_name}.py")
            assert name in defined, f"{script.name}: {module_name} defines no {name!r}"
            continue
        module = importlib.import_module(module_name)
        if name:
            assert hasattr(module, name) or importlib.util.find_spec(f"{module_name}.{name}"), \
                f"{script.name}: {module_name} has no {name!r}"
