"""The onset search: the oscillation verdict on synthetic logs with known
envelopes, and the bisection against a known threshold."""

import math

import numpy as np

from exo_drake.analysis import onset
from exo_drake.diagrams.simulate_exo import SimulationLog


def _log(envelope, duration=8.0):
    t = np.arange(0.0, duration, 0.01)
    fz = envelope(t) * np.sin(2 * np.pi * 1.6 * t)
    return SimulationLog(t, {"backpack_fz": fz, "backpack_ty": 0.1 * fz})


def test_verdict_on_decaying_sustained_and_growing_oscillations():
    decaying, rate = onset.oscillates(_log(lambda t: 200 * np.exp(-0.8 * t)))
    assert not decaying
    np.testing.assert_allclose(rate, -0.8, atol=0.05)  # the envelope's rate
    sustained, rate = onset.oscillates(_log(lambda t: 150 + 0 * t))
    assert sustained and abs(rate) < 0.02  # a limit cycle: no growth, yet on
    growing, rate = onset.oscillates(_log(lambda t: 20 * np.exp(0.2 * t)))
    assert growing
    np.testing.assert_allclose(rate, 0.2, atol=0.05)
    small, _ = onset.oscillates(_log(lambda t: 2.0 + 0 * t))
    assert not small  # under 10 N peak-to-peak: settled


def test_bisection_brackets_a_known_onset(monkeypatch):
    known = {("ty",): 3.3, ("fz",): 5.9, ("fx",): math.inf}

    def fake_trial(args):
        _, axes, bandwidth, *_ = args
        return axes, bandwidth, bandwidth > known[axes], 0.0

    class Serial:
        map = staticmethod(map)

    monkeypatch.setattr(onset, "trial", fake_trial)
    found = onset.onsets(
        "unused.yaml",
        list(known),
        low=1.0,
        high=8.0,
        rounds=6,
        duration=1.0,
        executor=Serial(),
    )
    for axes in (("ty",), ("fz",)):
        low, high, _ = found[axes]
        assert low < known[axes] <= high
        np.testing.assert_allclose(high / low, 8.0 ** (1 / 2**6), rtol=1e-9)
    assert found[("fx",)][:2] == (8.0, math.inf)  # never oscillates below 8


def test_step_verdict_is_the_sign_of_the_growth_after_the_step():
    for rate in (-0.3, 0.25):
        log = _log(lambda t, r=rate: 4.0 * np.exp(r * t))
        growing, measured = onset.grows_after_step(log, step_time=1.0)
        assert growing == (rate > 0)
        np.testing.assert_allclose(measured, rate, atol=0.05)


def test_a_step_trial_that_saturated_into_a_limit_cycle_oscillates():
    """Growth that saturates within the first windows (a 300 N limit cycle
    whose peak-to-peak then falls back to 200 N): the rate is negative, the
    trial still oscillates; the same decay to below SETTLED_FZ_P2P_N
    settles."""
    cycle = _log(lambda t: 150.0 + 150.0 * np.exp(-0.5 * np.maximum(t - 2.5, 0.0)))
    growing, rate = onset.grows_after_step(cycle, step_time=1.0)
    assert rate < 0.0 and growing
    settling = _log(lambda t: 4.0 * np.exp(-0.3 * t))
    assert not onset.grows_after_step(settling, step_time=1.0)[0]


def test_a_step_trial_that_grew_and_then_left_its_equilibrium_oscillates():
    """Growth at 0.7 /s for 4.5 s (19 -> 290 N, as exo_r10 at 4.5 rad/s on
    SAP's near-rigid contact) that then collapses to 1 N, the loop
    settled at another equilibrium: unstable about the one it started at,
    so oscillating, with the growth phase's rate; the fit over every window
    would read about zero. A settling response that only beats (never
    doubles) stays settled."""
    t0, t1 = 4.0, 8.5  # the growth phase (the step at 3 s)

    def envelope(t):
        rise = 9.5 * np.exp(0.7 * (np.minimum(t, t1) - t0))
        return np.where(t < t1, rise, 0.5)

    escaped = _log(envelope, 12.0)
    growing, rate = onset.grows_after_step(escaped, step_time=3.0)
    assert growing
    np.testing.assert_allclose(rate, 0.7, atol=0.08)
    starts, p2p = escaped.windowed_peak_to_peak("backpack_fz", start=4.0)
    every_window = np.polyfit(starts, np.log(p2p), 1)[0]
    assert every_window < 0.0  # over every window it reads as settling
    beat = _log(
        lambda t: 30.0 * np.exp(-0.3 * t) * (1.0 + 0.4 * np.cos(2 * np.pi * 0.15 * t)),
        12.0,
    )
    assert not onset.grows_after_step(beat, step_time=3.0)[0]


def test_a_step_trial_that_rose_and_left_within_a_second_oscillates():
    """Growth at 3 /s from the step (5 -> 100 N of amplitude in the first
    second, as exo_s8 with all three axes at 12 rad/s rose), then 1 N decaying: the
    windows from 1 s after the step see only the settled second state, the
    window of the step and the one before it show the rise."""

    def envelope(t):
        rise = 5.0 * np.exp(3.0 * (t - 3.0))
        tail = 0.5 * np.exp(-0.5 * (t - 4.0))
        return np.where(t < 3.0, 5.0, np.where(t < 4.0, rise, tail))

    growing, rate = onset.grows_after_step(_log(envelope, 11.0), step_time=3.0)
    assert growing
    assert rate < 0.0  # from 1 s after the step on it decays
    steady = _log(lambda t: 3.0 + 0.0 * t, 11.0)
    assert not onset.grows_after_step(steady, step_time=3.0)[0]
