"""The linearized recommendation rule of `exo-drake linearize`."""

from types import SimpleNamespace

import numpy as np
import pytest

from exo_drake.analysis.linearize import recommend


def test_recommendation_is_the_last_bandwidth_before_the_first_failure():
    grid = np.array([0.5, 1.0, 2.0, 4.0])
    assert recommend(grid, [40.0, 35.0, 28.0, 31.0], 30.0) == 1.0  # no holes
    # A NaN margin never keeps the target (it counts as a failure).
    assert recommend(grid, [40.0, np.nan, 31.0, -np.inf], 30.0) == 0.5
    assert recommend(grid, [40.0, 39.0, 38.0, 37.0], 30.0) == 4.0
    assert recommend(grid, [-np.inf] * 4, 30.0) == 0.0


class _Loop:
    """The parts of an ExoLoopLinearization require_margin_agrees reads: a
    margin of `margin_deg` against any spring and closed-loop poles `poles`
    (1/s), stable exactly when none has a positive real part."""

    def __init__(self, margin_deg, poles):
        self._margin, self._poles = margin_deg, np.asarray(poles, complex)
        self.springs, self.bandwidth = [None] * 6, 4.0

    def margin(self, axis, human):
        return SimpleNamespace(margin_deg=self._margin)

    def poles_s(self):
        return self._poles

    def unstable_poles(self):
        s = self._poles
        return s[(s.real > 0.0) & (np.abs(s) >= 0.1)]

    @property
    def stable(self):
        return self.unstable_poles().size == 0


def test_a_margin_against_the_poles_is_refused_unless_they_are_marginal():
    """The margin's sign must be the closed loop's verdict (exo-drake
    linearize stops naming the point, axis and bandwidth), except where that
    verdict rests on poles within MARGINAL_GROWTH of the imaginary axis."""
    from exo_drake.analysis import linearize

    linearizer = SimpleNamespace(
        scenario=SimpleNamespace(plant=SimpleNamespace(payload_attached=True)),
        operating_point=SimpleNamespace(name="squat"),
    )
    decaying = [-2.0 + 11.0j, -2.0 - 11.0j, -0.01]  # the last inside the slow disk
    assert linearize.require_margin_agrees(_Loop(12.0, decaying), "fx", linearizer)
    growing = [*decaying, 0.05 + 14.3j, 0.05 - 14.3j]
    with pytest.raises(
        linearize.MarginDisagreesError,
        match=r"fx margin at squat \(payload\), 4 rad/s is 7.93 deg .* unstable",
    ):
        linearize.require_margin_agrees(_Loop(7.93, growing), "fx", linearizer)
    # exo_s8, SAP contact, squat with the payload at 4 rad/s: a pole at
    # 0.00218 + 14.3j /s, below MARGINAL_GROWTH: either sign agrees.
    marginal = [*decaying, 0.00218 + 14.3j, 0.00218 - 14.3j]
    assert 0.00218 < linearize.MARGINAL_GROWTH
    assert linearize.require_margin_agrees(_Loop(7.93, marginal), "fx", linearizer)
    assert linearize.require_margin_agrees(_Loop(-3.0, marginal), "fx", linearizer)
    # And a stable loop whose slowest mode decays within it.
    barely = [*decaying, -0.005 + 9.0j, -0.005 - 9.0j]
    assert linearize.require_margin_agrees(_Loop(-1.0, barely), "fx", linearizer)
    with pytest.raises(linearize.MarginDisagreesError, match="is stable"):
        linearize.require_margin_agrees(_Loop(-1.0, decaying), "fx", linearizer)
