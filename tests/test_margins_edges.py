"""Definition 2 at its edges: discrete-time compliances, unspecified
timebases, exact zeros of the magnitude gap on the grid, touches, no
crossover at all, the low-frequency branch anchor, pole classification at
the tolerance, and max_stable_bandwidth's ladder, bounds and result fields.
Every expected value is a closed form or a hand-made frequency response."""

import math

import control
import numpy as np
import pytest

from exo_drake.frequency.margins import (
    _POINTS_PER_DECADE,
    OneDofCompliance,
    _low_frequency_phase_deg,
    _unstable_poles,
    frequency_grid,
    human_phase_margin,
    max_stable_bandwidth,
)
from exo_drake.human.stiffness import ComplexStiffnessHuman
from exo_drake.machine.actuator import ActuatorModel


class TabulatedHuman:
    """A human given by its compliance on a grid (exact lookup)."""

    def __init__(self, omega, response):
        self._table = dict(
            zip(np.asarray(omega, float), np.asarray(response), strict=True)
        )

    def compliance(self, omega):
        return np.array([self._table[float(w)] for w in np.atleast_1d(omega)])


def _frd(omega, log_gap, phase_deg):
    """An FRD whose log-magnitude over a unit-magnitude human is `log_gap`."""
    omega = np.asarray(omega, float)
    return control.frd(
        np.exp(np.asarray(log_gap, float) + 1j * np.radians(phase_deg)), omega
    )


class _Spring:
    """A pure spring human, H = 1/k."""

    def __init__(self, stiffness):
        self.stiffness = stiffness

    def compliance(self, omega):
        return np.full(np.shape(omega), 1.0 / self.stiffness, complex)


OMEGA5 = np.array([1.0, 2.0, 3.0, 4.0, 5.0])


def test_a_tustin_mass_has_the_continuous_margin_at_the_warped_crossover():
    # Tustin: 1/(M s^2) -> (T/2)^2 (z+1)^2 / (M (z-1)^2), whose response on
    # the unit circle is -(T/2)^2 cot^2(wT/2) / M: phase exactly -180 deg,
    # so the margin is -phi, at tan(wT/2) = (T/2) sqrt(K/M).
    M, K, phi, T = 10.0, 1000.0, -20.0, 1e-3
    C = control.c2d(control.tf([1.0], [M, 0.0, 0.0]), T, method="tustin")
    m = human_phase_margin(C, ComplexStiffnessHuman(K, phi))
    assert m.applicable and m.open_loop_unstable_poles == 0  # z = 1 is marginal
    np.testing.assert_allclose(m.margin_deg, -phi, atol=1e-6)
    w_c = (2.0 / T) * math.atan((T / 2.0) * math.sqrt(K / M))
    np.testing.assert_allclose(m.crossover_rad_s, w_c, rtol=1e-9)


def test_an_unspecified_timebase_is_treated_as_continuous():
    # dt=None (python-control's "unspecified"): the s-plane response, and a
    # stable pole pair with |p| > 1 is not called unstable.
    C = control.tf([1.0], [1.0, 2.0, 5.0], None)  # poles -1 +- 2j
    human = ComplexStiffnessHuman(2.0, -20.0)
    reference = human_phase_margin(control.tf([1.0], [1.0, 2.0, 5.0]), human)
    m = human_phase_margin(C, human)
    assert m.applicable
    np.testing.assert_allclose(m.margin_deg, reference.margin_deg, rtol=1e-12)
    np.testing.assert_allclose(m.crossover_rad_s, reference.crossover_rad_s)


def test_discrete_unstable_poles_are_counted_with_their_growth_rate():
    T = 0.01
    # A complex pair at |z| = 1.2 whose real part (0.6) is inside the circle.
    z = 1.2 * np.exp(1j * np.pi / 3)
    C = control.tf([1.0], np.real(np.poly([z, np.conj(z)])), T)
    growth = np.sort(_unstable_poles(C).real)
    np.testing.assert_allclose(growth, [math.log(1.2) / T] * 2, rtol=1e-9)
    # A real pole at z = 1.5 (P = 1), closed by a stiffness of 100: with a
    # pure spring the closed loop's pole is z = 1.5 - 1 = 0.5, stable, and
    # so is the complex-stiffness human's loop (phi = -20 deg): one
    # encirclement of -1 counted, the margin positive.
    C = control.tf([0.01], [1.0, -1.5], T)
    for human in (
        ComplexStiffnessHuman(100.0, -20.0),
        _Spring(100.0),
    ):
        m = human_phase_margin(C, human)
        assert m.open_loop_unstable_poles == 1 and m.stable
        assert m.closed_loop_unstable_poles == 0 and len(m.crossovers) == 1
    # A gain too small to pull the pole inside (stiffness 40: 1.5 - 0.4):
    # no crossover, unstable, -180 and the count named in the reason.
    m = human_phase_margin(C, _Spring(40.0))
    assert m.crossovers == () and m.margin_deg == -math.inf and not m.stable
    assert "1 unstable pole(s)" in m.reason


