"""Motor drivers for the two tendon motors: the interface, the MuJoCo twin and Dynamixel servos.

Every driver inherits the safety layer of :class:`MotorDriver`: a command
is checked (finite), clamped to the stroke [0, stroke_mm] and slew-limited
to ``max_rate_mm_s`` relative to the previous command, whatever the caller
sends, so no backend can be driven past its limits; ``slack_ramp`` returns
both cables to slack (0 mm) at the rate limit. The runner
(:mod:`.runner`) calls ``send`` once per command period.

Displacement convention: 0 mm = slack (u = 0), stroke_mm = fully reeled
(u = 1); both cables (left, right).
"""

from __future__ import annotations

import dataclasses
import math
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from .export import zoh_commands, zoh_step_count
from .spec import CameraSpec, DynamixelSpec, HardwareError, check_post_roll_s

__all__ = ["DriverError", "Clock", "RealClock", "VirtualClock", "MotorDriver", "SimTwinDriver", "TwinResult",
           "DynamixelDriver", "make_driver"]


class DriverError(HardwareError):
    """A motor command was refused or the device did not answer; the message names the command or reply."""


class Clock(ABC):
    """Time base of a run (s from the start of the trial)."""

    @abstractmethod
    def now(self) -> float: ...

    @abstractmethod
    def sleep_until(self, t_s: float) -> None: ...


class RealClock(Clock):
    """Wall clock (``time.perf_counter``), for real motors; ``sleep_until`` sleeps to the deadline."""

    def __init__(self) -> None:
        self._t0 = time.perf_counter()

    def now(self) -> float:
        return time.perf_counter() - self._t0

    def sleep_until(self, t_s: float) -> None:
        delay = t_s - self.now()
        if delay > 0:
            time.sleep(delay)


class VirtualClock(Clock):
    """Simulated time: ``sleep_until`` jumps to the deadline (the twin, dry runs, tests)."""

    def __init__(self) -> None:
        self._t = 0.0

    def now(self) -> float:
        return self._t

    def sleep_until(self, t_s: float) -> None:
        self._t = max(self._t, float(t_s))


