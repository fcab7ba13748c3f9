import importlib
import importlib.metadata
import os
import sys
from pathlib import Path

import pytest

# Headless rendering: EGL unless the user chose otherwise (osmesa works too).
os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
POLICY_GROUP = "insertbench.policies"


def write_dist_info(folder: Path, name: str, version: str, entry_points: dict[str, dict[str, str]]) -> Path:
    """A minimal installed-distribution record (what pip writes) in ``folder``: put ``folder``
    on sys.path and importlib.metadata sees ``name`` with these entry points."""
    info = Path(folder) / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    sections = [f"[{group}]\n" + "".join(f"{k} = {v}\n" for k, v in eps.items()) for group, eps in entry_points.items()]
    (info / "entry_points.txt").write_text("\n".join(sections))
    return info


def declared_policy_entry_points() -> dict[str, str]:
    """The policies pyproject.toml registers (name -> import path)."""
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    return project["entry-points"][POLICY_GROUP]


@pytest.fixture(scope="session", autouse=True)
def policy_entry_points(tmp_path_factory):
    """Policy names resolve through the installed metadata (entry points). An editable install
    made from an older checkout lacks the ones this checkout's pyproject.toml declares; then a
    dist-info generated from pyproject.toml shadows it for the session. A fresh
    ``pip install -e .`` (CI) has them already, and nothing is shadowed."""
    try:
        declared = declared_policy_entry_points()
    except pytest.skip.Exception:
        yield
        return
    installed = {ep.name: ep.value for ep in importlib.metadata.entry_points(group=POLICY_GROUP)}
    if all(installed.get(k) == v for k, v in declared.items()):
        yield
        return
    folder = tmp_path_factory.mktemp("metadata")
    write_dist_info(folder, "insertbench", importlib.metadata.version("insertbench"), {POLICY_GROUP: declared})
    sys.path.insert(0, str(folder))
    importlib.invalidate_caches()
    yield
    sys.path.remove(str(folder))
    importlib.invalidate_caches()
