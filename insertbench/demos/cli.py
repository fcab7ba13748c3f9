"""``insertbench demos`` (write Minari datasets of scripted demonstrations) and
``insertbench plot demos`` (figures and videos of a dataset).

    insertbench demos --task USBC-v1 --n 10 --obs pose+rgbd --seed 0
    insertbench plot demos insertbench/usbc/scripted-rgbd-v1 --video --episodes 0,1

Heavy imports (minari, h5py, matplotlib, imageio) happen inside the commands, so the core
install's ``insertbench eval`` does not need them.
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path


def add_parsers(sub) -> None:
    """Register ``demos`` and ``plot`` on the ``insertbench`` command's subparsers."""
    from insertbench.demos.demo import DEFAULT_HORIZON
    from insertbench.demos.generate import DEFAULT_CROP_SIZE, DEFAULT_N
    from insertbench.env import OBS_MODES
    from insertbench.tasks import SPLITS

    d = sub.add_parser("demos", help="write Minari datasets of scripted demonstrations (docs/demos.md)")
    d.add_argument("--task", required=True, help="'all', or comma-separated ids, full or without 'InsertBench/'")
    d.add_argument("--n", type=int, default=DEFAULT_N, help="successful demonstrations per task")
    d.add_argument("--obs", default="pose", choices=OBS_MODES, help="observation mode recorded")
    d.add_argument("--crop-size", type=int, default=DEFAULT_CROP_SIZE,
                   help="side of the RGBD crops in px (image modes; RPDP cpu 96, paper 320)")
    d.add_argument("--seed", type=int, default=0, help="seed of the first attempt (attempt k: seed + k)")
    d.add_argument("--split", default="train", choices=SPLITS, help="placement split (the paper's: train)")
    d.add_argument("--noise", default=None, help="pose-noise profile (default: the id's, foundationpose)")
    d.add_argument("--horizon", type=int, default=DEFAULT_HORIZON, help="label horizon h")
    d.add_argument("--plain", action="store_true", help="the scripted expert without human-like variability")
    d.add_argument("--keep-failed", action="store_true", help="keep failed attempts in the dataset")
    d.add_argument("--max-attempts", type=int, default=None, help="give up after this many attempts (default 3 n)")
    d.add_argument("--compression", default="gzip", choices=("gzip", "lzf", "none"), help="HDF5 filter")
    d.add_argument("--id", default=None, help="dataset id instead of the derived one (one task only)")
    d.add_argument("--overwrite", action="store_true", help="replace an existing dataset of that id")
    d.add_argument("--resume", action="store_true",
                   help="continue a killed generation (its finished attempts are kept) and keep the datasets "
                        "already written with the same settings")
    d.add_argument("--quiet", action="store_true", help="no progress bar")
    d.set_defaults(func=cmd_demos)

    plot = sub.add_parser("plot", help="figures of recorded data")
    what = plot.add_subparsers(dest="what", required=True)
    plot.subcommands = what  # where other packages add their figures (``plot gates``: insertbench.policies)
    p = what.add_parser("demos", help="trajectory and post-insertion figures (PNG), videos (mp4) of a dataset")
    p.add_argument("dataset", help="dataset id (under MINARI_DATASETS_PATH), folder or HDF5 file")
    p.add_argument("--out", default="figures", help="output folder")
    p.add_argument("--video", action="store_true", help="also write mp4s of --episodes, replayed and checked")
    p.add_argument("--episodes", default="0", help="comma-separated episode indices for --video")
    p.add_argument("--video-size", default="640x480", help="WIDTHxHEIGHT of the video")
    p.add_argument("--video-every", type=int, default=1, help="render every k-th state (video at 30/k fps)")
    p.add_argument("--shadows", action="store_true", help="render shadows (several times slower on a software GL)")
    p.set_defaults(func=cmd_plot_demos)


