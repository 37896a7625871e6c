"""The simulated exoskeleton loop, linearized: per-axis C_H and margins.

The diagram linearized is the one simulated (MakeExoStation), with
four settings a small-signal model needs: the plant's outputs computed from
the current state (no sampled abstract state), no sensor noise, the
vibration watchdog and any bandwidth schedule off, and an input added to
the operator's spring force (operator_wrench_perturbation_H). The loop is
settled at an operating point (OperatingPoint: a held operator intent),
then linearized by central differences of the whole diagram's 1 kHz step
(exo_drake.frequency.linearization.LinearizeByDifferences: the contact solver, the
LP and every Python block inside; what only observes, the SafetyMonitor
and the controller's logged predictions, left out). The result G (6 x 6,
discrete) maps the added force to the backpack's displacement from the
operator's reference with every operator spring in place.

The human-side compliance of axis i (Definition 1 of the paper, the human
loop opened at that axis, the other axes closed) follows exactly from G:
e_i = C_H (w_i + f_i) with the spring's force f_i = K_i e_i, so
C_H = G_ii / (1 - G_ii K_i), with K_i the ZOH form of the spring that is
simulated (its sign convention: f_i = K_i e_i, e = reference - pose).

The bandwidth is the amplification filter's Context parameter: the filter
is realized at `bandwidth_ceiling` and a bandwidth lambda below it runs that
realization time-warped (K(s; sigma lambda) = K(s / sigma; lambda), sigma =
lambda / ceiling), so its equilibrium state is the same at every bandwidth
and one settled context serves a whole bandwidth search. The scenario keeps
its own controller.bandwidth (nominal_bandwidth). The loop is differenced
once (at the ceiling, or at a bandwidth given) and each other bandwidth
changes only the filter's own rows of the linear model
(with_filter_dynamics).
"""

from dataclasses import dataclass, field

import control
import numpy as np
from pydrake.multibody.tree import JointIndex
from pydrake.systems.analysis import Simulator
from scipy.linalg import schur

from exo_drake.frequency.linearization import LinearizeByDifferences, SolverGuess
from exo_drake.frequency.margins import human_phase_margin
from exo_drake.human.operator import Keyframe
from exo_drake.human.stiffness import ComplexStiffnessHuman
from exo_drake.math.bisection import (
    bisect_log,
    log_midpoint,
    require_log_bracket,
    require_rel_tol,
)
from exo_drake.math.spatial_force import BACKPACK_AXES
from exo_drake.math.state_space import response_at

__all__ = [
    "OperatingPoint",
    "OPERATING_POINTS",
    "LINEARIZED_AXES",
    "ExoLoopLinearization",
    "ExoLoopLinearizer",
    "DiscreteSpring",
    "compliance_from_closed_loop",
    "AXIS_SETS",
    "resolve_operating_point",
    "DEFAULT_BANDWIDTH_CEILING",
    "with_filter_dynamics",
    "LoopNotSettledError",
    "SettleResidual",
    "settle_residual",
    "SETTLE_TOLERANCE",
    "SETTLE_WINDOW",
    "SLOW_RADIUS",
]

#: The amplified backpack axes a linearization reports (torque first).
LINEARIZED_AXES = ("ty", "fx", "fz")


def observer_states(loop):
    """The state that feeds nothing back, for LinearizeByDifferences'
    `exclude`, from the handles of a built loop (`loop.monitor`, None where
    there is none, and `loop.controller`): the safety monitor, and the Shared-Body
    Controller's held predicted forces and task errors and its priority diagnostics (its
    prediction and diagnostics groups: logged only), its fallback target
    (read only on a hold, which a linearization does not take) and its
    LP's basis (a warm start; the differences round back to the settled
    basis, so every perturbed step solves on it while it stays optimal,
    see SharedBodyController.basis_state_group)."""
    sbc, name = loop.controller, loop.controller.get_name()
    monitor = [] if loop.monitor is None else [loop.monitor.get_name()]
    return [
        *monitor,
        (name, sbc.prediction_state_group),
        (name, sbc.diagnostics_state_group),
        (name, sbc.fallback_state_group),
        (name, sbc.basis_state_group),
    ]


