"""On a whole mesh, a bar whose two ends are seams with other parts is an open tube: no point
constrains its length, and its fit may run on past the bar. ``take_apart`` cuts such a model
back to the bar's points (:func:`handlegrasp.superquadric.parts.trim_to_seen`) instead of
dropping it; without the trim, a low-poly dumbbell's bar lost its model on 7 of these 12 cases
(its fit spanned 2.1-8.8 times its points) and could not be chosen."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp import plan_grasp
from handlegrasp.parts import take_apart
from handlegrasp.synth.weld import weld

PLATE_RADIUS, PLATE_THICKNESS, PLATE_AT = 0.05, 0.03, 0.1
BAR_RADIUS = 0.015
EXPOSED = PLATE_AT - PLATE_THICKNESS / 2  # the bar's half-length between the plates
# A trimmed model reaches SEEN_MARGIN (5%) past the farthest point from its own centre, which
# lies off the bar's middle along it by up to a tenth of the bar on these coarse sections.
TRIMMED_LENGTH_RTOL = 0.25


def _dumbbell(sections: int) -> trimesh.Trimesh:
    """Two plates on x = +-PLATE_AT and a bar of ``sections`` sides through them, welded."""
    turn = trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0])
    plates = []
    for x in (-PLATE_AT, PLATE_AT):
        plate = trimesh.creation.cylinder(PLATE_RADIUS, PLATE_THICKNESS, sections=sections)
        plate.apply_transform(turn)
        plate.apply_translation([x, 0.0, 0.0])
        plates.append(plate)
    bar = trimesh.creation.cylinder(BAR_RADIUS, segment=[[-PLATE_AT - 0.01, 0, 0],
                                                         [PLATE_AT + 0.01, 0, 0]],
                                    sections=sections)
    return weld([*plates, bar])[0]


@pytest.mark.parametrize("sections", [6, 8, 12])
def test_a_low_poly_bar_between_plates_keeps_a_model_as_long_as_it(sections: int) -> None:
    mesh = _dumbbell(sections)
    for seed in range(4):
        parts = take_apart(mesh, seed)
        assert len(parts.part_faces) == 3 and all(parts.fit_errors[i] is None for i in range(3))
        bar = int(np.argmin(parts.areas))
        half_length = float(np.max(parts.fitted[bar].size) * parts.size)
        assert half_length <= (1 + TRIMMED_LENGTH_RTOL) * EXPOSED, (seed, half_length)
        assert half_length >= (1 - TRIMMED_LENGTH_RTOL) * EXPOSED, (seed, half_length)


def test_the_dumbbell_is_grasped_by_its_bar() -> None:
    mesh = _dumbbell(8)
    plan = plan_grasp(mesh, seed=0)
    assert plan.handle_found and plan.grasp_part == int(np.argmin([p.area for p in plan.parts]))
    assert np.all(np.abs(np.asarray(plan.contacts)[:, 0]) <= EXPOSED + 1e-9)