class MotorDriver(ABC):
    """Two displacement-controlled tendon motors behind the safety layer.

    Args:
        stroke_mm: admissible displacement range [0, stroke_mm].
        max_rate_mm_s: displacement rate limit.
        rate_hz: command rate; the slew limit per command is max_rate / rate.

    Subclasses implement ``_open``, ``_write`` (one command (2,) mm, already
    limited) and ``_close``. ``last_mm`` is the last command sent (slack
    before the first); ``n_limited`` counts commands the layer changed.
    """

    name = "driver"

    def __init__(self, stroke_mm: float, max_rate_mm_s: float, rate_hz: float):
        for label, value in (("stroke_mm", stroke_mm), ("max_rate_mm_s", max_rate_mm_s), ("rate_hz", rate_hz)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise DriverError(f"{label} must be a positive number, got {value!r}")
        self.stroke_mm = float(stroke_mm)
        self.max_rate_mm_s = float(max_rate_mm_s)
        self.rate_hz = float(rate_hz)
        self.last_mm = np.zeros(2)
        self.n_limited = 0
        self.is_open = False

    @property
    def max_step_mm(self) -> float:
        """Largest change of one command (mm)."""
        return self.max_rate_mm_s / self.rate_hz

    def open(self) -> None:
        self._open()
        self.is_open = True

    def close(self) -> None:
        if self.is_open:
            self.is_open = False
            self._close()

    def limit(self, command_mm) -> tuple[np.ndarray, bool]:
        """The command the layer lets through (stroke clamp, then slew limit) and whether it changed it."""
        cmd = np.asarray(command_mm, dtype=float).reshape(-1)
        if cmd.shape != (2,) or not np.all(np.isfinite(cmd)):
            raise DriverError(f"a command is two finite displacements (left_mm, right_mm), got {command_mm!r}")
        out = np.clip(cmd, 0.0, self.stroke_mm)
        step = self.max_step_mm
        out = np.clip(out, self.last_mm - step, self.last_mm + step)
        # the exporter's samples meet the limit up to float round-off: that is not a limited command
        changed = bool(np.any(np.abs(out - cmd) > 1e-6 * max(1.0, step)))
        return out, changed

    def send(self, left_mm: float, right_mm: float) -> tuple[np.ndarray, bool]:
        """Send one command (mm); returns (the command sent (2,), whether the safety layer changed it)."""
        if not self.is_open:
            raise DriverError(f"{self.name} driver is not open")
        out, changed = self.limit([left_mm, right_mm])
        self._write(out)
        self.last_mm = out
        self.n_limited += int(changed)
        return out, changed

    def slack_ramp(self) -> np.ndarray:
        """(m, 2) commands from ``last_mm`` down to 0 mm at the rate limit (empty when already slack)."""
        n = int(math.ceil(float(self.last_mm.max()) / self.max_step_mm - 1e-9))
        if n <= 0:
            return np.zeros((0, 2))
        k = np.arange(1, n + 1)[:, None]
        return np.maximum(self.last_mm[None, :] - k * self.max_step_mm, 0.0)

    @abstractmethod
    def _open(self) -> None: ...

    @abstractmethod
    def _write(self, command_mm: np.ndarray) -> None: ...

    @abstractmethod
    def _close(self) -> None: ...


@dataclass
class TwinResult:
    """What the twin produced.

    traj: the rollout of the file alone (Trajectory, batch of one): what the
    simulator's verdict judges; post_roll: the rollout after the file's
    last command, motors holding it, started from ``traj.final_state``
    (its times restart at 0; None without a post-roll); states: per-step
    physics states (nstep, nstate) of both, as filmed; commands: the
    normalized cable positions u (nstep, 2) of both; video_path: the video
    (None without a camera); timestep_s: the physics step (s).
    """

    traj: object
    states: np.ndarray
    commands: np.ndarray
    video_path: Optional[Path]
    post_roll: Optional[object] = None
    timestep_s: Optional[float] = None

    def filmed(self):
        """The Trajectory (batch of one) of what the video shows: the file, then the post-roll, on one time axis."""
        return self.traj if self.post_roll is None else _concat(self.traj, self.post_roll, self.timestep_s)


def _concat(a, b, dt: float):
    """Trajectory ``a`` continued by ``b`` (started from ``a.final_state``: b's step 0 is a's step n), dt in s.

    ``times`` (nstep,) is rebuilt, the per-batch ``diverged`` (nbatch,) and
    ``final_state`` (nbatch, nstate) are combined; every other field is
    time-indexed (nbatch, nstep, ...) and joined along the step axis.
    """
    per_batch = ("times", "diverged", "final_state")
    per_step = {f.name: np.concatenate([getattr(a, f.name), getattr(b, f.name)], axis=1)
                for f in dataclasses.fields(a) if f.name not in per_batch}
    return dataclasses.replace(a, times=dt * np.arange(len(a.times) + len(b.times)),
                               diverged=a.diverged | b.diverged, final_state=b.final_state, **per_step)


class SimTwinDriver(MotorDriver):
    """The digital twin: MuJoCo executes the commands (zero-order hold at the command rate) and the
    overhead camera films it.

    Commands are collected as they are sent; :meth:`finish` runs the whole
    trial in one ``mujoco.rollout`` call (one call per horizon keeps the
    solver's warm start, see the engine) and renders the video. Args:
    engine: RolloutEngine of the scene; object_xz: object start (m);
    obstacle: optional ObstacleSpec; camera: CameraSpec or None for no video;
    video_path: where to write it; video_fps: its frame rate (default the
    camera's ``execution_fps``); motor: the MotorSpec of the simulated
    motors (None: ideal motors at the held command); post_roll_s: how long
    it films on after the last command, the motors holding it (default
    the camera's ``post_roll_s``; no post-roll without a camera).
    """

    name = "sim"

    def __init__(self, engine, object_xz, stroke_mm: float, max_rate_mm_s: float, rate_hz: float,
                 obstacle=None, camera: Optional[CameraSpec] = None, video_path: Optional[Path] = None,
                 video_fps: Optional[float] = None, motor=None, post_roll_s: Optional[float] = None):
        super().__init__(stroke_mm, max_rate_mm_s, rate_hz)
        if camera is not None and video_path is None:
            raise DriverError("the twin's camera needs a video_path")
        self.engine, self.object_xz, self.obstacle = engine, tuple(object_xz), obstacle
        self.camera, self.video_path = camera, (Path(video_path) if video_path is not None else None)
        self.video_fps = video_fps if video_fps is not None else (camera.execution_fps if camera else None)
        self.motor = motor  # MotorSpec: the simulated motors' hold and rate limit (None: ideal)
        if post_roll_s is None:
            post_roll_s = camera.post_roll_s if camera is not None else 0.0
        post_roll_s = check_post_roll_s(post_roll_s, "post_roll_s", DriverError)
        self.post_roll_s = post_roll_s if camera is not None else 0.0  # only the video needs it
        self.sent: list[np.ndarray] = []

    def _open(self) -> None:
        self.sent = []

    def _write(self, command_mm: np.ndarray) -> None:
        self.sent.append(command_mm.copy())

    def _close(self) -> None:
        pass

    def finish(self) -> TwinResult:
        """Simulate the commands sent so far, then the post-roll, and film both."""
        if not self.sent:
            raise DriverError("the twin has no commands to execute")
        mm = np.array(self.sent)
        duration = len(mm) / self.rate_hz
        dt = self.engine.timestep
        # through the post-roll the motors hold the last setpoint (a rate-limited one still moving keeps going
        # to it): the file with its last command repeated. The hold is causal, so the first n_file steps are
        # the file's alone, and the verdict's rollout and the filmed one execute the same commands
        n_hold = int(math.ceil(self.post_roll_s * self.rate_hz)) + 1
        held = np.vstack([mm, np.repeat(mm[-1:], n_hold, axis=0)])
        commands = zoh_commands(np.arange(len(held)) / self.rate_hz, held, self.stroke_mm, dt,
                                duration_s=duration + self.post_roll_s, motor=self.motor)
        n_file = zoh_step_count(duration, dt)
        traj, states = self.engine.run_with_states(commands[None, :n_file], self.object_xz, self.obstacle)
        states, post = states[0], None
        if len(commands) > n_file:
            # a second rollout from the file's final state (the solver's warm start restarts, as for the
            # retention test's continuation): the file's own rollout, the verdict's, is untouched
            post, post_states = self.engine.run_with_states(commands[None, n_file:], obstacle=self.obstacle,
                                                            initial_state=traj.final_state)
            states = np.concatenate([states, post_states[0]])
        path = None
        if self.camera is not None:
            from ..viz.video import render_states

            path = render_states(self.engine, states, self.video_path, self.camera, obstacle=self.obstacle,
                                 fps=self.video_fps)
        return TwinResult(traj=traj, states=states, commands=commands, video_path=path, post_roll=post, timestep_s=dt)


def _signed32(value: int) -> int:
    return value - (1 << 32) if value >= (1 << 31) else value


class DynamixelDriver(MotorDriver):
    """Two Dynamixel servos (protocol 2.0) in position control, cables on spools.

    mm -> ticks: ``zero + direction * mm / (2 pi r) * ticks_per_rev`` with
    the spool radius r. On open: ping both IDs, torque off, set the
    operating mode, read the present positions (the slack zero when
    ``zero_at_open``), torque on. Each command is one GroupSyncWrite of both
    goal positions. ``dry_run`` opens no port and sends nothing; the ticks
    that would have gone out are kept in ``ticks_sent``. Close: torque off
    (the runner has ramped both cables to slack before), port closed.
    """

    name = "dynamixel"
    TORQUE_ON, TORQUE_OFF = 1, 0

    def __init__(self, spec: DynamixelSpec, stroke_mm: float, max_rate_mm_s: float, rate_hz: float,
                 dry_run: bool = False):
        super().__init__(stroke_mm, max_rate_mm_s, rate_hz)
        self.spec, self.dry_run = spec, bool(dry_run)
        self.zero = np.array(spec.zero_ticks, dtype=np.int64)
        self.ticks_sent: list[np.ndarray] = []
        span = self.ticks_per_mm * self.stroke_mm
        if spec.operating_mode == 3 and span > spec.ticks_per_rev - 1:
            raise DriverError(f"a {self.stroke_mm} mm stroke is {span:.0f} ticks on a {spec.spool_radius_m} m "
                              f"spool, more than one turn: use operating_mode 4 (extended position)")
        self._port = self._packet = self._sync = None

    @property
    def ticks_per_mm(self) -> float:
        return self.spec.ticks_per_rev / (2 * math.pi * self.spec.spool_radius_m * 1000.0)

    def mm_to_ticks(self, mm) -> np.ndarray:
        """(2,) goal positions (ticks) of displacements (2,) mm."""
        d = np.asarray(self.spec.direction, dtype=float)
        return self.zero + np.rint(d * np.asarray(mm, dtype=float) * self.ticks_per_mm).astype(np.int64)

    def ticks_to_mm(self, ticks) -> np.ndarray:
        d = np.asarray(self.spec.direction, dtype=float)
        return (np.asarray(ticks, dtype=float) - self.zero) / (d * self.ticks_per_mm)

    def _check(self, result, error, what: str) -> None:
        from dynamixel_sdk import COMM_SUCCESS

        if result != COMM_SUCCESS:
            raise DriverError(f"{what}: {self._packet.getTxRxResult(result)}")
        if error:
            raise DriverError(f"{what}: device error {self._packet.getRxPacketError(error)}")

    def _open(self) -> None:
        self.ticks_sent = []
        if self.dry_run:
            return
        from dynamixel_sdk import GroupSyncWrite, PacketHandler, PortHandler

        s = self.spec
        self._port = PortHandler(s.port)
        try:
            opened = self._port.openPort()
        except Exception as err:  # noqa: BLE001 - pyserial raises SerialException / OSError
            raise DriverError(f"cannot open the serial port {s.port!r}: {err}") from None
        if not opened:
            raise DriverError(f"cannot open the serial port {s.port!r}")
        try:
            if not self._port.setBaudRate(s.baudrate):
                raise DriverError(f"cannot set baud rate {s.baudrate} on {s.port!r}")
            self._packet = PacketHandler(2.0)
            present = []
            for dxl_id in s.ids:
                _, result, error = self._packet.ping(self._port, dxl_id)
                self._check(result, error, f"ping ID {dxl_id} on {s.port}")
                # the operating mode can only change with torque off
                self._check(*self._packet.write1ByteTxRx(self._port, dxl_id, s.addr_torque_enable, self.TORQUE_OFF),
                            f"torque off ID {dxl_id}")
                self._check(*self._packet.write1ByteTxRx(self._port, dxl_id, s.addr_operating_mode,
                                                         s.operating_mode), f"operating mode ID {dxl_id}")
                value, result, error = self._packet.read4ByteTxRx(self._port, dxl_id, s.addr_present_position)
                self._check(result, error, f"present position ID {dxl_id}")
                present.append(_signed32(value))
            if s.zero_at_open:
                self.zero = np.array(present, dtype=np.int64)
            for dxl_id in s.ids:
                self._check(*self._packet.write1ByteTxRx(self._port, dxl_id, s.addr_torque_enable, self.TORQUE_ON),
                            f"torque on ID {dxl_id}")
            self._sync = GroupSyncWrite(self._port, self._packet, s.addr_goal_position, 4)
        except BaseException:
            self._port.closePort()
            raise

    def _write(self, command_mm: np.ndarray) -> None:
        ticks = self.mm_to_ticks(command_mm)
        self.ticks_sent.append(ticks)
        if self.dry_run:
            return
        from dynamixel_sdk import COMM_SUCCESS

        self._sync.clearParam()
        for dxl_id, tick in zip(self.spec.ids, ticks, strict=True):
            if not self._sync.addParam(dxl_id, list(int(tick).to_bytes(4, "little", signed=True))):
                raise DriverError(f"cannot queue goal position {int(tick)} for ID {dxl_id}")
        result = self._sync.txPacket()
        if result != COMM_SUCCESS:
            raise DriverError(f"goal positions {ticks.tolist()}: {self._packet.getTxRxResult(result)}")

    def read_present_mm(self) -> np.ndarray:
        """(2,) present displacements (mm) read back from the motors (the command in a dry run)."""
        if self.dry_run:
            return self.last_mm.copy()
        ticks = []
        for dxl_id in self.spec.ids:
            value, result, error = self._packet.read4ByteTxRx(self._port, dxl_id, self.spec.addr_present_position)
            self._check(result, error, f"present position ID {dxl_id}")
            ticks.append(_signed32(value))
        return self.ticks_to_mm(ticks)

    def _close(self) -> None:
        if self.dry_run or self._port is None:
            return
        try:
            for dxl_id in self.spec.ids:
                self._packet.write1ByteTxRx(self._port, dxl_id, self.spec.addr_torque_enable, self.TORQUE_OFF)
        finally:
            self._port.closePort()


def make_driver(backend: str, hw, stroke_mm: float, dry_run: bool = False, **twin) -> MotorDriver:
    """The configured driver: ``sim`` (the twin; ``twin`` kwargs: engine, object_xz, obstacle, camera,
    video_path) or ``dynamixel`` (``hw.dynamixel``). ``hw`` is a HardwareConfig."""
    ex = hw.export
    if backend == "sim":
        return SimTwinDriver(stroke_mm=stroke_mm, max_rate_mm_s=ex.max_rate_mm_s, rate_hz=ex.rate_hz, **twin)
    if backend == "dynamixel":
        return DynamixelDriver(hw.dynamixel, stroke_mm, ex.max_rate_mm_s, ex.rate_hz, dry_run=dry_run)
    raise DriverError(f"unknown backend {backend!r}; known: sim, dynamixel")
