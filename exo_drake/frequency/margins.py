"""The human phase margin (Definition 2) and the bandwidth limit it sets.

    margin = angle C_H(j w_c) - angle H(j w_c) + 180 deg,  |C_H(j w_c)| = |H(j w_c)|

For the complex-stiffness human angle H = phi, which is the paper's
"angle C_H - phi + 180". The margin at each crossover is the phase of
-C_H/H there, taken in (-180, 180]: the angle by which the loop's
frequency response L = C_H / H misses the critical point -1, whatever
branch C_H's unwrapped phase is on (a phase unwrapped from a frequency where
it is not known reads the same crossover 360 deg off).

Whether the loop closed by the human (1 + L = 0) is stable is decided
separately, by the encirclement count of the Nyquist criterion:
Z = P - (change of arg(1 + L) round the contour) / 2 pi, with P the open-loop
unstable poles of C_H (the human has none) and the contour indented round
the slow poles below the grid's lowest frequency (a mass's double
integrator, a posture's drift). The margin reported is the smallest phase
rotation of L that changes that verdict: min |margin at a crossover|,
positive when the loop is stable and negative when it is not. It is the
paper's worst margin wherever every crossover's margin has the loop's sign
(an open-loop stable C_H crossing once), and it is > 0 exactly when the
closed loop is stable for any C_H, with or without unstable poles.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq

from exo_drake.control.amplification import AmplificationShape
from exo_drake.math.bisection import bisect_log, require_rel_tol
from exo_drake.math.state_space import response_at
from exo_drake.math.validation import require_in_range

__all__ = [
    "Crossover",
    "HumanPhaseMargin",
    "BandwidthLimit",
    "OneDofCompliance",
    "human_phase_margin",
    "human_side_compliance",
    "max_stable_bandwidth",
    "frequency_grid",
    "unwrapped_phase_deg",
    "principal_deg",
]

_POINTS_PER_DECADE = 400


@dataclass(frozen=True)
class Crossover:
    """One human crossover: |C_H(j w)| = |H(j w)|."""

    frequency_rad_s: float
    compliance_phase_deg: float  # unwrapped from low frequency (for plots)
    human_phase_deg: float
    margin_deg: float  # the phase of -C_H / H there, in (-180, 180]


@dataclass(frozen=True)
class HumanPhaseMargin:
    """Definition 2 at every crossover, and the closed loop's verdict.

    margin_deg: positive exactly when the loop closed by the human is
    stable. Stable: the smallest phase rotation of C_H / H that takes a
    crossover onto -1 (module docstring), in (0, 180]. Unstable: the paper's
    worst (smallest) crossover margin, or minus the smallest rotation when
    no crossover's margin is negative, in (-180, 0]. Either is the paper's
    worst margin when every crossover's margin has the loop's sign. Without
    a crossover: +inf when stable, -inf when not (no phase rotation of the
    loop changes it). crossover_rad_s: the crossover that
    sets it (NaN without one). closed_loop_unstable_poles: the encirclement
    count's Z; open_loop_unstable_poles: P (the poles of C_H outside the
    slow disk below the grid).
    """

    margin_deg: float
    crossover_rad_s: float
    crossovers: tuple
    open_loop_unstable_poles: int = 0
    reason: str = ""
    closed_loop_unstable_poles: int = 0

    @property
    def applicable(self):
        """Whether the margin decides stability: always, now that its sign
        is the encirclement count's (kept for callers that ask)."""
        return True

    @property
    def stable(self):
        """The loop closed by the human is stable (margin > 0)."""
        return self.margin_deg > 0.0


