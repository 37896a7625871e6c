"""The exoskeleton station: the worn exoskeleton of a typed scenario.

    OperatorSchedule -> BackpackPoseError -> HumanSpring (6 axes)
        -> BackpackWrenchToGeneralizedForce -> plant (generalized force)
    OperatorSchedule -> OperatorFootLoads (weight, straps) -> plant
    actuator_torque_command -> ActuatorDynamics (eta) -> Saturation -> plant
    plant -> BackpackForceSensor, FsrInsoles -> CopEstimator, encoders,
             actuator torque readings (each with bias, noise, saturation)
    readings -> AmplificationFilter (K(s)), InterFootTask
             -> SharedBodyController -> actuator_torque_command

MakeExoStation is a list of steps, each a public builder (AddOperator of
station_operator; AddFaults, AddActuators, AddSensors, AddContactForces of
station_machine; AddController, AddMonitor, AddVisualizer of
station_controller; after Drake's manipulation station): each takes the
builder, the systems it connects to and its scenario section, adds its
systems, and returns a frozen dataclass of what it added (systems and
ports), changing none of its arguments. Every connection is by port name
or the system's port getter. The order of the steps is the order of the
diagram's subsystems, which fixes the random sources' seeds and the
discrete states' order (the linearizer's columns): a new builder goes
where its systems should be in that order.

Without a controller the station exports the input `actuator_torque_command`
(the machine's actuated joints, N m); fixed at zero it is experiment VI-D.1
(exoskeleton on, zero torque).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.framework import DiagramBuilder

from exo_drake.diagrams.exo_scenario import ExoScenario
from exo_drake.diagrams.loop_scenario import LoadLoopScenario, require_linearizable
from exo_drake.diagrams.station_controller import (
    AddController,
    AddMonitor,
    AddVisualizer,
)
from exo_drake.diagrams.station_machine import (
    ActuatorParts,
    AddActuators,
    AddContactForces,
    AddSensors,
    ContactParts,
    SensorParts,
)
from exo_drake.diagrams.station_operator import AddOperator, OperatorParts
from exo_drake.frequency.exo_linearization import ExoLoopLinearizer
from exo_drake.machine.exoskeleton import AddExoskeleton

__all__ = [
    "ExoStation",
    "MakeExoStation",
    "MakeExoLoopLinearizer",
    "MakeLoopStation",
    "SENSOR_READINGS",
]

#: The exported readings the controller takes every tick (its inputs before
#: any injected fault): the backpack F/T reading, the insoles and their COP
#: estimate, both sole poses and the plant state.
SENSOR_READINGS = (
    "backpack_wrench_H",
    "fsr_forces",
    "human_cop_W",
    "sole_pose_left_W",
    "sole_pose_right_W",
    "plant_state",
)


@dataclass
class ExoStation:
    """What MakeExoStation built: the diagram and each builder's parts, the
    typed handles an analysis uses (so that none looks a system up by
    name)."""

    diagram: object
    exo: object  # ExoskeletonPlant
    scenario: ExoScenario
    initial_positions: np.ndarray
    operator: OperatorParts
    actuators: ActuatorParts
    sensors: SensorParts
    controller_parts: object  # ControllerParts, or None without a controller
    contacts: ContactParts
    monitor: object = None  # SafetyMonitor, unless built without
    visualizer: object = None  # MeshcatVisualizer, when a Meshcat was given
    # The diagram's input of a force added to the operator's (hip frame,
    # [N m x3; N x3]; with operator_wrench_input) and its output of the
    # backpack's pose error (the spring's deflection): where a linearization
    # opens the human loop and what it reads.
    wrench_perturbation_input: object = None
    pose_error_output: object = None

    @property
    def plant(self):
        return self.exo.plant

    @property
    def operator_spring(self):
        """HumanSpring: the backpack's 6 axes."""
        return self.operator.spring

    @property
    def amplification(self):
        """AmplificationFilter, or None without a controller."""
        parts = self.controller_parts
        return None if parts is None else parts.amplification

    @property
    def controller(self):
        """SharedBodyController, or None without a controller."""
        parts = self.controller_parts
        return None if parts is None else parts.sbc

    def SetBandwidth(self, context, bandwidth):
        """Sets the amplification bandwidth (rad/s, every amplified axis) in
        `context` (the station's root context); the filter's states keep
        their meaning, so a running loop may be retuned."""
        self._filter().set_bandwidth(self._filter_context(context), bandwidth)

    def GetBandwidth(self, context):
        """The amplified axes' bandwidth in `context`, rad/s (one value when
        they share it, as a scenario's do; else an array per axis)."""
        amplified = [s is not None for s in self._filter().shapes]
        values = self._filter().get_bandwidth(self._filter_context(context))[amplified]
        return float(values[0]) if np.all(values == values[0]) else values

    def SetFallback(self, context, fallback):
        """Sets the Shared-Body Controller's fallback (one of FALLBACKS) in
        `context`, the station's root context or one that holds it."""
        sbc = self._controller_parts("fallback").sbc
        sbc.set_fallback(sbc.GetMyMutableContextFromRoot(context), fallback)

    def fault_injectors(self):
        """{signal: [FaultInjector]} of every injector the scenario's faults
        put in the station."""
        found = {}
        for parts in (self.actuators.faults, self.sensors.faults):
            for signal, injectors in parts.injectors.items():
                found.setdefault(signal, []).extend(injectors)
        return found

    def SetFaults(self, context, faults):
        """Sets each injector's fault in `context`: faults[signal], a
        FaultConfig on that signal or None (none); a signal the station has
        no injector on, or one with several, is refused."""
        injectors = self.fault_injectors()
        unknown = sorted(set(faults) - set(injectors))
        if unknown:
            raise ValueError(
                f"faults: no injector on {unknown} (the station has "
                f"{sorted(injectors)}; a scenario's faults put them there)"
            )
        for signal, fault in faults.items():
            if len(injectors[signal]) != 1:
                raise ValueError(
                    f"faults: {len(injectors[signal])} injectors on {signal!r}"
                )
            (injector,) = injectors[signal]
            injector.set_fault(injector.GetMyMutableContextFromRoot(context), fault)

    def _filter(self):
        return self._controller_parts("bandwidth").amplification

    def _controller_parts(self, what):
        """ControllerParts, or a ValueError naming the scenario and `what`
        a station without a controller has none of."""
        if self.controller_parts is None:
            raise ValueError(
                f"scenario {self.scenario.name!r} has no controller "
                f"(controller.enabled: false): no {what} to set"
            )
        return self.controller_parts

    def _filter_context(self, context):
        return self.amplification.GetMyMutableContextFromRoot(context)

    def create_context(self):
        """A context at the standing posture, at rest, commands at zero,
        sensor noise seeded from scenario.sensors.seed."""
        context = self.diagram.CreateDefaultContext()
        self.set_initial_state(context, self.diagram)
        return context

    def set_initial_state(self, root_context, root_diagram):
        """create_context's initial values in the context of `root_diagram`:
        this diagram, or one that holds it as a subsystem (its free inputs
        left unconnected there)."""
        root_diagram.SetRandomContext(
            root_context, RandomGenerator(self.scenario.sensors.seed)
        )
        plant_context = self.plant.GetMyMutableContextFromRoot(root_context)
        self.plant.SetPositions(plant_context, self.initial_positions)
        context = self.diagram.GetMyMutableContextFromRoot(root_context)
        for port in self._free_inputs():
            port.FixValue(context, np.zeros(port.size()))

    def _free_inputs(self):
        """The diagram's inputs that nothing inside drives: the torque
        command without a controller, the wrench perturbation."""
        return [
            self.diagram.get_input_port(i)
            for i in range(self.diagram.num_input_ports())
        ]


