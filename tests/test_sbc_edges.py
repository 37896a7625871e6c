"""SharedBodyLP's contracts at their edges: the failure it returns, the
solution's flags and identities (e = f - target, the constraint rows
the optimum satisfies), the clipping of the gravity-compensation torques,
and the validation of its limits and weights at their ends."""

from dataclasses import replace

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from exo_drake.control.sbc.lp import NUM_COLUMNS, SbcLimits, SbcWeights, SharedBodyLP
from tests.test_sbc import LIMITS, SOLE, TORQUE, _problem

TARGET = np.array([0.0, -4.0, 0.0, 3.0, 0.0, 20.0])


def _updated(priorities="weighted", target=TARGET):
    lp = SharedBodyLP(
        sole=SOLE, limits=LIMITS, torque_limits=TORQUE, priorities=priorities
    )
    reaction, G_inv, target, widths, loaded, _ = _problem(0.2, 0.6, target)
    lp.update(reaction, G_inv, target, widths, loaded)
    return lp


def test_solving_before_any_update_is_the_documented_failure():
    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    solution = lp.solve()
    assert solution.success is False and solution.lexicographic is False
    np.testing.assert_array_equal(solution.tau, np.zeros(len(TORQUE)))
    assert solution.cost == np.inf and solution.lp_solves == 1
    for values, size in (
        (solution.errors, 18),
        (solution.forces, 18),
        (solution.columns, NUM_COLUMNS),
    ):
        assert values.shape == (size,) and values.dtype == float
        assert np.isnan(values).all()


def test_the_solution_flags_which_priorities_produced_it():
    weighted = _updated().solve()
    assert weighted.success and weighted.lexicographic is False
    strict = _updated("lexicographic").solve()
    assert strict.success and strict.lexicographic is True
    assert strict.lp_solves >= 2  # one LP per level it had to solve


def test_the_amplification_errors_are_the_backpack_force_less_the_target():
    solution = _updated().solve()
    np.testing.assert_allclose(
        solution.errors[6:12], solution.forces[0:6] - TARGET, atol=1e-9
    )
    # The inter-foot error and the limit penalty's copy are the same f_d.
    np.testing.assert_allclose(solution.errors[0:6], solution.errors[12:18], atol=0)


def test_the_optimum_satisfies_every_constraint_row():
    lp = _updated()
    solution = lp.solve()
    G, h = lp.constraint_rows()
    assert G.shape == (h.size, NUM_COLUMNS)
    assert np.all(G @ solution.columns >= h - 1e-7)
    # Torque rows on both sides and the 36 lower bounds x >= 0 among them.
    assert h.size >= 2 * len(TORQUE) + NUM_COLUMNS
    active = np.isclose(G @ solution.columns, h, atol=1e-7)
    assert active.any()  # an optimum of an LP lies on its boundary


def test_gravity_compensation_torques_are_clipped_to_both_limits():
    lp = _updated()
    solution = lp.solve()
    big = np.where(np.arange(len(TORQUE)) % 2 == 0, 1e5, -1e5)
    tau = lp.gravity_compensation_torques(replace(solution, tau=solution.tau + big))
    np.testing.assert_allclose(tau, np.sign(big) * TORQUE, rtol=0, atol=0)


def test_a_one_joint_lp_is_accepted():
    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=np.array([5.0]))
    assert lp.num_joints == 1


@pytest.mark.parametrize("name", ["cop_margin_length", "cop_margin_width"])
def test_a_cop_margin_equal_to_the_sole_half_extent_is_refused(name):
    extent = SOLE.half_length if name == "cop_margin_length" else SOLE.half_width
    limits = replace(SbcLimits(), **{name: extent})
    with pytest.raises(ValueError, match="must be smaller than the sole's"):
        limits.cop_half_extents(SOLE)
    just_inside = replace(SbcLimits(), **{name: extent - 1e-6})
    a, b = just_inside.cop_half_extents(SOLE)
    np.testing.assert_allclose(min(a, b), 1e-6, rtol=1e-6)


@pytest.mark.parametrize(
    "name", ["cop_margin_length", "cop_margin_width", "min_normal_force"]
)
def test_negative_limits_are_refused_by_name(name):
    with pytest.raises(ValueError, match=rf"controller\.limits\.{name} must be in"):
        replace(SbcLimits(), **{name: -0.1}).validate("controller.limits.")


def test_weights_of_the_wrong_length_are_refused_by_name():
    with pytest.raises(ValueError, match=r"amplification must have 6 entries"):
        SbcWeights(amplification=[1.0] * 5).validate()


