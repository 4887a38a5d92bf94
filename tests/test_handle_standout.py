"""The stand-out rule: a slim grip standing out of a bulky body wins, measured from the mesh."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp.analysis import find_handle
from handlegrasp.errors import InputError
from handlegrasp.frame import normalised
from handlegrasp.handle import choose_handle, pair_scores
from handlegrasp.handle.standout import (
    BODY_BULK,
    GRIP_BULK,
    STANDOUT_SHARE,
    PartShapes,
    part_shapes,
    standout_rule,
)
from handlegrasp.synth import make_object

# part_shapes works on the normalised mesh; a rigid motion and a uniform scale change it by
# rounding only (the frame is recomputed), and 1e-5-diagonal vertex noise by far less than the
# margins the rule's thresholds leave (0.1 and more on the templates below).
POSE_ATOL = 1e-6
NOISE_ATOL = 0.02


def _true_shapes(template: str, variation: int = 0) -> tuple[PartShapes, int]:
    obj = make_object(template, variation)
    parts = [obj.part_faces(i) for i in range(len(obj.spec.params))]
    return part_shapes(normalised(obj.mesh)[2], parts), obj.handle


@pytest.mark.parametrize("template", ["mug", "cup", "bucket"])
def test_a_loop_handle_stands_out_of_its_body(template: str) -> None:
    shapes, handle = _true_shapes(template)
    body = 1 - handle
    assert shapes.bulk[body] >= BODY_BULK
    assert shapes.outside[handle] >= STANDOUT_SHARE and shapes.bulk[handle] <= GRIP_BULK
    rule = standout_rule(shapes)
    assert rule[body, handle] and not rule[handle, body]


@pytest.mark.parametrize("template", ["knife", "hammer", "pocket_watch", "bag",
                                      "screwdriver_like"])
def test_objects_without_a_body_leave_every_pair_to_the_network(template: str) -> None:
    # long tools have no compact part; the watch's disk and the bag are flat, and a flat body's
    # loop is left to the network (the watch is grasped by its case, not its small bow)
    if template == "screwdriver_like":  # a grip and a thin shaft: long, never a body
        grip = trimesh.creation.cylinder(radius=0.015, height=0.1)
        shaft = trimesh.creation.cylinder(radius=0.003, height=0.1)
        shaft.apply_translation([0.0, 0.0, 0.1])
        mesh = trimesh.util.concatenate([grip, shaft])
        parts = [np.arange(len(grip.faces)), np.arange(len(grip.faces), len(mesh.faces))]
        shapes = part_shapes(normalised(mesh)[2], parts)
    else:
        shapes, _ = _true_shapes(template)
    assert not standout_rule(shapes).any()


def test_shapes_do_not_change_with_pose_and_scale() -> None:
    obj = make_object("mug", 3)
    parts = [obj.part_faces(i) for i in range(2)]
    rotation = trimesh.transformations.random_rotation_matrix(np.random.default_rng(5).random(3))
    moved = obj.mesh.copy()
    moved.apply_transform(rotation)
    moved.apply_scale(7.5)
    moved.apply_translation([3.0, -2.0, 1.0])
    a = part_shapes(normalised(obj.mesh)[2], parts)
    b = part_shapes(normalised(moved)[2], parts)
    for name in ("outside", "bulk", "spread"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), atol=POSE_ATOL, err_msg=name)


def test_micrometre_noise_barely_moves_the_shapes() -> None:
    obj = make_object("mug", 1)
    parts = [obj.part_faces(i) for i in range(2)]
    diagonal = float(np.linalg.norm(obj.mesh.extents))
    noisy = trimesh.Trimesh(obj.mesh.vertices + np.random.default_rng(0).normal(
        scale=1e-5 * diagonal, size=obj.mesh.vertices.shape), obj.mesh.faces, process=False)
    a = part_shapes(normalised(obj.mesh)[2], parts)
    b = part_shapes(normalised(noisy)[2], parts)
    np.testing.assert_allclose(a.outside, b.outside, atol=NOISE_ATOL)
    np.testing.assert_allclose(a.bulk, b.bulk, atol=NOISE_ATOL)


def test_the_rule_overrules_a_network_that_prefers_the_body() -> None:
    # codes that make any network's pair score a coin flip: identical parts
    codes = np.tile([1.0, 1.0, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0], (3, 1))
    shapes = PartShapes(outside=np.array([0.9, 0.9, 0.0]), bulk=np.array([0.8, 0.05, 0.1]),
                        spread=np.array([[1.0, 0.9, 0.8], [1.0, 0.6, 0.1], [1.0, 0.9, 0.2]]))
    # part 0 is the body (outside the rest too, but bulky), part 1 stands out (slim, elongated,
    # outside), part 2 lies inside the rest
    assert standout_rule(shapes)[0, 1] and standout_rule(shapes)[2, 1]
    p = pair_scores(codes, shapes=shapes)
    assert p[1, 0] == 1.0 and p[1, 2] == 1.0 and p[0, 1] == 0.0
    assert choose_handle(codes, shapes=shapes)[0] == 1
    # without the rule every pair is a tie, and a tie goes to the first part
    assert choose_handle(codes)[0] == 0


def test_shapes_of_another_length_are_refused() -> None:
    codes = np.tile([1.0, 1.0, 0.5, 0.5, 0.5, 0.0, 0.0, 0.0], (2, 1))
    shapes = PartShapes(np.zeros(3), np.zeros(3), np.ones((3, 3)))
    with pytest.raises(InputError, match="shapes describe 3 parts, codes 2"):
        pair_scores(codes, shapes=shapes)


def test_a_flat_part_has_no_bulk_and_does_not_crash() -> None:
    box = trimesh.creation.box([1.0, 1.0, 1.0])
    fin = trimesh.Trimesh([[0.5, -0.2, 0.0], [1.5, -0.2, 0.0], [1.5, 0.2, 0.0], [0.5, 0.2, 0.0]],
                          [[0, 1, 2], [0, 2, 3]], process=False)  # a plane: no hull volume
    mesh = trimesh.util.concatenate([box, fin])
    shapes = part_shapes(mesh, [np.arange(12), np.arange(12, 14)])
    assert shapes.bulk[1] == 0.0 and shapes.outside[1] > 0.9
    # the hull of the cube and the fin: 1 + the integral of (1 - t)(1 - 0.6 t) over t in [0, 1]
    assert shapes.bulk[0] == pytest.approx(1.0 / 1.4, rel=1e-9)


def test_find_handle_records_the_method_and_the_paper_method_uses_no_shapes() -> None:
    mesh = make_object("mug", 0).mesh
    ours = find_handle(mesh, handle_method="geometric")
    paper = find_handle(mesh, handle_method="paper")
    assert ours.method == "geometric" and ours.shapes is not None
    assert paper.method == "paper" and paper.shapes is None
    with pytest.raises(InputError, match="unknown handle_method 'nope'; valid: 'paper'"):
        find_handle(mesh, handle_method="nope")


def test_a_body_cut_into_fragments_is_still_a_body() -> None:
    # a scanned cup's wall, rim and base come out as separate segments, none bulky alone
    obj = make_object("mug", 0)
    unit = normalised(obj.mesh)[2]
    body, handle = obj.part_faces(1 - obj.handle), obj.part_faces(obj.handle)
    height = unit.triangles_center[body] @ np.linalg.svd(unit.vertices - unit.vertices.mean(0),
                                                         full_matrices=False)[2][0]
    cuts = np.quantile(height, [1 / 3, 2 / 3])
    fragments = [body[height < cuts[0]], body[(height >= cuts[0]) & (height < cuts[1])],
                 body[height >= cuts[1]]]
    shapes = part_shapes(unit, [*fragments, handle])
    assert (shapes.bulk[:3] < BODY_BULK).all()  # no fragment is a body alone
    assert shapes.has_body
    rule = standout_rule(shapes)
    assert rule[:3, 3].all() and not rule[3, :3].any()
