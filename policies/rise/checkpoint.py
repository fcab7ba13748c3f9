"""RISE-like checkpoints: PoseDP's file layout (safetensors with the JSON document in its
header and beside it, insertbench.policies.posedp.checkpoint) under their own format."""

from __future__ import annotations

from pathlib import Path

from insertbench.policies.posedp import checkpoint as posedp_checkpoint
from insertbench.policies.rise.config import RiseConfig
from insertbench.policies.rise.model import RiseModel
from insertbench.policies.rise.normalizer import RiseNormalizer

FORMAT = "insertbench.rise/1"


def save_checkpoint(path: str | Path, model: RiseModel, normalizer: RiseNormalizer,
                    training: dict | None = None) -> Path:
    return posedp_checkpoint.save_checkpoint(path, model, normalizer, training, format=FORMAT)


def read_document(path: str | Path) -> dict:
    return posedp_checkpoint.read_document(path, FORMAT)


def load_checkpoint(path: str | Path) -> tuple[RiseModel, RiseNormalizer, dict]:
    """-> (model in eval mode, normaliser, the JSON document)."""
    doc = read_document(path)
    model = posedp_checkpoint.load_weights(path, RiseModel(RiseConfig.from_dict(doc["config"])))
    return model, RiseNormalizer.from_dict(doc["normalizer"]), doc
