"""VibrationWatchdog: back the amplification bandwidth off when it vibrates.

The paper's Sec. VII-B proposal ("if the system starts to vibrate, it could
reduce the amplification bandwidth until the vibration subsides. This is
essentially how we tuned the system manually"), as a discrete supervisor:

- it watches the backpack sensor signal as the amplification filter passes
  it, K(s) f_c (the filter's desired_task_wrench): the part of the sensed
  load the exoskeleton acts on. Operator-led motion at alpha0 = 1 (K = 0:
  weight shifts, steps) cannot trip it, and at alpha0 > 1 the filter's
  low-pass (bandwidth lambda) already attenuates fast operator motion;
- per amplified axis a second-order high-pass (two first-order sections at
  highpass_frequency, rad/s; it starts from the first reading) removes the
  steady and slowly changing amplification effort (a 1 rad/s change passes
  at 2.5 %, a 10 rad/s vibration at 72 %), and an exponential mean square
  (envelope_time, s) gives the vibration's RMS;
- when an axis's RMS exceeds its threshold (N or N m) and at least
  hold_time s have passed since the last reduction, the bandwidth scale
  sigma (the AmplificationFilter's bandwidth_scale) is multiplied by
  `reduction`, down to min_scale; it is never raised again ("then holds").
"""

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from pydrake.systems.framework import LeafSystem

from exo_drake.math.validation import require_in_range

__all__ = ["WatchdogConfig", "VibrationWatchdog", "WATCHDOG_FIGURES"]

#: The `watchdog_state` output, in order.
WATCHDOG_FIGURES = ("bandwidth_scale", "vibration_ratio", "trips")


@dataclass
class WatchdogConfig:
    # Run the watchdog (and connect it to the amplification filter).
    enabled: bool = True
    # RMS vibration thresholds of the filter output, torque first
    # [tx ty tz (N m), fx fy fz (N)].
    thresholds: list[float] = field(
        default_factory=lambda: [2.0, 2.0, 2.0, 10.0, 10.0, 10.0]
    )
    # High-pass corner, rad/s: slower changes are amplification, not vibration.
    highpass_frequency: float = 2.0 * np.pi
    # Time constant of the mean-square envelope, s.
    envelope_time: float = 0.3
    # Factor applied to the bandwidth at each trip, in (0, 1).
    reduction: float = 0.7
    # Least time between two reductions (lets the last one show), s.
    hold_time: float = 1.0
    # The bandwidth scale is never reduced below this, in (0, 1].
    min_scale: float = 0.05

    def validate(self, name="watchdog"):
        t = np.asarray(self.thresholds, float)
        if t.shape != (6,) or not np.all(np.isfinite(t)) or np.any(t <= 0):
            raise ValueError(f"{name}.thresholds must be 6 finite values > 0")
        for key in ("highpass_frequency", "envelope_time", "hold_time"):
            require_in_range(
                f"{name}.{key}", getattr(self, key), low=0.0, low_inclusive=False
            )
        require_in_range(
            f"{name}.reduction",
            self.reduction,
            low=0.0,
            high=1.0,
            low_inclusive=False,
            high_inclusive=False,
        )
        require_in_range(
            f"{name}.min_scale", self.min_scale, low=0.0, high=1.0, low_inclusive=False
        )
        return self


# State: [scale, time since the last trip, trips, started, u_prev (6), the
# two high-pass sections (6 each), mean square (6)].
_SCALE, _SINCE, _TRIPS, _STARTED = 0, 1, 2, 3
_U, _Y1, _Y2, _MS = (slice(4 + 6 * k, 10 + 6 * k) for k in range(4))
_NUM_STATES = 28


