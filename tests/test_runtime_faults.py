"""Run-time faults of the per-tick systems: a status and the fallback,
never an exception, never a grown or non-finite command (issue 15, item 5)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from exo_drake.control.interfoot import InterFootConfig, MakeInterFootDecomposition
from exo_drake.control.interfoot_system import InterFootStatus, InterFootTask
from exo_drake.control.sbc import SharedBodyLP
from exo_drake.control.sbc_model import ExoControllerModel
from exo_drake.control.sbc_system import SbcStatus, SharedBodyController
from exo_drake.diagrams.exoskeleton import ExoScenario, MakeExoskeletonDiagram
from exo_drake.machine.exoskeleton import ExoPlantConfig

MODEL = ExoControllerModel(ExoPlantConfig())
MACHINE = MODEL.machine
EXO = MakeExoskeletonDiagram(ExoScenario())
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


def test_a_non_finite_target_is_not_a_solution():
    lp = SharedBodyLP(sole=MACHINE.sole, torque_limits=MACHINE.torque_limits())
    target = np.zeros(6)
    target[5] = math.nan
    lp.update(
        MODEL.reaction_map(EXO.initial_positions),
        TASK.G_inv,
        target,
        np.zeros(6),
        [1, 1],
    )
    solution = lp.solve()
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
    np.testing.assert_allclose(
        held[:NA], math.exp(-0.001 / 0.2) * good[:NA], rtol=1e-12
    )


@settings(max_examples=25, deadline=None)
@given(
    held=st.lists(st.floats(-300, 300), min_size=NA, max_size=NA),
    bad=st.sampled_from([math.nan, math.inf, -math.inf]),
    where=st.sampled_from(["plant_state", "wrench", "g_inv"]),
)
def test_property_the_fallback_never_grows_the_command(held, bad, where):
    controller = _controller(decay_time=0.05)
    context = controller.CreateDefaultContext()
    values = np.zeros(NA + 40)
    values[:NA] = held
    controller.set_held_values(context, values)
    state, wrench, g_inv = STATE.copy(), np.zeros(6), TASK.G_inv.copy()
    {"plant_state": state, "wrench": wrench, "g_inv": g_inv.reshape(-1)}[where][3] = bad
    _fix(controller, context, state=state, wrench=wrench, g_inv=g_inv)
    new = _tick(controller, context)
    assert new[NA + 36] == SbcStatus.HOLD_AND_DECAY
    assert np.all(np.isfinite(new[:NA]))
    assert np.all(np.abs(new[:NA]) <= np.abs(values[:NA]))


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
    from exo_drake.analysis.fuzz import run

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
