"""The recipe registry: the shipped recipes are found through their entry points, fill the
paper's rows they reproduce, train on demonstrations their trainers can read, and their
commands parse on the insertbench command line; a third party's recipe joins with no change
to reproduce, and bad recipes are refused."""

import importlib
import subprocess
import sys

import gymnasium as gym
import pytest

from entry_point_helpers import declared_entry_points, declared_policy_entry_points, write_dist_info
from insertbench.commands import command_parser
from insertbench.harness.paper import paper_rows
from insertbench.reproduce.pipeline import select_recipes
from insertbench.reproduce.profiles import PROFILES
from insertbench.reproduce.recipes import RECIPE_GROUP, DatasetSpec, PreStage, Recipe, load_recipes

TRAIN = ("train", "x", "--dataset", "{dataset}", "--steps", "{steps}", "--out", "{out}")
# The paper's rows each shipped method reproduces (insertbench/harness/paper_tables.json).
PAPER_ROWS = {
    "posedp": {"I": "PoseDP", "II": "PoseDP", "III": "PoseDP w/ DPE", "IV": "PoseDP w/ DPE"},
    "spot": {"I": "SPOT", "II": "SPOT", "III": "PoseDP w/ MLP", "IV": "PoseDP w/ MLP"},
    "rpdp": {"I": "RPDP", "II": "RPDP", "III": "RPDP w/ PRGF", "IV": "RPDP w/ PRGF"},
    "rpdp-cat": {"III": "RPDP w/ Cat", "IV": "RPDP w/ Cat"},
    "act": {"I": "ACT", "II": "ACT"},
    "rise": {"I": "RISE", "II": "RISE"},
}


def test_the_shipped_recipes_are_registered_and_consistent():
    recipes = load_recipes()
    assert set(declared_entry_points()[RECIPE_GROUP]) <= set(recipes)
    assert set(PAPER_ROWS) <= set(recipes)
    policies = declared_policy_entry_points()
    for method, recipe in recipes.items():
        assert method in policies  # the evaluation finds the method's policy by this name
        for profile in PROFILES:
            assert recipe.steps_for(profile) >= 1
            assert recipe.pretrain is None or recipe.pretrain.steps_for(profile) >= 1
    assert {m: recipes[m].paper_rows for m in PAPER_ROWS} == PAPER_ROWS
    # Every paper row has its method: a full run leaves no "(not run)" row.
    claimed = {(t, row) for r in recipes.values() for t, row in r.paper_rows.items()}
    assert claimed >= {(t, row) for t in ("I", "II", "III", "IV") for row in paper_rows(t)}
    assert recipes["posedp"].steps_for("full") == 3000  # the leaderboard's checkpoints
    assert recipes["act"].steps_for("full") == 14000  # `insertbench train act`'s default: ACT's 2000 epochs


def test_the_demonstrations_are_the_papers_and_shared_where_equal():
    recipes = load_recipes()
    specs = {m: (r.dataset.obs_mode, r.dataset.demos) for m, r in recipes.items() if m in PAPER_ROWS}
    assert specs == {"posedp": ("pose", None), "spot": ("pose", None), "rpdp": ("pose+rgbd", None),
                     "rpdp-cat": ("pose+rgbd", None), "act": ("images", 50), "rise": ("pose+pointcloud", 50)}
    for name, profile in PROFILES.items():
        counts = {m: profile.demos_for(recipes[m].dataset) for m in specs}
        assert counts == {"posedp": 10, "spot": 10, "rpdp": 10, "rpdp-cat": 10, "act": 50, "rise": 50}, name
    assert PROFILES["quick"].methods == ("posedp", "spot") and PROFILES["full"].methods == ()


def test_the_recorded_observations_are_what_each_trainer_reads():
    """Demonstrations recorded in a recipe's mode at `insertbench demos`' defaults hold the
    keys, at the shapes, its `cpu`-size trainer reads (policies/*/data.py)."""
    pytest.importorskip("torch")
    from insertbench.policies.act.config import PROPRIO_KEY, ACTConfig
    from insertbench.policies.rise.config import RiseConfig
    from insertbench.policies.rpdp.config import RPDPConfig
    from insertbench.policies.rpdp.data import IMAGE_KEYS

    act, crop = ACTConfig.for_size("cpu"), RPDPConfig.for_size("cpu").crop_size
    needs = {"rpdp": {**dict.fromkeys(IMAGE_KEYS), "rgb": (crop, crop, 3), "depth": (crop, crop)},
             "act": {PROPRIO_KEY: (9,), **{f"{c}_rgb": (*act.image_hw, 3) for c in act.cameras}},
             "rise": {"pointcloud": (RiseConfig.for_size("cpu").n_points, 3)}}
    needs["rpdp-cat"] = needs["rpdp"]
    recipes = load_recipes()
    for method, keys in needs.items():
        env = gym.make("InsertBench/USBC-v1", obs_mode=recipes[method].dataset.obs_mode, disable_env_checker=True)
        space = env.observation_space.spaces
        env.close()
        assert set(keys) <= set(space), method
        assert {k: space[k].shape for k, shape in keys.items() if shape} == {k: s for k, s in keys.items() if s}, method


