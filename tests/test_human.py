"""The complex-stiffness human, its rational realization and HumanSpring."""

import math

import control
import numpy as np
import pytest
from pydrake.systems.primitives import Linearize

from exo_drake.human.stiffness import (
    ComplexStiffnessHuman,
    ConstantPhaseStiffness,
    HumanSpring,
)

PHASE_LAGS = [-2.0, -5.0, -20.0, -45.0, -80.0]


def test_exact_model_has_constant_magnitude_and_phase():
    human = ComplexStiffnessHuman(8000.0, -20.0)
    omega = np.geomspace(1e-3, 1e3, 20)
    H = human.compliance(omega)
    np.testing.assert_allclose(np.abs(H), 1 / 8000.0, rtol=1e-14)
    np.testing.assert_allclose(np.degrees(np.angle(H)), -20.0, atol=1e-12)
    np.testing.assert_allclose(human.stiffness_response(omega) * H, 1.0, rtol=1e-14)


@pytest.mark.parametrize(
    "stiffness, phase, name",
    [
        (0.0, -20.0, "stiffness"),
        (float("nan"), -20.0, "stiffness"),
        (1000.0, 0.0, "phase_lag_deg"),
        (1000.0, -90.0, "phase_lag_deg"),
        (1000.0, 10.0, "phase_lag_deg"),
        (1000.0, float("nan"), "phase_lag_deg"),
    ],
)
def test_exact_model_rejects_bad_parameters(stiffness, phase, name):
    with pytest.raises(ValueError, match=name):
        ComplexStiffnessHuman(stiffness, phase)


@pytest.mark.parametrize("phase", PHASE_LAGS)
def test_realization_phase_within_stated_accuracy_over_two_decades(phase):
    human = ComplexStiffnessHuman(5000.0, phase)
    realization = human.realize(12.0)
    accuracy = realization.accuracy()
    assert accuracy.band_rad_s == pytest.approx((1.2, 120.0))
    # Stated in exo_drake.human.stiffness: 0.6 degrees over the two decades.
    assert accuracy.max_phase_error_deg < 0.6
    # Magnitude: exact at the centre, and otherwise the slope Bode's
    # gain-phase relation forces on a constant phase: (omega/centre)^nu.
    np.testing.assert_allclose(
        abs(realization.stiffness_response(12.0)), 5000.0, rtol=1e-12
    )
    omega = np.geomspace(1.2, 120.0, 101)
    nu = -phase / 90.0
    np.testing.assert_allclose(
        np.abs(realization.stiffness_response(omega)),
        5000.0 * (omega / 12.0) ** nu,
        rtol=0.02,
    )
    np.testing.assert_allclose(accuracy.max_magnitude_error, 10**nu - 1, rtol=0.03)


def test_small_phase_lag_meets_magnitude_and_phase_over_two_decades():
    # Where the forced slope is small enough (|phi| <= 1.9 deg), both the 2
    # degree and the 5 % figures hold over two decades.
    accuracy = ComplexStiffnessHuman(5000.0, -1.9).realize(10.0).accuracy()
    assert accuracy.max_phase_error_deg < 2.0
    assert accuracy.max_magnitude_error < 0.05


@pytest.mark.parametrize("phase", PHASE_LAGS)
def test_realization_is_stable_minimum_phase_and_matches_its_state_space(phase):
    realization = ComplexStiffnessHuman(5000.0, phase).realize(3.0)
    ss = realization.to_control()
    assert ss.nstates == realization.order == 9
    assert np.all(np.real(ss.poles()) < 0)
    zeros, poles = realization.zeros_and_poles()
    assert np.all(zeros > 0) and np.all(poles > 0)  # LHP corners
    omega = np.geomspace(1e-3, 1e4, 50)
    np.testing.assert_allclose(
        np.squeeze(ss(1j * omega)), realization.stiffness_response(omega), rtol=1e-9
    )
    zpk = realization.gain * control.zpk(-zeros, -poles, 1.0)
    np.testing.assert_allclose(
        np.squeeze(zpk(1j * omega)), realization.stiffness_response(omega), rtol=1e-9
    )


