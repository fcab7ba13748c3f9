"""Privileged scripted expert: reads the true transforms from ``info`` and acts through the
env's action space only (absolute tool-centre-point targets).

Phases, each commanding a desired source pose T_t^s (target frame) that is turned into an
end-effector command through the grasp as it is *now* (``T_s^e`` from the true poses, so
in-hand slip is followed):

1. ``approach``: straight to a hover pose ``hover_mm`` above the entry, aligned with the
   hole (no tilt, yaw matched), at most ``approach_speed_mm_s`` / ``turn_speed_deg_s``;
2. ``align``: hold the hover until the lateral error and the tilt are below their
   tolerances (the tilt must be gone before the bore: two-point wedging sets in above
   clearance ratio / friction, about 0.1 deg at 0.01 mm);
3. ``descend``: down the hole axis at ``descend_speed_mm_s`` (<= 20 mm/s), at
   ``contact_speed_mm_s`` over the last ``slow_zone_mm`` above the entry and below it,
   to ``push_mm`` below the seat. The command never leads the part's actual height by
   more than ``max_lead_mm``: the servos' finite stiffness turns that lead into a bounded
   push instead of a force that grows while the part is held up.
4. Search on a stall (no progress for ``stall_s`` while more than ``seated_mm`` above the
   seat): a part held up at the entry (landed beside the chamfer) is lifted back to the
   hover and re-aligned (``retract``); a part jammed inside the bore is backed off by
   ``backoff_mm`` and pushed again (``backoff``), with the grasp re-read after backing off:
   the grasp is frozen at the touch (below), and a part turned in the grip since (a
   chamfer landing does it) would otherwise be held at the two-point tilt it wedged at.
   A ``choose_search`` given to the
   expert may pick instead a search that keeps pushing (``Search``): a lateral
   ``spiral`` or a ``tilt``-and-straighten, as the human-like demonstrator does;
   ``start_search`` begins one unprompted (its search on entry).

``phase`` names the phase that chose the last action (one of ``PHASES``; the search phases
are ``SEARCH_PHASES``) and ``retries`` counts the searches begun, so recorded demonstrations
show where the expert searched. ``ExpertConfig.via_point_mm`` routes the approach through a
point first, and ``speed_scale`` scales every commanded speed (insertbench.demos.human_like
varies both to make demonstrations human-like).

A slowly integrating correction cancels the arm's execution error (servo sag and lag: the
joints trail a moving target by damping / kp, 0.08-0.17 s; repeatability error): in free
space the command is offset by the integral of the part's pose error; in contact, where
the bore sets the part's pose, by the integral of the hand's error from where the frozen
grasp says it should be, laterally and in rotation (keeping the compliance module
undeflected instead of pressing the part into a wall).

The logic reads a ``Percept`` (target, part and hand poses, depth): ``act(info)`` builds it
from the truth; ``PoseServo`` is the same logic on estimates (``Percept.from_observation``),
not privileged, holding its correction in contact (its doc says why).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from insertbench import se3

RETREAT_SEARCHES = ("retract", "backoff")  # searches that lift the part
IN_BORE_SEARCHES = ("spiral", "tilt")  # searches that keep pushing and move it laterally or in tilt
SEARCH_PHASES = RETREAT_SEARCHES + IN_BORE_SEARCHES
PHASES = ("approach", "align", "descend") + SEARCH_PHASES
SEATED_MM = 0.1  # this close to the seat a part is down (aligned parts seat within 1 um of d_nom)


@dataclass(frozen=True)
class ExpertConfig:
    hover_mm: float = 4.0
    approach_speed_mm_s: float = 60.0
    turn_speed_deg_s: float = 30.0
    descend_speed_mm_s: float = 10.0
    contact_speed_mm_s: float = 3.0
    slow_zone_mm: float = 1.5
    push_mm: float = 1.5  # command this far below the seat
    max_lead_mm: float = 1.5
    lateral_tolerance_mm: float = 0.02
    tilt_tolerance_deg: float = 0.03
    align_timeout_s: float = 1.0  # descend anyway after this long hovering (the servo rarely settles within tolerance)
    integral_gain: float = 0.3  # fraction of the current error added to the offset per step
    contact_gain: float = 0.1  # the same for the hand's error while in contact
    max_offset_mm: float = 3.0
    stall_s: float = 0.7  # no depth progress for this long is a stall ...
    stall_progress_mm: float = 0.02  # ... (progress = deeper by this much)
    seated_mm: float = SEATED_MM  # this close to the seat the part is down: no stall, keep pushing
    entered_mm: float = 1.0  # stalled shallower than this: retract and re-align; deeper: back off
    backoff_mm: float = 0.5
    max_retries: int = 6
    via_point_mm: tuple[float, float, float] | None = None  # approach through this point (target frame) first


@dataclass(frozen=True)
class Search:
    """One search, begun on a stall. ``retract`` and ``backoff`` need nothing else; the
    in-bore searches keep pushing down while the commanded part pose moves out and back
    over ``duration_s`` (envelope sin(pi t / T), so they start and end on the hole axis):

    - ``spiral``: laterally, radius up to ``size`` (mm), ``turns`` turns from the angle
      ``direction_rad`` (target frame);
    - ``tilt``: tilt-and-straighten, up to ``size`` (deg) about the horizontal axis at
      ``direction_rad``."""

    kind: str
    duration_s: float = 0.0
    size: float = 0.0
    turns: float = 0.0
    direction_rad: float = 0.0

    def __post_init__(self):
        if self.kind not in SEARCH_PHASES:
            raise ValueError(f"search kind must be one of {SEARCH_PHASES}, got {self.kind!r}")
        if self.kind in IN_BORE_SEARCHES and not (self.duration_s > 0 and self.size >= 0):
            raise ValueError(f"an in-bore search needs a positive duration and a size >= 0, got {self}")

    def offset(self, t: float) -> np.ndarray:
        """T_t^s offset of the commanded part pose ``t`` s into the search (about the tip)."""
        envelope = np.sin(np.pi * min(t / self.duration_s, 1.0))
        if self.kind == "spiral":
            angle = self.direction_rad + 2 * np.pi * self.turns * t / self.duration_s
            r = self.size * 1e-3 * envelope
            return se3.make_pose(np.eye(3), (r * np.cos(angle), r * np.sin(angle), 0.0))
        axis = np.array([np.cos(self.direction_rad), np.sin(self.direction_rad), 0.0])
        return se3.make_pose(se3.exp_so3(np.deg2rad(self.size) * envelope * axis), np.zeros(3))


def default_search(depth_mm: float, config: "ExpertConfig") -> Search:
    """The expert's own choice on a stall: lift back to the hover if held up at the entry,
    back off if jammed in the bore."""
    return Search("retract" if depth_mm < config.entered_mm else "backoff")


@dataclass(frozen=True)
class Percept:
    """What the expert's logic reads in one step (base frame T_b^x, mm for depths): from
    the env's ``info`` (the truth, ``from_info``) or from the observation keys of a
    relative-pose policy (``from_observation``, insertbench.harness.reference's
    ``pose-servo``)."""

    T_base_target: np.ndarray
    T_base_source: np.ndarray
    T_base_ee: np.ndarray
    depth_mm: float  # the part's tip below the entry plane
    depth_goal_mm: float  # d_nom: entry plane to seat

    @classmethod
    def from_info(cls, info: dict) -> "Percept":
        return cls(info["T_base_target"], info["T_base_source"], info["T_base_ee"], info["insertion_depth_mm"],
                   info["insertion_depth_goal_mm"])

    @classmethod
    def from_observation(cls, obs: dict, depth_goal_mm: float) -> "Percept":
        """The same from ``rel_pose``, ``source_pose``, ``target_pose``, ``ee_pose`` and
        ``T_base_camera`` (estimates, calibration, encoders) and the task's seat depth."""
        T_b_c = np.asarray(obs["T_base_camera"], dtype=float).reshape(4, 4)
        return cls(T_b_c @ se3.pose9_to_pose(obs["target_pose"]), T_b_c @ se3.pose9_to_pose(obs["source_pose"]),
                   se3.pose9_to_pose(obs["ee_pose"]), -float(obs["rel_pose"][2]) * 1e3, float(depth_goal_mm))


