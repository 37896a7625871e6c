"""State-space data and the LeafSystem plumbing shared by the linear blocks.

The amplification filter, the actuator model and the human spring are all
banks of decoupled single-input single-output transfer functions. They share
this code: a transfer function list becomes one block-diagonal (A, B, C, D),
optionally discretized, and a mixin declares the matching Drake state,
update and output with scalar-type-agnostic arithmetic (float or AutoDiffXd;
numpy matmul works on AutoDiffXd object arrays).
"""

from dataclasses import dataclass

import control
import numpy as np
from scipy.linalg import block_diag
from scipy.signal import cont2discrete

__all__ = ["StateSpaceMatrices", "DISCRETIZATION_METHODS", "response_at"]

# scipy.signal.cont2discrete names: "zoh" is exact for piecewise-constant
# (sample-and-hold) inputs; "bilinear" is Tustin.
DISCRETIZATION_METHODS = ("zoh", "bilinear")


@dataclass(frozen=True)
class StateSpaceMatrices:
    """x' = A x + B u (continuous, period 0) or x[n+1] = A x[n] + B u[n]."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    period: float = 0.0

    @property
    def num_states(self):
        return self.A.shape[0]

    @property
    def num_inputs(self):
        return self.B.shape[1]

    @property
    def num_outputs(self):
        return self.C.shape[0]

    @staticmethod
    def from_siso(tf):
        """Realizes one SISO python-control system (continuous time)."""
        if np.allclose(np.atleast_1d(np.squeeze(tf.num[0][0])), 0.0):
            # An axis switched off: no state, zero gain.
            return StateSpaceMatrices(
                np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.zeros((1, 1))
            )
        ss = control.ss(tf)
        return StateSpaceMatrices(
            np.asarray(ss.A, float),
            np.asarray(ss.B, float),
            np.asarray(ss.C, float),
            np.asarray(ss.D, float),
        )

    @staticmethod
    def block_diagonal(blocks):
        """Stacks decoupled blocks: inputs, outputs and states concatenate."""
        blocks = list(blocks)
        periods = {b.period for b in blocks}
        if len(periods) > 1:
            raise ValueError(f"blocks have different periods: {sorted(periods)}")

        def diag(mats, rows, cols):
            out = np.zeros((sum(rows), sum(cols)))
            r = c = 0
            for m, nr, nc in zip(mats, rows, cols, strict=True):
                out[r : r + nr, c : c + nc] = m
                r, c = r + nr, c + nc
            return out

        n = [b.num_states for b in blocks]
        m = [b.num_inputs for b in blocks]
        p = [b.num_outputs for b in blocks]
        return StateSpaceMatrices(
            diag([b.A for b in blocks], n, n),
            diag([b.B for b in blocks], n, m),
            diag([b.C for b in blocks], p, n),
            block_diag(*[b.D for b in blocks]) if blocks else np.zeros((0, 0)),
            periods.pop() if periods else 0.0,
        )

    def discretized(self, period, method="zoh"):
        """The discrete-time equivalent at `period` seconds."""
        if method not in DISCRETIZATION_METHODS:
            raise ValueError(
                f"discretization must be one of {DISCRETIZATION_METHODS}, "
                f"got {method!r}"
            )
        if self.period != 0.0:
            raise ValueError("system is already discrete")
        if self.num_states == 0:
            return StateSpaceMatrices(self.A, self.B, self.C, self.D, period)
        A, B, C, D, _ = cont2discrete((self.A, self.B, self.C, self.D), period, method)
        return StateSpaceMatrices(A, B, C, D, period)

    def to_control(self):
        """The same system as a python-control StateSpace."""
        return control.ss(self.A, self.B, self.C, self.D, self.period)


class StateSpaceLeafMixin:
    """Declares state, dynamics and output for a StateSpaceMatrices block.

    A subclass (a LeafSystem_[T]) calls `_declare_state_space(...)` in its
    constructor and implements `_state_space_input(context)`, which returns
    the input vector u (it may combine several input ports).
    """

    def _declare_state_space(self, matrices, output_name, output_calc=None):
        self._ss = matrices
        n = matrices.num_states
        self._is_discrete = matrices.period > 0.0
        if n and self._is_discrete:
            self.DeclareDiscreteState(n)
            self.DeclarePeriodicDiscreteUpdateEvent(
                matrices.period, 0.0, self._CalcDiscreteStateUpdate
            )
        elif n:
            self.DeclareContinuousState(n)
        # Declaring the real dependency lets Drake see that a strictly proper
        # block (D = 0) breaks algebraic loops.
        self._feedthrough = bool(np.any(matrices.D != 0.0))
        if self._feedthrough:
            prerequisites = {self.all_sources_ticket()}
        else:
            prerequisites = {self.all_state_ticket()}
        return self.DeclareVectorOutputPort(
            output_name,
            matrices.num_outputs,
            output_calc or self._CalcStateSpaceOutput,
            prerequisites_of_calc=prerequisites,
        )

    def _affine(self, M, x, N, u):
        """M x + N u. With AutoDiffXd (object) entries Drake's arithmetic can
        leave the FPU's invalid flag set without producing a NaN, which numpy
        then reports; silence that report for object arrays only."""
        if x.dtype == object or u.dtype == object:
            with np.errstate(all="ignore"):
                return M @ x + N @ u
        return M @ x + N @ u

    def _state_vector(self, context):
        if self._ss.num_states == 0:
            return np.zeros(0)
        if self._is_discrete:
            return context.get_discrete_state_vector().CopyToVector()
        return context.get_continuous_state_vector().CopyToVector()

    def _state_space_output(self, context):
        x = self._state_vector(context)
        if self._feedthrough:
            return self._affine(
                self._ss.C, x, self._ss.D, self._state_space_input(context)
            )
        if self._ss.num_states == 0:
            return np.zeros(self._ss.num_outputs)
        if x.dtype == object:
            with np.errstate(all="ignore"):  # see _affine
                return self._ss.C @ x
        return self._ss.C @ x

    def _CalcStateSpaceOutput(self, context, output):
        output.SetFromVector(self._state_space_output(context))

    def _state_space_dynamics(self, context):
        """(A, B) for this step; a subclass may schedule them (C, D fixed)."""
        return self._ss.A, self._ss.B

    def DoCalcTimeDerivatives(self, context, derivatives):
        if self._is_discrete or self._ss.num_states == 0:
            return  # Drake asks every leaf, continuous state or not.
        x = self._state_vector(context)
        u = self._state_space_input(context)
        A, B = self._state_space_dynamics(context)
        derivatives.get_mutable_vector().SetFromVector(self._affine(A, x, B, u))

    def _CalcDiscreteStateUpdate(self, context, discrete_state):
        x = self._state_vector(context)
        u = self._state_space_input(context)
        A, B = self._state_space_dynamics(context)
        discrete_state.get_mutable_vector().SetFromVector(self._affine(A, x, B, u))


def response_at(system, points):
    """A SISO python-control StateSpace evaluated at complex `points` (s, or
    z for a discrete system): C (x I - A)^-1 B + D, one batched LAPACK solve
    for all points. python-control's `system(points)` solves point by point
    in a Python loop (without slycot), the same LU per point: this gives its
    numbers at a fraction of the time. A singular point (a pole) falls back
    to python-control, for its inf / nan convention. Array, complex."""
    if system.ninputs != 1 or system.noutputs != 1:
        raise ValueError(
            f"response_at: a SISO system, got {system.noutputs}x{system.ninputs}"
        )
    points = np.atleast_1d(np.asarray(points, complex))
    if not isinstance(system, control.StateSpace) or system.nstates <= 1:
        return np.atleast_1d(np.squeeze(system(points)))
    eye = np.eye(system.nstates)
    shifted = points[:, None, None] * eye - system.A
    try:
        B = np.broadcast_to(system.B, (points.size,) + system.B.shape)
        x = np.linalg.solve(shifted, B)
    except np.linalg.LinAlgError:
        return np.atleast_1d(np.squeeze(system(points)))
    return (system.C @ x + system.D)[:, 0, 0]
