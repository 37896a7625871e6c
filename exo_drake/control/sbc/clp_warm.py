"""Clp kept warm between the LPs of one tick, for the lexicographic sequence.

Each priority level's LP is the level above's with one more hold row bound
and another cost. The level above's optimal basis stays primal feasible
(its vertex meets the new hold), so Clp's primal simplex goes on from it in
a few pivots. Drake's ClpSolver builds a Clp model and starts from the
slack basis on every Solve; cylp (COIN-OR's own Cython interface to the
same Clp) keeps one model, its basis and work areas between solves. On
bench_sbc's states a level costs 35-40 us warm.
"""

import numpy as np
from cylp.cy.CyClpSimplex import CyClpSimplex
from cylp.cy.CyCoinPackedMatrix import CyCoinPackedMatrix

__all__ = ["WarmClp"]

# Clp's problem status 0: optimal (1 infeasible, 2 unbounded, 3 stopped).
_OPTIMAL = 0


class WarmClp:
    """min cost x s.t. lower <= A x <= upper, 0 <= x <= col_upper, with the
    costs and the rows' upper bounds changed between solves. load() takes a
    tick's rows; its first solve() is Clp's dual simplex from the slack
    basis (as Drake's ClpSolver), each later one the primal simplex from
    the last optimal basis."""

    def __init__(self):
        self._simplex = CyClpSimplex()
        self._simplex.logLevel = 0
        self._infinity = self._simplex.getCoinInfinity()
        self._columns = 0
        self._warm = False

    def _finite(self, bounds):
        return np.clip(np.asarray(bounds, float), -self._infinity, self._infinity)

    def load(self, A, lower, upper, col_upper):
        """The rows and column bounds of this tick's LP (its cost comes with
        solve()). The rows come scaled (sbc.scale_rows): Clp's own scaling
        is off, as the Drake program's."""
        rows, cols = np.nonzero(A)
        matrix = CyCoinPackedMatrix(
            True, rows.astype(np.int32), cols.astype(np.int32), A[rows, cols]
        )
        n = self._columns = A.shape[1]
        self._simplex.loadProblem(
            matrix,
            np.zeros(n),
            self._finite(col_upper),
            np.zeros(n),
            self._finite(lower),
            self._finite(upper),
        )
        self._simplex.scaling = 0
        self._warm = False

    def set_row_upper(self, row, value):
        self._simplex.setRowUpper(int(row), float(min(value, self._infinity)))

    def solve(self, cost):
        """(x, row duals, Drake's sign convention: > 0 where a lower bound
        binds) of the optimum for `cost`, or None when Clp finds none."""
        simplex = self._simplex
        simplex.setObjectiveArray(np.asarray(cost, float))
        if self._warm:
            # 'x': keep the work areas; 'f': reuse the basis's factorization.
            simplex.primal(startFinishOptions="xf")
        else:
            simplex.dual(startFinishOptions="x")
        self._warm = simplex.getStatusCode() == _OPTIMAL
        if not self._warm:
            return None
        x = np.array(simplex.primalVariableSolutionAll[: self._columns])
        return x, np.array(simplex.dualConstraintSolution)
