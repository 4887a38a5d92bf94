"""The benchmark's error: :class:`BenchError` (a ``HandleGraspError``, so the CLI's handler
catches it)."""

from __future__ import annotations

from handlegrasp.errors import InputError

__all__ = ["BenchError"]


class BenchError(InputError):
    """A benchmark run was asked for an unknown corpus, planner or bad option."""
