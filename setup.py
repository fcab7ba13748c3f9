"""Packages: ``insertbench*``, and three top-level folders installed under other names:
``policies/`` and ``baselines/`` (the learned policies) as ``insertbench.policies`` and
``insertbench.baselines`` (top-level ``policies`` and ``baselines`` would clash with the PyPI
packages of those names), and ``assets/`` as the package ``insertbench_assets`` (generated
meshes, MJCF fragments and their manifest; docs/assets.md). Everything else is in pyproject.toml."""

from pathlib import Path

from setuptools import find_packages, setup

FOLDERS = {"insertbench.policies": "policies", "insertbench.baselines": "baselines"}
# The mapped packages and their subpackages (policies/posedp -> insertbench.policies.posedp).
MAPPED = [f"{name}{sub}" for name, folder in FOLDERS.items() for sub in ["", *(f".{p}" for p in find_packages(folder))]]

# The asset folders whose names are identifiers (Plug, USBC) are importable, so setuptools wants
# them listed as packages (their files come in by package-data either way).
ASSETS = ["insertbench_assets", *(f"insertbench_assets.{d.name}" for d in Path("assets").iterdir()
                                  if d.is_dir() and d.name.isidentifier() and not d.name.startswith("_"))]

setup(packages=find_packages(include=["insertbench", "insertbench.*"]) + MAPPED + ASSETS,
      package_dir={"insertbench_assets": "assets", **FOLDERS})
