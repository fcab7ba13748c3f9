"""The results file: provenance, fingerprints of the tasks, episodes and summary; its JSON
schema; and the append-only episode log that makes a run resumable.

While a run goes, every finished episode is appended to ``<out>.episodes.jsonl`` (one
line, flushed and fsync'd; the first line is the run's header). At the end the full
results are written to a temporary file beside ``<out>`` and moved over it with
``os.replace`` (atomic on POSIX), then the log is removed. A killed run leaves the log,
whose episodes ``--resume`` keeps.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
import os
import platform
import subprocess
from importlib import resources
from pathlib import Path

import numpy as np

import insertbench
from insertbench.harness.summary import summarise

SCHEMA_VERSION = 2  # 2: tasks record physics_hash and pose_noise_scale (tasks v1)
_ROUND_M = 9  # asset geometry is hashed at 1 nm: stable across machines, and the tightest gap is 5 um


class ResultsInvalid(ValueError):
    pass


# ----------------------------------------------------------------------- provenance
def now_iso() -> str:
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def software() -> dict:
    import gymnasium
    import mujoco

    return {"mujoco": mujoco.__version__, "gymnasium": gymnasium.__version__, "numpy": np.__version__,
            "python": platform.python_version()}


def git_state() -> dict:
    """Commit of the checkout the package runs from, if it is one (None when installed
    from a wheel), and whether it had uncommitted changes."""
    root = Path(insertbench.__file__).resolve().parents[1]
    try:
        top = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel"], capture_output=True,
                             text=True, timeout=10, check=True).stdout.strip()
        if Path(top).resolve() != root:  # e.g. a virtual environment inside some other project's checkout
            return {"commit": None, "dirty": None}
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip() != ""
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": commit, "dirty": dirty}


def machine() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    return {"platform": platform.platform(), "cpu": cpu, "cpu_count": os.cpu_count() or 1}


# ---------------------------------------------------------------------- fingerprints
def asset_hash(model) -> str:
    """The first 16 hex digits (64 bits) of a SHA-256 of the compiled geometry of the part
    and the fixture: for every body under ``source`` and ``target`` (themselves included),
    the body's pose in its parent (the roots' poses are set per episode and left out) and
    each geom's type, size, pose, collision flags, margin and gap and, for meshes, vertices
    and faces. Any change of the mating geometry changes it; the robot and the table do not."""
    import mujoco

    h = hashlib.sha256()
    roots = [model.body(name).id for name in ("source", "target")]
    for root in roots:
        subtree = [b for b in range(model.nbody) if _under(model, b, root)]
        for b in subtree:
            h.update(model.body(b).name.encode())
            if b != root:
                h.update(_floats(model.body_pos[b], model.body_quat[b]))
            for g in np.flatnonzero(model.geom_bodyid == b):
                h.update(np.array([model.geom_type[g], model.geom_contype[g], model.geom_conaffinity[g]],
                                  dtype=np.int64).tobytes())
                h.update(_floats(model.geom_size[g], model.geom_pos[g], model.geom_quat[g],
                                 [model.geom_margin[g], model.geom_gap[g]]))
                if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
                    mesh = model.geom_dataid[g]
                    v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
                    f0, nf = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
                    h.update(_floats(model.mesh_vert[v0:v0 + nv]))
                    h.update(np.asarray(model.mesh_face[f0:f0 + nf], dtype=np.int64).tobytes())
    return h.hexdigest()[:16]


def _under(model, body: int, root: int) -> bool:
    while body != root and body != 0:
        body = model.body_parentid[body]
    return body == root


def _floats(*arrays) -> bytes:
    flat = np.concatenate([np.asarray(a, dtype=np.float64).ravel() for a in arrays])
    return (np.round(flat, _ROUND_M) + 0.0).tobytes()  # + 0.0: no negative zeros


def physics_hash(model, settings) -> str:
    """The first 16 hex digits of a SHA-256 of everything that sets how the scene moves and
    touches, besides the mating geometry (``asset_hash``) and the TaskSpec (``spec_hash``):
    the ``PhysicsSettings`` (timestep, substeps, contact parameters, the compliance mode and
    its stiffness table) and, from the compiled model, the solver options (with the
    disable / enable flags where any is set) and every joint's
    stiffness, damping, armature and friction loss, every actuator's gains and every geom's
    friction, contact parameters and margin. A changed compliance table, timestep or
    contact rule changes it."""
    h = hashlib.sha256(json.dumps(dataclasses.asdict(settings), sort_keys=True, default=str).encode())
    o = model.opt
    h.update(_floats([o.timestep, o.impratio, o.tolerance, o.iterations, o.ls_iterations, o.integrator,
                      o.cone, o.solver], model.jnt_stiffness, model.dof_damping, model.dof_armature,
                     model.dof_frictionloss, model.actuator_gainprm, model.actuator_biasprm,
                     model.actuator_dynprm, model.geom_friction, model.geom_solref, model.geom_solimp,
                     model.geom_margin))
    if o.disableflags or o.enableflags:  # hashed only when set: the records of scenes that set none keep their hash
        h.update(_floats([o.disableflags, o.enableflags]))
    return h.hexdigest()[:16]


def task_fingerprints(env_ids) -> dict:
    """Per registered id: TaskSpec hash, asset hash, physics hash, clearance, and the
    registered settings an evaluation runs with (perception profile and its scale, control
    rate)."""
    import gymnasium as gym

    out = {}
    for env_id in env_ids:
        env = gym.make(env_id, disable_env_checker=True)
        out[env_id] = fingerprint(env.unwrapped)
        env.close()
    return out


def fingerprint(base) -> dict:
    """The task record of an ``InsertionEnv`` (``task_fingerprints``), however it was made."""
    return {"spec_hash": base.task_spec.spec_hash(), "asset_hash": asset_hash(base.model),
            "physics_hash": physics_hash(base.model, base.physics),
            "clearance_mm": base.task_spec.clearance_mm, "pose_noise": base.noise_profile.name,
            "pose_noise_scale": base.pose_noise_scale, "control_hz": base.control_hz}


# --------------------------------------------------------------------------- documents
def build_header(*, policy: dict, seeds: dict, settings: dict, tasks: dict) -> dict:
    """Everything in a results file but the episodes and the summary."""
    return {"schema_version": SCHEMA_VERSION, "insertbench_version": insertbench.__version__,
            "git": git_state(), "software": software(), "machine": machine(), "created": now_iso(),
            "policy": policy, "seeds": seeds, "settings": settings, "tasks": tasks}


def episode_order(settings: dict):
    """Sort key of the canonical episode order: task, then split (as the settings list
    them), then index. Completion order never shows in a results file."""
    task_pos = {t: i for i, t in enumerate(settings["tasks"])}
    split_pos = {s: i for i, s in enumerate(settings["splits"])}
    return lambda e: (task_pos[e["env_id"]], split_pos[e["split"]], e["index"])


def finalise(header: dict, episodes: list[dict]) -> dict:
    """The complete results document: header, episodes in canonical order, summary."""
    settings = header["settings"]
    episodes = sorted(episodes, key=episode_order(settings))
    doc = dict(header, finished=now_iso(), episodes=episodes,
               summary=summarise(episodes, settings["tasks"], settings["splits"]))
    validate(doc)
    return doc


# ------------------------------------------------------------------------------ schema
def schema() -> dict:
    return json.loads(resources.files("insertbench.harness").joinpath("results.schema.json").read_text())


def validate(doc: dict) -> None:
    """ResultsInvalid with the first schema violation and where it is, else the first
    contradiction (``contradiction``)."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema())
    error = next(iter(sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))), None)
    if error is not None:
        where = "/".join(str(p) for p in error.absolute_path) or "(top level)"
        raise ResultsInvalid(f"not a valid results file (schema v{SCHEMA_VERSION}) at {where}: {error.message}")
    problem = contradiction(doc)
    if problem is not None:
        raise ResultsInvalid(f"the results contradict themselves: {problem}")