def frequency_grid(system, points_per_decade=_POINTS_PER_DECADE):
    """A log grid from 1/100 of the slowest to 100x the fastest pole or zero
    (capped at Nyquist for discrete systems), rad/s."""
    if isinstance(system, control.FrequencyResponseData):
        return np.asarray(system.omega, float)
    dt = system.dt if system.isdtime(strict=True) else 0.0
    roots = np.concatenate(
        [np.atleast_1d(system.poles()), np.atleast_1d(system.zeros())]
    )
    if dt:
        roots = np.log(roots[np.abs(roots) > 0]) / dt  # s-plane equivalents
    scales = np.abs(roots[np.isfinite(roots)])
    scales = scales[scales > 1e-9]
    lo = 1e-2 * scales.min() if scales.size else 1e-3
    hi = 1e2 * scales.max() if scales.size else 1e3
    if dt:
        hi = min(hi, 0.999 * math.pi / dt)
    lo = min(lo, hi / 1e3)
    decades = math.log10(hi / lo)
    return np.geomspace(lo, hi, max(int(decades * points_per_decade), 50))


def _evaluator(system):
    """omega -> complex response of a SISO LTI (None for FRD: grid only)."""
    if isinstance(system, control.FrequencyResponseData):
        return None
    if system.ninputs != 1 or system.noutputs != 1:
        raise ValueError(
            "compliance must be SISO (MIMO margins: open one loop at a time), "
            f"got {system.noutputs}x{system.ninputs}"
        )
    if system.isdtime(strict=True):
        dt = system.dt
        return lambda w: np.squeeze(
            response_at(system, np.exp(1j * np.asarray(w) * dt))
        )
    return lambda w: np.squeeze(response_at(system, 1j * np.asarray(w)))


def _low_frequency_order(omega, response):
    """n of the low-frequency asymptote c (j w)^-n, from the slope of the
    first two points (ValueError where the response is zero there, as a
    loop whose input does not reach its output gives)."""
    magnitude = np.abs(response[:2])
    if not (np.all(np.isfinite(magnitude)) and np.all(magnitude > 0.0)):
        raise ValueError(
            f"the compliance is {response[0]:.3g} at {omega[0]:.3g} rad/s: zero or "
            "not finite at the lowest frequencies (an input that does not reach "
            "the output, B = 0?), so its phase has no branch"
        )
    slope = np.log(magnitude[1] / magnitude[0]) / np.log(omega[1] / omega[0])
    return -round(slope)


def _low_frequency_phase_deg(omega, response):
    """Branch of the phase at omega[0] from the asymptote c (j w)^-n."""
    n = _low_frequency_order(omega, response)
    c = response[0] * (1j * omega[0]) ** n
    return -90.0 * n + (-180.0 if c.real < 0 else 0.0)


def unwrapped_phase_deg(omega, response):
    """Phase in degrees, unwrapped from omega[0], where the branch is set by
    the low-frequency asymptote c (j omega)^-n (see the module docstring).
    For plots and reports of C_H's phase; the margin does not use it."""
    phase = np.degrees(np.unwrap(np.angle(response)))
    anchor = _low_frequency_phase_deg(omega, response)
    return phase + 360.0 * round((anchor - phase[0]) / 360.0)


def principal_deg(angle_deg):
    """An angle in (-180, 180] degrees."""
    wrapped = math.fmod(float(angle_deg), 360.0)
    if wrapped > 180.0:
        wrapped -= 360.0
    elif wrapped <= -180.0:
        wrapped += 360.0
    return wrapped


