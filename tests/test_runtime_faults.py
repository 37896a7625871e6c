"""Run-time faults of the per-tick systems: a status and the fallback,
never an exception, never a grown or non-finite command (issue 15, item 5)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_drake.control.interfoot import InterFootConfig, MakeInterFootDecomposition
from exo_drake.control.interfoot_system import InterFootStatus, InterFootTask
from exo_drake.control.sbc.lp import SharedBodyLP
from exo_drake.control.sbc.model import ExoControllerModel
from exo_drake.control.sbc.system import SbcStatus, SharedBodyController
from exo_drake.diagrams.exo_scenario import ExoScenario
from exo_drake.diagrams.exo_station import MakeExoStation
from exo_drake.machine.exoskeleton import ExoPlantConfig

MODEL = ExoControllerModel(ExoPlantConfig())
MACHINE = MODEL.machine
EXO = MakeExoStation(ExoScenario())
PLANT = EXO.plant
STATE = np.concatenate([EXO.initial_positions, np.zeros(PLANT.num_velocities())])
POSES = MODEL.sole_poses(EXO.initial_positions)
TASK = MakeInterFootDecomposition(*POSES, 0.5, 0.5, InterFootConfig())
NA = len(MACHINE.actuated)


def _controller(**kw):
    return SharedBodyController(
        PLANT, plant_config=ExoPlantConfig(), sole=MACHINE.sole, **kw
    )


def _fix(controller, context, *, state=STATE, wrench=None, g_inv=None):
    for name, value in (
        ("plant_state", state),
        ("desired_task_wrench", np.zeros(6) if wrench is None else wrench),
        ("foot_force_to_task_map", (TASK.G_inv if g_inv is None else g_inv).ravel()),
        ("dead_zone_widths", np.zeros(6)),
        ("loaded_feet", [1.0, 1.0]),
    ):
        controller.GetInputPort(name).FixValue(context, value)


def _tick(controller, context):
    values = controller.EvalUniquePeriodicDiscreteUpdate(context)
    return controller.held_values(values)


@pytest.mark.parametrize("decay_time", [0.0, -0.1, math.nan, math.inf])
def test_a_decay_time_that_would_not_decay_is_refused(decay_time):
    with pytest.raises(ValueError, match="decay_time"):
        _controller(decay_time=decay_time)


def _standing_lp(target):
    """The LP of the standing machine, both feet loaded, no dead zone."""
    lp = SharedBodyLP(sole=MACHINE.sole, torque_limits=MACHINE.torque_limits())
    lp.update(
        MODEL.reaction_map(EXO.initial_positions),
        TASK.G_inv,
        target,
        np.zeros(6),
        [1, 1],
    )
    return lp


def test_a_non_finite_target_is_not_a_solution():
    target = np.zeros(6)
    target[5] = math.nan
    solution = _standing_lp(target).solve()
    assert not solution.success and np.all(solution.tau == 0.0)


def test_a_singular_task_map_holds_instead_of_raising():
    controller = _controller()
    context = controller.CreateDefaultContext()
    _fix(controller, context)
    good = _tick(controller, context)
    assert good[NA + 36] == SbcStatus.OPTIMAL
    controller.set_held_values(context, good)
    _fix(controller, context, g_inv=np.zeros((12, 12)))  # finite, singular
    held = _tick(controller, context)
    assert held[NA + 36] == SbcStatus.HOLD_AND_DECAY
    target = good[NA + 40 : 2 * NA + 40]  # the last good tick's gravity compensation
    np.testing.assert_allclose(
        held[:NA], target + math.exp(-0.001 / 0.2) * (good[:NA] - target), rtol=1e-12
    )


def test_a_lost_task_wrench_alone_runs_gravity_compensation():
    """fallback "gravity_compensation": the LP of the amplification target 0
    (status GRAVITY_COMPENSATION), the same command as a tick given a zero
    task wrench; "decay_to_zero" holds instead."""
    reference = _controller()
    context = reference.CreateDefaultContext()
    _fix(reference, context)
    zero_target = _tick(reference, context)
    for fallback, status in (
        ("gravity_compensation", SbcStatus.GRAVITY_COMPENSATION),
        ("decay_to_zero", SbcStatus.HOLD_AND_DECAY),
    ):
        controller = _controller(fallback=fallback)
        context = controller.CreateDefaultContext()
        _fix(controller, context, wrench=np.full(6, math.nan))
        new = _tick(controller, context)
        assert new[NA + 36] == status
        if status == SbcStatus.GRAVITY_COMPENSATION:
            np.testing.assert_array_equal(new[:NA], zero_target[:NA])
        else:
            np.testing.assert_array_equal(new[:NA], 0.0)  # held zero, decayed


def test_gravity_compensation_torques_zero_the_backpack_force():
    """Through eq. 43 (SharedBodyLP.evaluate, the reaction map, not the LP's
    maps): the fallback target's torques give f_a = 0 and keep the
    solution's inter-foot errors."""
    target = np.array([0.0, 15.0, 0.0, 25.0, 0.0, 60.0])
    lp = _standing_lp(target)
    solution = lp.solve()
    assert solution.success
    np.testing.assert_allclose(solution.forces[:6], target, atol=1e-6)
    tau = lp.gravity_compensation_torques(solution)
    assert np.all(np.abs(tau) < MACHINE.torque_limits())  # not clipped here
    forces, errors = lp.evaluate(tau)
    np.testing.assert_allclose(forces[:6], 0.0, atol=1e-6)
    np.testing.assert_allclose(errors[:6], solution.errors[:6], atol=1e-6)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    held=st.lists(st.floats(-300, 300), min_size=NA, max_size=NA),
    target=st.lists(st.floats(-300, 300), min_size=NA, max_size=NA),
    bad=st.sampled_from([math.nan, math.inf, -math.inf]),
    where=st.sampled_from(["plant_state", "wrench", "g_inv"]),
    fallback=st.sampled_from(["gravity_compensation", "decay_to_zero"]),
)
def test_property_the_fallback_never_overshoots(held, target, bad, where, fallback):
    """A hold moves each entry from the last command toward the fallback
    target and never past it (decay_to_zero: never grows the command)."""
    controller = _controller(decay_time=0.05, fallback=fallback)
    context = controller.CreateDefaultContext()
    values = controller.held_values(context.get_discrete_state())  # the defaults
    values[:NA] = held
    values[NA + 40 : 2 * NA + 40] = (
        target if fallback == "gravity_compensation" else 0.0
    )
    controller.set_held_values(context, values)
    state, wrench, g_inv = STATE.copy(), np.zeros(6), TASK.G_inv.copy()
    {"plant_state": state, "wrench": wrench, "g_inv": g_inv.reshape(-1)}[where][3] = bad
    _fix(controller, context, state=state, wrench=wrench, g_inv=g_inv)
    new = _tick(controller, context)
    assert np.all(np.isfinite(new[:NA]))
    if where == "wrench" and fallback == "gravity_compensation":
        assert new[NA + 36] == SbcStatus.GRAVITY_COMPENSATION
        limits = MACHINE.torque_limits()[MACHINE.actuated_indices()]
        assert np.all(np.abs(new[:NA]) <= limits)
        return
    assert new[NA + 36] == SbcStatus.HOLD_AND_DECAY
    last, goal = values[:NA], values[NA + 40 : 2 * NA + 40]
    assert np.all(new[:NA] >= np.minimum(last, goal))
    assert np.all(new[:NA] <= np.maximum(last, goal))
    if fallback == "decay_to_zero":
        assert np.all(np.abs(new[:NA]) <= np.abs(last))


