"""Minari datasets of demonstrations: the id rule, writing, and fast loading into ``Demo``s.

Layout (Minari's HDF5 format; docs/demos.md lists every key): per episode
``observations/<obs key>`` (T+1 rows, exactly as the policy saw them), ``actions`` (T),
``rewards`` / ``terminations`` / ``truncations`` (T), and ``infos/`` with T+1 rows each:
``true/<pose key>`` (ground truth), ``labels`` and ``labels_true`` (T+1, h, 9), ``phase``
(codes into ``RECORDED_PHASES``; row t is the phase behind action t, the last row repeats)
and scalars of the env's ``info``. Episode attributes: ``seed``, ``options/split``,
``success``, ``failure_class``, ``n_searches`` and the demo's human-like draws ``style/*``.
The dataset's metadata carries the generator's settings and every attempt under
``"insertbench"``.

minari and h5py (the ``demos`` extra) are imported only where a dataset is written or read.
Minari writes uncompressed HDF5 in small chunks; ``save_dataset`` then rewrites the file,
by default through HDF5's gzip filter in ~1 MB chunks along time (about 5x smaller with
images: the goal crops repeat every step), or contiguous and unfiltered. h5py reads both
transparently, so ``minari.load_dataset`` is unaffected.
"""

from __future__ import annotations

import collections
import dataclasses
import json
import os
import re
import warnings
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np

import insertbench
from insertbench.demos.demo import RECORDED_PHASES, Demo
from insertbench.demos.generate import DEFAULT_CROP_SIZE, DEFAULT_N, Generated, make_env
from insertbench.tasks import registered_ids

ENV_ID_RE = re.compile(r"^InsertBench/(?P<name>[A-Za-z0-9.\-]+?)-v(?P<version>\d+)$")
OBS_SUFFIX = {"pose": "", "pose+rgbd": "-rgbd", "pose+pointcloud": "-pointcloud", "images": "-images",
              "images+depth": "-imagesdepth", "all": "-all"}
METADATA_KEY = "insertbench"
COMPRESSIONS = ("gzip", "lzf", "none")
_MAIN_FILE = "main_data.hdf5"


def dataset_id(env_id: str, obs_mode: str = "pose", pose_noise: str | None = None, split: str = "train",
               n: int = DEFAULT_N, crop_size: int = DEFAULT_CROP_SIZE) -> str:
    """The Minari dataset id of scripted demonstrations of a registered env id.

    ``insertbench/<task>/scripted[-<obs>][-crop<S>][-noise-<profile>][-<split>][-n<n>]-v<version>``:
    ``<task>`` is the id's name lower-cased with ``.`` written ``p`` (Minari ids allow no
    dots), ``<version>`` the env's version; a qualifier appears only where the setting
    differs from the default (obs ``pose``, crops of 96 px in an image mode, the id's
    registered noise profile, split ``train``, 10 demos). ``dataset_id("InsertBench/USBC-v1") == "insertbench/usbc/scripted-v1"``.
    """
    if env_id not in registered_ids():
        raise ValueError(f"unknown env id {env_id!r}; known: {', '.join(registered_ids())}")
    if obs_mode not in OBS_SUFFIX:
        raise ValueError(f"obs_mode must be one of {tuple(OBS_SUFFIX)}, got {obs_mode!r}")
    m = ENV_ID_RE.fullmatch(env_id)
    default_noise = gym.spec(env_id).kwargs["pose_noise"]
    name = "scripted" + OBS_SUFFIX[obs_mode]
    if obs_mode != "pose" and crop_size != DEFAULT_CROP_SIZE:
        name += f"-crop{crop_size}"
    if pose_noise is not None and pose_noise != default_noise:
        name += f"-noise-{pose_noise}"
    if split != "train":
        name += f"-{split}"
    if n != DEFAULT_N:
        name += f"-n{n}"
    task = m["name"].lower().replace(".", "p")
    return f"insertbench/{task}/{name}-v{m['version']}"


def config_dataset_id(cfg) -> str:
    """The id a ``DemoConfig``'s demonstrations are saved under by default."""
    return dataset_id(cfg.env_id, cfg.obs_mode, cfg.noise_profile, cfg.split, cfg.n, cfg.crop_size)


def free_dataset_id(cfg, dataset_id_: str | None = None, overwrite: bool = False) -> str:
    """The id ``cfg``'s demonstrations are saved under (``dataset_id_`` or the derived one);
    FileExistsError if a dataset has it and ``overwrite`` is off (checked before generating)."""
    import minari

    ds_id = dataset_id_ or config_dataset_id(cfg)
    root = minari.storage.get_dataset_path(ds_id)
    if root.exists() and not overwrite:
        raise FileExistsError(f"dataset {ds_id} exists at {root}; pass overwrite=True (--overwrite) to replace it")
    return ds_id


