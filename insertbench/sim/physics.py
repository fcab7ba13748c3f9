"""Physics settings that make a 0.01 mm clearance honest in MuJoCo.

Why each number (measured on MuJoCo 4.0.1, see docs/physics.md):
- mating contacts ``solref = (timeconst, 1)``, critically damped, with the time constant
  by the per-side gap: 1 ms, 0.5 ms where the gap is under 50 um, 0.125 ms where it is
  under 20 um (contact transients and steady penetration scale with it, and no success may
  pass through a wall deeper than the gap, docs/physics.md; at 0.5 ms a part twisted in a
  15 um gap went up to 29 um into the walls);
- timestep a quarter of that time constant (0.25 / 0.125 / 0.03125 ms): MuJoCo clamps the
  time constant at two timesteps, its stability floor, and at that floor a part wedged in
  the bore rattles in the grip and spins about its axis at the integrator's Nyquist rate,
  its corners tens of micrometres into the walls (docs/physics.md, Tasks v1 constants);
- ``solimp = (0.999, 0.999, 0.001, 0.5, 2)``: impedance 0.999 from zero penetration on, so
  the constraint is nearly hard and steady penetration stays sub-micrometre;
- Newton solver, tolerance 1e-10, elliptic cones with impratio 10 (less in-hand slip),
  implicitfast integration (stable joint damping), zero margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from insertbench.sim.compliance import DEFAULT_MODE, MODES, Compliance, resolve_compliance
from insertbench.tasks import TaskSpec


COARSE_TIMECONST_S = 1e-3
TIGHT_GAP_MM, TIGHT_TIMECONST_S = 0.05, 0.5e-3  # per-side gap below 50 um (and interference fits)
TIGHTEST_GAP_MM, TIGHTEST_TIMECONST_S = 0.02, 0.125e-3  # a gap of under 20 um (MetalPart 0.03 and 0.01 mm)
STEPS_PER_TIMECONST = 4  # physics steps per contact time constant (MuJoCo's floor: 2)


@dataclass(frozen=True)
class PhysicsSettings:
    timestep_s: float
    n_substeps: int  # physics steps per control step
    mating_solref: tuple[float, float]
    mating_solimp: tuple[float, float, float, float, float] = (0.999, 0.999, 0.001, 0.5, 2.0)
    grip_force_n: float = 40.0  # total closing force; F/2 per finger
    ccd_tolerance: float = 1e-10
    compliance: Compliance = MODES[DEFAULT_MODE]  # servos, wrist module, pads (sim/compliance.py)

    @property
    def control_dt_s(self) -> float:
        return self.timestep_s * self.n_substeps

    @classmethod
    def for_task(cls, spec: TaskSpec, control_hz: float = 30.0, max_timestep_s: float | None = None,
                 compliance: str | Compliance = DEFAULT_MODE):
        """Settings for ``spec`` with an integer number of substeps per control period and the
        stiffness table of ``compliance`` (a mode name or a Compliance). ``max_timestep_s`` may
        lower the task's timestep, never raise it: the physics contract (docs/physics.md) is
        measured at the default."""
        if isinstance(control_hz, bool) or not 0 < control_hz < math.inf:
            raise ValueError(f"control_hz must be positive and finite, got {control_hz!r}")
        default = default_max_timestep_s(spec)
        if max_timestep_s is None:
            max_timestep_s = default
        if isinstance(max_timestep_s, bool) or not 0 < max_timestep_s <= default:
            raise ValueError(f"max_timestep_s must lie in (0, {default:g}] s for {spec.name} (the timestep its "
                             f"physics contract holds at, or finer), got {max_timestep_s!r}")
        n = math.ceil(1.0 / (control_hz * max_timestep_s) - 1e-9)
        dt = 1.0 / (control_hz * n)
        # The contact's stiffness is the task's, whatever the step: a finer step only
        # integrates the same contact more finely.
        return cls(timestep_s=dt, n_substeps=n, mating_solref=(contact_timeconst_s(spec), 1.0),
                   compliance=resolve_compliance(compliance))


def contact_timeconst_s(spec: TaskSpec) -> float:
    """The mating contacts' time constant of ``spec`` by its per-side gap (module doc).
    Interference fits take the tight fits': they never enter the bore."""
    gap = spec.gap_mm
    if 0 < gap < TIGHTEST_GAP_MM:
        return TIGHTEST_TIMECONST_S
    return TIGHT_TIMECONST_S if gap < TIGHT_GAP_MM else COARSE_TIMECONST_S


def default_max_timestep_s(spec: TaskSpec) -> float:
    """The timestep bound of ``spec``: ``STEPS_PER_TIMECONST`` steps per contact time constant."""
    return contact_timeconst_s(spec) / STEPS_PER_TIMECONST
