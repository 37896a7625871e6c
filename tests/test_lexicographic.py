"""Strict priorities in real time (controller.priorities: lexicographic)
against a second solver, and the controller's fallback and diagnostics."""

import numpy as np
import pytest

from exo_drake.analysis.bench.sbc import sample_states
from exo_drake.control.sbc.kernel import certified_vertex
from exo_drake.control.sbc.lexicographic import (
    SolveLexicographic,
    _solve_lexicographic_highs,
    compare_levels,
    inversion_impossible,
    priority_levels,
)
from exo_drake.control.sbc.lp import SharedBodyLP

MODEL, STATES = sample_states(40, seed=3)
MACHINE = MODEL.machine


def _lp(priorities="lexicographic", weights=None):
    return SharedBodyLP(
        weights,
        sole=MACHINE.sole,
        torque_limits=MACHINE.torque_limits(),
        priorities=priorities,
    )


def _load(lp, state):
    q, G_inv, target, widths, loaded = state
    lp.update(MODEL.reaction_map(q), G_inv, target, widths, loaded)


def test_each_level_matches_highs_held_in_sequence():
    """The real-time sequence (Clp, levels at 0 skipped) against scipy's
    HiGHS solving every level with the levels above held: the same optimum
    per level within the holds' propagation (CompareWithLexicographic's
    tolerances), on sampled standing and weight-shift states."""
    lp = _lp()
    compared = 0
    for state in STATES:
        _load(lp, state)
        ours = lp.lexicographic.solve()
        theirs = _solve_lexicographic_highs(lp, 1e-6)  # at 1e-7 HiGHS fails a third
        if not (ours.success and theirs.success):
            continue
        compared += 1
        costs = lp.lexicographic.level_costs(ours.x)
        # Clp's column bound tolerance (1e-7 after its scaling, up to 12
        # columns per level) and a skipped level's optimum taken as 0.
        np.testing.assert_allclose(costs, ours.level_costs, rtol=1e-6, atol=1e-5)
        # Each solver holds a level to its own tolerance, and Table V's
        # exchange rates between adjacent levels (up to ~1e4 here) carry a
        # 1e-6 difference at one level into ~5e-3 two levels down: 0.1%.
        np.testing.assert_allclose(costs, theirs.level_costs, rtol=1e-3, atol=2e-3)
        assert 1 <= ours.solves <= len(lp.lexicographic.levels)
    assert compared >= 38


def test_the_warm_sequence_matches_clp_solving_each_level_cold():
    """WarmClp (one Clp model, each level from the last one's basis) against
    the reference, Drake's ClpSolver solving every level from scratch with
    the levels above held (SolveLexicographic): the same optimum per level
    on the bench's states, within the holds' propagation as above."""
    lp = _lp()
    compared = 0
    for state in STATES:
        _load(lp, state)
        ours = lp.lexicographic.solve()
        theirs = SolveLexicographic(lp)
        if not (ours.success and theirs.success):
            continue
        compared += 1
        np.testing.assert_allclose(
            ours.level_costs, theirs.level_costs, rtol=1e-3, atol=2e-3
        )
    assert compared >= 39


def test_the_warm_sequences_bases_are_its_optima():
    """The bases read from Clp's optimum (its row duals in Drake's sign
    convention, kernel.optimal_basis) are the optimum's: each, with the
    holds its level was solved under, is certified optimal
    (kernel.certified_vertex, the next tick's warm start) at the level's
    optimum, on most solved levels (the LPs are degenerate; Drake's
    ClpSolver's duals gave 143 of 157 here)."""
    lp = _lp()
    lexicographic = lp.lexicographic
    solved = certified = 0
    for state in STATES:
        _load(lp, state)
        result = lexicographic.solve()
        A, lower, upper = lexicographic._level_rows()
        first_hold = upper.size - len(result.level_costs) + 1
        for k, basis in enumerate(result.bases):
            if basis is None:
                continue
            held = upper.copy()  # the levels above k held, as when k was solved
            optima = result.level_costs[:k]
            held[first_hold : first_hold + k] = optima + 1e-9 * abs(optima) + 1e-7
            ok, x = certified_vertex(
                A, lower, held, lp._upper, lexicographic.levels[k], basis
            )
            solved += 1
            if ok:
                certified += 1
                np.testing.assert_allclose(
                    lexicographic.levels[k] @ x,
                    result.level_costs[k],
                    rtol=1e-9,
                    atol=1e-9,
                )
    assert solved >= 120 and certified >= 0.85 * solved


