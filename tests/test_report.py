"""Report helpers: the Wilson interval every success rate in reports/ carries."""

import pytest

from spirob_olr.pipeline.report import _rate, wilson_interval


@pytest.mark.parametrize("k, n, lo, hi", [(8, 10, 0.490, 0.943), (0, 5, 0.0, 0.434), (30, 30, 0.886, 1.0),
                                           (50, 100, 0.404, 0.596)])
def test_wilson_interval_matches_the_textbook_values(k, n, lo, hi):
    a, b = wilson_interval(k, n)
    assert a == pytest.approx(lo, abs=1e-3) and b == pytest.approx(hi, abs=1e-3)
    assert a <= k / n <= b


def test_a_rate_cell_states_count_percentage_and_interval():
    assert _rate(8, 10) == "8/10 (80.0 %; 95 % CI 49-94 %)"
    assert wilson_interval(0, 0) == (0.0, 1.0)
