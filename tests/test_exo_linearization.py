"""Linearizing the simulated exoskeleton loop: the difference routine
against Drake's Linearize and AutoDiff, the exoskeleton's C_H against its
inertia, the margin's verdict against the closed-loop eigenvalues, and the
LP's Jacobian on the exoskeleton loop against re-solved central differences."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Linearize

from exo_drake.diagrams.testbed_1dof import MakeTestbedDiagram, TestbedScenario
from exo_drake.frequency.exo_linearization import LINEARIZED_AXES, DiscreteSpring
from exo_drake.frequency.linearization import (
    LinearizeByDifferences,
    LinearizeDiscretePorts,
)

AXES = ("tx", "ty", "tz", "fx", "fy", "fz")


def test_differences_match_drakes_linearize_on_the_one_dof_testbed():
    testbed = MakeTestbedDiagram(TestbedScenario(), open_human_loop=True)
    context = testbed.create_context()
    ours = LinearizeByDifferences(
        testbed.diagram, context, "human_force", "position", step=1e-6
    )
    port = testbed.diagram.GetInputPort("human_force").get_index()
    output = testbed.diagram.GetOutputPort("position").get_index()
    drake = Linearize(
        testbed.diagram, context, input_port_index=port, output_port_index=output
    )
    assert ours.dt == 0 and ours.nstates == drake.A().shape[0]
    for mine, theirs in (
        (ours.A, drake.A()),
        (ours.B, drake.B()),
        (ours.C, drake.C()),
        (ours.D, drake.D()),
    ):
        scale = max(1.0, np.abs(theirs).max())
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-6 * scale)


def _held_exoskeleton():
    """The exoskeleton on its feet held by the operator's springs, zero
    torque: plant (SAP contact) + pose error + spring + wrench map, all
    AutoDiff-convertible, two discrete groups."""
    from exo_drake.diagrams.exo_scenario import ExoScenario
    from exo_drake.human.operator import (
        BackpackPoseError,
        BackpackWrenchToGeneralizedForce,
    )
    from exo_drake.human.stiffness import HumanSpring
    from exo_drake.machine.exoskeleton import AddExoskeleton

    scenario = ExoScenario()
    scenario.plant.multibody.use_sampled_output_ports = False
    builder = DiagramBuilder()
    exo = AddExoskeleton(builder, scenario.plant)
    plant = exo.plant
    q0 = exo.standing_positions(0.2, plant.CreateDefaultContext())
    base = exo.base_joint()
    pose = q0[base.position_start() : base.position_start() + 7]
    nx, nv = plant.num_multibody_states(), plant.num_velocities()
    error = builder.AddSystem(BackpackPoseError(nx, base.position_start()))
    spring = builder.AddSystem(HumanSpring(scenario.backpack_springs(), period=1e-3))
    wrench = builder.AddSystem(
        BackpackWrenchToGeneralizedForce(
            nx, nv, base.position_start(), base.velocity_start()
        )
    )
    builder.Connect(plant.get_state_output_port(), error.get_input_port(0))
    builder.ExportInput(error.get_input_port(1), "pelvis_reference_W")
    builder.ExportInput(spring.get_input_port(0), "human_equilibrium")
    builder.Connect(error.get_output_port(), spring.get_input_port(1))
    builder.Connect(plant.get_state_output_port(), wrench.get_input_port(0))
    builder.Connect(spring.get_output_port(), wrench.get_input_port(1))
    builder.Connect(
        wrench.get_output_port(), plant.get_applied_generalized_force_input_port()
    )
    builder.ExportInput(plant.get_actuation_input_port(), "actuation")
    builder.ExportOutput(error.get_output_port(), "pose_error")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(context), q0)
    diagram.GetInputPort("pelvis_reference_W").FixValue(context, pose)
    diagram.GetInputPort("human_equilibrium").FixValue(context, np.zeros(6))
    diagram.GetInputPort("actuation").FixValue(context, np.zeros(8))
    Simulator(diagram, context).AdvanceTo(1.0)
    return diagram, context


@pytest.mark.slow
def test_differences_through_sap_contact_match_autodiff():
    diagram, context = _held_exoskeleton()
    ours = LinearizeByDifferences(diagram, context, "actuation", "pose_error")
    ad = LinearizeDiscretePorts(diagram, context, "actuation", "pose_error")
    # AutoDiff runs in the full quaternion coordinates, the differences on
    # the quaternion's tangent space: x = T z, z = T+ x.
    from exo_drake.frequency.linearization import _StepMap

    T, T_plus = _StepMap(diagram, context, ()).tangent()
    assert ad.nstates - ours.nstates == 1  # the norm direction dropped
    for mine, theirs in (
        (ours.A, T_plus @ ad.A @ T),
        (ours.B, T_plus @ ad.B),
        (ours.C, ad.C @ T),
        (ours.D, ad.D),
    ):
        scale = max(1.0, np.abs(theirs).max())
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-7 * scale)


def test_refuses_what_it_cannot_linearize():
    testbed = MakeTestbedDiagram(TestbedScenario(), open_human_loop=True)
    context = testbed.create_context()
    for nope in (["nope"], [("nope", 0)]):
        with pytest.raises(ValueError, match="no subsystem state"):
            LinearizeByDifferences(
                testbed.diagram, context, "human_force", "position", exclude=nope
            )
    names = [s.get_name() for s in testbed.diagram.GetSystems()]
    feeding = [n for n in names if "amplification" in n]
    with pytest.raises(ValueError, match="feed the kept states"):
        LinearizeByDifferences(
            testbed.diagram, context, "human_force", "position", exclude=feeding
        )


@pytest.mark.slow
def test_only_the_controllers_logged_groups_are_observers(standing_linearizer):
    """The SBC's held command feeds the plant: excluding its group is refused;
    its predictions and diagnostics (logged only), its fallback target and
    LP basis (a warm start), and the monitor are left out."""
    from exo_drake.diagrams.exo_station import MakeExoStation
    from exo_drake.frequency.exo_linearization import observer_states

    exo = standing_linearizer.exo
    sbc = exo.controller
    controller_groups = [
        ("shared_body_controller", sbc.prediction_state_group),
        ("shared_body_controller", sbc.diagnostics_state_group),
        ("shared_body_controller", sbc.fallback_state_group),
        ("shared_body_controller", sbc.basis_state_group),
    ]
    # The linearizer's loop has no monitor; a simulated diagram has one.
    assert not exo.diagram.HasSubsystemNamed("safety_monitor")
    assert observer_states(exo) == controller_groups
    monitored = MakeExoStation(standing_linearizer.scenario)
    assert observer_states(monitored) == ["safety_monitor", *controller_groups]
    context = standing_linearizer.context
    with pytest.raises(ValueError, match="feed the kept states"):
        LinearizeByDifferences(
            exo.diagram,
            context,
            "operator_wrench_perturbation_H",
            "backpack_pose_error_H",
            exclude=[("shared_body_controller", sbc.command_state_group)],
        )


@pytest.mark.slow
def test_exoskeleton_compliance_tends_to_its_task_space_inertia(standing_linearizer):
    from exo_drake.frequency.tuning import task_space_inertia

    lin = standing_linearizer.linearize(0.8)
    scenario = standing_linearizer.scenario
    Lam_inv = np.linalg.inv(task_space_inertia(scenario.plant, scenario.knee_bend()))
    w = 150.0  # above the amplification band and the springs' corners
    for axis in LINEARIZED_AXES:
        i = AXES.index(axis)
        C = lin.compliance_response(axis, [w])[0]
        np.testing.assert_allclose(abs(C) * w**2, Lam_inv[i, i], rtol=0.15)
        # the fast modal response is the state-space compliance itself
        direct = complex(np.squeeze(lin.compliance(axis)(np.exp(1j * w * 1e-3))))
        np.testing.assert_allclose(C, direct, rtol=1e-8)


@pytest.mark.slow
def test_linearized_limit_with_all_three_axes_is_the_simulated_onset(
    standing_linearizer,
):
    """VI-D.4 variant standing, ty fx fz amplified: the bandwidth at which a
    closed-loop mode of >= 1 rad/s starts to grow lies in the simulated
    onset bracket [2.709, 2.828] rad/s (onset --protocol step,
    measured once: 18 trials of 11 s), oscillating near 10.9 rad/s."""
    from exo_drake.diagrams.linearized_limits import load_records

    lin = standing_linearizer
    bandwidth, _ = lin.max_stable_bandwidth(0.5, lin.ceiling)
    assert 2.709 <= bandwidth <= 2.828, bandwidth
    # The limit on record for this loop (diagrams/records, docs/command-line.md's 2.75
    # rad/s, and the load-time warning's) is this one, within the bisection's
    # 1 %.
    record = next(r for r in load_records() if r.scenario == "vi_d4_shared_slow.yaml")
    np.testing.assert_allclose(record.limits["ty_fx_fz"], bandwidth, rtol=0.01)
    assert lin.linearize(0.98 * bandwidth).growth_rate(1.0) < 0.0
    poles = lin.linearize(1.02 * bandwidth).poles_s()
    growing = poles[(poles.real > 0.0) & (np.abs(poles.imag) >= 1.0)]
    assert growing.size > 0
    np.testing.assert_allclose(np.abs(growing.imag), 10.9, atol=1.5)


@pytest.mark.slow
def test_margin_sign_agrees_with_the_closed_loop_eigenvalues(standing_linearizer):
    """Against the simulated (realized) spring, whose loop the eigenvalues
    are of: stable (no pole grows outside the slow disk, 0.1 rad/s) exactly
    when every axis's margin is positive, C_H's own unstable poles counted
    by the margin's encirclement count."""
    verdicts = []
    for bandwidth in (1.2, 2.2, 2.6, 2.9, 3.4, 4.5):
        lin = standing_linearizer.linearize(bandwidth)
        stable = lin.stable
        assert stable == (lin.growth_rate(min_frequency=1.0) <= 0.0)
        for axis in LINEARIZED_AXES:
            spring = DiscreteSpring(lin.springs[AXES.index(axis)])
            margin = lin.margin(axis, spring).margin_deg
            verdicts.append((bandwidth, axis, margin, stable))
    for bandwidth in {v[0] for v in verdicts}:
        rows = [v for v in verdicts if v[0] == bandwidth]
        stable = rows[0][3]
        assert stable == all(m > 0 for _, _, m, _ in rows), rows
    assert {v[3] for v in verdicts} == {True, False}  # both kinds sampled


