"""The Shared-Body Controller LP against a second solver and re-checks."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.systems.framework import DiagramBuilder
from scipy.optimize import linprog

from exo_drake.control.interfoot import (
    InterFootConfig,
    MakeInterFootDecomposition,
    dead_zone_widths,
)
from exo_drake.control.sbc.lp import SbcLimits, SbcWeights, SharedBodyLP
from exo_drake.control.sbc.model import ExoControllerModel
from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig

MODEL = ExoControllerModel(ExoPlantConfig())
MACHINE = MODEL.machine
SOLE, TORQUE = MACHINE.sole, MACHINE.torque_limits()
EXO = AddExoskeleton(DiagramBuilder())
LIMITS = SbcLimits()
#: The COP rectangle: exo_p5's 0.13 x 0.055 m sole less the default 20 / 10 mm
#: margins.
COP_HALF_LENGTH, COP_HALF_WIDTH = 0.11, 0.045
EXO_JOINTS = list(MACHINE.joints)


def _problem(knee_bend, w1, target, lean=(0.0, 0.0)):
    q = EXO.standing_positions(knee_bend)
    q[[8, 14]] += lean[0]  # hip flexion, both legs
    q[[11, 17]] += lean[1]  # ankle flexion, both legs
    poses = MODEL.sole_poses(q)
    config = InterFootConfig()
    d = MakeInterFootDecomposition(*poses, w1, 1 - w1, config)
    reaction = MODEL.reaction_map(q)
    widths = dead_zone_widths(w1, 1 - w1, config)
    loaded = [w1 > 0.02, 1 - w1 > 0.02]
    return reaction, d.G_inv, np.asarray(target, float), widths, loaded, q


def _task_map(reaction, G_inv, target):
    """(A, b) with e(tau) = A tau + b, through eq. 43's f(tau) (eq. 41)."""
    Gd = G_inv[6:12, :]
    A_d = Gd @ reaction.gain[6:18]
    b_d = Gd @ reaction.offset[6:18]
    A = np.vstack([A_d, reaction.gain[0:6], A_d])
    b = np.concatenate([b_d, reaction.offset[0:6] - target, b_d])
    return A, b


def _solve_with_linprog(lp, reaction, G_inv, target, widths, loaded):
    """Eqs. 40-41 in the torques tau and one slack per error (not the
    solved form of exo_drake.control.sbc.lp), assembled independently, by HiGHS."""
    A, b = _task_map(reaction, G_inv, target)
    bias = np.concatenate([np.zeros(12), widths])
    w = lp.weights
    # x = [tau (12), t (18)]; t >= A tau + b - bias, t >= -(A tau + b) - bias.
    A_ub = [np.hstack([A, -np.eye(18)]), np.hstack([-A, -np.eye(18)])]
    b_ub = [bias - b, bias + b]
    mu, mt = LIMITS.friction, LIMITS.torsional_friction
    for i in range(2):
        if not loaded[i]:
            continue
        gain = reaction.gain[6 + 6 * i : 12 + 6 * i]
        off = reaction.offset[6 + 6 * i : 12 + 6 * i]
        tx, ty, tz, fx, fy, fz = range(6)
        for row in (
            [(fx, 1), (fz, -mu)],
            [(fx, -1), (fz, -mu)],
            [(fy, 1), (fz, -mu)],
            [(fy, -1), (fz, -mu)],
            [(tx, 1), (fz, -COP_HALF_WIDTH)],
            [(tx, -1), (fz, -COP_HALF_WIDTH)],
            [(ty, 1), (fz, -COP_HALF_LENGTH)],
            [(ty, -1), (fz, -COP_HALF_LENGTH)],
            [(tz, 1), (fz, -mt)],
            [(tz, -1), (fz, -mt)],
        ):
            coef = sum(c * gain[k] for k, c in row)
            const = sum(c * off[k] for k, c in row)
            A_ub.append(np.hstack([coef, np.zeros(18)])[None])
            b_ub.append(np.array([-const]))
        A_ub.append(np.hstack([-gain[5], np.zeros(18)])[None])
        b_ub.append(np.array([off[5] - LIMITS.min_normal_force]))
    bounds = [(-t, t) for t in TORQUE] + [(0, None)] * 18
    result = linprog(
        np.concatenate([np.zeros(12), w]),
        A_ub=np.vstack(A_ub),
        b_ub=np.concatenate(b_ub),
        bounds=bounds,
        method="highs",
    )
    return result