#: The amplified axis sets whose bandwidth limits are compared (linearized,
#: simulated, one-DOF): each sagittal axis alone, and all three (VI-D.4).
AXIS_SETS = (("ty",), ("fx",), ("fz",), ("ty", "fx", "fz"))


@dataclass
class OperatingPoint:
    """A held operator intent: keyframes ramping into it, then `settle_time`
    s (from t = 0) before the loop is linearized."""

    name: str
    keyframes: list = field(default_factory=lambda: [Keyframe()])
    settle_time: float = 4.0


OPERATING_POINTS = {
    "standing": OperatingPoint("standing"),
    "squat": OperatingPoint(
        "squat",
        [Keyframe(time=0.0), Keyframe(time=1.0, pelvis_offset=[0.0, 0.0, -0.08])],
        5.0,
    ),
    # The operator on the left foot, the right lifted 5 cm by its strap.
    "single_support": OperatingPoint(
        "single_support",
        [
            Keyframe(time=0.0),
            Keyframe(time=0.3, left_share=1.0),
            Keyframe(time=0.6, left_share=1.0, swing_height=[0.0, 0.05]),
        ],
        5.0,
    ),
}


#: The bandwidth a linearized loop is built at (and scaled down from), rad/s.
DEFAULT_BANDWIDTH_CEILING = 10.0

#: A loop is at rest for a linearization when, over the last SETTLE_WINDOW s
#: of its settle (sampled every 10 ms), the operator spring's force (its
#: stiffness times the backpack's deflection, per axis), its straight-line
#: trend removed, varies by at most SETTLE_TOLERANCE peak to peak (N m for
#: the torques, N for the forces). The band is 2 % of the 300 N the operator
#: spring carries standing at zero torque (VI-D.1, models/exo_p5.yaml), and
#: a torque band of the same share of 35 N m, rounded up (measured at 4 s:
#: the VI-D.4 variant leaves fz 3.3 N, exo_s8 2.1 N; a machine without
#: joint damping 11 N).
SETTLE_WINDOW = 0.5
SETTLE_TOLERANCE = (1.0, 1.0, 1.0, 6.0, 6.0, 6.0)


class LoopNotSettledError(ValueError):
    """The settle before a linearization did not reach rest: the
    linearization would be taken on a moving trajectory, not at an
    operating point."""


@dataclass(frozen=True)
class SettleResidual:
    """The operator spring's force over the last SETTLE_WINDOW s of a
    settle, its straight-line trend removed: its peak to peak per backpack
    axis (N m, N), the growth (the second half's peak to peak over the
    first half's, worst axis) and the trend's change over the window."""

    peak_to_peak: tuple
    growth: float
    drift: tuple = ()

    def offending_axes(self):
        """The axes above SETTLE_TOLERANCE, or all when it grows."""
        return [
            axis
            for axis, value, limit in zip(
                BACKPACK_AXES, self.peak_to_peak, SETTLE_TOLERANCE, strict=True
            )
            if value > limit
        ]

    @property
    def settled(self):
        return not self.offending_axes()


def settle_residual(samples, stiffness):
    """SettleResidual of `samples` (n x 6 backpack deflections, rad and m,
    evenly spaced over the window) for the operator's `stiffness` per axis.
    The straight line through each axis's force is removed first: a slow
    creep (a contact model's regularized stiction) is an operating point
    that moves slowly, an oscillation is not one (its drift is `drift`)."""
    force = np.asarray(samples, float) * np.asarray(stiffness, float)
    t = np.linspace(0.0, 1.0, force.shape[0])
    trend = np.polynomial.polynomial.polyfit(t, force, 1)
    residual = force - np.polynomial.polynomial.polyval(t, trend).T
    half = residual.shape[0] // 2
    first, second = (np.ptp(p, axis=0) for p in (residual[:half], residual[half:]))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(first > 0.0, second / first, 1.0)
    return SettleResidual(
        tuple(np.ptp(residual, axis=0).tolist()),
        float(ratio.max()),
        tuple(trend[1].tolist()),
    )


