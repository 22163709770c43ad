"""Optional dependencies of the experiments: import them on demand, with a clear error when missing."""

from __future__ import annotations

import importlib


class MissingDependencyError(ValueError):
    """An optional package a requested feature needs is not installed (a user error: the CLI prints one line)."""


def require(module: str, purpose: str, install: str):
    """Import ``module`` or raise :class:`MissingDependencyError` saying what needs it and how to install it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f"{purpose} needs the {module!r} package, which is not installed ({exc}); {install}") from None
