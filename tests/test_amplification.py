"""K(s), alpha_hat(s), Appendix A and the AmplificationFilter system."""

import math

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Linearize,
    LogVectorOutput,
    VectorLogSink,
)

from exo_drake.control.amplification import (
    AmplificationFilter,
    AmplificationShape,
    lag_compensator_equivalent,
)
from exo_drake.machine.actuator import ActuatorModel

OMEGA = np.geomspace(0.01, 1000.0, 60)


@settings(max_examples=40, deadline=None)
@given(
    alpha0=st.floats(1.0, 20.0),
    bandwidth=st.floats(0.1, 100.0),
    zeta=st.floats(0.05, 2.0),
)
def test_controller_is_desired_amplification_minus_one(alpha0, bandwidth, zeta):
    shape = AmplificationShape(alpha0, bandwidth, zeta)
    s = 1j * OMEGA
    # eq. 12 with w_p = lambda, w_z^2 = alpha0 lambda^2 (Sec. III-E)
    wz, wp = math.sqrt(alpha0) * bandwidth, bandwidth
    alpha_hat = (s**2 + 2 * zeta * wz * s + wz**2) / (s**2 + 2 * zeta * wp * s + wp**2)
    np.testing.assert_allclose(
        shape.desired_amplification_tf()(s), alpha_hat, rtol=1e-10
    )
    np.testing.assert_allclose(
        shape.controller_tf()(s), alpha_hat - 1, rtol=1e-9, atol=1e-12
    )
    np.testing.assert_allclose(shape.controller_tf()(0), alpha0 - 1, rtol=1e-12)


def test_realized_amplification_is_one_plus_eta_k():
    """Eq. 9 against the closed forms, written out here: eta(j w) = w_a^2 /
    (w_a^2 - w^2 + 2 j zeta_a w_a w) e^(-j w tau) (eq. 8's low pass and
    delay), alpha_hat(j w) = (w_z^2 - w^2 + 2 j zeta w_z w) / (w_p^2 - w^2 +
    2 j zeta w_p w) with w_z = sqrt(alpha0) w_p (eqs. 12, 15) and K =
    alpha_hat - 1; the Pade form within the approximant's error."""
    alpha0, bandwidth, zeta = 3.0, 4.0, 0.7
    w_a, zeta_a, tau = 2 * math.pi * 20, 0.7, 0.003
    shape = AmplificationShape(alpha0, bandwidth, zeta)
    actuator = ActuatorModel(w_a, zeta_a, tau)
    w = OMEGA
    eta = w_a**2 / (w_a**2 - w**2 + 2j * zeta_a * w_a * w) * np.exp(-1j * w * tau)
    w_z = math.sqrt(alpha0) * bandwidth
    alpha_hat = (w_z**2 - w**2 + 2j * zeta * w_z * w) / (
        bandwidth**2 - w**2 + 2j * zeta * bandwidth * w
    )
    expected = 1 + eta * (alpha_hat - 1)
    np.testing.assert_allclose(
        shape.realized_amplification_response(w, actuator), expected, rtol=1e-12
    )
    pade = shape.realized_amplification_tf(actuator.eta_tf())(1j * w)
    low = w < 100.0  # a [4/4] Pade of 3 ms is exact to ~1e-9 there
    np.testing.assert_allclose(pade[low], expected[low], rtol=1e-6)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(alpha0=0.99, bandwidth=1.0, zeta=0.7), "alpha0"),
        (dict(alpha0=float("nan"), bandwidth=1.0, zeta=0.7), "alpha0"),
        (dict(alpha0=2.0, bandwidth=0.0, zeta=0.7), "bandwidth"),
        (dict(alpha0=2.0, bandwidth=float("inf"), zeta=0.7), "bandwidth"),
        (dict(alpha0=2.0, bandwidth=1.0, zeta=-0.1), "zeta"),
        (dict(alpha0=2.0, bandwidth=1.0, zeta=float("nan")), "zeta"),
    ],
)
def test_shape_rejects_bad_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        AmplificationShape(**kwargs)


