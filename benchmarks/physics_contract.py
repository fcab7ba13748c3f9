"""Print the physics validity contract's measurements per task (the numbers the tests in
tests/checks/test_contract.py bound). No pass/fail here.

    python benchmarks/physics_contract.py
"""

from __future__ import annotations

import gymnasium as gym

import insertbench  # noqa: F401
from insertbench.checks import contract
from insertbench.tasks import registered_ids

UM = 1e-6


def main() -> None:
    print("gap: min signed distance of the centred part (um) vs the TaskSpec per-side gap")
    print("entry: 10 N push, tip halfway down the chamfer, arm following at <= 10 mm/s, 2 s, the push checks' hand")
    print("play: +-1 N at the tip, servo frozen, at 0.6/0.8/0.95 d_nom: x and y (um); steady: bore penetration (um)")
    cases = [(i, {}) for i in registered_ids()] + [("InsertBench/MetalPart-v1", {"clearance_mm": c})
                                                   for c in (0.05, -0.005, -0.01)]
    print(f"{'task':34s} {'gap um':>7s} {'measured':>9s} {'depth mm':>9s} {'slip um':>7s} {'impact um':>9s} "
          f"{'bore um':>7s} {'valid':>5s}  {'play x / y (um)':>34s} {'steady':>6s}")
    for env_id, kwargs in cases:
        env = gym.make(env_id, pose_noise="none", **kwargs).unwrapped
        spec = env.task_spec
        label = spec.name if kwargs else env_id
        mid = (spec.chamfer_mm + spec.insertion_depth_mm) / 2 * 1e-3
        measured = contract.clearance_distances(env, contract.aligned(mid)).min() / UM
        # The push checks push with the tests' hand (contract.PUSH_COMPLIANCE: why, its comment).
        pusher = gym.make(env_id, pose_noise="none", compliance=contract.PUSH_COMPLIANCE, **kwargs).unwrapped
        r = contract.push(pusher, contract.aligned(spec.chamfer_mm * 0.5e-3), (0, 0, -10.0), 2.0)
        _, info = pusher.observe()
        bore_um = pusher.monitor.max_bore_penetration_m / UM
        pusher.close()
        play, steady = "-", "-"
        if spec.clearance_mm > 0:
            plays = [[contract.lateral_play(env, f * spec.insertion_depth_mm * 1e-3, axis)
                      for f in contract.LATERAL_PLAY_DEPTH_FRACTIONS] for axis in (0, 1)]
            play = " / ".join(",".join(f"{p.play_m / UM:.2f}" for p in row) for row in plays)
            steady = f"{max(p.steady_penetration_m for row in plays for p in row) / UM:.3f}"
        print(f"{label:34s} {spec.gap_mm * 1e3:7.1f} {measured:9.4f} {r.depth_m[-1] * 1e3:9.4f} "
              f"{info['grasp_offset_mm'] * 1e3:7.1f} {r.max_penetration_m / UM:9.2f} "
              f"{bore_um:7.2f} {str(r.physics_valid):>5s}  {play:>34s} {steady:>6s}")
    print("interference rows: the tip must stop within 0.05 mm below the chamfer's lower edge (0.8 mm)")


if __name__ == "__main__":
    main()
