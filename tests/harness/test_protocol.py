"""The protocol's observation keys are the env's, and policies are checked when built."""

import gymnasium as gym
import pytest

from harness_test_policies import ImageChecker

import insertbench  # noqa: F401
from insertbench.env import OBS_MODES
from insertbench.harness.protocol import check_policy, crop_size_of, env_kwargs_for, make_env, obs_mode_for, training_of
from insertbench.harness.reference import BlindPushPolicy, ScriptedPolicy


@pytest.mark.parametrize("mode", OBS_MODES)
def test_the_chosen_obs_mode_provides_exactly_the_keys_it_is_chosen_for(mode):
    env = gym.make("InsertBench/MetalPart-0.28mm-v1", obs_mode=mode, disable_env_checker=True)
    keys = tuple(env.observation_space.spaces)
    assert obs_mode_for(keys) == mode
    env.close()


def test_smallest_obs_mode_is_picked():
    assert obs_mode_for(()) == "pose"
    assert obs_mode_for(("rel_pose", "wrist_ft")) == "pose"
    assert obs_mode_for(("rel_pose", "goal_rgb")) == "pose+rgbd"
    assert obs_mode_for(("rel_pose", "goal_crop_box")) == "pose+rgbd"
    assert obs_mode_for(("pointcloud",)) == "pose+pointcloud"
    assert obs_mode_for(("depth", "pointcloud")) == "all"
    assert obs_mode_for(("wrist_rgb", "front_rgb", "ee_pose")) == "images"
    assert obs_mode_for(("wrist_depth",)) == "images+depth"
    assert obs_mode_for(("front_rgb", "front_depth")) == "images+depth"
    assert obs_mode_for(("wrist_rgb", "rgb")) == "all"
    assert obs_mode_for(("front_depth", "pointcloud")) == "all"
    with pytest.raises(ValueError, match="unknown observation keys"):
        obs_mode_for(("rel_pose", "T_base_source"))


class _NoAct:
    observations = ()

    def reset(self, task_info):
        pass


class _BadObs(_NoAct):
    observations = "rel_pose"

    def act(self, obs):
        return obs


class _BadPrivilege(_BadObs):
    observations = ()
    privileged = "yes"


class _HalfBatched(_BadPrivilege):
    privileged = False

    def act_batch(self, observations):
        return [self.act(obs) for obs in observations]


class _Trained(_BadPrivilege):
    privileged = False

    def __init__(self, training):
        self.training = training


@pytest.mark.parametrize("policy,match", [(_NoAct(), "lacks act"), (_BadObs(), "tuple of observation keys"),
                                          (_BadPrivilege(), "True or False"),
                                          (_HalfBatched(), "act_batch\\(\\) but not reset_batch"),
                                          (_Trained({"size": "cpu"}), "training seed \\(an int\\)"),
                                          (_Trained({"seed": True}), "training seed \\(an int\\)"),
                                          (_Trained({"seed": 1, "lr": float("nan")}), "must be JSON data")])
def test_policies_that_break_the_protocol_are_refused(policy, match):
    with pytest.raises(TypeError, match=match):
        check_policy(policy)


def test_a_training_record_is_passed_on_as_json_data():
    assert training_of(_Trained({"seed": 2, "steps": (3000,)})) == {"seed": 2, "steps": [3000]}
    assert training_of(_Trained(None)) is None and training_of(_BadObs()) is None


def test_reference_policies_declare_what_they_read():
    assert check_policy(ScriptedPolicy()) == () and ScriptedPolicy.privileged
    assert check_policy(BlindPushPolicy()) == ("ee_pose",) and not BlindPushPolicy.privileged


def test_a_declared_crop_size_is_checked():
    class Crops:
        observations = ("rgb",)

        def __init__(self, crop_size):
            self.crop_size = crop_size

    assert crop_size_of(Crops(128)) == 128 and crop_size_of(Crops(None)) is None
    assert crop_size_of(ScriptedPolicy()) is None
    for bad in (4, 96.0, True):
        with pytest.raises(TypeError, match="crop_size"):
            crop_size_of(Crops(bad))


def test_the_env_is_made_with_the_policys_obs_mode_and_declared_crop():
    assert env_kwargs_for(ScriptedPolicy()) == {"obs_mode": "pose"}
    assert env_kwargs_for(ImageChecker()) == {"obs_mode": "pose+rgbd"}  # no crop declared: the env's default
    assert env_kwargs_for(ImageChecker(64)) == {"obs_mode": "pose+rgbd", "crop_size": 64}
    env = make_env("InsertBench/MetalPart-0.28mm-v1", ImageChecker(64), pose_noise_scale=0.5)
    u = env.unwrapped
    assert (u.obs_mode, u.crop_size, u.pose_noise_scale) == ("pose+rgbd", 64, 0.5)
    assert env.observation_space["rgb"].shape == (64, 64, 3)
    env.close()
    with pytest.raises(ValueError, match="crop_size come from the policy"):
        make_env("InsertBench/MetalPart-0.28mm-v1", ImageChecker(64), crop_size=96)
