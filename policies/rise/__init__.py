"""A RISE-like baseline (Wang et al., 2024): a diffusion policy over a chunk of absolute
end-effector poses from the front camera's point cloud, with a PointNet++-style encoder
and a transformer over its point tokens. See docs/policies.md ("RISE-like baseline")."""

from insertbench.policies.rise.config import RiseConfig
from insertbench.policies.rise.policy import RisePolicy, make_policy

__all__ = ["RiseConfig", "RisePolicy", "make_policy"]
