"""SafetyMonitor against hand-computed worst cases, and full runs of the
weight-shift and walking scenarios checked against their acceptance thresholds."""

import math

import numpy as np
import pytest

from exo_drake.control.monitor import (
    MONITOR_FIGURES,
    STANCE_FORCE,
    TOUCHDOWN_S,
    SafetyMonitor,
    monitor_value,
    tilt_deg,
)
from exo_drake.control.sbc.lp import SbcLimits
from exo_drake.machine.machine import LoadMachine

#: The paper's machine's sole (models/exo_p5.yaml).
SOLE = LoadMachine().sole

LIMITS = SbcLimits()
TORQUE_LIMITS = [150.0, 200.0, 200.0, 120.0] * 2
LEVEL = [1.0, 0.0, 0.0, 0.0]


def _monitor():
    monitor = SafetyMonitor(TORQUE_LIMITS, LIMITS, period=0.001, sole=SOLE)
    context = monitor.CreateDefaultContext()
    return monitor, context


def _fix(
    monitor, context, *, tau, grf, soles, predicted=None, status=None, loaded=None
):
    monitor.GetInputPort("actuator_torques").FixValue(context, tau)
    monitor.GetInputPort("foot_contact_forces_W").FixValue(context, grf)
    for side, pose in zip(("left", "right"), soles, strict=True):
        monitor.GetInputPort(f"sole_pose_{side}_W").FixValue(context, pose)
    if predicted is not None:
        monitor.GetInputPort("sbc_predicted_reaction_forces").FixValue(
            context, predicted
        )
        monitor.GetInputPort("sbc_status").FixValue(context, [status])
        monitor.GetInputPort("loaded_feet").FixValue(context, loaded)


def _tick(monitor, context):
    state = monitor.EvalUniquePeriodicDiscreteUpdate(context)
    context.SetDiscreteState(state.get_vector().CopyToVector())
    return monitor_value(monitor.get_output_port().Eval(context))


def test_torque_ratio_slip_and_tilt_are_running_maxima():
    monitor, context = _monitor()
    loaded = [0, 0, 500.0, 0, 0, 500.0]
    half = [75.0, -100.0, 0, 0, 0, 0, 0, 60.0]  # 0.5 of the limits
    _fix(
        monitor,
        context,
        tau=half,
        grf=loaded,
        soles=[LEVEL + [0.0, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]],
    )
    assert _tick(monitor, context)["torque_limit_ratio"] == pytest.approx(
        0.5, abs=1e-12
    )
    # A touchdown tilt (the first TOUCHDOWN_S of a stance) is not tipping.
    angle = np.radians(2.0)
    tilted = [np.cos(angle / 2), np.sin(angle / 2), 0.0, 0.0]
    _fix(
        monitor,
        context,
        tau=half,
        grf=loaded,
        soles=[tilted + [0.0, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]],
    )
    for _ in range(int(round(TOUCHDOWN_S / 0.001)) - 1):
        assert _tick(monitor, context)["tilt_deg"] == 0.0
    # The left sole slides 0.3 mm in x and 0.4 mm in y, still tilted.
    _fix(
        monitor,
        context,
        tau=np.zeros(8),
        grf=loaded,
        soles=[tilted + [3e-4, 0.1004, 0.0], LEVEL + [0.0, -0.1, 0.0]],
    )
    figures = _tick(monitor, context)
    np.testing.assert_allclose(figures["torque_limit_ratio"], 0.5, atol=1e-12)
    np.testing.assert_allclose(figures["slip_left_m"], 5e-4, rtol=1e-9)
    np.testing.assert_allclose(figures["slip_right_m"], 0.0, atol=1e-15)
    np.testing.assert_allclose(figures["tilt_deg"], 2.0, rtol=1e-9)
    # Lifting the left foot (below STANCE_FORCE) and setting it down 1 cm
    # away re-anchors it: a step is not slip.
    for left_force in (0.5 * STANCE_FORCE, 500.0):
        _fix(
            monitor,
            context,
            tau=np.zeros(8),
            grf=[0, 0, left_force, 0, 0, 500.0],
            soles=[LEVEL + [0.01, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]],
        )
        figures = _tick(monitor, context)
    np.testing.assert_allclose(figures["slip_left_m"], 5e-4, rtol=1e-9)


