"""Progress that reaches a log: plain lines when the output is not a terminal.

On a terminal the package shows tqdm bars (:func:`spirob_olr.optim.base.progress_enabled`);
under ``nohup``, CI, a log file or a test run a bar prints nothing useful, so
long loops report through a :class:`ProgressLog` instead: one line per
finished unit, or at most one line every ``min_interval_s``, each with
done/total, successes so far, the elapsed time and the estimated time left::

    with ProgressLog(total=len(conditions), desc="experts grasp", every_unit=True) as log:
        for record in results:
            log.update(success=record["success"])

prints ``experts grasp: 3/20 done, 2 successes, 1m40s elapsed, ~9m27s left``.
``SPIROB_OLR_QUIET=1`` silences it, as it silences the bars.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Callable, Optional, TextIO

__all__ = ["ProgressLog", "log_progress_enabled", "format_duration"]


def log_progress_enabled(stream: Optional[TextIO] = None) -> bool:
    """Plain progress lines where a bar would not show: ``stream`` (default stderr) is not a terminal,
    and SPIROB_OLR_QUIET is not set."""
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    return not (isatty is not None and isatty()) and not os.environ.get("SPIROB_OLR_QUIET")


def format_duration(seconds: float) -> str:
    """'42s', '3m05s', '2h07m' (seconds >= 0)."""
    s = int(round(max(seconds, 0.0)))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{s % 3600 // 60:02d}m"


class ProgressLog:
    """Counts finished units and their successes; writes a plain line when one is due.

    Args:
        total: units expected (conditions, rollouts); a line says done/total.
        desc: what is counted, the line's prefix.
        stream: where lines go (default: stderr at construction).
        min_interval_s: at most one line per this many seconds (the first
            after this long), unless ``every_unit``.
        every_unit: one line per :meth:`update` (for units that each take a
            while, e.g. one condition's search).
        enabled: write lines; default :func:`log_progress_enabled` of ``stream``.
        clock: seconds, monotonic (default time.monotonic).

    The estimated time left is the mean time per finished unit so far times
    the units left.
    """

    def __init__(self, total: int, desc: str = "progress", stream: Optional[TextIO] = None,
                 min_interval_s: float = 30.0, every_unit: bool = False, enabled: Optional[bool] = None,
                 clock: Optional[Callable[[], float]] = None):
        if int(total) != total or total < 0:
            raise ValueError(f"ProgressLog: total must be a non-negative integer, got {total!r}")
        if not min_interval_s >= 0:
            raise ValueError(f"ProgressLog: min_interval_s must be >= 0 seconds, got {min_interval_s!r}")
        self.total, self.desc = int(total), desc
        self.stream = sys.stderr if stream is None else stream
        self.min_interval_s, self.every_unit = float(min_interval_s), bool(every_unit)
        self.enabled = log_progress_enabled(self.stream) if enabled is None else bool(enabled)
        self.clock = time.monotonic if clock is None else clock
        self.done, self.successes = 0, 0
        self.start = self.last_line = self.clock()

    def update(self, n: int = 1, success: "bool | int" = 0) -> None:
        """``n`` more units finished, ``success`` of them successful (a bool counts as 0 or 1)."""
        self.done += int(n)
        self.successes += int(success)
        now = self.clock()
        if self.every_unit or now - self.last_line >= self.min_interval_s:
            self.write(now)

    def line(self, now: Optional[float] = None) -> str:
        """The current progress line (no newline)."""
        elapsed = (self.clock() if now is None else now) - self.start
        text = (f"{self.desc}: {self.done}/{self.total} done, {self.successes} "
                f"success{'' if self.successes == 1 else 'es'}, {format_duration(elapsed)} elapsed")
        if 0 < self.done < self.total:
            text += f", ~{format_duration(elapsed / self.done * (self.total - self.done))} left"
        return text

    def write(self, now: Optional[float] = None) -> None:
        """Write the current line now (when enabled)."""
        now = self.clock() if now is None else now
        self.last_line = now
        if self.enabled:
            print(self.line(now), file=self.stream, flush=True)

    def close(self) -> None:
        """A last line, unless the last update already wrote the final count."""
        if self.enabled and not (self.every_unit and self.done > 0):
            self.write()

    def __enter__(self) -> "ProgressLog":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
