"""Progress off a terminal: plain lines with done/total, successes and the time left."""

import io
import itertools

import numpy as np
import pytest

import spirob_olr.progress as progress
from spirob_olr.actuation import ParamBounds
from spirob_olr.optim.base import BudgetedObjective, BudgetExhausted
from spirob_olr.problem import FunctionProblem
from spirob_olr.progress import ProgressLog, format_duration


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_one_line_per_finished_unit_with_successes_and_time_left():
    out, clock = io.StringIO(), Clock()
    with ProgressLog(4, "experts grasp", stream=out, every_unit=True, clock=clock) as log:
        for t, ok in [(10, True), (20, False), (30, True), (40, True)]:
            clock.now = t
            log.update(success=ok)
    assert out.getvalue().splitlines() == [
        "experts grasp: 1/4 done, 1 success, 10s elapsed, ~30s left",
        "experts grasp: 2/4 done, 1 success, 20s elapsed, ~20s left",
        "experts grasp: 3/4 done, 2 successes, 30s elapsed, ~10s left",
        "experts grasp: 4/4 done, 3 successes, 40s elapsed",
    ]


def test_at_most_one_line_per_interval():
    out, clock = io.StringIO(), Clock()
    log = ProgressLog(100, "search", stream=out, min_interval_s=30.0, clock=clock)
    for t in range(1, 91):  # one unit per second
        clock.now = float(t)
        log.update()
    lines = out.getvalue().splitlines()
    assert lines == ["search: 30/100 done, 0 successes, 30s elapsed, ~1m10s left",
                     "search: 60/100 done, 0 successes, 1m00s elapsed, ~40s left",
                     "search: 90/100 done, 0 successes, 1m30s elapsed, ~10s left"]
    log.close()
    assert out.getvalue().splitlines()[-1] == "search: 90/100 done, 0 successes, 1m30s elapsed, ~10s left"


def test_silent_on_a_terminal_or_when_quiet(monkeypatch):
    tty = Terminal()
    log = ProgressLog(2, "x", stream=tty, every_unit=True)
    log.update(), log.update(), log.close()
    assert tty.getvalue() == ""
    monkeypatch.setenv("SPIROB_OLR_QUIET", "1")
    out = io.StringIO()
    ProgressLog(1, "x", stream=out, every_unit=True).update()
    assert out.getvalue() == ""
    with pytest.raises(ValueError, match="total"):
        ProgressLog(-1)
    assert [format_duration(s) for s in (0, 59.4, 61, 3600 + 7 * 60)] == ["0s", "59s", "1m01s", "1h07m"]


def test_a_long_search_logs_its_rollouts_off_a_terminal(monkeypatch, capsys):
    """BudgetedObjective (every refiner's counter) writes a line when 30 s have passed."""
    ticks = itertools.count(0.0, 20.0)  # every clock reading is 20 s later
    monkeypatch.setattr(progress.time, "monotonic", lambda: next(ticks))
    bounds = ParamBounds(np.zeros(24), np.ones(24))
    problem = FunctionProblem(lambda x: (x ** 2).sum(axis=1), bounds, success_below=0.5)
    objective = BudgetedObjective(problem, budget=8, desc="sphere")
    with pytest.raises(BudgetExhausted):
        for _ in range(4):
            objective(np.vstack([np.full(24, 0.1), np.full(24, 0.9)]))  # one success, one failure per call
    monkeypatch.undo()
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("sphere")]
    assert lines and lines[-1].startswith("sphere (rollouts): 8/8 done, 4 successes")
    assert lines[0].startswith("sphere (rollouts): 4/8 done, 2 successes") and "left" in lines[0]


def _condition_job(condition_id: str, ok: bool) -> dict:
    return {"condition_id": condition_id, "success": ok}


def test_a_stage_logs_one_line_per_finished_condition_off_a_terminal(monkeypatch, capsys, tmp_path):
    from spirob_olr.pipeline.parallel import run_conditions

    monkeypatch.delenv("SPIROB_OLR_QUIET", raising=False)
    items = [(f"c{i}", {"condition_id": f"c{i}", "ok": i % 2 == 0}) for i in range(3)]
    serial = {"backend": "sequential", "n_jobs": 1}
    run_conditions(_condition_job, items, tmp_path, serial, desc="experts grasp")
    lines = capsys.readouterr().err.strip().splitlines()
    assert [line.split(",")[0] for line in lines] == [f"experts grasp: {k}/3 done" for k in (1, 2, 3)]
    assert " 2 successes" in lines[-1] and "left" in lines[1]
    run_conditions(_condition_job, items[:2] + [("c3", {"condition_id": "c3", "ok": True})], tmp_path, serial,
                   desc="experts grasp")
    reused, ran = capsys.readouterr().err.strip().splitlines()
    assert reused == "experts grasp: 2/3 records reused, 1 to run"
    assert ran.startswith("experts grasp: 1/1 done, 1 success, ")
