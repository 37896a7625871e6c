"""The Shared-Body Controller's weighted 1-norm LP (paper Sec. V, eqs. 40-41).

The problem (eqs. 40-41): choose the n joint torques tau minimizing
sum_k w_k |e_k(tau)| (with the dead-zone copy, Sec. VI-C) subject to the
torque bounds and the contact limits, where the task errors are affine in
tau through the reaction map f(tau) of eq. 43 and G^-1 of eq. 42:

    e = ( f_d(tau);                        inter-foot error, frame d
          f_a(tau) - f_a_target;           amplification task, hip frame
          f_d(tau) with a dead zone )      the Limit Penalty of Sec. VI-C

f_a is the force ON the exoskeleton at the backpack and the target is
-desired_task_wrench: the amplification filter's output K f_c is the effort
the exoskeleton adds in the direction of the operator's push, which the
static model sees as the backpack grounding holding back that much. With
alpha0 = 1 the target is 0: gravity compensation.

Solved form (the same optimum, fewer rows). With J and G invertible (a
machine of twelve leg joints, as the paper's) the map tau -> (f_a, f_d)
is a bijection: f_a and f_d fix the foot forces
through G (eq. 42) and the floating base's equilibrium rows of eq. 39,
and f fixes tau = S^T (g_e - J^T f) through its joint rows. So the LP is
posed in the task errors themselves, each split into nonnegative parts
(the s+ / s- of eqs. 33-34):

    e_a = p_a - n_a,   e_d = (p1 - n1) + (p2 - n2),  0 <= p1, n1 <= width,

with cost w_a (p_a + n_a) + w_d (p1 + n1) + (w_d + w_lim) (p2 + n2): the
split of e_d is the epigraph of the convex w_d |e| + w_lim max(|e| - width,
0), reached because w_lim > 0. The 1-norm needs no slack rows; what is
left as rows is what the problem constrains: the n torque bounds (ranged
rows) and 11 contact rows per loaded foot. 36 bounded columns and 34 rows,
against 30 columns and 58 rows (plus bounds) in tau; and J is never
inverted (near a straight knee cond(J) reaches ~1e6, whose J^-T made
unscaled Clp call feasible ticks infeasible). tests/test_sbc.py solves the
tau form of eqs. 40-41, assembled independently, with HiGHS and checks
the optima agree.

A machine with n < 12 leg joints (exo_s8: 8) has J^T of 6 + n rows: the
columns x still fix f and, through the joint rows, tau, but 12 - n
directions of x change f and not tau: forces Z z (Z spanning null(J^T))
the structure carries between the groundings. The statics alone leave them
free (the structure is statically indeterminate); what fixes them is the
groundings' compliance C (the operator at the backpack, the contacts at
the soles; ReactionMap.compliance): their deflections C f must be a rigid
motion of the machine, C f in range(J), i.e. Z^T C f = 0. The LP takes
these 12 - n compatibility rows as equalities, so f(tau) is the physical
split (ReactionMap's map) and the optimum is a vertex, not a face.

Contact limits, for each loaded foot in its sole frame: f_z >= f_z_min,
|f_x|, |f_y| <= mu f_z (friction pyramid), |tau_x| <= b f_z, |tau_y| <=
a f_z (centre of pressure within the sole rectangle a x b, the machine's
sole less a margin on each edge), |tau_z| <= mu_torsion f_z. Torque
limits |tau_j| <= limit_j (actuated: the actuator limits; passive: what the
operator can be expected to supply); the machine's, in its joint order
(exo_drake.machine.machine.Machine.torque_limits).

Weights: Table V (its 1e-6 ... 1e6 span), per component, configurable.
"""

from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.solvers import ClpSolver, MathematicalProgram

from exo_drake.control.sbc.kernel import (
    basis_vertex,
    certified_vertex,
    optimal_basis,
    tick_rows,
)
from exo_drake.control.sbc.lexicographic import PRIORITIES, LexicographicLP
from exo_drake.math.validation import require_in_range