@pytest.mark.slow
def test_lp_jacobian_on_the_exoskeleton_loop_matches_re_solved_differences(
    standing_linearizer,
):
    """At the settled loop's own LP inputs: the AutoDiff tick's derivatives
    (the optimal basis held) against central differences of LPs solved
    afresh, for steps that stay on the basis's linear piece (the quotients
    of two step sizes agree)."""
    from pydrake.autodiffutils import ExtractGradient, InitializeAutoDiff

    sbc = standing_linearizer.exo.controller
    root = standing_linearizer.context
    context = sbc.GetMyContextFromRoot(root)
    names = [sbc.get_input_port(i).get_name() for i in range(sbc.num_input_ports())]
    inputs = {n: sbc.GetInputPort(n).Eval(context).copy() for n in names}
    state = sbc.held_values(context.get_discrete_state())

    def tick(values):
        local = sbc.CreateDefaultContext()
        sbc.set_held_values(local, state)
        for name, value in values.items():
            sbc.GetInputPort(name).FixValue(local, value)
        return sbc.held_values(sbc.EvalUniquePeriodicDiscreteUpdate(local))[:8]

    seeds = [("desired_task_wrench", 1), ("desired_task_wrench", 5)]
    seeds += [("plant_state", k) for k in (9, 12, 16)]  # leg joint angles
    ad = sbc.ToAutoDiffXd()
    ad_context = ad.CreateDefaultContext()
    ad.set_held_values(
        ad_context,
        InitializeAutoDiff(state, np.zeros((state.size, len(seeds)))).ravel(),
    )
    for name, value in inputs.items():
        derivative = np.zeros((value.size, len(seeds)))
        for j, (seed_name, k) in enumerate(seeds):
            if seed_name == name:
                derivative[k, j] = 1.0
        ad.GetInputPort(name).FixValue(
            ad_context, InitializeAutoDiff(value, derivative)
        )
    gradient = ExtractGradient(
        ad.held_values(ad.EvalUniquePeriodicDiscreteUpdate(ad_context))
    )
    assert np.abs(gradient[:8]).max() > 0.0
    for j, (name, k) in enumerate(seeds):
        quotients = []
        for h in (1e-5, 1e-6):
            plus = {n: v.copy() for n, v in inputs.items()}
            minus = {n: v.copy() for n, v in inputs.items()}
            plus[name][k] += h
            minus[name][k] -= h
            quotients.append((tick(plus) - tick(minus)) / (2 * h))
        scale = max(1.0, np.abs(quotients[0]).max())
        np.testing.assert_allclose(quotients[0], quotients[1], atol=1e-6 * scale)
        np.testing.assert_allclose(gradient[:8, j], quotients[1], atol=1e-5 * scale)


