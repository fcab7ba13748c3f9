"""The PRGF gate over an episode (the paper's Fig. 9): run one evaluation episode of a trained
RPDP through the harness's episode loop and read the mean gate W_g of every chunk it
predicted; ``insertbench plot gates`` draws them over time, one panel per task.
"""

from __future__ import annotations

from insertbench.harness.episode import EpisodeJob, run_episode
from insertbench.harness.protocol import make_env


def episode_gates(policy, env_id: str, split: str = "id", index: int = 0, max_steps: int | None = None) -> dict:
    """-> {"time_s": start of each chunk, "gate": its mean gate, "success", "failure_class"}
    for episode ``index`` of ``split`` (the public seeds, as ``insertbench eval``)."""
    env = make_env(env_id, policy)
    try:
        record = run_episode(env, policy, EpisodeJob.of(env_id, split, index),
                             policy.observations, policy.privileged, max_steps=max_steps)
        active = getattr(policy, "active", None) or policy  # a folder of checkpoints: the task's model
        gates = list(active.gates[0])
        if not gates:
            raise ValueError(f"{env_id}: the policy recorded no gate (RPDP w/ Cat has none; pass an RPDP checkpoint)")
        chunk_s = active.executor.n_action_steps / env.unwrapped.control_hz  # streamed execution
    finally:
        env.close()
    return {"time_s": [i * chunk_s for i in range(len(gates))], "gate": gates, "success": record["success"],
            "failure_class": record.get("failure_class")}


def gates_figure(series: dict[str, dict]):
    """One panel per task label: mean gate against time, the outcome in the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(series), 1, figsize=(6.4, 2.2 * len(series)), sharex=True, squeeze=False)
    for ax, (label, s) in zip(axes[:, 0], series.items()):
        ax.plot(s["time_s"], s["gate"], marker=".", lw=1)
        ax.set_ylabel("mean $W_g$")
        outcome = "success" if s["success"] else f"failed ({s['failure_class']})"
        ax.set_title(f"{label}: {outcome}", fontsize=9)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (s), one point per predicted chunk")
    fig.tight_layout()
    return fig