def resolve_operating_point(operating_point):
    """An OperatingPoint, or the one of OPERATING_POINTS a name names."""
    if isinstance(operating_point, OperatingPoint):
        return operating_point
    if operating_point in OPERATING_POINTS:
        return OPERATING_POINTS[operating_point]
    raise ValueError(
        f"operating_point must be one of {sorted(OPERATING_POINTS)} or an "
        f"OperatingPoint, got {operating_point!r}"
    )


def compliance_from_closed_loop(G, K):
    """C_H = G / (1 - G K): the human-side compliance of one axis (Definition
    1, the human loop opened there) from its response G with the operator's
    spring closed around it: e = C_H (w + f), f = K e (module docstring).

    G: the displacement per added force, e/w, at each frequency; K: the
    spring's stiffness response on the same grid (f = K e, the sign of the
    simulated spring; DiscreteSpring.stiffness_response). Arrays, complex.
    """
    return G / (1.0 - G * K)


class DiscreteSpring:
    """The simulated (ZOH) operator spring of one axis as a 'human' for
    human_phase_margin: compliance(omega) = 1 / K(e^{j omega T})."""

    def __init__(self, spring_ss):
        self.system = spring_ss

    def stiffness_response(self, omega):
        z = np.exp(1j * np.asarray(omega, float) * self.system.dt)
        return response_at(self.system, z)

    def compliance_at_s(self, s):
        """1 / K(e^{s T}) at complex s (1/s): the spring off the axis."""
        z = np.exp(np.asarray(s, complex) * self.system.dt)
        return 1.0 / response_at(self.system, z)

    def compliance(self, omega):
        return 1.0 / self.stiffness_response(omega)