def test_lag_compensator_matches_appendix_a_and_the_papers_numbers():
    # Sec. VI-E: [31]'s alpha0 = 10, k_G = 0.1, z_G = 10, p_G = 0.01 gives
    # |alpha| = 2.995 at 0.58 Hz, a pole at 0.146 Hz and alpha(0) = 9.91.
    a0, k, z, p = 10.0, 0.1, 10.0, 0.01
    K, alpha = lag_compensator_equivalent(a0, k, z, p)
    s = 1j * OMEGA
    eq48 = ((a0 + 1 / k) * s + (a0 * z + p / k)) / ((1 + 1 / k) * s + (z + p / k))
    np.testing.assert_allclose(alpha(s), eq48, rtol=1e-10)
    eq47 = (s + z) / (s / k + p / k + (s + z)) * (a0 - 1)
    np.testing.assert_allclose(K(s), eq47, rtol=1e-10)
    np.testing.assert_allclose(abs(alpha(2j * math.pi * 0.58)), 2.995, atol=5e-4)
    np.testing.assert_allclose(
        np.real(alpha(0)), (a0 + p / (k * z)) / (1 + p / (k * z)), rtol=1e-12
    )
    np.testing.assert_allclose(np.real(alpha(0)), 9.91, atol=5e-3)
    np.testing.assert_allclose(abs(alpha.poles()[0]) / (2 * math.pi), 0.146, atol=5e-4)


def test_lag_compensator_with_actuator_follows_eq_47():
    eta = ActuatorModel(60.0, 0.7, 0.002).eta_tf()
    a0, k, z, p = 3.0, 0.5, 5.0, 0.5
    K, alpha = lag_compensator_equivalent(a0, k, z, p, eta)
    s = 1j * OMEGA
    e = eta(s)
    np.testing.assert_allclose(
        K(s), (s + z) / (s / k + p / k + (s + z) * e) * (a0 - 1), rtol=1e-8
    )
    np.testing.assert_allclose(alpha(s), 1 + e * K(s), rtol=1e-8)
    with pytest.raises(ValueError, match="k_G"):
        lag_compensator_equivalent(a0, 0.0, z, p)


SHAPES = [AmplificationShape(3.0, 3.6, 0.7), None, AmplificationShape(2.0, 10.0, 0.4)]


def test_continuous_filter_linearizes_to_k_per_axis():
    system = AmplificationFilter(SHAPES)
    assert system.get_input_port(0).get_name() == "cuff_wrench"
    assert system.get_output_port(0).get_name() == "desired_task_wrench"
    context = system.CreateDefaultContext()
    system.get_input_port(0).FixValue(context, np.zeros(3))
    lin = Linearize(system, context)
    ss = control.ss(lin.A(), lin.B(), lin.C(), lin.D())
    s = 1j * OMEGA
    G = ss(s)  # (3, 3, N)
    for i, shape in enumerate(SHAPES):
        expected = shape.controller_tf()(s) if shape else np.zeros_like(s)
        np.testing.assert_allclose(G[i, i], expected, rtol=1e-9, atol=1e-12)
    off_diagonal = G[~np.eye(3, dtype=bool)]
    np.testing.assert_allclose(off_diagonal, 0.0, atol=1e-14)
    assert system.ToAutoDiffXd().num_continuous_states() == 4


