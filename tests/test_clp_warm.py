"""WarmClp: Clp kept warm between solves, against LPs solved by hand."""

import numpy as np

from exo_drake.control.sbc.clp_warm import WarmClp

# x0 + x1 + x2 >= 1 and x0 - x1 <= 0.5, 0 <= x <= 2 (no bound binds: one
# set of duals).
A = np.array([[1.0, 1.0, 1.0], [1.0, -1.0, 0.0]])
LOWER = np.array([1.0, -np.inf])
UPPER = np.array([np.inf, 0.5])
COL_UPPER = np.full(3, 2.0)


def test_cold_then_warm_solves_reach_the_optima_and_duals_by_hand():
    clp = WarmClp()
    clp.load(A, LOWER, UPPER, COL_UPPER)
    # min x0 + 2 x1 + 3 x2: both rows bind, x = (0.75, 0.25, 0); the duals
    # from 1 = y0 + y1, 2 = y0 - y1 (> 0: a lower bound binds, < 0 an upper).
    x, duals = clp.solve([1.0, 2.0, 3.0])
    np.testing.assert_allclose(x, [0.75, 0.25, 0.0], atol=1e-12)
    np.testing.assert_allclose(duals, [1.5, -0.5], atol=1e-12)
    # From that basis, with the second row's bound moved and another cost:
    # min 3 x0 + 2 x1 + x2 with x0 - x1 <= 0.2 is x = (0, 0, 1), y = (1, 0).
    clp.set_row_upper(1, 0.2)
    x, duals = clp.solve([3.0, 2.0, 1.0])
    np.testing.assert_allclose(x, [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(duals, [1.0, 0.0], atol=1e-12)


def test_an_infeasible_lp_gives_none_and_a_new_load_starts_cold():
    clp = WarmClp()
    clp.load(A, LOWER, UPPER, COL_UPPER)
    clp.solve([1.0, 2.0, 3.0])
    clp.set_row_upper(0, 0.5)  # 1 <= x0 + x1 + x2 <= 0.5
    assert clp.solve([1.0, 2.0, 3.0]) is None
    clp.load(A, LOWER, UPPER, COL_UPPER)
    x, _ = clp.solve([1.0, 2.0, 3.0])
    np.testing.assert_allclose(x, [0.75, 0.25, 0.0], atol=1e-12)
