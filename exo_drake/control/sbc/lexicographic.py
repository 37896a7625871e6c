"""The reference lexicographic solver and the weighted-LP comparison (Sec. V-B/C).

Strict prioritization: components of equal weight share a priority level
(Table V gives six); level 1 is minimized first within the constraints,
then each next level with every level above held at its optimum (plus a
small tolerance). The weighted 1-norm LP approximates this; where it is
worse than the lexicographic optimum at some level while no higher level
is better, the weights have let a lower priority win: a priority-inversion
event.
"""

from dataclasses import dataclass, replace

import numpy as np
from pydrake.solvers import ClpSolver

from exo_drake.control.sbc.clp_warm import WarmClp
from exo_drake.control.sbc.kernel import certified_vertex, optimal_basis

__all__ = [
    "PRIORITIES",
    "priority_levels",
    "LexicographicLP",
    "LexicographicResult",
    "compare_levels",
    "inversion_impossible",
    "LexicographicSolution",
    "SolveLexicographic",
    "PriorityComparison",
    "CompareWithLexicographic",
]


#: controller.priorities: Table V's weights in one LP (the paper's eq. 40),
#: or its levels solved strictly in order (LexicographicLP).
PRIORITIES = ("weighted", "lexicographic")


def priority_levels(weights):
    """Index sets of equal weight, highest weight first."""
    weights = np.asarray(weights, float)
    return [np.flatnonzero(weights == w) for w in sorted(set(weights), reverse=True)]


@dataclass(frozen=True)
class LexicographicResult:
    success: bool
    x: np.ndarray  # (36,) the LP's columns at the last level (None on failure)
    level_costs: np.ndarray  # each level's optimum, those solved so far
    solves: int  # LPs solved (levels already at their lower bound 0 need none)
    # Per level, its optimal basis (the warm start of the next tick's), or
    # None (not solved this tick and none given, or no vertex found).
    bases: tuple = ()


class LexicographicLP:
    """Strict priorities in real time: Table V's levels as a sequence of LPs
    on a SharedBodyLP's rows (beyond the paper, which weights them).

    Each level is the LP's rows plus one hold row per level above, c_j x <=
    optimum_j (1 + 1e-9) + hold, with the unweighted cost c_k of its
    components (U's rows summed per level: constant, so a tick changes only
    the rows and the holds' bounds). One Clp model (WarmClp) takes a
    tick's rows once; each level after the first Clp solves starts from
    the optimal basis of the one before. A level whose cost is already
    within the hold of its lower bound 0 at the previous level's optimum is
    at its optimum there, and is not solved; nor is one whose last-tick
    basis is still optimal (kernel.certified_vertex).
    """

    def __init__(self, lp, *, holds=(1e-7, 1e-6)):
        self._holds_tried = tuple(map(float, holds))
        self.levels = [
            lp.component_costs[level].sum(axis=0)
            for level in priority_levels(lp.weights)
        ]
        self._hold_rows = np.array(self.levels[:-1])
        self._lp = lp
        self._solver = WarmClp()

    def solve(self, bases=None):
        """The lexicographic optimum for the LP's current data. Clp can call
        a held level infeasible at its 1e-7 feasibility tolerance (these
        problems are degenerate); the sequence is then run again with the
        next, looser hold. `bases`: per level, the last tick's optimal basis
        (LexicographicResult.bases) or None: a level whose basis is still
        optimal (kernel.certified_vertex) is not solved by Clp."""
        bases = tuple(bases) if bases is not None else (None,) * len(self.levels)
        solves = 0
        for hold in self._holds_tried:
            result = self._solve(hold, bases)
            solves += result.solves
            if result.success:
                break
        return replace(result, solves=solves)

    def _level_rows(self):
        """(A, lower, upper) of the LP's rows and the hold rows, for this
        tick; `upper`'s last entries are the holds' bounds, which each
        solved level sets (unsolved: inf)."""
        A, lower, upper = self._lp._lp_rows
        held = len(self.levels) - 1
        return (
            np.vstack([A, self._hold_rows]),
            np.concatenate([lower, np.full(held, -np.inf)]),
            np.concatenate([upper, np.full(held, np.inf)]),
        )

    def _solve_level(self, c, rows, basis, loaded):
        """(x, optimum, basis, whether Clp solved it) of one level's LP on
        `rows` (_level_rows, holds set), or None when Clp fails: the vertex
        of `basis` when certified optimal, else Clp's (WarmClp, loaded with
        `rows` unless `loaded`)."""
        col_upper = self._lp._upper
        if basis is not None:
            try:
                certified, x = certified_vertex(*rows, col_upper, c, basis)
            except (ZeroDivisionError, np.linalg.LinAlgError):
                certified = False
            if certified:
                return x, float(c @ x), basis, False
        if not loaded:
            self._solver.load(*rows, col_upper)
        solution = self._solver.solve(c)
        if solution is None:
            return None
        x, duals = solution
        return x, float(c @ x), optimal_basis(rows, col_upper, x, duals, c), True

    def _solve(self, hold, bases):
        rows = self._level_rows()
        upper = rows[2]
        first_hold = upper.size - (len(self.levels) - 1)
        x, optima, solves, found = None, [], 0, list(bases)
        loaded = False  # the rows reach Clp with the first level it solves
        for k, c in enumerate(self.levels):
            if x is not None and c @ x <= hold:
                optimum = max(float(c @ x), 0.0)
            else:
                level = self._solve_level(c, rows, bases[k], loaded)
                solves += 1
                if level is None:
                    return LexicographicResult(
                        False, None, np.array(optima), solves, tuple(found)
                    )
                x, optimum, found[k], by_clp = level
                loaded = loaded or by_clp
            optima.append(optimum)
            if first_hold + k < upper.size:
                upper[first_hold + k] = optimum + 1e-9 * abs(optimum) + hold
                if loaded:
                    self._solver.set_row_upper(first_hold + k, upper[first_hold + k])
        return LexicographicResult(True, x, np.array(optima), solves, tuple(found))

    def level_costs(self, x):
        """Each level's unweighted cost at columns x (a weighted optimum's)."""
        return np.array([c @ x for c in self.levels])


