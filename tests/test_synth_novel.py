"""Novel evaluation objects: welded, labelled, posed, and never among the training templates."""

from __future__ import annotations

import numpy as np
import pytest

from handlegrasp.errors import InputError
from handlegrasp.synth import TEMPLATES
from handlegrasp.synth.novel import HOLDOUT, NOVEL, ROOMS, make_novel, novel_spec, novel_specs

# A labelled part must keep a visible share of the surface after the union.
MIN_PART_AREA_SHARE = 0.02
# Posing is a similarity transform: volumes scale by scale**3 (up to the float32 of the union).
VOLUME_RTOL = 1e-4


def test_novel_objects_are_not_training_templates() -> None:
    assert not (set(NOVEL) | set(HOLDOUT)) & set(TEMPLATES)
    assert not set(NOVEL) & set(HOLDOUT)
    assert len(NOVEL) == 20
    assert {room for room, _ in NOVEL.values()} == set(ROOMS)


@pytest.mark.parametrize("name", [*NOVEL, *HOLDOUT])
def test_novel_object_welds_into_one_labelled_body(name: str) -> None:
    obj = make_novel(name, 1)
    assert obj.mesh.is_watertight and obj.mesh.volume > 0
    assert len(obj.mesh.split(only_watertight=False)) == 1
    area = np.bincount(obj.face_labels, weights=obj.mesh.area_faces, minlength=len(obj.params))
    assert area.min() / area.sum() >= MIN_PART_AREA_SHARE
    assert 0 <= obj.handle < len(obj.params)


def test_posing_is_a_random_similarity_transform() -> None:
    flat = make_novel("pan", 2, posed=False)
    posed = make_novel("pan", 2)
    sizes = posed.params[:, :3] / flat.params[:, :3]
    scale = float(sizes[0, 0])
    np.testing.assert_allclose(sizes, scale)
    assert posed.mesh.volume == pytest.approx(scale**3 * flat.mesh.volume, rel=VOLUME_RTOL)
    assert not np.allclose(posed.mesh.bounds, flat.mesh.bounds)
    np.testing.assert_array_equal(novel_spec("pan", 2).params, posed.params)  # deterministic


def test_novel_specs_cover_every_object() -> None:
    specs = novel_specs(per_object=2)
    assert len(specs) == 2 * len(NOVEL)
    assert len(novel_specs(per_object=1, group="holdout")) == len(HOLDOUT)
    with pytest.raises(InputError, match="unknown novel object"):
        novel_spec("teleporter")
    with pytest.raises(InputError, match="group"):
        novel_specs(1, group="attic")