class _Kinked(LeafSystem):
    """x+ = 0.5 x + 0.3 max(0, x - kink) + u; y = x (one discrete group)."""

    def __init__(self, kink):
        super().__init__()
        self.kink = kink
        self.DeclareVectorInputPort("u", 1)
        index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(0.01, 0.0, self._update)
        self.DeclareStateOutputPort("y", index)

    def _update(self, context, state):
        x = context.get_discrete_state_vector().GetAtIndex(0)
        u = self.get_input_port().Eval(context)[0]
        state.get_mutable_vector().SetAtIndex(
            0, 0.5 * x + 0.3 * max(0.0, x - self.kink) + u
        )


def _kinked_diagram(kink):
    builder = DiagramBuilder()
    system = builder.AddNamedSystem("kinked", _Kinked(kink))
    builder.ExportInput(system.get_input_port(), "u")
    builder.ExportOutput(system.get_output_port(), "y")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("u").FixValue(context, [0.0])
    return diagram, context


def test_one_sided_check_keeps_each_column_on_one_piece():
    diagram, context = _kinked_diagram(kink=3e-6)  # a kink inside 1e-4
    plain = LinearizeByDifferences(diagram, context, "u", "y", step=1e-4)
    assert plain.A[0, 0] > 0.5 + 0.1  # straddles: (0.5 + 0.8) / 2 - ...
    piece = LinearizeByDifferences(
        diagram, context, "u", "y", step=1e-4, one_sided_tolerance=1e-3
    )
    np.testing.assert_allclose(piece.A, [[0.5]], atol=1e-12)
    assert piece.difference_steps[0] <= 3e-6 and piece.nonsmooth_columns == []
    diagram, context = _kinked_diagram(kink=0.0)  # on the kink itself
    on_kink = LinearizeByDifferences(
        diagram, context, "u", "y", step=1e-4, one_sided_tolerance=1e-3
    )
    assert on_kink.nonsmooth_columns == ["kinked/0"]