def contradiction(doc: dict) -> str | None:
    """What in a (schema-valid) document cannot be true, or None: a task's clearance other
    than its id's; a success with invalid physics, after the episode's end, or sooner than
    the task's success hold allows (no episode can give these)."""
    from insertbench.tasks import make_spec, registered_ids

    ids = registered_ids()
    specs = {t: make_spec(**ids[t]) for t in doc["tasks"] if t in ids}
    for task, spec in specs.items():
        if doc["tasks"][task]["clearance_mm"] != spec.clearance_mm:
            return (f"tasks/{task}/clearance_mm is {doc['tasks'][task]['clearance_mm']}, but {task} has "
                    f"{spec.clearance_mm:g} mm")
    for i, e in enumerate(doc["episodes"]):
        if not e["success"]:
            continue
        where = f"episodes/{i} ({e['env_id']} {e['split']} #{e['index']}) is a success"
        if not e["physics_valid"]:
            return f"{where} with physics_valid false (a success needs valid physics)"
        if e["success_time_s"] > e["sim_time_s"] + 1e-9:
            return f"{where} at {e['success_time_s']:g} s, after the episode ended at {e['sim_time_s']:g} s"
        spec = specs.get(e["env_id"])
        if spec is not None and e["success_time_s"] < spec.success_hold_s - 1e-6:
            return (f"{where} at {e['success_time_s']:g} s, sooner than the {spec.success_hold_s:g} s the part "
                    "must stay seated")
    return None


