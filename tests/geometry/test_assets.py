"""Where the assets are found, and that a rebuild gives the same bytes."""

import dataclasses
import json
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

import insertbench
from insertbench.geometry import assets
from insertbench.tasks import make_spec, registered_ids, usbc

REPO = Path(__file__).resolve().parents[2]


def test_a_checkout_uses_its_own_assets_folder():
    assert assets.default_root() == REPO / "assets"
    for kwargs in registered_ids().values():
        spec = make_spec(**kwargs)
        found = assets.find_assets(spec)
        assert found is not None and found.fragment.exists(), spec.name
        assert assets.manifest_hash(spec) == assets.manifest_hash(spec) and len(assets.manifest_hash(spec)) == 16


def test_an_installed_package_uses_insertbench_assets(tmp_path, monkeypatch):
    """Outside a checkout (no pyproject.toml beside the package) the loader takes the
    ``insertbench_assets`` package, wherever it is installed."""
    fake_site = tmp_path / "site"
    (fake_site / "insertbench").mkdir(parents=True)
    (fake_site / "insertbench_assets").mkdir()
    (fake_site / "insertbench_assets" / "__init__.py").write_text("")
    (fake_site / "insertbench_assets" / "manifest.json").write_text(json.dumps({"format": 1, "tasks": {}}))
    monkeypatch.setattr(insertbench, "__file__", str(fake_site / "insertbench" / "__init__.py"))
    monkeypatch.syspath_prepend(str(fake_site))
    monkeypatch.delitem(sys.modules, "insertbench_assets", raising=False)
    assert assets.default_root() == fake_site / "insertbench_assets"
    assert assets.find_assets(usbc()) is None  # that manifest has no tasks
    (fake_site / "insertbench_assets" / "manifest.json").unlink()
    assert assets.default_root() is None


def test_specs_without_shipped_assets_get_none():
    spec = make_spec("MetalPart", 0.05)  # unregistered clearance
    assert assets.find_assets(spec) is None and assets.manifest_hash(spec) is None
    changed = dataclasses.replace(usbc(), boot_length_mm=5.0)  # registered name, other numbers
    assert assets.find_assets(changed) is None


def test_rebuilding_the_cable_boot_gives_the_shipped_bytes(tmp_path):
    """The USB-C plug's cable boot (the smallest CoACD job: ~1 s) rebuilt twice, into two
    folders: the same bytes each time, and the same as the committed hulls."""
    pytest.importorskip("coacd")
    pytest.importorskip("manifold3d")
    spec = dataclasses.replace(usbc(), housing_x_mm=0.0)  # no housing: only the boot to decompose
    a, b = tmp_path / "a", tmp_path / "b"
    assets.build([spec], a, quiet=True)
    assets.build([spec], b, quiet=True)
    files_a = json.loads((a / "manifest.json").read_text())["tasks"]["USBC"]["files"]
    files_b = json.loads((b / "manifest.json").read_text())["tasks"]["USBC"]["files"]
    assert files_a == files_b
    for rel in files_a:
        assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel
    shipped = assets.find_assets(usbc()).entry["files"]
    hulls = sorted(rel for rel in files_a if "part_hull_" in rel)
    assert len(hulls) == assets.find_assets(usbc()).entry["hulls"]["part"] >= 1
    assert {rel: files_a[rel] for rel in hulls} == {rel: shipped[rel] for rel in hulls}
    assert files_a["USBC/part_plastic.stl"] == shipped["USBC/part_plastic.stl"]  # the visual too


def test_package_data_globs_cover_every_shipped_file():
    """What the wheel takes (pyproject's package-data for insertbench_assets, relative to
    assets/) covers every file the manifest lists, and the manifest itself."""
    import fnmatch
    import tomllib

    config = tomllib.loads((REPO / "pyproject.toml").read_text())
    globs = config["tool"]["setuptools"]["package-data"]["insertbench_assets"]
    files = ["manifest.json", "__init__.py"]
    for entry in assets.read_manifest()["tasks"].values():
        files += list(entry["files"])
    uncovered = [f for f in files if f != "__init__.py" and not any(fnmatch.fnmatch(f, g) for g in globs)]
    assert uncovered == []
    assert 'package_dir={"insertbench_assets": "assets"' in (REPO / "setup.py").read_text()


@pytest.mark.slow  # ~15-40 s here: CI runs it explicitly (.ci/run)
def test_a_built_wheel_ships_and_finds_the_assets(tmp_path):
    """pip wheel, a throwaway venv, install the wheel, import from outside the repository.
    The wheel is built in pip's isolated build environment (the pyproject's setuptools)."""
    wheel_dir, venv = tmp_path / "wheel", tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(wheel_dir), str(REPO)],
                   check=True, cwd=tmp_path)
    (wheel_file,) = wheel_dir.glob("*.whl")
    with zipfile.ZipFile(wheel_file) as wheel:  # the licence travels with it
        names = wheel.namelist()
        metadata = wheel.read(next(n for n in names if n.endswith(".dist-info/METADATA"))).decode()
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    assert "License-Expression: Apache-2.0" in metadata.splitlines()
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    py = venv / "bin" / "python"
    # The dependencies (mujoco, numpy, ...) from the environment running the tests, after the
    # venv's own packages (a path added by a .pth file does not run that folder's .pth files,
    # so an editable install there stays out of sight).
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    here = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (Path(site) / "_test_parent_env.pth").write_text("\n".join(sorted(here)) + "\n")
    subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation",
                    str(wheel_file)], check=True)
    probe = ("import insertbench, json, mujoco; from insertbench.geometry import assets; "
             "from insertbench.sim.scene import build_model; from insertbench.sim.physics import PhysicsSettings; "
             "from insertbench.tasks import usbc; s = usbc(); m = build_model(s, PhysicsSettings.for_task(s)); "
             "print(json.dumps([insertbench.__file__, str(assets.default_root()), assets.manifest_hash(s), "
             "int(((m.geom_contype == 0) & (m.geom_type == mujoco.mjtGeom.mjGEOM_MESH)).sum())]))")
    out = subprocess.run([str(py), "-c", probe], check=True, cwd=tmp_path, capture_output=True, text=True).stdout
    package, root, digest, visual_geoms = json.loads(out.strip().splitlines()[-1])
    assert str(venv) in package and root.endswith("site-packages/insertbench_assets") and str(venv) in root
    assert digest == assets.manifest_hash(usbc())
    assert visual_geoms >= 4  # the plug's and the receptacle's visual meshes were loaded
