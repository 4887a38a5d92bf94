"""manifold3d solids across its two ways of saying "not a manifold".

manifold3d before 4.0 builds a ``Manifold`` from any mesh and reports a bad one through
``Manifold.status()``; from 4.0 on, the constructor (and ``Manifold.level_set``) raises
``manifold3d.ManifoldError`` instead. Every caller in the project goes through
:func:`build_solid`, which turns both into one answer: the solid, or ``None`` with the reason.

``manifold3d`` is imported lazily (and can be passed in, so both behaviours are testable with
whichever version is installed).
"""

from __future__ import annotations

from collections.abc import Callable
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["build_solid", "mesh_solid", "face_origins", "MIN_TRIANGLES"]

MIN_TRIANGLES = 4  # the fewest triangles of a closed solid (a tetrahedron)


def _module(module: ModuleType | None) -> ModuleType:
    if module is not None:
        return module
    import manifold3d

    return manifold3d


def build_solid(
    build: Callable[[], Any], module: ModuleType | None = None
) -> tuple[Any | None, str]:
    """Call ``build()`` (which makes a ``manifold3d.Manifold``) and check what it made.

    Returns ``(solid, "")`` for a valid solid of at least :data:`MIN_TRIANGLES` triangles, else
    ``(None, reason)``: the raised ``ManifoldError`` (manifold3d >= 4.0), the non-OK status
    (manifold3d < 4.0), or too few triangles. Errors other than manifold3d's own propagate.
    """
    m3d = _module(module)
    error_type = getattr(m3d, "ManifoldError", None)
    try:
        solid = build()
    except Exception as exc:  # noqa: BLE001 - narrowed just below
        if error_type is None or not isinstance(exc, error_type):
            raise
        return None, f"manifold3d: {exc}"
    status = getattr(solid, "status", None)
    if status is not None:
        code = status()
        if code != m3d.Error.NoError:
            return None, f"manifold3d: {code}"
    if solid.num_tri() < MIN_TRIANGLES:
        return None, f"manifold3d: {solid.num_tri()} triangles, fewer than {MIN_TRIANGLES}"
    return solid, ""


def mesh_solid(
    vertices: ArrayLike, faces: ArrayLike, module: ModuleType | None = None
) -> tuple[Any | None, str]:
    """A ``manifold3d.Manifold`` of the triangle mesh ``vertices (n, 3)``, ``faces (m, 3)``, or
    ``(None, reason)`` when the mesh is not a closed oriented manifold (see :func:`build_solid`).

    The vertices go to manifold3d as float32, as its ``Mesh`` stores them.
    """
    m3d = _module(module)
    mesh = m3d.Mesh(
        vert_properties=np.ascontiguousarray(vertices, dtype=np.float32),
        tri_verts=np.ascontiguousarray(faces, dtype=np.uint32),
    )
    return build_solid(lambda: m3d.Manifold(mesh), m3d)


def face_origins(out: Any, ids: dict[int, int]) -> np.ndarray:
    """(n_faces,) int: for each triangle of ``out`` (the ``MeshGL`` of a boolean result), the
    label ``ids[original_id]`` of the input solid whose surface it lies on; -1 where its run's
    original id is not in ``ids``."""
    n_faces = len(np.asarray(out.tri_verts))
    labels = np.full(n_faces, -1, dtype=np.int64)
    starts = np.asarray(out.run_index, dtype=np.int64) // 3
    for run, original in enumerate(np.asarray(out.run_original_id)):
        labels[starts[run]:starts[run + 1]] = ids.get(int(original), -1)
    return labels
