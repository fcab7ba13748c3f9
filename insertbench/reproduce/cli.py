"""``insertbench reproduce``: the paper's Tables I-IV from one command (docs/reproduce.md)."""

from __future__ import annotations

import argparse
import dataclasses

from insertbench.harness.runner import default_workers


def add_parsers(sub) -> None:
    from insertbench.harness.cli import add_backend_arguments
    from insertbench.reproduce.profiles import PROFILES

    r = sub.add_parser("reproduce", help="demonstrations, training, evaluation and Tables I-IV for every method "
                                         "with a training recipe (docs/reproduce.md)",
                       description="Run demonstrations -> training -> evaluation -> tables into --out; every "
                                   "stage resumes after a kill (--resume).")
    quick = PROFILES["quick"]
    r.add_argument("--profile", choices=sorted(PROFILES), default="quick",
                   help=f"quick: {len(quick.tasks)} tasks, fewer training steps, {quick.episodes} episodes per "
                        "cell; full: the protocol")
    r.add_argument("--methods", default="",
                   help="comma-separated methods (default: the profile's, quick posedp,spot; full every "
                        "registered recipe)")
    r.add_argument("--tasks", default=None, help="'all' or comma-separated ids instead of the profile's")
    r.add_argument("--out", default="reproduction", help="folder of the run (default %(default)s)")
    r.add_argument("--resume", action="store_true", help="continue the run in --out")
    r.add_argument("--workers", type=int, default=default_workers(),
                   help="parallel trainings / demonstrations / episode workers (default %(default)s)")
    r.add_argument("--demos", type=int, default=None,
                   help="demonstrations per task for every method instead of the profile's and the recipes' own")
    r.add_argument("--steps", type=int, default=None,
                   help="training (and pre-stage) steps for every method instead of the recipes'")
    r.add_argument("--episodes", type=int, default=None, help="episodes per task and split instead of the profile's")
    r.add_argument("--max-steps", type=int, default=None, help="cut every episode (smoke runs only)")
    r.add_argument("--seeds", type=_seeds, default=None,
                   help="comma-separated training seeds: each method trained and evaluated once per seed, the "
                        "seeds' episodes pooled per cell (default: 0)")
    r.add_argument("--list", action="store_true", help="list the registered recipes and profiles, and exit")
    add_backend_arguments(r)
    r.add_argument("--quiet", action="store_true", help="no progress display")
    r.set_defaults(func=cmd_reproduce)


def _seeds(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(s) for s in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated whole numbers, e.g. 0,1,2; got {text!r}") from None


def cmd_reproduce(args) -> int:
    from insertbench.harness.pool import HarnessError
    from insertbench.reproduce.pipeline import ReproduceConfig, ReproduceError, reproduce
    from insertbench.reproduce.profiles import PROFILES
    from insertbench.reproduce.recipes import load_recipes
    from insertbench.tasks import resolve_tasks

    if args.list:
        for method, recipe in load_recipes().items():
            ds = recipe.dataset
            count = "the profile's count" if ds is None or ds.demos is None else f"{ds.demos} per task"
            demos = "none" if ds is None else f"{ds.obs_mode}, {count}"
            pre = "" if recipe.pretrain is None else f"  pre-stage {recipe.pretrain.name} {recipe.pretrain.steps}"
            print(f"{method:10s} steps {recipe.steps}  demos {demos}{pre}  paper rows {recipe.paper_rows}  "
                  f"{recipe.description}")
        for name, p in PROFILES.items():
            print(f"profile {name}: {len(p.tasks)} tasks, {p.demos} demos, {p.episodes} episodes per cell, "
                  f"methods {','.join(p.methods) or 'every recipe'}; {p.note}")
        return 0
    try:
        profile = PROFILES[args.profile]
        changes = {k: v for k, v in (("demos", args.demos), ("steps", args.steps), ("episodes", args.episodes),
                                     ("max_steps", args.max_steps), ("seeds", args.seeds)) if v is not None}
        if args.tasks is not None:
            changes["tasks"] = tuple(resolve_tasks(args.tasks))
        if changes:
            text = {k: ",".join(map(str, v)) if isinstance(v, tuple) else v for k, v in changes.items()}
            note = f"the {profile.name} profile with {', '.join(f'{k} {v}' for k, v in sorted(text.items()))}"
            if args.demos is not None:
                changes["recipe_demos"] = False  # --demos: every method's count
            profile = dataclasses.replace(profile, custom=True, note=note, **changes)
        methods = tuple(m for m in args.methods.split(",") if m)
        tables = reproduce(ReproduceConfig(out=args.out, profile=profile, methods=methods, workers=args.workers,
                                           backend=args.backend, address=args.address, resume=args.resume,
                                           progress=not args.quiet))
    except (ValueError, FileNotFoundError, ImportError, ReproduceError, HarnessError) as exc:
        raise SystemExit(f"insertbench reproduce: {exc}") from None
    except KeyboardInterrupt:
        raise SystemExit(f"insertbench reproduce: interrupted; continue with the same command and --resume") from None
    print(f"tables: {tables}")
    return 0