def human_phase_margin(
    compliance, human, omega=None, *, open_loop_unstable_poles=None, arc=None
):
    """The human phase margin of a human-side compliance against a human.

    Args:
        compliance: C_H as a SISO python-control LTI (continuous or
            discrete) or FrequencyResponseData, m/N.
        human: a ComplexStiffnessHuman, a ConstantPhaseStiffness, or any
            object with `compliance(omega)` giving H(j omega) (no poles in
            the right half plane, H(-j omega) the conjugate).
        omega: frequency grid, rad/s (default: `frequency_grid`). Crossovers
            are bracketed on it and refined by root finding (LTI) or log-log
            interpolation (FRD); its lowest frequency is the radius of the
            slow disk the encirclement count goes round.
        open_loop_unstable_poles: for FrequencyResponseData, the number of
            poles of C_H with growth outside the slow disk, which makes the
            count possible (None, measured data: C_H is taken open-loop
            stable and the worst crossover decides, as the paper reads a
            measured margin; an LTI's poles are counted).
        arc: for FrequencyResponseData of a known model, s -> C_H(s) at
            complex s (1/s): the count then follows 1 + C_H/H round the slow
            disk's arc itself instead of from its asymptote (H continued as
            `arc_human` says).

    Returns:
        HumanPhaseMargin: the crossovers with their margins in (-180, 180]
        and the margin whose sign is the closed loop's (module docstring).

    Example:
        >>> import control
        >>> from exo_drake.human.stiffness import ComplexStiffnessHuman
        >>> C = control.tf([1.0], [10.0, 0.0, 0.0])  # a 10 kg mass
        >>> m = human_phase_margin(C, ComplexStiffnessHuman(1000.0, -20.0))
        >>> round(m.margin_deg, 6), round(m.crossover_rad_s, 6)
        (20.0, 10.0)
    """
    evaluate = _evaluator(compliance)  # first: it refuses a MIMO system
    omega = frequency_grid(compliance) if omega is None else np.asarray(omega, float)
    if (
        omega.ndim != 1
        or omega.size < 2
        or np.any(np.diff(omega) <= 0)
        or omega[0] <= 0
    ):
        raise ValueError("omega must be an increasing 1-D grid of positive rad/s")
    if evaluate is None:
        C = np.squeeze(compliance.frdata)
        if not np.allclose(compliance.omega, omega):
            raise ValueError("for FrequencyResponseData, omega must be its own grid")
    else:
        C = evaluate(omega)
    H = np.asarray(human.compliance(omega))
    if not (np.all(np.isfinite(C)) and np.all(np.isfinite(H))):
        raise ValueError("compliance or human response is not finite on the grid")
    crossovers = tuple(_crossovers(omega, C, H, evaluate, human))
    margins = [c.margin_deg for c in crossovers]
    try:
        if evaluate is None and open_loop_unstable_poles is None:
            raise ValueError("measured data: its poles are unknown")
        count = _EncirclementCount(compliance, human, omega, C, H, evaluate, arc)
        unstable, P = count.closed_loop_unstable(open_loop_unstable_poles)
        reason = ""
    except ValueError as e:
        # FRD of unknown poles, or one that ends where the loop's gain is
        # still >= 1: no count; C_H is taken open-loop stable (or as P says)
        # and the worst crossover decides, as for one crossing once.
        P = int(open_loop_unstable_poles or 0)
        unstable = int(P > 0 or (bool(margins) and min(margins) <= 0.0))
        reason = f"no encirclement count ({e}); the worst crossover decides"
    if unstable and not reason:
        reason = (
            f"the loop closed by the human has {unstable} unstable pole(s) "
            f"(C_H has {P} open-loop unstable pole(s) outside the slow disk)"
        )
    if not crossovers:
        margin = math.inf if not unstable else -math.inf
        return HumanPhaseMargin(margin, math.nan, (), P, reason, unstable)
    if not unstable:  # the smallest rotation to any crossover destabilizes
        chosen = min(crossovers, key=lambda c: abs(c.margin_deg))
        margin = abs(chosen.margin_deg)
    else:  # the paper's worst margin, or the nearest rotation when none < 0
        chosen = min(crossovers, key=lambda c: c.margin_deg)
        margin = chosen.margin_deg
        if margin >= 0.0:
            chosen = min(crossovers, key=lambda c: abs(c.margin_deg))
            margin = -abs(chosen.margin_deg)
    return HumanPhaseMargin(
        margin, chosen.frequency_rad_s, crossovers, P, reason, unstable
    )


