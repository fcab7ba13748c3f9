"""ACT checkpoints: the weights as safetensors with a JSON document (config, normalisers,
training) embedded and beside it, PoseDP's format (insertbench.policies.posedp.checkpoint)
under the name ``insertbench.act/1``."""

from __future__ import annotations

from pathlib import Path

from insertbench.policies.act.config import ACTConfig
from insertbench.policies.act.model import ACTModel
from insertbench.policies.act.train import ACTNormalizers
from insertbench.policies.posedp.checkpoint import load_weights, read_document, save_checkpoint

FORMAT = "insertbench.act/1"


def save_act_checkpoint(path: str | Path, model: ACTModel, normalizers: ACTNormalizers,
                        training: dict | None = None) -> Path:
    return save_checkpoint(path, model, normalizers, training, format=FORMAT)


def load_act_checkpoint(path: str | Path) -> tuple[ACTModel, ACTNormalizers, dict]:
    """-> (model in eval mode, normalisers, the JSON document)."""
    doc = read_document(path, FORMAT)
    model = load_weights(path, ACTModel(ACTConfig.from_dict(doc["config"])))
    return model, ACTNormalizers.from_dict(doc["normalizer"]), doc