def test_each_foot_is_followed_on_its_own_and_a_step_re_anchors_it():
    """The left foot in the air does not stop the right one being checked;
    the right foot's slip is its own figure, not another's; the left foot,
    set down again, slips from where it landed; and the right foot tips
    while the left is inside its touchdown window."""
    monitor, context = _monitor()
    left, right = LEVEL + [0.0, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]
    _, args = _standing_with_left_friction(80.0)  # a 20 N contact excess
    _fix(monitor, context, status=0, loaded=[1.0, 1.0], **args)
    _tick(monitor, context)
    assert _tick(monitor, context)["contact_violation_N"] == pytest.approx(20.0)
    # The left foot lifted; the right one slides 1 mm.
    air = [0, 0, 0.5 * STANCE_FORCE, 0, 0, 500.0]
    _fix(monitor, context, tau=np.zeros(8), grf=air, soles=[left, right])
    for _ in range(int(round(TOUCHDOWN_S / 0.001)) + 2):  # past its touchdown
        _tick(monitor, context)
    slid = LEVEL + [1e-3, -0.1, 0.0]
    _fix(monitor, context, tau=np.zeros(8), grf=air, soles=[left, slid])
    figures = _tick(monitor, context)
    np.testing.assert_allclose(figures["slip_right_m"], 1e-3, rtol=1e-9)
    np.testing.assert_allclose(figures["slip_left_m"], 0.0, atol=0)
    # The left foot lands 5 cm ahead, then slides 2 mm from there; the
    # right one tilts 3 deg meanwhile (the left in its touchdown window).
    angle = np.radians(3.0)
    tilted = [np.cos(angle / 2), np.sin(angle / 2), 0.0, 0.0] + [1e-3, -0.1, 0.0]
    both = [0, 0, 500.0, 0, 0, 500.0]

    def both_down(left_x):
        soles = [LEVEL + [left_x, 0.1, 0.0], tilted]
        _fix(monitor, context, tau=np.zeros(8), grf=both, soles=soles)
        return _tick(monitor, context)

    figures = both_down(0.05)
    np.testing.assert_allclose(figures["tilt_deg"], 3.0, rtol=1e-9)
    figures = both_down(0.052)
    np.testing.assert_allclose(figures["slip_left_m"], 2e-3, rtol=1e-9)
    np.testing.assert_allclose(figures["slip_right_m"], 1e-3, rtol=1e-9)


def test_the_monitor_ticks_from_time_zero():
    """Its periodic update starts at t = 0: the first ticks are checked."""
    from pydrake.systems.framework import DiagramBuilder

    monitor, _ = _monitor()
    builder = DiagramBuilder()
    builder.AddSystem(monitor)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    inner = monitor.GetMyMutableContextFromRoot(context)
    _, args = _standing_with_left_friction(0.0)
    _fix(monitor, inner, status=1, loaded=[1.0, 1.0], **args)  # relaxed: counted
    from pydrake.systems.analysis import Simulator

    Simulator(diagram, context).AdvanceTo(0.0095)
    figures = monitor_value(monitor.GetOutputPort("worst_case").Eval(inner))
    assert figures["relaxed_ticks"] == 10.0  # t = 0, 1, ..., 9 ms


def test_the_tilt_of_a_quaternion_just_past_unit_norm_is_180_deg_not_nan():
    # qx^2 + qy^2 a rounding error past 1: cos(tilt) is clipped to -1.
    assert tilt_deg(1.0 + 1e-12, 0.0) == pytest.approx(180.0, abs=1e-9)


def test_a_small_positive_torque_limit_is_accepted():
    # exo_p5_unpowered's 1 mN m (the fault campaign's infeasible LP).
    monitor = SafetyMonitor([0.001] * 8, LIMITS, 0.001, sole=SOLE)
    context = monitor.CreateDefaultContext()
    _fix(
        monitor,
        context,
        tau=[0.0005] * 8,
        grf=[0] * 6,
        soles=[LEVEL + [0.0, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]],
    )
    ratio = _tick(monitor, context)["torque_limit_ratio"]
    assert ratio == pytest.approx(0.5, abs=1e-12)


