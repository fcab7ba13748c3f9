"""The harness's subcommands of ``insertbench``: ``eval`` and ``leaderboard``."""

from __future__ import annotations

import argparse
import json

from insertbench.harness.runner import DEFAULT_STEP_TIMEOUT_S, EvalConfig, default_workers
from insertbench.harness.seeds import SALT_ENV, SEED_MODES


def add_parsers(sub) -> None:
    ev = sub.add_parser("eval", help="evaluate a policy: success rates with 95 %% intervals, a results file",
                        description="Run a policy on tasks x splits x episodes in worker processes and print "
                                    "a success table (docs/harness.md).")
    ev.add_argument("--policy", default="scripted",
                    help="entry-point name (group insertbench.policies: scripted, blind-push, random, ...) "
                         "or import path package.module:factory (default: scripted, the privileged expert)")
    ev.add_argument("--checkpoint", default=None, help="file or directory passed to the policy factory (hashed)")
    ev.add_argument("--policy-kwargs", default="{}", type=_json, metavar="JSON",
                    help="keyword arguments for the policy factory, as a JSON object")
    ev.add_argument("--tasks", default="all", help="'all' or comma-separated ids (short ids work: USBC-v1 or USBC)")
    ev.add_argument("--splits", default="id,ood", help="comma-separated subset of train,id,ood (default id,ood)")
    ev.add_argument("--episodes", type=int, default=100, help="episodes per task and split (default 100)")
    ev.add_argument("--workers", type=int, default=default_workers(),
                    help="worker processes (default: one per available core, %(default)s here)")
    ev.add_argument("--batch-size", type=int, default=1, metavar="B",
                    help="episodes each worker runs in lock-step, one batched policy call per step "
                         "(the policy's act_batch; default 1: unbatched)")
    ev.add_argument("--physics-threads", type=int, default=None, metavar="N",
                    help="threads per worker stepping its batch's physics together (results do not depend on "
                         "it; default: the batch size, at most the CPUs per worker)")
    ev.add_argument("--out", default=None, help="results file (JSON); without it nothing is written")
    ev.add_argument("--resume", action="store_true", help="continue the killed or finished run of --out (start it if there is none)")
    ev.add_argument("--status", action="store_true",
                    help="print the success table of --out's run so far, running or not, and how much of it is "
                         "done; runs nothing (the other options are not read)")
    ev.add_argument("--step-timeout", type=float, default=DEFAULT_STEP_TIMEOUT_S, metavar="S",
                    help="seconds one reset()/act() may take before the episode fails (default %(default)g)")
    ev.add_argument("--seeds", choices=SEED_MODES, default="public",
                    help=f"public seed lists, or salted ones (salt from ${SALT_ENV}) for verification")
    ev.add_argument("--max-steps", type=int, default=None,
                    help="stop every episode after this many steps (smoke tests; the leaderboard rejects it)")
    add_backend_arguments(ev)
    ev.add_argument("--quiet", action="store_true", help="no progress bar")
    ev.set_defaults(func=cmd_eval)

    lb = sub.add_parser("leaderboard", help="check leaderboard/results/*.json and render the leaderboard",
                        description="Validate every results file and write README.md and success_vs_clearance.png.")
    lb.add_argument("--results", default="leaderboard/results",
                    help="folder of results files, or the --out folder of `insertbench reproduce` (then an unranked "
                         "view of its results/, written into it)")
    lb.add_argument("--out-dir", default=None,
                    help="where README.md and the PNG go (default: leaderboard, or the reproduction's folder)")
    lb.add_argument("--episodes", type=int, default=None,
                    help="episodes required per task and split (default: the protocol's 100)")
    lb.set_defaults(func=cmd_leaderboard)


def add_backend_arguments(parser) -> None:
    """--backend and --address (insertbench.harness.backends), for eval and reproduce."""
    from insertbench.harness.backends import BACKENDS

    parser.add_argument("--backend", choices=BACKENDS, default="local",
                        help="where episodes run: local worker processes, or Ray actors (pip install "
                             "'insertbench[ray]'; docs/harness.md)")
    parser.add_argument("--address", default=None,
                        help="the Ray cluster to join (ray start --head prints it); default: a local Ray "
                             "instance with --workers CPUs")


