"""Colour-image sensor noise: a slight optical blur, then per-pixel colour noise, on a uint8
RGB image. One pure function, ``apply_image_noise``, so that every camera of the benchmark
(the front camera's crops here, a wrist camera later) noises its pixels the same way.

The magnitudes (docs/perception.md, "Image noise"):

- colour noise: independent Gaussian per pixel and channel, sigma = 255 / 10^(SNR / 20) in
  8-bit levels, from the signal-to-noise ratio of an OmniVision colour CMOS sensor's
  datasheet (S/N 48 dB: sigma 1.0 level). The RealSense D435's own RGB sensor (OV2740)
  has no public noise figure (its details are under NDA, Intel's support says); the
  datasheet figure is the closest published one, and a lower bound for the D435's smaller
  pixels;
- blur: a Gaussian point-spread function of ``blur_sigma_px`` (0.5) pixels *of the sensor*,
  i.e. a fixed-focus lens and demosaicing smearing an edge over about one pixel. A crop
  rendered larger than the sensor's pixels it covers (``pixel_scale`` > 1: a 60-pixel-wide
  region drawn at 96 pixels) is blurred proportionally more.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DATASHEET_SNR_DB = 48.0  # OmniVision OV7950 colour CMOS, "S/N Ratio 48 dB" (datasheet, key specifications)
BLUR_SIGMA_PX = 0.5


@dataclass(frozen=True)
class ImageNoiseConfig:
    colour_sigma: float = 255.0 / 10 ** (DATASHEET_SNR_DB / 20)  # 8-bit levels, 1.01
    blur_sigma_px: float = BLUR_SIGMA_PX  # in sensor pixels

    def __post_init__(self):
        for name in ("colour_sigma", "blur_sigma_px"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite value >= 0, got {value!r}")

    @property
    def is_off(self) -> bool:
        return self.colour_sigma == 0 and self.blur_sigma_px == 0


NO_IMAGE_NOISE = ImageNoiseConfig(colour_sigma=0.0, blur_sigma_px=0.0)


def gaussian_kernel(sigma: float) -> np.ndarray:
    """Normalised 1-D Gaussian taps out to 3 sigma (at least one tap each side)."""
    radius = max(1, int(np.ceil(3 * sigma)))
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    k = np.exp(-0.5 * (x / sigma) ** 2)
    return k / k.sum()


def blur(image: np.ndarray, sigma: float) -> np.ndarray:
    """Separable Gaussian blur of an (H, W, C) float image, edges replicated."""
    k = gaussian_kernel(sigma).astype(image.dtype)
    r = len(k) // 2
    H, W = image.shape[:2]
    rows = np.pad(image, ((r, r), (0, 0), (0, 0)), mode="edge")
    out = k[0] * rows[:H]
    for i in range(1, len(k)):
        out += k[i] * rows[i:i + H]
    cols = np.pad(out, ((0, 0), (r, r), (0, 0)), mode="edge")
    out = k[0] * cols[:, :W]
    for i in range(1, len(k)):
        out += k[i] * cols[:, i:i + W]
    return out


def apply_image_noise(rgb: np.ndarray, rng: np.random.Generator, config: ImageNoiseConfig,
                      pixel_scale: float = 1.0) -> np.ndarray:
    """(H, W, 3) uint8 -> a new (H, W, 3) uint8: blurred by ``config.blur_sigma_px`` sensor
    pixels (``pixel_scale`` image pixels per sensor pixel), plus colour noise, rounded and
    clipped to [0, 255]. The draws come from ``rng`` only."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"expected an (H, W, 3) uint8 image, got {rgb.shape} {rgb.dtype}")
    if not np.isfinite(pixel_scale) or pixel_scale <= 0:
        raise ValueError(f"pixel_scale must be positive, got {pixel_scale!r}")
    if config.is_off:
        return rgb.copy()
    out = rgb.astype(np.float32)
    if config.blur_sigma_px > 0:
        out = blur(out, config.blur_sigma_px * pixel_scale)
    if config.colour_sigma > 0:
        out += np.float32(config.colour_sigma) * rng.standard_normal(out.shape, dtype=np.float32)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)
