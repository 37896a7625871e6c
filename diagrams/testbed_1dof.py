"""The one-DOF amplification testbed of the paper's Fig. 2.A-G as a Diagram.

    human_equilibrium_position -> HumanSpring --human_force--+--> plant (M)
    environment_force -------------------------------------- +      |
                 cuff_wrench <- human_force                          |
    AmplificationFilter K(s) -> ActuatorDynamics eta(s) -> actuation |
    interface_position <---------------------------- position <-----+

With `open_human_loop=True` the spring's force no longer reaches the plant
or the filter: an exported `human_force` input drives both instead, so the
diagram from `human_force` to `position` is the human-side compliance C_H(s)
(eq. 9) and the spring's own output is the other half of the loop.
"""

import math
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, Demultiplexer

from exo_drake.control.amplification import AmplificationFilter, AmplificationShape
from exo_drake.frequency.margins import (
    OneDofCompliance,
    human_phase_margin,
    human_side_compliance,
)
from exo_drake.human.stiffness import HumanConfig, HumanSpring
from exo_drake.machine.actuator import ActuatorConfig, ActuatorDynamics
from exo_drake.math.validation import require_in_range
from exo_drake.resources import AddExoDrakeModels

__all__ = [
    "AmplificationConfig",
    "TestbedScenario",
    "Testbed",
    "MakeTestbedDiagram",
    "TestbedCompliance",
    "DEFAULT_SCENARIO",
]

DEFAULT_SCENARIO = "testbed_1dof.yaml"


@dataclass
class AmplificationConfig:
    # Steady-state amplification rate alpha0 (>= 1). Default 3: Sec. VI-D.4.
    alpha0: float = 3.0
    # Amplification bandwidth lambda = omega_p, rad/s. Default 2 pi / sqrt(3):
    # VI-D.4's zero pair at 1 Hz with alpha0 = 3 (pole pair at 0.58 Hz).
    bandwidth: float = 2.0 * math.pi / math.sqrt(3.0)
    # Damping ratio of the pole and zero pairs (the paper does not state it).
    zeta: float = 0.7


@dataclass
class TestbedScenario:
    # The scenario's identifier (its file stem when loaded from a file).
    name: str = "testbed_1dof"
    # Model of the exoskeleton inertia (one body on one prismatic joint).
    model_url: str = "package://exo_drake_models/testbed_1dof.sdf"
    # Exoskeleton mass M, kg, applied to the model's body in every context
    # made by Testbed.create_context().
    mass: float = 30.0
    amplification: AmplificationConfig = field(default_factory=AmplificationConfig)
    actuator: ActuatorConfig = field(default_factory=ActuatorConfig)
    # One axis: the cuff's (N/m).
    human: HumanConfig = field(default_factory=HumanConfig)

    def amplification_shape(self):
        a = self.amplification
        return AmplificationShape(a.alpha0, a.bandwidth, a.zeta)

    def actuator_model(self):
        return self.actuator.model()

    def exact_human(self):
        return self.human.exact()

    def with_bandwidth(self, bandwidth):
        """A copy with another amplification bandwidth (rad/s)."""
        return replace(
            self, amplification=replace(self.amplification, bandwidth=bandwidth)
        )

    def one_dof_compliance(self, exact_delay=True):
        """The analytic C_H(s) of eqs. 7-9 for this scenario (a callable of
        the bandwidth; see exo_drake.frequency.margins.OneDofCompliance)."""
        a = self.amplification
        return OneDofCompliance(
            self.mass, a.alpha0, a.zeta, self.actuator_model(), exact_delay=exact_delay
        )

    def realized_human(self):
        """The rational human spring of this scenario (see HumanConfig)."""
        centre = self.human.realization_centre
        if centre == 0.0:
            compliance = self.one_dof_compliance()(self.amplification.bandwidth)
            centre = human_phase_margin(compliance, self.exact_human()).crossover_rad_s
            if not math.isfinite(centre):
                centre = math.sqrt(self.human.stiffness[0] / self.mass)
        return self.human.realized(centre=centre)

    def validate(self):
        """Raises ValueError naming the first bad field."""
        require_in_range("mass", self.mass, low=0.0, low_inclusive=False)
        self.human.validate("human.", axes=1)
        self.amplification_shape()
        self.actuator_model()
        self.realized_human()
        return self