class ScriptedExpert:
    """Privileged expert; ``act(info)`` returns the env action (position + R6D)."""

    privileged = True
    retake_grasp_on_backoff = True  # on a stall in the bore, re-read the grasp from the true poses

    def __init__(self, control_hz: float, config: ExpertConfig = ExpertConfig(), choose_search=None):
        """``choose_search(depth_mm) -> Search`` picks the search on a stall (default:
        ``default_search``; the human-like demonstrator also searches in the bore)."""
        self.dt = 1.0 / control_hz
        self.config = config
        self.choose_search = choose_search or (lambda depth_mm: default_search(depth_mm, config))
        self.reset()

    def reset(self) -> None:
        self.phase = "approach"
        self._T_t_s_cmd: np.ndarray | None = None  # desired source pose being tracked
        self._offset_p = np.zeros(3)  # integral correction, target frame (m)
        self._offset_r = np.zeros(3)  # integral correction, target frame (rad)
        self._hover_time = 0.0
        self._T_s_e: np.ndarray | None = None
        self._best_depth = -np.inf  # deepest depth so far in this descent ...
        self._since_progress = 0.0  # ... and how long ago it was last improved on
        self._backoff_left = 0.0
        self.retries = 0  # searches begun (any of SEARCH_PHASES)
        self._search: Search | None = None  # the in-bore search under way ...
        self._search_t = 0.0  # ... and how long it has been going
        self.speed_scale = 1.0  # multiplies every commanded speed; may change between steps
        self._via = None if self.config.via_point_mm is None else np.asarray(self.config.via_point_mm) * 1e-3

    def act(self, info: dict) -> np.ndarray:
        return self.act_on(Percept.from_info(info))

    def act_on(self, p: Percept) -> np.ndarray:
        """The env action for what ``p`` shows."""
        cfg = self.config
        T_b_t, T_b_s, T_b_e = p.T_base_target, p.T_base_source, p.T_base_ee
        T_t_s = se3.inverse(T_b_t) @ T_b_s
        touching = p.depth_mm > -0.05
        if not touching or self._T_s_e is None:
            # Follow the grasp while free; once the part touches, the bore holds it and
            # any in-hand rotation is the grip yielding: chasing it would wind the hand up.
            self._T_s_e = se3.inverse(T_b_s) @ T_b_e
        T_s_e = self._T_s_e
        if self._T_t_s_cmd is None:
            self._T_t_s_cmd = T_t_s.copy()
        hover = se3.make_pose(np.eye(3), (0.0, 0.0, cfg.hover_mm * 1e-3))
        seat_z = -p.depth_goal_mm * 1e-3 - cfg.push_mm * 1e-3

        scale = self.speed_scale
        if self.phase == "approach":
            goal = hover if self._via is None else se3.make_pose(np.eye(3), self._via)
            self._T_t_s_cmd = _step_towards(self._T_t_s_cmd, goal, scale * cfg.approach_speed_mm_s * 1e-3 * self.dt,
                                            scale * np.deg2rad(cfg.turn_speed_deg_s) * self.dt)
            if np.allclose(self._T_t_s_cmd, goal, atol=1e-12):
                if self._via is None:
                    self.phase = "align"
                self._via = None  # via point passed: on to the hover
        elif self.phase == "align":
            self._hover_time += self.dt
            lateral_ok = np.linalg.norm(T_t_s[:2, 3]) < cfg.lateral_tolerance_mm * 1e-3
            tilt_ok = np.rad2deg(se3.angle_between_z_axes(np.eye(3), T_t_s[:3, :3])) < cfg.tilt_tolerance_deg
            if (lateral_ok and tilt_ok) or self._hover_time > cfg.align_timeout_s:
                self.phase = "descend"
        elif self.phase == "retract":  # back up to the hover, then align again
            self._T_t_s_cmd = _step_towards(self._T_t_s_cmd, hover, scale * cfg.descend_speed_mm_s * 1e-3 * self.dt, 1.0)
            if np.allclose(self._T_t_s_cmd, hover, atol=1e-12):
                self.phase, self._hover_time = "align", 0.0
        else:  # descend, back off a little and push again, or search in the bore
            depth = p.depth_mm
            if depth > self._best_depth + cfg.stall_progress_mm:
                self._best_depth, self._since_progress = depth, 0.0
            elif touching and depth < p.depth_goal_mm - cfg.seated_mm:  # seated is not stuck
                self._since_progress += self.dt
            if self._since_progress > cfg.stall_s and self.retries < cfg.max_retries and self._search is None:
                self.retries += 1
                self._since_progress, self._best_depth = 0.0, -np.inf
                search = self.choose_search(depth)
                if search.kind == "retract":
                    self.phase = "retract"
                elif search.kind == "backoff":
                    self._backoff_left = 0.3
                else:
                    self._search, self._search_t, self.phase = search, 0.0, search.kind
            if self._backoff_left > 0:  # lift a little, then push again
                self._backoff_left -= self.dt
                self.phase = "backoff" if self._backoff_left > 0 else "descend"
                if self.phase == "descend" and self.retake_grasp_on_backoff:
                    # The grasp frozen at the touch misses any in-hand turn since (a chamfer
                    # landing turns the part in the grip): read it again, so the upright
                    # command straightens the part instead of holding it at the two-point
                    # tilt it wedged at. Read once the push is off: under the push the pads'
                    # elastic pivot would be read as grasp and the part turned past upright.
                    self._T_s_e = T_s_e = se3.inverse(T_b_s) @ T_b_e
                z = T_t_s[2, 3] + cfg.backoff_mm * 1e-3
            else:
                slow = T_t_s[2, 3] < cfg.slow_zone_mm * 1e-3
                speed = scale * (cfg.contact_speed_mm_s if slow else cfg.descend_speed_mm_s) * 1e-3
                z = max(self._T_t_s_cmd[2, 3] - speed * self.dt, seat_z, T_t_s[2, 3] - cfg.max_lead_mm * 1e-3)
            self._T_t_s_cmd = se3.make_pose(np.eye(3), (0.0, 0.0, z))
            if self._search is not None:  # pushing on while searching
                self._search_t += self.dt
                self._T_t_s_cmd = self._T_t_s_cmd @ self._search.offset(self._search_t)
                if self._search_t >= self._search.duration_s:
                    self._search, self.phase, self._since_progress = None, "descend", 0.0

        if not touching:  # free: cancel the part's pose error (sag, lag, repeatability)
            err_p = self._T_t_s_cmd[:3, 3] - T_t_s[:3, 3]
            err_r = se3.log_so3(self._T_t_s_cmd[:3, :3] @ T_t_s[:3, :3].T)
            self._offset_p = _clip_norm(self._offset_p + cfg.integral_gain * err_p, cfg.max_offset_mm * 1e-3)
            self._offset_r = _clip_norm(self._offset_r + cfg.integral_gain * err_r, np.deg2rad(2.0))
        else:
            self._correct_in_contact(se3.inverse(T_b_t) @ T_b_e, T_s_e)
        return se3.pose_to_pose9(T_b_t @ self._aim() @ T_s_e)

    def start_search(self, search: Search) -> bool:
        """Begin the in-bore ``search`` now, without waiting for a stall (the human-like
        demonstrator's search on entry): only while descending, with no search under way
        and retries left. True if it began."""
        if search.kind not in IN_BORE_SEARCHES:
            raise ValueError(f"start_search takes an in-bore search {IN_BORE_SEARCHES}, got {search.kind!r}")
        if self.phase != "descend" or self._search is not None or self._backoff_left > 0 or \
                self.retries >= self.config.max_retries:
            return False
        self.retries += 1
        self._search, self._search_t, self.phase, self._since_progress = search, 0.0, search.kind, 0.0
        return True

    def _correct_in_contact(self, T_t_e: np.ndarray, T_s_e: np.ndarray) -> None:
        """In contact: keep the hand (T_t^e, target frame) where the frozen grasp puts it
        over the hole."""
        cfg = self.config
        T_t_e_want = self._T_t_s_cmd @ T_s_e  # uncorrected: the offset converges to the error
        err_p = T_t_e_want[:3, 3] - T_t_e[:3, 3]
        err_p[2] = 0.0  # axially the error is the push
        err_r = se3.log_so3(T_t_e_want[:3, :3] @ T_t_e[:3, :3].T)
        self._offset_p = _clip_norm(self._offset_p + cfg.contact_gain * err_p, cfg.max_offset_mm * 1e-3)
        self._offset_r = _clip_norm(self._offset_r + cfg.contact_gain * err_r, np.deg2rad(2.0))

    def _aim(self) -> np.ndarray:
        """The commanded source pose with the integral correction applied (target frame)."""
        return se3.make_pose(se3.exp_so3(self._offset_r) @ self._T_t_s_cmd[:3, :3],
                             self._T_t_s_cmd[:3, 3] + self._offset_p)


