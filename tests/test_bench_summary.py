"""benchmarks.summary.wilson: scipy's Wilson interval, checked against the textbook formula."""

from __future__ import annotations

import math

import pytest

from benchmarks.summary import Z95, wilson

#: scipy and the closed form below agree to rounding (measured: 3.3e-16 at most for n <= 500)
AGREE = 1e-12
Z90 = 1.6448536269514722  # two-sided 90% normal quantile


def _textbook(k: int, n: int, z: float) -> tuple[float, float]:
    """Wilson (1927): the score interval, clipped to [0, 1]."""
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 12, 72, 144, 500])
@pytest.mark.parametrize("z", [Z95, Z90])
def test_wilson_matches_the_textbook_formula(n: int, z: float) -> None:
    for k in range(n + 1):
        low, high = wilson(k, n, z)
        ref_low, ref_high = _textbook(k, n, z)
        assert abs(low - ref_low) <= AGREE and abs(high - ref_high) <= AGREE, (k, n)
        assert 0.0 <= low <= k / n <= high <= 1.0


@pytest.mark.parametrize("n", [1, 5, 72])
def test_wilson_ends_are_exact(n: int) -> None:
    assert wilson(0, n)[0] == 0.0
    assert wilson(n, n)[1] == 1.0


def test_wilson_of_no_trials_is_everything() -> None:
    assert wilson(0, 0) == (0.0, 1.0)


def test_wilson_known_answer() -> None:
    # the README's `handle` row: 57/72 = 79.2% [68-87]
    low, high = wilson(57, 72)
    assert round(100 * low) == 68 and round(100 * high) == 87
