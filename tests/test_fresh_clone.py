"""A fresh clone holds everything behind the tables (issue 21): real git, real DVC, in a temporary clone.

1. ``dvc status`` is clean; 2. ``dvc repro --dry`` would run no stage;
3. ``dvc repro -f -s report`` regenerates ``reports/``, ``metrics/`` and
``plots/anytime`` byte for byte. ``-s`` forces the report stage alone: a plain
``-f`` forces every stage upstream too, and the warm start's retraining then
measures a new wall-clock training time, which the reports quote.

Skipped, saying why, when ``dvc status`` in this checkout is not clean: the
committed results are then stale, and a clone cannot be clean either (rerun
the quick profile and commit its results with the change).
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REGENERATED = ("reports", "metrics", "plots/anytime")

pytestmark = pytest.mark.slow


def dvc(args, cwd, env=None, check=True):
    done = subprocess.run([sys.executable, "-m", "dvc", *args], cwd=cwd, env=env, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"dvc {' '.join(args)} failed in {cwd} ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    return done


def snapshot(root):
    """{relative path: bytes} of the regenerated outputs, wall-clock timings excluded."""
    files = {}
    for name in REGENERATED:
        base = root / name
        for path in sorted(base.rglob("*")) if base.is_dir() else []:
            rel = path.relative_to(root).as_posix()
            if path.is_file() and not rel.startswith("metrics/timing/"):
                files[rel] = path.read_bytes()
    return files


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    status = dvc(["status", "--json"], ROOT, check=False)
    changed = sorted(json.loads(status.stdout or "{}")) if status.returncode == 0 else None
    if changed is None or changed:
        pytest.skip("`dvc status` in this checkout is not clean, so the committed results are stale "
                    f"({'dvc status failed: ' + status.stderr.strip() if changed is None else ', '.join(changed)}); "
                    "rerun the quick profile (`dvc repro`) and commit its results")
    dst = tmp_path_factory.mktemp("fresh") / "clone"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(dst)], check=True)
    return dst


@pytest.fixture(scope="module")
def env(clone):
    """The clone's own package and stage scripts, this environment's interpreter and DVC."""
    return {**os.environ, "PYTHONPATH": str(clone / "src"), "SPIROB_OLR_QUIET": "1",
            "MLFLOW_DISABLE_TELEMETRY": "true",
            "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}


def test_dvc_status_is_clean_on_a_fresh_clone(clone, env):
    out = dvc(["status", "--json"], clone, env)
    print(dvc(["status"], clone, env).stdout)  # CI shows what a new user sees
    assert json.loads(out.stdout or "{}") == {}


def test_dvc_repro_has_nothing_to_do_on_a_fresh_clone(clone, env):
    out = dvc(["repro", "--dry"], clone, env).stdout
    assert "Running stage" not in out, out
    assert "Data and pipelines are up to date" in out, out


def test_the_report_stage_regenerates_reports_and_metrics_byte_identically(clone, env):
    before, lock = snapshot(clone), (clone / "dvc.lock").read_bytes()
    assert any(name.startswith("reports/") and name.endswith(".md") for name in before)
    dvc(["repro", "-f", "-s", "report"], clone, env)
    after = snapshot(clone)
    differ = sorted(name for name in before.keys() | after.keys() if before.get(name) != after.get(name))
    assert not differ, f"regenerated differently: {differ}"
    assert (clone / "dvc.lock").read_bytes() == lock
