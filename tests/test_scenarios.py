"""Scenarios run whole (or shortened) and held to their thresholds:
stepping in place, the force leak, the watchdog at 1.3 x the simulated
bandwidth limit, and Table VI's verdicts from whole runs of VI-D.1-3 and
the nominal amplification run (no watchdog trip)."""

import numpy as np
import pytest

from exo_drake.analysis.paper.reproduce import (
    _locomotion_rows,
    per_tick_figures,
    settle_time,
    squat_windows,
)
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.simulate_exo import SimulateScenario


def _run(name, duration=None):
    scenario = LoadScenario(f"{name}.yaml")
    scenario.simulation.meshcat_replay = False
    if duration is not None:
        scenario.simulation.duration = duration
    log, _ = SimulateScenario(scenario)
    return log, scenario


@pytest.mark.slow
def test_stepping_in_place_lifts_each_foot_without_a_fall():
    log, scenario = _run("stepping_in_place")
    (no_fall,) = _locomotion_rows("stepping_in_place", log, scenario)
    assert no_fall[4], no_fall
    for side in ("left", "right"):  # each foot is lifted 4-5 cm, three times
        height = log[f"sole_{side}_z"]
        assert 0.04 < height.max() < 0.06
        lifts = np.flatnonzero(np.diff((height > 0.02).astype(int)) == 1)
        assert len(lifts) == 3, side
    assert per_tick_figures(log)["passed"]


@pytest.mark.slow
def test_force_leak_hides_the_payload_from_the_sensor_but_not_the_operator():
    log, _ = _run("vi_d3_force_leak", duration=3.0)
    late = log.time >= 2.0
    sensed, true = log["backpack_fz"][late], log["backpack_true_fz"][late]
    # 90 % of the vertical load bypasses the sensor (sensors.force_leak).
    np.testing.assert_allclose(np.mean(sensed), 0.1 * np.mean(true), rtol=1e-6)
    assert np.mean(true) > 90.0  # the operator carries the payload's ~105 N


@pytest.mark.slow
def test_watchdog_settles_the_oscillating_loop_within_eight_seconds():
    log, scenario = _run("vi_d4_watchdog")
    trips = log["watchdog_trips"]
    assert 1 <= trips[-1] <= 4
    scale = log["watchdog_bandwidth_scale"][-1]
    np.testing.assert_allclose(scale, 0.7 ** trips[-1], rtol=1e-12)
    # Settled: every 1 s window's Fz peak-to-peak under 10 N from then on.
    assert settle_time(log) <= 8.0
    # ... at a bandwidth the simulation showed stable (below ~2.8 rad/s).
    assert scale * scenario.controller.bandwidth < 2.8
    # It holds: no trip after the last one while it stays quiet.
    last = log.time[np.flatnonzero(np.diff(trips))[-1] + 1]
    assert last < settle_time(log)
    assert per_tick_figures(log)["passed"]


def test_bandwidth_steps_schedule_the_filter_and_refuse_bad_input():
    import pytest

    from exo_drake.diagrams.exo_station import MakeExoStation

    scenario = LoadScenario("vi_d4_shared_slow.yaml")
    scenario.controller.watchdog.enabled = False
    scenario.controller.bandwidth_steps = [[1.0, 0.5], [3.0, 0.25]]
    exo = MakeExoStation(scenario)
    schedule = exo.diagram.GetSubsystemByName("bandwidth_schedule")
    context = schedule.CreateDefaultContext()
    for t, scale in ((0.5, 1.0), (1.5, 0.5), (2.99, 0.5), (3.5, 0.25), (9.0, 0.25)):
        context.SetTime(t)
        np.testing.assert_allclose(schedule.get_output_port().Eval(context), [scale])
    for steps, message in (
        ([[1.0, 0.5], [0.5, 0.5]], "increase"),
        ([[1.0, 1.5]], "scales"),
    ):
        scenario.controller.bandwidth_steps = steps
        with pytest.raises(ValueError, match=message):
            scenario.validate()
    scenario.controller.bandwidth_steps = [[1.0, 0.5]]
    scenario.controller.watchdog.enabled = True
    with pytest.raises(ValueError, match="watchdog"):
        scenario.validate()


@pytest.mark.slow
def test_every_shipped_exoskeleton_scenario_loads_and_builds():
    from exo_drake.diagrams import SCENARIOS_DIR
    from exo_drake.diagrams.exo_station import MakeExoStation

    files = [
        p for p in sorted(SCENARIOS_DIR.glob("*.yaml")) if p.name != "testbed_1dof.yaml"
    ]
    assert len(files) >= 14
    for path in files:
        scenario = LoadScenario(path)
        MakeExoStation(scenario)  # builds: every port connects


def _standing_mean(log, scenario, axis, window=2.0):
    """The backpack's mean over the last `window` s of standing still: up
    to the second keyframe (the variant's squat starts there), else to the
    end of the run. Computed here, not by exo_drake.analysis.paper.reproduce."""
    frames = sorted(scenario.operator.keyframes, key=lambda k: k.time)
    stop = frames[1].time if len(frames) > 1 else scenario.simulation.duration
    w = (log.time >= stop - window) & (log.time <= stop)
    return float(np.mean(log[f"backpack_{axis}"][w])), float(
        np.ptp(log["backpack_fz"][w])
    )


@pytest.mark.slow
def test_table_vi_verdicts_the_readme_states():
    """From whole runs of VI-D.1-3 and the VI-D.4 variant, the Table VI
    verdicts docs/command-line.md reports: gravity compensation removes >= 90 % of
    VI-D.1's Fz and Ty (VI-D.2, its LP solved at every tick), and the
    variant's Fz and Ty ratios (D4-D2)/(D3-D2) are within 10 % of
    1/alpha0, standing without oscillation; and the variant amplifies
    through its squats without tripping the watchdog, Ty in the band."""
    runs = {name: _run(name) for name in ("vi_d1", "vi_d2", "vi_d3")}
    assert np.all(runs["vi_d2"][0]["sbc_status"] == 0)  # the LP solved every tick
    runs["vi_d4_shared_slow"] = variant_run = _run("vi_d4_shared_slow")
    mean = {
        (name, axis): _standing_mean(log, scenario, axis)[0]
        for name, (log, scenario) in runs.items()
        for axis in ("fz", "ty")
    }
    for axis in ("fz", "ty"):
        assert abs(mean["vi_d2", axis]) <= 0.1 * abs(mean["vi_d1", axis]), axis
        ratio = (mean["vi_d4_shared_slow", axis] - mean["vi_d2", axis]) / (
            mean["vi_d3", axis] - mean["vi_d2", axis]
        )
        alpha0 = variant_run[1].controller.alpha0
        assert abs(ratio * alpha0 - 1.0) <= 0.1, (axis, ratio)
    _, spread = _standing_mean(*variant_run, "fz")
    assert spread < 10.0
    # Amplified without a watchdog trip, Ty in the paper's 10-15 N m band
    # through both squats.
    log, scenario = variant_run
    assert log["watchdog_trips"][-1] == 0.0
    assert log["watchdog_vibration_ratio"].max() < 1.0
    for start, stop in squat_windows(log, scenario):  # the paper's 10-15 N m
        window = (log.time >= start) & (log.time <= stop)
        assert 10.0 <= np.mean(log["backpack_ty"][window]) <= 15.0
