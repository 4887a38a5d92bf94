"""Where the object's mass sits: through its closed volume (a solid) or over its surface (a
thin-walled shell: an empty mug, bucket or pan).

The scene (:func:`envs.scene.build_scene`) weighs the object as a solid of ``config.density``
(or of ``config.mass`` spread through its volume) unless ``config.mass_distribution`` is
``"shell"``: then ``config.mass`` is spread uniformly over the mesh's surface, which puts it
where a container's walls are and gives the inertia of a thin shell. Which mass and which
distribution an object gets is the bench's choice (``benchmarks.mass``); this module only holds
the integrals both need.
"""

from __future__ import annotations

import numpy as np
import trimesh

from envs.errors import TrialError

__all__ = ["surface_integrals", "shell_properties", "closed_volume"]


def surface_integrals(mesh: trimesh.Trimesh) -> tuple[float, np.ndarray, np.ndarray]:
    """Area, area centroid (3,) and the inertia about it of the surface at unit areal density
    (3, 3), exact for a triangle mesh.

    Per triangle of area ``A`` and corners ``v1, v2, v3`` (sum ``s``), the second moment is
    ``A / 12 * (sum_k v_k v_k^T + s s^T)``; the inertia is ``trace(M) I - M`` of their sum taken
    about the centroid. No orientation or closure is needed, so an open or single-sheet mesh
    (a cup modelled as one surface) is weighed as the sheet it is.
    """
    tri = np.asarray(mesh.triangles, dtype=float)  # (F, 3, 3)
    area = np.asarray(mesh.area_faces, dtype=float)  # (F,)
    total = float(area.sum())
    if not total > 0:
        raise TrialError("the object has no surface area; cannot spread a mass over it")
    centroid = (area[:, None] * tri.mean(axis=1)).sum(axis=0) / total
    t = tri - centroid
    s = t.sum(axis=1)  # (F, 3)
    second = (area[:, None, None] / 12.0) * (
        np.einsum("fki,fkj->fij", t, t) + np.einsum("fi,fj->fij", s, s)
    )
    moment = second.sum(axis=0)
    return total, centroid, np.trace(moment) * np.eye(3) - moment


def shell_properties(mesh: trimesh.Trimesh,
                     mass: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass (kg), centre of mass (3,) and inertia about it (3, 3) of ``mass`` spread uniformly
    over the surface of ``mesh`` (in metres), with the scene's tiny isotropic floor."""
    if not (np.isfinite(mass) and mass > 0):
        raise TrialError(f"a shell needs a mass > 0 kg, got {mass!r}")
    area, com, unit = surface_integrals(mesh)
    inertia = unit * (mass / area) + np.eye(3) * 1e-9 * mass
    return float(mass), com, inertia


def closed_volume(mesh: trimesh.Trimesh, hulls: tuple[np.ndarray, ...]) -> float:
    """The volume the scene weighs a solid by (m^3 when ``mesh`` is in metres): the mesh's when
    it is watertight, else the sum of its convex hulls' ((k, 3) vertex arrays, in the same
    units; overlaps counted twice), as ``envs.objects`` does."""
    if mesh.is_watertight and abs(mesh.volume) > 1e-12:
        return abs(float(mesh.volume))
    from envs.objects import _hull_integrals  # the object entity's own integral (late: cycle)

    return float(_hull_integrals(tuple(hulls))[0])