@dataclass
class Testbed:
    """What MakeTestbedDiagram built, with handles to its parts."""

    diagram: object
    plant: object
    amplification_filter: object
    actuator: object
    human_spring: object
    scenario: TestbedScenario
    open_human_loop: bool

    def create_context(self, *, zero_inputs=True):
        """A default context with the scenario's mass applied to the plant
        and (with `zero_inputs`) every exported input fixed to zero: the
        equilibrium the testbed is linearized about."""
        context = self.diagram.CreateDefaultContext()
        self.apply_parameters(context)
        if zero_inputs:
            for i in range(self.diagram.num_input_ports()):
                port = self.diagram.get_input_port(i)
                port.FixValue(context, np.zeros(port.size()))
        return context

    def apply_parameters(self, context):
        plant_context = self.plant.GetMyMutableContextFromRoot(context)
        body = self.plant.GetBodyByName("exoskeleton")
        body.SetMass(plant_context, self.scenario.mass)
        return context


def MakeTestbedDiagram(scenario, *, open_human_loop=False, human_stiffness=None):
    """Builds the testbed Diagram for `scenario`; returns a Testbed.

    Exported inputs: human_equilibrium_position (m), environment_force (N),
    and, with open_human_loop, human_force (N). Exported outputs: position
    (m), velocity (m/s), human_force (N, the spring's), actuator_force (N).

    Args:
        scenario: a TestbedScenario.
        open_human_loop: break the human loop at the human force (above).
        human_stiffness: the spring's realization (default: the scenario's
            `realized_human()`).
    """
    scenario.validate()
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", MultibodyPlant(time_step=0.0))
    parser = Parser(plant)
    AddExoDrakeModels(parser.package_map())
    parser.AddModels(url=scenario.model_url)
    plant.Finalize()
    if plant.num_positions() != 1 or plant.num_actuators() != 1:
        raise ValueError(f"{scenario.model_url} must have one actuated joint")

    amplification = builder.AddNamedSystem(
        "amplification_filter", AmplificationFilter([scenario.amplification_shape()])
    )
    actuator = builder.AddNamedSystem(
        "actuator", ActuatorDynamics([scenario.actuator_model()])
    )
    human = builder.AddNamedSystem(
        "human_spring", HumanSpring([human_stiffness or scenario.realized_human()])
    )
    state = builder.AddNamedSystem("state_demux", Demultiplexer([1, 1]))
    forces = builder.AddNamedSystem("external_forces", Adder(2, 1))

    builder.Connect(plant.get_state_output_port(), state.get_input_port())
    builder.Connect(state.get_output_port(0), human.get_interface_position_input_port())
    builder.Connect(
        amplification.get_desired_task_wrench_output_port(),
        actuator.get_effort_command_input_port(),
    )
    builder.Connect(actuator.get_effort_output_port(), plant.get_actuation_input_port())
    builder.Connect(
        forces.get_output_port(), plant.get_applied_generalized_force_input_port()
    )
    builder.ExportInput(
        human.get_human_equilibrium_position_input_port(), "human_equilibrium_position"
    )
    builder.ExportInput(forces.get_input_port(1), "environment_force")
    if open_human_loop:
        builder.ExportInput(forces.get_input_port(0), "human_force")
        builder.ConnectInput("human_force", amplification.get_cuff_wrench_input_port())
    else:
        builder.Connect(human.get_human_force_output_port(), forces.get_input_port(0))
        builder.Connect(
            human.get_human_force_output_port(),
            amplification.get_cuff_wrench_input_port(),
        )
    builder.ExportOutput(state.get_output_port(0), "position")
    builder.ExportOutput(state.get_output_port(1), "velocity")
    builder.ExportOutput(human.get_human_force_output_port(), "human_force")
    builder.ExportOutput(actuator.get_effort_output_port(), "actuator_force")
    diagram = builder.Build()
    diagram.set_name("testbed_1dof_open" if open_human_loop else "testbed_1dof")
    return Testbed(
        diagram, plant, amplification, actuator, human, scenario, open_human_loop
    )


@dataclass(frozen=True)
class TestbedCompliance:
    """lambda -> C_H(s) linearized from the open-loop testbed diagram.

    A callable for exo_drake.frequency.margins.max_stable_bandwidth: each call builds
    the scenario's diagram at that bandwidth and linearizes it. The human
    spring is off the C_H path (the loop is open), so one realization,
    made once, serves every bandwidth.
    """

    scenario: TestbedScenario

    def __post_init__(self):
        object.__setattr__(self, "_human", self.scenario.realized_human())

    def __call__(self, bandwidth):
        testbed = MakeTestbedDiagram(
            self.scenario.with_bandwidth(bandwidth),
            open_human_loop=True,
            human_stiffness=self._human,
        )
        return human_side_compliance(testbed.diagram, testbed.create_context())
