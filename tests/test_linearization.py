"""LinearizeDiscretePorts against Drake's Linearize and a closed form."""

import control
import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Linearize

from exo_drake.control.amplification import AmplificationFilter, AmplificationShape
from exo_drake.frequency.linearization import LinearizeDiscretePorts
from exo_drake.machine.actuator import ActuatorDynamics, ActuatorModel

T = 0.001
SHAPE = AmplificationShape(3.0, 3.6, 0.7)
ETA = ActuatorModel(125.0, 0.7, 0.003)


def test_single_group_matches_drakes_linearize():
    system = AmplificationFilter(
        [SHAPE, None, AmplificationShape(2.0, 8.0, 0.5)], period=T
    )
    context = system.CreateDefaultContext()
    system.GetInputPort("cuff_wrench").FixValue(context, [1.0, -2.0, 0.5])
    context.SetDiscreteState(0, [0.3, -0.1, 0.2, 0.05])
    ours = LinearizeDiscretePorts(system, context, "cuff_wrench", "desired_task_wrench")
    theirs = Linearize(system, context, equilibrium_check_tolerance=1e9)
    for mine, drake in (
        (ours.A, theirs.A()),
        (ours.B, theirs.B()),
        (ours.C, theirs.C()),
        (ours.D, theirs.D()),
    ):
        np.testing.assert_allclose(mine, drake, rtol=1e-12, atol=1e-14)
    assert ours.dt == pytest.approx(T)


def test_two_groups_match_the_series_connection():
    builder = DiagramBuilder()
    amplification = builder.AddSystem(AmplificationFilter([SHAPE], period=T))
    actuator = builder.AddSystem(ActuatorDynamics([ETA], period=T))
    builder.Connect(
        amplification.get_desired_task_wrench_output_port(), actuator.get_input_port()
    )
    builder.ExportInput(amplification.GetInputPort("cuff_wrench"), "cuff_wrench")
    builder.ExportOutput(actuator.get_output_port(), "effort")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.GetInputPort("cuff_wrench").FixValue(context, [0.0])
    assert context.num_discrete_state_groups() == 2  # Drake's Linearize refuses
    ours = LinearizeDiscretePorts(diagram, context, "cuff_wrench", "effort")
    series = control.series(
        amplification.state_space().to_control(), actuator.state_space().to_control()
    )
    z = np.exp(1j * np.geomspace(0.1, 0.9 * np.pi / T, 50) * T)
    np.testing.assert_allclose(
        np.squeeze(ours(z)), np.squeeze(series(z)), rtol=1e-9, atol=1e-12
    )
    np.testing.assert_allclose(
        np.sort_complex(ours.poles()), np.sort_complex(series.poles()), atol=1e-9
    )


def test_refuses_continuous_state():
    system = AmplificationFilter([SHAPE])
    context = system.CreateDefaultContext()
    system.GetInputPort("cuff_wrench").FixValue(context, [0.0])
    with pytest.raises(ValueError, match="continuous"):
        LinearizeDiscretePorts(system, context, "cuff_wrench", "desired_task_wrench")
