"""Clean stops: SIGTERM / SIGINT to a running smoke stage, or SIGTERM to the `dvc repro` running it, end the
stage and its loky workers within seconds, leave every record readable, and mark the MLflow run KILLED.

The stages run for real in a temporary copy of the repository (smoke profile, two loky workers), on
hand-picked grasp conditions so that no reach map has to be built first.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
from mlflow.tracking import MlflowClient

from spirob_olr.conditions import TaskCondition
from spirob_olr.pipeline.stopping import StopRequested
from test_pipeline import _copy_repo

ROOT = Path(__file__).resolve().parents[1]
GRASPS = [(-0.04, 0.40), (-0.12, 0.15), (0.05, 0.30), (0.10, 0.20), (-0.08, 0.25), (0.02, 0.35)]
pytestmark = pytest.mark.slow  # stages started and stopped in a copy of the repository: 9-67 s each

STOP_WITHIN_S = 30.0  # signal -> process tree gone: 1-3 s on an idle 2-core machine, up to ~10 s under load


def _env() -> dict:
    return {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
            "SPIROB_OLR_QUIET": "1", "MLFLOW_DISABLE_TELEMETRY": "true"}


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    """A copy of the checkout with smoke params (2 loky workers, full-budget experts) and grasp conditions."""
    dst = tmp_path_factory.mktemp("stop") / "repo"
    _copy_repo(dst)
    subprocess.run([sys.executable, "-m", "spirob_olr.cli", "compose-params", "profile=smoke", "parallel.n_jobs=2",
                    "parallel.nthread=1", "profile.expert_stop_on_success=false"], cwd=dst, env=_env(), check=True,
                   capture_output=True)
    train = [TaskCondition.grasp(x, z).to_dict() for x, z in GRASPS]
    (dst / "data" / "conditions" / "grasp").mkdir(parents=True, exist_ok=True)
    (dst / "data" / "conditions" / "grasp" / "train.json").write_text(json.dumps(train))
    MlflowClient(f"sqlite:///{dst / 'mlflow.db'}").search_experiments()  # the store's tables, before any stage
    return dst


def _wait(predicate, timeout_s: float, what: str, proc: subprocess.Popen):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        if proc.poll() is not None:
            pytest.fail(f"process ended (rc {proc.returncode}) before {what}: {_stderr(proc)[-2000:]}")
        time.sleep(0.2)
    pytest.fail(f"no {what} within {timeout_s} s")


def _stage(proc: psutil.Process) -> psutil.Process | None:
    """The stage process: ``proc`` itself or its descendant running stages/generate_experts.py."""
    for p in [proc, *proc.children(recursive=True)]:
        try:
            if any(part.endswith("generate_experts.py") for part in p.cmdline()):
                return p
        except psutil.NoSuchProcess:
            pass
    return None


def _workers(stage: psutil.Process) -> list[psutil.Process]:
    """The stage's loky worker processes (its resource trackers excluded)."""
    out = []
    for child in stage.children(recursive=True):
        try:
            cmdline = " ".join(child.cmdline())
        except psutil.NoSuchProcess:
            continue
        if "loky" in cmdline and "resource_tracker" not in cmdline:
            out.append(child)
    return out


def _alive(processes) -> list[psutil.Process]:
    alive = []
    for p in processes:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                alive.append(p)
        except psutil.NoSuchProcess:
            pass
    return alive


def _runs(repo: Path, name: str):
    client = MlflowClient(f"sqlite:///{repo / 'mlflow.db'}")
    experiment = client.get_experiment_by_name("spirob-olr")
    if experiment is None:
        return []
    return client.search_runs([experiment.experiment_id], f"attributes.run_name = '{name}'",
                              order_by=["attributes.start_time DESC"])


def _records(repo: Path) -> list[Path]:
    return sorted((repo / "data" / "experts" / "grasp").glob("*.json"))


def _stop_and_check(repo: Path, proc: subprocess.Popen, target: psutil.Process, signum: int, runs_before: int):
    stage = _stage(psutil.Process(proc.pid))
    tree = [target, *target.children(recursive=True)]
    assert stage in tree and _workers(stage)
    os.kill(target.pid, signum)
    start = time.monotonic()
    end = start + STOP_WITHIN_S
    while proc.poll() is None and time.monotonic() < end:
        time.sleep(0.1)
    while _alive(tree) and time.monotonic() < end:
        time.sleep(0.1)
    assert proc.poll() is not None, f"{proc.args} still running {STOP_WITHIN_S} s after the signal"
    assert not _alive(tree), f"survivors {[(p.pid, p.cmdline()) for p in _alive(tree)]}"
    for path in _records(repo):  # every record that exists is whole
        assert json.loads(path.read_text())["condition_id"] == path.stem
    runs = _runs(repo, "generate_experts@grasp")
    assert len(runs) == runs_before + 1 and runs[0].info.status == "KILLED"
    assert runs[0].info.end_time is not None
    return proc.returncode, _stderr(proc)


