"""Amplification shaping: the controller K(s) of Sec. III and its LeafSystem.

The paper's one-parameter amplification shape (eqs. 12-15) maps a cuff force
measurement to the desired amplification task force (eqs. 16-17):

    alpha_hat(s) = (s^2 + 2 zeta w_z s + w_z^2) / (s^2 + 2 zeta w_p s + w_p^2)
    K(s) = alpha_hat(s) - 1,    w_p = bandwidth (lambda),  w_z^2 = alpha0 w_p^2.
"""

import functools
import math
import sys
from dataclasses import dataclass

import control
import numpy as np
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from exo_drake.math.spatial_force import values_of
from exo_drake.math.state_space import (
    DISCRETIZATION_METHODS,
    StateSpaceLeafMixin,
    StateSpaceMatrices,
)
from exo_drake.math.validation import require_in_range

__all__ = [
    "AmplificationShape",
    "AmplificationFilter",
    "AmplificationFilter_",
    "lag_compensator_equivalent",
]


@dataclass(frozen=True)
class AmplificationShape:
    """The second-order lag amplification shape of eqs. 12 and 15.

    Args:
        alpha0: steady-state amplification rate, >= 1 (1 means no
            amplification: K(s) = 0, gravity compensation only).
        bandwidth: the amplification bandwidth lambda = omega_p, rad/s, > 0.
        zeta: damping ratio of both the pole and the zero pair, > 0.
    """

    alpha0: float
    bandwidth: float
    zeta: float

    def __post_init__(self):
        object.__setattr__(
            self, "alpha0", require_in_range("alpha0", self.alpha0, low=1.0)
        )
        object.__setattr__(
            self,
            "bandwidth",
            require_in_range("bandwidth", self.bandwidth, low=0.0, low_inclusive=False),
        )
        object.__setattr__(
            self,
            "zeta",
            require_in_range("zeta", self.zeta, low=0.0, low_inclusive=False),
        )

    @property
    def zero_frequency(self):
        """omega_z = sqrt(alpha0) * lambda, rad/s (eq. 15)."""
        return math.sqrt(self.alpha0) * self.bandwidth

    def controller_tf(self):
        """K(s) of eq. 15 (strictly proper), as a python-control TransferFunction."""
        a0, lam, z = self.alpha0, self.bandwidth, self.zeta
        num = [2.0 * z * (math.sqrt(a0) - 1.0) * lam, (a0 - 1.0) * lam**2]
        return control.tf(num, [1.0, 2.0 * z * lam, lam**2])

    def desired_amplification_tf(self):
        """alpha_hat(s) of eq. 12 (= 1 + K(s), eq. 11)."""
        wz, wp, z = self.zero_frequency, self.bandwidth, self.zeta
        return control.tf([1.0, 2.0 * z * wz, wz**2], [1.0, 2.0 * z * wp, wp**2])

    def realized_amplification_tf(self, eta):
        """alpha(s) = 1 + eta(s) K(s) of eq. 9, for an actuator model eta(s).

        `eta` is any python-control LTI system (for a time delay, a Pade
        approximant: see ActuatorModel.eta_tf).
        """
        return 1 + eta * self.controller_tf()

    def realized_amplification_response(self, omega, actuator):
        """alpha(j omega) of eq. 9 with the actuator's exact time delay."""
        K = self.controller_tf()(1j * omega)
        return 1.0 + actuator.frequency_response(omega) * K


def lag_compensator_equivalent(alpha0, k_G, z_G, p_G, eta=None):
    """The amplification of the earlier lag-compensator design (Appendix A).

    The compensator G(s) = k_G (s + z_G)/(s + p_G) (eq. 46) drives the ideal
    amplification error (alpha0 - 1) F_H - eta F_A to zero, which is the
    amplification controller K(s) = (alpha0 - 1) G / (1 + G eta) (eqs. 45,
    47). Returns (K, alpha) with alpha = 1 + eta K; for eta = None (an ideal
    actuator, eta = 1) alpha equals eq. 48.

    Args:
        alpha0: amplification target of the error signal, >= 1.
        k_G: compensator gain, > 0.
        z_G: compensator zero, rad/s, > 0.
        p_G: compensator pole, rad/s, > 0.
        eta: actuator model as a python-control LTI, or None for eta = 1.
    """
    alpha0 = require_in_range("alpha0", alpha0, low=1.0)
    k_G = require_in_range("k_G", k_G, low=0.0, low_inclusive=False)
    z_G = require_in_range("z_G", z_G, low=0.0, low_inclusive=False)
    p_G = require_in_range("p_G", p_G, low=0.0, low_inclusive=False)
    G = control.tf([k_G, k_G * z_G], [1.0, p_G])
    if eta is None:
        eta = control.tf([1.0], [1.0])
    K = control.minreal((alpha0 - 1.0) * control.feedback(G, eta), verbose=False)
    alpha = control.minreal(1 + eta * K, verbose=False)
    return K, alpha


