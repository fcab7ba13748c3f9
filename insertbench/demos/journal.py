"""The attempts a demonstration generation has finished, kept on disk so that a killed
``insertbench demos`` continues (``--resume``) instead of starting over.

One file per attempt (``attempt_<k>.pkl``: the ``Attempt`` and, if it goes into the
dataset, its ``Demo``), written to a temporary name and moved into place, so a kill leaves
whole attempts only; ``config.json`` holds the generator's settings, and a journal of other
settings is refused. Attempt k is seeded ``seed + k``, so a resumed generation records
exactly the demonstrations an uninterrupted one would have. The journal is removed once
the dataset is saved.
"""

from __future__ import annotations

import json
import os
import pickle
import shutil
from pathlib import Path

PARTIAL_DIR = ".insertbench-partial"  # under MINARI_DATASETS_PATH, beside the datasets


def journal_path(dataset_id: str) -> Path:
    """Where the journal of the generation of ``dataset_id`` lives."""
    from minari.storage import get_dataset_path

    return get_dataset_path() / PARTIAL_DIR / dataset_id.replace("/", "__")


class AttemptJournal:
    def __init__(self, folder: Path, config) -> None:
        self.folder = Path(folder)
        settings = json.loads(json.dumps(config.to_dict()))
        marker = self.folder / "config.json"
        if marker.exists():
            then = json.loads(marker.read_text())
            if then != settings:
                diff = sorted(k for k in settings if then.get(k) != settings[k])
                raise ValueError(f"the partial generation at {self.folder} was started with other settings "
                                 f"({', '.join(diff)}): delete it, or resume with the same ones")
        else:
            self.folder.mkdir(parents=True, exist_ok=True)
            _write_atomic(marker, json.dumps(settings, indent=1).encode())

    def load(self) -> dict:
        """Attempt index -> (Attempt, Demo or None), for every finished attempt."""
        out = {}
        for path in self.folder.glob("attempt_*.pkl"):
            with open(path, "rb") as f:
                out[int(path.stem.split("_")[1])] = pickle.load(f)
        return out

    def append(self, k: int, attempt, demo) -> None:
        _write_atomic(self.folder / f"attempt_{k:05d}.pkl", pickle.dumps((attempt, demo)))

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
