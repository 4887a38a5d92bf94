"""What a decomposition gives: :class:`Decomposition`, and :class:`DecompositionError`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from handlegrasp.errors import HandleGraspError, InputError

__all__ = ["Decomposition", "DecompositionError", "METHODS"]

METHODS = ("coacd", "convex_hull")


class DecompositionError(HandleGraspError):
    """The convex decomposition of a mesh failed and no fallback was allowed."""


@dataclass(frozen=True)
class Decomposition:
    """Convex parts of a mesh, in the mesh's own coordinates.

    Attributes
    ----------
    vertices : tuple of (k_i, 3) float
        Vertices of each convex hull.
    faces : tuple of (m_i, 3) int
        Triangles of each hull (indices into its own vertices).
    method : str
        ``"coacd"`` or ``"convex_hull"`` (the fallback).
    attempts : int
        CoACD runs made (0 when read from the cache or when CoACD was not tried).
    seconds : float
        Wall time spent decomposing when it was computed (not the cache look-up).
    cached : bool
        True when read back from the on-disk cache.
    errors : tuple of str
        Why each failed CoACD attempt failed (empty on a clean run).
    key : str
        The cache key (hash of the mesh and the parameters).
    prepared : dict
        How the mesh was prepared for CoACD (``method`` ``"manifold3d"``, ``"voxel_remesh"`` or
        ``"cluster"``, ``faces_in``, ``faces``, ``watertight``, ``preprocess_mode``,
        ``voxel_size`` when remeshed, ``seconds``, ``coacd_seconds``); empty on the fallback.
    """

    vertices: tuple[np.ndarray, ...]
    faces: tuple[np.ndarray, ...]
    method: str
    attempts: int = 0
    seconds: float = 0.0
    cached: bool = False
    errors: tuple[str, ...] = ()
    key: str = ""
    prepared: dict[str, object] = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise InputError(f"Decomposition.method must be one of {METHODS}, got {self.method!r}")
        if len(self.vertices) != len(self.faces) or not self.vertices:
            raise InputError(
                f"Decomposition needs >= 1 hull and as many face arrays as vertex arrays, got "
                f"{len(self.vertices)} and {len(self.faces)}"
            )
        for v, f in zip(self.vertices, self.faces, strict=True):
            if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or not np.isfinite(v).all():
                raise InputError(f"each hull needs (k >= 4, 3) finite vertices, got {v.shape}")
            if f.ndim != 2 or f.shape[1] != 3:
                raise InputError(f"each hull needs (m, 3) faces, got {f.shape}")

    @property
    def n_hulls(self) -> int:
        return len(self.vertices)

    @property
    def fallback(self) -> bool:
        """True when the convex hull of the whole mesh stands in for a failed CoACD run."""
        return self.method != "coacd"

    def info(self) -> dict[str, object]:
        """JSON-ready summary (recorded in every TrialResult)."""
        return {
            "method": self.method,
            "n_hulls": self.n_hulls,
            "fallback": self.fallback,
            "attempts": self.attempts,
            "seconds": round(self.seconds, 4),
            "cached": self.cached,
            "errors": list(self.errors),
            "key": self.key,
            "prepared": dict(self.prepared),
        }