def _axis_blocks(shapes):
    """Each axis's K_i(s) realized (StateSpaceMatrices; K = 0 for None)."""
    return [
        StateSpaceMatrices.from_siso(
            shape.controller_tf() if shape is not None else control.tf([0.0], [1.0])
        )
        for shape in shapes
    ]


def _realized_bandwidths(shapes, realized_at):
    """Each axis's realization bandwidth, rad/s: `realized_at` (one for all
    axes, or one per axis), else the shape's (1.0 for an axis off)."""
    if realized_at is None:
        return np.array([1.0 if s is None else s.bandwidth for s in shapes])
    values = np.broadcast_to(np.asarray(realized_at, float), (len(shapes),)).copy()
    for value in values:
        require_in_range("realized_at", value, low=0.0, low_inclusive=False)
    return values


def _floats(value):
    """A parameter's values as floats (an AutoDiffXd one by its value)."""
    return value if value.dtype == float else values_of(value)


def _shapes_at(shapes, realized):
    """The shapes with each bandwidth at its realization's."""
    return tuple(
        None if s is None else AmplificationShape(s.alpha0, float(r), s.zeta)
        for s, r in zip(shapes, realized, strict=True)
    )


@TemplateSystem.define("AmplificationFilter_", scope=sys.modules[__name__])
def AmplificationFilter_(T):
    class Impl(StateSpaceLeafMixin, LeafSystem_[T]):
        """A diagonal bank of amplification filters K_i(s) (eqs. 16-17).

        .. pydrake_system::

            name: AmplificationFilter
            input_ports:
            - cuff_wrench
            - bandwidth_scale (optional)
            output_ports:
            - desired_task_wrench
            - bandwidth_scale_refused

        Both ports are n-vectors, one entry per amplification axis, expressed
        in the amplification task frame (the hip frame on the exoskeleton;
        in Drake's SpatialForce order, torque first, when n = 6), in N or
        N*m. Axis i is filtered by K_i(s) of `shapes[i]`; None switches it
        off (K_i = 0: no amplification, gravity compensation still acts).

        `bandwidth_scale` (optional, unconnected: 1) scales every axis's
        bandwidth lambda by sigma in (0, 1] (the VibrationWatchdog's
        output). K(s; sigma lambda) = K(s / sigma; lambda), so any
        realization scales as A -> sigma A, B -> sigma B with C, D fixed: a
        time warp of the filter, stable for any sigma > 0 and continuous in
        its output when sigma steps. The discrete form re-discretizes for
        each new sigma (cached). A sigma outside (0, 1] or not finite is
        refused at run time: the filter then runs at sigma = 1 and
        `bandwidth_scale_refused` is 1 (else 0). (An AutoDiff sigma enters by its value:
        the scale is a supervisor's setting, not a signal to linearize.)

        The bandwidth is a numeric parameter of the Context, one entry per
        axis (rad/s; an axis switched off ignores its entry): set_bandwidth,
        get_bandwidth. Its default is each shape's own. The states are in
        the coordinates of the realization at `realized_at` (default: the
        shapes' bandwidths), and a bandwidth lambda runs that realization
        time-warped by lambda / realized_at (the same identity as sigma's,
        the two multiplied), so a tuner or a linearizer that changes the
        parameter in one context keeps the states' meaning. (An AutoDiff
        parameter enters by its value, as sigma does.)

        Args:
            shapes: one AmplificationShape (or None) per axis.
            period: 0 for the continuous form; > 0 for the discrete form at
                that sample period, s.
            discretization: "zoh" (exact for sample-and-hold inputs, the
                default) or "bilinear" (Tustin).
            realized_at: the bandwidth (rad/s, > 0) of each axis's
                realization, or one for all axes; None: the shapes' own.
        """

        def _construct(
            self,
            shapes,
            period=0.0,
            discretization="zoh",
            realized_at=None,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter)
            shapes = tuple(shapes)
            if not shapes:
                raise ValueError("shapes must name at least one axis")
            for i, shape in enumerate(shapes):
                if shape is not None and not isinstance(shape, AmplificationShape):
                    raise ValueError(
                        f"shapes[{i}] must be an AmplificationShape or None, "
                        f"got {shape!r}"
                    )
            realized = _realized_bandwidths(shapes, realized_at)
            period = require_in_range("period", period, low=0.0)
            if discretization not in DISCRETIZATION_METHODS:
                raise ValueError(
                    f"discretization must be one of {DISCRETIZATION_METHODS}, "
                    f"got {discretization!r}"
                )
            self._shapes = shapes
            self._period = period
            self._discretization = discretization
            self._realized_at = realized
            self._realized_bytes = realized.tobytes()
            at = _shapes_at(shapes, realized)
            n = len(shapes)
            self._cuff_wrench_port = self.DeclareVectorInputPort("cuff_wrench", n)
            self._scale_port = self.DeclareVectorInputPort("bandwidth_scale", 1)
            nominal = [
                r if s is None else s.bandwidth
                for s, r in zip(shapes, realized, strict=True)
            ]
            self._bandwidth_index = self.DeclareNumericParameter(
                BasicVector_[T](np.array(nominal))
            )
            blocks = _axis_blocks(at)
            self._continuous = StateSpaceMatrices.block_diagonal(blocks)
            # Each state's axis: a scale per axis acts on its states' rows.
            counts = [block.num_states for block in blocks]
            self._state_axis = np.repeat(np.arange(n), counts)
            self._stateless = np.array(counts) == 0
            # A memo of a pure function of the scales (re-discretizing costs
            # a matrix exponential); it holds no state of any context.
            self._scaled_dynamics = functools.lru_cache(maxsize=64)(
                self._ScaledDynamics
            )
            built = self._continuous
            if period > 0.0:
                built = built.discretized(period, discretization)
            self._desired_task_wrench_port = self._declare_state_space(
                built, "desired_task_wrench"
            )
            self._scale_refused_port = self.DeclareVectorOutputPort(
                "bandwidth_scale_refused",
                1,
                self._CalcScaleRefused,
                prerequisites_of_calc={
                    self.input_port_ticket(self._scale_port.get_index())
                },
            )

        def _scale(self, context):
            """sigma, or None when unconnected or refused (run as built)."""
            if not self._scale_port.HasValue(context):
                return None
            scale = float(values_of(self._scale_port.Eval(context))[0])
            return scale if np.isfinite(scale) and 0.0 < scale <= 1.0 else None

        def _CalcScaleRefused(self, context, output):
            refused = (
                self._scale_port.HasValue(context) and self._scale(context) is None
            )
            output.SetFromVector([1.0 if refused else 0.0])

        def _ScaledDynamics(self, scales):
            """(A, B) with each state's rows scaled by its axis's entry of
            `scales` (a tuple): the time warp, then the discretization."""
            c = self._continuous
            rows = np.asarray(scales)[self._state_axis][:, None]
            scaled = StateSpaceMatrices(rows * c.A, rows * c.B, c.C, c.D)
            if self._period > 0.0:
                scaled = scaled.discretized(self._period, self._discretization)
            return scaled.A, scaled.B

        def _dynamics_at(self, factors):
            """(A, B) at per-axis time warps `factors` (an array; an axis
            without states takes none)."""
            factors = np.where(self._stateless, 1.0, factors)
            if np.all(factors == 1.0):
                return self._ss.A, self._ss.B
            return self._scaled_dynamics(tuple(factors.tolist()))

        def _state_space_dynamics(self, context):
            scale = self._scale(context)  # validated: None when refused
            value = context.get_numeric_parameter(self._bandwidth_index).value()
            if value.tobytes() == self._realized_bytes:  # the 1 kHz tick's case
                if scale is None or scale == 1.0:
                    return self._ss.A, self._ss.B  # as realized
                return self._scaled_dynamics((scale,) * len(self._shapes))
            factors = _floats(value) / self._realized_at  # 1.0 when as realized
            if scale is not None:
                factors = factors * scale
            return self._dynamics_at(factors)

        def discrete_dynamics(self, bandwidth):
            """(A, B) of the state update at `bandwidth` (rad/s, > 0, every
            axis; C and D do not change with it): what a step uses with the
            parameter at `bandwidth` and bandwidth_scale unconnected."""
            bandwidth = require_in_range(
                "bandwidth", bandwidth, low=0.0, low_inclusive=False
            )
            return self._dynamics_at(bandwidth / self._realized_at)

        def get_bandwidth(self, context):
            """Each axis's bandwidth in `context`, rad/s (an array)."""
            value = context.get_numeric_parameter(self._bandwidth_index).value()
            return np.array(_floats(value), float)

        def set_bandwidth(self, context, bandwidth):
            """Sets every axis's bandwidth (rad/s, > 0; one value for all, or
            one per axis) in `context`, this system's."""
            values = np.broadcast_to(np.asarray(bandwidth, float), (len(self._shapes),))
            for value in values:
                require_in_range("bandwidth", value, low=0.0, low_inclusive=False)
            context.get_mutable_numeric_parameter(self._bandwidth_index).SetFromVector(
                values
            )

        @property
        def realized_at(self):
            """Each axis's realization bandwidth, rad/s (an array)."""
            return self._realized_at.copy()

        def _construct_copy(self, other, converter=None):
            Impl._construct(
                self,
                other._shapes,
                other._period,
                other._discretization,
                other._realized_at,
                converter,
            )

        def _state_space_input(self, context):
            return self._cuff_wrench_port.Eval(context)

        @property
        def shapes(self):
            return self._shapes

        @property
        def period(self):
            return self._period

        def state_space(self):
            """The filter bank's (A, B, C, D) as StateSpaceMatrices."""
            return self._ss

        def get_cuff_wrench_input_port(self):
            return self._cuff_wrench_port

        def get_bandwidth_scale_input_port(self):
            return self._scale_port

        def get_desired_task_wrench_output_port(self):
            return self._desired_task_wrench_port

        def get_bandwidth_scale_refused_output_port(self):
            return self._scale_refused_port

    return Impl


AmplificationFilter = AmplificationFilter_[None]
