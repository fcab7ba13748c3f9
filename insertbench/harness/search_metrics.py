"""Does a policy search, and does it find the contact region? Per-episode measures of the
part's tip after its first contact with the target, from the true state in ``info``
(analysis quantities for the results file: the policy never sees them).

- **first contact**: the first control step (the reset included) at whose end
  ``info["max_penetration_um"] > 0``, i.e. the first step in one of whose physics substeps
  the contact monitor's ``any_contact`` sensor (part vs. anything of the fixture: face,
  chamfer, bore, seat; insertbench.sim.monitor) found a contact. Its time is that step's
  ``sim_time_s`` (resolution: one control period) and the tip's position is read at the
  end of that step.
- **tip**: the part's body origin (its tip, as the contact monitor and the success rule
  use it) in the target frame: z along the hole axis out of the hole, origin on the axis
  in the entry plane.
- ``contact_offset_mm``: the tip's distance from the hole axis at first contact.
- ``search_path_mm``: the tip's path length after first contact (straight segments between
  the tips at the ends of consecutive control steps).
- ``search_excursion_mm``: the tip's largest lateral displacement after first contact from
  where it was at first contact, in the plane normal to the hole axis.
- ``contact_to_end_s``: simulated time from first contact to success (the harness ends an
  episode at its success) or, without one, to the episode's end.
All are None for an episode whose part never touched the target.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from insertbench import se3

RECORD_FIELDS = ("contact_time_s", "contact_offset_mm", "search_path_mm", "search_excursion_mm", "contact_to_end_s")
NAN = float("nan")


@dataclass(frozen=True)
class SearchState:
    """What the measures need of the episode so far: NaN until the first contact. Flat
    floats only, so that it travels as a tuple (``astuple``) through the worker's shared memory."""

    contact_time_s: float = NAN
    contact_x_mm: float = NAN  # the tip's lateral position at first contact, target frame
    contact_y_mm: float = NAN
    last_x_mm: float = NAN  # the tip at the last step, target frame
    last_y_mm: float = NAN
    last_z_mm: float = NAN
    path_mm: float = 0.0
    excursion_mm: float = 0.0

    @property
    def touched(self) -> bool:
        return not math.isnan(self.contact_time_s)


def advance(state: SearchState, sim_time_s: float, tip_mm, in_contact: bool) -> SearchState:
    """The state after a control step that ended at ``sim_time_s`` with the tip at
    ``tip_mm`` (3,) (target frame), ``in_contact`` whether the part has touched the target
    by then (from the first contact on, only the tip counts)."""
    tip = np.asarray(tip_mm, dtype=np.float64)
    if tip.shape != (3,) or not np.all(np.isfinite(tip)) or not math.isfinite(sim_time_s):
        raise ValueError(f"need a finite time and a finite (3,) tip position, got {sim_time_s!r}, {tip_mm!r}")
    x, y, z = (float(v) for v in tip)
    if not state.touched:
        if not in_contact:
            return state
        return SearchState(contact_time_s=float(sim_time_s), contact_x_mm=x, contact_y_mm=y, last_x_mm=x,
                           last_y_mm=y, last_z_mm=z)
    step = math.dist((x, y, z), (state.last_x_mm, state.last_y_mm, state.last_z_mm))
    lateral = math.hypot(x - state.contact_x_mm, y - state.contact_y_mm)
    return dataclasses.replace(state, last_x_mm=x, last_y_mm=y, last_z_mm=z, path_mm=state.path_mm + step,
                               excursion_mm=max(state.excursion_mm, lateral))


def advance_on(state: SearchState, info: dict) -> SearchState:
    """``advance`` with what an env's ``info`` reports after a step (or reset)."""
    return advance(state, float(info["sim_time_s"]), tip_in_target_mm(info), float(info["max_penetration_um"]) > 0)


def tip_in_target_mm(info: dict) -> np.ndarray:
    """The part's tip (body origin) in the target frame (mm), from the true poses."""
    return (se3.inverse(info["T_base_target"]) @ info["T_base_source"])[:3, 3] * 1e3


def fold(sim_times_s, tips_mm, in_contact) -> SearchState:
    """The state after a whole trajectory: per control step its end time, tip (n, 3) in
    the target frame (mm) and whether the part had touched the target by then."""
    tips = np.asarray(tips_mm, dtype=np.float64)
    if tips.ndim != 2 or len(tips) != len(sim_times_s) or len(tips) != len(in_contact):
        raise ValueError(f"need n times, (n, 3) tips and n contact flags, got {len(sim_times_s)}, {tips.shape}, "
                         f"{len(in_contact)}")
    state = SearchState()
    for t, tip, touched in zip(sim_times_s, tips, in_contact):
        state = advance(state, float(t), tip, bool(touched))
    return state


def measures(state: SearchState, end_time_s: float) -> dict:
    """The record's fields (``RECORD_FIELDS``) for an episode that ended (or succeeded) at
    ``end_time_s``; all None without a contact."""
    if not state.touched:
        return dict.fromkeys(RECORD_FIELDS)
    if end_time_s < state.contact_time_s:
        raise ValueError(f"the episode cannot end at {end_time_s} s, before its first contact at "
                         f"{state.contact_time_s} s")
    return {"contact_time_s": state.contact_time_s,
            "contact_offset_mm": math.hypot(state.contact_x_mm, state.contact_y_mm),
            "search_path_mm": state.path_mm, "search_excursion_mm": state.excursion_mm,
            "contact_to_end_s": end_time_s - state.contact_time_s}


def quartiles(values) -> dict:
    """``n``, ``median``, ``q1``, ``q3`` of the non-None ``values`` (None for an empty set)."""
    x = np.asarray([v for v in values if v is not None], dtype=np.float64)
    if len(x) == 0:
        return {"n": 0, "median": None, "q1": None, "q3": None}
    q1, median, q3 = np.percentile(x, [25, 50, 75])
    return {"n": int(len(x)), "median": float(median), "q1": float(q1), "q3": float(q3)}


def summarise(episodes: list[dict]) -> list[dict]:
    """Per task and split of the episode records (in order of first appearance): how many
    episodes, how many record the measures (files written before them do not), how many
    touched the target, and ``quartiles`` of each measure over those that did."""
    cells: dict[tuple[str, str], list[dict]] = {}
    for e in episodes:
        cells.setdefault((e["env_id"], e["split"]), []).append(e)
    rows = []
    for (env_id, split), group in cells.items():
        recorded = [e for e in group if "contact_time_s" in e]
        rows.append({"env_id": env_id, "split": split, "episodes": len(group), "recorded": len(recorded),
                     "touched": sum(e["contact_time_s"] is not None for e in recorded),
                     **{f: quartiles(e[f] for e in recorded) for f in RECORD_FIELDS[1:]}})
    return rows
