"""Closed primitive solids for the everyday objects, placed in metres (z up).

Each helper returns a new watertight :class:`trimesh.Trimesh`: a cylinder or capsule between
two points, a box at a centre, a sphere or ellipsoid, a full ring, a standing half-ring arch or a
sideways lug, and solids of revolution about z from a (radius, height) profile (a pan, a bell,
a bat's barrel). A :class:`Solid` names one of them and says whether it belongs to the part
a person grasps, or is a vessel's hollow, cut from the union of the others. A :class:`Detail`
says how finely they are tessellated: the full detail of a CAD export, or about 1/F of the
sections of a low-poly (game asset) model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh
from trimesh.transformations import rotation_matrix

from handlegrasp.errors import InputError

__all__ = ["Detail", "FULL", "Solid", "box", "cylinder", "capsule", "sphere", "ellipsoid",
           "ring", "arch", "lug", "revolved", "sphere_slice", "at"]

SECTIONS = 32  # around a cylinder, a capsule or a solid of revolution
RING_SECTIONS = (40, 12)  # (along the ring, around its tube)
PROFILE_POINTS = 12  # along a sphere slice's arc
# the floors of a coarse detail: a low-poly cylinder keeps at least 6 sides, a torus 8 x 4
# segments, a capsule's or a sphere slice's arc 4 points, an icosphere one subdivision (80 faces)
MIN_SECTIONS = 6
MIN_RING_SECTIONS = (8, 4)
MIN_PROFILE_POINTS = 4
MIN_SUBDIVISIONS = 1


@dataclass(frozen=True)
class Detail:
    """How finely the primitives are tessellated: every section count (around a cylinder or a
    solid of revolution, along and around a ring, along a profile's arc) divided by
    ``coarse``, rounded and held at its floor, and an icosphere ``round(log2(coarse))``
    subdivisions fewer (one level fewer quarters its faces, halving its sections). ``coarse``
    1 (:data:`FULL`) is the full detail, the counts as given."""

    coarse: int = 1

    def __post_init__(self) -> None:
        if isinstance(self.coarse, bool) or not isinstance(self.coarse, int) or self.coarse < 1:
            raise InputError(f"the coarse factor must be an integer >= 1, got {self.coarse!r}")

    def sections(self, full: int, floor: int = MIN_SECTIONS) -> int:
        """``full`` sections at this detail: about ``full / coarse``, at least ``floor`` (never
        more than ``full``)."""
        if self.coarse == 1:
            return full
        return min(full, max(floor, round(full / self.coarse)))

    def subdivisions(self, full: int) -> int:
        """An icosphere's ``full`` subdivision levels at this detail (at least
        ``MIN_SUBDIVISIONS``, never more than ``full``)."""
        if self.coarse == 1:
            return full
        return min(full, max(MIN_SUBDIVISIONS, full - round(math.log2(self.coarse))))


FULL = Detail()


@dataclass(frozen=True)
class Solid:
    """One closed primitive of an object: its name, its mesh, whether it is (part of) the
    grasped part, and whether it is a hollow cut out of the others."""

    name: str
    mesh: trimesh.Trimesh
    handle: bool = False
    cut: bool = False  # a hollow: subtracted from the union of the others (never the handle)

    def __post_init__(self) -> None:
        if self.handle and self.cut:
            raise InputError(f"solid {self.name!r}: a cut (a hollow) cannot be the handle")


def at(mesh: trimesh.Trimesh, matrix: np.ndarray) -> trimesh.Trimesh:
    """A copy of ``mesh`` moved by the (4, 4) ``matrix``."""
    out = mesh.copy()
    out.apply_transform(matrix)
    return out


def box(size: Sequence[float], centre: Sequence[float] = (0, 0, 0), yaw: float = 0.0,
        pitch: float = 0.0) -> trimesh.Trimesh:
    """An axis-aligned box of full ``size`` (3,), turned by ``pitch`` about y, then ``yaw``
    about z, centred at ``centre`` (3,)."""
    m = trimesh.creation.box(extents=np.asarray(size, dtype=float))
    m.apply_transform(rotation_matrix(pitch, [0, 1, 0]))
    m.apply_transform(rotation_matrix(yaw, [0, 0, 1]))
    m.apply_translation(np.asarray(centre, dtype=float))
    return m


def _along(p0: Sequence[float], p1: Sequence[float]) -> tuple[np.ndarray, float]:
    """The (4, 4) transform taking +z at the origin to the segment p0 -> p1, and its length."""
    a, b = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    d = b - a
    length = float(np.linalg.norm(d))
    matrix = trimesh.geometry.align_vectors([0, 0, 1], d / length)
    matrix[:3, 3] = (a + b) / 2
    return matrix, length


def cylinder(p0: Sequence[float], p1: Sequence[float], radius: float,
             sections: int = SECTIONS, detail: Detail = FULL) -> trimesh.Trimesh:
    """A cylinder of ``radius`` whose axis runs from ``p0`` (3,) to ``p1`` (3,), ``sections``
    sides at full ``detail``."""
    return trimesh.creation.cylinder(radius, segment=[p0, p1],
                                     sections=detail.sections(sections))


def capsule(p0: Sequence[float], p1: Sequence[float], radius: float,
            detail: Detail = FULL) -> trimesh.Trimesh:
    """A cylinder from ``p0`` to ``p1`` (3,) with hemispherical ends of ``radius`` beyond them."""
    matrix, length = _along(p0, p1)
    count = [detail.sections(SECTIONS, MIN_PROFILE_POINTS), detail.sections(SECTIONS // 2)]
    m = trimesh.creation.capsule(height=length, radius=radius, count=count)
    return at(m, matrix)  # trimesh's capsule is centred at the origin


def sphere(centre: Sequence[float], radius: float, subdivisions: int = 3,
           detail: Detail = FULL) -> trimesh.Trimesh:
    return ellipsoid(centre, (radius, radius, radius), subdivisions, detail)


def ellipsoid(centre: Sequence[float], radii: Sequence[float],
              subdivisions: int = 3, detail: Detail = FULL) -> trimesh.Trimesh:
    """An ellipsoid of semi-axes ``radii`` (3,) along x, y, z at ``centre`` (3,): an icosphere
    of ``subdivisions`` levels at full ``detail``, scaled."""
    m = trimesh.creation.icosphere(subdivisions=detail.subdivisions(subdivisions), radius=1.0)
    m.apply_scale(np.asarray(radii, dtype=float))
    m.apply_translation(np.asarray(centre, dtype=float))
    return m


def _torus(radius: float, tube: float, detail: Detail) -> trimesh.Trimesh:
    """A torus about z of major ``radius`` and tube radius ``tube`` at ``detail``."""
    return trimesh.creation.torus(
        radius, tube, major_sections=detail.sections(RING_SECTIONS[0], MIN_RING_SECTIONS[0]),
        minor_sections=detail.sections(RING_SECTIONS[1], MIN_RING_SECTIONS[1]))


def ring(centre: Sequence[float], radius: float, tube: float, normal: Sequence[float] = (0, 1, 0),
         scale: Sequence[float] = (1, 1, 1), detail: Detail = FULL) -> trimesh.Trimesh:
    """A full torus of major ``radius`` and tube radius ``tube``, first stretched by ``scale``
    (3,) in its own frame (ring in the xy-plane), then turned so its axis is ``normal`` (3,)."""
    m = _torus(radius, tube, detail)
    m.apply_scale(np.asarray(scale, dtype=float))
    m.apply_transform(trimesh.geometry.align_vectors([0, 0, 1], np.asarray(normal, dtype=float)))
    m.apply_translation(np.asarray(centre, dtype=float))
    return m


def _half_ring(radius: float, tube: float, detail: Detail) -> trimesh.Trimesh:
    """Half a torus: its two cut ends at (+-radius, 0, 0), its bow up along +z."""
    m = _torus(radius, tube, detail)
    keep = trimesh.creation.box(extents=[4 * radius, 2 * radius, 4 * radius])
    keep.apply_translation([0, radius, 0])  # y >= 0: half the ring, capped by the cut
    m = trimesh.boolean.intersection([m, keep], engine="manifold")
    m.apply_transform(rotation_matrix(np.pi / 2, [1, 0, 0]))  # y -> z: the half stands up
    return m


def arch(centre: Sequence[float], radius: float, tube: float, height: float | None = None,
         yaw: float = 0.0, detail: Detail = FULL) -> trimesh.Trimesh:
    """A standing half ring (a bucket's bail, a bag's strap): its cut ends at ``centre`` (3,)
    +- ``radius`` along x turned by ``yaw`` about z, its top ``height`` (default ``radius``)
    above them."""
    m = _half_ring(radius, tube, detail)
    m.apply_scale([1, 1, (height or radius) / radius])
    m.apply_transform(rotation_matrix(yaw, [0, 0, 1]))
    m.apply_translation(np.asarray(centre, dtype=float))
    return m


def lug(centre: Sequence[float], radius: float, tube: float, reach: float | None = None,
        yaw: float = 0.0, upright: bool = False, detail: Detail = FULL) -> trimesh.Trimesh:
    """A half ring standing out sideways from a wall: its bow ``reach`` (default ``radius``)
    out along +x turned by ``yaw`` about z, its cut ends at ``centre`` (3,) +- ``radius``
    along y (a pot's lug) or, ``upright``, along z (a mug's D handle)."""
    m = _half_ring(radius, tube, detail)
    m.apply_scale([1, 1, (reach or radius) / radius])
    m.apply_transform(rotation_matrix(np.pi / 2, [0, 1, 0]))  # ends along z, bow along +x
    if not upright:
        m.apply_transform(rotation_matrix(np.pi / 2, [1, 0, 0]))  # ends along y
    m.apply_transform(rotation_matrix(yaw, [0, 0, 1]))
    m.apply_translation(np.asarray(centre, dtype=float))
    return m


def revolved(profile: Sequence[Sequence[float]], centre: Sequence[float] = (0, 0, 0),
             sections: int = SECTIONS, detail: Detail = FULL) -> trimesh.Trimesh:
    """The solid swept by the (k, 2) ``profile`` of (radius, z) about the z-axis (first and last
    points on the axis, radius 0, close it) in ``sections`` at full ``detail``, moved to
    ``centre`` (3,)."""
    m = trimesh.creation.revolve(np.asarray(profile, dtype=float),
                                 sections=detail.sections(sections))
    m.apply_translation(np.asarray(centre, dtype=float))
    return m


def sphere_slice(radius: float, centre_z: float, bottom: float, top: float,
                 n: int = PROFILE_POINTS, detail: Detail = FULL) -> np.ndarray:
    """(k + 2, 2) (radius, z) profile of the slice ``bottom <= z <= top`` of a sphere of
    ``radius`` centred at height ``centre_z``, closed on the axis, for :func:`revolved`: ``k``
    points along the arc (``n`` at full ``detail``; fewer where a pole is the closing point)."""
    z = np.linspace(bottom, top, detail.sections(n, MIN_PROFILE_POINTS))
    r = np.sqrt(np.maximum(radius ** 2 - (z - centre_z) ** 2, 0.0))
    keep = r > 1e-3 * radius  # a pole is the closing point on the axis, not a ring of radius 0
    return np.vstack([[0, bottom], np.column_stack([r[keep], z[keep]]), [0, top]])
