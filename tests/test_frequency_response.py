"""The probe and the measured human-side compliance: the estimator against
a synthetic response with a known C_H, and the simulated exoskeleton's
high-frequency compliance against its task-space inertia."""

import numpy as np
import pytest

from exo_drake.analysis.frequency_response import (
    _spring_response,
    estimate_compliance,
    measure,
)
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.simulate_exo import SimulationLog
from exo_drake.frequency.probe import MultisineProbe, ProbeConfig

#: Every test here runs simulations of seconds or more.
pytestmark = pytest.mark.slow


def test_probe_is_zero_before_its_start_then_the_multisine():
    config = ProbeConfig(axis="fz", amplitude=2.0, harmonics=[1, 3], start=1.0)
    probe = MultisineProbe(config)
    context = probe.CreateDefaultContext()
    context.SetTime(0.5)
    assert np.all(probe.get_output_port().Eval(context) == 0.0)
    context.SetTime(1.7)
    w, phase = config.frequencies_rad_s(), config.phases()
    expected = 2.0 * np.sum(np.sin(w * 0.7 + phase))
    np.testing.assert_allclose(probe.get_output_port().Eval(context)[5], expected)
    for bad, message in (
        (dict(axis="q"), "probe.axis"),
        (dict(amplitude=0.0), "probe.amplitude"),
        (dict(harmonics=[2, 2]), "probe.harmonics"),
    ):
        with pytest.raises(ValueError, match=message):
            ProbeConfig(**bad).validate()


def test_estimator_recovers_a_known_compliance_through_the_operator_spring():
    scenario = LoadScenario("vi_d4_shared_slow.yaml")
    scenario.probe = ProbeConfig(axis="ty", amplitude=1.0, start=2.0)
    omega = scenario.probe.frequencies_rad_s()
    C_H = 1.0 / (2.0 * (1j * omega) ** 2) * (1.0 + 0.5 / (1j * omega + 1.0))
    K_r = _spring_response(scenario, 1, omega)
    G = C_H / (1.0 + C_H * K_r)  # the exoskeleton in parallel with the spring
    t = np.arange(0.0, 14.0005, 0.001)
    phase = scenario.probe.phases()
    tau = np.clip(t - 2.0, 0.0, None)
    force = np.sum(np.sin(np.outer(tau, omega) + phase), axis=1) * (t >= 2.0)
    x = np.sum(np.abs(G) * np.sin(np.outer(tau, omega) + phase + np.angle(G)), axis=1)
    columns = {"probe_ty": force, "pose_error_ty": x * (t >= 2.0)}
    result = estimate_compliance(SimulationLog(t, columns), scenario)
    np.testing.assert_allclose(result.compliance, C_H, rtol=1e-6)
    with pytest.raises(ValueError, match="simulation.duration"):
        estimate_compliance(SimulationLog(t[:5000], columns), scenario)


@pytest.fixture(scope="module")
def measured_ty():
    return measure("vi_d4_shared_slow.yaml", "ty")


def test_simulated_high_frequency_compliance_is_the_task_space_inertia(measured_ty):
    from exo_drake.frequency.tuning import task_space_inertia

    scenario = LoadScenario("vi_d4_shared_slow.yaml")
    result = measured_ty
    # Above the amplification band and the springs' corners, C_H -> 1 / (J w^2)
    # with J the y-torque inertia with the other axes free (1 / Lambda^-1_ii).
    Lam = task_space_inertia(scenario.plant, scenario.knee_bend())
    J = 1.0 / np.linalg.inv(Lam)[1, 1]
    w = result.omega[-1]
    np.testing.assert_allclose(np.abs(result.compliance[-1]) * J * w**2, 1.0, rtol=0.1)
    assert 0.0 < result.margin_deg < 90.0 and 5.0 < result.crossover_rad_s < 30.0


def test_linearized_compliance_matches_the_measured_frequency_response(
    measured_ty, standing_linearizer
):
    """Two independent routes to the same C_H: the probe's response in a
    simulation (12 frequencies, 1.6-63 rad/s) and the linearized diagram."""
    lin = standing_linearizer.linearize(0.8)  # the scenario's bandwidth
    linear = lin.compliance_response("ty", measured_ty.omega)
    np.testing.assert_allclose(
        np.abs(measured_ty.compliance) / np.abs(linear), 1.0, rtol=0.1
    )
    # Phase from 4.7 rad/s up: at the probe's lowest frequency (3.1 rad/s,
    # one cycle per 2 s window) its estimate carries the slow settling drift
    # (measured: 8 deg off there, within 1.1 deg everywhere above).
    phase_gap = np.angle(measured_ty.compliance / linear, deg=True)
    np.testing.assert_allclose(phase_gap[measured_ty.omega > 4.0], 0.0, atol=3.0)
    np.testing.assert_allclose(
        measured_ty.margin_deg, lin.margin("ty").margin_deg, atol=2.0
    )
