"""Clean stops of a pipeline process: SIGTERM and SIGINT end the work, its workers and its bookkeeping.

:func:`arm_clean_stop` (called once per stage process, see ``stages/common.py``)

- asks Linux to send this process SIGTERM when its parent dies (``prctl(PR_SET_PDEATHSIG)``), so a
  stage dies with the ``dvc repro`` that started it (DVC does not forward SIGTERM to its stage). DVC runs
  the stage through ``$SHELL -c`` (``/bin/sh`` where SHELL is unset, as in CI): bash execs the command, but
  dash stays in between as the parent, so a thread also watches the first ancestor that is not a shell;
- on SIGTERM or SIGINT terminates the worker processes at once, then raises :class:`StopRequested` (a
  ``SystemExit`` with code 143 or 130, no traceback) in the main thread, so ``finally`` blocks and context
  managers run: joblib gives up on its dead workers, dask's cluster context closes, and the MLflow run ends
  ``KILLED`` (``tracking.start_stage_run``);
- at exit after such a stop, terminates any descendant process still alive (a worker nobody
  aborted), sparing the resource trackers, which exit by themselves with this process.

A signal arriving during a write to the tracking store is raised when the write ends
(:func:`~spirob_olr.tracking.raise_after_write`): a write cut in half kept the SQLite store locked.

Records are written atomically (``parallel.write_json_atomic``), so a stop never leaves a
half-written one; a stop signal inside a :func:`deferred_stop` block (a stage swapping its finished output
folder in for the old one) is raised when the block ends.
"""

from __future__ import annotations

import atexit
import ctypes
import os
import signal
import sys
import threading
import time

import psutil

from ..tracking import raise_after_write, uninterrupted

__all__ = ["StopRequested", "die_with_parent", "launcher", "terminate_descendants", "arm_clean_stop",
           "deferred_stop", "STOP_SIGNALS"]

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT)
SHELLS = frozenset({"sh", "dash", "bash", "zsh", "fish"})
WATCH_PERIOD_S = 0.5


class StopRequested(SystemExit):
    """SIGTERM or SIGINT arrived: the process exits with code 128 + signal number (143, 130), as a shell
    reports a kill."""

    def __init__(self, signum: int):
        super().__init__(128 + signum)
        self.signum = signum


def die_with_parent(signum: int = signal.SIGTERM) -> bool:
    """Have the kernel send ``signum`` to this process when its parent process exits; False off Linux.

    The setting survives ``exec`` but not ``fork``: worker processes do not inherit it (they are
    terminated by the stop handler instead).
    """
    if not sys.platform.startswith("linux"):
        return False
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, int(signum), 0, 0, 0) != 0:
        errno = ctypes.get_errno()
        raise OSError(errno, f"prctl(PR_SET_PDEATHSIG) failed: {os.strerror(errno)}")
    return True


def _is_command_shell(process: psutil.Process) -> bool:
    """A non-interactive shell running one command line (``sh -c '...'``), as DVC starts a stage."""
    try:
        return process.name() in SHELLS and "-c" in process.cmdline()[1:]
    except psutil.Error:
        return False


def launcher(process: psutil.Process | None = None) -> psutil.Process | None:
    """The first ancestor of ``process`` (default: this one) that is not a ``sh -c`` wrapper: the program
    that launched it through one (e.g. ``dvc repro``), or its parent when there is none in between."""
    ancestor = (process or psutil.Process()).parent()
    while ancestor is not None and _is_command_shell(ancestor):
        ancestor = ancestor.parent()
    return ancestor


def _stop_when_gone(ancestor: psutil.Process) -> None:
    while ancestor.is_running():  # is_running compares the start time too, so a reused pid does not fool it
        time.sleep(WATCH_PERIOD_S)
    os.kill(os.getpid(), signal.SIGTERM)


def _is_resource_tracker(process: psutil.Process) -> bool:
    """multiprocessing's and loky's resource trackers ignore SIGTERM and exit when their parent does."""
    try:
        return any("resource_tracker" in part for part in process.cmdline())
    except psutil.Error:
        return True


def terminate_descendants(timeout_s: float = 3.0) -> int:
    """SIGTERM every descendant process but the resource trackers, SIGKILL those still alive after
    ``timeout_s`` seconds; returns how many there were."""
    children = [c for c in psutil.Process().children(recursive=True) if not _is_resource_tracker(c)]
    for child in children:
        try:
            child.terminate()
        except psutil.NoSuchProcess:
            pass
    _, alive = psutil.wait_procs(children, timeout=timeout_s)
    for child in alive:
        try:
            child.kill()
        except psutil.NoSuchProcess:
            pass
    psutil.wait_procs(alive, timeout=timeout_s)
    return len(children)


_stopping = False

deferred_stop = uninterrupted
"""A block a stop signal must not cut in half (a few renames that swap a finished output in for the old one):
SIGTERM / SIGINT arriving inside it raise :class:`StopRequested` when the outermost block ends, as during a
tracking-store write."""


def _on_stop_signal(signum: int, frame) -> None:
    global _stopping
    if _stopping:  # a second signal while cleaning up: let the cleanup finish
        return
    _stopping = True
    print(f"stopping: {signal.Signals(signum).name} received", file=sys.stderr, flush=True)
    # workers first: joblib would otherwise wait for the conditions they are running (a whole condition, on a
    # loaded machine tens of seconds); their records are written atomically, so a kill loses only unfinished work
    terminate_descendants(timeout_s=1.0)
    if not raise_after_write(StopRequested(signum)):  # a store write or an output swap in progress ends first
        raise StopRequested(signum)


def _reap_after_stop() -> None:
    if _stopping:
        terminate_descendants()


def arm_clean_stop(with_parent: bool = True) -> None:
    """Install the stop handler for SIGTERM and SIGINT (main thread only) and, with ``with_parent``,
    :func:`die_with_parent` plus a watch on the :func:`launcher` when a ``sh -c`` stands between them.
    SIGINT stays ignored where it was ignored at start (``nohup cmd &``)."""
    if threading.current_thread() is not threading.main_thread():
        raise RuntimeError("arm_clean_stop must be called from the main thread (signal handlers live there)")
    for signum in STOP_SIGNALS:
        if signum == signal.SIGINT and signal.getsignal(signum) == signal.SIG_IGN:
            continue
        signal.signal(signum, _on_stop_signal)
    atexit.register(_reap_after_stop)
    if with_parent:
        die_with_parent(signal.SIGTERM)
        ancestor = launcher()
        if ancestor is not None and ancestor.pid != os.getppid():  # PDEATHSIG sees only the shell in between
            threading.Thread(target=_stop_when_gone, args=(ancestor,), daemon=True, name="stop-with-launcher").start()
