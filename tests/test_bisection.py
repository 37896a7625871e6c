"""Geometric bisection (exo_drake.math.bisection) against closed forms."""

import math

import numpy as np
import pytest

from exo_drake.math.bisection import LogBracket, bisect_log, log_midpoint


@pytest.mark.parametrize("threshold", [0.011, 0.5, 1.0, 3.3, 7.999, 950.0])
@pytest.mark.parametrize("rel_tol", [0.5, 1e-2, 1e-6, 1e-12])
def test_finds_a_threshold_within_rel_tol(threshold, rel_tol):
    calls = []

    def below(x):
        calls.append(x)
        return x < threshold

    low, high = bisect_log(below, 0.01, 1000.0, rel_tol=rel_tol)
    assert low < threshold <= high
    assert high / low - 1.0 <= rel_tol
    # Each step halves log(high / low): the number of evaluations is the
    # least k with (1e5)^(1/2^k) - 1 <= rel_tol.
    expected = math.ceil(math.log2(math.log(1e5) / math.log1p(rel_tol)))
    assert len(calls) in (expected, expected + 1)  # rounding at the boundary


def test_rounds_halve_the_log_width_each_time():
    low, high = bisect_log(lambda x: x < 3.3, 1.0, 8.0, rounds=6)
    assert low < 3.3 <= high
    np.testing.assert_allclose(high / low, 8.0 ** (1 / 2**6), rtol=1e-12)
    assert bisect_log(lambda x: True, 1.0, 8.0, rounds=0) == (1.0, 8.0)


def test_midpoints_are_sqrt_of_the_product():
    seen = []
    bisect_log(lambda x: seen.append(x) or x < 5.0, 2.0, 32.0, rounds=3)
    assert seen[0] == math.sqrt(2.0 * 32.0) == 8.0
    assert seen[1] == math.sqrt(2.0 * 8.0) == 4.0
    assert seen[2] == math.sqrt(4.0 * 8.0)
    assert log_midpoint(0.5, 10.0) == math.sqrt(0.5 * 10.0)


def test_a_bracket_is_advanced_step_by_step():
    bracket = LogBracket(1.0, 16.0)
    assert bracket.midpoint() == 4.0 and bracket.relative_width() == 15.0
    bracket.update(4.0, below=True)
    assert (bracket.low, bracket.high) == (4.0, 16.0)
    bracket.update(8.0, below=False)
    assert (bracket.low, bracket.high) == (4.0, 8.0)


def test_stops_when_the_bracket_cannot_be_split():
    low = 1.0
    high = math.nextafter(low, 2.0)
    assert bisect_log(lambda x: True, low, high, rel_tol=1e-300) == (low, high)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(low=0.0, high=1.0, rel_tol=0.1), "low must be"),
        (dict(low=-1.0, high=1.0, rel_tol=0.1), "low must be"),
        (dict(low=2.0, high=1.0, rel_tol=0.1), "high must be greater than low"),
        (dict(low=1.0, high=1.0, rel_tol=0.1), "high must be greater than low"),
        (dict(low=1.0, high=math.inf, rel_tol=0.1), "high must be finite"),
        (dict(low=1.0, high=2.0, rel_tol=0.0), r"rel_tol must be in \(0.0, inf\)"),
        (dict(low=1.0, high=2.0, rel_tol=-1e-3), "rel_tol must be in"),
        (dict(low=1.0, high=2.0, rel_tol=math.nan), "rel_tol must be finite"),
        (dict(low=1.0, high=2.0, rel_tol=math.inf), "rel_tol must be finite"),
        (dict(low=1.0, high=2.0, rounds=-1), "rounds must be an integer"),
        (dict(low=1.0, high=2.0, rounds=1.5), "rounds must be an integer"),
        (dict(low=1.0, high=2.0), "exactly one of rel_tol and rounds"),
        (dict(low=1.0, high=2.0, rel_tol=0.1, rounds=3), "exactly one"),
    ],
)
def test_invalid_arguments_name_the_parameter(kwargs, message):
    with pytest.raises(ValueError, match=message):
        bisect_log(lambda x: True, **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(rtol=0.0), "rtol must be"),
        (dict(rtol=-0.1), "rtol must be"),
        (dict(rtol=math.nan), "rtol must be"),
        (dict(bandwidth_range=(0.0, 10.0)), "bandwidth_range must satisfy"),
        (dict(bandwidth_range=(10.0, 1.0)), "bandwidth_range must satisfy"),
        (dict(bandwidth_range=(1.0, math.inf)), "bandwidth_range must satisfy"),
        (dict(bandwidth_range=(math.nan, 1.0)), "bandwidth_range must satisfy"),
    ],
)
def test_max_stable_bandwidth_checks_its_tolerance_and_range(kwargs, message):
    """Refused before any margin is computed (the compliance is never
    called), never a search that does not end or a wrong end point."""
    from exo_drake.frequency.margins import max_stable_bandwidth

    def never(lam):
        raise AssertionError("called")

    with pytest.raises(ValueError, match=message):
        max_stable_bandwidth(never, None, **kwargs)