CASES = [
    (0.2, 0.5, np.zeros(6), (0.0, 0.0)),
    (0.4, 0.8, np.zeros(6), (0.02, 0.0)),
    (0.3, 1.0, np.array([0, 5.0, 0, 10.0, 0, 20.0]), (0.0, 0.03)),
    (0.6, 0.0, np.array([0, -5.0, 0, 0, 0, -40.0]), (-0.02, -0.02)),
    (0.1, 0.3, np.array([0, 10.0, 0, -20.0, 0, 50.0]), (0.0, 0.0)),
]


@pytest.mark.parametrize("knee, w1, target, offset", CASES)
def test_lp_optimum_matches_highs(knee, w1, target, offset):
    reaction, G_inv, target, widths, loaded, _ = _problem(knee, w1, target, offset)
    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    lp.update(reaction, G_inv, target, widths, loaded)
    ours = lp.solve()
    theirs = _solve_with_linprog(lp, reaction, G_inv, target, widths, loaded)
    assert ours.success and theirs.status == 0
    # 1e-6 relative; near a zero optimum, 1e-6 absolute (Clp returns -7e-8).
    np.testing.assert_allclose(ours.cost, theirs.fun, rtol=1e-6, atol=1e-6)


def _check_solution(solution, reaction, loaded, q):
    tau = solution.tau
    limits = np.asarray(TORQUE)
    assert np.all(np.abs(tau) <= limits + 1e-7)
    # f recomputed from the plant's own statics: J^T f = g_e - S tau.
    plant, context = MODEL.plant, MODEL.context
    plant.SetPositions(context, q)
    g_e = -plant.CalcGravityGeneralizedForces(context)
    S_tau = np.zeros(plant.num_velocities())
    for j, name in enumerate(EXO_JOINTS):
        S_tau[plant.GetJointByName(name).velocity_start()] = tau[j]
    np.testing.assert_allclose(reaction.J.T @ solution.forces, g_e - S_tau, atol=1e-6)
    tol = 1e-6
    for i in range(2):
        if not loaded[i]:
            continue
        tx, ty, tz, fx, fy, fz = solution.forces[6 + 6 * i : 12 + 6 * i]
        assert fz >= LIMITS.min_normal_force - tol
        assert (
            abs(fx) <= LIMITS.friction * fz + tol
            and abs(fy) <= LIMITS.friction * fz + tol
        )
        assert abs(tx) <= COP_HALF_WIDTH * fz + tol
        assert abs(ty) <= COP_HALF_LENGTH * fz + tol
        assert abs(tz) <= LIMITS.torsional_friction * fz + tol


@pytest.mark.parametrize("knee, w1, target, offset", CASES)
def test_solution_satisfies_every_constraint_rechecked(knee, w1, target, offset):
    reaction, G_inv, target, widths, loaded, q = _problem(knee, w1, target, offset)
    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    lp.update(reaction, G_inv, target, widths, loaded)
    solution = lp.solve()
    assert solution.success
    _check_solution(solution, reaction, loaded, q)


def test_gravity_compensation_unloads_the_backpack_in_the_model():
    reaction, G_inv, target, widths, loaded, _ = _problem(0.2, 0.5, np.zeros(6))
    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    lp.update(reaction, G_inv, target, widths, loaded)
    f_a = lp.solve().forces[:6]
    zero_torque = reaction.offset[:6]  # VI-D.1 in the model
    assert abs(f_a[5]) <= 0.1 * abs(zero_torque[5])
    assert abs(f_a[1]) <= 0.1 * abs(zero_torque[1])


@settings(max_examples=25, deadline=None)
@given(
    knee=st.floats(0.05, 0.8),
    w1=st.floats(0.0, 1.0),
    wrench=st.lists(st.floats(-60.0, 60.0), min_size=6, max_size=6),
    left=st.booleans(),
    right=st.booleans(),
)
def test_property_no_limit_violation_and_finite(knee, w1, wrench, left, right):
    reaction, G_inv, target, widths, _, q = _problem(knee, w1, wrench)
    loaded = [left, right]
    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    for contacts in (True, False):
        lp.update(reaction, G_inv, target, widths, loaded, contacts=contacts)
        solution = lp.solve()
        if solution.success:
            break
    assert solution.success  # without contact rows the LP is always feasible
    assert np.all(np.isfinite(solution.tau)) and np.all(np.isfinite(solution.forces))
    assert np.all(np.abs(solution.tau) <= np.asarray(TORQUE) + 1e-7)
    if contacts:
        _check_solution(solution, reaction, loaded, q)


