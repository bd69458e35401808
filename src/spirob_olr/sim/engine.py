"""Batched open-loop rollouts with ``mujoco.rollout``.

The engine is the only place that touches MuJoCo state. It takes a batch of
tendon command arrays and one task scene (object start, optional obstacle)
and returns a :class:`Trajectory` of numpy arrays in the x-z task plane.
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass
from typing import Optional

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

from ..robot.mjcf import SPOOL_GAP_M, ObstacleSpec, SceneSpec, build_scene

__all__ = ["RolloutEngine", "Trajectory", "DIVERGENCE_SPEED_MPS", "DIVERGENCE_EXTENT_M"]

# A state outside these bounds is unphysical for a half-metre robot driven by
# ~100 N cables: such a rollout is flagged as diverged.
DIVERGENCE_SPEED_MPS = 50.0
DIVERGENCE_EXTENT_M = 5.0


@dataclass(frozen=True)
class Trajectory:
    """Batched rollout record, sampled at every physics step.

    Index k of every time axis is the state at ``times[k] = k * dt`` (k = 0
    is the initial state). Positions are (x, z) in metres in the task plane,
    robot base at the origin; velocities in m/s.

    times: (nstep,) s
    commands: (nbatch, nstep, 2) normalized tendon commands (u_L, u_R) in [0, 1]
    tip: (nbatch, nstep, 2) tip position
    body: (nbatch, nstep, N, 2) evenly spaced centreline samples, base to tip
    object_pos: (nbatch, nstep, 2) object centre
    object_vel: (nbatch, nstep, 2) object centre velocity
    unit_contact: (nbatch, nstep, n_units) bool, unit i touches the object
    joint_angle: (nbatch, nstep, n_units) rad, positive bends toward the left
    tendon_force: (nbatch, nstep, 2) N, cable tension (left, right), >= 0
    cable_length: (nbatch, nstep, 2) m, length of each cable (left, right)
        in the robot, from the mount's guide point to the tip; while taut it
        shortens exactly as its spool reels in
    motor_force: (nbatch, nstep, 2) N, each servo's force on its spool
        (drive plus back-EMF, after the current limit; > 0 reels in)
    diverged: (nbatch,) bool; True when the rollout produced NaN, an
        unphysical state, or MuJoCo reset it (time stopped advancing). The
        arrays of a diverged rollout are not meaningful and must be scored
        as failures.
    final_state: (nbatch, nstate) full physics state after the last step,
        to continue a rollout (e.g. the grasp retention test).
    """

    times: np.ndarray
    commands: np.ndarray
    tip: np.ndarray
    body: np.ndarray
    object_pos: np.ndarray
    object_vel: np.ndarray
    unit_contact: np.ndarray
    joint_angle: np.ndarray
    tendon_force: np.ndarray
    cable_length: np.ndarray
    motor_force: np.ndarray
    diverged: np.ndarray
    final_state: np.ndarray

    @property
    def contact(self) -> np.ndarray:
        """(nbatch, nstep) bool: any robot unit touches the object."""
        return self.unit_contact.any(axis=-1)

    @property
    def nbatch(self) -> int:
        return int(self.tip.shape[0])

    def select(self, index) -> "Trajectory":
        """The sub-batch ``index`` (an int keeps a batch axis of 1)."""
        idx = [index] if isinstance(index, (int, np.integer)) else index
        fields = {k: v if k == "times" else v[idx] for k, v in self.__dict__.items()}
        return Trajectory(**fields)


class RolloutEngine:
    """Runs batches of open-loop tendon commands on one scene.

    Args:
        scene: robot design, object, physics options and default obstacle.
        nthread: worker threads for ``mujoco.rollout`` (1 = serial).

    The per-thread MjData are created once and reused; every rollout starts
    from an explicit initial state and a zero solver warm start, so results
    do not depend on which thread ran which rollout.
    """

    def __init__(self, scene: SceneSpec, nthread: int = 1):
        if int(nthread) != nthread or nthread < 1:
            raise ValueError(f"nthread must be a positive integer, got {nthread!r}")
        self.scene = scene
        self.nthread = int(nthread)
        self.xml = build_scene(scene)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self._datas = [mujoco.MjData(self.model) for _ in range(self.nthread)]
        self._pool = mj_rollout.Rollout(nthread=self.nthread) if self.nthread > 1 else None
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nstate = mujoco.mj_stateSize(self.model, self._spec)
        m = self.model
        self.n_units = sum(1 for i in range(m.nbody) if m.body(i).name.startswith("unit"))
        self.n_samples = scene.design.n_body_samples
        self._sensor = {m.sensor(i).name: slice(m.sensor_adr[i], m.sensor_adr[i] + m.sensor_dim[i])
                        for i in range(m.nsensor)}
        self._touch = np.array([m.sensor_adr[m.sensor(f"touch{i}").id] for i in range(self.n_units)])
        self._samples = np.array([m.sensor_adr[m.sensor(f"sample{j}").id] for j in range(self.n_samples)])
        self._object_qpos = m.jnt_qposadr[m.joint("object_x").id]
        self._spool_qpos = np.array([m.jnt_qposadr[m.joint(f"spool_{side}").id] for side in ("left", "right")])
        self._stroke_m = scene.design.stroke_mm / 1000.0
        self._obstacle_body = m.body("obstacle").id
        self._obstacle_geom = m.geom("obstacle").id
        self._qpos_adr_state = 1  # FULLPHYSICS state = [time, qpos, qvel, act, ...]

    @property
    def timestep(self) -> float:
        return float(self.model.opt.timestep)

    def finer(self, divisor: int) -> "RolloutEngine":
        """An engine of the same scene at ``timestep / divisor`` (built once, then cached on this engine)."""
        if int(divisor) != divisor or divisor < 1:
            raise ValueError(f"timestep divisor must be a positive integer, got {divisor!r}")
        if divisor == 1:
            return self
        cache = self.__dict__.setdefault("_finer", {})
        if divisor not in cache:
            sim = dataclasses.replace(self.scene.sim, timestep_s=self.scene.sim.timestep_s / divisor)
            cache[divisor] = RolloutEngine(dataclasses.replace(self.scene, sim=sim), self.nthread)
        return cache[divisor]

    def nstep_for(self, horizon_s: float) -> int:
        """Number of physics steps covering ``horizon_s`` seconds."""
        return int(round(horizon_s / self.timestep))

    def initial_state(self, object_xz) -> np.ndarray:
        """Full physics state (nstate,) with the robot straight at rest and the object at ``object_xz`` (m)."""
        data = mujoco.MjData(self.model)
        data.qpos[self._object_qpos] = object_xz[0]
        data.qpos[self._object_qpos + 1] = object_xz[1]
        state = np.empty(self.nstate)
        mujoco.mj_getState(self.model, data, state, self._spec)
        return state

    def model_for(self, obstacle: Optional[ObstacleSpec]) -> mujoco.MjModel:
        """The engine's model, or a copy with the obstacle moved into place."""
        if obstacle is None:
            return self.model
        m = copy.copy(self.model)
        m.body_pos[self._obstacle_body] = [obstacle.x_m, 0.0, obstacle.z_m]
        m.geom_size[self._obstacle_geom, 0] = obstacle.radius_m
        return m

    def run(
        self,
        commands: np.ndarray,
        object_xz=None,
        obstacle: Optional[ObstacleSpec] = None,
        initial_state: Optional[np.ndarray] = None,
        object_force: Optional[np.ndarray] = None,
    ) -> Trajectory:
        """Roll out every command sequence.

        Args:
            commands: (nbatch, nstep, 2) tendon commands (u_L, u_R); values are
                clipped to [0, 1] by the actuators' control range.
            object_xz: object start (x, z) in metres, robot straight at rest;
                or pass ``initial_state`` instead.
            obstacle: optional stationary cylinder for this scene.
            initial_state: (nbatch, nstate) full physics states to start from
                (e.g. ``Trajectory.final_state``); times restart at zero.
            object_force: optional (nbatch, nstep, 2) external force (x, z) in N
                applied to the object centre.
        """
        return self._trajectory(*self._simulate(commands, object_xz, obstacle, initial_state, object_force))

    def run_with_states(
        self,
        commands: np.ndarray,
        object_xz=None,
        obstacle: Optional[ObstacleSpec] = None,
        initial_state: Optional[np.ndarray] = None,
    ) -> tuple[Trajectory, np.ndarray]:
        """:meth:`run`, plus the full physics state at every time of the trajectory (for rendering a rollout).

        Returns ``(traj, states)``: states (nbatch, nstep, nstate) are
        mjSTATE_FULLPHYSICS vectors ([time, qpos, qvel, act, ...]) with
        ``states[:, k]`` the state at ``traj.times[k]`` (k = 0 is the initial
        state), the same time axis as the Trajectory's. :attr:`qpos_slice`
        picks the joint positions. The rollout is the same as :meth:`run`'s.
        """
        commands, init, state, sensor = self._simulate(commands, object_xz, obstacle, initial_state, None)
        states = np.concatenate([init[:, None, :], state[:, :-1, :]], axis=1)
        return self._trajectory(commands, init, state, sensor), states

    @property
    def qpos_slice(self) -> slice:
        """Where qpos (nq,) sits in a full physics state vector (after the time entry)."""
        return slice(self._qpos_adr_state, self._qpos_adr_state + self.model.nq)

    def _simulate(self, commands, object_xz, obstacle, initial_state, object_force):
        """One ``mujoco.rollout`` call: returns (commands, initial states, states, sensordata)."""
        commands = np.ascontiguousarray(commands, dtype=np.float64)
        if commands.ndim != 3 or commands.shape[2] != 2:
            raise ValueError(f"commands must have shape (nbatch, nstep, 2), got {commands.shape}")
        if not np.all(np.isfinite(commands)):
            raise ValueError("commands contain NaN or infinite values")
        nbatch, nstep, _ = commands.shape
        model = self.model_for(obstacle)
        if initial_state is None:
            if object_xz is None:
                raise ValueError("give object_xz or initial_state")
            init = np.tile(self.initial_state(object_xz), (nbatch, 1))
            # each spool starts at its first command, at most where the straight body's cable is just taut
            init[:, self._qpos_adr_state + self._spool_qpos] = self._stroke_m * np.clip(
                commands[:, 0], 0.0, self.scene.sim.slack_fraction)
        else:
            init = np.array(initial_state, dtype=np.float64).reshape(nbatch, self.nstate)
            init[:, 0] = 0.0
        # the two back-EMF actuators take no control: zeros after the two servo setpoints
        control = np.concatenate([commands, np.zeros((nbatch, nstep, self.model.nu - 2))], axis=2)
        spec = mujoco.mjtState.mjSTATE_CTRL
        if object_force is not None:
            qfrc = np.zeros((nbatch, nstep, self.model.nv))
            dof = self.model.jnt_dofadr[self.model.joint("object_x").id]
            qfrc[:, :, dof:dof + 2] = object_force
            control = np.concatenate([control, qfrc], axis=2)
            spec = spec | mujoco.mjtState.mjSTATE_QFRC_APPLIED
        warm = np.zeros((nbatch, self.model.nv))
        runner = mj_rollout.rollout if self._pool is None else self._pool.rollout
        datas = self._datas[0] if self._pool is None else self._datas
        state, sensor = runner(model, datas, init, control, control_spec=int(spec), initial_warmstart=warm)
        return commands, init, state, sensor

    def _trajectory(self, commands: np.ndarray, init: np.ndarray, state: np.ndarray,
                    sensor: np.ndarray) -> Trajectory:
        nbatch, nstep, _ = commands.shape
        dt = self.timestep
        xz = [0, 2]

        def frame(name):
            return sensor[:, :, self._sensor[name]][..., xz]

        body_idx = self._samples[:, None] + np.array(xz)[None, :]
        body = sensor[:, :, body_idx]  # (nbatch, nstep, N, 2)
        tip, obj_pos, obj_vel = frame("tip"), frame("object_pos"), frame("object_vel")
        # state[k] is after step k+1, so the joint angle at time k*dt is state[k-1] (init for k = 0)
        joints = self._qpos_adr_state + np.arange(self.n_units)
        joint_angle = np.concatenate([init[:, None, joints], state[:, :-1, joints]], axis=1)
        tension = sensor[:, :, np.r_[self._sensor["tension_left"], self._sensor["tension_right"]]]
        # the cable in the robot: spool-to-tip path less the spool's travel and its gap to the mount
        cable = (sensor[:, :, np.r_[self._sensor["path_left"], self._sensor["path_right"]]]
                 - sensor[:, :, np.r_[self._sensor["spool_left"], self._sensor["spool_right"]]] - SPOOL_GAP_M)

        expected_time = dt * np.arange(1, nstep + 1)
        finite = np.isfinite(state).all(axis=(1, 2)) & np.isfinite(sensor).all(axis=(1, 2))
        time_ok = np.abs(state[:, :, 0] - expected_time).max(axis=1) < 0.5 * dt
        # NaN compares False, so a NaN sample fails the bound; no nan_to_num copies (serial work on every batch)
        bounded = ((np.abs(body) < DIVERGENCE_EXTENT_M).all(axis=(1, 2, 3))
                   & (np.abs(obj_pos) < DIVERGENCE_EXTENT_M).all(axis=(1, 2))
                   & (np.abs(obj_vel) < DIVERGENCE_SPEED_MPS).all(axis=(1, 2)))
        diverged = ~(finite & time_ok & bounded)
        return Trajectory(
            times=dt * np.arange(nstep),
            commands=commands,
            tip=tip,
            body=body,
            object_pos=obj_pos,
            object_vel=obj_vel,
            unit_contact=sensor[:, :, self._touch] > 0,
            joint_angle=joint_angle,
            tendon_force=tension,
            cable_length=cable,
            motor_force=sensor[:, :, np.r_[self._sensor["motor_left"], self._sensor["motor_right"]]],
            diverged=diverged,
            final_state=state[:, -1].copy(),
        )