def MakeExoStation(
    scenario,
    *,
    meshcat=None,
    operator_wrench_input=False,
    safety_monitor=True,
    amplification_realized_at=None,
):
    """Builds the worn exoskeleton of `scenario`; returns ExoStation.

    With `operator_wrench_input`, the diagram has an input
    `operator_wrench_perturbation_H` (hip frame, [N m x3; N x3]) added to
    the operator's spring force: where exo_drake.frequency.exo_linearization
    opens the human loop. Without `safety_monitor`, no SafetyMonitor (nor
    its `safety_worst_case` output): it feeds nothing back, so the loop's
    trajectory is the same, ~0.2 ms a tick sooner (its update and the foot
    contact sums only it reads every tick); for a diagram that is settled
    and linearized, not logged. `amplification_realized_at` (rad/s): where
    the amplification filter's states are realized (AddController)."""
    scenario.validate()
    builder = DiagramBuilder()
    exo = AddExoskeleton(builder, scenario.plant)
    q0 = exo.standing_positions(scenario.knee_bend())
    operator = AddOperator(
        builder,
        exo,
        scenario,
        standing_positions=q0,
        wrench_perturbation=operator_wrench_input,
    )
    actuators = AddActuators(builder, exo, scenario)
    sensors = AddSensors(builder, exo, scenario, operator.schedule)
    controller = None
    if scenario.controller.enabled:
        controller = AddController(
            builder,
            exo,
            scenario,
            actuators,
            sensors,
            amplification_realized_at=amplification_realized_at,
        )
    else:
        builder.ExportInput(actuators.command_input, "actuator_torque_command")
    builder.ExportOutput(exo.plant.get_state_output_port(), "plant_state")
    builder.ExportOutput(exo.plant.get_contact_results_output_port(), "contact_results")
    contacts = AddContactForces(builder, exo)
    monitor = None
    if safety_monitor:
        monitor = AddMonitor(
            builder, exo, scenario, actuators, contacts, sensors, controller
        )
    _export_operator_outputs(builder, operator)
    visualizer = None
    if meshcat is not None:
        visualizer = AddVisualizer(builder, exo, sensors, contacts, meshcat)
    diagram = builder.Build()
    diagram.set_name(scenario.name)
    perturbation = operator.wrench_perturbation_index
    return ExoStation(
        diagram,
        exo,
        scenario,
        q0,
        operator,
        actuators,
        sensors,
        controller,
        contacts,
        monitor=monitor,
        visualizer=visualizer,
        wrench_perturbation_input=(
            None if perturbation is None else diagram.get_input_port(perturbation)
        ),
        pose_error_output=diagram.get_output_port(operator.pose_error_index),
    )


