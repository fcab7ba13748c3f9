"""ACT checkpoints: the weights as safetensors with a JSON document (config, normalisers,
training) embedded and beside it, as PoseDP's (insertbench.policies.posedp.checkpoint)."""

from __future__ import annotations

from pathlib import Path

from insertbench.policies.act.config import ACTConfig
from insertbench.policies.act.model import ACTModel
from insertbench.policies.act.train import ACTNormalizers
from insertbench.policies.posedp.checkpoint import read_document, read_tensors, write_checkpoint

FORMAT = "insertbench.act/1"


def save_act_checkpoint(path: str | Path, model: ACTModel, normalizers: ACTNormalizers,
                        training: dict | None = None) -> Path:
    doc = {"format": FORMAT, "config": model.config.to_dict(), "normalizer": normalizers.to_dict(),
           "training": training or {}}
    return write_checkpoint(path, model.state_dict(), doc)


def load_act_checkpoint(path: str | Path) -> tuple[ACTModel, ACTNormalizers, dict]:
    """-> (model in eval mode, normalisers, the JSON document)."""
    doc = read_document(path, FORMAT)
    model = ACTModel(ACTConfig.from_dict(doc["config"]))
    model.load_state_dict(read_tensors(path), strict=True)
    return model.eval(), ACTNormalizers.from_dict(doc["normalizer"]), doc
