"""The linearized recommendation rule of `exo-drake linearize`."""

import numpy as np

from exo_drake.analysis.linearize import recommend


def test_recommendation_is_the_last_bandwidth_before_the_first_failure():
    grid = np.array([0.5, 1.0, 2.0, 4.0])
    assert recommend(grid, [40.0, 35.0, 28.0, 31.0], 30.0) == 1.0  # no holes
    # A NaN margin never keeps the target (it counts as a failure).
    assert recommend(grid, [40.0, np.nan, 31.0, -np.inf], 30.0) == 0.5
    assert recommend(grid, [40.0, 39.0, 38.0, 37.0], 30.0) == 4.0
    assert recommend(grid, [-np.inf] * 4, 30.0) == 0.0
