"""The one-DOF testbed: model, scenario loading, ports, determinism."""

import textwrap

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator

from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.testbed_1dof import (
    MakeTestbedDiagram,
    TestbedScenario,
)
from exo_drake.resources import AddExoDrakeModels


def test_model_has_one_actuated_prismatic_joint_of_30_kg():
    plant = MultibodyPlant(time_step=0.0)
    parser = Parser(plant)
    AddExoDrakeModels(parser.package_map())
    parser.AddModels(url="package://exo_drake_models/testbed_1dof.sdf")
    plant.Finalize()
    assert plant.num_positions() == 1 and plant.num_velocities() == 1
    assert plant.num_actuators() == 1
    joint = plant.GetJointByName("interface_x")
    assert joint.type_name() == "prismatic"
    np.testing.assert_allclose(joint.translation_axis(), [1.0, 0.0, 0.0])
    context = plant.CreateDefaultContext()
    np.testing.assert_allclose(plant.CalcTotalMass(context), 30.0, rtol=1e-12)


def test_scenario_mass_sets_the_plant_inertia():
    scenario = TestbedScenario(mass=12.5)
    testbed = MakeTestbedDiagram(scenario, open_human_loop=True)
    context = testbed.create_context()
    plant_context = testbed.plant.GetMyContextFromRoot(context)
    np.testing.assert_allclose(testbed.plant.CalcTotalMass(plant_context), 12.5)
    np.testing.assert_allclose(
        testbed.plant.CalcMassMatrix(plant_context), [[12.5]], rtol=1e-12
    )


def test_ports_are_named_for_both_loop_forms():
    closed = MakeTestbedDiagram(TestbedScenario())
    opened = MakeTestbedDiagram(TestbedScenario(), open_human_loop=True)

    def names(system, kind):
        count = getattr(system, f"num_{kind}_ports")()
        return {getattr(system, f"get_{kind}_port")(i).get_name() for i in range(count)}

    outputs = {"position", "velocity", "human_force", "actuator_force"}
    assert names(closed.diagram, "input") == {
        "human_equilibrium_position",
        "environment_force",
    }
    assert names(opened.diagram, "input") == {
        "human_equilibrium_position",
        "environment_force",
        "human_force",
    }
    assert names(closed.diagram, "output") == outputs == names(opened.diagram, "output")


@pytest.mark.slow
def test_open_loop_static_actuator_gain_is_alpha0_minus_one():
    # Static check of eq. 9 at s = 0: in the open loop, a constant human force
    # F yields a constant actuator force (alpha0 - 1) F after the transient.
    scenario = TestbedScenario()
    testbed = MakeTestbedDiagram(scenario, open_human_loop=True)
    context = testbed.create_context()
    testbed.diagram.GetInputPort("human_force").FixValue(context, [10.0])
    simulator = Simulator(testbed.diagram, context)
    simulator.AdvanceTo(8.0)  # the slowest mode: lambda zeta = 2.5 /s
    actuator = testbed.diagram.GetOutputPort("actuator_force").Eval(context)
    np.testing.assert_allclose(
        actuator, [10.0 * (scenario.amplification.alpha0 - 1)], rtol=1e-4
    )


def test_default_scenario_file_loads_to_the_defaults():
    loaded = LoadScenario("testbed_1dof.yaml", schema=TestbedScenario)
    assert loaded == TestbedScenario(name="testbed_1dof")
    np.testing.assert_allclose(
        loaded.amplification.bandwidth, TestbedScenario().amplification.bandwidth
    )


def _write(tmp_path, text):
    path = tmp_path / "scenario.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def test_unknown_keys_are_rejected_by_name(tmp_path):
    path = _write(tmp_path, "amplification:\n  alpha_0: 2.0\n")
    with pytest.raises(ValueError, match="alpha_0"):
        LoadScenario(path, schema=TestbedScenario)


@pytest.mark.parametrize(
    "text, name",
    [
        ("mass: -1.0\n", "mass"),
        ("amplification:\n  alpha0: 0.5\n", "alpha0"),
        ("amplification:\n  bandwidth: .nan\n", "bandwidth"),
        ("actuator:\n  delay: -0.1\n", "delay"),
        ("human:\n  phase_lag_deg: 5.0\n", "phase_lag_deg"),
        ("human:\n  realization_centre: -3.0\n", "realization_centre"),
    ],
)
def test_bad_values_are_rejected_by_name(tmp_path, text, name):
    with pytest.raises(ValueError, match=name):
        LoadScenario(_write(tmp_path, text), schema=TestbedScenario)


def _simulate_log(scenario):
    testbed = MakeTestbedDiagram(scenario)
    context = testbed.create_context()
    testbed.diagram.GetInputPort("human_equilibrium_position").FixValue(context, [0.01])
    simulator = Simulator(testbed.diagram, context)
    samples = []
    for t in np.arange(0.05, 2.0, 0.05):
        simulator.AdvanceTo(t)
        samples.append(
            [
                testbed.diagram.GetOutputPort(name).Eval(context)[0]
                for name in ("position", "human_force", "actuator_force")
            ]
        )
    return np.array(samples)


@pytest.mark.slow
def test_same_scenario_gives_identical_logs():
    scenario = LoadScenario("testbed_1dof.yaml", schema=TestbedScenario)
    first, second = _simulate_log(scenario), _simulate_log(scenario)
    np.testing.assert_array_equal(first, second)
    assert np.all(np.isfinite(first)) and np.ptp(first[:, 0]) > 1e-3