def _standing_with_left_friction(fx):
    """(predicted reactions, _fix arguments): both soles level and loaded
    (fz = 100 N predicted), the left one with a friction force fx, N."""
    predicted = np.zeros(18)
    predicted[6:12] = [0, 0, 0, fx, 0, 100.0]
    predicted[12:18] = [0, 0, 0, 0, 0, 100.0]
    args = dict(
        tau=np.zeros(8),
        grf=[0, 0, 500.0, 0, 0, 500.0],
        soles=[LEVEL + [0.0, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]],
        predicted=predicted,
    )
    return predicted, args


def test_contact_excess_is_checked_on_loaded_feet_of_optimal_ticks_one_tick_late():
    monitor, context = _monitor()
    # Left sole: fz = 100 N, fx = 70 N > mu fz = 60 N: the friction row
    # (mu fz - fx >= 0) scaled by its largest coefficient (1) gives 10 N.
    predicted, args = _standing_with_left_friction(70.0)
    # The predictions answer the previous tick's loaded set: first tick,
    # none was loaded, so nothing is checked yet.
    _fix(monitor, context, status=0, loaded=[1.0, 1.0], **args)
    assert _tick(monitor, context)["contact_violation_N"] == 0.0
    figures = _tick(monitor, context)
    np.testing.assert_allclose(figures["contact_violation_N"], 10.0, rtol=1e-12)
    # A relaxed tick (no contact rows by design) is counted, not checked.
    predicted[6:12] = [0, 0, 0, 90.0, 0, 100.0]
    _fix(monitor, context, status=1, loaded=[1.0, 1.0], **args)
    figures = _tick(monitor, context)
    np.testing.assert_allclose(figures["contact_violation_N"], 10.0, rtol=1e-12)
    assert figures["relaxed_ticks"] == 1.0
    # An unloaded foot's prediction is not held to the contact limits (the
    # left foot unloaded on a relaxed tick, then an optimal one).
    _fix(monitor, context, status=1, loaded=[0.0, 1.0], **args)
    _tick(monitor, context)
    _fix(monitor, context, status=0, loaded=[0.0, 1.0], **args)
    figures = _tick(monitor, context)
    np.testing.assert_allclose(figures["contact_violation_N"], 10.0, rtol=1e-12)
    assert list(figures) == list(MONITOR_FIGURES)


def test_a_weighted_fallback_tick_is_held_to_the_contact_limits():
    """SbcStatus.WEIGHTED_FALLBACK (a lexicographic level failed) commands
    the weighted LP's optimum, contact rows included: checked as OPTIMAL,
    counted neither as relaxed nor as held."""
    monitor, context = _monitor()
    _, args = _standing_with_left_friction(80.0)  # 20 N over mu fz = 60 N
    _fix(monitor, context, status=3, loaded=[1.0, 1.0], **args)
    _tick(monitor, context)
    figures = _tick(monitor, context)
    np.testing.assert_allclose(figures["contact_violation_N"], 20.0, rtol=1e-12)
    assert figures["relaxed_ticks"] == 0.0 and figures["hold_ticks"] == 0.0


def test_bad_torque_limits_are_refused():
    with pytest.raises(ValueError, match="torque_limits"):
        SafetyMonitor([0.0] * 8, LIMITS, 0.001, sole=SOLE)


def _run(name, data=None):
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    scenario = LoadScenario(f"{name}.yaml", data=data)
    scenario.simulation.meshcat_replay = False
    log, _ = SimulateScenario(scenario)
    return log, scenario


