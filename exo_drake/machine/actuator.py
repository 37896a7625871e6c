"""Actuator imperfection eta(s) (eq. 8): torque-loop bandwidth and delay.

    eta(s) = w_t^2 / (s^2 + 2 zeta_t w_t s + w_t^2) * exp(-s tau)

w_t is the closed-loop torque (force) bandwidth of the series-elastic
actuators' low-level controller, tau the transport delay of sensing,
communication and computation.

How the delay is represented for linearization: in the continuous form by a
[n/n] Pade approximant (`pade_order`, default 4, whose phase error is below
1e-6 degrees for omega * tau < 0.5); in the discrete form exactly, as a shift
register of tau / period samples (tau must be a whole number of periods).
"""

import math
import sys
from dataclasses import dataclass

import control
import numpy as np
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from exo_drake.math.state_space import StateSpaceLeafMixin, StateSpaceMatrices
from exo_drake.math.validation import require_in_range, require_int_in_range

__all__ = ["ActuatorConfig", "ActuatorModel", "ActuatorDynamics", "ActuatorDynamics_"]


@dataclass(frozen=True)
class ActuatorModel:
    """eta(s) for one actuated axis.

    Args:
        torque_bandwidth: closed-loop torque bandwidth w_t, rad/s, > 0
            (math.inf: an ideal actuator with no low-pass).
        damping_ratio: damping of the torque loop's pole pair, > 0.
        delay: transport delay tau, s, >= 0.
        pade_order: order of the continuous-time delay approximant, 1..10.
    """

    torque_bandwidth: float
    damping_ratio: float = 0.7
    delay: float = 0.0
    pade_order: int = 4

    def __post_init__(self):
        set_ = object.__setattr__
        set_(
            self,
            "torque_bandwidth",
            require_in_range(
                "torque_bandwidth",
                self.torque_bandwidth,
                low=0.0,
                low_inclusive=False,
                allow_inf=True,
            ),
        )
        set_(
            self,
            "damping_ratio",
            require_in_range(
                "damping_ratio", self.damping_ratio, low=0.0, low_inclusive=False
            ),
        )
        set_(self, "delay", require_in_range("delay", self.delay, low=0.0))
        set_(
            self,
            "pade_order",
            require_int_in_range("pade_order", self.pade_order, low=1, high=10),
        )

    @staticmethod
    def ideal():
        """eta = 1."""
        return ActuatorModel(torque_bandwidth=math.inf)

    def low_pass_tf(self):
        """The torque-loop low pass alone (1 for an infinite bandwidth)."""
        if math.isinf(self.torque_bandwidth):
            return control.tf([1.0], [1.0])
        w, z = self.torque_bandwidth, self.damping_ratio
        return control.tf([w**2], [1.0, 2.0 * z * w, w**2])

    def eta_tf(self):
        """eta(s) with the delay as a [pade_order/pade_order] Pade approximant."""
        if self.delay == 0.0:
            return self.low_pass_tf()
        return self.low_pass_tf() * control.tf(*self._pade())

    def frequency_response(self, omega):
        """eta(j omega) with the exact delay exp(-j omega tau)."""
        omega = np.asarray(omega, float)
        return self.low_pass_tf()(1j * omega) * np.exp(-1j * omega * self.delay)

    def delay_samples(self, period):
        """tau / period as a whole number of samples (raises otherwise)."""
        n = self.delay / period
        if abs(n - round(n)) > 1e-9 * max(1.0, n):
            raise ValueError(
                f"delay ({self.delay} s) must be a whole number of periods "
                f"(period = {period} s) for the discrete actuator model"
            )
        return int(round(n))

    def state_space(self, period=0.0):
        """(A, B, C, D): continuous with the Pade delay, or discrete (ZOH low
        pass followed by an exact shift-register delay) for period > 0."""
        # Series of state-space blocks, not a product of polynomials: the
        # expanded Pade polynomial has coefficients up to 1e16.
        eta = control.ss(self.low_pass_tf())
        if period == 0.0:
            if self.delay > 0.0:
                eta = control.series(control.ss(control.tf(*self._pade())), eta)
        else:
            eta = control.sample_system(eta, period, "zoh")
            d = self.delay_samples(period)
            if d:
                shift = control.ss(
                    np.eye(d, k=-1), np.eye(d, 1), np.eye(1, d, d - 1), [[0.0]], period
                )
                eta = control.series(eta, shift)
        n = eta.nstates
        return StateSpaceMatrices(
            np.asarray(eta.A, float).reshape(n, n),
            np.asarray(eta.B, float).reshape(n, 1),
            np.asarray(eta.C, float).reshape(1, n),
            np.asarray(eta.D, float).reshape(1, 1),
            period,
        )

    def _pade(self):
        return control.pade(self.delay, self.pade_order)


@dataclass
class ActuatorConfig:
    """eta(s) of the actuated joints as a scenario states it (the testbed's
    one axis and every joint of the exoskeleton alike)."""

    # Closed-loop torque bandwidth of the series-elastic actuators, rad/s
    # (assumed 20 Hz, typical of the SEAs in the paper's refs. [26]-[27]).
    torque_bandwidth: float = 2.0 * math.pi * 20.0
    # Damping ratio of the torque loop's pole pair.
    damping_ratio: float = 0.7
    # Transport delay, s (assumed: three ticks of a 1 kHz EtherCAT loop); a
    # discrete diagram needs a whole number of its steps.
    delay: float = 0.003
    # Order of the Pade approximant of the delay (continuous form only).
    pade_order: int = 4

    def model(self):
        """The ActuatorModel (validated: raises ValueError naming a field)."""
        return ActuatorModel(
            self.torque_bandwidth, self.damping_ratio, self.delay, self.pade_order
        )


@TemplateSystem.define("ActuatorDynamics_", scope=sys.modules[__name__])
def ActuatorDynamics_(T):
    class Impl(StateSpaceLeafMixin, LeafSystem_[T]):
        """Actuators realizing eta(s) per axis (eq. 8), decoupled.

        .. pydrake_system::

            name: ActuatorDynamics
            input_ports:
            - effort_command
            output_ports:
            - effort

        Both ports are n-vectors of generalized effort (N for a prismatic
        axis, N*m for a revolute one), in the joints' own coordinates.

        Args:
            models: one ActuatorModel per axis.
            period: 0 for the continuous form (Pade delay); > 0 for the
                discrete form (exact sample delay), s.
        """

        def _construct(self, models, period=0.0, converter=None):
            LeafSystem_[T].__init__(self, converter)
            models = tuple(models)
            if not models:
                raise ValueError("models must name at least one axis")
            for i, model in enumerate(models):
                if not isinstance(model, ActuatorModel):
                    raise ValueError(
                        f"models[{i}] must be an ActuatorModel, got {model!r}"
                    )
            period = require_in_range("period", period, low=0.0)
            self._models = models
            self._period = period
            self._effort_command_port = self.DeclareVectorInputPort(
                "effort_command", len(models)
            )
            matrices = StateSpaceMatrices.block_diagonal(
                [m.state_space(period) for m in models]
            )
            self._effort_port = self._declare_state_space(matrices, "effort")

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._models, other._period, converter)

        def _state_space_input(self, context):
            return self._effort_command_port.Eval(context)

        @property
        def models(self):
            return self._models

        def state_space(self):
            return self._ss

        def get_effort_command_input_port(self):
            return self._effort_command_port

        def get_effort_output_port(self):
            return self._effort_port

    return Impl


ActuatorDynamics = ActuatorDynamics_[None]