class VibrationWatchdog(LeafSystem):
    """The amplification bandwidth's supervisor (see the module docstring).

    .. pydrake_system::

        name: VibrationWatchdog
        input_ports:
        - desired_task_wrench
        output_ports:
        - bandwidth_scale
        - watchdog_state

    desired_task_wrench: the AmplificationFilter's output (6, hip frame,
    torque first; N m, N). `axes`: the indices (0-5) it watches (the
    amplified ones). bandwidth_scale: sigma; watchdog_state: sigma, the
    largest RMS / threshold over the watched axes, and the number of trips.
    """

    def __init__(self, config, axes, period):
        super().__init__()
        self._config = config.validate()
        self._axes = np.array(sorted(set(int(a) for a in axes)), dtype=int)
        if self._axes.size == 0 or self._axes.min() < 0 or self._axes.max() > 5:
            raise ValueError("axes must name at least one of the 6 axes (0-5)")
        self._period = require_in_range("period", period, low=0.0, low_inclusive=False)
        tau = 1.0 / config.highpass_frequency
        self._hp = tau / (tau + self._period)  # backward-Euler high-pass
        self._ms = min(1.0, self._period / config.envelope_time)
        self._thresholds = np.asarray(config.thresholds, float)
        self._watched_thresholds = self._thresholds[self._axes]  # per tick
        self._trip = (config.hold_time, config.min_scale, config.reduction)
        self._input = self.DeclareVectorInputPort("desired_task_wrench", 6)
        initial = np.zeros(_NUM_STATES)
        initial[_SCALE] = 1.0
        initial[_SINCE] = config.hold_time  # armed from the start
        state = self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)
        ticket = {self.discrete_state_ticket(state)}
        self.DeclareVectorOutputPort(
            "bandwidth_scale",
            1,
            lambda context, out: out.SetFromVector(
                context.get_discrete_state(state).value()[_SCALE : _SCALE + 1]
            ),
            ticket,
        )
        self.DeclareVectorOutputPort(
            "watchdog_state", len(WATCHDOG_FIGURES), self._CalcState, ticket
        )

    def _ratio(self, x):
        return _vibration_ratio(x, self._axes, self._watched_thresholds)

    def _CalcState(self, context, output):
        x = context.get_discrete_state_vector().value()
        output.SetFromVector([x[_SCALE], self._ratio(x), x[_TRIPS]])

    def _Update(self, context, discrete_state):
        x = context.get_discrete_state_vector().CopyToVector()
        u = np.asarray(self._input.Eval(context), float)
        _step(
            x,
            u,
            self._hp,
            self._ms,
            self._period,
            self._axes,
            self._watched_thresholds,
            self._trip,
        )
        discrete_state.set_value(x)


@njit(cache=True)
def _vibration_ratio(x, axes, thresholds):
    """The largest RMS / threshold over the watched axes."""
    rms = np.sqrt(np.maximum(x[_MS][axes], 0.0))
    return np.max(rms / thresholds)


@njit(cache=True)
def _step(x, u, hp, ms, period, axes, thresholds, trip):
    """One tick on the state x, in place (compiled: a 1 kHz block of ~20
    six-vector operations, where numpy's per-call cost dominated)."""
    hold_time, min_scale, reduction = trip
    if not np.all(np.isfinite(u)):
        u = x[_U].copy()  # a non-finite reading adds no vibration; it holds
    if not x[_STARTED]:  # start from the first reading, not from zero
        x[_U] = u
        x[_STARTED] = 1.0
    y1 = hp * (x[_Y1] + u - x[_U])
    x[_Y2] = hp * (x[_Y2] + y1 - x[_Y1])
    x[_Y1] = y1
    x[_U] = u
    x[_MS] += ms * (x[_Y2] ** 2 - x[_MS])
    x[_SINCE] += period
    if (
        _vibration_ratio(x, axes, thresholds) > 1.0
        and x[_SINCE] >= hold_time
        and x[_SCALE] > min_scale
    ):
        x[_SCALE] = max(min_scale, x[_SCALE] * reduction)
        x[_SINCE] = 0.0
        x[_TRIPS] += 1.0