@dataclass
class ExoLoopLinearization:
    """One linearization of the exoskeleton loop (see the module docstring).

    loop: G, python-control discrete StateSpace, 6 inputs (N m, N: the
    force added to the operator's) to 6 outputs (rad, m: reference - pose),
    hip frame, torque first. springs: the simulated spring per axis
    (discrete ss, N m/rad or N/m). humans: the scenario's
    ComplexStiffnessHuman per axis."""

    loop: control.StateSpace
    springs: list
    humans: list
    bandwidth: float
    operating_point: str
    _modal: tuple = field(default=None, repr=False)
    # C_H responses already computed, by (axis, the frequency grid's bytes):
    # margins against many operators share one response.
    _responses: dict = field(default_factory=dict, repr=False)
    # The springs' stiffness responses, by (axis, the grid's bytes): the same
    # at every bandwidth, so a linearizer shares one dict between its
    # linearizations.
    spring_responses: dict = field(default_factory=dict, repr=False)
    _compliance_poles: dict = field(default_factory=dict, repr=False)

    @property
    def period(self):
        return self.loop.dt

    @property
    def kinks(self):
        """Columns (state or input labels) at whose operating point the
        step has a kink (LinearizeByDifferences' nonsmooth_columns): when
        any, the linearization is not a small-signal model there."""
        return list(getattr(self.loop, "nonsmooth_columns", []))

    def poles_s(self):
        """Closed-loop poles as s-plane equivalents log(z) / T, 1/s."""
        with np.errstate(divide="ignore"):  # z = 0 (pure delays): -inf
            return np.log(self.loop.poles().astype(complex)) / self.period

    def growth_rate(self, min_frequency=0.0):
        """The largest real part of the poles (1/s) among those oscillating
        at >= min_frequency rad/s: > 0 means a growing mode."""
        s = self.poles_s()
        s = s[np.abs(s.imag) >= min_frequency]
        return float(s.real.max()) if s.size else -np.inf

    def compliance(self, axis):
        """C_H of `axis` (one of tx..fz) as a discrete python-control ss."""
        i = BACKPACK_AXES.index(axis)
        return control.feedback(self.loop[i, i], self.springs[i], sign=1)

    def compliance_response(self, axis, omega):
        """C_H(e^{j omega T}) on a grid (fast: see _loop_response)."""
        omega = np.asarray(omega, float)
        key = (axis, omega.tobytes())
        if key not in self._responses:
            self._responses[key] = self._compliance_response(axis, omega)
        return self._responses[key].copy()

    def _compliance_response(self, axis, omega):
        i = BACKPACK_AXES.index(axis)
        z = np.exp(1j * np.asarray(omega, float) * self.period)
        G = self._loop_response(i, z)
        key = (i, omega.tobytes())
        if key not in self.spring_responses:
            spring = DiscreteSpring(self.springs[i])
            self.spring_responses[key] = spring.stiffness_response(omega)
        K = self.spring_responses[key]
        return compliance_from_closed_loop(G, K)

    def _loop_response(self, i, z):
        """G_ii(z) from the complex Schur form A = Q T Q^H (well-conditioned
        even where A is defective, e.g. the actuators' delay chains): one
        back substitution for all frequencies at once."""
        if self._modal is None:
            T, Q = schur(self.loop.A.astype(complex), output="complex")
            self._modal = (T, Q.conj().T @ self.loop.B, self.loop.C @ Q)
        T, QB, CQ = self._modal
        n = T.shape[0]
        X = np.zeros((n, z.size), complex)
        for k in range(n - 1, -1, -1):
            X[k] = (QB[k, i] + T[k, k + 1 :] @ X[k + 1 :]) / (z - T[k, k])
        return CQ[i] @ X + self.loop.D[i, i]

    def margin(self, axis, human=None, omega=None):
        """The human phase margin of `axis` (HumanPhaseMargin) against
        `human` (default: the scenario's ComplexStiffnessHuman of that axis;
        DiscreteSpring(spring) for the simulated one), its sign the
        encirclement count's with C_H's open-loop unstable poles outside the
        slow disk (below the grid's lowest frequency, SLOW_RADIUS) counted."""
        i = BACKPACK_AXES.index(axis)
        omega = _grid(self.period) if omega is None else np.asarray(omega, float)
        response = self.compliance_response(axis, omega)
        human = self.humans[i] if human is None else human
        growing = self.open_loop_unstable_poles(axis)
        return human_phase_margin(
            control.frd(response, omega),
            human,
            omega=omega,
            open_loop_unstable_poles=int(np.sum(np.abs(growing) >= omega[0])),
            arc=lambda s: self._compliance_at_s(i, s),
        )

    def _compliance_at_s(self, i, s):
        """C_H of axis i at complex s (1/s), off the frequency axis (the
        encirclement count's arc round the slow disk)."""
        z = np.exp(np.asarray(s, complex) * self.period)
        K = np.atleast_1d(np.squeeze(self.springs[i](z)))
        return compliance_from_closed_loop(self._loop_response(i, z), K)

    def open_loop_unstable_poles(self, axis):
        """Poles of C_H outside the unit circle (the human loop opened at
        `axis`), as s-plane equivalents (1/s)."""
        if axis not in self._compliance_poles:
            poles = self.compliance(axis).poles()
            outside = poles[np.abs(poles) > 1.0 + 1e-9].astype(complex)
            self._compliance_poles[axis] = np.log(outside) / self.period
        return self._compliance_poles[axis].copy()

    def unstable_poles(self, slow_radius=None):
        """Closed-loop poles (s-plane equivalents, 1/s) that grow, outside
        the slow disk |s| < slow_radius (default SLOW_RADIUS: the posture's
        drift, the margins' indentation)."""
        radius = SLOW_RADIUS if slow_radius is None else slow_radius
        s = self.poles_s()
        return s[(s.real > 0.0) & (np.abs(s) >= radius)]

    @property
    def stable(self):
        """No closed-loop pole grows outside the slow disk: the verdict
        every margin's sign must agree with (the margins' own count)."""
        return self.unstable_poles().size == 0

    def margin_applicable(self, axis, min_frequency=1.0):
        """Kept for callers that ask: every margin decides now (its sign is
        the encirclement count's, with C_H's unstable poles counted)."""
        return True


