"""Bode plotting helpers: they draw on axes they are given, nothing else."""

import numpy as np

__all__ = ["plot_bode", "mark_human_phase_margin"]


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
