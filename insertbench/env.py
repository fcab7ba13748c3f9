"""InsertionEnv: one held part, one fixture, an arm that complies.

One episode, as data::

    make(id, split=...)  -> TaskSpec -> compiled MjModel (cached per task)
    reset(seed)          -> placement + grasp offset drawn from the split -> IK start pose
                            -> the grip closes, 0.2 s settle
    step(action)         -> workspace projection -> repeatability offset -> one IK solve
                            -> servo targets -> n physics substeps (contact monitor after each)
                            -> depth, lateral error, tilt, validity -> success
                            -> perception (estimator noise, calibration, encoders) -> obs, info

Action (``Box(9,)``): the absolute target pose T_b^e of the tool-centre point in the base
frame, as position (m) + R6D. Observation (``Dict``), all translation + R6D (9 values):

=================  ===============================================================
``rel_pose``       T_t^s = (T_c^t)^-1 T_c^s, the source pose in the target frame
``source_pose``    T_c^s, camera frame (OpenCV)
``target_pose``    T_c^t, camera frame (OpenCV)
``ee_pose``        T_b^e, base frame, as the encoders report it
``joint_pos``      6 arm joints (rad) + jaw opening (m, one finger)
``T_base_camera``  T_b^c flattened row-major (16 values), as calibration gives it
``wrist_ft``       wrist force (N) and torque (N m), gripper frame
=================  ===============================================================

Image keys by ``obs_mode`` (docs/perception.md): the crop around both objects (``rgb``,
``depth``, ``goal_*``, ``crop_box``; ``pose+rgbd``), its point cloud (``pose+pointcloud``),
the front and wrist cameras' colour frames (``front_rgb``, ``wrist_rgb``; ``images``) and
their depth (``front_depth``, ``wrist_depth``; ``images+depth``), or all of them (``all``).

Poses are as the perception profile (``pose_noise=``, by default ``"foundationpose"`` as for
the registered ids; docs/perception.md) reports them; ``pose_noise="none"`` gives the truth,
which ``info`` always carries (docs/env.md). ``evaluate()`` decides each step's outcome:
success, termination, failure class and reward.
"""

from __future__ import annotations

import math
import numbers
import sys
from dataclasses import dataclass

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from insertbench import reward, se3
from insertbench.geometry import fixture_height
from insertbench.gl import RenderingUnavailable, fit_offscreen, gl_errors, has_display
from insertbench.perception.noise import (BENCHMARK_PROFILE, PoseNoise, Repeatability, calibration_offset,
                                          common_noise, resolve_profile, scale_estimator)
from insertbench.perception.camera_render import CameraRenderer
from insertbench.perception.crop import CropRenderer, crop_box, crop_intrinsics, noisy_depth, point_cloud
from insertbench.perception.image_noise import NO_IMAGE_NOISE, ImageNoiseConfig, apply_image_noise
from insertbench.perception.visibility import VisibilityProbe
from insertbench.sim.camera import camera_pose_cv, intrinsics
from insertbench.sim.compliance import DEFAULT_MODE, Compliance
from insertbench.sim.controller import ArmController, Workspace
from insertbench.sim.monitor import ContactMonitor
from insertbench.sim.physics import PhysicsSettings
from insertbench.sim.scene import (EXACT_TARGET_BODIES, FIXTURE_BODIES, SOURCE_BODIES, SceneIds, build_model,
                                  nominal_grasp, set_part_poses)
from insertbench.tasks import SPLITS, TaskSpec, make_spec

TARGET_NOMINAL_XY = (0.30, 0.0)  # m, target position on the table in the base frame
SETTLE_S = 0.2  # simulated seconds for the grip to close before the episode starts
PLACE_CORRECTIONS = 2  # re-aims of the arm after the settle (each settles SETTLE_S / 2)
GRIP_PRELOAD_N = 2.0  # grip force at the first substep (then ramps to the full force)
HOME_Q = np.array([0.0, -0.2, 0.6, 0.0, 1.2, 0.0])  # IK warm start: gripper pointing down

FAILURE_CLASSES = ("timeout", "jam", "miss", "dropped_part", "physics_invalid")
OBS_MODES = ("pose", "pose+rgbd", "pose+pointcloud", "images", "images+depth", "all")
CAMERAS = ("front", "wrist")  # the "images" modes' frames: <camera>_rgb (and <camera>_depth)
IMAGE_SIZE = (128, 96)  # (width, height) of the "images" modes' camera frames, 4:3 as the front camera's


@dataclass
class EpisodeState:
    """Everything that changes within an episode (besides mjData)."""

    split: str
    T_ee_source_grasp: np.ndarray  # the part's pose in the hand at the start
    q_ik: np.ndarray
    sim_time_s: float = 0.0
    success_hold_s: float = 0.0
    success_time_s: float | None = None
    is_success: bool = False
    n_projected: int = 0
    n_unreachable: int = 0
    failure_class: str | None = None
    ended: str | None = None  # how the episode ended ("terminated on success", ...): step() refuses to go on
    potential: float = 0.0  # the dense reward's Phi of the latest state (insertbench.reward)
    grasp_slip_m: float = 0.0  # in-hand slip so far: the largest displacement of the part in the grasp ...
    grasp_slip_rad: float = 0.0  # ... and rotation, from its pose at the start