def test_a_reaction_map_without_joint_rows_takes_them_from_s():
    # ReactionMap.joint_rows is optional: S's one 1 per column gives them.
    reaction, G_inv, target, widths, loaded, _ = _problem(0.2, 0.6, TARGET)
    assert reaction.joint_rows is not None
    solutions = []
    for r in (reaction, replace(reaction, joint_rows=None)):
        lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
        lp.update(r, G_inv, target, widths, loaded)
        solutions.append(lp.solve())
    given, derived = solutions
    assert given.success and derived.success
    np.testing.assert_allclose(derived.tau, given.tau, rtol=0, atol=1e-9)
    np.testing.assert_allclose(derived.forces, given.forces, rtol=0, atol=1e-9)


def _eight_joint_lp():
    """exo_s8's LP standing 60/40: 12 - 8 = 4 compatibility rows."""
    from pydrake.systems.framework import DiagramBuilder

    from exo_drake.control.interfoot import (
        InterFootConfig,
        MakeInterFootDecomposition,
        dead_zone_widths,
    )
    from exo_drake.control.sbc.model import ExoControllerModel
    from exo_drake.diagrams.exo_scenario import ExoScenario
    from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig

    config = ExoPlantConfig(exoskeleton="package://exo_drake_models/exo_s8.yaml")
    model = ExoControllerModel(config, ExoScenario().human.stiffness)
    q = AddExoskeleton(DiagramBuilder(), config).standing_positions(0.2)
    interfoot = InterFootConfig()
    d = MakeInterFootDecomposition(*model.sole_poses(q), 0.6, 0.4, interfoot)
    machine = model.machine
    lp = SharedBodyLP(sole=machine.sole, torque_limits=machine.torque_limits())
    lp.update(
        model.reaction_map(q),
        d.G_inv,
        TARGET,
        dead_zone_widths(0.6, 0.4, interfoot),
        [True, True],
    )
    return lp


@pytest.mark.parametrize("make_lp", [_updated, _eight_joint_lp])
def test_the_constraint_rows_are_the_programs_own_constraints(make_lp):
    """G x >= h, row for row, against the MathematicalProgram's constraints
    read back by program_to_dense (A x <= b and the variable bounds, put
    in >= form): the same set of half-spaces, signs included (exo_p5's 12
    joints, and exo_s8's 8 with their compatibility rows)."""
    from exo_drake.control.sbc.lexicographic import program_to_dense

    lp = make_lp()
    G, h = lp.constraint_rows()
    _, A_ub, b_ub, bounds = program_to_dense(lp.prog)
    order = [lp.prog.FindDecisionVariableIndex(v) for v in lp.x]
    rows, rhs = [-A_ub[:, order]], [-b_ub]
    eye = np.eye(len(order))
    for column, i in enumerate(order):
        low, high = bounds[i]
        if low is not None:
            rows.append(eye[[column]])
            rhs.append([low])
        if high is not None:
            rows.append(-eye[[column]])
            rhs.append([-high])
    program = np.hstack([np.vstack(rows), np.concatenate(rhs)[:, None]])
    ours = np.hstack([G, h[:, None]])
    assert ours.shape == program.shape
    # Each of our half-spaces is one of the program's, and the counts agree.
    distance = np.abs(ours[:, None, :] - program[None, :, :]).max(axis=2)
    np.testing.assert_array_less(distance.min(axis=1), 1e-9)
    np.testing.assert_array_less(distance.min(axis=0), 1e-9)


def test_a_square_statics_carries_no_compliance_and_any_positive_stiffness_grounds():
    """exo_p5's twelve joints fix f (eq. 43): its ReactionMap has no
    compliance (None, as documented); grounding_compliance takes any
    positive operator stiffness, 0.5 N/m as well, and refuses zero."""
    from exo_drake.control.sbc.model import ExoControllerModel, grounding_compliance
    from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig
    from exo_drake.machine.machine import LoadMachine

    # Built here, not at import: the statics of this test's own model.
    config = ExoPlantConfig()
    q = AddExoskeleton(DiagramBuilder(), config).standing_positions(0.2)
    reaction = ExoControllerModel(config).reaction_map(q)
    assert reaction.square and reaction.compliance is None
    machine = LoadMachine()
    stiffness = np.full(6, 0.5)
    compliance = grounding_compliance(machine, stiffness)
    np.testing.assert_allclose(compliance[:6], 2.0, rtol=0)  # 1 / K_h
    with pytest.raises(ValueError, match="operator_stiffness must be 6 values > 0"):
        grounding_compliance(machine, np.zeros(6))
