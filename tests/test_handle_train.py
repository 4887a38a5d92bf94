"""Training HandleNet: deterministic from a seed; the shipped weights; pose invariance."""

from __future__ import annotations

import numpy as np
import pytest

from handlegrasp.errors import InputError
from handlegrasp.handle import choose_handle, load_weights, train
from handlegrasp.handle.data import ideal_codes, pairs, recovered_codes, segmented_codes
from handlegrasp.handle.train import accuracy, fit_network
from handlegrasp.synth import make_object, random_pose, specs, template_spec, transformed
from handlegrasp.synth.novel import novel_spec

TINY_EPOCHS = 15  # enough to move every weight; the test checks determinism, not accuracy


def test_training_is_deterministic_from_a_seed(tmp_path) -> None:
    a = train(tmp_path / "a.npz", seed=7, epochs=TINY_EPOCHS, sources=("ideal",))
    b = train(tmp_path / "b.npz", seed=7, epochs=TINY_EPOCHS, sources=("ideal",))
    c = train(tmp_path / "c.npz", seed=8, epochs=TINY_EPOCHS, sources=("ideal",))
    net_a, net_b, net_c = (load_weights(r["path"]) for r in (a, b, c))
    for name, arr in net_a.arrays().items():
        np.testing.assert_array_equal(getattr(net_b, name), arr)
    assert not np.array_equal(net_a.w1, net_c.w1)
    assert a["metrics"] == b["metrics"] and a["seed"] == 7
    assert set(a["metrics"]) == {"train_ideal", "test_ideal"}


def test_fit_network_learns_a_separable_rule() -> None:
    rng = np.random.default_rng(0)
    codes = [rng.uniform(0.1, 1.0, (2, 8)) for _ in range(60)]
    handles = [int(c[1, 4] > c[0, 4]) for c in codes]  # the longer part is the handle
    x, y = pairs(codes, handles)
    assert x.shape == (120, 16) and y.tolist() == [1.0, 0.0] * 60
    net = fit_network(x, y, seed=0, epochs=300)
    assert accuracy(net, codes, handles) >= 0.95


def test_bad_training_options_raise() -> None:
    with pytest.raises(InputError, match="sources"):
        train(sources=("imagined",))
    with pytest.raises(InputError, match="epochs"):
        fit_network(np.zeros((2, 16)), np.array([0.0, 1.0]), epochs=0)


def test_shipped_weights_choose_every_synthetic_test_handle() -> None:
    test = specs("test")
    assert accuracy(load_weights(), [ideal_codes(s) for s in test], [s.handle for s in test]) == 1.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_handle_choice_is_invariant_to_pose_and_scale(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for spec in (template_spec("mug", 40), template_spec("hammer", 41), novel_spec("pan", 3)):
        moved = transformed(spec, *random_pose(rng, scale_range=(0.01, 100.0)))
        before, scores_before = choose_handle(ideal_codes(spec))
        after, scores_after = choose_handle(ideal_codes(moved))
        assert before == after
        np.testing.assert_allclose(scores_after, scores_before, atol=1e-9)


def test_handle_choice_on_fitted_parts_is_invariant_to_pose() -> None:
    spec = template_spec("knife", 50)
    moved = transformed(spec, *random_pose(np.random.default_rng(5), scale_range=(3.0, 3.0)))
    choices = [choose_handle(recovered_codes(s.build()))[0] for s in (spec, moved)]
    assert choices == [spec.handle, spec.handle]


def test_recovered_codes_are_close_to_ideal_codes_for_a_simple_object() -> None:
    obj = make_object("hammer", 37)
    np.testing.assert_allclose(
        np.abs(recovered_codes(obj))[:, 2:5].max(axis=1),
        np.abs(ideal_codes(obj))[:, 2:5].max(axis=1),
        atol=0.1,
    )


def test_segmented_codes_label_the_pipeline_segments() -> None:
    obj = make_object("mug", 44)
    codes, mask = segmented_codes(obj)
    assert codes.shape == (len(mask), 8) and mask.any() and not mask.all()
    x, y = pairs([(codes, mask)])
    assert len(x) == 2 * mask.sum() * (~mask).sum() and y.tolist()[:2] == [1.0, 0.0]
    assert accuracy(load_weights(), [(codes, mask)], [obj.handle]) == 1.0