def test_the_linearized_scenario_is_loaded_with_its_overrides_and_checked():
    """linearization_overrides through the scenario loader give exactly the
    settings the linearizer checks (the operating point's keyframes survive
    the YAML round trip bit for bit); a scenario without them is refused."""
    from exo_drake.diagrams.loop_scenario import (
        linearization_overrides,
        require_linearizable,
    )
    from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides
    from exo_drake.frequency.exo_linearization import OPERATING_POINTS

    point = OPERATING_POINTS["single_support"]
    overrides = ScenarioOverrides(**linearization_overrides(point))
    good = LoadScenario("vi_d4_shared_slow.yaml", data=overrides)
    require_linearizable(good, point)
    assert good.operator.keyframes == point.keyframes
    assert not good.plant.multibody.use_sampled_output_ports
    assert good.sensors.fsr.noise_std == 0.0 and not good.controller.watchdog.enabled
    # The scenario keeps its own bandwidth: the linearizer sets its own in
    # the filter's Context parameter.
    assert (
        good.controller.bandwidth
        == LoadScenario("vi_d4_shared_slow.yaml").controller.bandwidth
    )
    with pytest.raises(ValueError, match="plant.multibody.use_sampled_output_ports"):
        require_linearizable(LoadScenario("vi_d4_shared_slow.yaml"), point)


