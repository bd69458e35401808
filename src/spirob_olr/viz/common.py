"""Shared pieces of the figure library: colours, record checks, saving."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..conditions import TaskCondition  # noqa: E402

__all__ = ["SUCCESS_COLOR", "FAILURE_COLOR", "save_figure", "check_records", "record_condition",
           "method_style"]

SUCCESS_COLOR, FAILURE_COLOR = "tab:green", "tab:red"
SAVE_DPI = 110

# fixed colour and label per refiner, so a method looks the same in every panel and figure
METHOD_STYLE = {
    "cmaes": ("CMA-ES", "tab:blue"),
    "de": ("DE", "tab:orange"),
    "spsa": ("SPSA", "tab:green"),
    "turbo": ("TuRBO-1", "tab:red"),
    "nelder_mead": ("Nelder-Mead", "tab:purple"),
    "ws_cmaes": ("WS-CMA-ES", "tab:brown"),
}
_SPARE_COLORS = ("tab:pink", "tab:gray", "tab:olive", "tab:cyan", "black")


def method_style(method: str, index: int = 0) -> tuple[str, str]:
    """(label, colour) of a refiner name; an unknown name keeps its name and takes a spare colour by ``index``."""
    return METHOD_STYLE.get(method, (method, _SPARE_COLORS[index % len(_SPARE_COLORS)]))


def save_figure(fig, path, dpi: int = SAVE_DPI) -> Path:
    """Write ``fig`` to ``path`` (parent folders created; format from the suffix) and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        fig.savefig(path, dpi=dpi)
    finally:
        plt.close(fig)  # a report draws dozens of figures: never leak one, even on a failed write
    return path


def check_records(records: Sequence[Mapping], what: str, keys: Sequence[str] = ("condition",)) -> list[Mapping]:
    """``records`` as a list; ValueError naming ``what`` when it is empty or a record lacks one of ``keys``."""
    records = list(records)
    if not records:
        raise ValueError(f"{what}: the record list is empty; at least one record is needed")
    for i, r in enumerate(records):
        if not isinstance(r, Mapping):
            raise ValueError(f"{what}: record {i} must be a dict, got {type(r).__name__}")
        missing = [k for k in keys if k not in r]
        if missing:
            raise ValueError(f"{what}: record {i} ({r.get('condition_id', 'no condition_id')}) lacks key(s) {missing}")
    return records


def record_condition(record: Mapping) -> TaskCondition:
    """The TaskCondition of a refinement record (its ``condition`` dict)."""
    return TaskCondition.from_dict(record["condition"])
