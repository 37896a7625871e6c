"""Definition 2, checked against closed forms and control.stability_margins."""

import math

import control
import numpy as np
import pytest

from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.testbed_1dof import (
    MakeTestbedDiagram,
    TestbedCompliance,
    TestbedScenario,
)
from exo_drake.frequency.margins import (
    OneDofCompliance,
    human_phase_margin,
    human_side_compliance,
    max_stable_bandwidth,
)
from exo_drake.human.stiffness import ComplexStiffnessHuman
from exo_drake.machine.actuator import ActuatorModel

HUMAN = ComplexStiffnessHuman(10000.0, -20.0)


def test_pure_mass_margin_is_minus_phase_lag():
    # C_E = 1/(M s^2) has phase -180 everywhere: margin = -phi, at
    # omega = sqrt(K_h / M).
    for M, K, phi in [(30.0, 1e4, -20.0), (2.0, 50.0, -60.0), (100.0, 3e5, -5.0)]:
        m = human_phase_margin(
            control.tf([1.0], [M, 0, 0]), ComplexStiffnessHuman(K, phi)
        )
        np.testing.assert_allclose(m.margin_deg, -phi, atol=1e-9)
        np.testing.assert_allclose(m.crossover_rad_s, math.sqrt(K / M), rtol=1e-9)
        assert len(m.crossovers) == 1


def test_a_delay_margin_is_read_on_the_principal_branch_and_signed_by_the_loop():
    # Mass plus delay tau: phase -180 - omega tau (deg), so at omega_c tau =
    # 7 rad the phase of -C/H is 20 - 401.07 = -381.07 deg, which is -21.07
    # in (-180, 180]. The mass on a delayed spring is unstable whatever the
    # delay: the margin is negative.
    M, K = 1.0, 100.0
    tau = 7.0 / math.sqrt(K / M)
    omega = np.geomspace(0.1, 1000.0, 20000)
    frd = control.frd(np.exp(-1j * omega * tau) / (M * (1j * omega) ** 2), omega)
    m = human_phase_margin(frd, ComplexStiffnessHuman(K, -20.0))
    np.testing.assert_allclose(
        m.margin_deg, 20.0 - math.degrees(7.0) + 360.0, atol=1e-3
    )
    np.testing.assert_allclose(m.crossover_rad_s, 10.0, rtol=1e-6)
    assert not m.stable


def _delayed_mass_damper(tau, continuous=True, M=1.0, b=4.0, T=0.01):
    """1 / (M s^2 + b s) with a delay tau: Pade (order 10) in continuous
    time, whole samples of T in discrete time."""
    plant = control.tf([1.0], [M, b, 0.0])
    if continuous:
        return control.tf(*control.pade(tau, 10)) * plant
    delay = control.tf([1.0], [1.0] + [0.0] * round(tau / T), T)
    return control.c2d(plant, T, method="zoh") * delay


def _discrete_closed_loop_stable(compliance, stiffness):
    num, den = (np.atleast_1d(np.squeeze(c)) for c in control.tfdata(compliance))
    characteristic = np.polyadd(den, stiffness * num)
    return bool(np.all(np.abs(np.roots(characteristic)) < 1.0))


@pytest.mark.parametrize("continuous", [True, False])
@pytest.mark.parametrize("tau", [0.01, 0.05, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8])
def test_through_several_phase_wraps_the_margin_is_positive_exactly_when_stable(
    tau, continuous
):
    """A mass and damper behind a delay against a pure spring (the closed
    loop is rational): omega_c tau runs from 0.1 to 8 rad, so the phase at
    the crossover wraps up to once past -540 deg. Every margin lies in
    (-180, 180], and the margin's sign is the closed loop's poles'."""
    K = 100.0
    C = _delayed_mass_damper(tau, continuous)
    m = human_phase_margin(C, _Spring(K))
    assert -180.0 < m.margin_deg <= 180.0
    assert all(-180.0 < c.margin_deg <= 180.0 for c in m.crossovers)
    stable = (_closed_loop_stable if continuous else _discrete_closed_loop_stable)(C, K)
    assert m.stable == stable


