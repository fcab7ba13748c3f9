"""The recipe registry: the shipped recipes are found through their entry points, a third
party's recipe joins with no change to reproduce, and bad recipes are refused."""

import importlib
import sys

import pytest

from entry_point_helpers import declared_entry_points, declared_policy_entry_points, write_dist_info
from insertbench.harness.paper import paper_rows
from insertbench.reproduce.pipeline import select_recipes
from insertbench.reproduce.profiles import PROFILES
from insertbench.reproduce.recipes import RECIPE_GROUP, DatasetSpec, Recipe, load_recipes

TRAIN = ("train", "x", "--dataset", "{dataset}", "--steps", "{steps}", "--out", "{out}")


def test_the_shipped_recipes_are_registered_and_consistent():
    recipes = load_recipes()
    assert set(declared_entry_points()[RECIPE_GROUP]) <= set(recipes)
    assert {"posedp", "spot"} <= set(recipes)
    policies = declared_policy_entry_points()
    for method, recipe in recipes.items():
        assert method in policies  # the evaluation finds the method's policy by this name
        for profile in PROFILES:
            assert recipe.steps_for(profile) >= 1
    assert recipes["posedp"].paper_rows["I"] == "PoseDP" and recipes["spot"].paper_rows["III"] == "PoseDP w/ MLP"
    assert recipes["posedp"].steps_for("full") == 3000  # the leaderboard's checkpoints


def test_a_third_party_recipe_joins_through_its_entry_point(tmp_path, monkeypatch):
    module = tmp_path / "third_party_recipe.py"
    module.write_text("from insertbench.reproduce.recipes import Recipe, DatasetSpec\n"
                      f"RECIPE = Recipe(method='rpdp', train={TRAIN!r}, steps={{'quick': 5, 'full': 50}},\n"
                      "                dataset=DatasetSpec('pose+rgbd'), paper_rows={'I': 'RPDP', 'IV': 'RPDP w/ PRGF'})\n")
    write_dist_info(tmp_path, "third-party", "1.0", {RECIPE_GROUP: {"rpdp": "third_party_recipe:RECIPE"}})
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    recipes = load_recipes()
    assert recipes["rpdp"].dataset.obs_mode == "pose+rgbd" and "posedp" in recipes
    assert list(select_recipes(("rpdp",))) == ["rpdp"]
    sys.modules.pop("third_party_recipe", None)


def test_a_training_command_gets_its_placeholders_filled():
    recipe = Recipe(method="m", train=TRAIN, steps={"quick": 7})
    assert recipe.train_argv(task="InsertBench/Plug-v1", dataset="insertbench/plug/scripted-v1", steps=7,
                             out="c/Plug.safetensors") == ("train", "x", "--dataset", "insertbench/plug/scripted-v1",
                                                           "--steps", "7", "--out", "c/Plug.safetensors")
    with pytest.raises(ValueError, match="no training steps for profile 'full'"):
        recipe.steps_for("full")


@pytest.mark.parametrize("kwargs, match", [
    (dict(train=("train", "x", "--steps", "{steps}")), "must take {out}"),
    (dict(train=("train", "x", "--steps", "{steps}", "--out", "{out}")), "must take {dataset}"),
    (dict(paper_rows={"I": "PoseDP w/ MLP"}), "no row 'PoseDP w/ MLP' in table 'I'"),
    (dict(paper_rows={"V": "PoseDP"}), "no row"),
])
def test_bad_recipes_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Recipe(**{"method": "m", "train": TRAIN, "steps": {"quick": 1}, **kwargs})


def test_unknown_methods_are_refused():
    with pytest.raises(ValueError, match="no training recipe for act"):
        select_recipes(("posedp", "act"))


def test_a_recipe_without_demonstrations_needs_no_dataset():
    recipe = Recipe(method="sb3", train=("train", "sac", "--task", "{task}", "--steps", "{steps}", "--out", "{out}"),
                    steps={"quick": 1}, dataset=None)
    assert recipe.to_dict()["dataset"] is None and paper_rows("I")  # and it claims no paper row
