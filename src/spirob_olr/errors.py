"""The package's input errors, below every layer: robot geometry, config and hardware code raise them alike.

Each message names the bad key and value and what is allowed; the CLI prints it as one line (exit 2).
"""

from __future__ import annotations

__all__ = ["DesignError", "ConfigError"]


class DesignError(ValueError):
    """A spiral design parameter (or any configured value checked with it) is invalid; the message names it."""


class ConfigError(DesignError):
    """A configuration value is unknown, mistyped, missing or out of range; the message names the key."""
