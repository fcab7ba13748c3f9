"""Human-like variability around the privileged scripted expert, seeded per demonstration.

A teleoperating human does not repeat one path at one speed. ``HumanLikeExpert`` wraps
``insertbench.expert.ScriptedExpert`` and, from a generator seeded with the demo's seed,
varies what a human varies (docs/demos.md gives the default ranges):

- **approach path**: the approach passes through a via point off the straight line from
  the start to the hover pose (``ExpertConfig.via_point_mm``);
- **speeds**: per demo, the approach, descent and contact speeds are scaled; within the
  demo the speed ramps up at the start and wobbles slowly (``ScriptedExpert.speed_scale``);
- **pauses**: on the approach the hand stops now and then (the last command is held), and
  it may hesitate once above the hole before going in;
- **tremor**: a small band-limited wobble of the commanded position, fading out as the
  part comes down to the hover pose above the hole;
- **misjudged entry**: in some demos the operator aims beside the hole (by more than the
  chamfer), lands on the fixture's face, and the expert's search (lift back to the hover,
  re-align) corrects it. The expert is shown the hole where the operator believes it is
  until its first search begins; the belief then returns to the truth over ``correct_s``;
- **searching in the bore**: stuck with the tip below the entry plane, the operator
  often keeps pushing and searches: a lateral spiral out and back (``spiral_*``) or a
  tilt-and-straighten (``tilt_*``), instead of the expert's back-off; on the fixture's
  face, the expert's retract. In some demos the operator also searches once on the way in
  without waiting to be stuck (``entry_search_*``): a teleoperator without force feedback
  cannot tell slow progress from a jam, and feels the part in.

Everything random is drawn from ``numpy.random.default_rng([seed, STREAM])`` (the searches
on a stall from ``[seed, STREAM, 1]``, the search on entry from ``[seed, STREAM, 2]``, so a
demo that never searches draws as before), so a seed
gives the same demonstration bit for bit (the env's own draws come from the same seed
through ``env.reset(seed=...)``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from insertbench import se3
from insertbench.expert import ExpertConfig, ScriptedExpert, Search, default_search
from insertbench.tasks import TaskSpec

STREAM = 0x48554D  # "HUM": keeps these draws apart from any other use of the seed


@dataclass(frozen=True)
class HumanLikeConfig:
    """Ranges of the per-demo draws; a (lo, hi) pair is drawn uniformly."""

    approach_speed_factor: tuple[float, float] = (0.6, 1.4)  # x ExpertConfig.approach_speed_mm_s
    descend_speed_factor: tuple[float, float] = (0.7, 1.2)  # x descend_speed_mm_s
    contact_speed_factor: tuple[float, float] = (0.5, 1.0)  # x contact_speed_mm_s
    via_fraction: tuple[float, float] = (0.3, 0.7)  # where along the straight approach the via point sits
    via_offset_mm: tuple[float, float] = (4.0, 15.0)  # how far off that line (perpendicular, random direction)
    via_min_height_mm: float = 10.0  # the via point stays this far above the entry plane
    ramp_s: tuple[float, float] = (0.3, 0.8)  # speed ramps up from 0 over this at the start
    wobble: float = 0.2  # std of the slow speed wobble (fraction of the speed) ...
    wobble_tau_s: float = 0.5  # ... and its correlation time
    pause_rate_hz: float = 0.5  # chance per second of a pause while approaching ...
    pause_s: tuple[float, float] = (0.2, 0.8)  # ... and its length
    hesitate_probability: float = 0.7  # pause once above the hole before going in ...
    hesitate_s: tuple[float, float] = (0.3, 2.0)  # ... this long
    tremor_mm: float = 0.15  # std of the tremor (per axis, target frame) ...
    tremor_tau_s: float = 0.1  # ... its correlation time ...
    tremor_fade_mm: float = 10.0  # ... full this far above the hover height, none at the hover and below
    misjudge_probability: float = 0.3  # chance that a demo aims beside the hole at first ...
    misjudge_beyond_chamfer_mm: tuple[float, float] = (0.3, 1.0)  # ... by chamfer + gap + this
    correct_s: float = 0.5  # the belief returns to the true hole over this once the search begins
    spiral_probability: float = 0.4  # stuck in the bore: chance of a lateral spiral ...
    tilt_probability: float = 0.4  # ... of a tilt-and-straighten (else the expert's back-off)
    spiral_radius_mm: tuple[float, float] = (0.1, 0.4)  # largest radius of the spiral ...
    spiral_turns: tuple[float, float] = (1.0, 3.0)  # ... its turns ...
    spiral_s: tuple[float, float] = (1.0, 2.5)  # ... and its length
    tilt_deg: tuple[float, float] = (0.3, 1.0)  # largest tilt ...
    tilt_s: tuple[float, float] = (0.6, 1.5)  # ... and the length of tilt and straighten
    entry_search_probability: float = 0.5  # chance of one such search on the way in, unprompted by a stall ...
    entry_search_past_chamfer_mm: tuple[float, float] = (0.2, 3.0)  # ... begun this far past the chamfer

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            pair = v if isinstance(v, tuple) else (v,)
            if any(x < 0 for x in pair) or (isinstance(v, tuple) and v[0] > v[1]):
                raise ValueError(f"HumanLikeConfig.{f.name}={v!r}: expected a value >= 0 or a pair lo <= hi")
        for name in ("hesitate_probability", "misjudge_probability", "spiral_probability", "tilt_probability",
                     "entry_search_probability"):
            if getattr(self, name) > 1:
                raise ValueError(f"HumanLikeConfig.{name} must be a probability")
        if self.spiral_probability + self.tilt_probability > 1:
            raise ValueError("HumanLikeConfig: spiral_probability + tilt_probability must be <= 1")


# What each HumanLikeConfig field does, for the table in docs/demos.md (tested against it).
_FIELD_DOCS = {
    "approach_speed_factor": f"approach speed, x the expert's {ExpertConfig().approach_speed_mm_s:g} mm/s",
    "descend_speed_factor": f"descent speed above the slow zone, x {ExpertConfig().descend_speed_mm_s:g} mm/s",
    "contact_speed_factor": f"speed near and in the hole, x {ExpertConfig().contact_speed_mm_s:g} mm/s "
                            "(capped at 1: a faster draw made a 0.01 mm demo physics-invalid)",
    "via_fraction": "via point: where along the straight start-to-hover line",
    "via_offset_mm": "via point: distance off that line (random direction around it)",
    "via_min_height_mm": "via point: at least this high over the entry plane",
    "ramp_s": "speed ramps up from 0 over this at the start",
    "wobble": "slow speed wobble (std, fraction of the speed; clipped to 0.5-1.5)",
    "wobble_tau_s": "its correlation time",
    "pause_rate_hz": "pauses on the approach: chance per second",
    "pause_s": "length of a pause",
    "hesitate_probability": "chance of one hesitation above the hole before going in",
    "hesitate_s": "length of the hesitation",
    "tremor_mm": "tremor of the commanded position (std per axis)",
    "tremor_tau_s": "its correlation time",
    "tremor_fade_mm": "tremor is full this far above the hover pose, none at it and below",
    "misjudge_probability": "chance that a demo first aims beside the hole",
    "misjudge_beyond_chamfer_mm": "how far beside: chamfer + per-side gap + this",
    "correct_s": "the aim returns to the true hole over this once the first search begins",
    "spiral_probability": "stuck with the tip below the entry plane: chance of a lateral spiral",
    "tilt_probability": "... of a tilt-and-straighten (otherwise the expert's back-off or retract)",
    "spiral_radius_mm": "largest radius of the spiral (out and back, pushing on)",
    "spiral_turns": "turns of the spiral",
    "spiral_s": "length of the spiral",
    "tilt_deg": "largest tilt, about a random horizontal axis through the tip",
    "tilt_s": "length of the tilt and the straightening",
    "entry_search_probability": "chance of one in-bore search on the way in, not waiting for a stall (spiral or "
                                "tilt in the ratio of their probabilities, drawn from the same ranges)",
    "entry_search_past_chamfer_mm": "where that search begins: the tip this far below the chamfer",
}


def config_table_markdown(config: HumanLikeConfig = HumanLikeConfig()) -> str:
    """The defaults of ``HumanLikeConfig`` as docs/demos.md carries them."""
    lines = ["| field | default | what |", "|---|---|---|"]
    for f in dataclasses.fields(config):
        v = getattr(config, f.name)
        value = f"{v[0]:g}–{v[1]:g}" if isinstance(v, tuple) else f"{v:g}"
        lines.append(f"| `{f.name}` | {value} | {_FIELD_DOCS[f.name]} |")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class DemoStyle:
    """What one demo drew (stored with the episode)."""

    approach_speed_mm_s: float
    descend_speed_mm_s: float
    contact_speed_mm_s: float
    via_point_mm: tuple[float, float, float]  # target frame
    ramp_s: float
    hesitate_s: float  # 0: no hesitation above the hole
    misjudge_mm: tuple[float, float]  # aimed this far beside the hole (target frame x, y); (0, 0): not misjudged
    entry_search_depth_mm: float = 0.0  # searched once on the way in from this tip depth (kind: the phases); 0: not

    @property
    def misjudged(self) -> bool:
        return any(self.misjudge_mm)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self) | {"misjudged": self.misjudged}


def draw_style(config: HumanLikeConfig, rng: np.random.Generator, start_mm: np.ndarray, spec: TaskSpec,
               expert: ExpertConfig = ExpertConfig()) -> DemoStyle:
    """Draw one demo's style; ``start_mm`` is the part's start position in the target frame."""
    u = lambda pair: float(rng.uniform(*pair))  # noqa: E731
    start = np.asarray(start_mm, dtype=float)
    hover = np.array([0.0, 0.0, expert.hover_mm])
    chord = hover - start
    # A direction perpendicular to the straight approach, uniformly around it.
    axis = chord / np.linalg.norm(chord) if np.linalg.norm(chord) > 1e-9 else np.array([0.0, 0.0, 1.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    phi = rng.uniform(0, 2 * np.pi)
    via = start + u(config.via_fraction) * chord + u(config.via_offset_mm) * (np.cos(phi) * e1 + np.sin(phi) * e2)
    via[2] = max(via[2], config.via_min_height_mm)
    ramp = u(config.ramp_s)
    hesitate = u(config.hesitate_s) if rng.random() < config.hesitate_probability else 0.0
    misjudge = (0.0, 0.0)
    if rng.random() < config.misjudge_probability:
        radius = spec.chamfer_mm + spec.gap_mm + u(config.misjudge_beyond_chamfer_mm)
        angle = rng.uniform(0, 2 * np.pi)
        misjudge = (radius * math.cos(angle), radius * math.sin(angle))
    return DemoStyle(
        approach_speed_mm_s=expert.approach_speed_mm_s * u(config.approach_speed_factor),
        descend_speed_mm_s=expert.descend_speed_mm_s * u(config.descend_speed_factor),
        contact_speed_mm_s=expert.contact_speed_mm_s * u(config.contact_speed_factor),
        via_point_mm=tuple(float(v) for v in via), ramp_s=ramp, hesitate_s=hesitate, misjudge_mm=misjudge,
    )


class HumanLikeExpert:
    """The scripted expert with a human's variability; ``act(info)`` like the expert.

    ``phase`` is the expert's phase behind the last action, or ``"pause"`` while the hand is
    held still; ``retries`` counts the expert's searches; ``style`` is this demo's draw (made
    at the first ``act``, where the start pose is known)."""

    privileged = True

    def __init__(self, control_hz: float, spec: TaskSpec, seed: int, config: HumanLikeConfig = HumanLikeConfig(),
                 expert: ExpertConfig = ExpertConfig()):
        self.dt = 1.0 / control_hz
        self.spec, self.config, self.base = spec, config, expert
        self.rng = np.random.default_rng([int(seed), STREAM])
        self.search_rng = np.random.default_rng([int(seed), STREAM, 1])
        self._entry_search = _draw_entry_search(config, np.random.default_rng([int(seed), STREAM, 2]), spec)
        self.style: DemoStyle | None = None
        self.expert: ScriptedExpert | None = None
        self.phase = "approach"
        self._t = 0.0
        self._pause_left = 0.0
        self._hesitated = False
        self._last_action: np.ndarray | None = None
        self._tremor = np.zeros(3)
        self._wobble = 0.0
        self._correct_since: float | None = None  # when the misjudged belief started to fade

    @property
    def retries(self) -> int:
        return 0 if self.expert is None else self.expert.retries

    def act(self, info: dict) -> np.ndarray:
        cfg, rng = self.config, self.rng
        T_b_t = info["T_base_target"]
        T_t_s = se3.inverse(T_b_t) @ info["T_base_source"]
        if self.style is None:
            entry = self._entry_search
            self.style = dataclasses.replace(draw_style(cfg, rng, T_t_s[:3, 3] * 1e3, self.spec, self.base),
                                             entry_search_depth_mm=0.0 if entry is None else entry[0])
            s = self.style
            self.expert = ScriptedExpert(1.0 / self.dt, dataclasses.replace(
                self.base, approach_speed_mm_s=s.approach_speed_mm_s, descend_speed_mm_s=s.descend_speed_mm_s,
                contact_speed_mm_s=s.contact_speed_mm_s, via_point_mm=s.via_point_mm), self._choose_search)
        self._t += self.dt
        # Slow processes advance every step, paused or not (draws in a fixed order).
        self._wobble = _ou_step(self._wobble, cfg.wobble, cfg.wobble_tau_s, self.dt, rng.standard_normal())
        self._tremor = _ou_step(self._tremor, cfg.tremor_mm, cfg.tremor_tau_s, self.dt, rng.standard_normal(3))
        start_pause = rng.random() < cfg.pause_rate_hz * self.dt

        if self._pause_left > 0 and self._last_action is not None:
            self._pause_left -= self.dt
            self.phase = "pause"
            action = self._last_action
        else:
            ramp = min(1.0, self._t / self.style.ramp_s)
            self.expert.speed_scale = ramp * float(np.clip(1.0 + self._wobble, 0.5, 1.5))
            depth = info["insertion_depth_mm"]
            if self._entry_search is not None and self._entry_search[0] <= depth < \
                    self.spec.insertion_depth_mm - self.base.seated_mm and \
                    self.expert.start_search(self._entry_search[1]):  # waits while the expert backs off etc.
                self._entry_search = None
            action = self.expert.act(dict(info, T_base_target=T_b_t @ self._misjudgment()))
            self.phase = self.expert.phase
            self._last_action = action
            if self.phase == "approach" and start_pause:
                self._pause_left = float(rng.uniform(*cfg.pause_s))
            elif self.phase == "descend" and not self._hesitated:
                self._hesitated = True
                self._pause_left = self.style.hesitate_s
        # Tremor fades out on the way down to the hover: the hand steadies before the hole
        # (the expert's alignment tolerance is tens of micrometres).
        above_hover_mm = T_t_s[2, 3] * 1e3 - self.base.hover_mm
        fade = float(np.clip(above_hover_mm / cfg.tremor_fade_mm, 0.0, 1.0)) if cfg.tremor_fade_mm > 0 else 1.0
        out = action.copy()
        out[:3] += T_b_t[:3, :3] @ (fade * self._tremor * 1e-3)
        return out

    def _choose_search(self, depth_mm: float) -> Search:
        """What the operator does when stuck: in the bore or chamfer, often search on
        pushing (spiral or tilt); on the face, lift and re-aim as the expert does."""
        cfg, rng = self.config, self.search_rng
        draw, direction = rng.random(), float(rng.uniform(0, 2 * np.pi))
        if depth_mm <= 0:
            return default_search(depth_mm, self.expert.config)
        if draw < cfg.spiral_probability:
            return _in_bore_search("spiral", cfg, rng, direction)
        if draw < cfg.spiral_probability + cfg.tilt_probability:
            return _in_bore_search("tilt", cfg, rng, direction)
        return default_search(depth_mm, self.expert.config)

    def _misjudgment(self) -> np.ndarray:
        """Where the operator believes the hole is, relative to where it is."""
        if not self.style.misjudged:
            return np.eye(4)
        if self._correct_since is None and self.expert.retries > 0:
            self._correct_since = self._t
        weight = 1.0
        if self._correct_since is not None:
            weight = max(0.0, 1.0 - (self._t - self._correct_since) / max(self.config.correct_s, 1e-9))
        ox, oy = self.style.misjudge_mm
        return se3.make_pose(None, (weight * ox * 1e-3, weight * oy * 1e-3, 0.0))


def _in_bore_search(kind: str, cfg: HumanLikeConfig, rng: np.random.Generator, direction: float) -> Search:
    """A ``spiral`` or ``tilt`` search with its size and length drawn from ``cfg``'s ranges."""
    u = lambda pair: float(rng.uniform(*pair))  # noqa: E731
    if kind == "spiral":
        return Search("spiral", u(cfg.spiral_s), u(cfg.spiral_radius_mm), u(cfg.spiral_turns), direction)
    return Search("tilt", u(cfg.tilt_s), u(cfg.tilt_deg), 0.0, direction)


def _draw_entry_search(cfg: HumanLikeConfig, rng: np.random.Generator, spec: TaskSpec) -> tuple[float, Search] | None:
    """(tip depth in mm at which it begins, the search) of the demo's search on entry, or None."""
    if rng.random() >= cfg.entry_search_probability:
        return None
    in_bore = cfg.spiral_probability + cfg.tilt_probability
    spiral = rng.random() * in_bore < cfg.spiral_probability if in_bore > 0 else True  # no ratio: a spiral
    depth = spec.chamfer_mm + float(rng.uniform(*cfg.entry_search_past_chamfer_mm))
    return depth, _in_bore_search("spiral" if spiral else "tilt", cfg, rng, float(rng.uniform(0, 2 * np.pi)))


def _ou_step(x, sigma: float, tau_s: float, dt: float, noise):
    """One step of an Ornstein-Uhlenbeck process with stationary std ``sigma``."""
    if tau_s <= 0:  # white
        return sigma * np.asarray(noise)
    rho = math.exp(-dt / tau_s)
    return rho * x + sigma * math.sqrt(1 - rho * rho) * noise
