"""Provenance of a generated report: which config and code produced it, and whether its inputs were stale.

The header is deterministic for a given repository state, so that a clean
clone regenerates a committed report byte for byte. It names

- a hash of the config the report's numbers depend on: the params.yaml keys that dvc.yaml declares for the
  report's stage and its upstream stages (a change there makes one of them stale; a change elsewhere, e.g.
  to ``parallel`` or ``tracking``, changes neither the numbers nor the header);
- the last commit that changed the code the report's numbers come from (the
  ``src/`` and ``stages/`` dependencies, in dvc.yaml, of the report's stage and
  of every stage upstream of it), not HEAD: committing the results afterwards
  moves HEAD but not that commit, and a commit changing that code makes an
  upstream stage stale, so the report is regenerated before it is clean again;
  "+ uncommitted changes" when the working tree differs there;
- the result-relevant source fingerprint the records were keyed with;
- whether ``dvc status`` found every stage upstream of the report up to date
  (the report's own stage, being run, is left out).
"""

from __future__ import annotations

import hashlib
import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any, Mapping, Optional, Sequence

import yaml

from .parallel import source_fingerprint

__all__ = ["config_hash", "upstream_stages", "code_deps", "stage_params", "code_commit", "stale_upstream",
           "provenance_header", "stamp"]

CODE_PATHS = ("src/spirob_olr", "stages")
"""The code, when the stages' own dependencies cannot be listed."""


def _lookup(cfg: Mapping[str, Any], dotted: str) -> Any:
    node: Any = cfg
    for key in dotted.split("."):
        if not isinstance(node, Mapping) or key not in node:
            return None
        node = node[key]
    return node


def config_hash(cfg: Mapping[str, Any], keys: Optional[Sequence[str]] = None) -> str:
    """SHA-256 (12 hex digits) of the canonical JSON of ``cfg`` (key order does not matter), or of only its
    dotted ``keys`` (e.g. ``["robot", "profile.grasp"]``) when given."""
    data = cfg if keys is None else {key: _lookup(cfg, key) for key in sorted(set(keys))}
    blob = json.dumps(data, sort_keys=True, default=str, separators=(",", ":")).encode()
    return hashlib.sha256(blob).hexdigest()[:12]


def _run(cmd: list[str], root: Path) -> Optional[str]:
    """stdout of ``cmd`` in ``root``, or None when it cannot run or fails."""
    try:
        done = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return done.stdout if done.returncode == 0 else None


def _dvc(args: list[str], root: Path) -> Optional[str]:
    return _run([sys.executable, "-m", "dvc", *args], root)


def upstream_stages(root: Path, stage: str) -> Optional[list[str]]:
    """The DVC stages ``stage`` depends on, directly or not (itself excluded); None if DVC cannot tell."""
    dag = _dvc(["dag", stage, "--dot"], root)
    if dag is None:
        return None
    return [name for name in re.findall(r'^"([^"]+)";$', dag, flags=re.M) if name != stage]


def _definitions(root: Path, stages: Sequence[str]) -> list[dict]:
    """The dvc.yaml definitions of ``stages`` ("name", or "name@item" of a foreach / matrix stage)."""
    spec = yaml.safe_load((Path(root) / "dvc.yaml").read_text())["stages"]
    out = []
    for name in stages:
        definition = spec[name.split("@")[0]]
        out.append(definition.get("do", definition))
    return out


def code_deps(root: Path, stages: Sequence[str]) -> list[str]:
    """The ``src/`` and ``stages/`` dependencies that dvc.yaml lists for ``stages``."""
    return sorted({dep for definition in _definitions(root, stages) for dep in definition.get("deps", [])
                   if isinstance(dep, str) and dep.startswith(("src/", "stages/")) and "${" not in dep})


def stage_params(root: Path, stages: Sequence[str]) -> list[str]:
    """The params.yaml keys that dvc.yaml declares for ``stages``; ``settings.${item}`` counts as ``settings``."""
    keys = set()
    for definition in _definitions(root, stages):
        for key in definition.get("params", []):
            if isinstance(key, str):
                keys.add(key.split(".${")[0])
    return sorted(keys)


def code_commit(root: Path, paths: Sequence[str] = CODE_PATHS) -> str:
    """Short hash of the last commit that changed ``paths``, with "+ uncommitted changes" when the working
    tree differs from it there; "unknown (not a git checkout)" without git."""
    commit = _run(["git", "log", "-1", "--format=%h", "--abbrev=12", "--", *paths], root)
    if not commit or not commit.strip():
        return "unknown (not a git checkout)"
    dirty = _run(["git", "status", "--porcelain", "--", *paths], root)
    return commit.strip() + (" + uncommitted changes" if dirty else "")


def stale_upstream(root: Path, upstream: Sequence[str]) -> Optional[list[str]]:
    """The stages of ``upstream`` that ``dvc status`` reports changed ([] = clean); None if DVC fails."""
    if not upstream:
        return []
    status = _dvc(["status", "--json", *upstream], root)
    try:
        return None if status is None else sorted(json.loads(status or "{}"))
    except ValueError:
        return None


def provenance_header(root: Path, cfg: Mapping[str, Any], stage: str) -> str:
    """Markdown lines (ending in a blank line) stating the config hash, code commit and fingerprint, and
    whether the inputs of ``stage`` (a DVC stage name, e.g. "report") were up to date at generation."""
    root = Path(root)
    upstream = upstream_stages(root, stage)
    stale = None if upstream is None else stale_upstream(root, upstream)
    paths = CODE_PATHS if upstream is None else code_deps(root, [stage, *upstream])
    keys = None if upstream is None else stage_params(root, [stage, *upstream])
    if stale is None:
        status = "**unknown** (`dvc status` could not run)"
    elif not stale:
        status = "**clean** (every stage it depends on was up to date)"
    else:
        status = (f"**STALE**: {', '.join(f'`{s}`' for s in stale)} had changed code, config or inputs; these "
                  "numbers do not describe the current code and config (rerun `dvc repro`)")
    return (f"> Provenance: config `{config_hash(cfg, keys)}` (hash of the params.yaml keys it depends on), code "
            f"at commit `{code_commit(root, paths)}`, result source `{source_fingerprint()}`; `dvc status` at "
            f"generation: {status}.\n\n")


def stamp(markdown: str, header: str) -> str:
    """``markdown`` with ``header`` after its first line when that is a ``# title``, else before it."""
    first, sep, rest = markdown.partition("\n")
    if first.startswith("# "):
        return f"{first}\n\n{header}{rest.lstrip(chr(10))}"
    return header + markdown
