"""The harness's error: :class:`TrialError` (a ``HandleGraspError``, so the CLI's handler catches
it). A failed decomposition raises the library's
:class:`handlegrasp.decomposition.DecompositionError`."""

from __future__ import annotations

from handlegrasp.errors import InputError

__all__ = ["TrialError"]


class TrialError(InputError):
    """A physics trial was given contacts or a configuration it cannot run."""
