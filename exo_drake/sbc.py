"""The Shared-Body Controller's weighted 1-norm LP (paper Sec. V, eqs. 40-41).

Decision variables: the 12 joint torques tau and one slack t_k >= |e_k| per
task error (eqs. 33-34 use s+ and s-; with strictly positive weights the
single-slack form t >= e, t >= -e has the same optimum, t = |e|, with half
the slack variables). Task errors, all affine in tau through the reaction
map f(tau) of eq. 43 and G^-1 of eq. 42:

    e = ( f_d(tau);                        inter-foot error, frame d
          f_a(tau) - f_a_target;           amplification task, hip frame
          f_d(tau) with a dead zone )      the Limit Penalty of Sec. VI-C

where f_a is the force ON the exoskeleton at the backpack and the target is
-desired_task_wrench: the amplification filter's output K f_c is the effort
the exoskeleton adds in the direction of the operator's push, which the
static model sees as the backpack grounding holding back that much. With
alpha0 = 1 the target is 0: gravity compensation. For the dead-zone copy,
t >= |e| - w (w: the scheduled half width), t >= 0.

Constraints: |tau_j| <= limit_j (actuated: the actuator limits; passive:
what the operator can be expected to supply); for each loaded foot, in its
sole frame, f_z >= f_z_min, |f_x|, |f_y| <= mu f_z (friction pyramid),
|tau_x| <= half_width f_z, |tau_y| <= half_length f_z (centre of pressure
in the sole), |tau_z| <= mu_torsion f_z.

Weights: Table V (its 1e-6 ... 1e6 span), per component, configurable.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.solvers import ClpSolver, MathematicalProgram

from exo_drake._validation import require_in_range

__all__ = ["SbcWeights", "SbcLimits", "SharedBodyLP", "LPSolution", "TABLE_V"]

#: Table V in this code's torque-first order [tx, ty, tz, fx, fy, fz].
TABLE_V = dict(
    amplification=[1e0, 1e1, 1e5, 1e5, 1e5, 1e5],
    inter_foot=[1e-6, 1e-6, 1e0, 1e-1, 1e-1, 1e-6],
    limit_penalty=[1e5, 1e5, 1e5, 1e5, 1e5, 1e6],
)


@dataclass
class SbcWeights:
    """Weights w of eq. 40a per task component, [tx, ty, tz, fx, fy, fz]."""

    amplification: list[float] = field(
        default_factory=lambda: list(TABLE_V["amplification"])
    )
    inter_foot: list[float] = field(default_factory=lambda: list(TABLE_V["inter_foot"]))
    limit_penalty: list[float] = field(
        default_factory=lambda: list(TABLE_V["limit_penalty"])
    )

    def vector(self):
        w = np.concatenate([self.inter_foot, self.amplification, self.limit_penalty])
        if w.shape != (18,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise ValueError("weights must be 3 x 6 finite values > 0")
        return w.astype(float)


@dataclass
class SbcLimits:
    # |tau| limits of the 12 joints, N m (left leg then right, torso down).
    # Actuated: the model's effort limits; passive (hip rotation, ankle
    # roll): what the operator is expected to supply.
    torque: list[float] = field(
        default_factory=lambda: [150.0, 200.0, 15.0, 200.0, 120.0, 15.0] * 2
    )
    friction: float = 0.6  # pyramid coefficient (the sole's 0.8, with margin)
    torsional_friction: float = 0.01  # |tau_z| <= this * f_z, m
    half_length: float = 0.11  # COP limits about the sole centre, m
    half_width: float = 0.045
    min_normal_force: float = 5.0  # N on a loaded foot
    # The shared-body contact model (Sec. V-E): False, conservative, puts
    # the limits on the exoskeleton's own reactions; True, optimistic, on
    # the exoskeleton's plus the operator's weight on the plate (from the
    # insoles), which lets the exoskeleton lean on the operator's load.
    count_operator_weight: bool = False

    def validate(self):
        t = np.asarray(self.torque, float)
        if t.shape != (12,) or not np.all(np.isfinite(t)) or np.any(t < 0):
            raise ValueError("torque must be 12 finite limits >= 0 (N m)")
        for name in ("friction", "torsional_friction", "half_length", "half_width"):
            require_in_range(name, getattr(self, name), low=0.0, low_inclusive=False)
        require_in_range("min_normal_force", self.min_normal_force, low=0.0)
        return self


@dataclass(frozen=True)
class LPSolution:
    success: bool
    tau: np.ndarray  # (12,)
    cost: float
    errors: np.ndarray  # (18,) e(tau)
    forces: np.ndarray  # (18,) f(tau)


def _contact_rows(limits):
    """(C, c), 11 rows, with C f >= c for a loaded foot, f = [tx ty tz fx fy fz]."""
    mu, mt = limits.friction, limits.torsional_friction
    a, b = limits.half_length, limits.half_width
    rows = []
    for sign in (1.0, -1.0):
        rows.append([0, 0, 0, -sign, 0, mu])  # mu fz -+ fx >= 0
        rows.append([0, 0, 0, 0, -sign, mu])  # mu fz -+ fy >= 0
        rows.append([-sign, 0, 0, 0, 0, b])  # COP across the sole
        rows.append([0, -sign, 0, 0, 0, a])  # COP along the sole
        rows.append([0, 0, -sign, 0, 0, mt])  # torsional friction
    rows.append([0, 0, 0, 0, 0, 1.0])  # unilateral, with a floor
    c = np.zeros(11)
    c[10] = limits.min_normal_force
    return np.array(rows, float), c


CONTACT_ROWS = 11


def _scale_rows(rows, lower):
    """Each row of rows x >= lower divided by its largest |coefficient|."""
    scale = np.abs(rows).max(axis=1)
    scale[scale == 0.0] = 1.0
    return rows / scale[:, None], lower / scale


class SharedBodyLP:
    """Builds the LP once; each solve updates coefficients and bounds."""

    def __init__(self, weights=None, limits=None):
        self.weights = (weights or SbcWeights()).vector()
        self.limits = (limits or SbcLimits()).validate()
        self._C, self._c = _contact_rows(self.limits)
        prog = MathematicalProgram()
        self.tau = prog.NewContinuousVariables(12, "tau")
        self.t = prog.NewContinuousVariables(18, "t")
        self._x = np.concatenate([self.tau, self.t])
        prog.AddLinearCost(np.concatenate([np.zeros(12), self.weights]), 0.0, self._x)
        # t + A tau >= -b + ... : rows [A  I] x >= -b (t >= -e), [-A I] x >= b.
        self._slack = prog.AddLinearConstraint(
            np.zeros((36, 30)), -np.inf * np.ones(36), np.inf * np.ones(36), self._x
        )
        n = 2 * CONTACT_ROWS
        self._contact = prog.AddLinearConstraint(
            np.zeros((n, 12)), -np.inf * np.ones(n), np.inf * np.ones(n), self.tau
        )
        limit = np.asarray(self.limits.torque, float)
        self._tau_bounds = prog.AddBoundingBoxConstraint(-limit, limit, self.tau)
        prog.AddBoundingBoxConstraint(0.0, np.inf, self.t)
        self.prog = prog
        self._solver = ClpSolver()

    def task_map(self, reaction, G_inv, target_a):
        """(A, b) with e(tau) = A tau + b (18 x 12, 18)."""
        Gd = G_inv[6:12, :]
        A_d = Gd @ reaction.gain[6:18]
        b_d = Gd @ reaction.offset[6:18]
        A = np.vstack([A_d, reaction.gain[0:6], A_d])
        b = np.concatenate([b_d, reaction.offset[0:6] - target_a, b_d])
        return A, b

    def update(
        self,
        reaction,
        G_inv,
        target_a,
        dead_zone,
        loaded,
        *,
        contacts=True,
        operator_foot_wrenches=None,
    ):
        """Loads one tick's data. `operator_foot_wrenches` (12: the ground's
        extra reaction for the operator's weight on each plate, sole frame,
        [N m x3; N x3]) enters the contact rows when
        limits.count_operator_weight."""
        A, b = self.task_map(reaction, G_inv, target_a)
        bias = np.concatenate([np.zeros(12), np.asarray(dead_zone, float)])
        eye = np.eye(18)
        # t - e >= -bias  and  t + e >= -bias.
        M = np.vstack([np.hstack([-A, eye]), np.hstack([A, eye])])
        lower = np.concatenate([b - bias, -b - bias])
        # Row scaling (it changes no row's solution set): near a straight
        # knee J is nearly singular, J^-T has entries ~1e6, and unscaled Clp
        # then reports feasible problems infeasible.
        M, lower = _scale_rows(M, lower)
        self._slack.evaluator().UpdateCoefficients(M, lower, np.full(36, np.inf))
        slack_lower = lower
        n = CONTACT_ROWS
        rows = np.zeros((2 * n, 12))
        lower = np.full(2 * n, -np.inf)
        shared = np.zeros(12)
        if self.limits.count_operator_weight and operator_foot_wrenches is not None:
            shared = np.asarray(operator_foot_wrenches, float)
        for i in range(2):
            if contacts and loaded[i]:
                foot = slice(6 + 6 * i, 12 + 6 * i)
                total_offset = reaction.offset[foot] + shared[6 * i : 6 * i + 6]
                rows[n * i : n * i + n], lower[n * i : n * i + n] = _scale_rows(
                    self._C @ reaction.gain[foot], self._c - self._C @ total_offset
                )
        self._contact.evaluator().UpdateCoefficients(
            rows, lower, np.full(2 * n, np.inf)
        )
        self._A, self._b, self._reaction = A, b, reaction
        self._rows = (M, slack_lower, rows, lower)
        self.last_dead_zone = np.asarray(dead_zone, float)

    def constraint_rows(self):
        """Every constraint of the current LP as G x >= h, x = (tau, t)."""
        M, lower, contact, contact_lower = self._rows
        finite = np.isfinite(contact_lower)
        limit = np.asarray(self.limits.torque, float)
        eye12, eye18 = np.eye(12), np.eye(18)
        G = np.vstack(
            [
                M,
                np.hstack([contact[finite], np.zeros((finite.sum(), 18))]),
                np.hstack([eye12, np.zeros((12, 18))]),
                np.hstack([-eye12, np.zeros((12, 18))]),
                np.hstack([np.zeros((18, 12)), eye18]),
            ]
        )
        h = np.concatenate([lower, contact_lower[finite], -limit, -limit, np.zeros(18)])
        return G, h

    def solve(self):
        result = self._solver.Solve(self.prog)
        if not result.is_success():
            return LPSolution(
                False, np.zeros(12), np.inf, np.full(18, np.nan), np.full(18, np.nan)
            )
        tau = result.GetSolution(self.tau)
        self.last_x = np.concatenate([tau, result.GetSolution(self.t)])
        forces, errors = self.evaluate(tau)
        return LPSolution(True, tau, result.get_optimal_cost(), errors, forces)

    def evaluate(self, tau):
        """(f(tau), e(tau)) for the data of the last update()."""
        return (
            self._reaction.offset + self._reaction.gain @ tau,
            self._A @ tau + self._b,
        )