def _crossovers(omega, C, H, evaluate, human):
    """Every crossing of |C| and |H| on the grid, refined, with its margin
    (the phase of -C/H, principal) and the unwrapped phases for reports."""
    phase_C = unwrapped_phase_deg(omega, C)
    phase_H = np.degrees(np.unwrap(np.angle(H)))
    gap = np.log(np.abs(C)) - np.log(np.abs(H))
    for i in np.flatnonzero(np.sign(gap[:-1]) * np.sign(gap[1:]) <= 0):
        if gap[i] == 0 and i > 0:
            continue  # a zero on the grid is decided by the interval ending there
        touch = i + 2 < gap.size and np.sign(gap[i]) * np.sign(gap[i + 2]) > 0
        if gap[i + 1] == 0 and touch:
            continue  # the magnitudes touch at omega[i + 1], they do not cross
        w = _refine_crossover(
            omega[i], omega[i + 1], gap[i], gap[i + 1], evaluate, human
        )
        t = math.log(w / omega[i]) / math.log(omega[i + 1] / omega[i])
        pc = phase_C[i] + t * (phase_C[i + 1] - phase_C[i])
        ph = phase_H[i] + t * (phase_H[i + 1] - phase_H[i])
        if evaluate is not None:  # exact phase at w on the same branch
            pc = _same_branch(np.degrees(np.angle(evaluate(w))), pc)
            ph = _same_branch(
                np.degrees(np.angle(human.compliance(np.array([w]))[0])), ph
            )
        pc, ph = float(pc), float(ph)
        yield Crossover(w, pc, ph, principal_deg(pc - ph + 180.0))