def saved_with(cfg, dataset_id_: str | None = None) -> bool:
    """Whether the dataset ``cfg`` is saved under exists, complete, and was generated with
    ``cfg``'s settings (True), or does not exist or was not finished (False: a save killed
    before its metadata); ValueError if it exists with other settings."""
    import minari

    ds_id = dataset_id_ or config_dataset_id(cfg)  # the crop size included, as free_dataset_id's
    meta = minari.storage.get_dataset_path(ds_id) / "data" / "metadata.json"
    if not meta.is_file() or METADATA_KEY not in json.loads(meta.read_text()):
        return False
    then = load_metadata(ds_id)["generator"]
    if then != json.loads(json.dumps(cfg.to_dict())):
        raise ValueError(f"dataset {ds_id} exists with other generator settings: pass --overwrite to replace it")
    return True


def save_dataset(generated: Generated, dataset_id_: str | None = None, compression: str = "gzip",
                 overwrite: bool = False):
    """Write ``generated`` as a Minari dataset (under ``MINARI_DATASETS_PATH``) and return it."""
    import minari
    from minari.data_collector import EpisodeBuffer

    if compression not in COMPRESSIONS:
        raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
    if not generated.demos:
        raise ValueError(f"no demonstrations to save ({len(generated.attempts)} attempts, all failed)")
    cfg = generated.config
    ds_id = free_dataset_id(cfg, dataset_id_, overwrite)
    if minari.storage.get_dataset_path(ds_id).exists():
        minari.delete_dataset(ds_id)
    buffers = [EpisodeBuffer(id=i, seed=d.seed, options={"split": d.split}, observations=d.observations,
                             actions=d.actions, rewards=d.rewards, terminations=d.terminations,
                             truncations=d.truncations, infos=_episode_infos(d))
               for i, d in enumerate(generated.demos)]
    env = make_env(cfg)
    # recover_environment(eval_env=True): the same env on the in-distribution split.
    eval_spec = dataclasses.replace(env.spec, kwargs={**env.spec.kwargs, "split": "id"})
    with warnings.catch_warnings():
        # No public repository or contact address to cite yet.
        warnings.filterwarnings("ignore", message=".*(code_permalink|author_email).*")
        dataset = minari.create_dataset_from_buffers(
            ds_id, buffers, env=env, eval_env=eval_spec, algorithm_name=_algorithm(cfg), author="InsertBench",
            description=_description(cfg, generated), data_format="hdf5", jpeg_encoding=False,
            requirements=[f"mujoco=={mujoco.__version__}", f"insertbench>={insertbench.__version__}"])
    control_hz = env.unwrapped.control_hz
    env.close()
    dataset.storage.update_episode_metadata([_episode_attrs(d) for d in generated.demos])
    data_path = Path(dataset.storage.data_path)
    _rewrite(data_path / _MAIN_FILE, compression)
    dataset.storage.update_metadata({"dataset_size": dataset.storage.get_size(),
                                     METADATA_KEY: _dataset_metadata(generated, compression, control_hz)})
    return minari.load_dataset(ds_id)


def dataset_file(ref: str | os.PathLike) -> Path:
    """The HDF5 file of a dataset given by id, by its folder or by the file itself."""
    p = Path(ref)
    if p.is_file():
        return p
    for cand in (p / "data" / _MAIN_FILE, p / _MAIN_FILE):
        if cand.is_file():
            return cand
    from minari.dataset.minari_dataset import parse_dataset_id
    from minari.storage import get_dataset_path

    try:
        parse_dataset_id(str(ref))
    except ValueError:
        raise FileNotFoundError(f"{str(ref)!r} is neither a dataset file or folder nor a Minari dataset id") from None
    path = get_dataset_path(str(ref)) / "data" / _MAIN_FILE
    if not path.is_file():
        raise FileNotFoundError(f"no dataset {ref} at {path.parent.parent} (MINARI_DATASETS_PATH="
                                f"{os.environ.get('MINARI_DATASETS_PATH', 'unset: ~/.minari/datasets')}); "
                                f"make it with `insertbench demos --task ...`")
    return path


def load_metadata(ref: str | os.PathLike) -> dict:
    """The generator's settings and attempts stored with a dataset."""
    meta = json.loads((dataset_file(ref).parent / "metadata.json").read_text())
    if METADATA_KEY not in meta:
        raise ValueError(f"{ref}: not an insertbench demonstration dataset (no {METADATA_KEY!r} metadata)")
    return meta[METADATA_KEY] | {"dataset_id": meta["dataset_id"]}