def test_realization_rejects_bad_parameters():
    human = ComplexStiffnessHuman(5000.0, -20.0)
    with pytest.raises(ValueError, match="centre"):
        ConstantPhaseStiffness(human, 0.0)
    with pytest.raises(ValueError, match="sections"):
        ConstantPhaseStiffness(human, 1.0, sections=0)
    with pytest.raises(ValueError, match="fit_decades"):
        ConstantPhaseStiffness(human, 1.0, fit_decades=1.0)
    with pytest.raises(ValueError, match="human"):
        ConstantPhaseStiffness("human", 1.0)


def test_human_spring_pulls_toward_equilibrium():
    r1 = ComplexStiffnessHuman(5000.0, -20.0).realize(10.0)
    r2 = ComplexStiffnessHuman(300.0, -35.0).realize(4.0)
    spring = HumanSpring([r1, r2])
    names = [spring.get_input_port(i).get_name() for i in range(2)]
    assert names == ["human_equilibrium_position", "interface_position"]
    assert spring.get_output_port(0).get_name() == "human_force"
    context = spring.CreateDefaultContext()
    for i in range(2):
        spring.get_input_port(i).FixValue(context, np.zeros(2))
    omega = np.geomspace(0.1, 100.0, 30)
    for port, sign in [
        ("human_equilibrium_position", 1.0),
        ("interface_position", -1.0),
    ]:
        lin = Linearize(
            spring,
            context,
            input_port_index=spring.GetInputPort(port).get_index(),
            output_port_index=spring.get_output_port(0).get_index(),
        )
        G = control.ss(lin.A(), lin.B(), lin.C(), lin.D())(1j * omega)
        np.testing.assert_allclose(
            G[0, 0], sign * r1.stiffness_response(omega), rtol=1e-9
        )
        np.testing.assert_allclose(
            G[1, 1], sign * r2.stiffness_response(omega), rtol=1e-9
        )
        np.testing.assert_allclose(G[0, 1], 0.0, atol=1e-12)
    assert spring.ToAutoDiffXd().num_continuous_states() == 18


def test_discrete_human_spring_is_zoh_of_realization():
    r = ComplexStiffnessHuman(5000.0, -20.0).realize(10.0)
    period = 0.001
    spring = HumanSpring([r], period=period)
    expected = control.sample_system(r.to_control(), period, "zoh")
    omega = np.geomspace(0.1, 0.9 * math.pi / period, 30)
    z = np.exp(1j * omega * period)
    ss = spring._ss.to_control()
    np.testing.assert_allclose(np.squeeze(ss(z)), np.squeeze(expected(z)), rtol=1e-9)
    assert spring.num_discrete_state_groups() == 1


@pytest.mark.parametrize(
    ("field", "value", "accepted"),
    [
        ("phase_lag_deg", 0.0, False),  # (-90, 0), open at both ends
        ("phase_lag_deg", -90.0, False),
        ("phase_lag_deg", 0.5, False),
        ("phase_lag_deg", -89.5, True),
        ("realization_fit_decades", 0.0, False),  # (0, inf)
        ("realization_fit_decades", 0.5, True),
        ("realization_sections", 0, False),  # [1, 10]
        ("realization_sections", 1, True),
        ("realization_sections", 10, True),
        ("realization_sections", 11, False),
    ],
)
def test_human_config_ranges_at_their_ends(field, value, accepted):
    from dataclasses import replace

    from exo_drake.human.stiffness import HumanConfig

    config = replace(HumanConfig(), **{field: value})
    if accepted:
        assert config.validate() is config
    else:
        with pytest.raises(ValueError, match=field):
            config.validate()