def _default_compliance():
    scenario = LoadScenario("testbed_1dof.yaml", schema=TestbedScenario)
    testbed = MakeTestbedDiagram(scenario, open_human_loop=True)
    return scenario, human_side_compliance(testbed.diagram, testbed.create_context())


@pytest.mark.slow
def test_against_control_stability_margins_of_the_rational_loop():
    scenario, C_H = _default_compliance()
    # Exact human: angle C_H - phi + 180 equals the ordinary phase margin of
    # the rational loop K_h C_H, minus phi.
    K_h, phi = scenario.human.stiffness[0], scenario.human.phase_lag_deg
    # 8000 points: python-control's FRD margins then agree with ours to
    # 5e-11 deg and 1e-12 of the crossover (40000 took 18 s for the same).
    omega = np.geomspace(0.01, 1e4, 8000)
    _, pm, _, _, wc, _ = control.stability_margins(
        control.frd(K_h * C_H, omega), returnall=True
    )
    i = int(np.argmin(pm))
    m = human_phase_margin(C_H, scenario.exact_human())
    np.testing.assert_allclose(m.margin_deg, pm[i] - phi, atol=0.01)
    np.testing.assert_allclose(m.crossover_rad_s, wc[i], rtol=1e-3)
    # Realized human: the ordinary phase margin of C_H Z_r.
    realized = scenario.realized_human()
    loop = control.frd(
        np.squeeze(C_H(1j * omega)) * realized.stiffness_response(omega), omega
    )
    _, pm_r, _, _, wc_r, _ = control.stability_margins(loop, returnall=True)
    m_r = human_phase_margin(C_H, realized)
    j = int(np.argmin(pm_r))
    np.testing.assert_allclose(m_r.margin_deg, pm_r[j], atol=0.01)
    np.testing.assert_allclose(m_r.crossover_rad_s, wc_r[j], rtol=1e-3)


@pytest.mark.slow
def test_same_margin_through_tf_ss_frd_and_discrete_routes():
    scenario, C_H = _default_compliance()
    human = scenario.exact_human()
    reference = human_phase_margin(C_H, human)
    tf = scenario.one_dof_compliance(exact_delay=False)(
        scenario.amplification.bandwidth
    )
    np.testing.assert_allclose(
        human_phase_margin(tf, human).margin_deg, reference.margin_deg, atol=1e-6
    )
    omega = np.geomspace(0.01, 1000.0, 30000)
    frd = control.frd(np.squeeze(C_H(1j * omega)), omega)
    np.testing.assert_allclose(
        human_phase_margin(frd, human).margin_deg, reference.margin_deg, atol=1e-3
    )
    # ZOH sampling adds a lag of omega T / 2 at the crossover.
    T = 1e-3
    discrete = control.sample_system(C_H, T, "zoh")
    m_d = human_phase_margin(discrete, human)
    expected = reference.margin_deg - math.degrees(reference.crossover_rad_s * T / 2)
    np.testing.assert_allclose(m_d.margin_deg, expected, atol=0.05)
    # The refined crossover is exact on the discrete system (evaluated here
    # by python-control at z = exp(j omega T)): |C| |K_h| = 1 there, and the
    # margin is 180 deg + the phase of C K_h at it (within one turn).
    w = m_d.crossover_rad_s
    response = complex(np.squeeze(control.frequency_response(discrete, [w]).complex))
    stiffness = 1.0 / complex(np.squeeze(human.compliance(np.array([w]))))
    np.testing.assert_allclose(abs(response * stiffness), 1.0, rtol=1e-9)
    phase = math.degrees(np.angle(response * stiffness))
    turns = (m_d.margin_deg - (180.0 + phase)) / 360.0
    np.testing.assert_allclose(turns, round(turns), atol=1e-9)