ENDED_ON_SUCCESS = "terminated on success"


@dataclass(frozen=True)
class Evaluation:
    """One control step's outcome (``InsertionEnv.evaluate``)."""

    success_hold_s: float  # how long the part has been seated, this step included
    is_success: bool  # seated for the task's hold time, now or earlier in the episode
    dropped: bool  # the part has slipped more than drop_offset_mm in the hand
    terminated: bool
    truncated: bool
    failure_class: str | None  # set when the episode ends unsuccessfully
    reward: float
    potential: float  # Phi of this state, for the next step's dense reward


class InsertionEnv(gym.Env):
    """Insertion of a held source part into a fixed target fixture (see module doc)."""

    metadata = {"render_modes": ["human", "rgb_array", "depth_array"], "render_fps": 30}

    def __init__(self, task: str = "MetalPart", clearance_mm: float | None = None, split: str = "train",
                 control_hz: float = 30.0, reward_type: str = "sparse", render_mode: str | None = None,
                 render_width: int = 640, render_height: int = 480, max_timestep_s: float | None = None,
                 pose_noise=BENCHMARK_PROFILE, obs_mode: str = "pose", crop_size: int = 96, n_points: int = 1024,
                 task_spec: TaskSpec | None = None, pose_noise_scale: float = 1.0,
                 compliance: str | Compliance = DEFAULT_MODE, terminate_on_success: bool = True,
                 image_noise: bool | ImageNoiseConfig = True, image_size: tuple[int, int] = IMAGE_SIZE):
        self.task_spec = task_spec if task_spec is not None else make_spec(task, clearance_mm)
        if not isinstance(terminate_on_success, bool):
            raise ValueError(f"terminate_on_success must be True or False, got {terminate_on_success!r}")
        # False: success does not end the episode (demonstrations go on to seat the part).
        self.terminate_on_success = terminate_on_success
        if split not in SPLITS:
            raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
        if reward_type not in ("sparse", "dense"):
            raise ValueError(f"reward_type must be 'sparse' or 'dense', got {reward_type!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None")
        if render_mode == "human" and sys.platform == "linux" and not has_display():
            raise RenderingUnavailable("render_mode='human' opens MuJoCo's viewer, a window: there is no display "
                                       "(DISPLAY / WAYLAND_DISPLAY); render offscreen with 'rgb_array'")
        for name, size in (("render_width", render_width), ("render_height", render_height)):
            if isinstance(size, bool) or not isinstance(size, numbers.Integral) or size < 1:
                raise ValueError(f"{name} must be a positive whole number of pixels, got {size!r}")
        if obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode must be one of {OBS_MODES}, got {obs_mode!r}")
        if crop_size < 8 or n_points < 1:
            raise ValueError("crop_size must be >= 8 and n_points >= 1")
        image_size = tuple(image_size)
        if len(image_size) != 2 or not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) and v >= 8
                                           for v in image_size):
            raise ValueError(f"image_size must be (width, height), whole numbers >= 8, got {image_size!r}")
        self.obs_mode, self.crop_size, self.n_points = obs_mode, crop_size, n_points
        self.image_size = (int(image_size[0]), int(image_size[1]))
        self.split = split
        self.reward_type = reward_type
        self.render_mode = render_mode
        self.render_width, self.render_height = render_width, render_height
        self.physics = PhysicsSettings.for_task(self.task_spec, control_hz, max_timestep_s, compliance)
        self.control_hz = 1.0 / self.physics.control_dt_s
        self.metadata = dict(self.metadata, render_fps=self.control_hz)

        self.model = build_model(self.task_spec, self.physics)
        fit_offscreen(self.model, int(render_width), int(render_height))  # the scene's holds 640 x 480
        self.data = mujoco.MjData(self.model)
        self.ids = SceneIds.of(self.model)
        self.workspace = Workspace()
        self.controller = ArmController(self.model, self.ids, self.workspace)
        self.monitor = ContactMonitor(self.task_spec, self.ids, self.physics.timestep_s)
        self.T_source_ee_nominal = nominal_grasp(self.task_spec)
        self._arm_ctrl_low = self.model.actuator_ctrlrange[self.ids.arm_actuators, 0]
        self._arm_ctrl_high = self.model.actuator_ctrlrange[self.ids.arm_actuators, 1]
        self._settle_steps = int(round(SETTLE_S / self.physics.timestep_s))
        self._renderer = None
        self._viewer = None  # render_mode="human": MuJoCo's passive viewer, opened at the first frame
        self._episode: EpisodeState | None = None

        self._setup_perception(pose_noise, pose_noise_scale, image_noise)
        self._setup_spaces()

    def _setup_perception(self, pose_noise, pose_noise_scale, image_noise) -> None:
        """Estimator-like poses, calibration and repeatability error, and the image crops."""
        if isinstance(image_noise, bool):
            image_noise = ImageNoiseConfig() if image_noise else NO_IMAGE_NOISE
        if not isinstance(image_noise, ImageNoiseConfig):
            raise ValueError(f"image_noise must be True, False or an ImageNoiseConfig, got {image_noise!r}")
        self.image_noise = image_noise  # colour noise and blur of the RGB crops (insertbench.perception.image_noise)
        self.noise_profile = scale_estimator(resolve_profile(pose_noise), pose_noise_scale)
        self.pose_noise_scale = float(pose_noise_scale)
        self._source_noise, self._target_noise = PoseNoise(self.noise_profile), PoseNoise(self.noise_profile)
        self._common_noise = common_noise(self.noise_profile)  # the error both estimates of an image share
        self._repeatability = Repeatability(self.noise_profile)
        self._calibration = np.eye(4)
        # Visibility, apparent size and crop box measure the exact pieces (the noise model was
        # calibrated on them; the housing and the cable boot do not make the tracked object
        # bigger); a ray that hits any geom of the object (hull, visual mesh) sees it.
        body_ids = lambda names: [self.model.body(n).id for n in names]  # noqa: E731
        target_bodies = body_ids(EXACT_TARGET_BODIES)
        self._source_probe = VisibilityProbe(self.model, self.ids.camera, [self.ids.source_body],
                                             hit_body_ids=body_ids(SOURCE_BODIES))
        self._target_probe = VisibilityProbe(self.model, self.ids.camera, target_bodies,
                                             hit_body_ids=body_ids(FIXTURE_BODIES))
        self._focal_px = intrinsics(self.model, self.ids.camera, 640, 480)[0, 0]  # the calibrated camera
        self._crop_renderer = CropRenderer(self.model, self.ids.camera, self.crop_size)
        self._camera_renderer = CameraRenderer(self.model, *self.image_size)  # front and wrist frames
        self._K_full = intrinsics(self.model, self.ids.camera, 640, 480)
        self._source_corners = _body_box_corners(self.model, [self.ids.source_body])
        self._target_corners = _body_box_corners(self.model, target_bodies)
        self._goal: tuple[np.ndarray, np.ndarray] | None = None
        self._image_rng = np.random.default_rng(0)
        self._perceived: dict | None = None
        self._visibility: tuple[float, float] | None = None  # (source, target), recast every few steps
        self._perceive_count = 0

    def _setup_spaces(self) -> None:
        """The observation space (by ``obs_mode``) and the action space (the workspace)."""
        # Translations within 5 m of the base (the scene is 1.6 m across), R6D in [-1, 1]
        # (plus rounding: unit vectors come out of float math at 1 + 2e-16).
        unit = 1.0 + 1e-9
        pose9 = spaces.Box(np.r_[[-5.0] * 3, [-unit] * 6], np.r_[[5.0] * 3, [unit] * 6], dtype=np.float64)
        jnt = [self.model.dof_jntid[d] for d in self.ids.arm_dof]
        q_low = np.append(self.model.jnt_range[jnt, 0], 0.0)
        q_high = np.append(self.model.jnt_range[jnt, 1], 0.04)
        self.observation_space = spaces.Dict({
            "rel_pose": pose9, "source_pose": pose9, "target_pose": pose9, "ee_pose": pose9,
            "joint_pos": spaces.Box(q_low, q_high, dtype=np.float64),
            "T_base_camera": spaces.Box(-5.0, 5.0, shape=(16,), dtype=np.float64),
            "wrist_ft": spaces.Box(-1e4, 1e4, shape=(6,), dtype=np.float64),
        })
        S = self.crop_size
        if self.obs_mode in ("pose+rgbd", "all"):
            for prefix in ("", "goal_"):
                self.observation_space[f"{prefix}rgb"] = spaces.Box(0, 255, (S, S, 3), np.uint8)
                self.observation_space[f"{prefix}depth"] = spaces.Box(0.0, 100.0, (S, S), np.float32)
            self.observation_space["crop_box"] = spaces.Box(0.0, 640.0, (4,), np.float64)
            self.observation_space["goal_crop_box"] = spaces.Box(0.0, 640.0, (4,), np.float64)
        if self.obs_mode in ("pose+pointcloud", "all"):
            self.observation_space["pointcloud"] = spaces.Box(-100.0, 100.0, (self.n_points, 3), np.float32)
        W, H = self.image_size
        for camera in CAMERAS if self.obs_mode in ("images", "images+depth", "all") else ():
            self.observation_space[f"{camera}_rgb"] = spaces.Box(0, 255, (H, W, 3), np.uint8)
            if self.obs_mode != "images":
                self.observation_space[f"{camera}_depth"] = spaces.Box(0.0, 100.0, (H, W), np.float32)
        low = np.concatenate([self.workspace.low, -np.ones(6)])
        high = np.concatenate([self.workspace.high, np.ones(6)])
        self.action_space = spaces.Box(low, high, dtype=np.float64)

    # ------------------------------------------------------------------ reset
    def _sample_placement(self, split: str):
        """T_b^t, T_t^s (start) and the grasp T_e^s, drawn from the split's ranges."""
        rng, place = self.np_random, self.task_spec.placement(split)
        mm, deg = 1e-3, np.pi / 180
        offset = rng.uniform(-1, 1, size=2) * place.target_offset_mm * mm
        yaw_t = rng.uniform(-1, 1) * place.target_yaw_deg * deg
        T_b_t = se3.make_pose(se3.rot_z(yaw_t), (*(np.array(TARGET_NOMINAL_XY) + offset), fixture_height(self.task_spec)))

        r0, r1 = place.source_radius_mm
        radius = np.sqrt(rng.uniform(r0**2, r1**2)) * mm  # uniform over the annulus' area
        phi = rng.uniform(0, 2 * np.pi)
        height = rng.uniform(*place.source_height_mm) * mm
        yaw_s = rng.uniform(-1, 1) * place.source_yaw_deg * deg
        tilt_dir = rng.uniform(0, 2 * np.pi)
        tilt = rng.uniform(0, place.source_tilt_deg) * deg
        R_tilt = se3.exp_so3(tilt * np.array([np.cos(tilt_dir), np.sin(tilt_dir), 0.0]))
        T_t_s = se3.make_pose(R_tilt @ se3.rot_z(yaw_s), (radius * np.cos(phi), radius * np.sin(phi), height))

        lateral = rng.uniform(-1, 1) * place.grasp_lateral_mm * mm
        axial = rng.uniform(-1, 1) * place.grasp_axial_mm * mm
        angle = rng.uniform(-1, 1) * place.grasp_angle_deg * deg
        # Offset of the part in its own frame: along its long side (the pads' plane), along
        # its axis, and a rotation about the jaw axis (source y).
        T_offset = se3.make_pose(se3.rot_y(angle), (lateral, 0.0, axial))
        T_e_s = se3.inverse(self.T_source_ee_nominal) @ T_offset
        return T_b_t, T_t_s, T_e_s

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = options or {}
        split = options.get("split", self.split)
        if split not in SPLITS:
            raise ValueError(f"split must be one of {SPLITS}, got {split!r}")
        T_b_t, T_t_s, T_e_s = self._sample_placement(split)
        # Perception draws come after the placement's, from their own generators: the same
        # seed places an episode the same way whatever the noise profile.
        source_rng, target_rng, robot_rng, self._image_rng, common_rng = self.np_random.spawn(5)
        self._common_noise.reset(common_rng)
        self._source_noise.reset(source_rng)
        self._target_noise.reset(target_rng)
        self._repeatability.reset(robot_rng)
        self._calibration = calibration_offset(self.noise_profile, robot_rng)
        self._visibility, self._perceive_count = None, 0
        if self.obs_mode in ("pose+rgbd", "pose+pointcloud", "all"):
            self._goal = self._render_goal(T_b_t, T_e_s)
        self.place(T_b_t, T_t_s, T_e_s, split=split)
        if self.render_mode == "human":
            self.render()
        return self.observe()

    def place(self, T_base_target: np.ndarray, T_target_source: np.ndarray, T_ee_source: np.ndarray,
              split: str | None = None) -> None:
        """Put the scene in a given configuration and start an episode there.

        The target goes to ``T_base_target``, the arm to the IK solution that holds the part
        at ``T_target_source`` with the grasp ``T_ee_source``; the grip closes and settles
        for 0.2 s of simulated time, and the arm is re-aimed twice (0.1 s each) so the part
        starts within a few micrometres of ``T_target_source``. ``reset`` calls this with a sampled configuration;
        the physics-contract checks call it with chosen ones.
        """
        m, d, ids = self.model, self.data, self.ids
        T_b_e_goal = T_base_target @ T_target_source @ se3.inverse(T_ee_source)
        mujoco.mj_resetData(m, d)
        ik = self.controller.solve_ik(T_b_e_goal, HOME_Q, iterations=200)
        d.qpos[ids.arm_qpos] = ik.q
        d.qpos[ids.finger_qpos] = self.task_spec.grip_width / 2 * 1e-3  # pads touching the part
        T_b_s = self.controller.forward(ik.q) @ T_ee_source  # the part in the hand as reached
        set_part_poses(d, ids, T_base_target, T_b_s)
        d.ctrl[ids.arm_actuators] = ik.q
        d.act[m.actuator_actadr[ids.arm_actuators]] = ik.q
        d.ctrl[ids.grip_actuator] = self.physics.grip_force_n
        d.act[m.actuator_actadr[ids.grip_actuator]] = GRIP_PRELOAD_N
        mujoco.mj_forward(m, d)
        mujoco.mj_step(m, d, self._settle_steps)
        # The servos sag under the part's weight and the closing grip shifts it by some
        # 0.1 mm: re-aim the arm so the part starts where it was asked to.
        T_b_s_goal = T_base_target @ T_target_source
        for _ in range(PLACE_CORRECTIONS):
            T_b_s = self._sim_pose("source")
            T_b_e_goal = T_b_s_goal @ se3.inverse(T_b_s) @ T_b_e_goal
            ik = self.controller.solve_ik(T_b_e_goal, ik.q)
            d.ctrl[ids.arm_actuators] = ik.q
            mujoco.mj_step(m, d, self._settle_steps // 2)
        d.time = 0.0

        self.monitor.reset()
        self._episode = EpisodeState(split=split or self.split, T_ee_source_grasp=self._T_ee_source(),
                                     q_ik=ik.q.copy(), n_unreachable=int(not ik.converged))
        state = self._true_state()
        self._episode.potential = self._potential(state)
        self._perceive(state)

    def commanded_ee_pose(self) -> np.ndarray:
        """T_b^e that the current IK solution commands (nominal chain, no compliance)."""
        return self.controller.forward(self._episode.q_ik)

    def observe(self) -> tuple[dict, dict]:
        """(observation, info) of the current state, without stepping."""
        state = self._true_state()
        return self._observation(state), self._info(state)

    # ------------------------------------------------------------------- step
    def step(self, action):
        self.begin_step(action)
        self.monitor.step(self.model, self.data, self.physics.n_substeps)
        return self.end_step()

    # A step in three phases, for insertbench.vector_env (which runs the physics of its envs
    # at once): begin_step, the monitor's physics substeps, end_step.
    def begin_step(self, action) -> None:
        """The Python before the physics: check the action, project it, solve IK, set the servos."""
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        ended = self._episode.ended
        # Past a success only where success-termination is off (tasks v1's terminate_on_success).
        if ended is not None and (ended != ENDED_ON_SUCCESS or self.terminate_on_success):
            raise RuntimeError(f"step() after the episode ended ({ended}): call reset() to start the next one")
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (9,):
            raise ValueError(f"action must have shape (9,) (position + R6D), got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action contains NaN or inf: {action}")
        ep, ids = self._episode, self.ids
        T_cmd, projected = self.controller.project(se3.pose9_to_pose(action))
        # The arm goes where it is told, off by its repeatability error.
        T_exec = T_cmd @ self._repeatability.step() if self._has_repeatability else T_cmd
        ik = self.controller.solve_ik(T_exec, ep.q_ik)
        ep.q_ik = ik.q
        ep.n_projected += int(projected)
        ep.n_unreachable += int(not ik.converged)
        self.data.ctrl[ids.arm_actuators] = np.clip(ik.q, self._arm_ctrl_low, self._arm_ctrl_high)

    def end_step(self):
        """The Python after the physics: state, perception, outcome; ``step``'s return value."""
        ep = self._episode
        ep.sim_time_s += self.physics.control_dt_s
        state = self._true_state()
        self._perceive(state)
        ep.grasp_slip_m = max(ep.grasp_slip_m, state["grasp_offset_m"])
        ep.grasp_slip_rad = max(ep.grasp_slip_rad, state["grasp_rotation_rad"])

        outcome = self.evaluate(state)
        ep.success_hold_s, ep.potential = outcome.success_hold_s, outcome.potential
        if outcome.is_success and not ep.is_success:
            ep.is_success, ep.success_time_s = True, ep.sim_time_s
        if outcome.terminated or outcome.truncated:
            ep.failure_class = outcome.failure_class
            ep.ended = (f"truncated at the {self.task_spec.time_limit_s:g} s time limit" if outcome.truncated
                        else ENDED_ON_SUCCESS if outcome.failure_class is None
                        else f"terminated: {outcome.failure_class}")
        if self.render_mode == "human":
            self.render()
        return self._observation(state), outcome.reward, outcome.terminated, outcome.truncated, self._info(state)

    def evaluate(self, state: dict) -> Evaluation:
        """The outcome of the control step that led to ``state`` (``_true_state()``): success,
        termination, failure class and reward, in one place. Changes nothing: ``step`` keeps
        the success hold and the first success time."""
        ep, spec, valid = self._episode, self.task_spec, self.monitor.physics_valid
        inserted = (state["depth_m"] >= spec.success_depth_fraction * spec.insertion_depth_mm * 1e-3
                    and state["lateral_m"] <= spec.success_lateral_mm * 1e-3)
        hold_s = ep.success_hold_s + self.physics.control_dt_s if inserted and valid else 0.0
        success = ep.is_success or hold_s >= spec.success_hold_s - 1e-9
        dropped = state["grasp_offset_m"] > spec.drop_offset_mm * 1e-3
        terminated = (success and self.terminate_on_success) or dropped or not valid
        truncated = not terminated and ep.sim_time_s >= spec.time_limit_s - 1e-9
        ended_unsuccessfully = (terminated or truncated) and not success
        potential = self._potential(state)
        return Evaluation(success_hold_s=hold_s, is_success=success, dropped=dropped, terminated=terminated,
                          truncated=truncated, reward=self._reward(success, terminated, potential),
                          potential=potential,
                          failure_class=self._failure_class(state, dropped) if ended_unsuccessfully else None)

    @property
    def max_episode_steps(self) -> int:
        """Control steps until truncation: the time limit at this control rate (what
        ``env.spec.max_episode_steps`` says for a made id)."""
        return math.ceil((self.task_spec.time_limit_s - 1e-9) / self.physics.control_dt_s)
    def _reward(self, success: bool, terminated: bool, potential: float) -> float:
        """Sparse: 1 while successful. Dense: the success bonus once, plus potential-based
        shaping (insertbench.reward; Phi from the true state, as the success rule)."""
        if self.reward_type == "sparse":
            return float(success)
        first_success = success and not self._episode.is_success
        return reward.dense_reward(self._episode.potential, potential, first_success, terminated)

    def _potential(self, state: dict) -> float:
        return reward.potential(state["T_t_s"], self.task_spec.insertion_depth_mm * 1e-3)

    def failure_class_now(self) -> str:
        """What the episode would fail as if it ended now (for an episode a policy ends early)."""
        if self._episode is None:
            raise RuntimeError("call reset() before failure_class_now()")
        state = self._true_state()
        return self._failure_class(state, state["grasp_offset_m"] > self.task_spec.drop_offset_mm * 1e-3)

    # -------------------------------------------------------------- internals
    def _sim_pose(self, frame: str) -> np.ndarray:
        """T_b^frame as simulated: ``"source"``, ``"target"`` (bodies) or ``"ee"`` (the tool-centre site)."""
        d, ids = self.data, self.ids
        xmat, xpos, index = {"source": (d.xmat, d.xpos, ids.source_body),
                             "target": (d.xmat, d.xpos, ids.target_body),
                             "ee": (d.site_xmat, d.site_xpos, ids.ee_site)}[frame]
        return se3.make_pose(xmat[index].reshape(3, 3), xpos[index])

    def _T_ee_source(self) -> np.ndarray:
        return se3.inverse(self._sim_pose("ee")) @ self._sim_pose("source")

    def _true_state(self) -> dict:
        T_b_s, T_b_t, T_b_e = self._sim_pose("source"), self._sim_pose("target"), self._sim_pose("ee")
        T_b_c = camera_pose_cv(self.model, self.data, self.ids.camera)
        T_t_s = se3.inverse(T_b_t) @ T_b_s
        T_e_s = se3.inverse(T_b_e) @ T_b_s
        T_e_s0 = self._episode.T_ee_source_grasp
        grasp_offset = np.linalg.norm(T_e_s[:3, 3] - T_e_s0[:3, 3])
        return {
            "T_b_s": T_b_s, "T_b_t": T_b_t, "T_b_e": T_b_e, "T_b_c": T_b_c, "T_t_s": T_t_s,
            "depth_m": -T_t_s[2, 3], "lateral_m": float(np.linalg.norm(T_t_s[:2, 3])),
            "tilt_rad": se3.angle_between_z_axes(np.eye(3), T_t_s[:3, :3]),
            "grasp_offset_m": float(grasp_offset),
            "grasp_rotation_rad": se3.rotation_angle(T_e_s0[:3, :3].T @ T_e_s[:3, :3]),
        }

    @property
    def _has_repeatability(self) -> bool:
        p = self.noise_profile
        return any(p.repeatability) or any(p.repeatability_wander)

    def _perceive(self, state: dict) -> None:
        """What the estimator, the calibration and the encoders report this control step."""
        d = self.data
        T_c_b = se3.inverse(state["T_b_c"])
        T_c_s, T_c_t = T_c_b @ state["T_b_s"], T_c_b @ state["T_b_t"]
        if self.noise_profile.is_none:
            self._perceived = {"T_c_s": T_c_s, "T_c_t": T_c_t, "T_b_c": state["T_b_c"], "T_b_e": state["T_b_e"],
                               "visible_source": 1.0, "visible_target": 1.0, "size_px_source": np.nan,
                               "size_px_target": np.nan, "lost_source": False, "lost_target": False}
            return
        if self._visibility is None or self._perceive_count % self.noise_profile.visibility_every == 0:
            self._visibility = (self._source_probe.visible_fraction(d), self._target_probe.visible_fraction(d))
        self._perceive_count += 1
        vis_s, vis_t = self._visibility
        size_s = self._source_probe.size_px(d, state["T_b_s"][:3, 3], self._focal_px)
        size_t = self._target_probe.size_px(d, state["T_b_t"][:3, 3], self._focal_px)
        T_b_e_reported = state["T_b_e"] @ se3.inverse(self._repeatability.current)
        common = self._common_noise.step()
        self._perceived = {
            "T_c_s": self._source_noise.estimate(T_c_s, vis_s, size_s, common),
            "T_c_t": self._target_noise.estimate(T_c_t, vis_t, size_t, common),
            "T_b_c": state["T_b_c"] @ self._calibration, "T_b_e": T_b_e_reported,
            "visible_source": vis_s, "visible_target": vis_t, "size_px_source": size_s,
            "size_px_target": size_t, "lost_source": self._source_noise.lost, "lost_target": self._target_noise.lost,
        }

    def _observation(self, state: dict) -> dict:
        p = self._perceived
        finger = self.data.qpos[self.ids.finger_qpos[0]]
        ft = self.ids.wrist_ft_sensor
        return {
            "rel_pose": se3.pose_to_pose9(se3.relative_pose(p["T_c_t"], p["T_c_s"])),
            "source_pose": se3.pose_to_pose9(p["T_c_s"]),
            "target_pose": se3.pose_to_pose9(p["T_c_t"]),
            "ee_pose": se3.pose_to_pose9(p["T_b_e"]),
            "joint_pos": np.append(self.data.qpos[self.ids.arm_qpos], finger),
            "T_base_camera": p["T_b_c"].reshape(16).copy(),
            "wrist_ft": self.data.sensordata[ft:ft + 6].copy(),
        } | self._image_observation(p)

    def _image_observation(self, p: dict) -> dict:
        """RGBD crop around both objects at their estimated poses, and/or its point cloud,
        and/or the front and wrist cameras' frames."""
        out = {}
        if self.obs_mode in ("pose+rgbd", "pose+pointcloud", "all"):
            out |= self._crop_observation(p)
        if self.obs_mode in ("images", "images+depth", "all"):  # after the crop: its noise draws as before
            out |= self._camera_frames(depth=self.obs_mode != "images")
        return out

    def _crop_observation(self, p: dict) -> dict:
        """The RGBD crop (``pose+rgbd``) and/or its point cloud (``pose+pointcloud``)."""
        box = self._crop_of(p["T_c_s"], p["T_c_t"])
        rgb, depth = self._crop_renderer.render(self.data, box)
        prof = self.noise_profile
        depth = noisy_depth(depth, *prof.depth_sigma, prof.depth_edge_dropout, self._image_rng)
        out = {}
        if self.obs_mode in ("pose+rgbd", "all"):
            rgb = apply_image_noise(rgb, self._image_rng, self.image_noise, self._pixel_scale(box))
            out |= {"rgb": rgb, "depth": depth, "crop_box": np.array(box, dtype=np.float64),
                    # Copies: a user editing one observation in place must not change the next.
                    "goal_rgb": self._goal[0].copy(), "goal_depth": self._goal[1].copy(),
                    "goal_crop_box": np.array(self._goal[2], dtype=np.float64)}
        if self.obs_mode in ("pose+pointcloud", "all"):
            K = crop_intrinsics(self._K_full, box, self.crop_size)
            boxes = ((p["T_c_s"], self._source_corners), (p["T_c_t"], self._target_corners))
            out["pointcloud"] = point_cloud(depth, K, self.n_points, self._image_rng, boxes)
        return out

    def _pixel_scale(self, box) -> float:
        """Crop pixels per pixel of the 640 x 480 sensor image."""
        return self.crop_size / (box[2] - box[0])

    def _camera_frames(self, depth: bool) -> dict:
        """``front_rgb`` (the whole front view) and ``wrist_rgb`` at ``image_size``, with
        ``depth`` also ``front_depth`` / ``wrist_depth``: the one place the two cameras'
        frames are made. The colour gets the image sensor noise and the depth the profile's
        depth noise, as the crop's do; every colour draw comes before any depth draw, so
        ``images`` and ``images+depth`` give the same colour frames."""
        prof, out = self.noise_profile, {}
        frames = {camera: self._camera_renderer.render_camera(self.data, camera_id)
                  for camera, camera_id in ((CAMERAS[0], self.ids.camera), (CAMERAS[1], self.ids.wrist_camera))}
        for camera, (rgb, _) in frames.items():
            # Both cameras taken as 640-pixel-wide sensors like the front one (sim/camera.py).
            out[f"{camera}_rgb"] = apply_image_noise(rgb, self._image_rng, self.image_noise, self.image_size[0] / 640)
        for camera, (_, z) in frames.items() if depth else ():
            out[f"{camera}_depth"] = noisy_depth(z, *prof.depth_sigma, prof.depth_edge_dropout, self._image_rng)
        return out

    def _crop_of(self, T_c_s: np.ndarray, T_c_t: np.ndarray):
        """Crop box around both objects' bounding boxes at these camera-frame poses."""
        corners = np.vstack([self._source_corners @ T_c_s[:3, :3].T + T_c_s[:3, 3],
                             self._target_corners @ T_c_t[:3, :3].T + T_c_t[:3, 3]])
        return crop_box(self._K_full, corners)

    def _render_goal(self, T_b_t: np.ndarray, T_e_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple]:
        """RGBD crop of the seated configuration (the part seated, held with this episode's
        grasp), rendered without disturbing the simulation state, and its crop box (true
        poses: this goal is privileged). Its colour is noised as every image's."""
        m, d, ids = self.model, self.data, self.ids
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        saved = np.zeros(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, saved, spec)
        T_b_s = T_b_t @ se3.make_pose(np.eye(3), (0.0, 0.0, -self.task_spec.insertion_depth_mm * 1e-3))
        ik = self.controller.solve_ik(T_b_s @ se3.inverse(T_e_s), HOME_Q, iterations=200)
        d.qpos[ids.arm_qpos] = ik.q
        d.qpos[ids.compliance_qpos] = 0.0
        d.qpos[ids.finger_qpos] = self.task_spec.grip_width / 2 * 1e-3
        set_part_poses(d, ids, T_b_t, T_b_s)
        mujoco.mj_forward(m, d)
        T_c_b = se3.inverse(camera_pose_cv(m, d, ids.camera))
        T_c_s, T_c_t = T_c_b @ T_b_s, T_c_b @ T_b_t
        box = self._crop_of(T_c_s, T_c_t)
        rgb, depth = self._crop_renderer.render(d, box)
        mujoco.mj_setState(m, d, saved, spec)
        mujoco.mj_forward(m, d)
        if self.obs_mode in ("pose+rgbd", "all"):
            rgb = apply_image_noise(rgb, self._image_rng, self.image_noise, self._pixel_scale(box))
        return rgb, depth, box

    def _info(self, state: dict) -> dict:
        ep = self._episode
        return {
            "is_success": ep.is_success,
            "insertion_depth_mm": state["depth_m"] * 1e3,
            "lateral_error_mm": state["lateral_m"] * 1e3,
            "tilt_deg": float(np.rad2deg(state["tilt_rad"])),
            "max_penetration_um": self.monitor.max_penetration_m * 1e6,
            "max_bore_penetration_um": self.monitor.max_bore_penetration_m * 1e6,
            "max_wall_penetration_um": self.monitor.max_wall_penetration_m * 1e6,
            "physics_valid": self.monitor.physics_valid,
            "clearance_mm": self.task_spec.clearance_mm,
            "insertion_depth_goal_mm": self.task_spec.insertion_depth_mm,
            "T_base_source": state["T_b_s"],
            "T_base_target": state["T_b_t"],
            "T_base_ee": state["T_b_e"],
            "T_base_camera_true": state["T_b_c"],
            "grasp_offset_mm": state["grasp_offset_m"] * 1e3,
            "grasp_slip_mm": ep.grasp_slip_m * 1e3,
            "grasp_slip_deg": float(np.rad2deg(ep.grasp_slip_rad)),
            "sim_time_s": ep.sim_time_s,
            "success_time_s": ep.success_time_s,
            "n_projected": ep.n_projected,
            "n_unreachable": ep.n_unreachable,
            "split": ep.split,
            "failure_class": ep.failure_class,
            "pose_noise": self.noise_profile.name,
            "pose_noise_scale": self.pose_noise_scale,
            "visible_fraction_source": self._perceived["visible_source"],
            "visible_fraction_target": self._perceived["visible_target"],
            "size_px_source": self._perceived["size_px_source"],
            "size_px_target": self._perceived["size_px_target"],
            "track_lost_source": self._perceived["lost_source"],
            "track_lost_target": self._perceived["lost_target"],
        }

    def _failure_class(self, state: dict, dropped: bool) -> str:
        if not self.monitor.physics_valid:
            return "physics_invalid"
        if dropped:
            return "dropped_part"
        opening_m = (max(self.task_spec.hole_x_mm, self.task_spec.hole_y_mm) / 2 + self.task_spec.chamfer_mm) * 1e-3
        if state["lateral_m"] > opening_m:
            return "miss"  # not over the hole (possibly beside the fixture)
        if state["depth_m"] > 0.5e-3:
            return "jam"  # entered the hole but did not seat
        return "timeout"

    # ----------------------------------------------------------------- render
    def render(self):
        """The front camera's image (``rgb_array``) or metric depth (``depth_array``); with
        ``human``, the current state drawn in MuJoCo's passive viewer (called by reset and step)."""
        if self.render_mode is None:
            return None
        if self.render_mode == "human":
            if self._viewer is None:
                from mujoco import viewer  # its GUI libraries only where a window is wanted

                self._viewer = viewer.launch_passive(self.model, self.data)
            if self._viewer.is_running():  # the user may have closed the window
                self._viewer.sync()
            return None
        if self._renderer is None:
            with gl_errors():
                self._renderer = mujoco.Renderer(self.model, self.render_height, self.render_width)
        self._renderer.update_scene(self.data, camera=self.ids.camera)
        if self.render_mode == "depth_array":
            self._renderer.enable_depth_rendering()
            depth = self._renderer.render()
            self._renderer.disable_depth_rendering()
            return depth
        return self._renderer.render()

    def camera_intrinsics(self) -> np.ndarray:
        return intrinsics(self.model, self.ids.camera, self.render_width, self.render_height)

    def close(self):
        self._crop_renderer.close()
        self._camera_renderer.close()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None


def _body_box_corners(m: mujoco.MjModel, body_ids) -> np.ndarray:
    """8 corners of the box bounding the colliding geoms of ``body_ids``, in the first body's
    frame (the target's child bodies share its frame)."""
    pts = []
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    for g in np.flatnonzero(np.isin(m.geom_bodyid, body_ids) & (m.geom_contype + m.geom_conaffinity > 0)):
        R = se3.quat_to_rot(m.geom_quat[g])
        local = m.geom_aabb[g][:3] + signs * m.geom_aabb[g][3:]
        pts.append(local @ R.T + m.geom_pos[g])
    pts = np.vstack(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return lo + (signs + 1) / 2 * (hi - lo)