class FailingSolver:  # Clp finding no optimum at any level
    def load(self, *rows):
        pass

    def solve(self, cost):
        return None


def test_a_lexicographic_solution_is_never_worse_first_than_the_weighted():
    """At the first level where they differ the weighted optimum is the
    worse one (else the sequence would not be lexicographically optimal),
    and the tick's command is the last level's optimum within the limits."""
    lp = _lp()
    for state in STATES:
        _load(lp, state)
        weighted = lp.solve_weighted()
        strict = lp.solve()
        if not strict.lexicographic:
            continue
        ours = lp.lexicographic.level_costs(weighted.columns)
        theirs = lp.lexicographic.level_costs(strict.columns)
        differ = np.flatnonzero(np.abs(ours - theirs) > 2e-3 + 1e-4 * np.abs(theirs))
        if differ.size:
            assert ours[differ[0]] > theirs[differ[0]]
        assert np.all(np.abs(strict.tau) <= MACHINE.torque_limits() + 1e-6)
        np.testing.assert_allclose(
            strict.cost, lp.weights @ (lp.component_costs @ strict.columns), rtol=1e-12
        )


def test_widely_separated_weights_make_the_weighted_lp_lexicographic():
    """Sec. V-C: as the ratio between levels grows the weighted optimum
    tends to the lexicographic one; at 1e4 between levels they agree on
    (almost) every state (Table V's own agree on about 80%)."""
    from exo_drake.analysis.bench.sbc import separated_weights

    lp = _lp(weights=separated_weights(1e4))
    agree = total = 0
    for state in STATES:
        _load(lp, state)
        weighted, strict = lp.solve_weighted(), lp.lexicographic.solve()
        if weighted.success and strict.success:
            total += 1
            costs = lp.lexicographic.level_costs(weighted.columns)
            agree += compare_levels(costs, strict.level_costs)[0]
    assert agree >= total - 1 and total >= 38


def test_the_inversion_check_skips_only_where_no_reference_can_invert():
    """inversion_impossible (the check's shortcut: no reference solve)
    holds only where compare_levels finds no inversion and no worse level
    against any nonnegative reference: random costs at and about half its
    tolerance, and the sample states' weighted optima against their
    lexicographic ones."""
    rng = np.random.default_rng(7)
    atol = 2e-3
    for _ in range(2000):
        ours = rng.choice([0.0, 0.5 * atol, 0.5 * atol + 1e-9, 1.0]) * rng.random(6)
        theirs = rng.choice([0.0, 1e-9, 1.0]) * rng.random(6)
        if inversion_impossible(ours):
            assert compare_levels(ours, theirs) == (True, False)
    assert inversion_impossible(np.full(6, 0.5 * atol))
    assert not inversion_impossible(np.r_[np.zeros(5), 0.5 * atol + 1e-12])
    lp, skipped = _lp("weighted"), 0
    for state in STATES:
        _load(lp, state)
        weighted, strict = lp.solve_weighted(), lp.lexicographic.solve()
        ours = lp.lexicographic.level_costs(weighted.columns)
        if strict.success and inversion_impossible(ours):
            skipped += 1
            assert compare_levels(ours, strict.level_costs) == (True, False)
    assert skipped >= 1