class _EncirclementCount:
    """Z = P - (change of arg(1 + L) round the Nyquist contour) / 2 pi for
    L = C_H / H, the contour indented round the slow disk |s| < omega[0].

    The contour: the frequency axis from omega[0] up (Delta), its mirror
    image (Delta again: L(-j w) is L(j w)'s conjugate), the arc round the
    slow disk, and the closure at the top (L -> 0 beyond a continuous
    system's grid; the point e^{j pi} of a discrete one's, where L is real).
    The arc's change is 2 arg(1 + L(j omega_0)) up to whole turns: nearest
    -n pi - 2 arg H(j omega_0) when |L| >= 1 there (L ~ c s^-n / H with n
    the slow disk's poles less its zeros, and a constant-phase human H ~
    s^(arg H / 90 deg), analytic in the right half plane, whose phase turns
    by 2 arg H round the arc; 0 for a spring), nearest 0 when |L| < 1
    (1 + L then stays off zero)."""

    _MAX_STEP = math.pi / 4  # rad of arg(1 + L) between samples (LTI: refined)

    def __init__(self, compliance, human, omega, C, H, evaluate, arc=None):
        self.human, self.evaluate, self.arc = human, evaluate, arc
        self.radius = float(omega[0])
        if evaluate is None:
            self.omega, self.L = omega, C / H
            self.slow_order = _low_frequency_order(omega, C)
            self.system = None
            return
        self.system = compliance
        roots = _s_plane(compliance)
        self.radius = _slow_radius(roots, self.radius)
        # The disk's poles less its zeros, from the response's slope at its
        # edge (a decade from any root): a non-minimal state space's
        # computed zeros need not cancel its poles to the digit.
        edge = self.radius * np.array([1.0, 1.05])
        self.slow_order = _low_frequency_order(edge, evaluate(edge))
        self.omega = self._count_grid(compliance, omega, roots)
        self.L = evaluate(self.omega) / np.asarray(human.compliance(self.omega))
        self._refine()

    def _count_grid(self, system, omega, roots):
        if system.isdtime(strict=True):
            top = math.pi / system.dt
        else:
            scales = np.abs(np.concatenate([roots["poles"], roots["zeros"]]))
            scales = scales[np.isfinite(scales)]
            top = max(omega[-1], 1e3 * (scales.max() if scales.size else 1.0))
        grid = np.geomspace(
            self.radius, top, 100 * max(int(np.log10(top / self.radius)), 1)
        )
        return np.unique(np.concatenate([grid, omega[omega <= top]]))

    def _refine(self):
        for _ in range(30):
            steps = np.abs(np.diff(np.angle(1.0 + self.L)))
            steps = np.minimum(steps, 2 * np.pi - steps)
            coarse = np.flatnonzero(steps > self._MAX_STEP)
            if not coarse.size or self.omega.size > 200_000:
                return
            middle = np.sqrt(self.omega[coarse] * self.omega[coarse + 1])
            L = self.evaluate(middle) / np.asarray(self.human.compliance(middle))
            order = np.argsort(np.concatenate([self.omega, middle]))
            self.omega = np.concatenate([self.omega, middle])[order]
            self.L = np.concatenate([self.L, L])[order]

    def _arc_change(self):
        """The change of arg(1 + L) along the arc s = r e^{j theta}, theta
        from -90 to 90 deg, with C_H from `arc` and H by arc_human."""
        theta = np.linspace(-0.5 * np.pi, 0.5 * np.pi, 721)
        s = self.radius * np.exp(1j * theta)
        L = np.asarray(self.arc(s)) / arc_human(self.human, self.radius, theta)
        phase = np.unwrap(np.angle(1.0 + L))
        return float(phase[-1] - phase[0])

    def open_loop_unstable(self, given):
        if self.system is None:
            return int(given or 0)
        growing = _unstable_poles(self.system)
        return int(np.sum(np.abs(growing) >= self.radius))

    def closed_loop_unstable(self, given):
        """(Z, P)."""
        P = self.open_loop_unstable(given)
        F = 1.0 + self.L
        delta = float(np.unwrap(np.angle(F))[-1] - np.unwrap(np.angle(F))[0])
        start, end = float(np.angle(F[0])), float(np.angle(F[-1]))
        if self.arc is not None:
            arc = self._arc_change()
        else:
            target = 0.0
            if abs(self.L[0]) >= 1.0:  # L ~ c s^-n / H, H ~ s^(arg H / 90 deg)
                human = self.human.compliance(self.omega[:1])[0]
                target = -self.slow_order * math.pi - 2.0 * float(np.angle(human))
            arc = 2 * start + 2 * math.pi * round((target - 2 * start) / (2 * math.pi))
        discrete_top = self.system is not None and self.system.isdtime(strict=True)
        if abs(self.L[-1]) >= 1.0 and not discrete_top:
            raise ValueError(
                f"|C_H / H| is {abs(self.L[-1]):.3g} >= 1 at the grid's highest "
                f"frequency ({self.omega[-1]:.3g} rad/s): the encirclement count "
                "needs the loop's gain below 1 there (extend the grid)"
            )
        close = math.radians(principal_deg(math.degrees(-2 * end)))
        turns = (2 * delta + arc + close) / (2 * math.pi)
        Z = P - turns
        if abs(Z - round(Z)) > 0.05:
            raise ValueError(
                f"the encirclement count of the human loop is {Z:.3f}, not a whole "
                "number: the frequency grid is too coarse near the critical point"
            )
        return int(round(Z)), P


def arc_human(human, radius, theta):
    """The human's compliance on the arc s = radius e^{j theta}: its own
    `compliance_at_s` where it has one (a rational spring), else the
    constant-phase continuation |H| e^{j arg H (2 theta / pi)} of its value
    at j radius (the complex-stiffness human, ~ s^(arg H / 90 deg))."""
    theta = np.asarray(theta, float)
    if hasattr(human, "compliance_at_s"):
        return np.asarray(human.compliance_at_s(radius * np.exp(1j * theta)))
    H = complex(np.asarray(human.compliance(np.array([radius])))[0])
    return abs(H) * np.exp(1j * np.angle(H) * (2.0 * theta / np.pi))