def test_continuous_pole_tolerance_is_relative_to_the_fastest_pole():
    # Threshold 1e-9 x max(1, |p|max): +1.8e-9 is growth beside -1.5
    # (threshold 1.5e-9), not beside -100 (threshold 1e-7).
    near = control.ss(np.diag([1.8e-9, -1.5]), [[1.0], [1.0]], [[1.0, 1.0]], [[0.0]])
    far = control.ss(np.diag([1.8e-9, -100.0]), [[1.0], [1.0]], [[1.0, 1.0]], [[0.0]])
    assert _unstable_poles(near).size == 1
    assert _unstable_poles(far).size == 0
    # A static compliance has no poles at all.
    assert _unstable_poles(control.tf([2.0], [1.0])).size == 0


def test_no_crossover_gives_an_infinite_margin_and_no_frequency():
    m = human_phase_margin(_frd(OMEGA5, [1, 1, 2, 1, 1], [-90] * 5), _unit_human())
    assert m.margin_deg == math.inf and math.isnan(m.crossover_rad_s)
    assert m.crossovers == () and m.open_loop_unstable_poles == 0
    # The grid ends where |C/H| is still >= 1: no encirclement count, said.
    assert m.stable and "no encirclement count" in m.reason


def _unit_human(phase_deg=(10.0, 20.0, 30.0, 40.0, 50.0)):
    return TabulatedHuman(OMEGA5, np.exp(1j * np.radians(phase_deg)))


def test_the_crossing_is_interpolated_in_log_frequency_with_both_phases():
    # Gap +1, +1, +1, then -1: one crossover, between 3 and 4 rad/s at
    # t = 1/2 of the log step, the human's phase interpolated there.
    C = _frd(OMEGA5, [1, 1, 1, -1, -1], [-150.0] * 5)
    m = human_phase_margin(C, _unit_human())
    assert len(m.crossovers) == 1
    (c,) = m.crossovers
    np.testing.assert_allclose(c.frequency_rad_s, math.sqrt(12.0), rtol=1e-12)
    np.testing.assert_allclose(c.compliance_phase_deg, -150.0, atol=1e-9)
    np.testing.assert_allclose(c.human_phase_deg, 35.0, atol=1e-9)
    np.testing.assert_allclose(c.margin_deg, -150.0 - 35.0 + 180.0, atol=1e-9)


def _exact(log_gap):
    """An FRD against the unit human whose gap is exactly `log_gap`: real
    data (|-e^g| and |1| are exact, so a zero gap is exactly zero)."""
    return control.frd(-np.exp(np.asarray(log_gap, float)), OMEGA5)


UNIT = TabulatedHuman(OMEGA5, np.ones(5, complex))


@pytest.mark.parametrize(
    ("log_gap", "crossings"),
    [
        ([1, 0, 1, -1, -1], [math.sqrt(12.0)]),  # a touch at 2, then a crossing
        ([-1, -1, -1, 0, -1], []),  # a touch just before the last point
        ([1, 1, 0, -1, -1], [3.0]),  # a crossing exactly on a grid point
        ([0, -1, -1, -1, -1], [1.0]),  # ... on the first one
        ([1, 1, 1, 1, 0], [5.0]),  # ... on the last one
        ([1, 0, 0, -1, -1], [2.0]),  # a flat zero, crossed: once, where it starts
        ([1, 0, -1, 0, 1], [2.0, 4.0]),  # two, and the search goes on after one
        ([-1, 1, 1, 1, 1], [math.sqrt(2.0)]),  # a gap of exactly 1 is no zero
    ],
)
def test_zeros_of_the_gap_on_grid_points(log_gap, crossings):
    m = human_phase_margin(_exact(log_gap), UNIT)
    found = [c.frequency_rad_s for c in m.crossovers]
    np.testing.assert_allclose(found, crossings, rtol=1e-12)