@pytest.mark.parametrize(
    ("quaternion", "status"),
    [
        ([0.0, 0.0, 0.0, 0.0], InterFootStatus.DEGENERATE_INPUT),
        ([5.0, 0.0, 0.0, 0.0], InterFootStatus.DEGENERATE_INPUT),
        ([math.nan, 0.0, 0.0, 0.0], InterFootStatus.NON_FINITE_INPUT),
    ],
)
def test_a_degenerate_foot_pose_is_a_status_not_an_exception(quaternion, status):
    task = InterFootTask(MACHINE.sole)
    context = task.CreateDefaultContext()
    task.GetInputPort("pose_WF1").FixValue(context, [*quaternion, 0.0, 0.1, 0.0])
    task.GetInputPort("pose_WF2").FixValue(context, [1.0, 0, 0, 0, 0.0, -0.1, 0.0])
    task.GetInputPort("human_cop_W").FixValue(context, [0.0, 0.0, 0.0])
    assert task.GetOutputPort("status").Eval(context)[0] == status
    for name in ("foot_force_to_task_map", "dead_zone_widths", "loaded_feet"):
        assert np.all(np.isfinite(task.GetOutputPort(name).Eval(context)))


def test_a_small_fuzz_sample_raises_nothing_and_commands_stay_in_limits():
    """exo-drake fuzz's sample (its default is 10^4 inputs per system)."""
    from exo_drake.analysis.quality.fuzz import run

    results = run(samples=200, seed=3)
    assert results["interfoot_inputs"] == results["controller_inputs"] == 200
    for key in (
        "interfoot_exceptions",
        "interfoot_non_finite",
        "controller_exceptions",
        "controller_non_finite",
        "controller_above_limits",
    ):
        assert results[key] == 0, key
    assert results["controller_max_excess_Nm"] <= 1e-6