def _slow_radius(roots, near):
    """The slow disk's radius for an LTI: the geometric middle of the
    highest gap of at least a decade between its poles' and zeros'
    magnitudes that lies below `near` (the grid's lowest frequency), so
    that no root sits near the indentation; `near` when there is none."""
    magnitude = np.abs(np.concatenate([roots["poles"], roots["zeros"]]))
    magnitude = np.sort(magnitude[np.isfinite(magnitude) & (magnitude > 1e-9)])
    edges = np.concatenate([[1e-9], magnitude])
    gaps = [
        math.sqrt(a * b)
        for a, b in zip(edges[:-1], edges[1:], strict=True)
        if b >= 10 * a
    ]
    gaps = [r for r in gaps if r <= near]  # the disk lies below the grid
    return float(max(gaps)) if gaps else float(near)


def _s_plane(system):
    """Poles and zeros of an LTI as s-plane equivalents (log(z) / T)."""
    poles = np.atleast_1d(system.poles()).astype(complex)
    zeros = np.atleast_1d(system.zeros()).astype(complex)
    if system.isdtime(strict=True):
        with np.errstate(divide="ignore"):
            poles, zeros = (np.log(r) / system.dt for r in (poles, zeros))
    return {"poles": poles, "zeros": zeros}


def _unstable_poles(system, tolerance=1e-9):
    """Poles of an LTI C_H with growth (s-plane equivalents, 1/s): real
    part > 0 (continuous) or |z| > 1 (discrete), beyond a relative
    tolerance; none for FRD (no poles known: the caller vouches)."""
    if isinstance(system, control.FrequencyResponseData):
        return np.zeros(0, complex)
    poles = np.atleast_1d(system.poles()).astype(complex)
    if system.isdtime(strict=True):
        outside = poles[np.abs(poles) > 1.0 + tolerance]
        return np.log(outside) / system.dt
    scale = max(1.0, float(np.max(np.abs(poles)))) if poles.size else 1.0
    return poles[poles.real > tolerance * scale]


def _same_branch(principal_deg, near_deg):
    return principal_deg + 360.0 * round((near_deg - principal_deg) / 360.0)


def _refine_crossover(w0, w1, g0, g1, evaluate, human):
    if g0 == 0:
        return float(w0)
    if g1 == 0:
        return float(w1)
    if evaluate is None:
        return float(math.exp(math.log(w0) + g0 / (g0 - g1) * math.log(w1 / w0)))

    def gap(log_w):
        w = np.array([math.exp(log_w)])
        return float(
            np.log(np.abs(evaluate(w))) - np.log(np.abs(human.compliance(w)[0]))
        )

    return float(math.exp(brentq(gap, math.log(w0), math.log(w1), xtol=1e-12)))


def human_side_compliance(
    diagram, context, *, human_force_input="human_force", position_output="position"
):
    """C_H(s): the human-side compliance, by linearizing a diagram whose
    human loop is open (the human force enters at `human_force_input`, N;
    the interface position leaves at `position_output`, m).

    This is the same diagram that is simulated, with the spring's force
    replaced by an input (e.g. MakeTestbedDiagram(..., open_human_loop=True)).
    Returns a python-control StateSpace (continuous, or discrete with the
    diagram's period).
    """
    from exo_drake.frequency.linearization import LinearizePorts

    return LinearizePorts(diagram, context, human_force_input, position_output)


