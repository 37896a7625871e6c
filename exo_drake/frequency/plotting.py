"""Plotting helpers: they draw on axes they are given, nothing else (no
figures made, shown or saved)."""

from dataclasses import dataclass

import numpy as np

__all__ = [
    "plot_bode",
    "plot_compliance",
    "mark_operator_range",
    "mark_human_phase_margin",
    "StabilityMapArtists",
    "plot_stability_map",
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


@dataclass(frozen=True)
class StabilityMapArtists:
    """What plot_stability_map drew: the colour mesh, the margin-0 contour
    (None when the map does not cross 0) and the colour bar (or None)."""

    mesh: object
    contour: object
    colorbar: object


def plot_stability_map(
    bandwidths,
    stiffnesses,
    margins_deg,
    *,
    ax,
    limit_deg=60.0,
    ylabel="operator stiffness",
    title=None,
    colorbar=True,
):
    """Draws the human phase margin (Definition 2) over amplification
    bandwidth x operator stiffness on `ax`, both axes logarithmic.

    margins_deg[i, j] is the margin (deg) at stiffnesses[i] and
    bandwidths[j]; -inf marks an unstable loop, NaN a margin that does not
    apply. Colours (RdYlGn) are clipped to +-limit_deg, so unstable points
    are red; NaN is left blank. The black line is the stability limit, the
    margin-0 contour of the clipped map, drawn when the map crosses 0.
    Returns StabilityMapArtists.
    """
    margins = np.ma.masked_invalid(
        np.clip(np.asarray(margins_deg, float), -limit_deg, limit_deg)
    )
    mesh = ax.pcolormesh(
        bandwidths,
        stiffnesses,
        margins,
        cmap="RdYlGn",
        vmin=-limit_deg,
        vmax=limit_deg,
        shading="auto",
    )
    contour = None
    if margins.min() < 0.0 < margins.max():
        contour = ax.contour(bandwidths, stiffnesses, margins, levels=[0.0], colors="k")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("amplification bandwidth (rad/s)")
    ax.set_ylabel(ylabel)
    if title is not None:
        ax.set_title(title)
    bar = None
    if colorbar:
        bar = ax.figure.colorbar(mesh, ax=ax, label="human phase margin (deg)")
    return StabilityMapArtists(mesh, contour, bar)
