"""A stop or a failure never deletes or corrupts committed files (issue 38).

Real git, real DVC, on a git repository holding this checkout with its committed outputs: SIGTERM to a
`dvc repro` running each per-condition stage kind (generate_experts, refine_eval, refine_baseline, ablation),
and a bad parameter in params.yaml, leave `git status --porcelain` with nothing deleted or modified among the
tracked files (a stop may only add new records). Before, DVC deleted a stage's outputs before running its
command, so every stop and every bad parameter deleted the stage's committed metrics.
"""

import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
from mlflow.tracking import MlflowClient

from test_stop import STOP_WITHIN_S, _alive, _env, _runs

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow  # each case starts a stage (imports, the warm start) in a copy: 10-20 s

# one stage of each per-condition kind: (stage, its record folder); two of its committed records are removed
# (and that removal committed), so that the stage has work to do when the signal comes
KINDS = [("generate_experts@throw90", "data/experts/throw90"),
         ("refine_eval@throw90", "results/refine_eval/throw90/cmaes"),
         ("refine_baseline@de-grasp", "results/refine_eval/grasp/de"),
         ("ablation@no_wrap", "results/ablations/no_wrap")]
GIT = ["git", "-c", "user.name=t", "-c", "user.email=t@t"]


def _git(repo: Path, *args: str) -> str:
    return subprocess.run([*GIT, *args], cwd=repo, check=True, capture_output=True, text=True).stdout


@pytest.fixture(scope="module")
def repo(tmp_path_factory) -> Path:
    """This checkout (tracked and untracked-but-not-ignored files, committed outputs included) committed in a
    fresh git repository: what a clone of it holds. Its own code is the one imported (PYTHONPATH)."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    dst = tmp_path_factory.mktemp("kill") / "repo"
    files = _git(ROOT, "ls-files", "-co", "--exclude-standard").split()
    for rel in files:
        if (ROOT / rel).is_file():
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, dst / rel)
    subprocess.run(["git", "init", "-q"], cwd=dst, check=True)
    _git(dst, "add", "-A")
    _git(dst, "commit", "-qm", "checkout")
    for _, folder in KINDS:
        for record in sorted((dst / folder).glob("*.json"))[:2]:
            _git(dst, "rm", "-q", str(record.relative_to(dst)))
    _git(dst, "commit", "-qm", "two records of each stage to compute")
    MlflowClient(f"sqlite:///{dst / 'mlflow.db'}").search_experiments()  # the store's tables, before any stage
    return dst


def _run_env(repo: Path) -> dict:
    return {**_env(), "PYTHONPATH": str(repo / "src")}


def _changed_tracked(repo: Path) -> list[str]:
    """`git status --porcelain` lines of tracked files (deleted, modified, ...): everything but new files."""
    return [line for line in _git(repo, "status", "--porcelain").splitlines() if not line.startswith("??")]


@pytest.mark.parametrize("stage,records", KINDS, ids=[s for s, _ in KINDS])
def test_sigterm_to_dvc_repro_during_a_per_condition_stage_deletes_and_changes_no_committed_file(repo, stage,
                                                                                               records):
    before = len(_runs(repo, stage))
    log = repo.parent / f"stderr-{stage}.txt"  # beside the repository: not a new file in it
    with open(log, "w") as err:
        proc = subprocess.Popen(["dvc", "repro", "-f", "--single-item", stage], cwd=repo, env=_run_env(repo),
                                stdout=subprocess.DEVNULL, stderr=err)
    try:
        end = time.monotonic() + 180
        while len(_runs(repo, stage)) == before:  # the stage is inside its MLflow run: at work
            assert proc.poll() is None, f"dvc ended ({proc.returncode}) first: {log.read_text()[-2000:]}"
            assert time.monotonic() < end, f"{stage}: no MLflow run within 180 s"
            time.sleep(0.2)
        time.sleep(1.0)
        tree = [psutil.Process(proc.pid), *psutil.Process(proc.pid).children(recursive=True)]
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=STOP_WITHIN_S)
        psutil.wait_procs(_alive(tree), timeout=STOP_WITHIN_S)
        assert not _alive(tree), f"survivors {[p.cmdline() for p in _alive(tree)]}"
    finally:
        proc.kill()
    stderr = log.read_text()
    assert proc.returncode != 0
    assert _runs(repo, stage)[0].info.status == "KILLED", stderr[-2000:]  # stopped mid-work, not finished
    assert _changed_tracked(repo) == [], stderr[-2000:]
    new = [line[3:] for line in _git(repo, "status", "--porcelain", "-uall").splitlines()]
    assert all(path.startswith(f"{records}/") and path.endswith(".json") for path in new), new  # records only


def test_a_bad_param_gives_one_line_and_exit_2_and_touches_no_committed_file(repo):
    params = repo / "params.yaml"
    text = params.read_text()
    assert "  timestep_s: 0.002\n" in text
    params.write_text(text.replace("  timestep_s: 0.002\n", "  timestep_s: -1\n", 1))
    try:
        direct = subprocess.run([sys.executable, "stages/physics_check.py"], cwd=repo, env=_run_env(repo),
                                capture_output=True, text=True)
        assert direct.returncode == 2, direct.stderr[-2000:]
        (line,) = direct.stderr.strip().splitlines()
        assert line == "physics_check: error: params.yaml: sim.timestep_s must lie in (0, 0.01] s, got -1.0"
        # the same through DVC, which deleted metrics/physics.json and the probe figure before running the stage
        dvc = subprocess.run(["dvc", "repro", "--single-item", "physics_check"], cwd=repo, env=_run_env(repo),
                             capture_output=True, text=True)
        assert dvc.returncode != 0 and line in dvc.stderr and "Traceback" not in dvc.stderr, dvc.stderr[-2000:]
        assert _changed_tracked(repo) == [" M params.yaml"]
    finally:
        params.write_text(text)
    assert _changed_tracked(repo) == []
