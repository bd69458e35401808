"""Imports run one way (shared/ARCHITECTURE.md): robot geometry -> sim -> actuation / costs -> problem
-> optim / learn -> pipeline, with hardware beside pipeline (neither imports the other) -> CLI.

An AST scan of every module of the package, lazy imports inside functions included: a module may import
its own layer or a lower one, never a higher one or its sibling.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "spirob_olr"

# (rank, name) per module (a path relative to the package) or package (a folder); modules of equal rank
# may import each other unless they are siblings
LAYERS = {
    # errors, JSON files, strict dataclass construction, progress lines, MLflow setup: used everywhere
    "__init__.py": (0, "base"), "errors.py": (0, "base"), "jsonio.py": (0, "base"), "strict.py": (0, "base"),
    "progress.py": (0, "base"), "tracking.py": (0, "base"),
    "schema.py": (0, "base"),  # the types of conf/'s keys (names checked against the library in test_schema)
    "robot": (1, "geometry"),
    "sim": (2, "sim"),
    "actuation.py": (3, "actuation/costs"), "objectives.py": (3, "actuation/costs"),
    "success.py": (3, "actuation/costs"), "conditions.py": (3, "actuation/costs"),
    "problem.py": (4, "problem"), "verdict.py": (4, "problem"),
    "optim": (5, "optim/learn"), "learn": (5, "optim/learn"), "viz": (5, "optim/learn"),
    "config.py": (6, "config"),  # config mappings -> the typed specs of every layer below (CMAESConfig, ...)
    "pipeline": (7, "pipeline"), "hardware": (7, "hardware"),
    "cli.py": (8, "top"),
}
SIBLINGS = {("pipeline", "hardware"), ("hardware", "pipeline")}


def layer_of(relpath: str) -> tuple[int, str]:
    """The layer of a module given as its path relative to the package (``robot/design.py``)."""
    parts = relpath.split("/")
    key = parts[0] if len(parts) > 1 else relpath
    if key not in LAYERS:
        raise AssertionError(f"{relpath}: no layer in tests/test_imports.py LAYERS; add it there")
    return LAYERS[key]


def _module_path(dotted: str) -> str | None:
    """``spirob_olr.a.b`` -> ``a/b.py`` or ``a/b/__init__.py`` (None: not a module of the package)."""
    parts = dotted.split(".")
    if parts[0] != "spirob_olr":
        return None
    rel = "/".join(parts[1:])
    if not rel:
        return "__init__.py"
    if (PACKAGE / f"{rel}.py").is_file():
        return f"{rel}.py"
    if (PACKAGE / rel / "__init__.py").is_file():
        return f"{rel}/__init__.py"
    return None


def imports_of(relpath: str, source: str) -> list[tuple[int, str]]:
    """(line, imported module path) for every import of the package in ``source``, at any depth."""
    package = ["spirob_olr", *relpath.split("/")[:-1]]
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            base = ".".join(base + ([node.module] if node.module else []))
            # `from . import x` / `from .a import b`: x or a.b when it is a module, else the package itself
            targets = [f"{base}.{a.name}" if _module_path(f"{base}.{a.name}") else base for a in node.names]
        else:
            continue
        for target in dict.fromkeys(targets):
            path = _module_path(target)
            if path is not None:
                found.append((node.lineno, path))
    return found


def back_edges(modules: dict[str, str]) -> list[str]:
    """Every import of ``modules`` ({relpath: source}) that goes up a layer or to a sibling."""
    bad = []
    for relpath, source in sorted(modules.items()):
        rank, name = layer_of(relpath)
        for line, target in imports_of(relpath, source):
            t_rank, t_name = layer_of(target)
            if t_rank > rank or (name, t_name) in SIBLINGS:
                bad.append(f"{relpath}:{line} ({name}) imports {target} ({t_name})")
    return bad


def test_imports_run_one_way():
    modules = {p.relative_to(PACKAGE).as_posix(): p.read_text() for p in PACKAGE.rglob("*.py")}
    assert not back_edges(modules), "back edges:\n" + "\n".join(back_edges(modules))


@pytest.mark.parametrize("relpath, source", [
    ("robot/design.py", "from ..sim import RolloutEngine\n"),                  # up a layer
    ("problem.py", "def f():\n    from .optim.cmaes import refine_cmaes\n"),   # lazily, inside a function
    ("hardware/trials.py", "from ..pipeline import jobs\n"),                  # to the sibling
    ("optim/base.py", "import spirob_olr.pipeline.parallel\n"),               # absolute
    ("learn/train.py", "from .. import config\n"),                            # a module as a name
])
def test_a_back_edge_is_found(relpath, source):
    assert len(back_edges({relpath: source})) == 1


def test_downward_and_outside_imports_pass():
    assert back_edges({"pipeline/jobs.py": "import numpy\nfrom ..optim import refine_cmaes\nfrom . import parallel\n",
                       "cli.py": "from .hardware.commands import add_commands\n"}) == []
