"""RPDP checkpoints: PoseDP's file layout (insertbench.policies.posedp.checkpoint: weights as
safetensors, the JSON document in the header and beside it), with RPDP's config, the camera
intrinsics the crops are back-projected with, and the **goal crop**: the seated last frame
of a training demonstration, stored as two tensors (``goal.rgb``, ``goal.depth``) and its
crop intrinsics and target position in the document. The goal travels with the weights,
so an evaluation needs nothing the env renders from the true target.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from insertbench.policies.posedp.checkpoint import read_document, read_tensors, write_checkpoint
from insertbench.policies.posedp.normalizer import PoseNormalizer
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.model import RPDPModel
from insertbench.policies.rpdp.rgbd import Frame

FORMAT = "insertbench.rpdp/1"



def save_checkpoint(path: str | Path, model: RPDPModel, normalizer: PoseNormalizer, K_full: np.ndarray,
                    goal: Frame, training: dict | None = None) -> Path:
    doc = {"format": FORMAT, "config": model.rpdp_config.to_dict(), "normalizer": normalizer.to_dict(),
           "camera_K": np.asarray(K_full, float).tolist(),
           "goal": {"K_crop": np.asarray(goal.K_crop, float).tolist(), "target_c": np.asarray(goal.target_c).tolist()},
           "training": training or {}}
    tensors = {**model.state_dict(), "goal.rgb": torch.as_tensor(np.ascontiguousarray(goal.rgb)),
               "goal.depth": torch.as_tensor(np.ascontiguousarray(goal.depth, dtype=np.float32))}
    return write_checkpoint(path, tensors, doc)


def load_checkpoint(path: str | Path) -> tuple[RPDPModel, PoseNormalizer, np.ndarray, Frame, dict]:
    """-> (model in eval mode, normaliser, the camera's K, the stored goal frame, the document)."""
    doc = read_document(path, FORMAT)
    tensors = read_tensors(path)
    goal = Frame(tensors.pop("goal.rgb").numpy(), tensors.pop("goal.depth").numpy(),
                 np.asarray(doc["goal"]["K_crop"]), np.asarray(doc["goal"]["target_c"]))
    model = RPDPModel(RPDPConfig.from_dict(doc["config"]))
    model.load_state_dict(tensors, strict=True)
    return model.eval(), PoseNormalizer.from_dict(doc["normalizer"]), np.asarray(doc["camera_K"]), goal, doc
