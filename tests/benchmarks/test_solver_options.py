"""benchmarks/solver_options.py: variants parse as written or fail clearly, and setting the
task's own option values gives the task's own episode, bit for bit."""

import argparse
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from solver_options import parse_variant, run  # noqa: E402


def test_variants_parse_or_fail_clearly():
    assert parse_variant("cone=pyramidal,tolerance=1e-8") == {"cone": "pyramidal", "tolerance": "1e-8"}
    for bad in ("cone=round", "solver=CG", "tolerance", "iterations=many"):
        with pytest.raises(argparse.ArgumentTypeError):
            parse_variant(bad)


def test_the_tasks_own_options_reproduce_its_episode():
    env_id = "InsertBench/MetalPart-0.28mm-v1"
    own = run("scripted", env_id, "id", 0, {})
    same = run("scripted", env_id, "id", 0, {"cone": "elliptic", "tolerance": "1e-10", "impratio": "10"})
    keep = ("success", "failure_class", "final_depth_mm", "max_wall_penetration_um", "grasp_slip_mm", "sim_s")
    assert own["success"] and {k: same[k] for k in keep} == {k: own[k] for k in keep}


def test_a_variant_reaches_the_physics():
    env_id = "InsertBench/MetalPart-0.28mm-v1"
    own = run("scripted", env_id, "id", 0, {})
    pyramidal = run("scripted", env_id, "id", 0, {"cone": "pyramidal"})
    assert (pyramidal["sim_s"], pyramidal["final_depth_mm"]) != (own["sim_s"], own["final_depth_mm"])