def _export_operator_outputs(builder, operator):
    """The operator's weight shares and the spring's force (logged)."""
    builder.ExportOutput(
        operator.schedule.GetOutputPort("foot_weight_shares"), "foot_weight_shares"
    )
    builder.ExportOutput(
        operator.spring.get_human_force_output_port(), "backpack_spring_wrench_H"
    )


def MakeExoLoopLinearizer(
    scenario_file, operating_point="standing", *, data=None, **options
):
    """An ExoLoopLinearizer of the station's closed loop, the scenario
    loaded by LoadLoopScenario, settled at the operating point. `options`:
    the linearizer's (bandwidth_ceiling, settle_bandwidth, step, ...)."""
    scenario = LoadLoopScenario(scenario_file, operating_point, data=data)
    return ExoLoopLinearizer(
        scenario, operating_point, make_diagram=MakeLoopStation, **options
    )


def MakeLoopStation(
    scenario, *, operator_wrench_input, amplification_realized_at, operating_point
):
    """The linearizer's loop: settled and differenced, never logged, so
    without the SafetyMonitor (an observer: the same trajectory); its
    filter realized at `amplification_realized_at` rad/s (the linearizer's
    ceiling), its bandwidth parameter at the scenario's. The scenario must
    be LoadLoopScenario's for `operating_point` (require_linearizable)."""
    require_linearizable(scenario, operating_point)
    return MakeExoStation(
        scenario,
        operator_wrench_input=operator_wrench_input,
        safety_monitor=False,
        amplification_realized_at=amplification_realized_at,
    )
