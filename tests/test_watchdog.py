"""VibrationWatchdog on synthetic signals with known RMS, and its inputs."""

import numpy as np
import pytest

from exo_drake.control.watchdog import (
    WATCHDOG_FIGURES,
    VibrationWatchdog,
    WatchdogConfig,
)

PERIOD = 0.001


def _run(signal, config, duration, axes=(1, 3, 5)):
    """Steps the watchdog through signal(t) (6-vector); returns its states."""
    watchdog = VibrationWatchdog(config, axes, PERIOD)
    context = watchdog.CreateDefaultContext()
    port = watchdog.get_input_port()
    states = []
    for k in range(int(round(duration / PERIOD))):
        port.FixValue(context, signal(k * PERIOD))
        update = watchdog.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(update.get_vector().CopyToVector())
        states.append(watchdog.GetOutputPort("watchdog_state").Eval(context).copy())
    return np.array(states)


def test_a_sustained_oscillation_trips_it_once_per_hold_time_down_to_the_floor():
    config = WatchdogConfig(enabled=True, hold_time=0.5, reduction=0.5, min_scale=0.2)
    # 30 N amplitude at 10 rad/s on fz: RMS 21 N, twice the 10 N threshold.
    states = _run(
        lambda t: np.array([0, 0, 0, 0, 0, 30.0 * np.sin(10.0 * t)]), config, 3.0
    )
    scale, trips = states[:, 0], states[:, 2]
    # Trips at the first crossing, then every hold_time while it persists,
    # until the floor: 1 -> 0.5 -> 0.25 -> 0.2 (3 trips), then it holds.
    assert trips[-1] == 3.0
    np.testing.assert_allclose(scale[-1], 0.2, rtol=1e-12)
    steps = np.flatnonzero(np.diff(trips)) + 1
    np.testing.assert_allclose(np.diff(steps) * PERIOD, 0.5, atol=2 * PERIOD)
    # The envelope reads the oscillation's RMS (21.2 N) through the
    # high-pass's gain at 10 rad/s, |(j w / (j w + w_c))^2| = w^2/(w^2 + w_c^2).
    w, w_c = 10.0, config.highpass_frequency
    gain = w**2 / (w**2 + w_c**2)
    np.testing.assert_allclose(
        states[-1, 1], 30.0 / np.sqrt(2) * gain / 10.0, rtol=0.05
    )


def test_steady_and_slow_signals_and_unwatched_axes_do_not_trip_it():
    config = WatchdogConfig(enabled=True)
    states = _run(
        lambda t: np.array(
            [
                50.0 * np.sin(30.0 * t),  # tx: large, but not watched
                20.0,  # ty: a steady amplification effort (N m)
                0.0,
                60.0 * (1 - np.exp(-t)),  # fx: a slow rise (1 rad/s)
                0.0,
                5.0 * np.sin(10.0 * t),  # fz: RMS 3.5 N < 10 N
            ]
        ),
        config,
        4.0,
    )
    assert np.all(states[:, 2] == 0.0) and np.all(states[:, 0] == 1.0)
    assert states[:, 1].max() < 1.0


def test_non_finite_readings_hold_and_bad_settings_are_refused():
    config = WatchdogConfig(enabled=True)
    states = _run(lambda t: np.full(6, np.nan), config, 0.2)
    assert np.all(np.isfinite(states)) and np.all(states[:, 0] == 1.0)
    for field, value, message in (
        ("reduction", 1.0, "reduction"),
        ("min_scale", 0.0, "min_scale"),
        ("hold_time", -1.0, "hold_time"),
        ("thresholds", [1.0] * 5, "thresholds"),
    ):
        bad = WatchdogConfig(**{field: value})
        with pytest.raises(ValueError, match=message):
            bad.validate()
    with pytest.raises(ValueError, match="axes"):
        VibrationWatchdog(config, [6], PERIOD)
    assert WATCHDOG_FIGURES == ("bandwidth_scale", "vibration_ratio", "trips")
