"""Evaluation harness (docs/harness.md), one module per job:

- ``protocol``: what a policy is (TaskInfo, observations, privileged, reset/act);
- ``executor``: Algorithm 1, relative-pose predictions -> end-effector targets;
- ``loading``: policies by entry point (group ``insertbench.policies``) or import path;
- ``reference``: the reference policies (scripted, blind-push, random);
- ``seeds``: public and salted seed lists;
- ``episode``: one episode as a record, the policy's mistakes as ``policy_error``;
- ``worker`` / ``pool``: episodes in spawned worker processes, deadlines, replacement;
- ``runner``: ``evaluate(EvalConfig)``, resumable;
- ``results``: provenance, asset hash, schema, the append-only log, atomic writes;
- ``summary``: Wilson intervals per task and split;
- ``leaderboard``: checks and rendering; ``cli``: ``insertbench eval`` / ``leaderboard``.
"""