__all__ = [
    "SbcWeights",
    "SbcLimits",
    "SharedBodyLP",
    "LPSolution",
    "TABLE_V",
    "contact_rows",
    "scale_rows",
]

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

    def validate(self, prefix=""):
        """Raises ValueError naming the first bad entry (e.g.
        "controller.weights.amplification[3]"); returns self."""
        for name in ("amplification", "inter_foot", "limit_penalty"):
            values = getattr(self, name)
            if len(values) != 6:
                raise ValueError(
                    f"{prefix}{name} must have 6 entries [tx ty tz fx fy fz], "
                    f"got {len(values)}"
                )
            for i, value in enumerate(values):
                require_in_range(
                    f"{prefix}{name}[{i}]", value, low=0.0, low_inclusive=False
                )
        return self

    def vector(self):
        self.validate()
        w = np.concatenate([self.inter_foot, self.amplification, self.limit_penalty])
        return w.astype(float)


@dataclass
class SbcLimits:
    # (The |tau| limits are the machine's: its description and model file.)
    friction: float = 0.6  # pyramid coefficient (the sole's 0.8, with margin)
    torsional_friction: float = 0.01  # |tau_z| <= this * f_z, m
    # The centre of pressure stays this far inside the sole's edges, m:
    # along the foot (front and back) and across it (each side).
    cop_margin_length: float = 0.02
    cop_margin_width: float = 0.01
    min_normal_force: float = 5.0  # N on a loaded foot
    # The shared-body contact model (Sec. V-E). True (default): the limits
    # are on the plate's whole reaction, the exoskeleton's plus the
    # operator's weight on it as the FSR insoles measure it (normal force
    # and centre of pressure; the operator's shear and z-torque, which they
    # do not measure, count as zero, and the friction rows keep their margin
    # for it). The operator stands on the foot plates, so the ground's
    # reaction on a plate is that sum: it is what tips or slides the plate.
    # False: the limits on the exoskeleton's own reaction alone, as if
    # the operator's weight were not on the plate (the paper's
    # "very conservative" reading); it cannot lean on that weight.
    count_operator_weight: bool = True

    def validate(self, prefix=""):
        """Raises ValueError naming the bad field (under `prefix`, e.g.
        "controller.limits."); returns self."""
        for name in ("friction", "torsional_friction"):
            require_in_range(
                f"{prefix}{name}", getattr(self, name), low=0.0, low_inclusive=False
            )
        for name in ("cop_margin_length", "cop_margin_width", "min_normal_force"):
            require_in_range(f"{prefix}{name}", getattr(self, name), low=0.0)
        return self

    def cop_half_extents(self, sole, prefix=""):
        """(a, b): the half length and half width, m, of the rectangle the
        centre of pressure must stay in on a FootSole."""
        a = sole.half_length - self.cop_margin_length
        b = sole.half_width - self.cop_margin_width
        if a <= 0.0 or b <= 0.0:
            raise ValueError(
                f"{prefix}cop_margin_length/cop_margin_width must be smaller than "
                f"the sole's half extents ({sole.half_length}, {sole.half_width} m)"
                f", got {self.cop_margin_length}, {self.cop_margin_width}"
            )
        return a, b


@dataclass(frozen=True)
class LPSolution:
    success: bool
    tau: np.ndarray  # (n,) every leg joint's torque
    cost: float  # the weighted cost (eq. 40a) at the solution
    errors: np.ndarray  # (18,) e(tau)
    forces: np.ndarray  # (18,) f(tau)
    columns: np.ndarray  # (36,) the LP's optimal columns x (NaN on failure)
    lp_solves: int = 1  # LPs solved for it (lexicographic: up to one per level)
    # The lexicographic optimum (priorities "lexicographic" and every level
    # solved); False for the weighted LP's, also when it is the fallback.
    lexicographic: bool = False
    # The optimal basis (NUM_COLUMNS constraint indices, see
    # kernel._constraint) for the next tick's warm start: the weighted
    # LP's, None when not known (failure, no vertex found); with priorities
    # "lexicographic", SharedBodyLP.solve's num_bases of them, flat, -1 for
    # unknown.
    basis: np.ndarray = None
    # Whether the optimum is the warm start's certified vertex (no Clp solve).
    warm: bool = False


_NO_COMPLIANCE = np.zeros(0)  # a machine of twelve joints: no compatibility rows


