"""Checkpoints: the (EMA) weights as safetensors, and a JSON document with the model
config, the normaliser's statistics and how the model was trained.

The JSON is stored twice: inside the safetensors header (metadata key ``insertbench``), so
the one file is the whole checkpoint and its hash covers everything, and beside it as
``<name>.json`` for people to read. Loading reads the embedded copy.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import torch
from safetensors import SafetensorError, safe_open
from safetensors.torch import save_file

from insertbench.policies.posedp.config import PoseDPConfig
from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.posedp.normalizer import PoseNormalizer

FORMAT = "insertbench.pose_diffusion/1"


def save_checkpoint(path: str | Path, model: PoseDiffusionModel, normalizer: PoseNormalizer,
                    training: dict | None = None, format: str = FORMAT) -> Path:
    """Write ``path`` (.safetensors) and its ``.json`` twin; returns ``path``. ``format``
    names the kind of model (another policy's checkpoints, insertbench.policies.rise, store
    their own config and normaliser the same way under their own format)."""
    path = Path(path)
    if path.suffix != ".safetensors":
        raise ValueError(f"checkpoint path must end in .safetensors, got {path}")
    doc = {"format": format, "config": model.config.to_dict(), "normalizer": normalizer.to_dict(),
           "training": training or {}}
    text = json.dumps(doc, indent=1, sort_keys=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    tensors = {k: v.detach().contiguous() for k, v in model.state_dict().items()}
    # Written aside and renamed: a run killed while saving leaves no half-written checkpoint
    # (policies/reproduce.sh keeps a checkpoint that exists).
    partial = path.with_name(path.name + ".partial")
    save_file(tensors, str(partial), metadata={"insertbench": text})
    os.replace(partial, path)
    path.with_suffix(".json").write_text(text + "\n")
    return path


def read_document(path: str | Path, format: str = FORMAT) -> dict:
    """The JSON document of a checkpoint (config, normaliser, training) of the kind ``format``."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    try:
        with safe_open(str(path), framework="pt") as f:
            meta = f.metadata() or {}
    except SafetensorError as e:
        raise ValueError(f"{path} is not a safetensors file ({e}): give the FILE.safetensors that "
                         "`insertbench train` writes, or a folder of them") from None
    if "insertbench" not in meta:
        raise ValueError(f"{path} is a safetensors file without an insertbench config: not an insertbench checkpoint")
    doc = json.loads(meta["insertbench"])
    if doc.get("format") != format:
        raise ValueError(f"{path}: checkpoint format {doc.get('format')!r}, expected {format!r}")
    return doc


def load_weights(path: str | Path, model: torch.nn.Module) -> torch.nn.Module:
    """``model`` with the checkpoint's weights (strict: every tensor, no other), in eval mode."""
    with safe_open(str(path), framework="pt") as f:
        state = {k: f.get_tensor(k) for k in f.keys()}
    model.load_state_dict(state, strict=True)
    return model.eval()


def load_checkpoint(path: str | Path) -> tuple[PoseDiffusionModel, PoseNormalizer, dict]:
    """-> (model in eval mode, normaliser, the JSON document)."""
    doc = read_document(path)
    model = load_weights(path, PoseDiffusionModel(PoseDPConfig.from_dict(doc["config"])))
    return model, PoseNormalizer.from_dict(doc["normalizer"]), doc
