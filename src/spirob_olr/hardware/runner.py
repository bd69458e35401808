"""Execute one exported trial on a motor driver, at its command rate, with a logged, safe shutdown.

The runner paces the commands on a clock (wall clock for real motors,
virtual time for the twin and dry runs), sends each through the driver's
safety layer, and logs the planned time, the send time, the command asked
for and the command sent. Whatever happens (end of the trial, Ctrl-C, a
device error), both cables are ramped back to slack at the rate limit
before the driver is closed; an interrupted trial is logged as such and the
exception is re-raised.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

from .drivers import Clock, DriverError, MotorDriver, SimTwinDriver

__all__ = ["ExecutionLog", "execute_trial", "write_log", "read_log"]


@dataclass
class ExecutionLog:
    """The record of one execution.

    planned_s: (n,) command times of the trial (s); sent_s: (n,) clock time
    at which each was sent (s); requested_mm, sent_mm: (n, 2) commands asked
    for and let through; limited: (n,) bool, the safety layer changed the
    command; slack_mm: (m, 2) the ramp back to slack; completed: every
    command was sent; error: why not (exception type and message);
    video_path: the trial's video (the twin's, or one supplied for a real
    run); extra: backend details (e.g. Dynamixel ticks).
    """

    trial_id: str
    backend: str
    dry_run: bool
    rate_hz: float
    planned_s: list = field(default_factory=list)
    sent_s: list = field(default_factory=list)
    requested_mm: list = field(default_factory=list)
    sent_mm: list = field(default_factory=list)
    limited: list = field(default_factory=list)
    slack_mm: list = field(default_factory=list)
    completed: bool = False
    error: Optional[str] = None
    video_path: Optional[str] = None
    extra: dict = field(default_factory=dict)

    @property
    def n_limited(self) -> int:
        return int(np.sum(self.limited))

    def to_dict(self) -> dict:
        return {"trial_id": self.trial_id, "backend": self.backend, "dry_run": self.dry_run, "rate_hz": self.rate_hz,
                "completed": self.completed, "error": self.error, "video_path": self.video_path,
                "n_commands": len(self.sent_mm), "n_limited": self.n_limited,
                "planned_s": list(map(float, self.planned_s)), "sent_s": list(map(float, self.sent_s)),
                "requested_mm": np.asarray(self.requested_mm, dtype=float).reshape(-1, 2).tolist(),
                "sent_mm": np.asarray(self.sent_mm, dtype=float).reshape(-1, 2).tolist(),
                "limited": [bool(v) for v in self.limited],
                "slack_mm": np.asarray(self.slack_mm, dtype=float).reshape(-1, 2).tolist(), "extra": self.extra}


def _check_grid(times_s: np.ndarray, rate_hz: float) -> None:
    expected = np.arange(times_s.size) / rate_hz
    if times_s.size == 0 or np.abs(times_s - expected).max() > 0.25 / rate_hz:
        raise DriverError(f"trial times must be k / {rate_hz:g} s (the driver's command rate), starting at 0")


def execute_trial(driver: MotorDriver, times_s, displacement_mm, clock: Clock, trial_id: str,
                  video_path: Optional[str] = None):
    """Send every command of a trial at its time; returns (ExecutionLog, twin result or None).

    times_s: (n,) = k / driver.rate_hz; displacement_mm: (n, 2). For the
    twin (SimTwinDriver) the trial is simulated and filmed (with its
    post-roll) after the last command, before the return to slack, and its
    TwinResult comes back.
    """
    times = np.asarray(times_s, dtype=float)
    mm = np.asarray(displacement_mm, dtype=float)
    if mm.shape != (times.size, 2):
        raise DriverError(f"need displacements (n, 2) for n = {times.size} times, got {mm.shape}")
    _check_grid(times, driver.rate_hz)
    log = ExecutionLog(trial_id=trial_id, backend=driver.name, dry_run=bool(getattr(driver, "dry_run", False)),
                       rate_hz=driver.rate_hz, video_path=video_path)
    twin = None
    driver.open()
    try:
        try:
            for t, cmd in zip(times, mm, strict=True):
                clock.sleep_until(float(t))
                log.sent_s.append(clock.now())
                sent, changed = driver.send(float(cmd[0]), float(cmd[1]))
                log.planned_s.append(float(t))
                log.requested_mm.append(cmd.tolist())
                log.sent_mm.append(sent.tolist())
                log.limited.append(changed)
            if isinstance(driver, SimTwinDriver):
                twin = driver.finish()
                log.video_path = str(twin.video_path) if twin.video_path is not None else video_path
            log.completed = True
        except BaseException as err:  # Ctrl-C (KeyboardInterrupt) included: slack first, then re-raise
            log.error = f"{type(err).__name__}: {err}"
            raise
        finally:
            _return_to_slack(driver, clock, log, times[-1] if times.size else 0.0)
            ticks = getattr(driver, "ticks_sent", None)
            if ticks:
                log.extra["ticks_sent"] = np.asarray(ticks).tolist()
    finally:
        driver.close()
    return log, twin


def _return_to_slack(driver: MotorDriver, clock: Clock, log: ExecutionLog, t_end: float) -> None:
    """Ramp both cables to 0 mm at the rate limit, one command per period after the last."""
    if not driver.is_open:
        return
    t = max(clock.now(), t_end)
    period = 1.0 / driver.rate_hz
    for k, cmd in enumerate(driver.slack_ramp(), start=1):
        clock.sleep_until(t + k * period)
        sent, _ = driver.send(float(cmd[0]), float(cmd[1]))
        log.slack_mm.append(sent.tolist())
    if not math.isclose(float(driver.last_mm.max()), 0.0, abs_tol=1e-9):
        raise DriverError(f"cables did not reach slack: last command {driver.last_mm.tolist()} mm")


def write_log(log: ExecutionLog, path: Path) -> Path:
    """``log`` as JSON to ``path``; a video inside the log's folder is named relative to it, so the committed
    log is the same on every machine and in every checkout."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = log.to_dict()
    video = Path(data["video_path"]).resolve() if data["video_path"] else None
    if video is not None and video.is_relative_to(path.parent.resolve()):
        data["video_path"] = video.relative_to(path.parent.resolve()).as_posix()
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")  # then renamed: a stop never leaves half a file
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, path)
    return path


def read_log(path: Path) -> dict:
    return json.loads(Path(path).read_text())