# ----------------------------------------------------------------------------- storage
def log_path(out: Path) -> Path:
    return out.with_name(out.name + ".episodes.jsonl")


def _dumps(obj) -> str:
    return json.dumps(obj, allow_nan=False, separators=(",", ":"))


class EpisodeLog:
    """Append-only JSONL: the header, then one fsync'd line per finished episode."""

    def __init__(self, path: Path, header: dict | None):
        """Start a new log with ``header``, or (header None) append to an existing one."""
        self.path = Path(path)
        if header is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._f = open(self.path, "x")
            self._append(header)
        else:
            self._f = open(self.path, "a")

    def _append(self, obj) -> None:
        self._f.write(_dumps(obj) + "\n")
        self._f.flush()
        os.fsync(self._f.fileno())

    def append(self, episode: dict) -> None:
        self._append(episode)

    def close(self) -> None:
        self._f.close()


def read_log(path: Path, repair: bool = True) -> tuple[dict, list[dict]]:
    """(header, episodes) of a log. A last line cut short by a kill is dropped and (with
    ``repair``) cut off the file, so appending continues on a clean line; without it the
    file is only read (a run may be writing that line)."""
    path = Path(path)
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    if repair and end < len(data):
        with open(path, "r+b") as f:
            f.truncate(end)
            f.flush()
            os.fsync(f.fileno())
    lines = data[:end].decode().splitlines()
    if not lines:
        raise ResultsInvalid(f"{path} has no header line")
    header = json.loads(lines[0])
    if header.get("schema_version") != SCHEMA_VERSION:
        raise ResultsInvalid(f"{path} was written with schema v{header.get('schema_version')}, "
                             f"this harness writes v{SCHEMA_VERSION}")
    return header, [json.loads(line) for line in lines[1:]]


def first_records(episodes: list[dict]) -> list[dict]:
    """Each episode's first record in a log, in log order (a resumed run keeps the first;
    a later one of the same task, split and index is a rerun the resume did not need)."""
    first: dict[tuple, dict] = {}
    for e in episodes:
        first.setdefault((e["env_id"], e["split"], e["index"]), e)
    return list(first.values())


def read_run(out: Path) -> tuple[dict, list[dict], bool]:
    """The run of ``out`` as it stands, read only (it may be going on): its header (the
    whole document once it is complete), its finished episodes (the first record of each)
    and whether it is complete. FileNotFoundError where neither ``out`` nor its log exists."""
    log = log_path(out)
    if log.exists():
        header, episodes = read_log(log, repair=False)
        return header, first_records(episodes), False
    doc = load(out)
    return doc, doc["episodes"], True


def write_json_atomic(path: Path, doc: dict) -> None:
    """Write ``doc`` to ``path`` through a temporary file and ``os.replace``: a reader sees
    the old file or the complete new one, never half of it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w") as f:
        f.write(json.dumps(doc, allow_nan=False, indent=1) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    if hasattr(os, "O_DIRECTORY"):  # the rename itself survives a power cut
        fd = os.open(path.parent, os.O_DIRECTORY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def load(path: Path) -> dict:
    with open(path) as f:
        return json.load(f)