def _simulate_step(system, n, steps, period):
    builder = DiagramBuilder()
    filt = builder.AddSystem(system)
    source = builder.AddSystem(ConstantVectorSource(np.ones(n)))
    builder.Connect(source.get_output_port(), filt.GetInputPort("cuff_wrench"))
    log = builder.AddSystem(VectorLogSink(n, publish_period=period))
    builder.Connect(filt.get_desired_task_wrench_output_port(), log.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(steps * period + 0.5 * period)
    data = log.FindLog(simulator.get_context())
    return data.sample_times(), data.data()


def test_zoh_filter_step_response_equals_continuous_at_samples():
    period = 0.01
    system = AmplificationFilter(SHAPES, period=period)
    times, data = _simulate_step(system, 3, 200, period)
    # The output is held between samples: the value logged at t = k T (after
    # the update at k T) is the continuous step response at k T.
    for i, shape in enumerate(SHAPES):
        if shape is None:
            np.testing.assert_allclose(data[i], 0.0, atol=0)
            continue
        t_ref, y_ref = control.step_response(shape.controller_tf(), T=times)
        np.testing.assert_allclose(data[i], y_ref, rtol=1e-9, atol=1e-9)


def test_tustin_filter_is_continuous_response_at_warped_frequency():
    period = 0.005
    system = AmplificationFilter(SHAPES, period=period, discretization="bilinear")
    ss = system.state_space().to_control()
    omega = np.geomspace(0.1, 0.9 * math.pi / period, 50)
    warped = 2.0 / period * np.tan(omega * period / 2.0)
    Gd = ss(np.exp(1j * omega * period))
    for i, shape in enumerate(SHAPES):
        if shape:
            np.testing.assert_allclose(
                Gd[i, i], shape.controller_tf()(1j * warped), rtol=1e-8
            )


def test_filter_rejects_bad_arguments():
    with pytest.raises(ValueError, match="shapes"):
        AmplificationFilter([])
    with pytest.raises(ValueError, match=r"shapes\[1\]"):
        AmplificationFilter([SHAPES[0], 3.0])
    with pytest.raises(ValueError, match="period"):
        AmplificationFilter(SHAPES, period=-1.0)
    with pytest.raises(ValueError, match="discretization"):
        AmplificationFilter(SHAPES, period=0.01, discretization="euler")


@pytest.mark.parametrize("period", [0.0, 0.001])
def test_bandwidth_scale_is_the_shape_at_the_scaled_bandwidth(period):
    # sigma = 0.5 on lambda = 3.6 must give exactly the filter of lambda =
    # 1.8 (K(s; sigma lambda) = K(s / sigma; lambda)), here by its step
    # response, continuous or ZOH-discrete.
    def step_response(shapes, scale):
        builder = DiagramBuilder()
        filt = builder.AddSystem(AmplificationFilter(shapes, period=period))
        source = builder.AddSystem(ConstantVectorSource(np.ones(len(shapes))))
        builder.Connect(source.get_output_port(), filt.GetInputPort("cuff_wrench"))
        if scale is not None:
            sigma = builder.AddSystem(ConstantVectorSource([scale]))
            builder.Connect(
                sigma.get_output_port(), filt.get_bandwidth_scale_input_port()
            )
        log = LogVectorOutput(filt.get_desired_task_wrench_output_port(), builder, 0.01)
        diagram = builder.Build()
        simulator = Simulator(diagram)
        simulator.AdvanceTo(2.0)
        return log.FindLog(simulator.get_context()).data()

    fast = [AmplificationShape(3.0, 3.6, 0.7)]
    slow = [AmplificationShape(3.0, 1.8, 0.7)]
    np.testing.assert_allclose(
        step_response(fast, 0.5), step_response(slow, None), rtol=1e-6, atol=1e-9
    )
    # A refused scale runs the filter as built, and says so.
    filt = AmplificationFilter(fast, period=period)
    context = filt.CreateDefaultContext()
    filt.GetInputPort("cuff_wrench").FixValue(context, [1.0])
    filt.get_bandwidth_scale_input_port().FixValue(context, [np.nan])
    np.testing.assert_array_equal(
        filt._state_space_dynamics(context)[0], filt.state_space().A
    )
    refused = filt.get_bandwidth_scale_refused_output_port()
    np.testing.assert_array_equal(refused.Eval(context), [1.0])
    filt.get_bandwidth_scale_input_port().FixValue(context, [0.5])
    np.testing.assert_array_equal(refused.Eval(context), [0.0])


def _step_response(scale, times, period=0.0):
    """The filter's output for a unit step into axis 0 at t = 0, with its
    bandwidth scale fixed to `scale`."""
    from pydrake.systems.analysis import Simulator

    system = AmplificationFilter([AmplificationShape(3.0, 3.6, 0.7)], period=period)
    context = system.CreateDefaultContext()
    system.get_cuff_wrench_input_port().FixValue(context, [1.0])
    system.get_bandwidth_scale_input_port().FixValue(context, [scale])
    simulator = Simulator(system, context)
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    out = []
    for t in times:
        simulator.AdvanceTo(t)
        out.append(system.get_desired_task_wrench_output_port().Eval(context)[0])
    return np.array(out)


def test_a_bandwidth_scale_is_a_time_warp_of_the_filter():
    """K(s; sigma lambda) = K(s / sigma; lambda): the step response at scale
    sigma is the unscaled one at sigma t (continuous form)."""
    times = np.linspace(0.05, 2.0, 12)
    np.testing.assert_allclose(
        _step_response(0.5, times),
        _step_response(1.0, 0.5 * times),
        rtol=1e-6,
        atol=1e-9,
    )


def test_the_output_is_continuous_when_the_scale_steps():
    """Discrete form: the scale enters A and B only, so a step of the scale
    leaves the output where the state put it, and the next state is the
    zero-order hold of (sigma A, sigma B) (computed here by the matrix
    exponential of the augmented matrix, not the filter's own route)."""
    from scipy.linalg import expm

    period, sigma = 0.001, 0.3
    shape = AmplificationShape(3.0, 3.6, 0.7)
    continuous = AmplificationFilter([shape]).state_space()
    system = AmplificationFilter([shape], period=period)
    context = system.CreateDefaultContext()
    n = continuous.A.shape[0]
    x0 = np.random.default_rng(3).normal(size=n)
    context.SetDiscreteState(x0)
    system.get_cuff_wrench_input_port().FixValue(context, [2.0])
    scale = system.get_bandwidth_scale_input_port()
    output = system.get_desired_task_wrench_output_port()
    scale.FixValue(context, [1.0])
    before = output.Eval(context)[0]
    scale.FixValue(context, [sigma])
    assert output.Eval(context)[0] == before  # no jump at the step
    augmented = np.zeros((n + 1, n + 1))
    augmented[:n, :n] = sigma * continuous.A
    augmented[:n, n:] = sigma * continuous.B
    hold = expm(augmented * period)
    expected = hold[:n, :n] @ x0 + hold[:n, n] * 2.0
    x1 = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    np.testing.assert_allclose(x1, expected, rtol=1e-10, atol=1e-12)


def test_zeta_must_be_positive():
    with pytest.raises(ValueError, match="zeta must be in"):
        AmplificationShape(3.0, 1.0, 0.0)
    assert AmplificationShape(3.0, 1.0, 1e-3).zeta == 1e-3


@pytest.mark.parametrize(
    ("name", "args", "accepted"),
    [
        ("alpha0", (0.5, 2.0, 1.0, 5.0), False),  # alpha0 >= 1
        ("alpha0", (1.5, 2.0, 1.0, 5.0), True),
        ("z_G", (3.0, 2.0, 0.0, 5.0), False),  # z_G > 0
        ("z_G", (3.0, 2.0, -1.0, 5.0), False),
        ("z_G", (3.0, 2.0, 0.5, 5.0), True),
        ("p_G", (3.0, 2.0, 1.0, 0.0), False),  # p_G > 0
        ("p_G", (3.0, 2.0, 1.0, -1.0), False),
        ("p_G", (3.0, 2.0, 1.0, 0.5), True),
    ],
)
def test_lag_compensator_parameters_at_their_ends(name, args, accepted):
    if accepted:
        K, alpha = lag_compensator_equivalent(*args)
        # alpha = 1 + K for an ideal actuator (eq. 47 with eta = 1).
        np.testing.assert_allclose(
            control.tf(alpha)(1j), 1.0 + control.tf(K)(1j), rtol=1e-12
        )
    else:
        with pytest.raises(ValueError, match=rf"{name} must be in"):
            lag_compensator_equivalent(*args)


def _discrete_outputs(system, context, inputs):
    """The filter's outputs over a sequence of inputs, one period each."""
    port, out = system.get_cuff_wrench_input_port(), []
    for u in inputs:
        port.FixValue(context, u)
        out.append(system.get_desired_task_wrench_output_port().Eval(context).copy())
        update = system.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(update.get_vector().CopyToVector())
    return np.array(out)


@pytest.mark.parametrize("bandwidth", [0.3, 2.0, 9.9])
def test_the_bandwidth_parameter_is_the_filter_built_at_that_bandwidth(bandwidth):
    """A bank realized at 10 rad/s with its Context parameter at `bandwidth`
    has the input-output behaviour of the bank built at `bandwidth` (its
    states in other coordinates: the time-warped realization), over 400
    periods of a random input on two axes (the middle one off), and the
    bank built at `bandwidth` with the default parameter runs its own
    matrices bit for bit."""
    period = 0.001
    shapes_at = [AmplificationShape(3.0, bandwidth, 0.7), None]
    shapes_at.append(AmplificationShape(1.5, bandwidth, 0.4))
    direct = AmplificationFilter(shapes_at, period=period)
    warped = AmplificationFilter(shapes_at, period=period, realized_at=10.0)
    inputs = np.random.default_rng(11).normal(size=(400, 3)) * 50.0
    contexts = [direct.CreateDefaultContext(), warped.CreateDefaultContext()]
    np.testing.assert_array_equal(
        warped.get_bandwidth(contexts[1])[[0, 2]], [bandwidth, bandwidth]
    )
    ours = _discrete_outputs(warped, contexts[1], inputs)
    theirs = _discrete_outputs(direct, contexts[0], inputs)
    np.testing.assert_allclose(
        ours, theirs, rtol=1e-9, atol=1e-9 * np.abs(theirs).max()
    )
    A, B = direct.discrete_dynamics(bandwidth)
    assert A is direct.state_space().A and B is direct.state_space().B


def test_the_bandwidth_parameter_and_scale_multiply():
    """Parameter lambda and scale sigma give the time warp lambda sigma /
    realized_at: the step at (5 rad/s, sigma 0.4) is the step at 2 rad/s."""
    shape = AmplificationShape(3.0, 5.0, 0.7)
    system = AmplificationFilter([shape], period=0.001, realized_at=10.0)
    context = system.CreateDefaultContext()
    system.get_bandwidth_scale_input_port().FixValue(context, [0.4])
    A, B = system.discrete_dynamics(2.0)
    x0 = np.random.default_rng(5).normal(size=A.shape[0])
    context.SetDiscreteState(x0)
    system.get_cuff_wrench_input_port().FixValue(context, [3.0])
    x1 = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector().CopyToVector()
    np.testing.assert_allclose(x1, A @ x0 + B @ [3.0], rtol=1e-12, atol=1e-12)


def test_a_bandwidth_parameter_out_of_range_is_refused():
    system = AmplificationFilter([AmplificationShape(3.0, 5.0, 0.7)], period=0.001)
    context = system.CreateDefaultContext()
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="bandwidth"):
            system.set_bandwidth(context, bad)
    with pytest.raises(ValueError, match="realized_at"):
        AmplificationFilter([AmplificationShape(3.0, 5.0, 0.7)], realized_at=0.0)
    system.set_bandwidth(context, 7.5)
    np.testing.assert_array_equal(system.get_bandwidth(context), [7.5])
