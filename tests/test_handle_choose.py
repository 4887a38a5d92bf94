"""Choosing the handle: order symmetry, the tournament, the thin-part rule, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from handlegrasp.errors import InputError
from handlegrasp.handle import HandleNet, choose_handle, pair_scores
from handlegrasp.handle.choose import pair_wins
from handlegrasp.handle.geometry import thin_part_veto

# Pair scores are averages of two float64 sigmoids: symmetry holds to rounding.
SYMMETRY_ATOL = 1e-12


def random_net(seed: int) -> HandleNet:
    rng = np.random.default_rng(seed)
    return HandleNet(
        w1=rng.normal(size=(5, 16)), b1=rng.normal(size=5), w2=rng.normal(size=(1, 5)),
        b2=rng.normal(size=1), mean=rng.normal(size=16), scale=rng.uniform(0.5, 2.0, 16),
    )


def random_codes(rng: np.random.Generator, parts: int) -> np.ndarray:
    codes = np.column_stack([
        rng.uniform(0.1, 1.0, (parts, 2)), rng.uniform(0.01, 1.0, (parts, 3)),
        rng.uniform(-0.5, 0.5, (parts, 2)), rng.uniform(-2.0, 2.0, parts),
    ])
    return codes


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**16), parts=st.integers(2, 6), geometry=st.booleans())
def test_pair_scores_are_order_symmetric(seed: int, parts: int, geometry: bool) -> None:
    rng = np.random.default_rng(seed)
    p = pair_scores(random_codes(rng, parts), random_net(seed), geometry=geometry)
    np.testing.assert_allclose(p + p.T, np.ones((parts, parts)), atol=SYMMETRY_ATOL)
    np.testing.assert_allclose(np.diag(p), 0.5)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**16), parts=st.integers(2, 6))
def test_tournament_does_not_depend_on_part_order(seed: int, parts: int) -> None:
    rng = np.random.default_rng(seed)
    codes, net = random_codes(rng, parts), random_net(seed)
    index, scores = choose_handle(codes, net)
    order = rng.permutation(parts)
    index2, scores2 = choose_handle(codes[order], net)
    assert order[index2] == index
    np.testing.assert_allclose(scores2, scores[order], atol=SYMMETRY_ATOL)
    wins = pair_wins(pair_scores(codes, net))
    best = np.flatnonzero(wins == wins.max())
    assert index in best and scores[index] == scores[best].max()


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**16), parts=st.integers(3, 6))
def test_a_part_that_beats_every_other_is_chosen(seed: int, parts: int) -> None:
    rng = np.random.default_rng(seed)
    codes, net = random_codes(rng, parts), random_net(seed)
    p = pair_scores(codes, net)
    off = ~np.eye(parts, dtype=bool)
    winners = [i for i in range(parts) if (p[i][off[i]] > 0.5).all()]
    index, _ = choose_handle(codes, net)
    if winners:
        assert index == winners[0]


def test_wins_count_ties_as_half_and_outrank_the_mean() -> None:
    # part 0 beats part 1 narrowly; part 1 crushes the small fragments 2 and 3; part 0 ties them
    p = np.array([
        [0.5, 0.6, 0.5, 0.5],
        [0.4, 0.5, 1.0, 1.0],
        [0.5, 0.0, 0.5, 0.5],
        [0.5, 0.0, 0.5, 0.5],
    ])
    np.testing.assert_allclose(pair_wins(p), [2.0, 2.0, 1.0, 1.0])
    p[0, 2], p[2, 0] = 0.55, 0.45  # now part 0 beats everyone, though part 1's mean is higher
    assert pair_wins(p).argmax() == 0 and p[1].sum() > p[0].sum()


def test_two_parts_follow_the_symmetric_pair_score() -> None:
    codes, net = random_codes(np.random.default_rng(1), 2), random_net(1)
    p = pair_scores(codes, net, geometry=False)
    index, scores = choose_handle(codes, net, geometry=False)
    assert index == int(p[1, 0] > p[0, 1])
    np.testing.assert_allclose(scores, [p[0, 1], p[1, 0]])


def test_one_part_is_its_own_handle() -> None:
    index, scores = choose_handle(np.array([[1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]]))
    assert index == 0 and scores.tolist() == [1.0]


@pytest.mark.parametrize(
    "codes", [np.zeros((2, 7)), np.zeros((0, 8)), np.full((2, 8), np.nan), np.zeros(8)]
)
def test_bad_codes_raise_input_error(codes: np.ndarray) -> None:
    with pytest.raises(InputError, match="codes must be"):
        choose_handle(codes, random_net(0))


def code(sizes, shape=(0.1, 1.0), bend=0.0) -> np.ndarray:
    return np.array([*shape, *sizes, 0.0, 0.0, bend])


def test_thin_blade_beside_a_grip_loses() -> None:
    grip = code((0.3, 0.3, 0.9))  # screwdriver handle
    shaft = code((0.05, 0.05, 1.0))
    veto = thin_part_veto(np.stack([grip, shaft]))
    assert veto.tolist() == [[False, False], [True, False]]
    index, scores = choose_handle(np.stack([shaft, grip]), random_net(3))
    assert index == 1 and scores.tolist() == [0.0, 1.0]


def test_curved_handles_and_non_grips_are_never_vetoed() -> None:
    body = code((0.8, 0.8, 1.0))  # a mug: its thin curved handle must not lose by the rule
    loop = code((0.15, 0.15, 0.9), bend=1.8)
    bowl = code((0.12, 0.22, 0.45), shape=(1.0, 1.0))  # a spoon: the bowl is flat, no grip
    stem = code((0.03, 0.09, 1.0), shape=(0.3, 0.3))
    assert not thin_part_veto(np.stack([body, loop])).any()
    assert not thin_part_veto(np.stack([bowl, stem])).any()


def test_a_plate_beside_a_straight_bar_loses_but_not_beside_a_ring() -> None:
    pan = code((1.0, 1.0, 0.18), shape=(0.3, 1.0))  # a flat disk
    bar = code((0.09, 0.14, 0.86), shape=(0.4, 0.4))  # an oval straight handle (roundness 0.64)
    ring = code((0.05, 0.05, 0.55), bend=2.2)  # a pocket watch's bow: curved
    assert thin_part_veto(np.stack([pan, bar])).tolist() == [[False, True], [False, False]]
    assert not thin_part_veto(np.stack([pan, ring])).any()


def test_a_thin_sheet_loses_to_a_shorter_thick_block_but_a_tab_on_a_body_does_not() -> None:
    # the saw's codes as the pipeline fits them (benchmarks: novel saw): a 1.0-long blade
    # 0.005 thick beside a block grip 0.07 thick and 0.23 long, too flat for the bar clause
    blade = code((0.005, 0.19, 1.0))
    block = code((0.066, 0.175, 0.23))
    veto = thin_part_veto(np.stack([block, blade]))
    assert veto.tolist() == [[False, False], [True, False]]
    index, _ = choose_handle(np.stack([blade, block]), random_net(5))
    assert index == 1
    # a pot's flat lug: as thin beside its body, but the body is the longer part
    body = code((0.6, 0.9, 1.0), shape=(1.0, 1.0))
    lug = code((0.012, 0.15, 0.2))
    assert not thin_part_veto(np.stack([body, lug])).any()
