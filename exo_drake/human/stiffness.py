"""The operator as a complex-stiffness spring (Definition 2, Sec. III-A).

The exact model is a frequency-domain one: the human compliance
H(j omega) = K_h^-1 exp(j phi pi/180) has constant magnitude and constant
phase lag phi (-90 < phi < 0 degrees) at every frequency. It is not causal,
so a time-domain simulation needs a rational realization.

Realization, and why it cannot be exact in both magnitude and phase. A
stable, minimum-phase rational stiffness Z(s) obeys Bode's gain-phase
relation: a phase lead held at |phi| over a band forces the magnitude to
rise there as omega^nu with nu = |phi| / 90. (Non-minimum-phase factors only
add lag, and an unstable Z is not a spring.) So we keep the phase, which
decides stability, and let the magnitude follow the forced slope:
ConstantPhaseStiffness realizes K_h (s / omega_c)^nu with Oustaloup's
recursive pole-zero ladder over `fit_decades` around the centre omega_c.
With the defaults (9 pole-zero pairs over 6 decades) the phase is within
0.6 degrees of phi over the two decades [omega_c/10, 10 omega_c] for every
phi in (-90, 0), and the magnitude is exact at omega_c, within about 5 %
(5.2 % at phi = -20 degrees, ripple included) over omega_c * 10^(+-0.0212/nu)
(about +-0.1 decade at phi = -20 degrees), and off by a factor 10^(+-nu) at
the two-decade edges. `accuracy()` measures both on any band. Centre the
realization at the human crossover frequency (where the margin is decided)
and the realized and exact human phase margins agree to within the phase
accuracy.
"""

import math
import sys
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from exo_drake.math.state_space import StateSpaceLeafMixin, StateSpaceMatrices
from exo_drake.math.validation import require_in_range, require_int_in_range

__all__ = [
    "HumanConfig",
    "ComplexStiffnessHuman",
    "ConstantPhaseStiffness",
    "RealizationAccuracy",
    "HumanSpring",
    "HumanSpring_",
]


@dataclass(frozen=True)
class ComplexStiffnessHuman:
    """The exact complex-stiffness human of Definition 2.

    Args:
        stiffness: K_h, N/m (or N*m/rad for a rotational axis), > 0.
        phase_lag_deg: phi, degrees, -90 < phi < 0 (the paper's unit).
    """

    stiffness: float
    phase_lag_deg: float

    def __post_init__(self):
        object.__setattr__(
            self,
            "stiffness",
            require_in_range("stiffness", self.stiffness, low=0.0, low_inclusive=False),
        )
        object.__setattr__(
            self,
            "phase_lag_deg",
            require_in_range(
                "phase_lag_deg",
                self.phase_lag_deg,
                low=-90.0,
                high=0.0,
                low_inclusive=False,
                high_inclusive=False,
            ),
        )

    def compliance(self, omega):
        """H(j omega) = K_h^-1 exp(j phi pi / 180), for omega > 0 (rad/s)."""
        omega = np.asarray(omega, float)
        value = np.exp(1j * math.radians(self.phase_lag_deg)) / self.stiffness
        return np.full(omega.shape, value, complex)

    def stiffness_response(self, omega):
        """The complex stiffness 1 / H(j omega), N/m."""
        return 1.0 / self.compliance(omega)

    def realize(self, centre, *, sections=4, fit_decades=6.0):
        """A rational realization centred at `centre` rad/s (see the module)."""
        return ConstantPhaseStiffness(self, centre, sections, fit_decades)


