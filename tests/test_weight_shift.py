"""Steady windows from keyframes, and the exo's share from the forces."""

import numpy as np

from exo_drake.analysis.paper.weight_shift import (
    share_checks,
    stance_windows,
    steady_windows,
)
from exo_drake.diagrams.exo_scenario import ExoScenario
from exo_drake.diagrams.simulate_exo import SimulationLog
from exo_drake.human.operator import Keyframe

FRAMES = [
    Keyframe(time=0.0, left_share=0.5),
    Keyframe(time=1.0, left_share=0.5),
    Keyframe(time=1.5, left_share=1.0),
    Keyframe(time=3.0, left_share=1.0),
    Keyframe(time=3.2, left_share=0.0),
    Keyframe(time=4.5, left_share=0.0),
    Keyframe(time=5.0, left_share=0.0, swing_height=[0.05, 0.0]),
]


def test_windows_are_the_held_intervals_after_settling():
    steady = steady_windows(FRAMES, 6.0)
    assert [(a, b) for a, b, _ in steady] == [
        (0.5, 1.0),
        (2.0, 3.0),
        (3.7, 4.5),
        (5.5, 6.0),  # the last keyframe holds to the end
    ]
    assert stance_windows(FRAMES, 6.0) == [
        (0.5, 1.0, 0.5),
        (2.0, 3.0, 1.0),
        (3.7, 4.5, 0.0),
    ]
    # Clipped to a shorter run; a window shorter than min_length is dropped.
    assert [(a, b) for a, b, _ in steady_windows(FRAMES, 2.1)] == [(0.5, 1.0)]


def test_share_checks_from_synthetic_forces():
    scenario = ExoScenario()
    scenario.operator.keyframes = FRAMES
    scenario.simulation.duration = 6.0
    t = np.arange(0.0, 6.0, 0.01)
    exo_left = np.where(t < 3.1, 200.0, 3.0)  # N, the exo's own
    exo_right = np.where(t < 1.25, 200.0, 397.0)
    exo_right[(t > 1.25) & (t < 3.1)] = 0.0
    exo_left[(t > 1.25) & (t < 3.1)] = 400.0
    columns = {
        "grf_left_z": exo_left + 300.0,
        "grf_right_z": exo_right + 100.0,
        "operator_force_left_z": np.full_like(t, -300.0),
        "operator_force_right_z": np.full_like(t, -100.0),
    }
    windows = share_checks(SimulationLog(t, columns), scenario)
    assert len(windows) == 3
    np.testing.assert_allclose(windows[0].exo_left_share, 0.5, atol=1e-12)
    np.testing.assert_allclose(windows[1].max_share_error, 0.0, atol=1e-12)
    assert windows[0].unloaded_fraction is None
    # Right stance: the left foot carries 3 N of the exo's weight.
    from exo_drake.analysis.paper.weight_shift import exoskeleton_weight

    weight = exoskeleton_weight(scenario.plant)
    np.testing.assert_allclose(windows[2].unloaded_fraction, 3.0 / weight, rtol=1e-12)
    np.testing.assert_allclose(windows[2].max_share_error, 3.0 / 400.0, rtol=1e-12)