def _clip_norm(v: np.ndarray, limit: float) -> np.ndarray:
    n = np.linalg.norm(v)
    return v if n <= limit else v * (limit / n)


def _step_towards(T: np.ndarray, goal: np.ndarray, max_dist: float, max_angle: float) -> np.ndarray:
    """Move T towards goal by at most max_dist (m) and max_angle (rad)."""
    dist = np.linalg.norm(goal[:3, 3] - T[:3, 3])
    angle = se3.rotation_angle(T[:3, :3].T @ goal[:3, :3])
    frac = min(1.0, max_dist / dist if dist > 0 else 1.0, max_angle / angle if angle > 0 else 1.0)
    if frac >= 1.0:
        return goal.copy()
    return se3.interpolate(T, goal, frac)


class PoseServo(ScriptedExpert):
    """The expert's logic, phases and gains on estimates instead of the truth: fed
    ``Percept.from_observation`` (``act_on``), never ``info``.

    Only the contact phase differs. Without an F/T sensor nothing a policy observes
    measures the hand's error once the part is in the bore: the bore pins the part's
    estimated pose (it then carries the estimator's bias, not the arm's error), and
    ``ee_pose`` is the encoders' reading, true pose · Exp(xi_rep)^-1, blind to the
    repeatability error. The expert's contact servo on ``ee_pose`` would drive the
    free-space correction (which holds the repeatability offset, seen through the part's
    pose) back to zero, and would chase the wander's transients in ``ee_pose`` (opposite
    in sign to the wander while the arm catches up) in the wander's own direction. So in
    contact the servo integrates nothing: it keeps the correction it had when the part
    touched, and the wander reaches the hand unamplified, for the compliance to absorb.
    """

    privileged = False
    retake_grasp_on_backoff = False  # in the bore the part's estimate carries the estimator's bias

    def _correct_in_contact(self, T_t_e: np.ndarray, T_s_e: np.ndarray) -> None:
        pass  # hold the free-space correction (class doc)


class BlindPush:
    """Baseline: keep the start orientation and push straight down the base frame's z axis
    from the start pose at ``speed_mm_s``, never looking at the target. It succeeds only when
    the part happens to start above the hole (within the chamfer)."""

    privileged = False

    def __init__(self, control_hz: float, speed_mm_s: float = 10.0, max_lead_mm: float = 1.5):
        self.dt = 1.0 / control_hz
        self.speed = speed_mm_s * 1e-3
        self.max_lead = max_lead_mm * 1e-3
        self._command: np.ndarray | None = None

    def reset(self) -> None:
        self._command = None

    def act(self, info: dict) -> np.ndarray:
        T_b_e = info["T_base_ee"]
        if self._command is None:
            self._command = T_b_e.copy()
        # Descend, but never lead the hand by more than max_lead (a bounded push).
        z = max(self._command[2, 3] - self.speed * self.dt, T_b_e[2, 3] - self.max_lead)
        self._command[2, 3] = z
        return se3.pose_to_pose9(self._command)
