"""``reproduce(ReproduceConfig)``: demonstrations -> training -> evaluation -> tables, into
one folder, every stage resumable after a kill and none redone once finished.

    DIR/reproduce.json          the run's profile, methods and recipes (a resume must match)
    DIR/datasets/               the demonstrations (MINARI_DATASETS_PATH of every stage)
    DIR/pretrained/             the output of each pre-stage (<name>.safetensors; Recipe.pretrain)
    DIR/checkpoints/<method>/   one checkpoint per task (<Task>.safetensors)
    DIR/results/<method>.json   one results file per method (insertbench eval's)
    (with several training seeds: DIR/checkpoints/<method>/seed<k>/ and
    DIR/results/<method>-seed<k>.json, one per seed, pooled per cell in the tables)
    DIR/tables.md               Tables I-IV, "ours [Wilson 95 %] / paper" (insertbench.reproduce.tables)
    DIR/README.md, DIR/success_vs_clearance.png   the unranked leaderboard view of results/
    DIR/timings.json            wall seconds of every unit of work

Each stage reuses its command's own resumption: ``insertbench demos --resume`` (finished
attempts kept, a finished dataset kept), a pre-stage's output kept once written (a killed
one is rerun), ``insertbench train ... --resume`` (the state of
every 200 steps; a checkpoint already there is never retrained), and ``evaluate`` with
``resume`` (the episode log; a finished results file is returned as it is). Demonstrations
and trainings run as commands on the backend (one CPU each, as many at a time as there are
workers); evaluations run their episodes on it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from gymnasium.envs.registration import parse_env_id

import insertbench
from insertbench.harness import results as results_io
from insertbench.harness.backends import Backend, Command
from insertbench.harness.leaderboard import REPRODUCTION_MANIFEST as MANIFEST
from insertbench.harness.runner import EvalConfig, default_workers, evaluate, make_backend
from insertbench.reproduce.profiles import Profile, unit_name
from insertbench.reproduce.progress import STAGES, WITHOUT_PRETRAIN, Progress, physics_weight
from insertbench.reproduce.recipes import PreStage, Recipe, load_recipes
from insertbench.reproduce.tables import render_tables

TABLES_MD, TIMINGS = "tables.md", "timings.json"
ATTEMPTS_PER_DEMO = 1.2  # the expert's attempts per kept demonstration, for the estimate (failures)


class ReproduceError(RuntimeError):
    pass


@dataclass(frozen=True)
class ReproduceConfig:
    out: Path
    profile: Profile
    methods: tuple[str, ...] = ()  # (): the profile's (Profile.methods; () there: every registered recipe)
    workers: int = field(default_factory=default_workers)
    backend: str = "local"
    address: str | None = None
    resume: bool = False
    progress: bool = True


def task_name(env_id: str) -> str:
    return parse_env_id(env_id)[1]


def manifest_for(config: ReproduceConfig, recipes: dict[str, Recipe]) -> dict:
    demos = {m: None if r.dataset is None else config.profile.demos_for(r.dataset) for m, r in recipes.items()}
    return {"insertbench_version": insertbench.__version__, "profile": config.profile.to_dict(),
            "methods": list(recipes), "recipes": {m: r.to_dict() for m, r in recipes.items()}, "demos": demos}


def select_recipes(methods: tuple[str, ...], available: dict[str, Recipe] | None = None) -> dict[str, Recipe]:
    available = load_recipes() if available is None else available
    if not methods:
        return available
    unknown = [m for m in methods if m not in available]
    if unknown:
        raise ValueError(f"no training recipe for {', '.join(unknown)}; registered: {', '.join(available) or 'none'}")
    return {m: available[m] for m in methods}


def pre_stages(recipes: dict[str, Recipe]) -> dict[str, PreStage]:
    """The pre-stages of ``recipes`` by name, each once (ValueError for two different ones of one name)."""
    out: dict[str, PreStage] = {}
    for recipe in recipes.values():
        pre = recipe.pretrain
        if pre is None:
            continue
        if pre.name in out and out[pre.name] != pre:
            raise ValueError(f"recipe {recipe.method}: its pre-stage {pre.name!r} differs from another recipe's "
                             "of that name (recipes share a pre-stage by naming an equal one)")
        out[pre.name] = pre
    return out


def reproduce(config: ReproduceConfig, recipes: dict[str, Recipe] | None = None) -> Path:
    """Run (or continue) the reproduction; returns the path of tables.md."""
    recipes = select_recipes(config.methods or config.profile.methods, recipes)
    if not recipes:
        raise ValueError("no method to reproduce: no training recipe is registered (entry points insertbench.recipes)")
    if config.profile.steps is None:  # every recipe and pre-stage has this profile's steps
        for owner in (*recipes.values(), *pre_stages(recipes).values()):
            owner.steps_for(config.profile.name)
    fixed = [m for m, r in recipes.items() if not r.takes_seed]
    if len(config.profile.seeds) > 1 and fixed:
        raise ValueError(f"recipe {', '.join(fixed)}: its training command fixes its own seed (no {{seed}}), "
                         f"so it cannot train the seeds {', '.join(map(str, config.profile.seeds))}")
    out = Path(config.out)
    manifest = manifest_for(config, recipes)
    run = _Run(config, recipes, out)
    run.check_commands()  # before the folder is made: a bad recipe leaves nothing to resume
    _open_folder(out, manifest, config.resume)
    backend = make_backend(config.backend, config.workers, config.address)
    try:
        run.demos(backend)
        run.pretrain(backend)
        run.train(backend)
        run.evaluate(backend)
    finally:
        backend.close()
    return run.tables(manifest)


def _open_folder(out: Path, manifest: dict, resume: bool) -> None:
    path = out / MANIFEST
    if path.exists():
        if not resume:
            raise ReproduceError(f"{out} holds a reproduction: continue it with --resume, or choose another --out")
        then = json.loads(path.read_text())
        if then != manifest:
            diff = [k for k in manifest if then.get(k) != manifest[k]]
            raise ReproduceError(f"cannot resume {out}: its {', '.join(diff)} differ from this run's "
                                 "(same profile, methods and recipes, or another --out)")
        return
    if out.exists() and any(out.iterdir()) and not resume:
        raise ReproduceError(f"{out} exists and is not empty: choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    results_io.write_json_atomic(path, manifest)


class _Run:
    def __init__(self, config: ReproduceConfig, recipes: dict[str, Recipe], out: Path):
        self.config, self.recipes, self.out, self.profile = config, recipes, out, config.profile
        self.pre_stages = pre_stages(recipes)
        self.progress = Progress(enabled=config.progress, names=STAGES if self.pre_stages else WITHOUT_PRETRAIN)
        self.datasets = out / "datasets"
        self.env = {"MINARI_DATASETS_PATH": str(self.datasets.resolve())}
        self.timings = self._load_timings()
        p, n_rec = self.profile, len(recipes)
        # (observation mode, demonstrations per task) of each dataset: recipes that agree share it.
        self.dataset_kinds = sorted({(r.dataset.obs_mode, p.demos_for(r.dataset))
                                     for r in recipes.values() if r.dataset is not None})
        self.progress.plan("demos", len(self.dataset_kinds) * len(p.tasks),
                           sum(self._demo_units(t, n) for _, n in self.dataset_kinds for t in p.tasks), config.workers)
        if self.pre_stages:
            self.progress.plan("pretrain", len(self.pre_stages), sum(map(self._steps, self.pre_stages.values())),
                               config.workers)
        n_seeds = len(p.seeds)
        self.progress.plan("train", n_rec * len(p.tasks) * n_seeds,
                           sum(self._steps(r) for r in recipes.values()) * len(p.tasks) * n_seeds, config.workers)
        # A method's evaluation in measured episodes (the tight tiers' cost more: physics_weight).
        self.eval_units = sum(physics_weight("eval", t) for t in p.tasks) * len(p.splits) * p.episodes
        self.progress.plan("eval", n_rec * n_seeds, n_rec * n_seeds * self.eval_units, config.workers)
        self.progress.plan("tables", 1, 0, 1)

    # ------------------------------------------------------------------ stages
    def demos(self, backend: Backend) -> None:
        from insertbench.demos.dataset import saved_with

        commands = []
        for obs, n in self.dataset_kinds:
            for task in self.profile.tasks:
                label = f"{task_name(task)} ({obs}, {n} demos)"
                units = self._demo_units(task, n)
                with _environ(self.env):
                    done = saved_with(self._demo_config(task, obs, n))
                if done:
                    self.progress.skip("demos", label, units)
                    continue
                commands.append((Command(label, ("-m", "insertbench", "demos", "--task", task, "--n", str(n),
                                                 "--obs", obs, "--resume", "--quiet"), env=self.env), units))
        self._run_commands(backend, "demos", commands)

    def pretrain(self, backend: Backend) -> None:
        if not self.pre_stages:
            return
        commands = []
        for pre in self.pre_stages.values():
            out, steps = self.pretrained_path(pre), self._steps(pre)
            label = f"{pre.name} ({steps} steps)"
            if out.exists():
                self.progress.skip("pretrain", label, steps)
                continue
            out.parent.mkdir(parents=True, exist_ok=True)
            commands.append((Command(label, ("-m", "insertbench", *self._pre_argv(pre)), env=self.env), steps))
        self._run_commands(backend, "pretrain", commands)

    def train(self, backend: Backend) -> None:
        commands = []
        for recipe in self.recipes.values():
            for seed in self.profile.seeds:
                for task in self.profile.tasks:
                    out, steps = self.checkpoint_path(recipe, task, seed), self._steps(recipe)
                    label = f"{unit_name(recipe.method, seed, self.profile.seeds)} {task_name(task)} ({steps} steps)"
                    if out.exists():
                        self.progress.skip("train", label, steps)
                        continue
                    out.parent.mkdir(parents=True, exist_ok=True)
                    argv = ("-m", "insertbench", *self._train_argv(recipe, task, seed))
                    commands.append((Command(label, argv, env=self.env), steps))
        self._run_commands(backend, "train", commands)

    def evaluate(self, backend: Backend) -> None:
        p = self.profile
        units = [(recipe, seed, unit_name(recipe.method, seed, p.seeds)) for recipe in self.recipes.values()
                 for seed in p.seeds]
        self.progress.start("eval", ", ".join(label for _, _, label in units))
        for recipe, seed, label in units:
            out, n = self.results_path(recipe.method, seed), self.eval_units
            if out.exists() and not results_io.log_path(out).exists():
                self.progress.skip("eval", label, n)
                continue
            config = EvalConfig(policy=recipe.method, checkpoint=str(self.checkpoint_dir(recipe, seed)),
                                policy_kwargs=dict(recipe.policy_kwargs), tasks=p.tasks, splits=p.splits,
                                episodes=p.episodes, workers=self.config.workers, max_steps=p.max_steps,
                                out=str(out), resume=True, progress=self.config.progress,
                                backend=self.config.backend, address=self.config.address)
            with _environ(self.env), _Timer() as t:
                evaluate(config, backend=backend)
            self._record_timing("eval", label, t.seconds)
            self.progress.done("eval", label, n, t.seconds)
        self.progress.finish("eval")

    def tables(self, manifest: dict) -> Path:
        from insertbench.harness import leaderboard

        self.progress.start("tables")
        docs = {m: [results_io.load(self.results_path(m, s)) for s in self.profile.seeds] for m in self.recipes}
        path = self.out / TABLES_MD
        path.write_text(render_tables(docs, manifest))
        leaderboard.build(self.out / "results", self.out, required_episodes=self.profile.episodes, ranked=False)
        self.progress.finish("tables")
        return path

    # ----------------------------------------------------------------- helpers
    def check_commands(self) -> None:
        """Every pre-stage's and training's command parses as one of the registered packages'
        ``insertbench`` subcommands (insertbench.commands; ReproduceError otherwise): a
        recipe's typo fails here, not after its demonstrations."""
        from insertbench.commands import command_parser

        parser = command_parser()
        argvs = [(f"pre-stage {pre.name}", self._pre_argv(pre)) for pre in self.pre_stages.values()]
        argvs += [(f"recipe {r.method}", self._train_argv(r, self.profile.tasks[0], self.profile.seeds[0]))
                  for r in self.recipes.values()]
        for owner, argv in argvs:
            try:
                parser.parse_args(argv)
            except SystemExit:  # argparse said why on stderr
                raise ReproduceError(f"{owner}: its command does not parse: insertbench {' '.join(argv)}") from None

    def checkpoint_dir(self, recipe: Recipe, seed: int) -> Path:
        folder = self.out / "checkpoints" / recipe.method
        return folder if len(self.profile.seeds) == 1 else folder / f"seed{seed}"

    def results_path(self, method: str, seed: int) -> Path:
        return self.out / "results" / f"{unit_name(method, seed, self.profile.seeds)}.json"

    def pretrained_path(self, pre: PreStage) -> Path:
        return self.out / "pretrained" / f"{pre.name}{pre.output_suffix}"

    def checkpoint_path(self, recipe: Recipe, task: str, seed: int) -> Path:
        return self.checkpoint_dir(recipe, seed) / f"{task_name(task)}{recipe.checkpoint_suffix}"

    def _train_argv(self, recipe: Recipe, task: str, seed: int) -> tuple[str, ...]:
        from insertbench.demos.dataset import dataset_id

        ds = None if recipe.dataset is None else dataset_id(task, recipe.dataset.obs_mode,
                                                            n=self.profile.demos_for(recipe.dataset))
        pretrained = None if recipe.pretrain is None else str(self.pretrained_path(recipe.pretrain))
        return recipe.train_argv(task=task, dataset=ds, steps=self._steps(recipe),
                                 out=str(self.checkpoint_path(recipe, task, seed)), pretrained=pretrained, seed=seed)

    def _pre_argv(self, pre: PreStage) -> tuple[str, ...]:
        return pre.argv(steps=self._steps(pre), out=str(self.pretrained_path(pre)))

    def _steps(self, owner: Recipe | PreStage) -> int:
        return self.profile.steps if self.profile.steps is not None else owner.steps_for(self.profile.name)

    def _demo_units(self, task: str, n: int) -> float:
        """The demonstrations of one dataset of ``task`` in measured attempts."""
        return n * ATTEMPTS_PER_DEMO * physics_weight("demos", task)

    def _demo_config(self, task: str, obs: str, n: int):
        from insertbench.demos.generate import DemoConfig

        return DemoConfig(task, n=n, obs_mode=obs)  # the defaults of `insertbench demos`

    def _run_commands(self, backend: Backend, stage: str, commands: list) -> None:
        self.progress.start(stage, ", ".join(c.label for c, _ in commands[: self.config.workers]) or "nothing to run")
        units = {c: u for c, u in commands}

        def on_done(cmd: Command, result) -> None:
            if result.returncode != 0:
                raise ReproduceError(f"{stage} {cmd.label} failed (exit code {result.returncode}); rerun with "
                                     f"--resume to continue. Its output ends:\n{result.output_tail}")
            self._record_timing(stage, cmd.label, result.seconds)
            self.progress.done(stage, cmd.label, units[cmd], result.seconds)

        if commands:
            backend.run_commands([c for c, _ in commands], on_done)
        self.progress.finish(stage)

    def _load_timings(self) -> dict:
        path = self.out / TIMINGS
        return json.loads(path.read_text()) if path.exists() else {}

    def _record_timing(self, stage: str, item: str, seconds: float) -> None:
        self.timings.setdefault(stage, {})[item] = round(seconds, 1)
        results_io.write_json_atomic(self.out / TIMINGS, self.timings)


class _environ:
    """Set environment variables for a block (the stages' MINARI_DATASETS_PATH)."""

    def __init__(self, values: dict):
        self.values, self.saved = values, {}

    def __enter__(self):
        self.saved = {k: os.environ.get(k) for k in self.values}
        os.environ.update(self.values)

    def __exit__(self, *exc):
        for k, v in self.saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class _Timer:
    def __enter__(self):
        import time

        self._t0 = time.monotonic()
        return self

    def __exit__(self, *exc):
        import time

        self.seconds = time.monotonic() - self._t0
