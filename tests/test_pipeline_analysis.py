"""The analysis (handlegrasp.analysis) on top of the object taken apart (handlegrasp.parts): the
same parts, codes and candidates both ways, and the order the parts are tried in."""

from __future__ import annotations

import numpy as np
import pytest

from handlegrasp.analysis import Analysis, find_handle
from handlegrasp.parts import MIN_CHOICE_AREA, take_apart
from handlegrasp.synth import make_object

# A part counts as "the handle" when most of its area lies on the labelled handle faces.
MAJORITY = 0.5


@pytest.fixture(scope="module")
def hammer():
    return make_object("hammer", 41)


def test_find_handle_chooses_among_the_parts_take_apart_finds(hammer) -> None:
    found = find_handle(hammer.mesh, seed=0)
    parts = take_apart(hammer.mesh, seed=0)
    assert [f.tolist() for f in parts.part_faces] == [f.tolist() for f in found.part_faces]
    np.testing.assert_array_equal(parts.codes(), found.codes)
    assert parts.candidates() == found.candidates
    share = parts.areas / parts.areas.sum()
    assert all(share[i] >= MIN_CHOICE_AREA for i in parts.candidates())


def test_parts_are_tried_handle_first_then_by_score() -> None:
    # five parts: 4 has no superquadric (no score), 3 was too small to compete, the
    # tournament chose 2 although 0 scored higher (a geometric rule overrode the network)
    scores = np.array([0.9, 0.2, 0.7, np.nan, np.nan])
    analysis = Analysis(mesh=None, frame=None, size=1.0, unit=None, part_faces=[],
                        areas=np.ones(5), fitted=[], codes=np.zeros((5, 8)), scores=scores,
                        candidates=[0, 1, 2], handle=2)
    assert analysis.part_order() == [2, 0, 1]


def test_the_mug_is_tried_on_its_handle_first() -> None:
    mug = make_object("mug", 40)
    found = find_handle(mug.mesh, seed=0)
    faces = found.part_faces[found.handle]
    area = mug.mesh.area_faces[faces]
    assert area[mug.face_labels[faces] == mug.handle].sum() > MAJORITY * area.sum()
    assert found.part_order() == [found.handle, 1 - found.handle]  # two parts, both compete
