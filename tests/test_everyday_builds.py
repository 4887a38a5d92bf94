"""The everyday kinds' other builds (benchmarks.everyday): assemblies of closed shells, each
face labelled with its shell's solid; low-poly builds at a coarse Detail, fewer faces and still
fusable at every factor measured; the full Detail the fused meshes as before; the measure's
part shares over distinct faces and its buried contacts."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from benchmarks.everyday import FULL, KINDS, Detail, assemble, build, kind_names, shells
from benchmarks.everyday.measure import STAGES, measure_one, part_shares, winding_numbers
from benchmarks.everyday.shapes import Solid, box, cylinder
from benchmarks.handle_everyday import everyday_section
from handlegrasp.errors import InputError
from handlegrasp.geometry import closest_point

COARSE = (2, 3, 4)  # the low-poly factors measured (benchmarks.handle_everyday --coarse)
# the fused faces of all 39 kinds at full detail, as at 5cbc469 before the Detail was threaded
FULL_FACES = 42034
BOX_FACES = 12  # a box has no sections to coarsen
ON_SOLID_TOL = 1e-6  # metres: a face labelled with a solid lies on that solid (or a cut)


def _kind(name: str):
    return next(k for k in KINDS if k.name == name)


def test_full_detail_is_the_fused_set_as_before() -> None:
    assert Detail(1) == FULL
    assert sum(len(build(k).mesh.faces) for k in KINDS) == FULL_FACES
    mug = build("mug", Detail(1))
    assert np.array_equal(mug.mesh.vertices, build("mug").mesh.vertices)
    assert np.array_equal(mug.mesh.faces, build("mug").mesh.faces)


def test_detail_divides_sections_down_to_their_floors() -> None:
    assert Detail(2).sections(48) == 24 and Detail(3).sections(32) == 11
    assert Detail(8).sections(32) == 6  # a cylinder keeps 6 sides
    assert Detail(4).sections(12, floor=4) == 4 and Detail(4).sections(3, floor=4) == 3
    assert [Detail(f).subdivisions(3) for f in (1, 2, 3, 4, 16)] == [3, 2, 1, 1, 1]
    for bad in (0, -2, 1.5, True):
        with pytest.raises(InputError, match="integer >= 1"):
            Detail(bad)


@pytest.mark.parametrize("factor", COARSE)
def test_every_kind_fuses_low_poly(factor: int) -> None:
    detail = Detail(factor)
    for kind in KINDS:
        full, coarse = build(kind), build(kind, detail)
        mesh = coarse.mesh
        assert mesh.is_watertight and mesh.is_volume and mesh.body_count == 1, kind.name
        assert len(mesh.faces) < len(full.mesh.faces), kind.name
        assert coarse.solid_names == full.solid_names and coarse.on_handle.any(), kind.name
        assert len(assemble(kind, detail).mesh.faces) < len(assemble(kind).mesh.faces)
        for a, b in zip(kind.solids(FULL), kind.solids(detail), strict=True):
            if len(a.mesh.faces) > BOX_FACES:  # every primitive with sections is coarser
                assert len(b.mesh.faces) < len(a.mesh.faces), (kind.name, a.name)


def test_mug_assembled_is_closed_shells_labelled_by_solid() -> None:
    kind = _kind("mug")
    solids = kind.solids(FULL)
    obj = assemble(kind)
    assert obj.assembled and not build(kind).assembled
    assert obj.mesh.is_watertight and obj.mesh.body_count >= 2
    handle = obj.solid_names.index("D handle")
    pieces = trimesh.graph.connected_component_labels(obj.mesh.face_adjacency,
                                                      len(obj.mesh.faces))
    for piece in np.unique(pieces):  # each shell is its own piece, of one solid
        assert len(np.unique(obj.solid_labels[pieces == piece])) == 1
    on = obj.solid_labels == handle
    assert np.array_equal(obj.on_handle, on) and on.any() and not on.all()
    shell = trimesh.Trimesh(obj.mesh.vertices, obj.mesh.faces[on], process=False)
    assert shell.is_watertight and shell.volume > 0
    # the handle shell's faces lie on the D handle or on the hollow cut out of it
    centres = shell.triangles_center
    near = np.minimum(closest_point(solids[handle].mesh, centres)[1],
                      closest_point(solids[1].mesh, centres)[1])
    assert near.max() < ON_SOLID_TOL


@pytest.mark.parametrize("name", kind_names())
def test_every_kind_assembles(name: str) -> None:
    kind = _kind(name)
    solids = kind.solids(FULL)
    obj = assemble(kind)
    labels = set(np.unique(obj.solid_labels).tolist())
    assert labels <= {i for i, s in enumerate(solids) if not s.cut}
    assert set(obj.handle_solids) <= labels  # no handle is swallowed by a hollow
    for label in labels:
        shell = trimesh.Trimesh(obj.mesh.vertices, obj.mesh.faces[obj.solid_labels == label],
                                process=False)
        assert shell.is_watertight and shell.volume > 0, solids[label].name
    assert obj.mesh.area > build(kind).mesh.area  # the shells' buried faces are kept


def test_shells_drop_a_solid_the_cuts_swallow() -> None:
    solids = [Solid("cup", cylinder((0, 0, 0), (0, 0, 0.1), 0.05)),
              Solid("bead", box((0.01, 0.01, 0.01), (0, 0, 0.05))),
              Solid("hollow", cylinder((0, 0, 0.01), (0, 0, 0.11), 0.04), cut=True)]
    mesh, labels = shells(solids)
    assert mesh.is_watertight and set(labels.tolist()) == {0}
    with pytest.raises(InputError, match="not a cut"):
        shells(solids[2:])


def test_part_shares_count_each_face_once() -> None:
    obj = build("cleaver")
    handle, body = np.flatnonzero(obj.on_handle), np.flatnonzero(~obj.on_handle)
    part = np.concatenate([handle, body[:1]])
    once = part_shares(obj, [part])[0]
    assert part_shares(obj, [np.concatenate([part, part, handle])])[0] == pytest.approx(once)
    assert part_shares(obj, [handle, body]) == [pytest.approx(1.0), pytest.approx(0.0)]


def test_winding_numbers_tell_inside_from_outside() -> None:
    sphere = trimesh.creation.icosphere(subdivisions=2)
    w = winding_numbers(sphere, np.array([[0, 0, 0], [0.9, 0, 0], [2, 0, 0], [0, -3, 1]]))
    assert w == pytest.approx([1, 1, 0, 0], abs=1e-9)


def test_assembled_record_and_section() -> None:
    record = measure_one(assemble("cleaver"))
    assert record["stage"] in STAGES and 0 <= record["buried"] <= 4
    assert (record["stage"] == "ok") == (record["chose"] and record["contacts"])
    text = everyday_section(["cleaver"], assembled=True, coarse=(2,))
    for build_name in ("assembled", "fused, coarse 2", "assembled, coarse 2"):
        assert f"Build {build_name}:" in text and f"| {build_name} | 1 |" in text
    assert "4 plans in" in text