def _packed(bases):
    """Bases (each NUM_COLUMNS indices, or None) as one flat array, -1 for
    None (LPSolution.basis of the lexicographic mode)."""
    return np.concatenate(
        [np.full(NUM_COLUMNS, -1) if b is None else np.asarray(b) for b in bases]
    )


def contact_rows(limits, sole):
    """(C, c), 11 rows, with C f >= c for a loaded foot on a FootSole,
    f = [tx ty tz fx fy fz] in its sole frame."""
    mu, mt = limits.friction, limits.torsional_friction
    a, b = limits.cop_half_extents(sole)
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


def scale_rows(rows, *bounds):
    """Rows and their bounds divided by each row's largest |coefficient|
    (Clp's tolerances are absolute; this changes no row's solution set)."""
    scale = np.abs(rows).max(axis=1)
    scale[scale == 0.0] = 1.0
    return (rows / scale[:, None], *(b / scale for b in bounds))


# Columns of the solved form: six blocks of 6, one entry per component.
_P_A, _N_A, _P1, _N1, _P2, _N2 = (slice(6 * k, 6 * k + 6) for k in range(6))
NUM_COLUMNS = 36


def _error_maps():
    """(D_a, D_d): e_a = D_a x and e_d = D_d x for the 36 columns x."""
    eye = np.eye(6)
    D_a, D_d = np.zeros((6, NUM_COLUMNS)), np.zeros((6, NUM_COLUMNS))
    D_a[:, _P_A], D_a[:, _N_A] = eye, -eye
    for block, sign in ((_P1, 1), (_N1, -1), (_P2, 1), (_N2, -1)):
        D_d[:, block] = sign * eye
    return D_a, D_d


def component_costs():
    """U (18 x 36): component k's unweighted cost is U[k] @ x; the LP's cost
    is weights @ U @ x. Rows in the order of e: inter-foot, amplification,
    limit penalty."""
    U = np.zeros((18, NUM_COLUMNS))
    eye = np.eye(6)
    for block in (_P1, _N1, _P2, _N2):
        U[0:6, block] = eye
    U[6:12, _P_A] = U[6:12, _N_A] = eye
    U[12:18, _P2] = U[12:18, _N2] = eye
    return U