@pytest.mark.parametrize(("sections", "accepted"), [(1, True), (10, True), (11, False)])
def test_realization_sections_range_at_its_ends(sections, accepted):
    human = ComplexStiffnessHuman(1000.0, -20.0)
    if accepted:
        assert (
            ConstantPhaseStiffness(human, 1.0, sections=sections).sections == sections
        )
    else:
        with pytest.raises(ValueError, match="sections"):
            ConstantPhaseStiffness(human, 1.0, sections=sections)


@pytest.mark.parametrize(
    ("value", "accepted"), [(0.0, False), (-1.0, False), (0.5, True)]
)
def test_each_stiffness_entry_is_checked_by_name_at_zero(value, accepted):
    from exo_drake.human.stiffness import HumanConfig

    config = HumanConfig(stiffness=[400.0, 400.0, value])
    if accepted:
        assert config.validate() is config
    else:
        with pytest.raises(ValueError, match=r"human\.stiffness\[2\] must be in"):
            config.validate()


@pytest.mark.parametrize(("decades", "accepted"), [(12.0, True), (12.5, False)])
def test_fit_decades_top_end(decades, accepted):
    human = ComplexStiffnessHuman(1000.0, -20.0)
    if accepted:
        assert ConstantPhaseStiffness(human, 1.0, fit_decades=decades).fit_decades == 12
    else:
        with pytest.raises(ValueError, match="fit_decades"):
            ConstantPhaseStiffness(human, 1.0, fit_decades=decades)


def test_the_realization_settings_reach_the_realization():
    from exo_drake.human.stiffness import HumanConfig

    config = HumanConfig(
        stiffness=[1000.0], realization_sections=2, realization_fit_decades=3.0
    )
    realized = config.realized(centre=5.0)
    assert (realized.sections, realized.fit_decades, realized.centre) == (2, 3.0, 5.0)
    assert realized.order == 5
    direct = ComplexStiffnessHuman(1000.0, -20.0).realize(5.0, fit_decades=3.0)
    assert direct.fit_decades == 3.0


def test_the_stiffness_response_has_the_frequency_grids_shape():
    human = ComplexStiffnessHuman(1000.0, -20.0)
    response = human.stiffness_response(np.ones((2, 3)))
    assert response.shape == (2, 3)
    np.testing.assert_allclose(
        response, 1000.0 * np.exp(1j * np.radians(20.0)), rtol=1e-14
    )


def test_accuracy_is_the_worst_error_on_a_dense_band():
    realization = ComplexStiffnessHuman(1000.0, -20.0).realize(5.0, sections=2)
    omega = np.geomspace(0.5, 50.0, 200001)  # the default band, 100x denser
    Z = realization.stiffness_response(omega)
    phase = np.max(np.abs(np.degrees(np.angle(Z)) - 20.0))
    magnitude = np.max(np.abs(np.abs(Z) / 1000.0 - 1.0))
    accuracy = realization.accuracy()
    assert accuracy.band_rad_s == (0.5, 50.0)
    np.testing.assert_allclose(accuracy.max_phase_error_deg, phase, rtol=1e-4)
    np.testing.assert_allclose(accuracy.max_magnitude_error, magnitude, rtol=1e-4)


def test_the_realized_compliance_is_the_human_one_at_the_centre():
    # |Z_r(j centre)| = K_h by its scaling, and its phase is phi to the
    # realization's accuracy: the realized compliance there is 1/K_h, -phi.
    realization = ComplexStiffnessHuman(1000.0, -20.0).realize(5.0)
    H = realization.compliance(np.array([5.0, 5.0]))
    assert H.shape == (2,)
    np.testing.assert_allclose(np.abs(H), 1e-3, rtol=1e-12)
    error = realization.accuracy().max_phase_error_deg
    np.testing.assert_allclose(np.degrees(np.angle(H)), -20.0, atol=error + 1e-9)
