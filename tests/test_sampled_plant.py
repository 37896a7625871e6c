"""MakeSampledPlantDiagram: the bench's plant baseline reads the controller's
sensors every control period and changes nothing else."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from exo_drake.analysis.bench.tick import _our_classes, _Timer, timed_blocks
from exo_drake.diagrams.exo_station import SENSOR_READINGS, MakeExoStation
from exo_drake.diagrams.sampled_plant import MakeSampledPlantDiagram
from exo_drake.diagrams.scenario import LoadScenario

DURATION = 0.02  # s: 20 control periods


def _run(make):
    built = make(LoadScenario("vi_d1.yaml"))
    context = built.create_context()
    Simulator(built.diagram, context).AdvanceTo(DURATION)
    return built, context


def test_the_holds_read_each_sensor_and_the_plant_runs_as_without_them():
    sampled, context = _run(MakeSampledPlantDiagram)
    bare, bare_context = _run(MakeExoStation)
    inner = sampled.exo.diagram.GetMyContextFromRoot(context)
    # The holds feed nothing back: the same state, bit for bit.
    np.testing.assert_array_equal(
        sampled.exo.diagram.GetOutputPort("plant_state").Eval(inner),
        bare.diagram.GetOutputPort("plant_state").Eval(bare_context),
    )
    assert set(sampled.holds) == set(SENSOR_READINGS)
    # DURATION is a sample time: each hold has just taken its reading.
    for name, hold in sampled.holds.items():
        held = hold.get_output_port().Eval(hold.GetMyContextFromRoot(context))
        reading = sampled.exo.diagram.GetOutputPort(name).Eval(inner)
        assert np.all(np.isfinite(held)), name
        np.testing.assert_array_equal(held, reading, err_msg=name)


def test_the_sensor_blocks_run_every_tick_only_when_read():
    scenario = LoadScenario("vi_d1.yaml")
    classes = _our_classes(MakeExoStation(scenario).diagram)
    calls = {}
    for make in (MakeSampledPlantDiagram, MakeExoStation):
        timer = _Timer()
        with timed_blocks(classes, timer):
            built = make(scenario)
            simulator = Simulator(built.diagram, built.create_context())
            simulator.set_monitor(lambda context, timer=timer: timer.end_step(0.0))
            simulator.AdvanceTo(DURATION)
        calls[make.__name__] = {label for _, step in timer.ticks[1:] for label in step}
    for sensor in ("CopEstimator", "FsrInsoles", "BackpackForceSensor"):
        assert sensor in calls["MakeSampledPlantDiagram"], sensor
        assert sensor not in calls["MakeExoStation"], sensor


def test_a_scenario_with_its_controller_is_refused():
    with pytest.raises(ValueError, match="controller.enabled"):
        MakeSampledPlantDiagram(LoadScenario("vi_d4.yaml"))
