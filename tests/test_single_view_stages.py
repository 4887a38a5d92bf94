"""Where a half-visible view lost the handle (benchmarks.single_view): known answers."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import trimesh

from benchmarks.single_view import PART_ON_HANDLE, STAGES, loss_stage, part_handle_shares

# the box's 12 faces split exactly in two; shares are exact ratios of equal triangle areas
SHARE_ATOL = 1e-12


@pytest.mark.parametrize(("rate", "shares", "candidates", "chosen", "found", "stage"), [
    (1.0, [0.0, 0.0], [0, 1], 0, False, "on the handle"),  # all contacts on it: nothing lost
    (0.5, [0.4, 0.3], [0, 1], 0, True, "segmentation"),  # no part is mostly handle
    (0.5, [0.1, 0.9], [0], 0, True, "segmentation"),  # the handle part was no candidate
    (0.0, [0.1, 0.9], [0, 1], 0, True, "choice"),
    (0.0, [0.1, 0.9], [0, 1], 1, False, "no-handle rule"),
    (0.75, [0.1, 0.9], [0, 1], 1, True, "contacts"),
])
def test_loss_stage_names_the_first_stage_that_lost_the_handle(
        rate, shares, candidates, chosen, found, stage) -> None:
    assert stage in STAGES
    assert loss_stage(rate, np.array(shares), candidates, chosen, found) == stage


def test_a_part_on_the_handle_by_exactly_the_threshold_counts_as_the_handle() -> None:
    assert loss_stage(0.0, np.array([0.0, PART_ON_HANDLE]), [0, 1], 1, True) == "contacts"


def test_part_handle_shares_label_a_view_by_its_nearest_true_faces() -> None:
    mesh = trimesh.creation.box((1.0, 1.0, 1.0))
    labels = (mesh.triangles_center[:, 0] > 0.49).astype(int)  # the +x side is the handle
    obj = SimpleNamespace(face_labels=labels, handle_label=1)
    plus_x = np.flatnonzero(labels == 1)
    rest = np.flatnonzero(labels == 0)
    half = np.concatenate([plus_x, rest[:2]])  # 2 handle faces and 2 others, equal areas
    plan = SimpleNamespace(parts=[SimpleNamespace(faces=plus_x), SimpleNamespace(faces=rest),
                                  SimpleNamespace(faces=half)])
    surface = mesh.copy()  # the view's surface: here the whole box, a little moved
    surface.apply_translation([0.01, 0.0, 0.0])
    np.testing.assert_allclose(part_handle_shares(obj, mesh, plan, surface), [1.0, 0.0, 0.5],
                               atol=SHARE_ATOL)
