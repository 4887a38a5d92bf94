"""segment(): the labels contract, one-part objects, awkward meshes, and bad input refused."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp.errors import InputError
from handlegrasp.segmentation import SEGMENTERS, handle_iou, rand_index_error, segment, segmenter
from handlegrasp.synth import make_object

# Agreement (Rand Index error) between the segmentations of one object given in two ways that
# describe the same surface (welded or not, faces shuffled): the same up to float noise.
SAME_SURFACE_RI = 1e-9
# A scan-like copy: 3% of the faces gone (holes everywhere, not watertight) and Gaussian noise
# of 0.2% of the size on every vertex. The handle must still come out whole.
HOLES_FRACTION = 0.03
NOISE_FRACTION = 0.002
NOISY_HANDLE_IOU = 0.8


def _labels_ok(labels: np.ndarray, n_faces: int) -> None:
    assert labels.shape == (n_faces,)
    assert np.issubdtype(labels.dtype, np.integer)
    k = int(labels.max()) + 1
    assert labels.min() == 0 and set(np.unique(labels)) == set(range(k))


@pytest.mark.parametrize(
    "mesh",
    [
        trimesh.creation.icosphere(4),
        trimesh.creation.box((1.0, 2.0, 3.0)).subdivide().subdivide(),
        trimesh.creation.capsule(height=2.0, radius=0.4, count=[24, 24]),
    ],
    ids=["sphere", "box", "capsule"],
)
def test_one_part_objects_are_one_segment(mesh: trimesh.Trimesh) -> None:
    labels = segment(mesh)
    _labels_ok(labels, len(mesh.faces))
    assert labels.max() == 0


def test_labels_follow_the_faces_as_given() -> None:
    obj = make_object("mug", 40)
    labels = segment(obj.mesh)
    _labels_ok(labels, len(obj.mesh.faces))
    # Shuffled faces: the same partition, carried along with the faces.
    rng = np.random.default_rng(0)
    order = rng.permutation(len(obj.mesh.faces))
    shuffled = trimesh.Trimesh(obj.mesh.vertices, obj.mesh.faces[order], process=False)
    assert rand_index_error(segment(shuffled), labels[order]) < SAME_SURFACE_RI
    # A triangle soup (every face with its own three vertices, as STL gives) is welded first.
    soup = trimesh.Trimesh(
        obj.mesh.triangles.reshape(-1, 3),
        np.arange(3 * len(obj.mesh.faces)).reshape(-1, 3),
        process=False,
    )
    assert rand_index_error(segment(soup), labels) < SAME_SURFACE_RI


def test_plain_arrays_and_tiny_meshes() -> None:
    class Arrays:  # anything with vertices and faces will do
        vertices = trimesh.creation.icosphere(2).vertices
        faces = trimesh.creation.icosphere(2).faces

    _labels_ok(segment(Arrays()), len(Arrays.faces))
    tri = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    assert segment(tri).tolist() == [0]


@pytest.mark.parametrize("name", ["mug", "hammer"])
def test_open_and_noisy_mesh_still_segments(name: str) -> None:
    obj = make_object(name, 40)
    rng = np.random.default_rng(1)
    keep = rng.random(len(obj.mesh.faces)) > HOLES_FRACTION
    noise = rng.normal(0, NOISE_FRACTION * obj.mesh.scale, obj.mesh.vertices.shape)
    mesh = trimesh.Trimesh(obj.mesh.vertices + noise, obj.mesh.faces[keep], process=False)
    assert not mesh.is_watertight
    labels = segment(mesh)
    _labels_ok(labels, int(keep.sum()))
    handle = (obj.face_labels == obj.handle)[keep]
    assert handle_iou(labels, handle, mesh.area_faces) >= NOISY_HANDLE_IOU


def test_unknown_method_lists_the_valid_ones() -> None:
    with pytest.raises(InputError, match="unknown segmentation method 'kmeans'") as info:
        segment(trimesh.creation.icosphere(1), method="kmeans")
    for name in ("watershed", "coacd"):
        assert repr(name) in str(info.value)
    assert {"watershed", "coacd"} <= set(SEGMENTERS)


@pytest.mark.parametrize(
    "opts, match",
    [
        ({"radius": -0.1}, "radius"),
        ({"radius": 2.0}, "radius"),
        ({"min_area": 1.5}, "min_area"),
        ({"max_parts": 0}, "max_parts"),
        ({"threshold": float("nan")}, "threshold"),
        ({"colour": "red"}, "bad options"),
    ],
)
def test_bad_options_are_refused(opts: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        segmenter("watershed", **opts)


@pytest.mark.parametrize(
    "vertices, faces, match",
    [
        (np.zeros((4, 2)), [[0, 1, 2]], "vertices must be"),
        (np.eye(3), [[0, 1, 5]], "indices"),
        (np.eye(3), np.zeros((0, 3), int), "faces must be"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]]), [[0, 1, 2]], "NaN"),
        (np.eye(3), [[0.0, 1.0, 2.0]], "integer"),
    ],
)
def test_bad_meshes_are_refused(vertices, faces, match: str) -> None:
    mesh = type("M", (), {"vertices": np.asarray(vertices), "faces": np.asarray(faces)})()
    with pytest.raises(InputError, match=match):
        segment(mesh)


def test_not_a_mesh_is_refused() -> None:
    with pytest.raises(InputError, match="expected a mesh"):
        segment("mug.obj")


def test_public_names_import_cleanly() -> None:
    import handlegrasp
    import handlegrasp.segmentation as seg

    namespace: dict[str, object] = {}
    exec("from handlegrasp.segmentation import *", namespace)
    assert [name for name in seg.__all__ if name not in namespace] == []
    assert handlegrasp.segment is seg.segment