@dataclass(frozen=True)
class LexicographicSolution:
    success: bool
    tau: np.ndarray
    level_costs: np.ndarray  # sum of |e| (dead zone applied) per level


def SolveLexicographic(lp, *, holds=(1e-7, 1e-6)):
    """Solves the lexicographic problem for the data currently in `lp`
    (a SharedBodyLP after update()); one LP per priority level, each level
    above held at its optimum + hold. Clp sometimes calls a held level
    infeasible (at its 1e-7 feasibility tolerance, on these degenerate
    problems); the solve is then retried with a looser hold, and last with
    scipy's HiGHS on the same rows."""
    for hold in holds:
        solution = _solve_lexicographic(lp, hold)
        if solution.success:
            return solution
    return _solve_lexicographic_highs(lp, holds[-1])


def program_to_dense(prog):
    """(c, A_ub, b_ub, bounds) of an LP in MathematicalProgram form, as
    scipy.optimize.linprog takes it (rows A x >= lb become -A x <= -lb; an
    equality A x = b, the compatibility rows of a machine of fewer than 12
    joints, becomes both A x <= b and -A x <= -b)."""
    n = prog.num_vars()
    rows, rhs = [], []
    # linear_constraints() leaves the equalities out: both lists.
    for binding in [*prog.linear_constraints(), *prog.linear_equality_constraints()]:
        evaluator = binding.evaluator()
        index = [prog.FindDecisionVariableIndex(v) for v in binding.variables()]
        A = np.zeros((evaluator.num_constraints(), n))
        A[:, index] = evaluator.GetDenseA()
        lower, upper = evaluator.lower_bound(), evaluator.upper_bound()
        rows += [-A[np.isfinite(lower)], A[np.isfinite(upper)]]
        rhs += [-lower[np.isfinite(lower)], upper[np.isfinite(upper)]]
    bounds = [[-np.inf, np.inf] for _ in range(n)]
    for binding in prog.bounding_box_constraints():
        evaluator = binding.evaluator()
        for v, lo, hi in zip(
            binding.variables(),
            evaluator.lower_bound(),
            evaluator.upper_bound(),
            strict=True,
        ):
            i = prog.FindDecisionVariableIndex(v)
            bounds[i] = [max(bounds[i][0], lo), min(bounds[i][1], hi)]
    c = np.zeros(n)
    for binding in prog.linear_costs():
        index = [prog.FindDecisionVariableIndex(v) for v in binding.variables()]
        c[index] += binding.evaluator().a()
    bounds = [
        (None if np.isinf(lo) else lo, None if np.isinf(hi) else hi)
        for lo, hi in bounds
    ]
    return c, np.vstack(rows), np.concatenate(rhs), bounds


def _level_costs(lp):
    """One unweighted cost vector over the LP's columns per priority level."""
    return [
        lp.component_costs[level].sum(axis=0) for level in priority_levels(lp.weights)
    ]


