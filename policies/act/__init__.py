"""ACT (Zhao et al., 2023, "Learning Fine-Grained Bimanual Manipulation with Low-Cost
Hardware"): action chunking with a CVAE transformer, from the front and wrist cameras and
the reported end-effector pose. See docs/policies.md.

The package imports no torch here: ``insertbench train act`` registers its parser without it
(``insertbench.policies.act.cli``); the policy's factory is ``insertbench.policies.act.policy:make_policy``.
"""