def contact_solver_guess(plant):
    """The SolverGuess of a discrete MultibodyPlant: SAP (and its lagged and
    similar approximations) start each step from the plant's velocities and
    return them when they already meet its tolerance; its problem's data
    beside the state are the plant's inputs."""
    ports = [
        plant.get_actuation_input_port(),
        plant.get_applied_generalized_force_input_port(),
    ]
    spatial = plant.get_applied_spatial_force_input_port()

    def problem(root_context):
        context = plant.GetMyContextFromRoot(root_context)
        parts = [
            np.asarray(p.Eval(context), float) for p in ports if p.HasValue(context)
        ]
        if spatial.HasValue(context):
            for force in spatial.Eval(context):
                parts += [force.p_BoBq_B, force.F_Bq_W.get_coeffs()]
        return np.concatenate(parts) if parts else np.zeros(0)

    nq = plant.num_positions()
    return SolverGuess(plant.get_name(), slice(nq, None), problem)


def undamped_joints(plant):
    """Names of the plant's joints with a degree of freedom but no damping
    (welds and the floating base left out)."""
    names = []
    for index in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(index))
        if joint.num_velocities() == 0 or joint.type_name() == "quaternion_floating":
            continue
        if not np.any(np.asarray(joint.default_damping_vector()) > 0.0):
            names.append(joint.name())
    return names


def with_filter_dynamics(loop, rows, base, new, *, name="amplification filter"):
    """`loop` (a discrete ss from LinearizeByDifferences) with the update
    rows of one linear filter's states changed from `base` = (A_d, B_d), the
    filter's dynamics it was linearized with, to `new` = (A_d', B_d').

    The filter's update is x_f+ = A_d x_f + B_d u_f, its input u_f a
    function of the loop's state and input, and its output C x_f + D u_f
    does not change with (A_d, B_d). So only its own rows of [A B] change:
    they are A_d E + B_d J with E the selector of its states and J the
    Jacobian of u_f, which follows from the base rows by least squares on
    B_d (exact where B_d has full column rank; a zero column, an axis the
    filter does not amplify, has no state and no effect). Rows that do not
    have this form are refused (ValueError): they would not be the filter's.
    `rows`: the indices of the filter's states in `loop`'s state."""
    rows = np.asarray(rows, int)
    A_base, B_base = (np.asarray(m, float) for m in base)
    A_new, B_new = (np.asarray(m, float) for m in new)
    n, nu = loop.A.shape[0], loop.B.shape[1]
    square = (rows.size, rows.size)
    if A_base.shape != square or A_new.shape != square:
        raise ValueError(
            f"{name}: A_d must be {square} (its {rows.size} states), got "
            f"{A_base.shape} and {A_new.shape}"
        )
    if B_base.shape[0] != rows.size or B_new.shape != B_base.shape:
        raise ValueError(
            f"{name}: B_d must have {rows.size} rows, both the same shape, got "
            f"{B_base.shape} and {B_new.shape}"
        )
    M = np.hstack([loop.A[rows], loop.B[rows]])
    E = np.zeros((rows.size, n + nu))
    E[np.arange(rows.size), rows] = 1.0
    J = np.linalg.lstsq(B_base, M - A_base @ E, rcond=None)[0]
    residual = np.abs(M - A_base @ E - B_base @ J).max()
    if residual > 1e-9 * max(1.0, np.abs(M).max()):
        raise ValueError(
            f"{name}: the rows of its states are not A_d x + B_d u (residual "
            f"{residual:.3g}); was the loop linearized with these dynamics?"
        )
    changed = A_new @ E + B_new @ J
    A, B = loop.A.copy(), loop.B.copy()
    A[rows], B[rows] = changed[:, :n], changed[:, n:]
    out = control.ss(A, B, loop.C, loop.D, loop.dt, states=loop.state_labels)
    for attribute in ("difference_steps", "nonsmooth_columns"):
        if hasattr(loop, attribute):
            setattr(out, attribute, getattr(loop, attribute))
    return out