@dataclass(frozen=True)
class OneDofCompliance:
    """C_H(s) = C_E(s) (1 + eta(s) K(s)) of eqs. 7-9 for a mass M.

    Calling it with a bandwidth gives the compliance of the paper's one-DOF
    model at that bandwidth: with `exact_delay`, as FrequencyResponseData
    with the actuator's exact delay on `omega` (default: 1e-3 to 1e4
    rad/s, 400 points a decade); otherwise as a
    TransferFunction with the actuator's Pade delay.
    """

    mass: float
    alpha0: float
    zeta: float
    actuator: object  # exo_drake.machine.actuator.ActuatorModel
    exact_delay: bool = True
    omega: np.ndarray | None = None

    def environment_compliance_tf(self):
        """C_E(s) = 1 / (M s^2), eq. 7."""
        return control.tf([1.0], [self.mass, 0.0, 0.0])

    def shape(self, bandwidth):
        return AmplificationShape(self.alpha0, bandwidth, self.zeta)

    def response(self, bandwidth, omega):
        """C_H(j omega) with the exact delay, m/N."""
        omega = np.asarray(omega, float)
        alpha = self.shape(bandwidth).realized_amplification_response(
            omega, self.actuator
        )
        return alpha / (self.mass * (1j * omega) ** 2)

    def __call__(self, bandwidth):
        if not self.exact_delay:
            eta = self.actuator.eta_tf()
            return self.environment_compliance_tf() * self.shape(
                bandwidth
            ).realized_amplification_tf(eta)
        omega = self.omega
        if omega is None:
            omega = np.geomspace(1e-3, 1e4, 7 * _POINTS_PER_DECADE)
        return control.frd(self.response(bandwidth, omega), omega)


@dataclass(frozen=True)
class BandwidthLimit:
    """The bandwidth at which the worst human phase margin reaches a target."""

    bandwidth: float  # rad/s; inf if the target holds over the whole range
    target_margin_deg: float
    margin: HumanPhaseMargin  # at `bandwidth` (just on the safe side)
    evaluations: int


def max_stable_bandwidth(
    compliance_of_bandwidth: Callable,
    human,
    *,
    target_margin_deg=0.0,
    bandwidth_range=(1e-2, 1e4),
    rtol=1e-5,
):
    """The largest amplification bandwidth lambda keeping margin >= target.

    The paper's tuning premise (Sec. III-E) is that the margin falls as
    lambda rises; the search walks up a geometric ladder from the low end
    until the margin drops below target, then bisects in log lambda
    (exo_drake.math.bisection.bisect_log) until unsafe / safe - 1 <= `rtol`.
    Bisection needs no continuity, so a crossover appearing or vanishing is
    handled.

    Args:
        compliance_of_bandwidth: lambda -> C_H (LTI or FRD); e.g. an
            OneDofCompliance, or a linearized diagram for each lambda.
        human: as for `human_phase_margin`.
        target_margin_deg: required margin, degrees (0: the stability limit).
        bandwidth_range: (low, high) rad/s searched.
        rtol: relative tolerance on the returned bandwidth.
    """
    target = require_in_range(
        "target_margin_deg", target_margin_deg, low=-180, high=180
    )
    rtol = require_rel_tol(rtol, "rtol")
    low, high = (float(b) for b in bandwidth_range)
    if not (0 < low < high < math.inf):
        raise ValueError(
            "bandwidth_range must satisfy 0 < low < high < inf (rad/s), "
            f"got {bandwidth_range}"
        )
    evaluations = 0

    def margin(lam):
        nonlocal evaluations
        evaluations += 1
        return human_phase_margin(compliance_of_bandwidth(lam), human)

    m_low = margin(low)
    if m_low.margin_deg < target:
        raise ValueError(
            f"the margin is already {m_low.margin_deg:.3g} deg < target at the low end "
            f"of bandwidth_range ({low} rad/s)"
        )
    safe, safe_margin, unsafe = low, m_low, None
    lam = low
    while lam < high:
        lam = min(lam * 2.0, high)
        m = margin(lam)
        if m.margin_deg < target:
            unsafe = lam
            break
        safe, safe_margin = lam, m
    if unsafe is None:
        return BandwidthLimit(math.inf, target, safe_margin, evaluations)
    kept = {safe: safe_margin}  # margin at each bandwidth that keeps the target

    def keeps_target(lam):
        m = margin(lam)
        if m.margin_deg >= target:
            kept[lam] = m
        return m.margin_deg >= target

    safe, _ = bisect_log(keeps_target, safe, unsafe, rel_tol=rtol)
    return BandwidthLimit(safe, target, kept[safe], evaluations)