def _json(text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise argparse.ArgumentTypeError(f"not JSON ({exc}): {text!r}") from None


def cmd_eval(args) -> int:
    from insertbench.tasks import resolve_tasks
    from insertbench.harness.loading import PolicyNotFound
    from insertbench.harness.pool import HarnessError
    from insertbench.harness.runner import evaluate

    if args.status:
        return _print_status(args.out)
    if not isinstance(args.policy_kwargs, dict):
        raise SystemExit("--policy-kwargs must be a JSON object")
    try:
        config = EvalConfig(policy=args.policy, checkpoint=args.checkpoint, policy_kwargs=args.policy_kwargs,
                            tasks=tuple(resolve_tasks(args.tasks)), splits=tuple(args.splits.split(",")),
                            episodes=args.episodes, workers=args.workers, batch_size=args.batch_size,
                            physics_threads=args.physics_threads, step_timeout_s=args.step_timeout,
                            seeds=args.seeds, max_steps=args.max_steps, out=args.out, resume=args.resume,
                            progress=not args.quiet, backend=args.backend, address=args.address)
        config.validate()
        doc = evaluate(config)
    except (ValueError, PolicyNotFound, FileNotFoundError, ImportError) as exc:
        raise SystemExit(f"insertbench eval: {exc}") from None
    except HarnessError as exc:
        raise SystemExit(f"insertbench eval: {exc}{_kept(args)}") from None
    except KeyboardInterrupt:
        raise SystemExit(f"insertbench eval: interrupted{_kept(args)}") from None
    print(format_table(doc))
    if args.out:
        print(f"results: {args.out}")
    return 0


def _print_status(out: str | None) -> int:
    """``eval --status``: the table of the run of ``out`` from its episode log (read only:
    the run may be going on) or, once it is complete, from the results file."""
    from pathlib import Path

    from insertbench.harness import results
    from insertbench.harness.summary import summarise, time_left

    if out is None:
        raise SystemExit("insertbench eval: --status needs --out, the results file of the run")
    out = Path(out)
    try:
        doc, finished, complete = results.read_run(out)
    except FileNotFoundError:
        raise SystemExit(f"insertbench eval: no run at {out} (neither it nor "
                         f"{results.log_path(out).name} exists)") from None
    if complete:
        print(f"{out}: complete, {len(doc['episodes'])} episodes (commit {doc['git']['commit'][:12]})")
    else:
        settings = doc["settings"]
        total = len(settings["tasks"]) * len(settings["splits"]) * settings["episodes"]
        print(f"{out}: {len(finished)} of {total} episodes finished, not complete (started at commit "
              f"{doc['git']['commit'][:12]}; continue it with --resume)")
        doc = dict(doc, summary=summarise(finished, settings["tasks"], settings["splits"]))
        seconds, started, waiting = time_left(finished, settings)
        if started:
            print(f"at the wall time per episode so far, the started tasks ({', '.join(map(_short, started))}) "
                  f"need about {seconds / 3600:.1f} h more on {settings['workers']} worker(s)"
                  + (f"; not started, no estimate: {', '.join(map(_short, waiting))}" if waiting else ""))
    print(format_table(doc))
    return 0


def _short(env_id: str) -> str:
    return env_id.removeprefix("InsertBench/")


def _kept(args) -> str:
    from pathlib import Path

    from insertbench.harness.results import log_path

    if not args.out or not log_path(Path(args.out)).exists():
        return ""
    return f"\nthe finished episodes are kept in {log_path(Path(args.out))}: continue with the same command and --resume"


def format_table(doc: dict) -> str:
    """The summary of a results document as a fixed-width table."""
    policy = doc["policy"]
    tags = ["privileged" if policy["privileged"] else "observations only", f"{doc['seeds']['mode']} seeds"]
    if doc["settings"].get("batch_size", 1) > 1:
        tags.append(f"batch size {doc['settings']['batch_size']}")
    if policy.get("training") is not None:  # absent in files written before it
        tags.append(f"training seed {policy['training']['seed']}")
    if doc["settings"]["max_steps"] is not None:
        tags.append(f"max {doc['settings']['max_steps']} steps")
    lines = [f"policy {policy['id']} ({', '.join(tags)})",
             f"{'task':34s} {'split':5s} {'success':>9s} {'rate':>5s} {'95% CI':>11s} {'t succ':>7s}  failures"]
    for row in doc["summary"]:
        lo, hi = row["ci95"]
        t = row["mean_success_time_s"]
        fails = ", ".join(f"{c} x{n}" for c, n in row["failures"].items()) or "-"
        lines.append(f"{row['env_id']:34s} {row['split']:5s} {row['successes']:>4d}/{row['episodes']:<4d} "
                     f"{100 * row['success_rate']:4.0f}% [{100 * lo:3.0f}, {100 * hi:3.0f}] "
                     f"{'-' if t is None else f'{t:.1f} s':>7s}  {fails}")
    return "\n".join(lines)


def cmd_leaderboard(args) -> int:
    from insertbench.harness import leaderboard

    from pathlib import Path

    folder = Path(args.results)
    manifest_path = folder / leaderboard.REPRODUCTION_MANIFEST
    if manifest_path.is_file():  # a reproduction: its own episode count, unranked, written beside it
        manifest = json.loads(manifest_path.read_text())
        episodes = args.episodes or manifest["profile"]["episodes"]
        build = dict(results_dir=folder / "results", out_dir=args.out_dir or folder, required_episodes=episodes,
                     ranked=False)
    else:
        build = dict(results_dir=folder, out_dir=args.out_dir or "leaderboard", required_episodes=args.episodes)
    try:
        report = leaderboard.build(**build)
    except (ImportError, FileNotFoundError) as exc:
        raise SystemExit(f"insertbench leaderboard: {exc}") from None
    for v in report.verdicts:
        print(f"{v.status:9s} {v.path.name}: {'; '.join(v.reasons) or 'ok'}")
    print(f"wrote {report.readme} and {report.plot}")
    return 1 if any(v.status == "rejected" for v in report.verdicts) else 0


