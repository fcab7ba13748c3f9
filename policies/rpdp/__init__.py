"""RPDP: the gated RGBD-augmented pose diffusion policy (Sun et al., Sec. III-B), and its
"RPDP w/ Cat" ablation, built on PoseDP's modules. See docs/policies.md, "RPDP"."""

from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.policy import RPDPPolicy, make_cat_policy, make_policy

__all__ = ["RPDPConfig", "RPDPPolicy", "make_policy", "make_cat_policy"]
