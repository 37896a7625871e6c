"""eta(s): the torque-loop low pass and the delay, continuous and discrete."""

import math

import control
import numpy as np
import pytest
from pydrake.systems.primitives import Linearize

from exo_drake.machine.actuator import ActuatorDynamics, ActuatorModel

MODEL = ActuatorModel(2 * math.pi * 20, 0.7, 0.003, pade_order=4)


def test_exact_response_is_low_pass_times_delay():
    omega = np.geomspace(0.01, 1000.0, 40)
    s = 1j * omega
    wt, z = MODEL.torque_bandwidth, MODEL.damping_ratio
    expected = wt**2 / (s**2 + 2 * z * wt * s + wt**2) * np.exp(-s * MODEL.delay)
    np.testing.assert_allclose(MODEL.frequency_response(omega), expected, rtol=1e-12)


def test_pade_delay_error_is_as_documented():
    # The module states < 1e-6 degrees of phase error for omega tau < 0.5.
    omega = np.geomspace(0.01, 0.5 / MODEL.delay, 200)
    pade = MODEL.eta_tf()(1j * omega)
    exact = MODEL.frequency_response(omega)
    np.testing.assert_allclose(np.abs(pade), np.abs(exact), rtol=1e-9)
    phase_error = np.degrees(np.angle(pade / exact))
    np.testing.assert_array_less(np.abs(phase_error), 1e-6)


def test_continuous_system_linearizes_to_eta():
    system = ActuatorDynamics([MODEL, ActuatorModel.ideal()])
    assert system.get_input_port(0).get_name() == "effort_command"
    assert system.get_output_port(0).get_name() == "effort"
    context = system.CreateDefaultContext()
    system.get_input_port(0).FixValue(context, np.zeros(2))
    lin = Linearize(system, context)
    ss = control.ss(lin.A(), lin.B(), lin.C(), lin.D())
    omega = np.geomspace(0.1, 300.0, 30)
    G = ss(1j * omega)
    np.testing.assert_allclose(G[0, 0], MODEL.eta_tf()(1j * omega), rtol=1e-8)
    np.testing.assert_allclose(G[1, 1], 1.0, rtol=1e-12)
    assert system.ToAutoDiffXd().num_continuous_states() == 2 + 4


def test_discrete_delay_is_exact_sample_shift():
    period = 0.001
    ss = MODEL.state_space(period).to_control()
    omega = np.geomspace(0.1, 0.9 * math.pi / period, 40)
    z = np.exp(1j * omega * period)
    low_pass = control.sample_system(control.ss(MODEL.low_pass_tf()), period, "zoh")
    expected = low_pass(z) * z ** (-3)  # tau / T = 3 samples
    np.testing.assert_allclose(np.squeeze(ss(z)), np.squeeze(expected), rtol=1e-9)
    system = ActuatorDynamics([MODEL], period=period)
    assert system.num_discrete_state_groups() == 1
    assert system.num_continuous_states() == 0


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(torque_bandwidth=0.0), "torque_bandwidth"),
        (dict(torque_bandwidth=float("nan")), "torque_bandwidth"),
        (dict(torque_bandwidth=10.0, damping_ratio=0.0), "damping_ratio"),
        (dict(torque_bandwidth=10.0, delay=-0.001), "delay"),
        (dict(torque_bandwidth=10.0, pade_order=0), "pade_order"),
        (dict(torque_bandwidth=10.0, pade_order=2.5), "pade_order"),
    ],
)
def test_model_rejects_bad_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ActuatorModel(**kwargs)


def test_discrete_form_needs_whole_sample_delay():
    with pytest.raises(ValueError, match="delay"):
        ActuatorModel(100.0, delay=0.0025).state_space(0.001)


def test_delay_samples_tolerance_is_relative_to_the_count():
    # 0.3 s at 21e-6 / 7 s (2.9999999999999997e-06) is 100000.00000000001
    # periods: a whole number within rounding (1e-9 relative, not absolute);
    # one period plus 1.5e-9 of one is not.
    period = 21e-6 / 7
    assert abs(0.3 / period - 100000) > 1e-12
    assert ActuatorModel(125.0, 0.7, 0.3).delay_samples(period) == 100000
    with pytest.raises(ValueError, match="whole number of periods"):
        ActuatorModel(125.0, 0.7, 0.001 * (1 + 1.5e-9)).delay_samples(0.001)


def test_zero_delay_is_the_second_order_lag_alone():
    model = ActuatorModel(125.0, 0.7, 0.0)
    eta = control.tf(model.eta_tf())
    lag = control.tf([125.0**2], [1.0, 2 * 0.7 * 125.0, 125.0**2])
    omega = np.geomspace(1.0, 1e4, 50)
    np.testing.assert_allclose(eta(1j * omega), lag(1j * omega), rtol=1e-12)
    assert control.ss(model.eta_tf()).nstates == 2  # no Pade states
    assert model.state_space(0.001).num_states == 2  # and no delay register


def test_a_one_second_delay_is_in_eta():
    # (A delay of exactly 1 s is a delay like any other.)
    model = ActuatorModel(125.0, 0.7, 1.0, pade_order=6)
    omega = np.array([0.5, 1.0])
    np.testing.assert_allclose(
        control.tf(model.eta_tf())(1j * omega),
        model.frequency_response(omega),
        rtol=1e-6,
    )


def test_state_space_is_continuous_by_default_and_discrete_with_a_period():
    model = ActuatorModel(125.0, 0.7, 0.003)
    assert model.state_space().period == 0.0
    assert model.state_space(0.001).period == 0.001
    continuous = model.state_space().to_control()
    sampled = model.state_space(0.001).to_control()
    assert continuous.isctime() and sampled.dt == 0.001
    omega = np.array([1.0, 10.0, 50.0])
    # The continuous form carries the Pade delay, the discrete one three
    # samples of shift register after the ZOH lag (which adds about half a
    # sample of delay): both are the model.
    exact = model.frequency_response(omega)
    np.testing.assert_allclose(continuous(1j * omega), exact, rtol=2e-3)
    half_sample = np.exp(-0.5j * omega * 0.001)
    np.testing.assert_allclose(
        sampled(np.exp(1j * omega * 0.001)), exact * half_sample, rtol=2e-3
    )


@pytest.mark.parametrize(
    ("kwargs", "accepted"),
    [
        (dict(pade_order=1), True),
        (dict(pade_order=10), True),
        (dict(pade_order=11), False),
        (dict(torque_bandwidth=0.5), True),  # > 0, any positive value
        (dict(damping_ratio=0.5), True),
    ],
)
def test_actuator_ranges_at_their_ends(kwargs, accepted):
    args = dict(torque_bandwidth=125.0, damping_ratio=0.7, delay=0.003) | kwargs
    if accepted:
        model = ActuatorModel(**args)
        assert all(getattr(model, k) == v for k, v in kwargs.items())
    else:
        with pytest.raises(ValueError, match=next(iter(kwargs))):
            ActuatorModel(**args)


def test_the_config_passes_its_pade_order_to_the_model():
    from exo_drake.machine.actuator import ActuatorConfig

    assert ActuatorConfig(pade_order=5).model().pade_order == 5