class SharedBodyLP:
    """Builds the LP once; each solve updates coefficients and bounds.

    The object is a workspace, not state: update() overwrites every
    coefficient, bound and affine map before solve() reads them, so a tick
    depends only on that tick's update() arguments (the controller calls
    both within one discrete update).
    """

    def __init__(
        self,
        weights=None,
        limits=None,
        *,
        sole,
        torque_limits,
        priorities="weighted",
    ):
        """`sole`: the FootSole of both feet; `torque_limits`: |tau| limit per
        leg joint, N m (actuated: effort limit; passive: operator's share);
        `priorities`: "weighted" (eq. 40) or "lexicographic" (the levels in
        strict order, falling back to the weighted LP if a level fails)."""
        if priorities not in PRIORITIES:
            raise ValueError(
                f"priorities must be one of {PRIORITIES}, got {priorities!r}"
            )
        self.priorities = priorities
        self.weights = (weights or SbcWeights()).vector()
        self.limits = (limits or SbcLimits()).validate()
        self.torque_limits = np.array(torque_limits, float)
        if self.torque_limits.ndim != 1 or not np.all(
            np.isfinite(self.torque_limits) & (self.torque_limits >= 0)
        ):
            raise ValueError(
                "torque_limits must be finite limits >= 0 (N m), one per joint, "
                f"got {torque_limits!r}"
            )
        self._lowest_torques = -self.torque_limits
        n = self.num_joints = self.torque_limits.size
        if not 0 < n <= 12:
            raise ValueError(f"torque_limits: 1 to 12 joints, got {n}")
        self._C, self._c = contact_rows(self.limits, sole)
        self._D_a, self._D_d = _error_maps()
        self.component_costs = component_costs()
        prog = MathematicalProgram()
        self.x = prog.NewContinuousVariables(NUM_COLUMNS, "x")
        self._cost_vector = self.weights @ self.component_costs
        prog.AddLinearCost(self._cost_vector, 0.0, self.x)
        # The n torque-bound rows, then each foot's contact rows: one binding
        # (one coefficient update a tick; Drake converts each binding for
        # Clp on every solve).
        m = n + 2 * CONTACT_ROWS
        self._rows = prog.AddLinearConstraint(
            np.zeros((m, NUM_COLUMNS)), np.full(m, -np.inf), np.full(m, np.inf), self.x
        )
        self._no_operator = np.zeros(12)  # count_operator_weight false
        # The compatibility rows of a machine of fewer than 12 joints.
        k = 12 - n
        self._compatibility = (
            prog.AddLinearEqualityConstraint(
                np.zeros((k, NUM_COLUMNS)), np.zeros(k), self.x
            )
            if k
            else None
        )
        self._bounds = prog.AddBoundingBoxConstraint(
            np.zeros(NUM_COLUMNS), np.full(NUM_COLUMNS, np.inf), self.x
        )
        self._program = prog
        self._stale = False  # the last update()'s rows not yet in the program
        self._x_index = np.array([prog.FindDecisionVariableIndex(v) for v in self.x])
        self._solver = ClpSolver()
        self._lexicographic = None
        self._finite = False  # update() sets it: the data of a tick are finite

    @property
    def prog(self):
        """The MathematicalProgram of eq. 40 with the last update()'s data.
        update() only keeps a tick's rows: most ticks' optimum is the last
        basis's vertex (certified without Clp), so the rows go into the
        program's bindings (~35 us a tick) only when it is read."""
        if self._stale:
            rows, lower, upper = self._lp_rows
            m = self.num_joints + 2 * CONTACT_ROWS
            self._rows.evaluator().UpdateCoefficients(rows[:m], lower[:m], upper[:m])
            if self._compatibility is not None:
                self._compatibility.evaluator().UpdateCoefficients(rows[m:], lower[m:])
            self._bounds.evaluator().set_bounds(np.zeros(NUM_COLUMNS), self._upper)
            self._stale = False
        return self._program

    @property
    def lexicographic(self):
        """The LexicographicLP on these rows (built on first use)."""
        if self._lexicographic is None:
            self._lexicographic = LexicographicLP(self)
        return self._lexicographic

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
        """Loads one tick's data: the statics `reaction` (a ReactionMap),
        G^-1 (eq. 42), the amplification target (force on the exoskeleton),
        the dead-zone widths (6) and which feet are loaded (2).
        `operator_foot_wrenches` (12: the ground's extra reaction for the
        operator's weight on each plate, sole frame, [N m x3; N x3]) enters
        the contact rows when limits.count_operator_weight. Data that are
        not finite, or a singular map, leave the LP unsolvable: solve()
        then fails (the controller's fallback), it never raises."""
        target_a = np.asarray(target_a, float)
        self._finite = False
        dead_zone = np.asarray(dead_zone, float)
        if not np.isfinite(dead_zone).all():
            return
        try:  # the compiled solve refuses non-finite maps and targets
            maps_finite, rows, lower, upper = self._tick_rows(
                reaction, G_inv, target_a, loaded, contacts, operator_foot_wrenches
            )
        except np.linalg.LinAlgError:
            return
        # The rows: torque bounds (n), contact (22), compatibility (12 - n);
        # into the program when it is read (prog).
        self._lp_rows = (rows, lower, upper)
        self._finite = maps_finite  # every map and bound finite
        upper = np.full(NUM_COLUMNS, np.inf)
        upper[_P1] = upper[_N1] = dead_zone
        self._upper = upper
        self._stale = True
        self._dead_zone = dead_zone

    def _tick_rows(self, reaction, G_inv, target_a, loaded, contacts, operator):
        """The affine maps f = f_0 + F x and tau = tau_0 + T x (eqs. 39, 42:
        the foot forces from [G^-1 rows of f_d; base equilibrium],
            G_d f_ft = e_d,   J_b,ft^T f_ft = g_b - J_b,a^T f_a,
        for f_a = target + D_a x and e_d = D_d x; then the joint rows of eq.
        39, tau = S^T (g_e - J^T f), S^T selecting each joint's row), kept
        for outputs(); and the LP's rows from them (kernel.tick_rows):
        the torque bounds, then the contact rows of each loaded foot with
        the operator's foot wrenches added when limits.count_operator_weight
        (contact rows unbound when `contacts` is False), then for a machine
        of fewer than twelve joints the compatibility rows Z^T C (f_0 + F x)
        = 0 (see the module docstring). Returns (whether the maps are all
        finite, rows, lower, upper)."""
        joints = reaction.joint_rows
        if joints is None:
            joints = np.argmax(reaction.S, axis=0)
        shared = self._no_operator
        if self.limits.count_operator_weight and operator is not None:
            shared = np.asarray(operator, float)
        G_inv = np.ascontiguousarray(G_inv, float)
        self._f_0, self._f_x, self._tau_0, self._tau_x, finite, *rows = tick_rows(
            np.ascontiguousarray(reaction.J.T),
            reaction.g_e,
            reaction.base,
            joints,
            G_inv,
            target_a,
            self._D_a,
            self._D_d,
            self.torque_limits,
            self._C,
            self._c,
            shared,
            np.asarray(loaded, bool) & bool(contacts),
            reaction.compliance if self._compatibility is not None else _NO_COMPLIANCE,
        )
        self._G_d = G_inv[6:12, :]
        self._target = target_a
        self._reaction = reaction
        return (bool(finite), *rows)

    def constraint_rows(self):
        """Every constraint of the current LP as G x >= h."""
        A, lower_all, upper_all = self._lp_rows
        n, m = self.num_joints, self.num_joints + 2 * CONTACT_ROWS
        rows, lower, upper = A[:n], lower_all[:n], upper_all[:n]
        contact, contact_lower = A[n:m], lower_all[n:m]
        equal, rhs = A[m:], lower_all[m:]  # the compatibility rows (or none)
        finite = np.isfinite(contact_lower)
        bounded = np.isfinite(self._upper)
        eye = np.eye(NUM_COLUMNS)
        G = np.vstack([rows, -rows, contact[finite], equal, -equal, eye, -eye[bounded]])
        h = np.concatenate(
            [
                lower,
                -upper,
                contact_lower[finite],
                rhs,
                -rhs,
                np.zeros(NUM_COLUMNS),
                -self._upper[bounded],
            ]
        )
        return G, h

    @property
    def num_bases(self):
        """How many bases a warm start holds: the weighted LP's, and with
        priorities "lexicographic" one per level after it."""
        if self.priorities == "lexicographic":
            return 1 + len(self.lexicographic.levels)
        return 1

    def solve(self, bases=None, *, hold=False):
        """The optimum for the data of the last update(), by `priorities`
        (unusable data: solve_weighted's failure). `bases`: the last tick's
        LPSolution.basis (num_bases x NUM_COLUMNS indices, -1 for none;
        flat), the warm start; the solution's basis is the next tick's.
        `hold`: the weighted LP's basis held (solve_weighted); refused with
        priorities "lexicographic", whose levels would each need theirs."""
        if hold:
            self.require_holdable()
        if bases is None:
            known = [None] * self.num_bases
        elif self.num_bases == 1:  # the weighted LP's own
            known = [bases if bases[0] >= 0 else None]
        else:
            rows = np.asarray(bases).reshape(self.num_bases, NUM_COLUMNS)
            known = [row if row[0] >= 0 else None for row in rows]
        if self.priorities == "lexicographic" and self._finite:
            lex = self.lexicographic.solve(known[1:])
            if lex.success:
                cost = float(self.weights @ (self.component_costs @ lex.x))
                basis = _packed([known[0], *lex.bases])
                return self._solution(
                    lex.x, cost, lex.solves, lexicographic=True, basis=basis
                )
            weighted = self.solve_weighted(known[0])
            return replace(
                weighted,
                lp_solves=weighted.lp_solves + lex.solves,
                basis=_packed([weighted.basis, *lex.bases]),
            )
        solution = self.solve_weighted(known[0], hold=hold)
        if self.priorities == "lexicographic":  # unusable data: keep them
            return replace(solution, basis=_packed(known))
        return solution

    def require_holdable(self):
        """Raises ValueError unless an active set can be held: the weighted
        LP only (the lexicographic levels would each need their own)."""
        if self.priorities != "weighted":
            raise ValueError(
                "an active set is held for the weighted LP only (priorities: "
                f"weighted), got priorities {self.priorities!r}"
            )

    def solve_weighted(self, basis=None, *, hold=False):
        """The weighted LP of eq. 40 (one solve). With `basis` (the last
        tick's LPSolution.basis) its vertex for this tick's data, when
        kernel.certified_vertex proves it optimal (primal and dual
        feasible to 1e-9: an exact optimum, no pivot); else Clp, cold, whose
        optimum (within Clp's own tolerances, 1e-7 on its scaled model)
        and multipliers give the basis for the next tick. With `hold` the
        basis's vertex whether or not it is optimal (its active set held:
        the LP's solution on that piece, affine in the data, which a
        linearization differentiates; Clp only where it is singular)."""
        if not self._finite:  # non-finite data: Clp would "solve" it
            return self._failure()
        A, lower, upper = self._lp_rows
        if basis is not None:
            try:
                certified, x = certified_vertex(
                    A, lower, upper, self._upper, self._cost_vector, basis
                )
            except (ZeroDivisionError, np.linalg.LinAlgError):  # a singular basis
                certified = False
            if hold and not certified:
                x = basis_vertex(A, lower, upper, self._upper, basis)
                certified = x is not None
            if certified:
                cost = float(self._cost_vector @ x)
                return self._solution(x, cost, 1, basis=basis, warm=True)
        result = self._solver.Solve(self.prog)
        if not result.is_success():
            return self._failure()
        # get_x_val: GetSolution(x) costs 20x as much.
        x = result.get_x_val()[self._x_index]
        basis = self._optimal_basis(result, x)
        return self._solution(x, result.get_optimal_cost(), 1, basis=basis)

    def _optimal_basis(self, result, x):
        """The basis of Clp's optimum x (kernel.optimal_basis) or None."""
        duals = [result.GetDualSolution(self._rows)]
        if self._compatibility is not None:
            duals.append(result.GetDualSolution(self._compatibility))
        return optimal_basis(
            self._lp_rows, self._upper, x, np.concatenate(duals), self._cost_vector
        )

    def _failure(self):
        nan = np.full(18, np.nan)
        return LPSolution(
            False,
            np.zeros(self.num_joints),
            np.inf,
            nan,
            nan,
            np.full(NUM_COLUMNS, np.nan),
        )

    def _solution(self, x, cost, lp_solves, lexicographic=False, **basis):
        tau, forces, errors = self.outputs(x)
        return LPSolution(
            True, tau, cost, errors, forces, x, lp_solves, lexicographic, **basis
        )

    def gravity_compensation_torques(self, solution):
        """The torques (n) that would make the backpack force zero with the
        inter-foot columns of `solution` kept: the solution's tau less
        T[:, p_a] f_a, since f_a = target + D_a x moves one for one with
        the p_a columns (the affine maps of the last update()). Clipped to
        the torque limits; the controller decays toward it when it holds
        (Sec. VI-D.2's gravity compensation from the last good state)."""
        tau = solution.tau - self._tau_x[:, _P_A] @ solution.forces[0:6]
        return self.clipped(tau)

    def clipped(self, tau):
        """tau within the torque limits (np.clip's values, a third of its
        cost on a tick's few entries)."""
        return np.minimum(np.maximum(tau, self._lowest_torques), self.torque_limits)

    def dead_zone_widths(self):
        """The dead-zone widths (6) of the last update()."""
        return self._dead_zone

    def outputs(self, x):
        """(tau, f, e) at columns x, for the data of the last update()."""
        forces = self._f_0 + self._f_x @ x
        return self._tau_0 + self._tau_x @ x, forces, self._errors(forces)

    def _errors(self, forces):
        f_d = self._G_d @ forces[6:18]
        return np.concatenate([f_d, forces[0:6] - self._target, f_d])

    def evaluate(self, tau):
        """(f(tau), e(tau)) through eq. 43 (or, for fewer than twelve joints,
        its compatible solution) for the data of the last update() (for
        checks: the LP itself never inverts J)."""
        forces = self._reaction.offset + self._reaction.gain @ tau
        return forces, self._errors(forces)