@pytest.mark.slow
def test_fast_weight_shift_meets_the_share_thresholds_at_every_tick_conservatively():
    """With the conservative contact model. With the default (the operator's
    weight counted) the unloaded plate hovers ~1 mm after the 0.2 s shift and
    its touchdown at 3.77 s shows as one 10 ms sample at share 0.196:
    `exo-drake reproduce` reports that row FAIL."""
    from exo_drake.analysis.paper.reproduce import per_tick_figures
    from exo_drake.analysis.paper.weight_shift import share_checks

    log, scenario = _run(
        "weight_shift_fast", "{controller: {limits: {count_operator_weight: false}}}"
    )
    windows = share_checks(log, scenario)
    assert len(windows) == 3  # even, left, right
    for window in windows:
        assert window.max_share_error <= 0.1, window
        if window.unloaded_fraction is not None:
            assert window.unloaded_fraction < 0.02, window
    assert [w.unloaded_fraction is None for w in windows] == [True, False, False]
    figures = per_tick_figures(log)
    assert figures["passed"], figures
    assert np.all(log["sbc_status"] == 0)


@pytest.mark.slow
def test_walk_advances_without_a_fall_or_a_limit_violation():
    from exo_drake.analysis.paper.reproduce import _locomotion_rows, per_tick_figures

    log, scenario = _run("walk")
    rows = _locomotion_rows("walk", log, scenario)
    assert [row[4] for row in rows] == [True, True], rows
    np.testing.assert_allclose(log["hip_x"][-1] - log["hip_x"][0], 0.45, atol=0.03)
    for side in ("left", "right"):  # each foot ends 0.45 m ahead
        moved = log[f"sole_{side}_x"][-1] - log[f"sole_{side}_x"][0]
        np.testing.assert_allclose(moved, 0.45, atol=0.02)
    assert per_tick_figures(log)["passed"]


def _point_force_wrench(x, y, fz):
    """[tx ty tz fx fy fz] of a normal force fz at (x, y) of the sole frame:
    tau = r x F = (y fz, -x fz, 0)."""
    return [y * fz, -x * fz, 0.0, 0.0, 0.0, fz]


@pytest.mark.parametrize(
    ("x", "y", "outside"),
    [
        (0.0, 0.0, False),
        (0.11 - 1e-4, 0.045 - 1e-4, False),  # inside the COP rectangle's corner
        (0.0, 0.045 + 1e-3, True),  # across: past the half width less margin
        (0.0, -0.045 - 1e-3, True),
        (0.11 + 1e-3, 0.0, True),  # along: past the half length less margin
        (0.0, 0.08, True),  # within the sole's length, outside its width
    ],
)
def test_the_monitor_flags_a_predicted_cop_outside_the_rectangle(x, y, outside):
    """The COP rectangle is exo_p5's 0.13 x 0.055 m half sole less the
    default 20 / 10 mm margins: 0.11 x 0.045 m. A normal force of 200 N at
    (x, y) on the left sole, predicted at an OPTIMAL tick on a loaded foot."""
    monitor, context = _monitor()
    predicted = np.zeros(18)
    predicted[6:12] = _point_force_wrench(x, y, 200.0)
    predicted[12:18] = _point_force_wrench(0.0, 0.0, 200.0)
    _fix(
        monitor,
        context,
        tau=[0.0] * 8,
        grf=[0, 0, 200.0, 0, 0, 200.0],
        soles=[LEVEL + [0.0, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]],
        predicted=predicted,
        status=0.0,
        loaded=[1.0, 1.0],
    )
    _tick(monitor, context)  # the loaded flags are one tick old
    violation = _tick(monitor, context)["contact_violation_N"]
    if outside:
        # A row's excess, in force units (rows scaled by their largest
        # coefficient, 1 here): 200 N x the COP's distance past the edge.
        excess = 200.0 * max(abs(y) - 0.045, abs(x) - 0.11)
        np.testing.assert_allclose(violation, excess, rtol=1e-9)
    else:
        assert violation <= 0.0


def test_fallback_ticks_are_counted_one_each():
    monitor, context = _monitor()
    _, args = _standing_with_left_friction(0.0)
    for status in (1, 1, 2, 2, 2, 4, 0):  # relaxed x2, held x3, gravity comp
        _fix(monitor, context, status=status, loaded=[1.0, 1.0], **args)
        figures = _tick(monitor, context)
    assert (figures["relaxed_ticks"], figures["hold_ticks"]) == (2.0, 3.0)


