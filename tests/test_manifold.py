"""handlegrasp.manifold: one answer whether manifold3d raises (>= 4.0) or returns a status (< 4.0).

The installed manifold3d is tested for real; the other version's behaviour is reproduced by a
stand-in module with the documented interface of that version, since only one manifold3d can be
installed at a time.
"""

from __future__ import annotations

import enum
from types import SimpleNamespace

import pytest
import trimesh

from handlegrasp.manifold import MIN_TRIANGLES, build_solid, mesh_solid


def _open_box() -> trimesh.Trimesh:
    box = trimesh.creation.box()
    return trimesh.Trimesh(box.vertices, box.faces[:-1], process=False)


def test_the_installed_manifold3d_builds_a_closed_box_and_refuses_an_open_one() -> None:
    box = trimesh.creation.box()
    solid, why = mesh_solid(box.vertices, box.faces)
    assert solid is not None and why == ""
    assert solid.num_tri() == len(box.faces)
    solid, why = mesh_solid(_open_box().vertices, _open_box().faces)
    assert solid is None and why.startswith("manifold3d:")


class _Error(enum.Enum):
    NoError = 0
    NotManifold = 1


class _Solid:
    def __init__(self, status: _Error, triangles: int) -> None:
        self._status, self._triangles = status, triangles

    def status(self) -> _Error:
        return self._status

    def num_tri(self) -> int:
        return self._triangles


class _ManifoldError(Exception):
    pass


def _module(raises: bool) -> SimpleNamespace:
    """manifold3d as it behaves before 4.0 (``raises=False``) or from 4.0 on (``raises=True``):
    a mesh whose last triangle was removed is not closed."""

    def manifold(mesh: SimpleNamespace) -> _Solid:
        closed = len(mesh.tri_verts) == 12
        if not closed and raises:
            raise _ManifoldError("Not manifold")
        return _Solid(_Error.NoError if closed else _Error.NotManifold, len(mesh.tri_verts))

    namespace = SimpleNamespace(Error=_Error, Mesh=SimpleNamespace, Manifold=manifold)
    if raises:
        namespace.ManifoldError = _ManifoldError
    return namespace


@pytest.mark.parametrize("raises", [False, True], ids=["status (< 4.0)", "raises (>= 4.0)"])
def test_both_manifold3d_behaviours_give_the_same_answer(raises: bool) -> None:
    module = _module(raises)
    box = trimesh.creation.box()
    solid, why = mesh_solid(box.vertices, box.faces, module)
    assert solid is not None and why == ""
    solid, why = mesh_solid(_open_box().vertices, _open_box().faces, module)
    assert solid is None
    assert why == ("manifold3d: Not manifold" if raises else f"manifold3d: {_Error.NotManifold}")


def test_a_solid_with_too_few_triangles_is_refused() -> None:
    module = _module(raises=True)
    solid, why = build_solid(lambda: _Solid(_Error.NoError, MIN_TRIANGLES - 1), module)
    assert solid is None and f"fewer than {MIN_TRIANGLES}" in why


def test_errors_that_are_not_manifold3d_s_own_propagate() -> None:
    def broken() -> _Solid:
        raise MemoryError("out of memory")

    with pytest.raises(MemoryError):
        build_solid(broken, _module(raises=True))
    with pytest.raises(MemoryError):
        build_solid(broken, _module(raises=False))