def _solve_lexicographic_highs(lp, hold):
    from scipy.optimize import linprog

    _, A_ub, b_ub, bounds = program_to_dense(lp.prog)
    index = [lp.prog.FindDecisionVariableIndex(v) for v in lp.x]
    level_costs, x = [], None
    for level_cost in _level_costs(lp):
        c = np.zeros(A_ub.shape[1])
        c[index] = level_cost
        result = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
        if result.status != 0:
            return LexicographicSolution(
                False, np.zeros(lp.num_joints), np.array(level_costs)
            )
        level_costs.append(result.fun)
        A_ub = np.vstack([A_ub, c])
        b_ub = np.append(b_ub, result.fun + 1e-9 * abs(result.fun) + hold)
        x = result.x
    return LexicographicSolution(True, lp.outputs(x[index])[0], np.array(level_costs))


def _solve_lexicographic(lp, hold):
    solver = ClpSolver()
    prog = lp.prog.Clone()
    for cost in list(prog.linear_costs()):
        prog.RemoveCost(cost)
    x = np.array(
        [prog.decision_variable(lp.prog.FindDecisionVariableIndex(v)) for v in lp.x]
    )
    level_costs = []
    tau = np.zeros(lp.num_joints)
    cost = None
    for level_cost in _level_costs(lp):
        if cost is not None:
            prog.RemoveCost(cost)
        cost = prog.AddLinearCost(level_cost, 0.0, x)
        result = solver.Solve(prog)
        if not result.is_success():
            return LexicographicSolution(False, tau, np.array(level_costs))
        optimum = result.get_optimal_cost()
        level_costs.append(optimum)
        prog.AddLinearConstraint(
            level_cost[None, :],
            [-np.inf],
            [optimum + 1e-9 * abs(optimum) + hold],
            x,
        )
        tau = lp.outputs(result.GetSolution(x))[0]
    return LexicographicSolution(True, tau, np.array(level_costs))


@dataclass(frozen=True)
class PriorityComparison:
    agree: bool  # the weighted LP reaches the lexicographic optimum at every level
    inversion: bool  # a lower level was bought with a higher one
    weighted_level_costs: np.ndarray
    lexicographic_level_costs: np.ndarray


#: compare_levels' tolerances (see CompareWithLexicographic).
LEVEL_RTOL = 1e-4
LEVEL_ATOL = 2e-3


def compare_levels(ours, theirs, *, rtol=LEVEL_RTOL, atol=LEVEL_ATOL):
    """(agree, inversion) of a solution's level costs `ours` against the
    lexicographic optima `theirs` (tolerances: CompareWithLexicographic)."""
    worse = ours > theirs + atol + rtol * np.abs(theirs)
    better = ours < theirs - atol - rtol * np.abs(theirs)
    inversion = False
    if np.any(worse):
        first = int(np.argmax(worse))
        inversion = not np.any(better[:first])  # worse first, at a higher level
    return not np.any(worse), inversion


def inversion_impossible(ours, *, atol=LEVEL_ATOL):
    """Whether compare_levels(ours, theirs) is (True, False) for every
    lexicographic optimum `theirs`, without solving for it: each level
    cost is a sum of slacks, so theirs >= 0 (to a solver's 1e-7), and a
    level of `ours` within half of atol can never be worse than theirs +
    atol. (A standing amplification meets every task: every tick.)"""
    return bool(np.all(ours <= 0.5 * atol))


def CompareWithLexicographic(
    lp, weighted_solution, *, rtol=LEVEL_RTOL, atol=LEVEL_ATOL
):
    """Level-by-level comparison of a weighted LP solution with the
    lexicographic optimum of the same data.

    The tolerances absorb the reference's own: each level is held at its
    optimum + 1e-7, and Table V's steep exchange rates (up to ~1e4 between
    adjacent levels here) turn that into up to ~1e-3 at the next level.
    """
    lex = SolveLexicographic(lp)
    levels = priority_levels(lp.weights)
    if not lex.success:
        raise RuntimeError("the lexicographic reference failed on this problem")
    e = weighted_solution.errors
    bias = np.concatenate([np.zeros(12), lp.dead_zone_widths()])
    slack = np.maximum(np.abs(e) - bias, 0.0)
    ours = np.array([slack[level].sum() for level in levels])
    theirs = lex.level_costs
    agree, inversion = compare_levels(ours, theirs, rtol=rtol, atol=atol)
    return PriorityComparison(agree, inversion, ours, theirs)