def test_the_right_foot_is_checked_when_the_left_is_unloaded():
    monitor, context = _monitor()
    predicted, args = _standing_with_left_friction(0.0)
    predicted[12:18] = [0, 0, 0, 75.0, 0, 100.0]  # right: 15 N over mu fz
    _fix(monitor, context, status=0, loaded=[0.0, 1.0], **args)
    _tick(monitor, context)
    figures = _tick(monitor, context)
    np.testing.assert_allclose(figures["contact_violation_N"], 15.0, rtol=1e-12)


@pytest.mark.parametrize(
    ("plate_load", "shared", "excess"),
    [(300.0, True, 0.0), (300.0, False, 20.0), (np.nan, True, 20.0)],
)
def test_the_operators_wrench_counts_only_with_the_whole_load_model(
    plate_load, shared, excess
):
    """The prediction 80 N of friction on 100 N: 20 N over mu fz. With
    count_operator_weight the operator's 300 N on the plate is added (the
    LP's rows), and the row holds; without it the operator's port is
    ignored; and an insole NaN counts as no operator load, as in the SBC
    (whose rows carry none then), not as a NaN that vanishes from the max."""
    operator = np.zeros(12)
    operator[5] = plate_load  # the left plate's normal force
    monitor = SafetyMonitor(
        TORQUE_LIMITS,
        SbcLimits(count_operator_weight=shared),
        period=0.001,
        sole=SOLE,
    )
    context = monitor.CreateDefaultContext()
    _, args = _standing_with_left_friction(80.0)
    _fix(monitor, context, status=0, loaded=[1.0, 1.0], **args)
    monitor.GetInputPort("operator_foot_wrenches").FixValue(context, operator)
    _tick(monitor, context)
    figures = _tick(monitor, context)
    assert figures["contact_violation_N"] == pytest.approx(excess, abs=1e-12)


@pytest.mark.parametrize(
    ("qx", "qy", "expected"),
    [
        # About the axis (1, 1, 0)/sqrt(2) by 30 deg: qx = qy = sin(15)/sqrt(2).
        (
            math.sin(math.radians(15)) / math.sqrt(2),
            math.sin(math.radians(15)) / math.sqrt(2),
            30.0,
        ),
        (0.0, math.sin(math.radians(20)), 40.0),  # about y by 40 deg
        (1.0, 0.0, 180.0),  # upside down (cos clipped at -1)
        (0.0, 0.0, 0.0),
    ],
)
def test_tilt_is_the_angle_between_the_z_axes(qx, qy, expected):
    np.testing.assert_allclose(tilt_deg(qx, qy), expected, atol=1e-9)


def test_a_yawed_sole_is_not_tilted_and_the_right_foots_slip_is_its_own():
    monitor, context = _monitor()
    yaw = [math.cos(0.2), 0.0, 0.0, math.sin(0.2)]  # 0.4 rad about z
    soles = [yaw + [0.0, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]]
    grf = [0, 0, 500.0, 0, 0, 500.0]
    for _ in range(int(round(TOUCHDOWN_S / 0.001)) + 2):
        _fix(monitor, context, tau=np.zeros(8), grf=grf, soles=soles)
        figures = _tick(monitor, context)
    soles[1] = LEVEL + [4e-4, -0.1003, 0.0]  # the right sole slides 0.5 mm
    _fix(monitor, context, tau=np.zeros(8), grf=grf, soles=soles)
    figures = _tick(monitor, context)
    assert figures["tilt_deg"] == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(figures["slip_right_m"], 5e-4, rtol=1e-9)
    assert figures["slip_left_m"] == 0.0


def test_a_foot_at_exactly_the_stance_force_is_not_in_stance():
    monitor, context = _monitor()
    soles = [LEVEL + [0.0, 0.1, 0.0], LEVEL + [0.0, -0.1, 0.0]]
    grf = [0, 0, STANCE_FORCE, 0, 0, 500.0]
    _fix(monitor, context, tau=np.zeros(8), grf=grf, soles=soles)
    _tick(monitor, context)
    soles[0] = LEVEL + [0.01, 0.1, 0.0]  # moves 10 mm: not slip, not in stance
    _fix(monitor, context, tau=np.zeros(8), grf=grf, soles=soles)
    assert _tick(monitor, context)["slip_left_m"] == 0.0
