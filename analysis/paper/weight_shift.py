"""Weight-shift figures of a run (paper Sec. VI-C, Figs. 9-10).

The exoskeleton's own normal force on each foot is the ground's force less
what the operator puts on that plate (their weight share, or the strap
that holds an unloaded plate to their foot; OperatorFootLoads logs both).
Its share should follow the operator's in steady stance, and an unloaded
foot should carry almost none of the exoskeleton's weight before it lifts.
Windows are read from the scenario's keyframes: every interval where the
operator's intent holds still with both feet down, after `settle` seconds.
"""

from dataclasses import asdict, dataclass, replace

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from exo_drake.human.operator import UNLOADED_SHARE
from exo_drake.machine.exoskeleton import AddExoskeleton, gravity_acceleration

__all__ = [
    "ShareWindow",
    "steady_windows",
    "stance_windows",
    "exoskeleton_weight",
    "exo_normal_forces",
    "share_checks",
    "plot_weight_shift",
]


@dataclass(frozen=True)
class ShareWindow:
    start: float  # s
    stop: float  # s
    operator_left_share: float
    exo_left_share: float  # mean over the window
    max_share_error: float  # max |exo share - operator share|, either foot
    # Single support: the exo normal force the unloaded foot carries over
    # the window (mean; and its peak, a touchdown after a fast shift shows
    # there) / exo weight.
    unloaded_fraction: float | None
    unloaded_peak_fraction: float | None

    def as_dict(self):
        return asdict(self)


def steady_windows(keyframes, duration, *, settle=0.5, min_length=0.2):
    """(start, stop, keyframe) of every interval over which the operator's
    intent holds still (consecutive keyframes equal but for time; the last
    keyframe holds to the end), from `settle` s after it begins, clipped to
    `duration`, kept when at least `min_length` s long."""
    frames = sorted(keyframes, key=lambda k: k.time)
    windows = []
    for k, frame in enumerate(frames):
        following = frames[k + 1] if k + 1 < len(frames) else None
        if following is not None and not _same_intent(frame, following):
            continue
        start = frame.time + settle
        stop = min(following.time if following else duration, duration)
        if stop - start >= min_length:
            windows.append((start, stop, frame))
    return windows


def _same_intent(a, b):
    """Every Keyframe field but the time is equal."""
    return replace(a, time=b.time) == b


def stance_windows(keyframes, duration, **kwargs):
    """(start, stop, left_share) of the steady windows with both feet down."""
    return [
        (start, stop, frame.left_share)
        for start, stop, frame in steady_windows(keyframes, duration, **kwargs)
        if not any(frame.swing_height)
    ]


def exoskeleton_weight(plant_config):
    """The simulated exoskeleton's weight (with any payload), N."""
    exo = AddExoskeleton(DiagramBuilder(), plant_config)
    context = exo.plant.CreateDefaultContext()
    return exo.plant.CalcTotalMass(context) * gravity_acceleration(exo.plant)


def exo_normal_forces(log):
    """(2, n): the exoskeleton's own ground normal force on each foot: the
    ground's force less what the operator puts on the plate, N."""
    return np.stack(
        [
            log[f"grf_{side}_z"] + log[f"operator_force_{side}_z"]
            for side in ("left", "right")
        ]
    )


def share_checks(log, scenario):
    """A ShareWindow per steady stance window of the scenario."""
    normal = exo_normal_forces(log)
    exo_weight = exoskeleton_weight(scenario.plant)
    out = []
    for start, stop, left in stance_windows(
        scenario.operator.keyframes, scenario.simulation.duration
    ):
        w = (log.time >= start) & (log.time <= stop)
        share = normal[0, w] / np.sum(normal[:, w], axis=0)
        unloaded = peak = None
        if left <= UNLOADED_SHARE or left >= 1.0 - UNLOADED_SHARE:
            foot = 0 if left <= UNLOADED_SHARE else 1
            unloaded = float(np.mean(normal[foot, w]) / exo_weight)
            peak = float(np.max(normal[foot, w]) / exo_weight)
        out.append(
            ShareWindow(
                start,
                stop,
                left,
                float(np.mean(share)),
                float(np.max(np.abs(share - left))),
                unloaded,
                peak,
            )
        )
    return out


def plot_weight_shift(log, axes, *, title=None):
    """Operator COP, each foot's exoskeleton reaction, backpack forces."""
    ax_cop, ax_feet, ax_backpack = axes
    t = log.time
    ax_cop.plot(t, log["cop_y"], label="operator COP y (m, world)")
    ax_cop.plot(t, log["share_left"], "--", label="operator share, left")
    normal = exo_normal_forces(log)
    for side, force in zip(("left", "right"), normal, strict=True):
        ax_feet.plot(t, force, label=f"exo normal force, {side} (N)")
    for name in ("fx", "fz", "ty"):
        unit = "N m" if name == "ty" else "N"
        ax_backpack.plot(t, log[f"backpack_{name}"], label=f"backpack {name} ({unit})")
    ax_backpack.set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    if title:
        ax_cop.set_title(title)
    return axes