def _fix_standing_inputs(controller, context, x, wrench, G_inv, widths):
    """Fixes a standalone controller's inputs: state x, the task wrench,
    G^-1, the dead zones, both feet loaded."""
    for name, value in (
        ("plant_state", x),
        ("desired_task_wrench", wrench),
        ("foot_force_to_task_map", G_inv.ravel()),
        ("dead_zone_widths", widths),
        ("loaded_feet", [1.0, 1.0]),
    ):
        controller.GetInputPort(name).FixValue(context, value)


def test_infeasible_contacts_fall_back_and_non_finite_input_holds(
    edited_description,
):
    from exo_drake.control.sbc.system import SbcStatus, SharedBodyController
    from exo_drake.diagrams.exo_scenario import ExoScenario
    from exo_drake.diagrams.exo_station import MakeExoStation

    scenario = ExoScenario()
    exo = MakeExoStation(scenario)
    plant = exo.plant

    def weak(data):  # 1 mN m everywhere: torque limits of nearly zero
        data["effort_limits"] = {j: 1e-3 for j in MACHINE.actuated}
        for leg in data["legs"]:
            leg["passive"] = {j: 1e-3 for j in leg["passive"]}

    # Near-zero torque limits: the feet cannot hold the exoskeleton within
    # the contact constraints, so the LP is infeasible and the relaxed one
    # acts.
    tight = SbcLimits(min_normal_force=500.0)
    controller = SharedBodyController(
        plant,
        plant_config=ExoPlantConfig(exoskeleton=str(edited_description(weak))),
        sole=SOLE,
        limits=tight,
    )
    context = controller.CreateDefaultContext()
    x = np.concatenate([exo.initial_positions, np.zeros(plant.num_velocities())])
    reaction, G_inv, _, widths, _, _ = _problem(0.2, 0.5, np.zeros(6))
    controller.GetInputPort("plant_state").FixValue(context, x)
    controller.GetInputPort("desired_task_wrench").FixValue(context, np.zeros(6))
    controller.GetInputPort("foot_force_to_task_map").FixValue(context, G_inv.ravel())
    controller.GetInputPort("dead_zone_widths").FixValue(context, widths)
    controller.GetInputPort("loaded_feet").FixValue(context, [1.0, 1.0])
    state = controller.held_values(controller.EvalUniquePeriodicDiscreteUpdate(context))
    assert state[44] == SbcStatus.RELAXED
    np.testing.assert_allclose(state[:8], 0.0, atol=1e-3 + 1e-9)  # within limits
    # A good command is held and decays when an input goes non-finite:
    # toward zero, or toward the last good tick's gravity compensation.
    wrench = np.array([0.0, 20.0, 0.0, 30.0, 0.0, -80.0])  # an amplified push
    decay = math.exp(-0.001 / 0.1)
    for fallback in ("decay_to_zero", "gravity_compensation"):
        controller = SharedBodyController(
            plant,
            plant_config=ExoPlantConfig(),
            sole=SOLE,
            limits=LIMITS,
            decay_time=0.1,
            fallback=fallback,
        )
        context = controller.CreateDefaultContext()
        _fix_standing_inputs(controller, context, x, wrench, G_inv, widths)
        update = controller.EvalUniquePeriodicDiscreteUpdate(context)
        good = controller.held_values(update)
        assert good[44] == SbcStatus.OPTIMAL
        target = good[48:56]
        if fallback == "decay_to_zero":
            np.testing.assert_array_equal(target, 0.0)
        else:  # the actuated part of the LP's gravity-compensation torques
            lp_tau = controller.lp.gravity_compensation_torques(
                controller.lp.solve_weighted()
            )
            np.testing.assert_allclose(target, lp_tau[MACHINE.actuated_indices()])
            assert np.max(np.abs(target - good[:8])) > 1.0  # a different command
        controller.set_held_values(context, good)
        bad = x.copy()
        bad[10] = math.nan
        controller.GetInputPort("plant_state").FixValue(context, bad)
        update = controller.EvalUniquePeriodicDiscreteUpdate(context)
        held = controller.held_values(update)
        assert held[44] == SbcStatus.HOLD_AND_DECAY
        np.testing.assert_allclose(
            held[:8], target + decay * (good[:8] - target), rtol=1e-12, atol=1e-12
        )
        np.testing.assert_array_equal(held[48:56], target)  # kept while held
        assert np.all(np.isfinite(held))