def test_the_shipped_commands_parse_on_the_command_line():
    parser = command_parser()  # what reproduce checks recipes against
    expected = {"posedp": "cmd_train", "spot": "cmd_train", "rise": "cmd_train", "rpdp": "cmd_train",
                "rpdp-cat": "cmd_train", "act": "cmd_train_act"}
    recipes = load_recipes()
    for method, func in expected.items():
        recipe = recipes[method]
        pre = None if recipe.pretrain is None else "run/pretrained/rgbd-encoder.safetensors"
        argv = recipe.train_argv(task="InsertBench/USBC-v1", dataset="insertbench/usbc/scripted-v1", steps=5,
                                 out="run/checkpoints/USBC.safetensors", pretrained=pre, seed=2)
        args = parser.parse_args(argv)
        assert (args.policy, args.func.__name__, args.steps, args.out) == (method, func, 5, "run/checkpoints/USBC.safetensors")
        assert args.dataset == "insertbench/usbc/scripted-v1" and args.resume and args.threads == 1 and args.seed == 2
        assert getattr(args, "pretrained", None) == pre and not getattr(args, "no_pretrain", False)
    encoder = recipes["rpdp"].pretrain
    assert recipes["rpdp-cat"].pretrain == encoder  # one pre-stage, shared
    args = parser.parse_args(encoder.argv(steps=7, out="run/pretrained/rgbd-encoder.safetensors"))
    assert (args.func.__name__, args.steps, args.out, args.size) == ("cmd_pretrain", 7,
                                                                     "run/pretrained/rgbd-encoder.safetensors", "cpu")


def test_listing_the_recipes_imports_no_torch():
    code = ("import sys; from insertbench.reproduce.recipes import load_recipes; recipes = load_recipes(); "
            "assert len(recipes) >= 6 and 'torch' not in sys.modules, sorted(m for m in sys.modules if 'torch' in m)")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_third_party_recipe_joins_through_its_entry_point(tmp_path, monkeypatch):
    module = tmp_path / "third_party_recipe.py"
    module.write_text("from insertbench.reproduce.recipes import Recipe, DatasetSpec\n"
                      f"RECIPE = Recipe(method='my-rpdp', train={TRAIN!r}, steps={{'quick': 5, 'full': 50}},\n"
                      "                dataset=DatasetSpec('pose+rgbd', demos=20),\n"
                      "                paper_rows={'I': 'RPDP', 'IV': 'RPDP w/ PRGF'})\n")
    write_dist_info(tmp_path, "third-party", "1.0", {RECIPE_GROUP: {"my-rpdp": "third_party_recipe:RECIPE"}})
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    recipes = load_recipes()
    assert recipes["my-rpdp"].dataset == DatasetSpec("pose+rgbd", 20) and "posedp" in recipes
    assert list(select_recipes(("my-rpdp",))) == ["my-rpdp"]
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
    (dict(pretrain=PreStage("enc", ("pretrain", "--steps", "{steps}", "--out", "{out}"), {"quick": 1})),
     "a pre-stage and {pretrained}"),
    (dict(train=(*TRAIN, "--pretrained", "{pretrained}")), "a pre-stage and {pretrained}"),
])
def test_bad_recipes_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Recipe(**{"method": "m", "train": TRAIN, "steps": {"quick": 1}, **kwargs})


@pytest.mark.parametrize("make, match", [
    (lambda: DatasetSpec("pose", demos=0), "demos must be a whole number >= 1"),
    (lambda: DatasetSpec("pose", demos=True), "demos must be a whole number >= 1"),
    (lambda: DatasetSpec("rgb"), "obs_mode must be one of"),
    (lambda: PreStage("enc", ("pretrain", "--steps", "{steps}"), {"quick": 1}), "must take {out} and {steps}"),
    (lambda: PreStage("a/b", ("pretrain", "--steps", "{steps}", "--out", "{out}"), {}), "a name"),
])
def test_bad_datasets_and_pre_stages_are_refused(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_a_pre_stage_output_fills_the_training_command():
    pre = PreStage("enc", ("pretrain", "x", "--steps", "{steps}", "--out", "{out}"), {"quick": 3})
    recipe = Recipe(method="m", train=(*TRAIN, "--pretrained", "{pretrained}"), steps={"quick": 7}, pretrain=pre)
    assert pre.argv(steps=pre.steps_for("quick"), out="p/enc.safetensors") == (
        "pretrain", "x", "--steps", "3", "--out", "p/enc.safetensors")
    argv = recipe.train_argv(task="InsertBench/Plug-v1", dataset="d", steps=7, out="c.safetensors",
                             pretrained="p/enc.safetensors")
    assert argv[-2:] == ("--pretrained", "p/enc.safetensors")
    with pytest.raises(ValueError, match="reads its pre-stage's output"):
        recipe.train_argv(task="InsertBench/Plug-v1", dataset="d", steps=7, out="c.safetensors")
    with pytest.raises(ValueError, match="pre-stage enc has no training steps for profile 'full'"):
        pre.steps_for("full")


def test_unknown_methods_are_refused():
    with pytest.raises(ValueError, match="no training recipe for nope"):
        select_recipes(("posedp", "nope"))


def test_a_recipe_without_demonstrations_needs_no_dataset():
    recipe = Recipe(method="sb3", train=("train", "sac", "--task", "{task}", "--steps", "{steps}", "--out", "{out}"),
                    steps={"quick": 1}, dataset=None)
    assert recipe.to_dict()["dataset"] is None and paper_rows("I")  # and it claims no paper row