def _filter_loop(rng, filter_dynamics, n_other=5, nu=3):
    """A loop whose last states are a filter x_f+ = A_d x_f + B_d u_f, with
    u_f = Jx x + Jw w (closed form), the rest random: its [A B]."""
    A_d, B_d = filter_dynamics
    nf = A_d.shape[0]
    n = n_other + nf
    J = rng.normal(size=(B_d.shape[1], n + nu))
    M = rng.normal(size=(n, n + nu))
    rows = np.arange(n_other, n)
    E = np.zeros((nf, n + nu))
    E[np.arange(nf), rows] = 1.0
    M[rows] = A_d @ E + B_d @ J
    import control

    states = [f"s/{k}" for k in range(n)]
    loop = control.ss(M[:, :n], M[:, n:], np.eye(n), 0.0, 0.001, states=states)
    return loop, rows


def test_filter_rows_follow_a_new_bandwidth_exactly():
    """with_filter_dynamics against the loop assembled in closed form at the
    new dynamics; an axis without state (a zero column of B_d) is allowed,
    and rows that are not the filter's are refused."""
    from exo_drake.control.amplification import AmplificationFilter, AmplificationShape
    from exo_drake.frequency.exo_linearization import with_filter_dynamics

    shape = AmplificationShape(alpha0=3.0, bandwidth=10.0, zeta=0.7)
    bank = AmplificationFilter([shape, None, shape], period=0.001)
    base, new = bank.discrete_dynamics(10.0), bank.discrete_dynamics(3.1)
    assert base[1].shape == (4, 3) and not base[1][:, 1].any()
    rng = np.random.default_rng(7)
    loop, rows = _filter_loop(rng, base)
    # The same loop, u_f the same, at the new dynamics (same seed).
    expected, _ = _filter_loop(np.random.default_rng(7), new)
    changed = with_filter_dynamics(loop, rows, base, new)
    np.testing.assert_allclose(changed.A, expected.A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(changed.B, expected.B, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(changed.C, loop.C)
    assert list(changed.state_labels) == list(loop.state_labels)
    with pytest.raises(ValueError, match="not A_d x"):
        with_filter_dynamics(loop, rows - 1, base, new)  # other states' rows


@pytest.mark.slow
def test_a_bandwidth_from_the_ceilings_differences_is_its_own(standing_linearizer):
    """linearize(b) (the loop differenced once, at the ceiling, the
    filter's rows changed to b) against linearize_directly(b) (differenced
    at b): the same model to difference accuracy, so the same poles and
    margins, at a stable and an unstable bandwidth."""
    ceiling = standing_linearizer.differenced_bandwidth  # the default
    np.testing.assert_array_equal(
        standing_linearizer.linearize(ceiling).loop.A,
        standing_linearizer.linearize_directly(ceiling).loop.A,
    )  # where it is differenced, the differences themselves
    for bandwidth in (0.8, 3.63):
        fast = standing_linearizer.linearize(bandwidth)
        direct = standing_linearizer.linearize_directly(bandwidth)
        scale = np.abs(direct.loop.A).max()
        np.testing.assert_allclose(
            fast.loop.A, direct.loop.A, rtol=0, atol=1e-8 * scale
        )
        np.testing.assert_allclose(fast.loop.B, direct.loop.B, rtol=0, atol=1e-10)
        np.testing.assert_allclose(
            fast.growth_rate(1.0), direct.growth_rate(1.0), rtol=0, atol=1e-6
        )
        for axis in LINEARIZED_AXES:
            np.testing.assert_allclose(
                fast.margin(axis).margin_deg,
                direct.margin(axis).margin_deg,
                rtol=0,
                atol=1e-4,
            )


def test_the_differenced_bandwidth_is_checked_before_the_loop_is_built():
    from exo_drake.diagrams.exo_station import MakeExoLoopLinearizer

    with pytest.raises(ValueError, match=r"differenced_bandwidth must be in \(0, "):
        MakeExoLoopLinearizer("vi_d4_shared_slow.yaml", differenced_bandwidth=20.0)


@pytest.mark.slow
def test_an_observer_changes_neither_the_settled_loop_nor_its_linearization():
    """The linearizer's loop leaves the SafetyMonitor out (it only
    observes): settled and differenced with it (excluded) instead, every
    kept state and every matrix is bitwise the same, kinks included (its
    running maxima have kinks of their own, which must not shrink a step).
    Single support: where the monitor's slip and tilt maxima are active."""
    from exo_drake.diagrams.exo_station import MakeExoStation, MakeLoopStation
    from exo_drake.diagrams.loop_scenario import LoadLoopScenario
    from exo_drake.frequency.exo_linearization import (
        ExoLoopLinearizer,
        resolve_operating_point,
    )

    def monitored(scenario, *, operating_point, **options):
        return MakeExoStation(scenario, **options)

    point = resolve_operating_point("single_support")
    scenario = LoadLoopScenario("vi_d4_shared_slow.yaml", point)
    loops = [
        ExoLoopLinearizer(scenario, point, make_diagram=make, bandwidth_ceiling=10.0)
        for make in (MakeLoopStation, monitored)
    ]
    without, with_monitor = (loop.linearize(2.0) for loop in loops)
    assert loops[1].exo.diagram.HasSubsystemNamed("safety_monitor")
    for a, b in (
        (without.loop.A, with_monitor.loop.A),
        (without.loop.B, with_monitor.loop.B),
        (without.loop.C, with_monitor.loop.C),
    ):
        np.testing.assert_array_equal(a, b)
    assert without.kinks == with_monitor.kinks


def test_the_settle_residual_is_the_oscillation_about_a_trend_and_its_growth():
    """A sine of amplitude a about a ramp (sampled every 10 ms, as the
    settle does): its peak to peak is 2a times the stiffness, the ramp (a
    creep) is taken out and reported as the drift (its change over the
    window);
    an oscillation growing e-fold over the window grows by about e^(1/2)
    from its first half to its second."""
    from exo_drake.frequency.exo_linearization import settle_residual

    t = np.linspace(0.0, 0.5, 51)
    deflection = np.zeros((t.size, 6))
    deflection[:, 1] = 5e-4 * np.sin(2 * np.pi * 5 * t) + 2e-3 * t  # ty, rad
    deflection[:, 5] = 1e-4 * np.exp(2.0 * t) * np.sin(2 * np.pi * 5 * t)  # fz, m
    stiffness = [400.0, 400.0, 300.0, 15000.0, 15000.0, 40000.0]
    r = settle_residual(deflection, stiffness)
    np.testing.assert_allclose(r.peak_to_peak[1], 2 * 400.0 * 5e-4, rtol=0.05)
    np.testing.assert_allclose(r.drift[1], 400.0 * 2e-3 * 0.5, rtol=0.1)
    assert r.peak_to_peak[0] == 0.0 and r.peak_to_peak[3] == 0.0
    np.testing.assert_allclose(r.growth, np.exp(0.5), rtol=0.15)
    assert r.offending_axes() == ["fz"]  # ~8 N > 3 N; ty 0.4 N m < 0.5
    assert not r.settled


@pytest.mark.slow
def test_a_loop_linearized_before_it_settles_is_named_not_linearized():
    """Single support linearized 0.1 s after its ramp ends (settle 0.7 s):
    the last 0.5 s hold the weight shift, far above the band: one error
    naming the point and the residual, and no linearization."""
    from exo_drake.diagrams.exo_station import MakeExoLoopLinearizer
    from exo_drake.frequency.exo_linearization import (
        OPERATING_POINTS,
        LoopNotSettledError,
        OperatingPoint,
    )

    early = OperatingPoint(
        "single_support", OPERATING_POINTS["single_support"].keyframes, 0.7
    )
    with pytest.raises(LoopNotSettledError, match="single_support did not settle"):
        MakeExoLoopLinearizer("vi_d4_shared_slow.yaml", early)


def test_an_unsettled_point_is_a_reported_row_or_stops_the_run(monkeypatch):
    """linearize's point job: a point whose settle does not reach rest (as
    above) stops the run by default and, with unsettled="report" (exo-drake
    machine-runs), is a row saying why, which machine-runs reports as the
    FAIL of that point."""
    from exo_drake.analysis import linearize, machine_runs
    from exo_drake.frequency import exo_linearization
    from exo_drake.frequency.exo_linearization import (
        OPERATING_POINTS,
        LoopNotSettledError,
        OperatingPoint,
    )

    early = OperatingPoint(
        "single_support", OPERATING_POINTS["single_support"].keyframes, 0.7
    )
    monkeypatch.setitem(exo_linearization.OPERATING_POINTS, "single_support", early)
    job = ["vi_d4_shared_slow.yaml", None, "single_support", True]
    job += [linearize.bandwidth_grid(2), 30.0, np.geomspace(1.0, 10.0, 3)]
    with pytest.raises(LoopNotSettledError, match="single_support did not settle"):
        linearize.point_job((*job, "stop"))
    row = linearize.point_job((*job, "report"))
    assert row["settled"] is False and row["point"] == "single_support"
    assert "single_support did not settle" in row["not_settled"]
    assert "recommended_bandwidth" not in str(row)  # nothing linearized
    [(quantity, value, _, passed)] = machine_runs._settle_rows([row])
    assert quantity == "linearize: the loop settles at single_support, payload"
    assert (value, passed) == (0.0, False)


@pytest.mark.slow
def test_the_contact_models_agree_on_exo_r10_with_the_active_set_held():
    """exo_r10 standing with its payload, on SAP with its near-rigid regime
    on (sap_near_rigid_threshold 1.0, Drake's default; the project's is 0)
    and on lagged, differenced with the settled active set held: both loops
    stable, without kinks, margins within 2 deg, as the simulation at rest
    (exo_r10_d4 at 1 rad/s: Fz 0.015 N peak to peak). (Differences that
    re-solved the LP read a growth of 61 /s and margins of -22/-19/-54 deg
    there, and kinks, while the compatibility rows took an SVD basis of
    null(J^T) that turned from one evaluation to the next: a kink of the
    representation, not of the LP. kernel.null_space's moves with J.)"""
    from exo_drake.diagrams.exo_station import MakeExoLoopLinearizer
    from exo_drake.diagrams.scenario import ScenarioOverrides

    margins = {}
    for approximation in ("sap", "lagged"):
        contact = {"discrete_contact_approximation": approximation}
        if approximation == "sap":
            contact["sap_near_rigid_threshold"] = 1.0
        text = ScenarioOverrides(plant={"multibody": contact})
        linearizer = MakeExoLoopLinearizer(
            "exo_r10_d4.yaml",
            "standing",
            data=[text, "{controller: {bandwidth: 1.0}}"],
            differenced_bandwidth=1.0,
        )
        sbc = linearizer.exo.controller
        inner = sbc.GetMyContextFromRoot(linearizer.context)
        lin = linearizer.linearize(1.0)
        assert sbc.get_active_set(inner) == "optimal"  # held for the differences only
        assert lin.stable and lin.growth_rate(1.0) < 0.0
        margins[approximation] = [lin.margin(a).margin_deg for a in LINEARIZED_AXES]
        assert lin.kinks == [], approximation
    np.testing.assert_allclose(margins["sap"], margins["lagged"], rtol=0, atol=2.0)
    assert min(margins["sap"]) > 0.0