def test_invalid_frd_inputs_are_refused_with_their_reason():
    C = _frd(OMEGA5, [1, 1, 0, -1, -1], [-150.0] * 5)
    with pytest.raises(ValueError, match="omega must be its own grid"):
        human_phase_margin(C, _unit_human(), omega=OMEGA5 * 1.1)
    bad = TabulatedHuman(OMEGA5, [1.0, np.nan, 1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="not finite on the grid"):
        human_phase_margin(C, bad)


@pytest.mark.parametrize(
    ("c", "n", "anchor"),
    [
        (2.0, 1, -90.0),  # c > 0: -90 n
        (0.5, 1, -90.0),  # a small positive c is still positive
        (-2.0, 1, -270.0),  # c < 0: minus 180 more
        (3.0, 2, -180.0),
        (-3.0, 0, -180.0),
    ],
)
def test_the_low_frequency_anchor_is_minus_90n_minus_180_if_c_negative(c, n, anchor):
    omega = np.array([2.0, 4.0])
    response = c * (1j * omega) ** (-n)
    assert _low_frequency_phase_deg(omega, response) == anchor


def test_the_anchor_reads_c_from_the_first_point():
    # Slope -1, but the second point's phase turned by 100 degrees: c is
    # taken at omega[0] (positive), not at omega[1].
    omega = np.array([2.0, 4.0])
    response = np.array([1.0 / (2j), 0.25 * np.exp(1j * np.radians(100)) / 1j])
    assert _low_frequency_phase_deg(omega, response) == -90.0


@pytest.mark.parametrize(
    ("system", "low", "high"),
    [
        (control.tf([1.0], [1.0, 0.1]), 1e-3, 10.0),  # pole 0.1: 1/100 .. 100x
        (control.tf([1.0], [1.0, 1e-9]), 1e-3, 1e3),  # 1e-9 is not a scale
    ],
)
def test_the_grid_ends_follow_the_poles(system, low, high):
    grid = frequency_grid(system)
    np.testing.assert_allclose([grid[0], grid[-1]], [low, high], rtol=1e-12)


def test_a_nyquist_capped_grid_still_spans_three_decades():
    # Pole at 10 rad/s, dt 0.1: high = 0.999 pi / dt, low = high / 1000.
    system = control.c2d(control.tf([10.0], [1.0, 10.0]), 0.1, method="zoh")
    grid = frequency_grid(system)
    high = 0.999 * math.pi / 0.1
    np.testing.assert_allclose([grid[0], grid[-1]], [high / 1e3, high], rtol=1e-12)


def _one_dof(**kwargs):
    return OneDofCompliance(
        mass=30.0,
        alpha0=3.0,
        zeta=0.7,
        actuator=ActuatorModel(125.0, 0.7, 0.003),
        **kwargs,
    )


def test_one_dof_compliance_uses_the_given_grid_or_its_documented_default():
    default = _one_dof()(2.0)
    np.testing.assert_allclose(
        default.omega, np.geomspace(1e-3, 1e4, 7 * _POINTS_PER_DECADE), rtol=1e-12
    )
    omega = np.geomspace(0.5, 50.0, 300)
    np.testing.assert_allclose(_one_dof(omega=omega)(2.0).omega, omega, rtol=0)


class _Counted:
    """A bandwidth -> compliance map that counts its calls."""

    def __init__(self, compliance_of_bandwidth):
        self.of, self.calls = compliance_of_bandwidth, []

    def __call__(self, lam):
        self.calls.append(lam)
        return self.of(lam)


def test_a_target_held_over_the_whole_range_gives_inf_and_its_fields():
    # A pure mass: margin -phi = 20 deg at every bandwidth.
    mass = _Counted(lambda lam: control.tf([1.0], [10.0, 0.0, 0.0]))
    human = ComplexStiffnessHuman(1000.0, -20.0)
    result = max_stable_bandwidth(mass, human, bandwidth_range=(1.0, 8.0))
    assert result.bandwidth == math.inf
    assert result.target_margin_deg == 0.0  # the default target
    assert mass.calls == [1.0, 2.0, 4.0, 8.0]  # the doubling ladder
    assert result.evaluations == 4
    np.testing.assert_allclose(result.margin.margin_deg, 20.0, atol=1e-9)


def test_a_margin_equal_to_the_target_keeps_it():
    # Margin 20 deg at bandwidths <= 2, -10 deg above: with the target at
    # exactly 20 the low end is accepted and 2 is the limit, exactly.
    def compliance(lam):
        return control.tf([1.0], [10.0, 0.0, 0.0]) * (1.0 if lam <= 2.0 else -1.0)

    counted = _Counted(compliance)
    human = ComplexStiffnessHuman(1000.0, -20.0)
    target = human_phase_margin(compliance(1.0), human).margin_deg
    result = max_stable_bandwidth(
        counted, human, target_margin_deg=target, bandwidth_range=(1.0, 64.0)
    )
    assert result.bandwidth == 2.0
    assert result.target_margin_deg == target
    assert result.evaluations == len(counted.calls)
    np.testing.assert_allclose(result.margin.margin_deg, target, rtol=0)


@pytest.mark.parametrize("target", [-180.5, 180.5, -1000.0, 1000.0])
def test_target_margin_outside_plus_minus_180_is_refused(target):
    with pytest.raises(ValueError, match="target_margin_deg must be in"):
        max_stable_bandwidth(
            _one_dof(), ComplexStiffnessHuman(1e4, -20.0), target_margin_deg=target
        )


def test_the_target_range_ends_are_accepted():
    mass = lambda lam: control.tf([1.0], [10.0, 0.0, 0.0])  # noqa: E731
    human = ComplexStiffnessHuman(1000.0, -20.0)
    low = max_stable_bandwidth(
        mass, human, target_margin_deg=-180.0, bandwidth_range=(1.0, 2.0)
    )
    assert low.bandwidth == math.inf
    with pytest.raises(ValueError, match="already"):  # 20 < 180: refused later
        max_stable_bandwidth(mass, human, target_margin_deg=180.0)


def test_an_empty_bandwidth_range_is_refused():
    with pytest.raises(ValueError, match="0 < low < high"):
        max_stable_bandwidth(
            _one_dof(), ComplexStiffnessHuman(1e4, -20.0), bandwidth_range=(1.0, 1.0)
        )
