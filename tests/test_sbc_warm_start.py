"""The weighted LP's warm start: a certified vertex of the last basis is
Clp's optimum, a basis that is not optimal is refused, and the basis lives
in the Context (the same context gives the same tick)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from exo_drake.control.sbc import kernel as sbc_kernel
from exo_drake.control.sbc.kernel import basis_at, basis_vertex, certified_vertex
from exo_drake.control.sbc.lp import NUM_COLUMNS, SharedBodyLP
from exo_drake.diagrams.exo_station import MakeExoStation
from exo_drake.diagrams.scenario import LoadScenario

# The slow weight shift from 1.0 s: the transfer to one foot, where the
# active set changes (standing, it does not). And exo_s8 standing: eight
# joints, so four compatibility rows (equalities) in its LP.
RUNS = {
    "exo_p5": ("weight_shift_slow.yaml", 1.0, 0.4),
    "exo_s8": ("exo_s8_d2.yaml", 1.0, 0.4),
}


def _cold(lp):
    """Clp's optimum (x, cost) for the LP's current data, no warm start."""
    result = lp._solver.Solve(lp.prog)
    assert result.is_success()
    return result.get_x_val()[lp._x_index], result.get_optimal_cost()


@pytest.fixture(scope="module", params=sorted(RUNS))
def closed_loop_ticks(request):
    """Per tick of the closed loop: (warm solution, Clp's cold x and cost)."""
    scenario, start, duration = RUNS[request.param]
    ticks = []
    solve = SharedBodyLP.solve_weighted

    def recorded(self, basis=None, *, hold=False):
        solution = solve(self, basis, hold=hold)
        if solution.success:
            ticks.append((solution, *_cold(self)))
        return solution

    SharedBodyLP.solve_weighted = recorded
    try:
        exo = MakeExoStation(LoadScenario(scenario))
        simulator = Simulator(exo.diagram, exo.create_context())
        simulator.AdvanceTo(start)
        ticks.clear()
        simulator.AdvanceTo(start + duration)
    finally:
        SharedBodyLP.solve_weighted = solve
    return ticks


def test_each_certified_vertex_is_clps_optimum(closed_loop_ticks):
    warm = [t for t in closed_loop_ticks if t[0].warm]
    assert len(closed_loop_ticks) == 400
    # Acceptance: the warm start spares Clp on most ticks (measured: 99.7 %
    # of 3000 ticks of exo_p5's run; exo_s8 standing 99.9 % of 2000, 13 %
    # before its equality rows had Clp's primal tolerance; here 0.4 s).
    assert len(warm) >= 0.9 * len(closed_loop_ticks)
    for solution, x, cost in warm:
        np.testing.assert_allclose(solution.cost, cost, rtol=1e-9, atol=1e-9)
        # The optimum is unique in these states: the same columns.
        np.testing.assert_allclose(solution.columns, x, rtol=0, atol=1e-9)


def _standing_lp():
    """The LP and its controller after 0.3 s of the VI-D.4 variant."""
    exo = MakeExoStation(LoadScenario("vi_d4_shared_slow.yaml"))
    context = exo.create_context()
    Simulator(exo.diagram, context).AdvanceTo(0.3)
    sbc = exo.controller
    return sbc, sbc.GetMyContextFromRoot(context)


def test_a_basis_that_is_not_optimal_is_refused_and_clp_answers():
    sbc, context = _standing_lp()
    sbc.EvalUniquePeriodicDiscreteUpdate(context)  # loads the LP's data
    lp = sbc.lp
    x, cost = _cold(lp)
    A, lower, upper = lp._lp_rows
    optimal = lp.solve_weighted().basis
    assert optimal is not None
    certified, vertex = certified_vertex(
        A, lower, upper, lp._upper, lp._cost_vector, optimal
    )
    assert certified
    np.testing.assert_allclose(vertex, x, atol=1e-9)
    # Swap a basic constraint for an inactive one of finite bound (so the
    # primal and dual checks run, not the finiteness one): not optimal, or
    # not a vertex at all, and the solve falls back to Clp's optimum.
    residual = np.concatenate([A @ x - lower, upper - A @ x, x, lp._upper - x])
    finite = np.flatnonzero(np.isfinite(residual) & (residual > 1e-6))
    inactive = [k for k in finite[np.argsort(-residual[finite])] if k not in optimal]
    assert len(inactive) >= 10
    for position, k in enumerate(inactive[:10]):
        wrong = optimal.copy()
        wrong[(7 * position) % NUM_COLUMNS] = k
        try:
            certified, _ = certified_vertex(
                A, lower, upper, lp._upper, lp._cost_vector, wrong
            )
        except np.linalg.LinAlgError:
            certified = False
        assert not certified
        solution = lp.solve_weighted(wrong)
        assert not solution.warm
        np.testing.assert_allclose(solution.cost, cost, rtol=1e-12)
    for bad in (np.full(NUM_COLUMNS, -1), np.zeros(NUM_COLUMNS, int)):
        solution = lp.solve_weighted(bad)  # unknown; singular (one row 36 times)
        assert not solution.warm and solution.success
        np.testing.assert_allclose(solution.cost, cost, rtol=1e-12)


def test_a_held_active_set_is_its_basis_vertex_optimal_or_not():
    """hold=True (a linearization's held active set): the basis's vertex for
    this tick's data, M x = b on its constraints exactly, whether or not it
    is optimal; Clp only where the basis is no vertex (singular, unknown).
    The controller's mode is a Context parameter, refused for a bad value
    and for the lexicographic LP."""
    sbc, context = _standing_lp()
    sbc.EvalUniquePeriodicDiscreteUpdate(context)
    lp = sbc.lp
    _, cost = _cold(lp)
    A, lower, upper = lp._lp_rows
    optimal = lp.solve_weighted().basis
    held = lp.solve_weighted(optimal, hold=True)
    assert held.warm and held.cost == lp.solve_weighted(optimal).cost
    residual_x = lp.solve_weighted().columns
    residual = np.concatenate(
        [A @ residual_x - lower, upper - A @ residual_x, residual_x]
    )
    finite = np.flatnonzero(np.isfinite(residual) & (residual > 1e-6))
    swaps = 0
    for k in finite[np.argsort(-residual[finite])]:
        wrong = optimal.copy()
        wrong[0] = k
        x = basis_vertex(A, lower, upper, lp._upper, wrong)
        if x is None:
            continue
        solution = lp.solve_weighted(wrong, hold=True)
        # Another vertex (infeasible or worse), returned as it is.
        assert solution.warm and abs(solution.cost - cost) > 1e-6 * (1 + abs(cost))
        np.testing.assert_array_equal(solution.columns, x)
        M, b, _ = sbc_kernel._basis_rows(A, lower, upper, lp._upper, wrong)
        np.testing.assert_allclose(M @ x, b, rtol=0, atol=1e-9 * (1 + abs(b).max()))
        swaps += 1
        if swaps == 3:
            break
    assert swaps == 3
    singular = np.zeros(NUM_COLUMNS, int)
    assert basis_vertex(A, lower, upper, lp._upper, singular) is None
    solution = lp.solve_weighted(singular, hold=True)
    assert not solution.warm and solution.success
    np.testing.assert_allclose(solution.cost, cost, rtol=1e-12)
    assert sbc.get_active_set(context) == "optimal"
    sbc.set_active_set(context, "held")
    assert sbc.get_active_set(context) == "held"
    with pytest.raises(ValueError, match="active set must be one of"):
        sbc.set_active_set(context, "frozen")
    strict = MakeExoStation(
        LoadScenario(
            "vi_d4_shared_slow.yaml", data="{controller: {priorities: lexicographic}}"
        )
    )
    controller = strict.controller
    inner = controller.GetMyMutableContextFromRoot(strict.create_context())
    with pytest.raises(ValueError, match="weighted LP only"):
        controller.set_active_set(inner, "held")


def test_the_basis_is_active_and_independent_at_clps_optimum():
    sbc, context = _standing_lp()
    sbc.EvalUniquePeriodicDiscreteUpdate(context)
    lp = sbc.lp
    x, _ = _cold(lp)
    A, lower, upper = lp._lp_rows
    m = A.shape[0]
    multipliers = np.zeros(2 * (m + NUM_COLUMNS))
    basis = basis_at(A, lower, upper, lp._upper, x, multipliers)
    assert np.unique(basis).size == NUM_COLUMNS
    G = np.vstack([A, -A, np.eye(NUM_COLUMNS), -np.eye(NUM_COLUMNS)])
    h = np.concatenate([lower, -upper, np.zeros(NUM_COLUMNS), -lp._upper])
    np.testing.assert_allclose(G[basis] @ x, h[basis], atol=1e-7)  # active
    assert np.linalg.matrix_rank(G[basis]) == NUM_COLUMNS  # a vertex


def test_the_basis_is_state_the_same_context_gives_the_same_tick():
    sbc, context = _standing_lp()
    group = sbc.basis_state_group
    basis = context.get_discrete_state(group).value().copy()
    assert basis[0] >= 0  # a basis is held after the first ticks
    first = sbc.held_values(sbc.EvalUniquePeriodicDiscreteUpdate(context))
    # (A mutable reference invalidates the update's cache only when taken.)
    unknown = np.full(NUM_COLUMNS, -1.0)  # Clp solves
    context.get_mutable_discrete_state(group).SetFromVector(unknown)
    from_clp = sbc.held_values(sbc.EvalUniquePeriodicDiscreteUpdate(context))
    context.get_mutable_discrete_state(group).SetFromVector(basis)
    # The LP's workspace changed in between: the tick reads only the Context.
    again = sbc.held_values(sbc.EvalUniquePeriodicDiscreteUpdate(context))
    np.testing.assert_array_equal(first, again)
    # A linearization's differences perturb the held indices (1e-4 and
    # less): they round to the same basis, still certified (Clp's would be
    # another order of the indices).
    for step in (1e-4, -1e-4):
        context.get_mutable_discrete_state(group).SetFromVector(basis + step)
        perturbed = sbc.EvalUniquePeriodicDiscreteUpdate(context)
        np.testing.assert_array_equal(sbc.held_values(perturbed), first)
    context.get_mutable_discrete_state(group).SetFromVector(basis)
    # With or without the warm start, the same command, forces, errors,
    # status and fallback target (to rounding); only the basis may differ.
    np.testing.assert_allclose(from_clp[:56], first[:56], rtol=0, atol=1e-9)


def _kkt_holds(A, lower, upper, col_upper, c, basis, x):
    """The optimality conditions of a vertex, checked with numpy (the
    compiled check's second implementation): x feasible, at its basis, and
    cost = M^T y with y >= 0 over the basis' constraints (free on an
    equality row, lower = upper)."""
    n = NUM_COLUMNS
    G = np.vstack([A, -A, np.eye(n), -np.eye(n)])
    h = np.concatenate([lower, -upper, np.zeros(n), -col_upper])
    equality = np.concatenate([lower == upper, lower == upper, np.zeros(2 * n, bool)])
    finite = np.isfinite(h)
    assert np.all(G[finite] @ x - h[finite] >= -1e-8 * (1 + np.abs(h[finite])))
    np.testing.assert_allclose(G[basis] @ x, h[basis], rtol=1e-8, atol=1e-8)
    y = np.linalg.solve(G[basis].T, c)
    assert np.all((y >= -1e-8) | equality[basis])
    return True


def test_each_certified_level_of_the_lexicographic_sequence_is_optimal(monkeypatch):
    from exo_drake.control.sbc.lexicographic import LexicographicLP

    checked, given = [], []
    solve_level = LexicographicLP._solve_level

    def recorded(self, c, rows, basis, loaded):
        level = solve_level(self, c, rows, basis, loaded)
        given.append(basis is not None)
        if level is not None and basis is not None and not level[3]:
            checked.append(_kkt_holds(*rows, self._lp._upper, c, basis, level[0]))
        return level

    monkeypatch.setattr(LexicographicLP, "_solve_level", recorded)
    scenario_file, start, duration = RUNS["exo_p5"]
    scenario = LoadScenario(
        scenario_file, data="{controller: {priorities: lexicographic}}"
    )
    exo = MakeExoStation(scenario)
    simulator = Simulator(exo.diagram, exo.create_context())
    simulator.AdvanceTo(start)
    checked.clear()
    given.clear()
    simulator.AdvanceTo(start + duration)
    # Acceptance: of the levels that had a basis from the last tick, most
    # keep it, because the bases that Clp's multipliers order
    # (optimal_basis) are the optimum's: 549 of 558 in this window. With
    # the duals' signs flipped it was 418, which fails here.
    assert sum(given) >= 500
    assert len(checked) >= 0.9 * sum(given)


def test_a_basis_of_column_bounds_is_solved_in_closed_form_to_the_bit():
    """A basis of one bound per column (a standing tick's: every column at
    0 or its dead zone) is a signed permutation M: its vertex and
    multipliers in closed form are, to the bit, the general solve's
    (inverse of M times b and cost). A row of A or two bounds of one
    column leave it to the general solve."""
    rng = np.random.default_rng(3)
    m, n = 5, 8
    A = rng.normal(size=(m, n))
    lower, upper = np.full(m, -np.inf), np.full(m, np.inf)
    col_upper = rng.uniform(0.5, 2.0, n)
    for _ in range(50):
        cost = rng.normal(size=n)
        upper_bound = rng.random(n) < 0.4  # which columns sit at col_upper
        basis = np.where(upper_bound, 2 * m + n, 2 * m) + np.arange(n)
        basis = basis[rng.permutation(n)].astype(np.int64)
        x, y = sbc_kernel._bound_vertex(m, n, col_upper, cost, basis)
        M, b, _ = sbc_kernel._basis_rows(A, lower, upper, col_upper, basis)
        M_inv = np.linalg.inv(M)
        np.testing.assert_array_equal(x, M_inv @ b)
        np.testing.assert_array_equal(y, M_inv.T @ cost)
        np.testing.assert_array_equal(x, np.where(upper_bound, col_upper, 0.0))
    basis[0] = 1  # a row of A
    assert sbc_kernel._bound_vertex(m, n, col_upper, cost, basis)[0].size == 0
    basis[0] = basis[1]  # one column's bound twice
    assert sbc_kernel._bound_vertex(m, n, col_upper, cost, basis)[0].size == 0
