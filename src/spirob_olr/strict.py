"""Strict construction of config dataclasses: unknown keys are errors that name the key."""

from __future__ import annotations

from dataclasses import fields
from typing import Any, Mapping, TypeVar

from .errors import DesignError

__all__ = ["from_mapping"]

T = TypeVar("T")


def from_mapping(cls: type[T], values: Mapping[str, Any] | None, section: str) -> T:
    """Build dataclass ``cls`` from ``values``; unknown keys raise an error naming ``section.key``."""
    values = dict(values or {})
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise DesignError(
            f"unknown key(s) {[f'{section}.{k}' for k in unknown]}; {section} accepts {sorted(known)}"
        )
    try:
        return cls(**values)
    except ValueError as err:
        message = str(err)
        raise DesignError(message if message.startswith(f"{section}") else f"{section}.{message}") from None