def test_every_crossover_is_found_and_the_worst_reported():
    # A lightly damped resonance makes |C| cross the human level three times.
    M, w0 = 1.0, 10.0
    resonance = control.tf([w0**2], [1, 2 * 0.02 * w0, w0**2])
    C = control.tf([1.0], [M, 0, 0]) * (1 + 20 * resonance)
    human = ComplexStiffnessHuman(1.0, -30.0)  # |C| = 1 near 5.5, 8.5, 11 rad/s
    m = human_phase_margin(C, human)
    assert len(m.crossovers) == 3
    for crossing in m.crossovers:
        np.testing.assert_allclose(
            abs(C(1j * crossing.frequency_rad_s)), 1 / human.stiffness, rtol=1e-9
        )
    # Unstable (the loop closed by the human has poles in the right half
    # plane): the paper's worst crossover margin, negative.
    assert m.closed_loop_unstable_poles > 0
    assert m.margin_deg == min(c.margin_deg for c in m.crossovers) < 0.0


@pytest.mark.parametrize(
    ("system", "message"),
    [
        (control.ss(-np.eye(2), np.eye(2), np.eye(2), 0), "SISO"),  # 2 x 2
        (control.ss(-np.eye(2), np.eye(2), np.ones((1, 2)), 0), "got 1x2"),
        (control.ss(-np.eye(2), np.ones((2, 1)), np.eye(2), 0), "got 2x1"),
    ],
)
def test_rejects_mimo(system, message):
    with pytest.raises(ValueError, match=message):
        human_phase_margin(system, HUMAN)


@pytest.mark.parametrize(
    "omega",
    [
        [1.0, 0.5],  # decreasing
        [1.0, 1.0, 2.0],  # repeated
        [0.0, 1.0, 2.0],  # not positive
        [-1.0, 1.0, 2.0],
        [[1.0, 2.0], [3.0, 4.0]],  # not 1-D
        [1.0],  # one point
    ],
)
def test_rejects_bad_grids(omega):
    with pytest.raises(ValueError, match="omega must be an increasing 1-D grid"):
        human_phase_margin(control.tf([1], [1, 0, 0]), HUMAN, omega=omega)


def test_a_two_point_grid_that_brackets_the_crossover_is_enough():
    """C = 1/(M s^2), K = 1e4, M = 100: the crossover is 10 rad/s, found by
    root finding inside the one interval [1, 100]."""
    C = control.tf([1.0], [100.0, 0.0, 0.0])
    m = human_phase_margin(C, HUMAN, omega=[1.0, 100.0])
    np.testing.assert_allclose(m.crossover_rad_s, 10.0, rtol=1e-9)
    np.testing.assert_allclose(m.margin_deg, 20.0, atol=1e-9)


def test_the_frequency_grid_spans_the_systems_time_scales():
    """frequency_grid's contract: geometric, from 1/100 of the slowest to
    100x the fastest pole or zero (discrete: their s-plane equivalents, and
    capped below Nyquist); 1e-3 to 1e3 rad/s with none; an FRD's own grid."""
    from exo_drake.frequency.margins import frequency_grid

    C = control.tf([1.0, 10.0], np.polymul([1.0, 2.0], [1.0, 500.0]))
    grid = frequency_grid(C, points_per_decade=40)
    np.testing.assert_allclose([grid[0], grid[-1]], [0.02, 5e4], rtol=1e-12)
    ratios = grid[1:] / grid[:-1]
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-9)
    assert grid.size == int(math.log10(5e4 / 0.02) * 40)
    T = 1e-3
    grid = frequency_grid(control.sample_system(C, T, "zoh"))
    np.testing.assert_allclose(grid[0], 0.02, rtol=1e-9)  # the pole at -2, mapped
    np.testing.assert_allclose(grid[-1], 0.999 * math.pi / T, rtol=1e-12)
    grid = frequency_grid(control.tf([3.0], [1.0]), points_per_decade=5)
    np.testing.assert_allclose([grid[0], grid[-1]], [1e-3, 1e3], rtol=1e-12)
    assert grid.size == 50  # at least 50 points, however few decades
    omega = np.geomspace(0.1, 10.0, 7)
    frd = control.frd(np.ones(7), omega)
    np.testing.assert_array_equal(frequency_grid(frd), omega)


