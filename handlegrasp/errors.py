"""The handlegrasp error family.

Every error the library raises on purpose derives from :class:`HandleGraspError`, so a caller
can catch the whole family with one ``except``. A stage with a home of its own keeps its error
there: ``DecompositionError`` in :mod:`handlegrasp.decomposition`, ``TrialError`` in
``envs.errors``, ``BenchError`` in ``benchmarks.errors``, all of them ``HandleGraspError``
subclasses. Errors about bad *input* also derive from
``ValueError`` so that generic code that expects ``ValueError`` for bad arguments keeps working.
Messages say what is wrong and, where it helps, what would have been valid.

Where a stage carries on with something weaker than it was asked for (a convex hull standing in
for a failed decomposition...), it warns with a subclass of :class:`HandleGraspWarning` defined
next to the stage, so a caller can filter or escalate the whole family
(``warnings.simplefilter("error", HandleGraspWarning)``), and records the substitution in its
result.
"""

from __future__ import annotations

__all__ = [
    "HandleGraspError",
    "InputError",
    "MeshError",
    "FitError",
    "SegmentationError",
    "GraspError",
    "PlanError",
    "WeightsError",
    "MissingExtraError",
    "HandleGraspWarning",
]


class HandleGraspError(Exception):
    """Root of every error handlegrasp raises on purpose."""


class InputError(HandleGraspError, ValueError):
    """An argument has the wrong shape, type, range or value."""


class MeshError(InputError):
    """A mesh could not be loaded, or is not usable (empty, NaN, degenerate, too large...)."""


class FitError(InputError):
    """A superquadric could not be fitted to the given points (too few, non-finite, degenerate)."""


class SegmentationError(HandleGraspError):
    """A mesh could not be segmented into parts."""


class GraspError(HandleGraspError):
    """No force-closure grasp was found within the sampling budget."""


class PlanError(HandleGraspError):
    """The whole pipeline could not produce a grasp plan; the message says which stage failed."""


class WeightsError(HandleGraspError):
    """The handle network's weights are missing or do not match the network."""


class MissingExtraError(HandleGraspError, ImportError):
    """An optional dependency is not installed; the message names the extra to install."""


class HandleGraspWarning(Warning):
    """Root of every warning handlegrasp issues on purpose: a stage substituted something weaker
    for what it was asked to do and carried on (the result records it too)."""


def choices(valid: object) -> str:
    """Format a collection of valid choices for an error message: ``'a', 'b' or 'c'``."""
    items = [repr(v) for v in valid]  # type: ignore[attr-defined]
    if not items:
        return "(none)"
    if len(items) == 1:
        return items[0]
    return ", ".join(items[:-1]) + " or " + items[-1]
