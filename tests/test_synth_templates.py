"""The synthetic training templates: welded, watertight, labelled, deterministic."""

from __future__ import annotations

import numpy as np
import pytest

from handlegrasp.errors import InputError, MeshError
from handlegrasp.synth import (
    N_TRAIN,
    N_VARIATIONS,
    TEMPLATES,
    make_object,
    random_pose,
    specs,
    template_spec,
    transformed,
    weld,
)
from handlegrasp.synth.primitives import axis_point, segment

# A part must keep at least this share of the welded surface: the union must not swallow it
# (the smallest, the pocket watch's ring, keeps about 8%).
MIN_PART_AREA_SHARE = 0.02
# Meshes stay modest so segmentation and fitting run fast.
MAX_FACES = 6000
# Face centres sit on chords of the curved surface, slightly inside it: |F**e1 - 1| stays small.
ON_SURFACE_TOL = 0.05
# Transforming parameters then meshing must match meshing then transforming (float64 maths).
POSE_ATOL = 1e-9


def test_twelve_templates_with_seventy_two_variations() -> None:
    assert len(TEMPLATES) == 12
    assert len(specs("train")) == 12 * N_TRAIN
    assert len(specs("test")) == 12 * (N_VARIATIONS - N_TRAIN)
    assert len(specs("all")) == 12 * N_VARIATIONS


@pytest.mark.parametrize("name", TEMPLATES)
def test_template_welds_into_one_labelled_watertight_body(name: str) -> None:
    for variation in (0, N_VARIATIONS - 1):
        obj = make_object(name, variation)
        mesh = obj.mesh
        assert mesh.is_watertight and mesh.volume > 0
        assert len(mesh.split(only_watertight=False)) == 1
        assert len(mesh.faces) <= MAX_FACES
        assert obj.face_labels.shape == (len(mesh.faces),)
        area = np.bincount(obj.face_labels, weights=mesh.area_faces, minlength=2)
        assert len(area) == 2 and area.min() / area.sum() >= MIN_PART_AREA_SHARE
        assert 0 <= obj.handle < 2


def test_face_labels_lie_on_their_part() -> None:
    obj = make_object("mug", 3)
    centers = obj.mesh.triangles_center
    for index, part in enumerate(obj.parts):
        e1 = part.params[3]  # F**e1 is the scale-free pseudo-distance (1 on the surface)
        own = np.abs(part.inside_outside(centers[obj.face_labels == index]) ** e1 - 1.0)
        other = part.inside_outside(centers[obj.face_labels != index]) ** e1
        # faces of a part lie on it; faces of the other part lie outside it (the union's surface)
        assert np.median(own) < ON_SURFACE_TOL
        assert np.quantile(other, 0.01) > 1.0 - ON_SURFACE_TOL


def test_same_seed_same_object_other_seed_other_object() -> None:
    a, b = make_object("hammer", 5, seed=3), make_object("hammer", 5, seed=3)
    np.testing.assert_array_equal(a.params, b.params)
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    np.testing.assert_array_equal(a.face_labels, b.face_labels)
    assert not np.allclose(template_spec("hammer", 5, seed=4).params, a.params)
    assert not np.allclose(template_spec("hammer", 6, seed=3).params, a.params)


def test_transformed_spec_moves_the_parts_with_the_object() -> None:
    spec = template_spec("spoon", 2)
    rotation, translation, scale = random_pose(np.random.default_rng(0))
    moved = transformed(spec, rotation, translation, scale)
    for before, after in zip(spec.parts, moved.parts, strict=True):
        pts = before.to_mesh(8).vertices
        np.testing.assert_allclose(
            after.to_mesh(8).vertices, scale * pts @ rotation.T + translation, atol=POSE_ATOL
        )
    for t in (-1.0, 0.3, 1.0):
        expected = scale * rotation @ axis_point(spec.params[0], t) + translation
        np.testing.assert_allclose(axis_point(moved.params[0], t), expected, atol=POSE_ATOL)


def test_bad_requests_raise_input_errors() -> None:
    with pytest.raises(InputError, match="unknown template"):
        template_spec("teapot", 0)
    with pytest.raises(InputError, match="variation"):
        template_spec("mug", N_VARIATIONS)
    with pytest.raises(InputError, match="split"):
        specs("validation")
    with pytest.raises(InputError, match="distinct"):
        segment((0, 0, 0), (0, 0, 0), (1, 1))


def test_weld_refuses_parts_that_do_not_touch() -> None:
    from handlegrasp.superquadric import Superquadric

    a = Superquadric.from_parts(size=(1, 1, 1)).to_mesh(8)
    b = Superquadric.from_parts(size=(1, 1, 1), position=(5, 0, 0)).to_mesh(8)
    with pytest.raises(MeshError, match="separate bodies"):
        weld([a, b])
    mesh, labels = weld([a])
    assert mesh.is_watertight and set(labels.tolist()) == {0}
