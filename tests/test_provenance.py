"""Report provenance (pipeline/provenance.py) in a small real git + DVC repository: the header names the
config hash and the code commit, says whether the report's upstream stages were up to date, and is the
same when a clean clone regenerates it."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from spirob_olr.pipeline.provenance import config_hash, provenance_header, stamp

DVC_YAML = {"stages": {
    "a": {"cmd": "python stages/a.py", "deps": ["stages/a.py", "input.txt"], "params": ["x"],
          "outs": [{"a.txt": {"cache": False}}]},
    "report": {"cmd": "python stages/report.py", "deps": ["stages/report.py", "a.txt"],
               "outs": [{"report.md": {"cache": False}}]},
}}
A_PY = "from pathlib import Path\nPath('a.txt').write_text(Path('input.txt').read_text().upper())\n"
REPORT_PY = """import yaml
from pathlib import Path
from spirob_olr.pipeline.provenance import provenance_header, stamp
cfg = yaml.safe_load(open('params.yaml'))
text = '# Report\\n\\n' + Path('a.txt').read_text()
Path('report.md').write_text(stamp(text, provenance_header(Path('.'), cfg, 'report')))
"""


def run(cmd, cwd, env):
    done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    assert done.returncode == 0, f"{cmd} failed: {done.stdout}\n{done.stderr}"
    return done.stdout


def git(args, cwd, env):
    return run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd, env)


@pytest.fixture(scope="module")
def env():
    return {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
            "PYTHONPATH": str(Path(__file__).resolve().parents[1] / "src")}


@pytest.fixture(scope="module")
def repo(tmp_path_factory, env):
    root = tmp_path_factory.mktemp("prov") / "repo"
    (root / "stages").mkdir(parents=True)
    (root / "stages" / "a.py").write_text(A_PY)
    (root / "stages" / "report.py").write_text(REPORT_PY)
    (root / "input.txt").write_text("hello\n")
    (root / "params.yaml").write_text("x: 1\ny: 5\n")  # no stage reads y
    (root / "dvc.yaml").write_text(yaml.safe_dump(DVC_YAML))
    git(["init", "-q"], root, env)
    run([sys.executable, "-m", "dvc", "init", "-q"], root, env)
    git(["add", "-A"], root, env)
    git(["commit", "-qm", "code"], root, env)
    code = git(["log", "-1", "--format=%h", "--abbrev=12"], root, env).strip()
    run([sys.executable, "-m", "dvc", "repro", "-q"], root, env)
    git(["add", "-A"], root, env)
    git(["commit", "-qm", "results"], root, env)  # moves HEAD, not the code's commit
    return root, code


def test_the_header_names_config_and_code_commit_and_a_clean_status(repo):
    root, code = repo
    text = (root / "report.md").read_text()
    assert text.startswith("# Report\n\n> Provenance: ")
    assert f"config `{config_hash({'x': 1, 'y': 5}, ['x'])}`" in text and f"commit `{code}`" in text
    assert "`dvc status` at generation: **clean**" in text and "HELLO" in text


def test_a_clean_clone_regenerates_the_report_byte_identically(repo, tmp_path, env):
    root, _ = repo
    clone = tmp_path / "clone"
    run(["git", "clone", "-q", str(root), str(clone)], tmp_path, env)
    run([sys.executable, "-m", "dvc", "repro", "-f", "-q", "report"], clone, env)
    assert (clone / "report.md").read_bytes() == (root / "report.md").read_bytes()


def test_stale_inputs_and_uncommitted_code_are_named(repo, tmp_path, env):
    root, _ = repo
    clone = tmp_path / "clone"
    run(["git", "clone", "-q", str(root), str(clone)], tmp_path, env)
    (clone / "input.txt").write_text("changed\n")  # stage a is now stale
    with open(clone / "stages" / "a.py", "a") as f:
        f.write("# edited\n")
    header = provenance_header(clone, {"x": 1, "y": 6}, "report")
    assert "**STALE**: `a`" in header and "+ uncommitted changes" in header
    assert f"config `{config_hash({'x': 1}, ['x'])}`" in header  # y: no stage reads it
    assert config_hash({"x": 2}, ["x"]) != config_hash({"x": 1}, ["x"]) == config_hash({"x": 1, "y": 6}, ["x"])


def test_stamp_puts_the_header_under_the_title():
    assert stamp("# T\n\nbody\n", "> h\n\n") == "# T\n\n> h\n\nbody\n"
    assert stamp("no title\n", "> h\n\n") == "> h\n\nno title\n"