def test_a_failed_level_falls_back_to_the_weighted_lp():
    lp = _lp()
    _load(lp, STATES[0])

    lp.lexicographic._solver = FailingSolver()
    solution = lp.solve()
    assert solution.success and not solution.lexicographic
    reference = lp.solve_weighted()
    np.testing.assert_array_equal(solution.tau, reference.tau)
    # One failed attempt per hold tried, then the weighted LP.
    assert solution.lp_solves == 2 + 1


def test_levels_are_table_v_in_order():
    lp = _lp()
    levels = priority_levels(lp.weights)
    np.testing.assert_array_equal(
        [lp.weights[level[0]] for level in levels], [1e6, 1e5, 1e1, 1e0, 1e-1, 1e-6]
    )
    for level, cost in zip(levels, lp.lexicographic.levels, strict=True):
        np.testing.assert_array_equal(cost, lp.component_costs[level].sum(axis=0))


def test_bad_priorities_are_refused_by_name():
    with pytest.raises(ValueError, match="priorities must be one of"):
        _lp(priorities="strict")


def test_scenario_priorities_are_checked_by_name():
    from exo_drake.diagrams.scenario import LoadScenario

    with pytest.raises(ValueError, match="controller.priorities must be one of"):
        LoadScenario("weight_shift_slow.yaml", data="{controller: {priorities: x}}")
    with pytest.raises(ValueError, match="check_priorities needs"):
        LoadScenario(
            "weight_shift_slow.yaml",
            data="{controller: {priorities: lexicographic, check_priorities: true}}",
        )


def _run(priorities, check=False, duration=0.4):
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    check = str(check).lower()
    text = (
        f"{{controller: {{priorities: {priorities}, check_priorities: {check}}},"
        f" simulation: {{duration: {duration}}}}}"
    )
    log, _ = SimulateScenario(LoadScenario("weight_shift_slow.yaml", data=text))
    return log


def test_closed_loop_in_both_modes_logs_status_solves_and_inversions():
    """A weight shift's first 0.4 s in each mode: every lexicographic tick
    solves all six levels or falls back (status 3), with 1 to 2 x 6 + 1 LPs
    (a failed sequence is retried at the looser hold, then the weighted LP
    solves); the weighted mode solves one LP a tick and, with
    check_priorities, flags inversions as 0/1 (Table V's own weights invert
    on some ticks: bench_sbc's lexicographic_agreement is below 1)."""
    strict = _run("lexicographic")
    ticks = slice(1, None)  # the first sample is the initial state, no tick yet
    status = strict["sbc_status"][ticks]
    assert set(np.unique(status)) <= {0.0, 3.0}
    solves = strict["sbc_lp_solves"][ticks]
    assert solves.min() >= 1 and solves.max() <= 13
    assert np.all(strict["sbc_priority_inversions"] == 0.0)
    # A running count: never decreasing, at least the fallbacks logged.
    fallbacks = strict["sbc_lexicographic_fallbacks"]
    assert np.all(np.diff(fallbacks) >= 0)
    assert fallbacks[-1] >= np.count_nonzero(status == 3.0)
    weighted = _run("weighted", check=True)
    np.testing.assert_array_equal(weighted["sbc_lp_solves"][ticks], 1.0)
    inversions = weighted["sbc_priority_inversions"]
    assert np.all(np.diff(inversions) >= 0) and inversions[-1] <= 400
    np.testing.assert_array_equal(weighted["sbc_lexicographic_fallbacks"], 0.0)


def test_the_autodiff_form_refuses_the_lexicographic_mode():
    from pydrake.systems.framework import DiagramBuilder

    from exo_drake.control.sbc.system import SharedBodyController
    from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig

    exo = AddExoskeleton(DiagramBuilder())
    sbc = SharedBodyController(
        exo.plant,
        plant_config=ExoPlantConfig(),
        sole=MACHINE.sole,
        priorities="lexicographic",
    )
    with pytest.raises(ValueError, match="linearize with controller.priorities"):
        sbc.ToAutoDiffXd()