#: The slow disk, rad/s: closed-loop and C_H poles with |s| below it are the
#: posture's drift (rates ~1e-3 /s), not the amplification's; the margins'
#: frequency grid starts there and their encirclement count goes round it.
SLOW_RADIUS = 0.1


def _grid(period, points_per_decade=200):
    high = 0.95 * np.pi / period
    return np.geomspace(
        SLOW_RADIUS, high, int(np.log10(high / SLOW_RADIUS) * points_per_decade)
    )


class ExoLoopLinearizer:
    """Settles a scenario's loop once at an operating point; linearizes it
    at any bandwidth <= bandwidth_ceiling (rad/s). The scenario must be the
    loop's as the module docstring says (outputs unsampled, no noise, no
    watchdog, schedule or probe, the operator at the point): the diagrams
    layer's LoadLoopScenario loads it so and MakeLoopStation checks it.

    `make_diagram(scenario, *, operator_wrench_input,
    amplification_realized_at, operating_point)` builds the closed loop (diagrams'
    `MakeLoopStation`), its filter realized at the ceiling: an object with `diagram`,
    `plant`, `create_context()` and the handles the linearizer uses, never
    a name: `wrench_perturbation_input` (the diagram's input of a force
    added to the operator's), `pose_error_output` (the spring's
    deflection), `amplification` (the AmplificationFilter),
    `operator_spring` (the HumanSpring), `controller` (the
    SharedBodyController) and `monitor` (a SafetyMonitor, or None).

    `step`, `one_sided_tolerance`: the differences start at 1e-4 (rad, m,
    rad/s, m/s; relative above magnitude 1) and shrink tenfold while a
    column's forward and backward quotients disagree by more than 1e-3 of
    it, so each column stays on one linear piece of the LP (its optimum is
    piecewise linear in the state; fixed steps that straddle an active-set
    change give a wrong margin). Where the operating point sits on a kink
    itself (columns that never agree down to 1e-8), `kinks` lists them: the
    linearization there is one piece's, not a small-signal model.

    `differenced_bandwidth` (rad/s, default the ceiling): where the loop is
    differenced, once (linearize). The differences' steps depend a little
    on the filter's rows (a column's agreement is relative to all of it),
    so a bandwidth whose numbers matter most (the scenario's, where its
    margins are reported) is best differenced itself.
    """

    def __init__(
        self,
        scenario,
        operating_point="standing",
        *,
        make_diagram,
        bandwidth_ceiling=DEFAULT_BANDWIDTH_CEILING,
        settle_bandwidth=0.8,
        step=1e-4,
        one_sided_tolerance=1e-3,
        differenced_bandwidth=None,
    ):
        point = resolve_operating_point(operating_point)
        if not 0.0 < settle_bandwidth <= bandwidth_ceiling:
            raise ValueError(
                "settle_bandwidth must be in (0, bandwidth_ceiling], got "
                f"{settle_bandwidth}"
            )
        self.scenario = scenario
        self.operating_point = point
        self.ceiling = float(bandwidth_ceiling)
        self.differenced_bandwidth = self.ceiling
        self._differenced = None  # the loop differenced once
        self.difference_at(
            self.ceiling if differenced_bandwidth is None else differenced_bandwidth
        )
        self.step = step
        self.one_sided_tolerance = one_sided_tolerance
        self.exo = make_diagram(
            self.scenario,
            operator_wrench_input=True,
            amplification_realized_at=self.ceiling,
            operating_point=point,
        )
        diagram = self.exo.diagram
        self.context = self.exo.create_context()
        self._filter = self.exo.amplification
        self._filter_context = self._filter.GetMyMutableContextFromRoot(self.context)
        self._differenced = None  # the loop differenced once
        self._spring_responses = {}  # shared by its linearizations
        self._set_bandwidth(settle_bandwidth)
        self.settle_bandwidth = float(settle_bandwidth)
        self.residual = self._settle(Simulator(diagram, self.context))
        spring = self.exo.operator_spring
        self.springs = [
            spring.axis_state_space(i).to_control() for i in range(len(BACKPACK_AXES))
        ]
        h = self.scenario.human
        self.humans = [ComplexStiffnessHuman(k, h.phase_lag_deg) for k in h.stiffness]
        if not self.residual.settled:
            raise LoopNotSettledError(self._not_settled_message())

    def _settle(self, simulator):
        """Advances to the point's settle time, sampling the backpack's
        deflection every 10 ms over the last SETTLE_WINDOW s (the same
        trajectory as one AdvanceTo: the diagram is discrete)."""
        end = self.operating_point.settle_time
        output = self.exo.pose_error_output
        times = end - SETTLE_WINDOW + 0.01 * np.arange(round(SETTLE_WINDOW / 0.01) + 1)
        samples = []
        for t in times[times > 0.0]:
            simulator.AdvanceTo(float(t))
            samples.append(np.array(output.Eval(self.context), float))
        return settle_residual(samples, self.scenario.human.stiffness)

    def _not_settled_message(self):
        r = self.residual
        worst = ", ".join(
            f"{a} {r.peak_to_peak[BACKPACK_AXES.index(a)]:.3g}"
            for a in r.offending_axes()
        )
        undamped = undamped_joints(self.exo.plant)
        causes = [
            f"joints without damping ({', '.join(undamped)})" if undamped else "",
            f"the settle bandwidth {self.settle_bandwidth:g} rad/s above the "
            "loop's limit",
            "an operating point the machine cannot hold (check-model)",
        ]
        return (
            f"the loop at {self.operating_point.name} did not settle in "
            f"{self.operating_point.settle_time:g} s: the operator spring's force "
            f"varies by {worst} (N m, N) peak to peak over the last "
            f"{SETTLE_WINDOW:g} s (allowed {SETTLE_TOLERANCE[0]:g} N m, "
            f"{SETTLE_TOLERANCE[3]:g} N), growth x{r.growth:.2f}; likely causes: "
            + "; ".join(c for c in causes if c)
        )

    def _set_bandwidth(self, bandwidth):
        """The filter's bandwidth parameter in the linearizer's context (the
        filter is realized at the ceiling: a bandwidth below it is the
        realization time-warped by bandwidth / ceiling)."""
        if not 0.0 < bandwidth <= self.ceiling:
            raise ValueError(
                f"bandwidth must be in (0, {self.ceiling:g}] rad/s (the "
                f"linearizer's bandwidth_ceiling), got {bandwidth}"
            )
        self._filter.set_bandwidth(self._filter_context, bandwidth)

    @property
    def nominal_bandwidth(self):
        """The scenario's bandwidth (controller.bandwidth), rad/s."""
        return float(self.scenario.controller.bandwidth)

    def difference_at(self, bandwidth):
        """Sets differenced_bandwidth (rad/s, in (0, ceiling]) before the
        first linearize: where the whole loop is differenced."""
        if not 0.0 < bandwidth <= self.ceiling:
            raise ValueError(
                f"differenced_bandwidth must be in (0, {self.ceiling:g}] rad/s "
                f"(the bandwidth_ceiling), got {bandwidth}"
            )
        if float(bandwidth) != self.differenced_bandwidth:
            self.differenced_bandwidth = float(bandwidth)
            self._differenced = None

    def linearize(self, bandwidth):
        """ExoLoopLinearization at `bandwidth` rad/s (the settled state).

        The whole loop is differenced once, at `differenced_bandwidth` (by
        default the ceiling); each other bandwidth then changes only the
        amplification filter's own update rows
        (with_filter_dynamics): the bandwidth enters the loop nowhere else
        (the filter's output, C x + D u, does not depend on it). So a
        bandwidth search or grid costs one linearization, not one per
        bandwidth; linearize_directly differences the loop at the bandwidth
        itself (the reference the tests compare this with)."""
        self._set_bandwidth(bandwidth)
        base = self.differenced_bandwidth
        if self._differenced is None:
            self._set_bandwidth(base)
            self._differenced = self._differences()
            self._set_bandwidth(bandwidth)
        if bandwidth == base:
            return self._linearization(self._differenced, bandwidth)
        loop = with_filter_dynamics(
            self._differenced,
            self._filter_rows,
            self._filter.discrete_dynamics(base),
            self._filter.discrete_dynamics(bandwidth),
        )
        return self._linearization(loop, bandwidth)

    def linearize_directly(self, bandwidth):
        """ExoLoopLinearization at `bandwidth` rad/s, the whole loop
        differenced at that bandwidth (as linearize, at one linearization
        per call)."""
        self._set_bandwidth(bandwidth)
        return self._linearization(self._differences(), bandwidth)

    def _differences(self):
        """The loop differenced with the LP's active set held (the settled
        basis: SharedBodyController.set_active_set), so that every
        perturbed step solves on the piece the loop rests on."""
        sbc = self.exo.controller
        sbc_context = sbc.GetMyMutableContextFromRoot(self.context)
        sbc.set_active_set(sbc_context, "held")
        try:
            loop = LinearizeByDifferences(
                self.exo.diagram,
                self.context,
                self.exo.wrench_perturbation_input.get_name(),
                self.exo.pose_error_output.get_name(),
                exclude=observer_states(self.exo),
                step=self.step,
                one_sided_tolerance=self.one_sided_tolerance,
                solver_guess=contact_solver_guess(self.exo.plant),
            )
        finally:
            sbc.set_active_set(sbc_context, "optimal")
        if loop.unresolved_columns:
            raise ValueError(
                f"the loop at {self.operating_point.name}: the contact solver "
                f"returned its guess for {len(loop.unresolved_columns)} columns "
                f"({', '.join(loop.unresolved_columns[:4])}, ...) even at steps "
                "1000x the first: not linearizable there"
            )
        return loop

    @property
    def _filter_rows(self):
        labels = list(self._differenced.state_labels)
        name = self._filter.get_name()
        n = self._filter.state_space().num_states
        return [labels.index(f"{name}/{k}") for k in range(n)]

    def _linearization(self, loop, bandwidth):
        return ExoLoopLinearization(
            loop,
            self.springs,
            self.humans,
            bandwidth,
            self.operating_point.name,
            spring_responses=self._spring_responses,
        )

    def max_stable_bandwidth(
        self, low=0.5, high=None, *, min_frequency=1.0, rel_tol=0.01
    ):
        """(lambda_max, its ExoLoopLinearization or None): the bandwidth at
        which the loop stops being stable: a pole grows outside the slow
        disk (`stable`, the margins' verdict; a real pole too) or a mode
        oscillating at >= min_frequency rad/s grows: the geometric midpoint
        of the bracket that bisection in log bandwidth (bisect_log) leaves
        once high / low - 1 <= `rel_tol`. Slow modes (the posture's drift,
        rates ~1e-3 /s at every bandwidth) are not the amplification's.
        Returns (high, None) when stable up to `high` (default: the
        ceiling), (low, None) when unstable already at `low`."""
        high = self.ceiling if high is None else high
        require_log_bracket(low, high)
        require_rel_tol(rel_tol)

        def stable(bandwidth):
            lin = self.linearize(bandwidth)
            return lin.stable and lin.growth_rate(min_frequency) <= 0.0

        if stable(high):
            return high, None
        if not stable(low):
            return low, None
        low, high = bisect_log(stable, low, high, rel_tol=rel_tol)
        middle = log_midpoint(low, high)
        return middle, self.linearize(middle)