def test_linearized_compliance_matches_eqs_7_to_9():
    # Against the analytic C_E (1 + eta K): with the same Pade delay to 1e-8;
    # with the exact delay within 1 % and 1 degree from 0.01 to 100 rad/s.
    scenario, C_H = _default_compliance()
    omega = np.geomspace(0.01, 100.0, 400)
    lin = np.squeeze(C_H(1j * omega))
    pade = scenario.one_dof_compliance(exact_delay=False)(
        scenario.amplification.bandwidth
    )
    np.testing.assert_allclose(lin, pade(1j * omega), rtol=1e-8)
    exact = scenario.one_dof_compliance().response(
        scenario.amplification.bandwidth, omega
    )
    np.testing.assert_allclose(np.abs(lin), np.abs(exact), rtol=0.01)
    np.testing.assert_array_less(np.abs(np.degrees(np.angle(lin / exact))), 1.0)


@pytest.mark.slow
def test_max_stable_bandwidth_diagram_matches_analytic_and_is_a_boundary():
    scenario = LoadScenario("testbed_1dof.yaml", schema=TestbedScenario)
    human = scenario.exact_human()
    diagram_limit = max_stable_bandwidth(TestbedCompliance(scenario), human)
    analytic = max_stable_bandwidth(scenario.one_dof_compliance(), human)
    np.testing.assert_allclose(diagram_limit.bandwidth, analytic.bandwidth, rtol=1e-4)
    f = scenario.one_dof_compliance()
    at = human_phase_margin(f(analytic.bandwidth), human).margin_deg
    beyond = human_phase_margin(f(analytic.bandwidth * 1.001), human).margin_deg
    assert 0.0 <= at < 0.01 and beyond < 0.0
    # Sec. III-E: the margin falls as lambda rises (checked on a grid).
    margins = [
        human_phase_margin(f(lam), human).margin_deg
        for lam in np.geomspace(0.05, 3 * analytic.bandwidth, 25)
    ]
    assert np.all(np.diff(margins) < 0)


def test_target_margin_bandwidth():
    f = OneDofCompliance(30.0, 3.0, 0.7, ActuatorModel(125.0, 0.7, 0.003))
    limit = max_stable_bandwidth(f, HUMAN, target_margin_deg=10.0)
    np.testing.assert_allclose(limit.margin.margin_deg, 10.0, atol=0.01)
    assert limit.bandwidth < max_stable_bandwidth(f, HUMAN).bandwidth
    with pytest.raises(ValueError, match="target"):
        max_stable_bandwidth(f, HUMAN, target_margin_deg=25.0)  # > -phi
    with pytest.raises(ValueError, match="target_margin_deg"):
        max_stable_bandwidth(f, HUMAN, target_margin_deg=float("nan"))


class _Spring:
    """A pure spring human, H = 1/k: its closed loop is rational."""

    def __init__(self, stiffness):
        self.stiffness = stiffness

    def compliance(self, omega):
        return np.full(np.shape(omega), 1.0 / self.stiffness, complex)


def _closed_loop_stable(compliance, stiffness):
    """The loop closed by a pure spring human, f = -k x: 1 + k C_H = 0."""
    num, den = (np.atleast_1d(np.squeeze(c)) for c in control.tfdata(compliance))
    characteristic = np.polyadd(den, stiffness * num)
    return bool(np.all(np.roots(characteristic).real < 0))


