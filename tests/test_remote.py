"""A real DVC remote (docs/long_runs.md): a cached pipeline output pushed to a local-directory remote and
pulled into a fresh git clone is byte-identical there, and the clone's pipeline is up to date."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

# a stand-in for a per-condition stage: one JSON record per condition into a cached output folder
MAKE_RECORDS = """
import json, pathlib
out = pathlib.Path("records")
out.mkdir(exist_ok=True)
for i in range(3):
    (out / f"cond{i}.json").write_text(json.dumps({"condition_id": f"cond{i}", "success": i % 2 == 0}))
"""


def _run(cmd: list[str], cwd: Path) -> str:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@t"}
    done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    assert done.returncode == 0, f"{' '.join(cmd)} failed in {cwd}:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def _tree(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture
def pushed(tmp_path) -> tuple[Path, Path]:
    """(project, remote): a git + DVC project whose stage output was pushed to a local-directory remote."""
    project, remote = tmp_path / "project", tmp_path / "remote"
    project.mkdir()
    (project / "make_records.py").write_text(MAKE_RECORDS)
    for cmd in (["git", "init", "-q"], ["dvc", "init", "-q"], ["dvc", "config", "core.analytics", "false"],
                ["dvc", "stage", "add", "-q", "-n", "records", "-d", "make_records.py", "-o", "records",
                 "python make_records.py"],
                ["dvc", "repro", "-q"],
                ["dvc", "remote", "add", "-d", "store", str(remote)],
                ["dvc", "push", "-q"],
                ["git", "add", "-A"], ["git", "commit", "-qm", "records, pushed to the store"]):
        _run(cmd, project)
    return project, remote


def test_push_then_pull_into_a_fresh_clone_restores_the_output(pushed, tmp_path):
    project, remote = pushed
    assert any(p.is_file() for p in remote.rglob("*"))  # the content went into the remote
    clone = tmp_path / "clone"
    _run(["git", "clone", "-q", str(project), str(clone)], tmp_path)
    assert not (clone / "records").exists()  # git holds only the pointer (dvc.lock), not the records
    _run(["dvc", "pull", "-q"], clone)
    assert _tree(clone / "records") == _tree(project / "records")
    assert "up to date" in _run(["dvc", "status"], clone)
    assert "in sync" in _run(["dvc", "status", "--cloud"], clone)  # local cache and remote agree


def test_a_pull_without_the_remote_content_fails_loudly(pushed, tmp_path):
    project, remote = pushed
    for path in sorted(remote.rglob("*"), reverse=True):  # an emptied remote
        path.unlink() if path.is_file() else path.rmdir()
    clone = tmp_path / "clone"
    _run(["git", "clone", "-q", str(project), str(clone)], tmp_path)
    path = f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"
    pulled = subprocess.run(["dvc", "pull"], cwd=clone, capture_output=True, text=True,
                            env={**os.environ, "PATH": path})
    assert pulled.returncode != 0 and not (clone / "records").exists()
