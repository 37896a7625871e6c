"""The exoskeleton worn by the simulated operator, from a typed scenario.

    OperatorSchedule -> BackpackPoseError -> HumanSpring (6 axes)
        -> BackpackWrenchToGeneralizedForce -> plant (generalized force)
    OperatorSchedule -> OperatorFootLoads (weight, straps) -> plant
    actuator_torque_command -> ActuatorDynamics (eta) -> Saturation -> plant
    plant -> BackpackForceSensor, FsrInsoles -> CopEstimator, encoders,
             actuator torque readings (each with bias, noise, saturation)

Controller systems connect to the exported `actuator_torque_command` input
(the machine's actuated joints, N m; exo_p5 has 8) as they land; with it
fixed at zero the diagram is experiment VI-D.1 (exoskeleton on, zero torque).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    MatrixGain,
    Saturation,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from exo_drake.control.amplification import AmplificationFilter, AmplificationShape
from exo_drake.control.interfoot_system import InterFootTask
from exo_drake.control.monitor import SafetyMonitor
from exo_drake.control.sbc_system import SharedBodyController
from exo_drake.control.watchdog import VibrationWatchdog
from exo_drake.diagrams.exo_scenario import (  # noqa: F401 (re-exported)
    BACKPACK_AXES,
    ControllerConfig,
    ExoScenario,
    OperatorConfig,
    PushConfig,
    SensorsConfig,
    SimulationConfig,
)
from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides
from exo_drake.frequency.exo_linearization import (
    DEFAULT_BANDWIDTH_CEILING,
    ExoLoopLinearizer,
    linearization_overrides,
    resolve_operating_point,
)
from exo_drake.frequency.probe import MultisineProbe
from exo_drake.human.operator import (
    BackpackPoseError,
    BackpackWrenchToGeneralizedForce,
    ExternalPush,
    OperatorFootLoads,
    OperatorSchedule,
)
from exo_drake.human.stiffness import HumanSpring
from exo_drake.machine.actuator import ActuatorDynamics
from exo_drake.machine.exoskeleton import (
    AddExoskeleton,
    FootContactForces,
    FootSolePoses,
    gravity_acceleration,
)
from exo_drake.machine.faults import FaultInjector
from exo_drake.machine.sensors import (
    AddOperatorFootWrenches,
    AddSensorChannel,
    BackpackForceSensor,
    CopEstimator,
    FsrInsoles,
)

__all__ = [
    "OperatorConfig",
    "SensorsConfig",
    "SimulationConfig",
    "PushConfig",
    "ControllerConfig",
    "ExoScenario",
    "ExoDiagram",
    "MakeExoskeletonDiagram",
    "MakeExoLoopLinearizer",
    "BACKPACK_AXES",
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
class ExoDiagram:
    """What MakeExoskeletonDiagram built, with handles on the systems and
    ports an analysis uses (so that none looks them up by name)."""

    diagram: object
    exo: object  # ExoskeletonPlant
    scenario: ExoScenario
    initial_positions: np.ndarray
    visualizer: object = None  # MeshcatVisualizer, when a Meshcat was given
    operator_spring: object = None  # HumanSpring (the backpack's 6 axes)
    amplification: object = None  # AmplificationFilter, with a controller
    controller: object = None  # SharedBodyController, with a controller
    monitor: object = None  # SafetyMonitor, unless built without
    # The diagram's input of a force added to the operator's (hip frame,
    # [N m x3; N x3]; with operator_wrench_input) and its output of the
    # backpack's pose error (the spring's deflection): where a linearization
    # opens the human loop and what it reads.
    wrench_perturbation_input: object = None
    pose_error_output: object = None

    @property
    def plant(self):
        return self.exo.plant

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
        for name in ("actuator_torque_command", "operator_wrench_perturbation_H"):
            if self.diagram.HasInputPort(name):
                port = self.diagram.GetInputPort(name)
                port.FixValue(context, np.zeros(port.size()))


def _sole_centre(plant, context, foot):
    X_WF = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(foot.body))
    return X_WF.multiply(foot.sole_position)


def MakeExoskeletonDiagram(
    scenario, *, meshcat=None, operator_wrench_input=False, safety_monitor=True
):
    """Builds the worn-exoskeleton diagram of `scenario`; returns ExoDiagram.

    With `operator_wrench_input`, the diagram has an input
    `operator_wrench_perturbation_H` (hip frame, [N m x3; N x3]) added to
    the operator's spring force: where exo_drake.frequency.exo_linearization opens
    the human loop. Without `safety_monitor`, no SafetyMonitor (nor its
    `safety_worst_case` output): it feeds nothing back, so the loop's
    trajectory is the same, ~0.2 ms a tick sooner (its update and the foot
    contact sums only it reads every tick); for a diagram that is settled
    and linearized, not logged."""
    scenario.validate()
    builder = DiagramBuilder()
    exo = AddExoskeleton(builder, scenario.plant)
    plant, machine = exo.plant, exo.machine
    context = plant.CreateDefaultContext()
    q0 = exo.standing_positions(scenario.knee_bend(), context)
    base = exo.base_joint()
    standing_pose = q0[base.position_start() : base.position_start() + 7]
    nx, nv = plant.num_multibody_states(), plant.num_velocities()

    schedule = builder.AddNamedSystem(
        "operator_schedule",
        OperatorSchedule(scenario.operator.keyframes, standing_pose),
    )
    error = builder.AddNamedSystem(
        "backpack_pose_error", BackpackPoseError(nx, base.position_start())
    )
    spring = builder.AddNamedSystem(
        "backpack_spring",
        HumanSpring(scenario.backpack_springs(), period=scenario.plant.time_step),
    )
    wrench = builder.AddNamedSystem(
        "backpack_wrench_to_generalized_force",
        BackpackWrenchToGeneralizedForce(
            nx, nv, base.position_start(), base.velocity_start()
        ),
    )
    zero6 = builder.AddNamedSystem(
        "human_equilibrium", ConstantVectorSource(np.zeros(6))
    )
    builder.Connect(plant.get_state_output_port(), error.GetInputPort("plant_state"))
    builder.Connect(
        schedule.GetOutputPort("pelvis_reference_W"),
        error.GetInputPort("pelvis_reference_W"),
    )
    pose_error = error.GetOutputPort("pose_error_H")
    builder.Connect(
        zero6.get_output_port(), spring.get_human_equilibrium_position_input_port()
    )
    builder.Connect(pose_error, spring.get_interface_position_input_port())
    builder.Connect(plant.get_state_output_port(), wrench.GetInputPort("plant_state"))
    operator_wrench = spring.get_human_force_output_port()
    if scenario.probe.axis:  # the operator's force plus the probe's
        probe = builder.AddNamedSystem("probe", MultisineProbe(scenario.probe))
        total = builder.AddNamedSystem("probe_adder", Adder(2, 6))
        builder.Connect(operator_wrench, total.GetInputPort("u0"))
        builder.Connect(probe.GetOutputPort("probe_wrench_H"), total.GetInputPort("u1"))
        operator_wrench = total.GetOutputPort("sum")
        builder.ExportOutput(probe.GetOutputPort("probe_wrench_H"), "probe_wrench_H")
    perturbation = None
    if operator_wrench_input:  # a force added to the operator's (linearization)
        total = builder.AddNamedSystem("operator_wrench_adder", Adder(2, 6))
        builder.Connect(operator_wrench, total.GetInputPort("u0"))
        perturbation = builder.ExportInput(
            total.GetInputPort("u1"), "operator_wrench_perturbation_H"
        )
        operator_wrench = total.GetOutputPort("sum")
    pose_error_index = builder.ExportOutput(pose_error, "backpack_pose_error_H")
    builder.Connect(operator_wrench, wrench.GetInputPort("wrench_H"))
    builder.Connect(
        wrench.GetOutputPort("generalized_force"),
        plant.get_applied_generalized_force_input_port(),
    )

    feet = builder.AddNamedSystem(
        "operator_foot_loads",
        OperatorFootLoads(
            plant,
            machine,
            scenario.operator.mass,
            [_sole_centre(plant, context, foot) for foot in machine.feet],
            scenario.operator.strap_stiffness,
            scenario.operator.strap_damping,
        ),
    )
    for name in (
        "foot_weight_shares",
        "foot_cop_offsets",
        "swing_heights",
        "foot_advances",
    ):
        builder.Connect(schedule.GetOutputPort(name), feet.GetInputPort(name))
    builder.Connect(plant.get_body_poses_output_port(), feet.GetInputPort("body_poses"))
    builder.Connect(
        plant.get_body_spatial_velocities_output_port(),
        feet.GetInputPort("body_spatial_velocities"),
    )
    spatial_forces = feet.GetOutputPort("spatial_forces")
    builder.ExportOutput(
        feet.GetOutputPort("operator_foot_forces_W"), "operator_foot_forces_W"
    )
    if scenario.push.body:
        push = scenario.push
        pusher = builder.AddNamedSystem(
            "external_push",
            ExternalPush(
                plant, push.body, push.force_W, push.point_B, push.start, push.stop
            ),
        )
        mux = builder.AddNamedSystem(
            "spatial_force_mux", ExternallyAppliedSpatialForceMultiplexer(2)
        )
        builder.Connect(spatial_forces, mux.GetInputPort("u0"))
        builder.Connect(pusher.GetOutputPort("spatial_forces"), mux.GetInputPort("u1"))
        spatial_forces = mux.GetOutputPort("y0")
    builder.Connect(spatial_forces, plant.get_applied_spatial_force_input_port())

    actuators, saturation, effort_limits = _add_actuators(builder, exo, scenario)
    sensors = _add_sensors(builder, exo, scenario, schedule)
    # Faults after the readings the controller takes (the insoles' are
    # faulted inside _add_sensors, before the COP estimate).
    read = dict(
        backpack=sensors["backpack"],
        cop=sensors["cop"],
        state=plant.get_state_output_port(),  # what the controller reads
    )
    sensors = sensors | _add_faults(builder, scenario, read)
    # The true sole poses: the InterFootTask's input, and logged (slip, tip).
    soles = builder.AddNamedSystem("foot_sole_poses", FootSolePoses(plant, machine))
    builder.Connect(
        plant.get_body_poses_output_port(), soles.GetInputPort("body_poses")
    )
    for name, side in (("pose_WF1", "left"), ("pose_WF2", "right")):
        builder.ExportOutput(soles.GetOutputPort(name), f"sole_pose_{side}_W")
    controller = None
    if scenario.controller.enabled:
        controller = _add_controller(builder, exo, scenario, actuators, sensors, soles)
    else:
        builder.ExportInput(
            actuators.get_effort_command_input_port(), "actuator_torque_command"
        )
    builder.ExportOutput(plant.get_state_output_port(), "plant_state")
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
    grf = builder.AddNamedSystem(
        "foot_contact_forces", FootContactForces(plant, machine)
    )
    builder.Connect(
        plant.get_contact_results_output_port(), grf.GetInputPort("contact_results")
    )
    builder.ExportOutput(
        grf.GetOutputPort("foot_contact_forces_W"), "foot_contact_forces_W"
    )
    builder.ExportOutput(grf.GetOutputPort("foot_cops_W"), "foot_cops_W")
    monitor = None
    if safety_monitor:
        monitor = _add_monitor(
            builder, exo, scenario, (saturation, effort_limits), grf, soles, controller
        )
    builder.ExportOutput(
        schedule.GetOutputPort("foot_weight_shares"), "foot_weight_shares"
    )
    builder.ExportOutput(
        spring.get_human_force_output_port(), "backpack_spring_wrench_H"
    )
    visualizer = None
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer
        from pydrake.multibody.meshcat import ContactVisualizer

        from exo_drake.machine.visualization import AddCopMarkers

        visualizer = MeshcatVisualizer.AddToBuilder(builder, exo.scene_graph, meshcat)
        # The contact forces (arrows at every sole contact) and the centres
        # of pressure, recorded into the replay with the robot.
        ContactVisualizer.AddToBuilder(builder, plant, meshcat)
        AddCopMarkers(
            builder,
            meshcat,
            {
                "human_cop_W": sensors["cop"],
                "foot_contact_forces_W": grf.GetOutputPort("foot_contact_forces_W"),
                "foot_cops_W": grf.GetOutputPort("foot_cops_W"),
            },
        )
    diagram = builder.Build()
    diagram.set_name(scenario.name)
    parts = controller or {}  # _add_controller's systems, or none
    return ExoDiagram(
        diagram,
        exo,
        scenario,
        q0,
        visualizer,
        operator_spring=spring,
        amplification=parts.get("amplification"),
        controller=parts.get("sbc"),
        monitor=monitor,
        wrench_perturbation_input=(
            None if perturbation is None else diagram.get_input_port(perturbation)
        ),
        pose_error_output=diagram.get_output_port(pose_error_index),
    )


def _add_actuators(builder, exo, scenario):
    plant, machine = exo.plant, exo.machine
    names = machine.actuated
    model = scenario.actuator_model()
    actuators = builder.AddNamedSystem(
        "actuators",
        ActuatorDynamics([model] * len(names), period=scenario.plant.time_step),
    )
    limits = np.array(machine.effort_limits)
    saturation = builder.AddNamedSystem("torque_limits", Saturation(-limits, limits))
    builder.Connect(actuators.get_effort_output_port(), saturation.get_input_port())
    # A fault between them and the plant.
    applied = _add_faults(builder, scenario, {"actuator": saturation.get_output_port()})
    builder.Connect(applied["actuator"], plant.get_actuation_input_port())
    builder.ExportOutput(applied["actuator"], "actuator_torque_applied")
    reading = AddSensorChannel(
        builder,
        "actuator_torque_sensor",
        saturation.get_output_port(),
        scenario.sensors.actuator_torque,
    )
    builder.ExportOutput(reading, "actuator_torques")
    return actuators, saturation, limits


def _add_sensors(builder, exo, scenario, schedule):
    plant, sensors, machine = exo.plant, scenario.sensors, exo.machine
    backpack = builder.AddNamedSystem(
        "backpack_force_sensor",
        BackpackForceSensor(plant, machine, sensors.force_leak),
    )
    builder.Connect(
        plant.get_reaction_forces_output_port(),
        backpack.GetInputPort("reaction_forces"),
    )
    builder.ExportOutput(
        backpack.GetOutputPort("backpack_wrench_true_H"), "backpack_wrench_true_H"
    )
    backpack_reading = AddSensorChannel(
        builder,
        "backpack_sensor",
        backpack.GetOutputPort("backpack_wrench_H"),
        sensors.backpack,
    )
    builder.ExportOutput(backpack_reading, "backpack_wrench_H")

    fsr = builder.AddNamedSystem(
        "fsr_insoles",
        FsrInsoles(scenario.operator.mass * gravity_acceleration(plant), machine),
    )
    for name in ("foot_weight_shares", "foot_cop_offsets", "swing_heights"):
        builder.Connect(schedule.GetOutputPort(name), fsr.GetInputPort(name))
    fsr_reading = AddSensorChannel(
        builder, "fsr_sensor", fsr.GetOutputPort("fsr_forces"), sensors.fsr
    )
    fsr_reading = _add_faults(builder, scenario, dict(fsr=fsr_reading))["fsr"]
    cop = builder.AddNamedSystem("cop_estimator", CopEstimator(plant, machine))
    builder.Connect(fsr_reading, cop.GetInputPort("fsr_forces"))
    builder.Connect(plant.get_body_poses_output_port(), cop.GetInputPort("body_poses"))
    builder.ExportOutput(fsr_reading, "fsr_forces")
    builder.ExportOutput(cop.GetOutputPort("human_cop_W"), "human_cop_W")

    rows = exo.joint_position_indices()
    selector = np.zeros((len(rows), plant.num_multibody_states()))
    selector[np.arange(len(rows)), rows] = 1.0
    encoder = builder.AddNamedSystem("joint_position_selector", MatrixGain(selector))
    builder.Connect(plant.get_state_output_port(), encoder.get_input_port())
    reading = AddSensorChannel(
        builder, "encoders", encoder.get_output_port(), sensors.encoders
    )
    builder.ExportOutput(reading, "joint_positions")
    start = exo.base_joint().position_start()
    base = np.zeros((7, plant.num_multibody_states()))
    base[np.arange(7), start + np.arange(7)] = 1.0
    base_pose = builder.AddNamedSystem("base_pose_selector", MatrixGain(base))
    builder.Connect(plant.get_state_output_port(), base_pose.get_input_port())
    builder.ExportOutput(base_pose.get_output_port(), "base_pose_W")
    return dict(
        backpack=backpack_reading, cop=cop.GetOutputPort("human_cop_W"), fsr=fsr_reading
    )


def _add_faults(builder, scenario, signals):
    """Puts a FaultInjector after each signal (a port of `signals`, by the
    name of FAULT_SIGNALS) a scenario fault names; returns a new dict of
    the ports, the faulted ones replaced (`signals` is left as it is)."""
    faulted = dict(signals)
    for i, fault in enumerate(scenario.faults):
        if fault.signal not in faulted:
            continue
        port = faulted[fault.signal]
        injector = builder.AddNamedSystem(
            f"fault_{i}_{fault.signal}_{fault.kind}",
            FaultInjector(port.size(), fault, scenario.plant.time_step),
        )
        builder.Connect(port, injector.GetInputPort("u"))
        faulted[fault.signal] = injector.GetOutputPort("y")
    return faulted


def _add_controller(builder, exo, scenario, actuators, sensors, soles):
    """Amplification filter -> Shared-Body Controller <- InterFootTask."""
    plant, c = exo.plant, scenario.controller
    shapes = [
        AmplificationShape(c.alpha0, c.bandwidth, c.zeta)
        if axis in c.amplified_axes
        else None
        for axis in BACKPACK_AXES
    ]
    amplification = builder.AddNamedSystem(
        "amplification_filter", AmplificationFilter(shapes, period=c.period)
    )
    builder.Connect(sensors["backpack"], amplification.GetInputPort("cuff_wrench"))
    if c.watchdog.enabled:
        watchdog = builder.AddNamedSystem(
            "vibration_watchdog",
            VibrationWatchdog(
                c.watchdog,
                [BACKPACK_AXES.index(a) for a in c.amplified_axes],
                c.period,
            ),
        )
        builder.Connect(
            amplification.get_desired_task_wrench_output_port(),
            watchdog.GetInputPort("desired_task_wrench"),
        )
        builder.Connect(
            watchdog.GetOutputPort("bandwidth_scale"),
            amplification.get_bandwidth_scale_input_port(),
        )
        builder.ExportOutput(watchdog.GetOutputPort("watchdog_state"), "watchdog_state")
    steps = c.validate_bandwidth_steps()
    if len(steps):
        times = np.concatenate([[0.0], steps[:, 0], [steps[-1, 0] + 1.0]])
        scales = np.concatenate([[1.0], steps[:, 1], [steps[-1, 1]]])
        if steps[0, 0] == 0.0:
            times, scales = times[1:], scales[1:]
        schedule = builder.AddNamedSystem(
            "bandwidth_schedule",
            TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, scales[None, :])),
        )
        builder.Connect(
            schedule.get_output_port(), amplification.get_bandwidth_scale_input_port()
        )
    interfoot = builder.AddNamedSystem(
        "inter_foot_task",
        InterFootTask(exo.machine.sole, c.interfoot),
    )
    builder.Connect(soles.GetOutputPort("pose_WF1"), interfoot.GetInputPort("pose_WF1"))
    builder.Connect(soles.GetOutputPort("pose_WF2"), interfoot.GetInputPort("pose_WF2"))
    builder.Connect(sensors["cop"], interfoot.GetInputPort("human_cop_W"))
    sbc = builder.AddNamedSystem(
        "shared_body_controller",
        SharedBodyController(
            plant,
            plant_config=scenario.plant,
            sole=exo.machine.sole,
            weights=c.weights,
            limits=c.limits,
            period=c.period,
            operator_stiffness=scenario.human.stiffness,
            priorities=c.priorities,
            check_priorities=c.check_priorities,
            fallback=c.fallback,
            decay_time=c.decay_time,
        ),
    )
    builder.Connect(sensors["state"], sbc.GetInputPort("plant_state"))
    builder.Connect(
        amplification.get_desired_task_wrench_output_port(),
        sbc.GetInputPort("desired_task_wrench"),
    )
    for name in ("foot_force_to_task_map", "dead_zone_widths", "loaded_feet"):
        builder.Connect(interfoot.GetOutputPort(name), sbc.GetInputPort(name))
    operator = AddOperatorFootWrenches(builder, exo.machine, sensors["fsr"])
    builder.Connect(operator, sbc.GetInputPort("operator_foot_wrenches"))
    builder.Connect(
        sbc.GetOutputPort("actuator_torque_command"),
        actuators.get_effort_command_input_port(),
    )
    for name in (
        "predicted_reaction_forces",
        "task_errors",
        "status",
        "priority_inversions",
        "lexicographic_fallbacks",
        "lp_solves",
    ):
        builder.ExportOutput(sbc.GetOutputPort(name), f"sbc_{name}")
    builder.ExportOutput(interfoot.GetOutputPort("status"), "inter_foot_status")
    return dict(
        sbc=sbc, interfoot=interfoot, operator=operator, amplification=amplification
    )


def _add_monitor(builder, exo, scenario, actuation, grf, soles, controller):
    """SafetyMonitor at the control period, against the actuators' effort
    limits; it checks the controller's command (the actuators' saturation
    would hide an excess downstream). `actuation`: (saturation, limits)."""
    saturation, effort_limits = actuation
    period = scenario.controller.period if controller else scenario.plant.time_step
    monitor = builder.AddNamedSystem(
        "safety_monitor",
        SafetyMonitor(
            effort_limits, scenario.controller.limits, period, sole=exo.machine.sole
        ),
    )
    builder.Connect(
        grf.GetOutputPort("foot_contact_forces_W"),
        monitor.GetInputPort("foot_contact_forces_W"),
    )
    for name, side in (("pose_WF1", "left"), ("pose_WF2", "right")):
        builder.Connect(
            soles.GetOutputPort(name), monitor.GetInputPort(f"sole_pose_{side}_W")
        )
    if controller is None:
        torque = saturation.get_output_port()
    else:
        sbc = controller["sbc"]
        torque = sbc.GetOutputPort("actuator_torque_command")
        builder.Connect(
            sbc.GetOutputPort("predicted_reaction_forces"),
            monitor.GetInputPort("sbc_predicted_reaction_forces"),
        )
        builder.Connect(sbc.GetOutputPort("status"), monitor.GetInputPort("sbc_status"))
        builder.Connect(
            controller["interfoot"].GetOutputPort("loaded_feet"),
            monitor.GetInputPort("loaded_feet"),
        )
        builder.Connect(
            controller["operator"],
            monitor.GetInputPort("operator_foot_wrenches"),
        )
    builder.Connect(torque, monitor.GetInputPort("actuator_torques"))
    builder.ExportOutput(monitor.GetOutputPort("worst_case"), "safety_worst_case")
    return monitor


def MakeExoLoopLinearizer(
    scenario_file, operating_point="standing", *, data=None, **options
):
    """An ExoLoopLinearizer of this builder's closed loop: the scenario file
    (with the `data` overrides, text or a list of texts) loaded with
    linearization_overrides for the operating point (a name of
    OPERATING_POINTS or an OperatingPoint), settled there. `options`: the
    linearizer's (bandwidth_ceiling, settle_bandwidth, step, ...)."""
    point = resolve_operating_point(operating_point)
    ceiling = options.get("bandwidth_ceiling", DEFAULT_BANDWIDTH_CEILING)
    texts = [data] if data is None or isinstance(data, str) else list(data)
    needed = ScenarioOverrides(**linearization_overrides(point, ceiling))
    scenario = LoadScenario(scenario_file, data=[*texts, needed])
    return ExoLoopLinearizer(scenario, point, make_diagram=_loop_diagram, **options)


def _loop_diagram(scenario, *, operator_wrench_input):
    """The linearizer's loop: settled and differenced, never logged, so
    without the SafetyMonitor (an observer: the same trajectory)."""
    return MakeExoskeletonDiagram(
        scenario, operator_wrench_input=operator_wrench_input, safety_monitor=False
    )
