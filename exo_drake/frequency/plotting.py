"""Bode plotting helpers: they draw on axes they are given, nothing else."""

import numpy as np

__all__ = [
    "plot_bode",
    "plot_compliance",
    "mark_operator_range",
    "mark_human_phase_margin",
]


def plot_bode(ax_magnitude, ax_phase, omega, response, *, phase_deg=None, **style):
    """Draws |response| (log-log) and its phase (degrees) against omega.

    `phase_deg` overrides the phase (e.g. a branch-anchored unwrapped
    phase); by default np.unwrap of the angle. Returns the two Line2D.
    """
    omega = np.asarray(omega)
    if phase_deg is None:
        phase_deg = np.degrees(np.unwrap(np.angle(response)))
    (magnitude_line,) = ax_magnitude.loglog(omega, np.abs(response), **style)
    (phase_line,) = ax_phase.semilogx(omega, phase_deg, **style)
    ax_phase.set_xlabel("frequency (rad/s)")
    return magnitude_line, phase_line


def plot_compliance(ax_magnitude, ax_phase, omega, response, **style):
    """plot_bode of a compliance, its phase unwrapped from the branch set by
    its low-frequency asymptote (exo_drake.frequency.margins.unwrapped_phase_deg)."""
    from exo_drake.frequency.margins import unwrapped_phase_deg

    phase = unwrapped_phase_deg(omega, response)
    return plot_bode(ax_magnitude, ax_phase, omega, response, phase_deg=phase, **style)


def mark_operator_range(ax_magnitude, ax_phase, stiffnesses, phase_lags_deg):
    """Operators' compliances: |H| = 1/K_h dashed, their phase - 180 dotted
    (the compliance phase at which the human phase margin is zero)."""
    for k in stiffnesses:
        ax_magnitude.axhline(1.0 / k, color="0.6", lw=0.8, ls="--")
    for phi in phase_lags_deg:
        ax_phase.axhline(phi - 180.0, color="0.6", lw=0.8, ls=":")


def mark_human_phase_margin(ax_magnitude, ax_phase, margin, *, human_magnitude, color):
    """Marks the worst crossover of a HumanPhaseMargin: the crossover point
    on the magnitude plot and the margin as a bar from the reference phase
    (human phase - 180) to the compliance phase."""
    if not margin.crossovers:
        return []
    worst = min(margin.crossovers, key=lambda c: c.margin_deg)
    w = worst.frequency_rad_s
    reference = worst.human_phase_deg - 180.0
    artists = [
        ax_magnitude.plot([w], [human_magnitude], "o", color=color, mfc="none")[0],
        ax_phase.plot(
            [w, w], [reference, worst.compliance_phase_deg], color=color, lw=3
        )[0],
        ax_phase.annotate(
            f"{worst.margin_deg:+.1f} deg",
            (w, worst.compliance_phase_deg),
            textcoords="offset points",
            xytext=(6, 6),
            color=color,
            fontsize=8,
        ),
    ]
    return artists