def cmd_demos(args) -> int:
    from insertbench.tasks import resolve_tasks
    from insertbench.demos.dataset import free_dataset_id, save_dataset, saved_with
    from insertbench.demos.generate import DemoConfig, generate_demos
    from insertbench.demos.human_like import HumanLikeConfig
    from insertbench.demos.journal import AttemptJournal, journal_path

    tasks = resolve_tasks(args.task)
    if args.id is not None and len(tasks) != 1:
        raise SystemExit("--id names one dataset: give one --task with it")
    if args.resume and args.overwrite:
        raise SystemExit("--resume keeps what exists and --overwrite replaces it: give one of them")
    configs = []
    for task in tasks:  # every argument and dataset id checked before anything is generated
        try:
            cfg = DemoConfig(task, n=args.n, seed=args.seed, split=args.split, obs_mode=args.obs, crop_size=args.crop_size,
                             pose_noise=args.noise, horizon=args.horizon,
                             human_like=None if args.plain else HumanLikeConfig(), keep_failed=args.keep_failed,
                             max_attempts=args.max_attempts)
            if args.resume and saved_with(cfg, args.id):
                print(f"{task}: its dataset exists with these settings: kept")
                continue
            # Resuming, a dataset not kept above is unfinished (a save killed before its metadata): replaced.
            ds_id = free_dataset_id(cfg, args.id, overwrite=args.overwrite or args.resume)
            journal = AttemptJournal(journal_path(ds_id), cfg) if args.resume else None
        except (ValueError, FileExistsError) as e:
            raise SystemExit(str(e)) from None
        configs.append((task, cfg, journal))
    for task, cfg, journal in configs:
        t0 = time.perf_counter()
        with _rendering_hint():
            gen = generate_demos(cfg, progress=not args.quiet, journal=journal)
        wall = time.perf_counter() - t0
        n_ok = sum(a.success for a in gen.attempts)
        if n_ok < cfg.n:
            raise SystemExit(f"{task}: only {n_ok} of {cfg.n} demonstrations succeeded in {len(gen.attempts)} "
                             f"attempts; raise --max-attempts")
        try:
            ds = save_dataset(gen, args.id, compression=args.compression, overwrite=args.overwrite or args.resume)
        except FileExistsError as e:
            raise SystemExit(str(e)) from None
        if journal is not None:
            journal.remove()
        size_mb = sum(f.stat().st_size for f in Path(ds.storage.data_path).rglob("*") if f.is_file()) / 1e6
        fails = ", ".join(f"{a.failure_class} (seed {a.seed})" for a in gen.attempts if not a.success) or "none"
        print(f"{ds.id}: {len(gen.demos)} episodes, {ds.total_steps} steps, {size_mb:.1f} MB at "
              f"{ds.storage.data_path}; {len(gen.attempts)} attempts, failed: {fails}; "
              f"{wall / len(gen.attempts):.2f} s per attempt")
    return 0


def cmd_plot_demos(args) -> int:
    import minari

    from insertbench.demos.dataset import dataset_file, load_demos, load_metadata
    from insertbench.demos.plots import post_insertion_figure, trajectories_figure
    from insertbench.tasks import make_spec, registered_ids

    try:
        path = dataset_file(args.dataset)
    except FileNotFoundError as e:
        raise SystemExit(str(e)) from None
    meta = load_metadata(path)
    demos = load_demos(path)
    if args.video:  # check the video arguments before any work
        size = _size(args.video_size)
        episodes = _indices(args.episodes, len(demos))
        if args.video_every < 1:
            raise SystemExit("--video-every must be >= 1")
    env_id = meta["generator"]["env_id"]
    spec = make_spec(**registered_ids()[env_id])
    slug = meta["dataset_id"].replace("/", "_")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    title = f"{meta['dataset_id']} ({len(demos)} demos, noise {meta['generator']['pose_noise']})"
    written = []
    fig = trajectories_figure(demos, title)
    written.append(out / f"{slug}_trajectories.png")
    fig.savefig(written[-1], dpi=120)
    fig = post_insertion_figure(demos, spec.success_depth_fraction * spec.insertion_depth_mm, title)
    written.append(out / f"{slug}_post_insertion.png")
    fig.savefig(written[-1], dpi=120)
    if args.video:
        from insertbench.demos.replay import ReplayMismatch, captions, replay, write_video

        dataset = minari.MinariDataset(path.parent)
        for i in episodes:
            try:
                with _rendering_hint():
                    frames = replay(dataset, demos[i], size, every=args.video_every, shadows=args.shadows,
                                    label=f"episode {i}", progress=True)
            except ReplayMismatch as e:
                raise SystemExit(str(e)) from None
            written.append(out / f"{slug}_episode{i}.mp4")
            write_video(frames, written[-1], fps=meta["control_hz"] / args.video_every,
                        captions=captions(demos[i], args.video_every))
    for w in written:
        print(w)
    return 0


@contextlib.contextmanager
def _rendering_hint():
    """No OpenGL context (insertbench.gl): the error, which says what to do, as the exit message."""
    from insertbench.gl import RenderingUnavailable

    try:
        yield
    except RenderingUnavailable as e:
        raise SystemExit(str(e)) from None


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise SystemExit(f"--video-size must be WIDTHxHEIGHT, got {text!r}") from None
    if w < 16 or h < 16:
        raise SystemExit("--video-size: at least 16x16")
    return w, h


def _indices(text: str, n: int) -> list[int]:
    try:
        idx = [int(v) for v in text.split(",")]
    except ValueError:
        raise SystemExit(f"--episodes must be comma-separated integers, got {text!r}") from None
    bad = [i for i in idx if not 0 <= i < n]
    if bad:
        raise SystemExit(f"--episodes {bad} out of range: the dataset has {n} episodes (0..{n - 1})")
    return idx