@dataclass
class HumanConfig:
    """The operator as a scenario states it: one complex stiffness per axis
    of the human loop (the testbed's one axis; the backpack's six, torque
    first) with one phase lag, and how each is realized for simulation."""

    # Complex stiffness magnitude K_h per axis, N/m (or N m/rad for a
    # rotation); assumed: cuff or backpack straps, soft tissue and posture
    # control.
    stiffness: list[float] = field(default_factory=lambda: [10000.0])
    # Constant phase lag phi of every axis, degrees, in (-90, 0).
    phase_lag_deg: float = -20.0
    # Centre of the rational realizations, rad/s (near the crossover, where
    # the margin is decided); 0: at the human crossover of the exact model,
    # where a one-DOF testbed can compute it.
    realization_centre: float = 0.0
    # Oustaloup sections (a realization has 2 N + 1 states) and the width
    # of the fit, decades. A narrow ladder keeps the static stiffness near
    # K_h: it is K_h * 10^(-nu * fit_decades / 2).
    realization_sections: int = 4
    realization_fit_decades: float = 6.0

    def validate(self, prefix="human.", axes=None):
        """Raises ValueError naming the bad field; returns self. `axes`:
        the number of stiffness entries the diagram needs."""
        if axes is not None and len(self.stiffness) != axes:
            raise ValueError(
                f"{prefix}stiffness must have {axes} entries, got {self.stiffness!r}"
            )
        for i, k in enumerate(self.stiffness):
            require_in_range(f"{prefix}stiffness[{i}]", k, low=0.0, low_inclusive=False)
        require_in_range(
            f"{prefix}phase_lag_deg",
            self.phase_lag_deg,
            low=-90.0,
            high=0.0,
            low_inclusive=False,
            high_inclusive=False,
        )
        require_in_range(
            f"{prefix}realization_centre", self.realization_centre, low=0.0
        )
        require_int_in_range(
            f"{prefix}realization_sections", self.realization_sections, low=1, high=10
        )
        require_in_range(
            f"{prefix}realization_fit_decades",
            self.realization_fit_decades,
            low=0.0,
            low_inclusive=False,
        )
        return self

    def exact(self, axis=0):
        """The ComplexStiffnessHuman of one axis."""
        return ComplexStiffnessHuman(self.stiffness[axis], self.phase_lag_deg)

    def realized(self, axis=0, centre=None):
        """The rational realization of one axis (at `centre` rad/s, default
        realization_centre)."""
        return self.exact(axis).realize(
            self.realization_centre if centre is None else centre,
            sections=self.realization_sections,
            fit_decades=self.realization_fit_decades,
        )


@dataclass(frozen=True)
class RealizationAccuracy:
    """Worst-case error of a realization against the exact model on a band."""

    band_rad_s: tuple
    max_phase_error_deg: float
    max_magnitude_error: float  # relative: max | |Z_r| / K_h - 1 |


@dataclass(frozen=True)
class ConstantPhaseStiffness:
    """Rational stiffness Z_r(s) ~= K_h (s / centre)^nu, nu = -phi / 90.

    Oustaloup's approximation: 2 * sections + 1 real pole-zero pairs spread
    geometrically over `fit_decades` around `centre`, scaled so that
    |Z_r(j centre)| = K_h exactly. Stable, minimum phase, biproper.

    Args:
        human: the exact model realized.
        centre: omega_c, rad/s, > 0 (choose the human crossover frequency).
        sections: N, 1..10; the realization has 2N + 1 states.
        fit_decades: width of the pole-zero ladder, decades, in [2, 12].
    """

    human: ComplexStiffnessHuman
    centre: float
    sections: int = 4
    fit_decades: float = 6.0

    def __post_init__(self):
        if not isinstance(self.human, ComplexStiffnessHuman):
            raise ValueError(
                f"human must be a ComplexStiffnessHuman, got {self.human!r}"
            )
        object.__setattr__(
            self,
            "centre",
            require_in_range("centre", self.centre, low=0.0, low_inclusive=False),
        )
        object.__setattr__(
            self,
            "sections",
            require_int_in_range("sections", self.sections, low=1, high=10),
        )
        object.__setattr__(
            self,
            "fit_decades",
            require_in_range("fit_decades", self.fit_decades, low=2.0, high=12.0),
        )

    @property
    def order(self):
        """Number of states: 2 * sections + 1."""
        return 2 * self.sections + 1

    @property
    def nu_exponent(self):
        """nu = |phi| / 90: the slope of |Z_r| in decades per decade."""
        return -self.human.phase_lag_deg / 90.0

    def zeros_and_poles(self):
        """(zeros, poles) as positive corner frequencies, rad/s."""
        nu, n = self.nu_exponent, self.sections
        low = self.centre * 10.0 ** (-self.fit_decades / 2)
        ratio = 10.0**self.fit_decades
        k = np.arange(-n, n + 1)
        zeros = low * ratio ** ((k + n + 0.5 * (1 - nu)) / (2 * n + 1))
        poles = low * ratio ** ((k + n + 0.5 * (1 + nu)) / (2 * n + 1))
        return zeros, poles

    def _unscaled_response(self, omega):
        z, p = self.zeros_and_poles()
        s = 1j * np.asarray(omega, float)[..., None]
        return np.prod((s + z) / (s + p), axis=-1)

    @property
    def gain(self):
        """High-frequency gain, chosen so that |Z_r(j centre)| = K_h."""
        return self.human.stiffness / abs(self._unscaled_response(self.centre))

    def stiffness_response(self, omega):
        """Z_r(j omega), N/m."""
        return self.gain * self._unscaled_response(omega)

    def compliance(self, omega):
        """1 / Z_r(j omega): the realized human compliance, m/N."""
        return 1.0 / self.stiffness_response(omega)

    def state_space(self):
        """(A, B, C, D) of Z_r as a cascade of first-order sections.

        Section i is (s + z_i)/(s + p_i) = 1 + (z_i - p_i)/(s + p_i); the
        cascade is well conditioned where the expanded polynomial is not.
        """
        z, p = self.zeros_and_poles()
        n = len(z)
        A = np.zeros((n, n))
        B = np.zeros((n, 1))
        C = np.zeros((1, n))
        # Section i sees u_i = (output of section i-1), y_i = x_i (z_i - p_i) + u_i.
        # Propagate: u_i = sum_{j<i} (z_j - p_j) x_j + u.
        for i in range(n):
            A[i, i] = -p[i]
            A[i, :i] = z[:i] - p[:i]
            B[i, 0] = 1.0
        C[0, :] = z - p
        D = np.ones((1, 1))
        return StateSpaceMatrices(A, B, self.gain * C, self.gain * D)

    def to_control(self):
        """Z_r(s) as a python-control StateSpace (force per displacement)."""
        return self.state_space().to_control()

    def accuracy(self, band_rad_s=None, num=2001):
        """Worst phase and magnitude error against the exact model on a band
        (default: the two decades [centre / 10, centre * 10])."""
        lo, hi = band_rad_s or (self.centre / 10.0, self.centre * 10.0)
        omega = np.geomspace(lo, hi, num)
        Z = self.stiffness_response(omega)
        phase_error = np.degrees(np.angle(Z)) + self.human.phase_lag_deg
        magnitude_error = np.abs(Z) / self.human.stiffness - 1.0
        return RealizationAccuracy(
            (float(lo), float(hi)),
            float(np.max(np.abs(phase_error))),
            float(np.max(np.abs(magnitude_error))),
        )


