"""The human phase margin (Definition 2) and the bandwidth limit it sets.

    margin = angle C_H(j w_c) - angle H(j w_c) + 180 deg,  |C_H(j w_c)| = |H(j w_c)|

For the complex-stiffness human angle H = phi, which is the paper's
"angle C_H - phi + 180". The compliance phase is unwrapped from the lowest
frequency, where its branch is fixed by the low-frequency asymptote
c (j w)^-n of a real rational system (c real: -90 n degrees, minus 180 if
c < 0; a mass-like port starts at -180). Every crossover is found and the
worst (smallest) margin is reported.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq

from exo_drake.control.amplification import AmplificationShape
from exo_drake.math.bisection import bisect_log, require_rel_tol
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
]

_POINTS_PER_DECADE = 400


@dataclass(frozen=True)
class Crossover:
    """One human crossover: |C_H(j w)| = |H(j w)|."""

    frequency_rad_s: float
    compliance_phase_deg: float  # unwrapped from low frequency
    human_phase_deg: float
    margin_deg: float


@dataclass(frozen=True)
class HumanPhaseMargin:
    """Definition 2 evaluated at every crossover; the worst one first.

    margin_deg is +inf and crossover_rad_s NaN when the magnitudes never
    cross on the frequency grid. Definition 2 presumes C_H itself stable:
    when it has open-loop unstable poles (`open_loop_unstable_poles` > 0)
    the margin does not decide stability (the Nyquist count needs the
    encirclements, which a margin does not give): margin_deg and
    crossover_rad_s are NaN, `applicable` False with the `reason`, and
    `stable` False (never certified). The crossovers found are kept.
    """

    margin_deg: float
    crossover_rad_s: float
    crossovers: tuple
    open_loop_unstable_poles: int = 0
    reason: str = ""

    @property
    def applicable(self):
        """Whether the margin decides stability (C_H open-loop stable)."""
        return self.open_loop_unstable_poles == 0

    @property
    def stable(self):
        """The margin's verdict: True when applicable and the worst margin
        is positive."""
        return self.applicable and self.margin_deg > 0.0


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
        return lambda w: np.squeeze(system(np.exp(1j * np.asarray(w) * dt)))
    return lambda w: np.squeeze(system(1j * np.asarray(w)))


def _low_frequency_phase_deg(omega, response):
    """Branch of the phase at omega[0] from the asymptote c (j w)^-n."""
    slope = np.log(abs(response[1]) / abs(response[0])) / np.log(omega[1] / omega[0])
    n = -round(slope)
    c = response[0] * (1j * omega[0]) ** n
    return -90.0 * n + (-180.0 if c.real < 0 else 0.0)


def unwrapped_phase_deg(omega, response):
    """Phase in degrees, unwrapped from omega[0], where the branch is set by
    the low-frequency asymptote c (j omega)^-n (see the module docstring)."""
    phase = np.degrees(np.unwrap(np.angle(response)))
    anchor = _low_frequency_phase_deg(omega, response)
    return phase + 360.0 * round((anchor - phase[0]) / 360.0)


def human_phase_margin(compliance, human, omega=None):
    """The human phase margin of a human-side compliance against a human.

    Args:
        compliance: C_H as a SISO python-control LTI (continuous or
            discrete) or FrequencyResponseData, m/N.
        human: a ComplexStiffnessHuman, a ConstantPhaseStiffness, or any
            object with `compliance(omega)` giving H(j omega).
        omega: frequency grid, rad/s (default: `frequency_grid`). Crossovers
            are bracketed on it and refined by root finding (LTI) or log-log
            interpolation (FRD).

    Returns:
        HumanPhaseMargin (not applicable, margin NaN, when an LTI C_H has
        open-loop unstable poles; an FRD's poles are unknown here, so the
        caller must know it stable).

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
    phase_C = unwrapped_phase_deg(omega, C)
    phase_H = np.degrees(np.unwrap(np.angle(H)))
    gap = np.log(np.abs(C)) - np.log(np.abs(H))

    crossovers = []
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
        crossovers.append(Crossover(w, pc, ph, pc - ph + 180.0))
    unstable = _unstable_poles(compliance)
    if unstable.size:
        fastest = float(np.max(unstable.real))
        reason = (
            f"C_H has {unstable.size} open-loop unstable pole(s) (largest growth "
            f"rate {fastest:.3g} /s): Definition 2's margin does not decide "
            "stability; count the encirclements (Nyquist) or use closed-loop poles"
        )
        return HumanPhaseMargin(
            math.nan, math.nan, tuple(crossovers), unstable.size, reason
        )
    if not crossovers:
        return HumanPhaseMargin(math.inf, math.nan, ())
    worst = min(crossovers, key=lambda c: c.margin_deg)
    return HumanPhaseMargin(worst.margin_deg, worst.frequency_rad_s, tuple(crossovers))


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
