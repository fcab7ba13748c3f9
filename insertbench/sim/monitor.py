"""Contact monitor: penetration and physics validity, read after every physics substep.

Two MuJoCo ``contact`` sensors (scene.xml) report the deepest contact of the part with
the bore (walls and chamfer: the mating surfaces) and with anything of the fixture after
each physics substep (``mujoco.rollout`` records them); this class folds them into
- ``max_penetration_um``: the deepest part-fixture penetration of the episode (transient
  impacts on chamfer and seat included);
- ``max_wall_penetration_um``: the deepest bore penetration of the episode while the
  part's tip is below the chamfer's lower edge (in the straight bore: chamfer landings
  excluded);
- ``physics_valid``: False (for the rest of the episode)
  - at the first substep whose wall penetration exceeds the per-side gap (the part has
    passed through more than the clearance it is meant to find: a success through it
    would be through the wall), or, for longer than ``invalid_duration_s`` without a
    break, when
  - the part has sunk into the bore deeper than ``invalid_penetration_fraction`` of the
    per-side gap (a part that far inside a wall no longer simulates the clearance the
    task claims), or
  - any part-fixture contact is deeper than ``gross_penetration_mm`` (the contact is not
    being resolved at all, e.g. a part driven through the top face).
Short impacts (a tip landing on the chamfer or the seat) are reported, not invalidating.
The gap is the tightest axis's (USB-C: the long side's 45 um, also for the tongue).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from mujoco import rollout

from insertbench.sim.scene import SceneIds
from insertbench.tasks import TaskSpec

# Below this, a penetration is solver noise, whatever the clearance (an interference fit
# has no gap to take half of).
MIN_THRESHOLD_M = 1e-6
# A rollout restarts mjData from the full physics state and replays the user inputs (ctrl,
# applied forces, mocap poses); with the solver's warm start this is bit-identical to
# calling mj_step in a loop.
_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
_INPUTS = mujoco.mjtState.mjSTATE_USER


class ContactMonitor:
    def __init__(self, spec: TaskSpec, ids: SceneIds, timestep_s: float):
        gap_m = max(spec.gap_mm, 0.0) * 1e-3
        self.bore_threshold_m = max(spec.invalid_penetration_fraction * gap_m, MIN_THRESHOLD_M)
        self.wall_threshold_m = max(gap_m, MIN_THRESHOLD_M)
        # The part's full-width faces begin an edge break above its tip: until they pass the
        # chamfer's lower edge, only the round meets the chamfer (a landing, not a wall).
        self.chamfer_depth_m = (spec.chamfer_mm + spec.part_edge_break_mm) * 1e-3
        self.gross_threshold_m = spec.gross_penetration_mm * 1e-3
        self.limit_steps = math.floor(spec.invalid_duration_s / timestep_s + 1e-9)
        self._bore = ids.bore_sensor
        self._any = ids.any_sensor
        self._target_mocap = ids.target_mocap
        self._source_pos = None  # slice of the part's position in a rollout state, set on the first step
        self._source_qpos = ids.source_qpos
        self._buffers = None  # rollout in/out arrays, allocated on the first step
        self._pending = None  # (model, data) between prepare and fold_simulated
        self._rollout = rollout.Rollout(nthread=0)  # runs in the calling thread
        self.reset()

    def reset(self) -> None:
        self.max_penetration_m = 0.0
        self.max_bore_penetration_m = 0.0
        self.last_bore_penetration_m = 0.0
        self.max_wall_penetration_m = 0.0
        self._over_steps = 0
        self.physics_valid = True

    def step(self, m: mujoco.MjModel, d: mujoco.MjData, nstep: int) -> None:
        """Advance the physics ``nstep`` substeps and fold in the contacts after each.

        One ``mujoco.rollout`` call runs the substeps in C and returns the sensor readings
        of every substep, so no Python runs per substep; ``d`` ends in the final state.
        The three phases are separate methods so that a vector env can run the rollouts of
        several envs at once (``simulate`` holds no GIL while MuJoCo runs).
        """
        self.prepare(m, d, nstep)
        self.simulate()
        self.fold_simulated()

    def prepare(self, m: mujoco.MjModel, d: mujoco.MjData, nstep: int) -> None:
        """Copy ``d``'s state and user inputs (held for the period) into the rollout's inputs."""
        if self._buffers is None or self._buffers[1].shape[1] != nstep:
            nstate, nuser = mujoco.mj_stateSize(m, _STATE), mujoco.mj_stateSize(m, _INPUTS)
            start = mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_TIME) + self._source_qpos  # qpos follows time
            self._source_pos = slice(start, start + 3)
            self._buffers = (np.zeros((1, nstate)), np.zeros((1, nstep, nuser)), np.zeros((1, m.nv)),
                             np.zeros((1, nstep, nstate)), np.zeros((1, nstep, m.nsensordata)))
        state0, inputs, warmstart, _, _ = self._buffers
        mujoco.mj_getState(m, d, state0[0], _STATE)
        mujoco.mj_getState(m, d, inputs[0, 0], _INPUTS)
        inputs[0, 1:] = inputs[0, 0]  # ctrl, applied forces and mocap poses held for the period
        warmstart[0] = d.qacc_warmstart
        self._pending = (m, d)

    def simulate(self) -> None:
        """Run the prepared substeps on ``d`` (MuJoCo releases the GIL meanwhile)."""
        (m, d), (state0, inputs, warmstart, states, sensors) = self._pending, self._buffers
        # skip_checks: the shapes are fixed above (it then wants lists and an explicit nstep).
        self._rollout.rollout([m], [d], state0, inputs, control_spec=_INPUTS, skip_checks=True,
                              nstep=inputs.shape[1], initial_warmstart=warmstart, state=states, sensordata=sensors)

    def fold_simulated(self) -> None:
        """Fold in the contacts of the substeps ``simulate`` ran."""
        d, (_, _, _, states, sensors) = self._pending[1], self._buffers
        self._pending = None
        sd = sensors[0]
        bore = np.where(sd[:, self._bore] > 0, -sd[:, self._bore + 1], 0.0)
        pen = np.where(sd[:, self._any] > 0, -sd[:, self._any + 1], 0.0)
        self.fold(bore, pen, self.tip_depths(d, states[0]))

    def fold(self, bore: np.ndarray, pen: np.ndarray, tip_depth: np.ndarray) -> None:
        """Fold in the readings of consecutive substeps (m): the deepest part-bore and
        part-fixture penetration and the tip's depth below the entry plane after each."""
        self.max_penetration_m = max(self.max_penetration_m, float(pen.max()))
        self.max_bore_penetration_m = max(self.max_bore_penetration_m, float(bore.max()))
        self.last_bore_penetration_m = max(float(bore[-1]), 0.0)
        wall = np.where(tip_depth > self.chamfer_depth_m, bore, 0.0)  # in the straight bore
        self.max_wall_penetration_m = max(self.max_wall_penetration_m, float(wall.max()))
        if wall.max() > self.wall_threshold_m:
            self.physics_valid = False
        # Length of the run of over-threshold substeps ending at each substep, carrying
        # the run that was going on at the end of the previous call.
        over = (bore > self.bore_threshold_m) | (pen > self.gross_threshold_m)
        idx = np.arange(len(over))
        last_ok = np.maximum.accumulate(np.where(over, -1, idx))
        run = idx - last_ok
        run[last_ok < 0] += self._over_steps
        if run.max() > self.limit_steps:
            self.physics_valid = False
        self._over_steps = int(run[-1])

    def tip_depths(self, d: mujoco.MjData, states: np.ndarray) -> np.ndarray:
        """Depth of the part's tip (its body origin) below the entry plane in each of the
        (n, nstate) rollout ``states`` of the last ``step``.

        The target is a mocap body: its pose is an input, held over the rollout."""
        R_b_t = np.empty(9)
        mujoco.mju_quat2Mat(R_b_t, d.mocap_quat[self._target_mocap])
        hole_axis = R_b_t.reshape(3, 3)[:, 2]  # the target's z, out of the hole
        return -(states[:, self._source_pos] - d.mocap_pos[self._target_mocap]) @ hole_axis