@pytest.mark.parametrize(
    ("compliance", "stiffness"),
    [
        # Open-loop stable compliances: the margin decides (checked against
        # the closed loop's poles).
        (control.tf([1.0], [10.0, 2.0, 0.0]), 1000.0),  # mass + damper
        (control.tf([1.0, 5.0], [1.0, 3.0, 10.0, 1.0]), 50.0),
        (control.tf([-1.0, 5.0], [1.0, 3.0, 10.0, 1.0]), 50.0),  # right zero
        # Unstable compliances, without a crossing (the mass on a negative
        # spring: -inf, no rotation stabilizes it) and with one (stable
        # closed, then unstable closed).
        (control.tf([1.0], [10.0, 0.0, -2000.0]), 1000.0),
        (control.tf([1.0], [1.0, 1.0, -4.0]), 10.0),
        (control.tf([1.0], [1.0, -0.5, 4.0]), 2.0),
        # A negative low-frequency gain: the phase starts at -180 deg (the
        # closed loop (s + 1)^2 = 10 has a pole at -1 + sqrt(10)).
        (control.tf([-1.0], [1.0, 2.0, 1.0]), 10.0),
    ],
)
def test_the_margin_is_positive_exactly_when_the_loop_is_stable(compliance, stiffness):
    """With or without open-loop unstable poles (counted, P), the margin's
    sign is the closed loop's: the encirclement count decides."""
    margin = human_phase_margin(compliance, _Spring(stiffness))
    unstable_open_loop = int(np.sum(compliance.poles().real > 0))
    assert margin.open_loop_unstable_poles == unstable_open_loop
    assert margin.stable == _closed_loop_stable(compliance, stiffness)
    assert -180.0 < margin.margin_deg <= 180.0 or margin.crossovers == ()
    if not margin.stable:
        assert "unstable pole" in margin.reason


def test_a_negative_low_frequency_gain_takes_the_minus_180_branch():
    """C = -1/(s + 1)^2 against a human of stiffness 10 and -20 deg: |C| =
    1/10 at omega = 3, where C's phase, unwrapped from -180 deg at low
    frequency, is -180 - 2 atan(3) deg; the margin (Definition 2) is
    180 + that - phi = 20 - 2 atan(3) = -123.13 deg: unstable, as the loop
    closed by the spring alone is (a pole at -1 + sqrt(10) = +2.16)."""
    compliance = control.tf([-1.0], [1.0, 2.0, 1.0])
    margin = human_phase_margin(compliance, ComplexStiffnessHuman(10.0, -20.0))
    np.testing.assert_allclose(margin.crossover_rad_s, 3.0, rtol=1e-6)
    expected = 20.0 - 2.0 * math.degrees(math.atan(3.0))
    np.testing.assert_allclose(margin.margin_deg, expected, atol=1e-4)
    np.testing.assert_allclose(expected, -123.13, atol=0.005)
    assert not margin.stable
    poles = np.roots(np.polyadd([1.0, 2.0, 1.0], [-10.0]))
    np.testing.assert_allclose(poles.max(), -1.0 + math.sqrt(10.0), rtol=1e-12)


@pytest.mark.parametrize("phase_lag_deg", [-10.0, -35.0, -60.0, -85.0])
def test_slow_poles_inside_the_grid_and_a_constant_phase_human_count_stable(
    phase_lag_deg,
):
    """C = 1/(M s (s + 0.084)) from 0.1 rad/s up: both poles in the slow
    disk, C's phase -140 deg at its edge, the human's constant phase turning
    by 2 phi round the arc. One crossover near sqrt(K/M), margin about
    -phi: open-loop stable and crossing once, the loop is stable. Measured
    (FRD, P given as 0) and rational (LTI) say the same."""
    M, K = 10.0, 1000.0
    C = control.tf([1.0], [M, 0.084 * M, 0.0])
    omega = np.geomspace(0.1, 1e3, 1600)
    frd = control.frd(C(1j * omega), omega)
    human = ComplexStiffnessHuman(K, phase_lag_deg)
    for m in (
        human_phase_margin(frd, human, omega=omega, open_loop_unstable_poles=0),
        human_phase_margin(C, human, omega=omega),
    ):
        assert m.stable and m.closed_loop_unstable_poles == 0
        assert len(m.crossovers) == 1
        np.testing.assert_allclose(m.margin_deg, -phase_lag_deg, atol=1.0)