@TemplateSystem.define("HumanSpring_", scope=sys.modules[__name__])
def HumanSpring_(T):
    class Impl(StateSpaceLeafMixin, LeafSystem_[T]):
        """The operator's force on the interface, n decoupled axes.

        .. pydrake_system::

            name: HumanSpring
            input_ports:
            - human_equilibrium_position
            - interface_position
            output_ports:
            - human_force

        human_force_i = Z_i(s) [human_equilibrium_position_i -
        interface_position_i]: the realized complex stiffness pulls the
        interface toward the operator's intended equilibrium. Units per axis:
        m and N (or rad and N*m for a rotational axis).

        Args:
            stiffnesses: one realization (ConstantPhaseStiffness, or any
                object with a continuous `state_space()`) per axis.
            period: 0 for the continuous form; > 0 for the discrete form at
                that sample period (zero-order hold), s.
        """

        def _construct(self, stiffnesses, period=0.0, converter=None):
            LeafSystem_[T].__init__(self, converter)
            stiffnesses = tuple(stiffnesses)
            if not stiffnesses:
                raise ValueError("stiffnesses must name at least one axis")
            for i, z in enumerate(stiffnesses):
                if not hasattr(z, "state_space"):
                    raise ValueError(
                        f"stiffnesses[{i}] must provide state_space(), got {z!r}"
                    )
            period = require_in_range("period", period, low=0.0)
            self._stiffnesses = stiffnesses
            self._period = period
            n = len(stiffnesses)
            self._equilibrium_port = self.DeclareVectorInputPort(
                "human_equilibrium_position", n
            )
            self._interface_port = self.DeclareVectorInputPort("interface_position", n)
            matrices = StateSpaceMatrices.block_diagonal(
                [z.state_space() for z in stiffnesses]
            )
            if period > 0.0:
                matrices = matrices.discretized(period, "zoh")
            self._human_force_port = self._declare_state_space(matrices, "human_force")

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._stiffnesses, other._period, converter)

        def _state_space_input(self, context):
            equilibrium = self._equilibrium_port.Eval(context)
            interface = self._interface_port.Eval(context)
            if T is float:  # (np.errstate costs ~2 us a call)
                return equilibrium - interface
            with np.errstate(all="ignore"):  # see StateSpaceLeafMixin._affine
                return equilibrium - interface

        @property
        def stiffnesses(self):
            return self._stiffnesses

        def axis_state_space(self, i):
            """Z_i as this system realizes it (StateSpaceMatrices: discrete
            by zero-order hold at its period, or continuous)."""
            matrices = self._stiffnesses[i].state_space()
            if self._period > 0.0:
                matrices = matrices.discretized(self._period, "zoh")
            return matrices

        def get_human_equilibrium_position_input_port(self):
            return self._equilibrium_port

        def get_interface_position_input_port(self):
            return self._interface_port

        def get_human_force_output_port(self):
            return self._human_force_port

    return Impl


HumanSpring = HumanSpring_[None]
