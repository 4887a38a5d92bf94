"""Princeton benchmark metrics: Rand Index error, Cut Discrepancy, handle IoU, on known answers."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from handlegrasp.errors import InputError
from handlegrasp.segmentation import cut_discrepancy, handle_iou, rand_index_error, relabel

# Float sums over a few thousand faces agree with the closed forms to this.
EXACT = 1e-12


def test_identical_partitions_have_zero_error_whatever_the_label_values() -> None:
    a = np.array([0, 0, 1, 1, 2, 2])
    assert rand_index_error(a, a) == pytest.approx(0.0, abs=EXACT)
    assert rand_index_error(a, np.array([7, 7, 3, 3, 5, 5])) == pytest.approx(0.0, abs=EXACT)


def test_one_segment_against_two_halves_is_one_half() -> None:
    # Pairs of points (with replacement, the benchmark's area-weighted form): half of the
    # pairs straddle the two halves; one segment puts them together, the halves apart.
    halves = np.r_[np.zeros(50), np.ones(50)].astype(int)
    assert rand_index_error(np.zeros(100, int), halves) == pytest.approx(0.5, abs=EXACT)


def test_rand_index_error_is_symmetric_and_area_weighted() -> None:
    rng = np.random.default_rng(3)
    a, b = rng.integers(0, 4, 200), rng.integers(0, 3, 200)
    w = rng.uniform(0.1, 2.0, 200)
    assert rand_index_error(a, b, w) == pytest.approx(rand_index_error(b, a, w), abs=EXACT)
    # A face of zero area does not count: dropping it changes nothing.
    w[0] = 0.0
    assert rand_index_error(a, b, w) == pytest.approx(
        rand_index_error(a[1:], b[1:], w[1:]), abs=EXACT
    )


def test_rand_index_error_matches_the_pair_count_by_brute_force() -> None:
    rng = np.random.default_rng(4)
    a, b = rng.integers(0, 3, 40), rng.integers(0, 4, 40)
    w = rng.uniform(0.5, 1.5, 40)
    same_a = a[:, None] == a[None, :]
    same_b = b[:, None] == b[None, :]
    brute = (np.outer(w, w) * (same_a != same_b)).sum() / w.sum() ** 2
    assert rand_index_error(a, b, w) == pytest.approx(brute, abs=EXACT)


def test_relabel_orders_labels_by_first_appearance() -> None:
    assert relabel([5, 5, 2, 9, 2]).tolist() == [0, 0, 1, 2, 1]


def test_cut_discrepancy_known_answers() -> None:
    box = trimesh.creation.box((2.0, 1.0, 1.0))
    box = box.subdivide().subdivide()
    centres = box.triangles_center
    cut_mid = (centres[:, 0] > 0).astype(int)
    assert cut_discrepancy(box.vertices, box.faces, cut_mid, cut_mid) == 0.0
    none = np.zeros(len(box.faces), int)
    assert cut_discrepancy(box.vertices, box.faces, none, none) == 0.0
    assert np.isnan(cut_discrepancy(box.vertices, box.faces, none, cut_mid))
    # A cut at x = 0.5 against one at x = 0: every boundary point is 0.5 from the other cut.
    cut_side = (centres[:, 0] > 0.5).astype(int)
    radius = np.linalg.norm(box.vertices - box.vertices.mean(axis=0), axis=1).mean()
    got = cut_discrepancy(box.vertices, box.faces, cut_mid, cut_side)
    assert got == pytest.approx(2 * 0.5 / radius, rel=1e-9)


def test_handle_iou_known_answers() -> None:
    part = np.array([1, 1, 0, 0, 0, 0], dtype=bool)
    assert handle_iou(np.array([0, 0, 1, 1, 1, 1]), part) == pytest.approx(1.0)
    assert handle_iou(np.zeros(6, int), part) == pytest.approx(2 / 6)
    assert handle_iou(np.array([0, 1, 2, 2, 2, 2]), part) == pytest.approx(0.5)
    # Area weights: the segment {0} covers 3 of the part's 4 area units.
    w = np.array([3.0, 1.0, 1, 1, 1, 1])
    assert handle_iou(np.array([0, 1, 2, 2, 2, 2]), part, w) == pytest.approx(0.75)


def test_metrics_refuse_mismatched_input() -> None:
    with pytest.raises(InputError, match="same non-empty set"):
        rand_index_error([0, 1], [0, 1, 1])
    with pytest.raises(InputError, match="weights"):
        rand_index_error([0, 1], [0, 1], [1.0, -1.0])
    with pytest.raises(InputError, match="at least one face"):
        handle_iou([0, 1], [False, False])