def load_demos(ref: str | os.PathLike) -> list[Demo]:
    """Every episode of a dataset (id, folder or file) as ``Demo``s, read straight from the
    HDF5 file into numpy (no per-step Python)."""
    import h5py

    path = dataset_file(ref)
    phases = np.array(RECORDED_PHASES)
    demos = []
    with h5py.File(path, "r") as f:
        names = sorted((k for k in f if k.startswith("episode_")), key=lambda k: int(k.split("_")[1]))
        for name in names:
            g = f[name]
            infos = g["infos"]
            attrs = dict(g.attrs)
            truth = {k: infos["true"][k][()] for k in infos["true"]}
            n = len(g["actions"])
            demos.append(Demo(
                seed=int(attrs["seed"]),
                observations={k: g["observations"][k][()] for k in g["observations"]},
                actions=g["actions"][()],
                rel_pose_true=truth["rel_pose"],
                labels=infos["labels"][:n],
                labels_true=infos["labels_true"][:n],
                truth=truth,
                phase=phases[infos["phase"][:n]],
                rewards=g["rewards"][()], terminations=g["terminations"][()], truncations=g["truncations"][()],
                info={k: infos[k][()] for k in infos if isinstance(infos[k], h5py.Dataset)
                      and k not in ("labels", "labels_true", "phase")},
                split=str(attrs["options/split"]),
                success=bool(attrs["success"]),
                failure_class=str(attrs["failure_class"]) or None,
                n_searches=int(attrs["n_searches"]),
                style=_style_from_attrs(attrs),
            ))
    return demos


# ---------------------------------------------------------------------------- internals
def _episode_infos(d: Demo) -> dict:
    from insertbench.demos.demo import future_labels

    codes = np.array([RECORDED_PHASES.index(p) for p in d.phase] + [RECORDED_PHASES.index(d.phase[-1])], np.int8)
    return {
        "true": d.truth,
        # T+1 rows like every info (the last state's label repeats the last pose).
        "labels": future_labels(d.observations["rel_pose"], d.horizon),
        "labels_true": future_labels(d.rel_pose_true, d.horizon),
        "phase": codes,
    } | d.info


def _episode_attrs(d: Demo) -> dict:
    attrs = {"success": d.success, "failure_class": d.failure_class or "", "n_searches": d.n_searches}
    for k, v in d.style.items():
        attrs[f"style/{k}"] = np.asarray(v)
    return attrs


def _style_from_attrs(attrs: dict) -> dict:
    out = {}
    for k, v in attrs.items():
        if k.startswith("style/"):
            v = np.asarray(v)
            out[k[len("style/"):]] = v.item() if v.ndim == 0 else tuple(v.tolist())
    return out


def _algorithm(cfg) -> str:
    return "insertbench.demos.HumanLikeExpert" if cfg.human_like is not None else "insertbench.expert.ScriptedExpert"


def _description(cfg, generated: Generated) -> str:
    return (f"{len(generated.demos)} scripted demonstrations of {cfg.env_id} (split {cfg.split}, obs {cfg.obs_mode}, "
            f"pose noise {cfg.noise_profile}) by the privileged expert"
            f"{' with human-like variability' if cfg.human_like is not None else ''}; {generated.n_failed} failed "
            f"attempt(s) {'kept' if cfg.keep_failed else 'dropped'}. Labels: observed rel_pose at t+1..t+{cfg.horizon}.")


def _dataset_metadata(generated: Generated, compression: str, control_hz: float) -> dict:
    cfg = generated.config
    fails = collections.Counter(a.failure_class for a in generated.attempts if not a.success)
    return {
        "generator": cfg.to_dict(),
        "control_hz": control_hz,
        "phases": list(RECORDED_PHASES),
        "n_attempts": len(generated.attempts),
        "n_failed": generated.n_failed,
        "failure_classes": dict(sorted(fails.items())),
        "attempts": [{"seed": a.seed, "success": a.success, "failure_class": a.failure_class, "n_steps": a.n_steps,
                      "n_searches": a.n_searches} for a in generated.attempts],
        "compression": compression,
        "insertbench_version": insertbench.__version__,
    }


def _rewrite(path: Path, compression: str) -> None:
    """Rewrite Minari's file: every array contiguous (``none``) or in ~1 MB chunks along time
    through the filter. Minari's own small chunks read slower than either."""
    import h5py

    tmp = path.with_name(path.name + ".tmp")
    with h5py.File(path, "r") as src, h5py.File(tmp, "w", track_order=True) as dst:
        _copy_group(src, dst, compression)
    os.replace(tmp, path)


def _copy_group(src, dst, compression: str) -> None:
    dst.attrs.update(src.attrs)
    for name, item in src.items():
        if hasattr(item, "keys"):  # a group
            _copy_group(item, dst.create_group(name, track_order=True), compression)
            continue
        data = item[()]
        if np.ndim(data) == 0 or compression == "none":
            dst.create_dataset(name, data=data)
            continue
        # Chunks of about 1 MB along time; small arrays are not worth a filter.
        rows = int(np.clip(2**20 // max(data[0].nbytes, 1), 1, len(data)))
        kw = dict(compression=compression, shuffle=True) if data.nbytes >= 4096 else {}
        if compression == "gzip" and kw:
            kw["compression_opts"] = 4
        dst.create_dataset(name, data=data, chunks=(rows, *data.shape[1:]), maxshape=(None, *data.shape[1:]), **kw)
