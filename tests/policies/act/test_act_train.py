"""Training ACT: the samples, seeded reproducibility, resuming, a fit that lowers the loss,
and ``insertbench train act``."""

import numpy as np
import pytest
import torch

from act_helpers import synthetic_demo, tiny_config
from insertbench.cli import main
from insertbench.policies.act.checkpoint import load_act_checkpoint
from insertbench.policies.act.config import ACTTrainConfig
from insertbench.policies.act.data import act_samples
from insertbench.policies.act.policy import make_policy
from insertbench.policies.act.train import train_act
from insertbench.policies.posedp.checkpoint import read_document


def test_samples_chunk_the_next_actions_and_pad_past_the_end():
    demos = [synthetic_demo(12, seed=0), synthetic_demo(7, seed=1)]
    samples = act_samples(demos, tiny_config())
    assert len(samples) == 19 and samples.frames.shape == (19, 2, 96, 128, 3)
    actions, is_pad = samples.chunks(np.array([0, 10, 12, 18]), 5)
    assert np.array_equal(actions[0], demos[0].actions[:5]) and not is_pad[0].any()
    assert is_pad[1].tolist() == [False, False, True, True, True]  # steps 10, 11 of a 12-step demo
    assert np.array_equal(actions[1, 2:], np.repeat(demos[0].actions[-1:], 3, axis=0))
    assert np.array_equal(actions[2], np.r_[demos[1].actions[:5]])  # the second demo's first step
    assert is_pad[3].tolist() == [False, True, True, True, True]
    assert np.array_equal(samples.frames[12, 1], demos[1].observations["wrist_rgb"][0])


def test_demos_without_the_frames_are_refused():
    demo = synthetic_demo(5)
    del demo.observations["wrist_rgb"]
    with pytest.raises(ValueError, match="--obs images"):
        act_samples([demo], tiny_config())
    with pytest.raises(ValueError, match=r"front_rgb must be \(T \+ 1, 96, 128, 3\)"):
        act_samples([synthetic_demo(5, hw=(48, 64))], tiny_config())


def test_training_is_seeded_and_resumes_bit_identically(tmp_path, deterministic_torch):
    demos = [synthetic_demo(20)]
    runs = [train_act(demos, tiny_config(), ACTTrainConfig(steps=3, batch_size=4, seed=s), progress=False)
            for s in (0, 0, 1)]
    params = [torch.cat([p.flatten() for p in r.model.parameters()]) for r in runs]
    assert torch.equal(params[0], params[1]) and not torch.equal(params[0], params[2])
    assert np.array_equal(runs[0].losses, runs[1].losses)
    # A state written after step 2 of 3, continued: the same as the run never stopped.
    state = tmp_path / "act.train-state.pt"
    train_act(demos, tiny_config(), ACTTrainConfig(steps=3, batch_size=4), progress=False, state_path=state,
              save_every=2)
    assert state.exists()
    resumed = train_act(demos, tiny_config(), ACTTrainConfig(steps=3, batch_size=4), progress=False,
                        state_path=state)
    assert torch.equal(torch.cat([p.flatten() for p in resumed.model.parameters()]), params[0])
    assert np.array_equal(resumed.losses, runs[0].losses)


def test_a_short_fit_on_one_demo_lowers_the_loss(images_demo, deterministic_torch):
    result = train_act([images_demo], tiny_config(), ACTTrainConfig(steps=150, batch_size=8, lr=1e-3),
                       progress=False)
    first, last = result.losses[:10].mean(), result.losses[-10:].mean()
    assert last < 0.5 * first, (first, last)


def test_train_act_writes_a_checkpoint_the_factory_loads(images_dataset, images_demo, tmp_path):
    out = tmp_path / "act.safetensors"
    assert main(["train", "act", "--dataset", images_dataset, "--steps", "2", "--batch-size", "2",
                 "--chunk-size", "20", "--out", str(out), "--quiet"]) == 0
    training = read_document(out, "insertbench.act/1")["training"]
    assert (training["steps"], training["n_demos"], training["n_samples"]) == (2, 1, images_demo.n_steps)
    assert training["env_id"] == "InsertBench/MetalPart-0.03mm-v1" and training["kl_weight"] == 10.0
    model, _, _ = load_act_checkpoint(out)
    assert model.config.chunk_size == 20 and model.config.hidden_dim == 128  # the cpu size
    assert make_policy(str(out)).env_id == "InsertBench/MetalPart-0.03mm-v1"
    assert not out.with_suffix(".train-state.pt").exists()


def test_train_act_refuses_a_dataset_without_frames(demo_dataset, tmp_path):
    with pytest.raises(SystemExit, match="--obs images"):
        main(["train", "act", "--dataset", demo_dataset, "--steps", "1", "--out", str(tmp_path / "a.safetensors"),
              "--quiet"])