def test_the_fallback_is_a_context_parameter():
    """The fallback is the Context's (default: the constructor's; a clone
    keeps its own), and switching a gravity-compensation context to
    decay_to_zero before a hold decays the command toward zero, as that
    mode does from the start; bad names are refused by name, and
    SetFallback refuses a diagram without exactly one controller."""
    from exo_drake.control.sbc.system import FALLBACKS, SharedBodyController
    from exo_drake.diagrams.exo_scenario import ExoScenario
    from exo_drake.diagrams.exo_station import MakeExoStation
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SetFallback

    exo = MakeExoStation(ExoScenario())
    plant = exo.plant
    controller = SharedBodyController(
        plant, plant_config=ExoPlantConfig(), sole=SOLE, limits=LIMITS
    )
    context = controller.CreateDefaultContext()
    assert controller.get_fallback(context) == FALLBACKS[0] == "gravity_compensation"
    x = np.concatenate([exo.initial_positions, np.zeros(plant.num_velocities())])
    reaction, G_inv, _, widths, _, _ = _problem(0.2, 0.5, np.zeros(6))
    wrench = np.array([0.0, 20.0, 0.0, 30.0, 0.0, -80.0])
    _fix_standing_inputs(controller, context, x, wrench, G_inv, widths)
    good = controller.held_values(controller.EvalUniquePeriodicDiscreteUpdate(context))
    controller.set_held_values(context, good)
    assert np.max(np.abs(good[48:56])) > 1.0  # a gravity-compensation target
    switched = context.Clone()
    controller.set_fallback(switched, "decay_to_zero")
    assert controller.get_fallback(context) == "gravity_compensation"
    bad = x.copy()
    bad[10] = math.nan
    for c in (context, switched):
        controller.GetInputPort("plant_state").FixValue(c, bad)
    held = controller.held_values(controller.EvalUniquePeriodicDiscreteUpdate(switched))
    decay = math.exp(-0.001 / 0.2)
    np.testing.assert_allclose(held[:8], decay * good[:8], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(held[48:56], 0.0)
    kept = controller.held_values(controller.EvalUniquePeriodicDiscreteUpdate(context))
    assert np.max(np.abs(kept[:8] - held[:8])) > 1e-3  # the other target
    with pytest.raises(ValueError, match="fallback must be one of"):
        controller.set_fallback(context, "hold")
    open_loop = MakeExoStation(LoadScenario("vi_d1.yaml"))
    with pytest.raises(ValueError, match="has 0 SharedBodyControllers"):
        SetFallback(open_loop.diagram, open_loop.create_context(), "decay_to_zero")


@pytest.mark.slow
def test_the_controller_models_the_scenarios_machine(tmp_path, edited_description):
    """The controller's model is parsed from the scenario's plant section:
    a machine whose hip (backpack) is 5 kg heavier is compensated as well
    as the stock one (VI-D.2 residual), where the stock model would leave
    about 5 kg x g on the backpack."""
    from exo_drake.diagrams.exo_station import MakeExoStation
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario
    from exo_drake.resources import models_path

    sdf = (models_path() / "exo_p5.sdf").read_text()
    stock_hip = "<mass>18.56</mass>"
    assert sdf.count(stock_hip) == 1
    heavy = tmp_path / "exo_heavy_hip.sdf"
    heavy.write_text(sdf.replace(stock_hip, "<mass>23.56</mass>"))
    residual = {}
    heavy_description = edited_description(lambda d: d.update(model=str(heavy)))
    for name, description in (("stock", None), ("heavy", heavy_description)):
        scenario = LoadScenario("vi_d2.yaml")
        scenario.simulation.duration = 3.0
        if description:
            scenario.plant.exoskeleton = str(description)
        exo = MakeExoStation(scenario)
        sbc = exo.controller
        model = sbc.controller_model_plant()
        np.testing.assert_allclose(
            model.CalcTotalMass(model.CreateDefaultContext()),
            exo.exo.exoskeleton_mass(),
            rtol=1e-12,
        )
        log, _ = SimulateScenario(scenario)
        residual[name] = log.mean("backpack_fz", 2.0)
    assert abs(residual["stock"]) < 5.0, residual
    np.testing.assert_allclose(residual["heavy"], residual["stock"], atol=2.0)


def test_table_v_gives_six_priority_levels_and_the_reference_leads_level_one():
    from exo_drake.control.sbc.lexicographic import (
        CompareWithLexicographic,
        SolveLexicographic,
        priority_levels,
    )

    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    levels = priority_levels(lp.weights)
    assert [len(level) for level in levels] == [1, 9, 1, 2, 2, 3]
    solved = inversions = 0
    for knee, w1, target, offset in CASES:
        reaction, G_inv, target, widths, loaded, _ = _problem(knee, w1, target, offset)
        lp.update(reaction, G_inv, target, widths, loaded)
        weighted = lp.solve()
        lex = SolveLexicographic(lp)
        if not lex.success:
            continue
        solved += 1
        comparison = CompareWithLexicographic(lp, weighted)
        # Level one is the lexicographic optimum: no feasible point beats it.
        assert comparison.weighted_level_costs[0] >= lex.level_costs[0] - 1e-6
        # Nor lexicographically: where the weighted optimum first differs
        # from the reference (beyond its holds' tolerance) it is worse, never
        # better (a better one would show the reference is not optimal).
        ours, theirs = comparison.weighted_level_costs, lex.level_costs
        tolerance = 2e-3 + 1e-4 * np.abs(theirs)
        differs = np.flatnonzero(np.abs(ours - theirs) > tolerance)
        if differs.size:
            assert ours[differs[0]] > theirs[differs[0]], (ours, theirs)
            inversions += comparison.inversion
        # Sums of nonnegative columns: negative only by Clp's bound
        # tolerance (1e-7 per column after its internal scaling, up to 12
        # columns per level).
        assert np.all(lex.level_costs >= -1e-5)
        assert np.all(np.abs(lex.tau) <= np.asarray(TORQUE) + 1e-7)
    assert solved >= 3
    # Among these cases the weighted LP gives up level 3 (5.0035 against
    # the reference's 4.9969) for lower ones: Table V's weights are not
    # strict priorities, the reason for priorities "lexicographic".
    assert inversions >= 1


def test_the_default_weights_are_table_v():
    """Table V copied from the paper (its rows by name), in the code's
    component order [tx ty tz fx fy fz], and the LP's cost vector built
    from them in the order of e: inter-foot, amplification, limit penalty."""
    amplification = {"x-Force": 1e5, "y-Force": 1e5, "z-Force": 1e5}
    amplification |= {"x-Torque": 1e0, "y-Torque": 1e1, "z-Torque": 1e5}
    inter_foot = {"x-Force": (1e-1, 1e5), "y-Force": (1e-1, 1e5)}
    inter_foot |= {"z-Force": (1e-6, 1e6), "x-Torque": (1e-6, 1e5)}
    inter_foot |= {"y-Torque": (1e-6, 1e5), "z-Torque": (1e0, 1e5)}
    order = ["x-Torque", "y-Torque", "z-Torque", "x-Force", "y-Force", "z-Force"]
    weights = SbcWeights()
    assert weights.amplification == [amplification[k] for k in order]
    assert weights.inter_foot == [inter_foot[k][0] for k in order]
    assert weights.limit_penalty == [inter_foot[k][1] for k in order]
    lp = SharedBodyLP(sole=SOLE, torque_limits=TORQUE)
    np.testing.assert_array_equal(
        lp.weights,
        [inter_foot[k][0] for k in order]
        + [amplification[k] for k in order]
        + [inter_foot[k][1] for k in order],
    )


@pytest.mark.slow
def test_autodiff_tick_carries_the_lp_jacobian_of_its_active_set():
    """AutoDiff derivatives vs central differences of re-solved LPs, at
    operating points where the re-solve stays on one linear piece (its
    difference quotients agree for two step sizes)."""
    from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue

    from exo_drake.control.sbc.system import SharedBodyController
    from exo_drake.diagrams.exo_scenario import ExoScenario
    from exo_drake.diagrams.exo_station import MakeExoStation

    plant = MakeExoStation(ExoScenario()).plant
    controller = SharedBodyController(
        plant, plant_config=ExoPlantConfig(), sole=SOLE, limits=LIMITS
    )
    ad = controller.ToAutoDiffXd()
    seeds = [
        ("desired_task_wrench", 5),
        ("desired_task_wrench", 1),
        ("plant_state", 10),
    ]

    def tick(values):
        context = controller.CreateDefaultContext()
        for name, value in values.items():
            controller.GetInputPort(name).FixValue(context, value)
        return controller.EvalUniquePeriodicDiscreteUpdate(context).value().copy()

    def quotient(inputs, name, i, h):
        plus = {k: v.copy() for k, v in inputs.items()}
        minus = {k: v.copy() for k, v in inputs.items()}
        plus[name][i] += h
        minus[name][i] -= h
        return (tick(plus)[:8] - tick(minus)[:8]) / (2 * h)

    checked = 0
    for knee, w1 in ((0.3, 0.6), (0.2, 0.5), (0.45, 0.3), (0.15, 0.8), (0.35, 0.5)):
        _, G_inv, _, widths, loaded, q = _problem(knee, w1, np.zeros(6))
        inputs = {
            "plant_state": np.concatenate([q, np.zeros(plant.num_velocities())]),
            "desired_task_wrench": np.array([0.0, 4.0, 0.0, 10.0, 0.0, 30.0]),
            "foot_force_to_task_map": G_inv.ravel(),
            "dead_zone_widths": widths,
            "loaded_feet": np.array(loaded, float),
        }
        context = ad.CreateDefaultContext()
        for name, value in inputs.items():
            entries = []
            for i, v in enumerate(value):
                derivative = np.zeros(len(seeds))
                if (name, i) in seeds:
                    derivative[seeds.index((name, i))] = 1.0
                entries.append(AutoDiffXd(float(v), derivative))
            ad.GetInputPort(name).FixValue(context, entries)
        state = ad.EvalUniquePeriodicDiscreteUpdate(context).value()
        np.testing.assert_allclose(ExtractValue(state).ravel(), tick(inputs), atol=1e-9)
        gradient = ExtractGradient(state)
        for column, (name, i) in enumerate(seeds):
            h = 1e-5 * max(1.0, abs(inputs[name][i]))
            numeric = quotient(inputs, name, i, h)
            if not np.allclose(
                numeric, quotient(inputs, name, i, h / 4), rtol=1e-4, atol=1e-4
            ):
                continue  # the re-solve left the linear piece: no reference here
            np.testing.assert_allclose(
                gradient[:8, column], numeric, rtol=1e-4, atol=1e-4
            )
            checked += 1
    assert checked >= 8, checked  # most (point, direction) pairs are smooth


@pytest.mark.parametrize("knee", [0.02, 0.005, 0.001])
def test_nearly_straight_knees_still_solve(knee):
    # cond(J) reaches 3e4 at 0.001 rad; the LP's rows are scaled for Clp.
    reaction, G_inv, target, widths, loaded, q = _problem(knee, 0.5, np.zeros(6))
    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    lp.update(reaction, G_inv, target, widths, loaded)
    solution = lp.solve()
    assert solution.success
    _check_solution(solution, reaction, loaded, q)


def test_row_scaling_lets_clp_solve_an_ill_conditioned_tick():
    """A tick recorded from an oscillating VI-D.4 run (knees nearly
    straight, cond(J) = 5.7e5) whose relaxed LP unscaled Clp called
    infeasible; HiGHS agrees it is feasible and on its optimum."""
    import json
    from pathlib import Path

    from exo_drake.control.sbc.lexicographic import program_to_dense

    data = json.loads(
        (Path(__file__).parent / "data" / "sbc_ill_conditioned_tick.json").read_text()
    )
    x = np.array(data["plant_state"])
    reaction = MODEL.reaction_map(x[:19])
    lp = SharedBodyLP(sole=SOLE, torque_limits=TORQUE)
    lp.update(
        reaction,
        np.array(data["foot_force_to_task_map"]).reshape(12, 12),
        -np.array(data["desired_task_wrench"]),
        np.array(data["dead_zone_widths"]),
        np.array(data["loaded_feet"]) > 0.5,
        contacts=False,
    )
    solution = lp.solve()
    assert solution.success
    c, A_ub, b_ub, bounds = program_to_dense(lp.prog)
    reference = linprog(c, A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
    assert reference.status == 0
    np.testing.assert_allclose(solution.cost, reference.fun, rtol=1e-4, atol=1e-4)


def test_counting_the_operators_weight_relaxes_the_cop_limit():
    # A 60 N m pitching target at the backpack needs ankle moments beyond the
    # exoskeleton's own COP limit (0.11 m x ~200 N); with the operator's
    # 368 N per plate counted (the default, whole-load model) it is met.
    reaction, G_inv, target, widths, loaded, q = _problem(
        0.26, 0.5, np.array([0, -60.0, 0, 0, 0, 0])
    )
    operator = np.zeros(12)
    operator[5] = operator[11] = 368.0
    conservative = SharedBodyLP(
        sole=SOLE,
        limits=SbcLimits(count_operator_weight=False),
        torque_limits=TORQUE,
    )
    conservative.update(
        reaction, G_inv, target, widths, loaded, operator_foot_wrenches=operator
    )
    shared = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    assert LIMITS.count_operator_weight  # the default, the plate's whole load
    shared.update(
        reaction, G_inv, target, widths, loaded, operator_foot_wrenches=operator
    )
    f_conservative, f_shared = conservative.solve().forces, shared.solve().forces
    assert f_conservative[1] > -10.0  # the COP limit binds: little pitching moment
    np.testing.assert_allclose(f_shared[1], -60.0, atol=1e-6)
    for i in range(2):  # the total (exoskeleton + operator) COP stays in the sole
        ty, fz = f_shared[7 + 6 * i], f_shared[11 + 6 * i] + operator[5 + 6 * i]
        assert abs(ty) <= COP_HALF_LENGTH * fz + 1e-6


def test_operator_foot_wrenches_from_the_insoles():
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import PassThrough

    from exo_drake.machine.sensors import AddOperatorFootWrenches

    fsr_F = MACHINE.feet[0].fsr_points_F  # noqa: N806
    centre_x = MACHINE.feet[0].sole_position[0]
    builder = DiagramBuilder()
    readings = builder.AddNamedSystem("fsr_in", PassThrough(24))
    builder.ExportInput(readings.get_input_port(), "fsr")
    wrenches = AddOperatorFootWrenches(builder, MACHINE, readings.get_output_port())
    builder.ExportOutput(wrenches, "wrench")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    rng = np.random.default_rng(9)
    forces = rng.uniform(0.0, 40.0, 24)
    negative = forces.copy()
    negative[[3, 17]] = -5.0  # an insole reading below zero counts as none
    for reading, f_true in ((forces, forces), (negative, np.clip(negative, 0, None))):
        diagram.get_input_port().FixValue(context, reading)
        wrench = diagram.get_output_port().Eval(context)
        for i in range(2):
            f = f_true[12 * i : 12 * i + 12]
            np.testing.assert_allclose(wrench[6 * i + 5], f.sum(), rtol=1e-12)
            # Moment of vertical forces about the sole centre:
            # (sum y F, -sum (x - cx) F); no shear, no z-torque.
            np.testing.assert_allclose(wrench[6 * i], f @ fsr_F[:, 1], atol=1e-9)
            np.testing.assert_allclose(
                wrench[6 * i + 1], -f @ (fsr_F[:, 0] - centre_x), atol=1e-9
            )
            np.testing.assert_allclose(wrench[6 * i + 2 : 6 * i + 5], 0.0, atol=0)


@pytest.mark.slow
def test_bench_prints_every_figure_and_separated_weights_keep_the_order(capsys):
    from exo_drake.analysis.bench import sbc as bench_sbc
    from exo_drake.control.sbc.lexicographic import priority_levels

    results = bench_sbc.run(samples=20)
    printed = capsys.readouterr().out
    for key in (
        "lp_tick_median_ms",
        "lp_tick_p99_ms",
        "speedup_vs_rebuild",
        "speedup_vs_lexicographic",
        "speedup_vs_linprog",
        "lexicographic_agreement",
    ):
        assert f"{key}: " in printed and np.isfinite(results[key])
    assert 0.0 <= results["lexicographic_agreement"] <= 1.0
    table_v = priority_levels(SharedBodyLP(sole=SOLE, torque_limits=TORQUE).weights)
    separated = bench_sbc.separated_weights(1e3).vector()
    for a, b in zip(table_v, priority_levels(separated), strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(separated[table_v[0]], 1e15)


@pytest.mark.parametrize(
    ("family", "target", "w1"),
    [
        ("cop_along", [60.0, 0, 0, 0, 0, 0], 0.5),
        ("cop_across", [0, 0, 0, 0, 300.0, 0], 1.0),
        ("torsion", [0, 0, 40.0, 0, 0, 0], 1.0),
        ("friction", [0, 0, 0, 400.0, 0, 0], 0.5),
        ("friction", [0, 0, 0, 0, 300.0, 0], 0.5),
        ("unilateral", [0, 0, 0, 0, 0, 700.0], 0.5),
    ],
)
def test_each_contact_row_family_binds_and_highs_agrees(family, target, w1):
    """Targets that push one family of contact rows to its bound: the
    optimum meets that family with equality on a loaded foot (checked in
    the sole frame against the rectangle and the pyramid themselves, not
    contact_rows) and its cost is HiGHS's on the independent tau form."""
    reaction, G_inv, target, widths, loaded, _ = _problem(0.3, w1, target)
    lp = SharedBodyLP(sole=SOLE, limits=LIMITS, torque_limits=TORQUE)
    lp.update(reaction, G_inv, target, widths, loaded)
    solution = lp.solve()
    highs = _solve_with_linprog(lp, reaction, G_inv, target, widths, loaded)
    assert solution.success and highs.success
    np.testing.assert_allclose(solution.cost, highs.fun, rtol=1e-7)
    mu, mt = LIMITS.friction, LIMITS.torsional_friction
    slack = []
    for foot in np.flatnonzero(loaded):
        tx, ty, tz, fx, fy, fz = solution.forces[6 + 6 * foot : 12 + 6 * foot]
        slack.append(
            {
                "cop_across": COP_HALF_WIDTH * fz - abs(tx),  # |y_cop| <= b
                "cop_along": COP_HALF_LENGTH * fz - abs(ty),  # |x_cop| <= a
                "torsion": mt * fz - abs(tz),
                "friction": min(mu * fz - abs(fx), mu * fz - abs(fy)),
                "unilateral": fz - LIMITS.min_normal_force,
            }
        )
    for figures in slack:  # every row met (Clp's tolerance on scaled rows)
        assert min(figures.values()) > -1e-6, figures
    assert min(abs(figures[family]) for figures in slack) < 1e-6, slack


def test_scale_rows_keeps_every_rows_solution_set_and_a_zero_row():
    """Each row and its bounds divided by its largest |coefficient| (> 0),
    so the sign of a x - b is the same at any x; a zero row is kept."""
    from exo_drake.control.sbc.lp import scale_rows

    rng = np.random.default_rng(4)
    rows = rng.normal(size=(5, 7)) * np.array([1e-6, 1.0, 1e3, 1e6, 1.0])[:, None]
    rows[4] = 0.0
    bounds = rng.normal(size=5)
    scaled, scaled_bounds = scale_rows(rows, bounds)
    np.testing.assert_allclose(np.abs(scaled[:4]).max(axis=1), 1.0, rtol=1e-15)
    np.testing.assert_array_equal(scaled[4], 0.0)
    assert scaled_bounds[4] == bounds[4]
    for x in rng.normal(size=(50, 7)) * 1e3:
        np.testing.assert_array_equal(
            np.sign(rows @ x - bounds)[:4], np.sign(scaled @ x - scaled_bounds)[:4]
        )


@pytest.mark.parametrize(
    ("limits", "accepted"),
    [
        (np.r_[TORQUE[:11], 0.0], True),  # a joint that may carry nothing
        (np.r_[TORQUE[:11], -1.0], False),
        (np.r_[TORQUE[:11], np.inf], False),
        (np.r_[TORQUE[:11], np.nan], False),
        (np.vstack([TORQUE, TORQUE]), False),  # not one limit per joint
        (np.r_[TORQUE, 100.0], False),  # 13 joints
        (np.zeros(0), False),
        (TORQUE[:8], True),  # a machine of eight leg joints
    ],
)
def test_torque_limits_are_checked_at_construction(limits, accepted):
    if accepted:
        lp = SharedBodyLP(sole=SOLE, torque_limits=limits)
        np.testing.assert_array_equal(lp.torque_limits, limits)
    else:
        with pytest.raises(ValueError, match="torque_limits"):
            SharedBodyLP(sole=SOLE, torque_limits=limits)