def _start(repo: Path, cmd: list[str], **env) -> subprocess.Popen:
    """``cmd`` in ``repo`` (``env`` added to its environment), stderr to a file (a pipe nobody reads could
    block the process)."""
    log = repo / f"stderr-{time.monotonic_ns()}.txt"
    with open(log, "w") as f:
        # SIGINT at its default, as in a terminal: a test run in the background (`nohup ... &`) inherits it
        # ignored, and a stage keeps an ignored SIGINT ignored (pipeline/stopping.py)
        proc = subprocess.Popen(cmd, cwd=repo, env={**_env(), **env}, stdout=subprocess.DEVNULL, stderr=f, text=True,
                                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    proc.log = log
    return proc


def _stderr(proc: subprocess.Popen) -> str:
    return proc.log.read_text()


def test_sigterm_to_a_stage_stops_it_and_its_workers_keeping_finished_records(repo):
    proc = _start(repo, [sys.executable, "stages/generate_experts.py", "grasp"])
    try:
        _wait(lambda: _records(repo), 240, "first finished record", proc)
        _wait(lambda: _workers(psutil.Process(proc.pid)), 30, "loky workers", proc)
        rc, stderr = _stop_and_check(repo, proc, psutil.Process(proc.pid), signal.SIGTERM, 0)
    finally:
        proc.kill()
    assert rc == 128 + signal.SIGTERM and "stopping: SIGTERM received" in stderr
    assert 1 <= len(_records(repo)) < len(GRASPS)


def test_sigint_to_a_stage_stops_it_too(repo):
    before = len(_runs(repo, "generate_experts@grasp"))
    proc = _start(repo, [sys.executable, "stages/generate_experts.py", "grasp"])
    try:
        _wait(lambda: len(_runs(repo, "generate_experts@grasp")) > before, 120, "MLflow run", proc)
        _wait(lambda: _workers(psutil.Process(proc.pid)), 60, "loky workers", proc)
        rc, stderr = _stop_and_check(repo, proc, psutil.Process(proc.pid), signal.SIGINT, before)
    finally:
        proc.kill()
    assert rc == 128 + signal.SIGINT and "stopping: SIGINT received" in stderr


def test_sigterm_to_dvc_repro_stops_the_stage_it_runs(repo):
    """DVC runs the stage with ``$SHELL -c``; with /bin/sh (dash, CI's shell: SHELL unset) the shell stays
    in between as the stage's parent, the harder case (bash execs the command)."""
    before = len(_runs(repo, "generate_experts@grasp"))
    proc = _start(repo, ["dvc", "repro", "--single-item", "generate_experts@grasp"], SHELL="/bin/sh")
    try:
        _wait(lambda: len(_runs(repo, "generate_experts@grasp")) > before, 120, "MLflow run", proc)
        _wait(lambda: (s := _stage(psutil.Process(proc.pid))) and _workers(s), 60, "stage with loky workers", proc)
        rc, _ = _stop_and_check(repo, proc, psutil.Process(proc.pid), signal.SIGTERM, before)
    finally:
        proc.kill()
    assert rc != 0


def test_the_launcher_is_the_first_ancestor_that_is_not_a_command_shell():
    code = "from spirob_olr.pipeline.stopping import launcher; print(launcher().pid)"
    for shell in ("/bin/sh", "bash"):  # two commands, so that neither shell execs the first
        out = subprocess.run([shell, "-c", f"{sys.executable} -c '{code}'; true"], capture_output=True, text=True,
                             check=True).stdout
        assert int(out) == os.getpid(), shell
    direct = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert int(direct) == os.getpid()


@pytest.mark.parametrize("armed", [True, False])
def test_a_process_set_to_die_with_its_parent_does_and_only_then(armed):
    """A grandchild of this test whose parent (a shell) is killed: terminated with die_with_parent, orphaned without."""
    code = ("import time; from spirob_olr.pipeline.stopping import die_with_parent; "
            f"{'die_with_parent()' if armed else 'None'}; print('started', flush=True); time.sleep(60)")
    shell = subprocess.Popen(["bash", "-c", f"{sys.executable} -c \"{code}\"; echo unreachable"],
                             stdout=subprocess.PIPE, text=True)
    assert shell.stdout.readline().strip() == "started"
    (child,) = psutil.Process(shell.pid).children()
    shell.kill()
    shell.wait()
    try:
        gone, _ = psutil.wait_procs([child], timeout=5 if armed else 1)
        assert bool(gone) == armed
    finally:
        if child.is_running():
            child.kill()


def test_terminate_descendants_ends_every_child_and_stop_requested_exits_143():
    code = ("import subprocess; from spirob_olr.pipeline.stopping import terminate_descendants; "
            "kids = [subprocess.Popen(['sleep', '60']) for _ in range(2)]; print(*[k.pid for k in kids], flush=True); "
            "print(terminate_descendants(timeout_s=2), *[k.poll() is not None for k in kids])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out[2:] == ["2", "True", "True"]
    assert not any(psutil.pid_exists(int(pid)) and psutil.Process(int(pid)).status() != psutil.STATUS_ZOMBIE
                   for pid in out[:2])
    assert StopRequested(signal.SIGTERM).code == 143 and isinstance(StopRequested(signal.SIGTERM), SystemExit)


@pytest.mark.slow
def test_a_run_in_pieces_stop_commit_clone_resume(tmp_path):
    """docs/long_runs.md on one stage: `dvc repro` stopped by SIGTERM after the first record, the finished
    records committed, the repository cloned, and `dvc repro` in the clone computes only the rest."""
    first = tmp_path / "first"
    _copy_repo(first)
    subprocess.run([sys.executable, "-m", "spirob_olr.cli", "compose-params", "profile=smoke", "parallel.n_jobs=2",
                    "parallel.nthread=1", "profile.expert_stop_on_success=false", "profile.grasp.expert_budget=64"],
                   cwd=first, env=_env(), check=True, capture_output=True)
    (first / "data" / "conditions" / "grasp").mkdir(parents=True, exist_ok=True)
    (first / "data" / "conditions" / "grasp" / "train.json").write_text(
        json.dumps([TaskCondition.grasp(x, z).to_dict() for x, z in GRASPS]))
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "commit", "-qam", "smoke params"], cwd=first, check=True)
    subprocess.run([*git, "add", "data/conditions"], cwd=first, check=True)
    stage = ["dvc", "repro", "--single-item", "generate_experts@grasp"]

    proc = _start(first, stage)  # piece 1
    try:
        _wait(lambda: _records(first), 240, "first finished record", proc)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=STOP_WITHIN_S)
    finally:
        proc.kill()
    kept = {p.name: p.read_bytes() for p in _records(first)}
    assert 1 <= len(kept) < len(GRASPS) and all(json.loads(b) for b in kept.values())
    subprocess.run([*git, "add", "data/experts/grasp"], cwd=first, check=True)
    subprocess.run([*git, "commit", "-qm", "finished records of piece 1"], cwd=first, check=True)

    second = tmp_path / "second"  # piece 2, on "another machine"
    subprocess.run(["git", "clone", "-q", str(first), str(second)], check=True)
    assert {p.name: p.read_bytes() for p in _records(second)} == kept
    resume = subprocess.run(stage, cwd=second, env=_env(), capture_output=True, text=True)
    assert resume.returncode == 0, resume.stderr[-2000:]
    records = {p.name: p.read_bytes() for p in _records(second)}
    assert len(records) == len(GRASPS) and all(records[name] == data for name, data in kept.items())
    parent = _runs(second, "generate_experts@grasp")[0]
    client = MlflowClient(f"sqlite:///{second / 'mlflow.db'}")
    computed = client.search_runs([parent.info.experiment_id], f"tags.mlflow.parentRunId = '{parent.info.run_id}'")
    assert parent.info.status == "FINISHED" and len(computed) == len(GRASPS) - len(kept)  # only the rest ran
    status = subprocess.run(["dvc", "status", "generate_experts@grasp"], cwd=second, env=_env(), capture_output=True,
                            text=True)
    assert "up to date" in status.stdout, status.stdout


def test_a_stop_signal_during_a_tracking_store_write_is_raised_when_the_write_ends(tmp_path):
    """A write cut in half kept the SQLite store locked and the stage's KILLED update waited 30 s on it: a
    signal inside a store write, or inside a stage's output swap (deferred_stop, the same block), stops the
    process only after the block, still with status 143."""
    script = tmp_path / "write.py"
    script.write_text(
        "import os, signal\n"
        "from spirob_olr import tracking\n"
        "from spirob_olr.pipeline.stopping import arm_clean_stop, deferred_stop\n"
        "arm_clean_stop(with_parent=False)\n"
        "with deferred_stop():  # a stage's output swap, around a store write\n"
        "    with tracking.uninterrupted():\n"
        "        os.kill(os.getpid(), signal.SIGTERM)\n"
        "    print('inner write finished', flush=True)\n"
        "print('after the writes', flush=True)\n")
    run = subprocess.run([sys.executable, str(script)], env=_env(), capture_output=True, text=True, timeout=120)
    assert run.returncode == 128 + signal.SIGTERM, run.stderr[-2000:]
    assert "stopping: SIGTERM received" in run.stderr
    assert "inner write finished" in run.stdout and "after the writes" not in run.stdout
