"""Colour noise and blur of the RGB crops (insertbench.perception.image_noise) and the env's
``image_noise`` kwarg."""

import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench.perception.image_noise import (DATASHEET_SNR_DB, NO_IMAGE_NOISE, ImageNoiseConfig, apply_image_noise,
                                                gaussian_kernel)


def test_colour_noise_has_the_datasheet_sigma():
    grey = np.full((200, 200, 3), 128, np.uint8)
    noisy = apply_image_noise(grey, np.random.default_rng(0), ImageNoiseConfig(blur_sigma_px=0.0))
    sigma = noisy.astype(float).std()
    assert sigma == pytest.approx(255 / 10 ** (DATASHEET_SNR_DB / 20), rel=0.05)  # 1.01 levels (rounding adds ~3 %)
    assert abs(noisy.astype(float).mean() - 128) < 0.05


def test_blur_spreads_an_edge_and_keeps_the_mean():
    edge = np.zeros((20, 20, 3), np.uint8)
    edge[:, 10:] = 200
    out = apply_image_noise(edge, np.random.default_rng(0), ImageNoiseConfig(colour_sigma=0.0, blur_sigma_px=1.0))
    assert out[0, 9, 0] > 0 and out[0, 10, 0] < 200  # the step is smeared over its neighbours
    assert out[0, 0, 0] == 0 and out[0, 19, 0] == 200  # far from it nothing changes
    assert abs(out.astype(float).mean() - edge.astype(float).mean()) < 0.5
    assert gaussian_kernel(0.5).sum() == pytest.approx(1.0)


def test_blur_scales_with_the_crop_magnification():
    edge = np.zeros((30, 30, 3), np.uint8)
    edge[:, 15:] = 200
    cfg = ImageNoiseConfig(colour_sigma=0.0)
    sharp, wide = (apply_image_noise(edge, np.random.default_rng(0), cfg, s)[0, :, 0] for s in (1.0, 3.0))
    assert np.count_nonzero((wide > 0) & (wide < 200)) > np.count_nonzero((sharp > 0) & (sharp < 200))


def test_noise_is_seeded_off_is_exact_and_bad_input_is_refused():
    img = np.random.default_rng(1).integers(0, 256, (16, 16, 3), dtype=np.uint8)
    a, b = (apply_image_noise(img, np.random.default_rng(7), ImageNoiseConfig()) for _ in range(2))
    assert np.array_equal(a, b) and not np.array_equal(a, img)
    assert np.array_equal(apply_image_noise(img, np.random.default_rng(7), NO_IMAGE_NOISE), img)
    with pytest.raises(ValueError, match="uint8"):
        apply_image_noise(img.astype(float), np.random.default_rng(0), ImageNoiseConfig())
    with pytest.raises(ValueError, match="colour_sigma"):
        ImageNoiseConfig(colour_sigma=-1.0)


def reset(**kwargs):
    env = gym.make("InsertBench/MetalPart-0.08mm-v1", obs_mode="pose+rgbd", pose_noise="none", **kwargs)
    try:
        obs, _ = env.reset(seed=3)
    except Exception as exc:  # no offscreen GL here
        pytest.skip(f"offscreen rendering unavailable ({exc})")
    env.close()
    return obs


def test_env_noises_its_crops_by_default_seeded_by_the_episode():
    clean, noisy, again = reset(image_noise=False), reset(), reset()
    for key in ("rgb", "goal_rgb"):
        assert np.array_equal(noisy[key], again[key])  # the same seed, the same pixels
        diff = np.abs(noisy[key].astype(float) - clean[key])
        # Most pixels move by about the noise's level; edges more (the blur): not a different image.
        assert np.median(diff) <= 2 and 0.5 < diff.mean() < 10
    np.testing.assert_array_equal(noisy["rel_pose"], clean["rel_pose"])  # images never change the poses
    np.testing.assert_array_equal(noisy["goal_crop_box"], clean["goal_crop_box"])
    with pytest.raises(ValueError, match="image_noise"):
        gym.make("InsertBench/MetalPart-0.08mm-v1", image_noise="yes")
