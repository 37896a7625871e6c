"""The station's machine: faults, actuators, sensors and the feet's contact
forces (MakeExoStation's AddFaults, AddActuators, AddSensors,
AddContactForces).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import (
    MatrixGain,
    Saturation,
)

from exo_drake.machine.actuator import ActuatorDynamics
from exo_drake.machine.exoskeleton import (
    FootContactForces,
    FootSolePoses,
    gravity_acceleration,
)
from exo_drake.machine.faults import FaultInjector
from exo_drake.machine.sensors import (
    AddSensorChannel,
    BackpackForceSensor,
    CopEstimator,
    FsrInsoles,
)

__all__ = [
    "FaultParts",
    "AddFaults",
    "ActuatorParts",
    "AddActuators",
    "SensorParts",
    "AddSensors",
    "ContactParts",
    "AddContactForces",
]


@dataclass(frozen=True)
class FaultParts:
    """AddFaults' injectors and every signal's port after them."""

    injectors: dict  # signal -> its FaultInjectors, in the scenario's order
    outputs: dict  # signal -> port: the last injector's, else the signal's own


def AddFaults(builder, faults, signals, *, period):
    """A FaultInjector after each signal of `signals` (name of FAULT_SIGNALS
    -> output port) that a fault of `faults` (scenario.faults, the whole
    list: an injector is named by its index there) names, stepping at
    `period` s."""
    outputs, injectors = dict(signals), {}
    for i, fault in enumerate(faults):
        if fault.signal not in outputs:
            continue
        port = outputs[fault.signal]
        injector = builder.AddNamedSystem(
            f"fault_{i}_{fault.signal}_{fault.kind}",
            FaultInjector(port.size(), fault, period),
        )
        builder.Connect(port, injector.GetInputPort("u"))
        injectors.setdefault(fault.signal, []).append(injector)
        outputs[fault.signal] = injector.GetOutputPort("y")
    return FaultParts(injectors, outputs)


@dataclass(frozen=True)
class ActuatorParts:
    """AddActuators' systems and ports."""

    dynamics: ActuatorDynamics  # eta(s), per actuated joint
    saturation: Saturation  # the effort limits
    effort_limits: np.ndarray  # N m, per actuated joint
    faults: FaultParts  # on the applied torque
    command_input: object  # the dynamics' effort command input port
    applied_torque: object  # output port: into the plant, after any fault


def AddActuators(builder, exo, scenario):
    """The actuators (scenario.actuators): eta(s), the effort limits, a
    fault (scenario.faults' "actuator") into the plant, and the torque
    sensor's reading (scenario.sensors.actuator_torque)."""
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
    faults = AddFaults(
        builder,
        scenario.faults,
        {"actuator": saturation.get_output_port()},
        period=scenario.plant.time_step,
    )
    applied = faults.outputs["actuator"]
    builder.Connect(applied, plant.get_actuation_input_port())
    builder.ExportOutput(applied, "actuator_torque_applied")
    reading = AddSensorChannel(
        builder,
        "actuator_torque_sensor",
        saturation.get_output_port(),
        scenario.sensors.actuator_torque,
    )
    builder.ExportOutput(reading, "actuator_torques")
    return ActuatorParts(
        actuators,
        saturation,
        limits,
        faults,
        actuators.get_effort_command_input_port(),
        applied,
    )


@dataclass(frozen=True)
class SensorParts:
    """AddSensors' systems and the readings the controller takes."""

    backpack: BackpackForceSensor
    fsr: FsrInsoles
    cop: CopEstimator
    soles: FootSolePoses  # the true sole poses (the InterFootTask's input)
    faults: FaultParts  # on fsr, then backpack, cop and state
    backpack_reading: object  # output ports, after any fault
    fsr_reading: object
    cop_estimate: object
    controller_state: object  # the plant state the controller reads


def AddSensors(builder, exo, scenario, schedule):
    """The sensors (scenario.sensors): the backpack F/T sensor, the FSR
    insoles (from the operator `schedule`'s loads) and their COP estimate,
    the encoders, the base pose; the faults on the readings the controller
    takes (scenario.faults: the insoles' before the COP estimate); the
    sole poses."""
    plant, sensors, machine = exo.plant, scenario.sensors, exo.machine
    period = scenario.plant.time_step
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
    fsr_faults = AddFaults(
        builder, scenario.faults, dict(fsr=fsr_reading), period=period
    )
    fsr_reading = fsr_faults.outputs["fsr"]
    cop = builder.AddNamedSystem("cop_estimator", CopEstimator(plant, machine))
    builder.Connect(fsr_reading, cop.GetInputPort("fsr_forces"))
    builder.Connect(plant.get_body_poses_output_port(), cop.GetInputPort("body_poses"))
    builder.ExportOutput(fsr_reading, "fsr_forces")
    builder.ExportOutput(cop.GetOutputPort("human_cop_W"), "human_cop_W")
    _add_joint_readings(builder, exo, sensors)
    # Faults after the readings the controller takes.
    read = AddFaults(
        builder,
        scenario.faults,
        dict(
            backpack=backpack_reading,
            cop=cop.GetOutputPort("human_cop_W"),
            state=plant.get_state_output_port(),
        ),
        period=period,
    )
    soles = builder.AddNamedSystem("foot_sole_poses", FootSolePoses(plant, machine))
    builder.Connect(
        plant.get_body_poses_output_port(), soles.GetInputPort("body_poses")
    )
    for name, side in (("pose_WF1", "left"), ("pose_WF2", "right")):
        builder.ExportOutput(soles.GetOutputPort(name), f"sole_pose_{side}_W")
    return SensorParts(
        backpack,
        fsr,
        cop,
        soles,
        FaultParts(
            fsr_faults.injectors | read.injectors, fsr_faults.outputs | read.outputs
        ),
        read.outputs["backpack"],
        fsr_reading,
        read.outputs["cop"],
        read.outputs["state"],
    )


def _add_joint_readings(builder, exo, sensors):
    """The encoders' reading of the joint positions (sensors.encoders) and
    the base pose, exported."""
    plant = exo.plant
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


@dataclass(frozen=True)
class ContactParts:
    """AddContactForces' system and ports."""

    forces: FootContactForces
    contact_forces: object  # output port: each foot's ground force, world
    foot_cops: object  # output port: each foot's centre of pressure, world


def AddContactForces(builder, exo):
    """Each foot's ground reaction and centre of pressure from the plant's
    contact results, exported."""
    plant = exo.plant
    grf = builder.AddNamedSystem(
        "foot_contact_forces", FootContactForces(plant, exo.machine)
    )
    builder.Connect(
        plant.get_contact_results_output_port(), grf.GetInputPort("contact_results")
    )
    forces, cops = (
        grf.GetOutputPort("foot_contact_forces_W"),
        grf.GetOutputPort("foot_cops_W"),
    )
    builder.ExportOutput(forces, "foot_contact_forces_W")
    builder.ExportOutput(cops, "foot_cops_W")
    return ContactParts(grf, forces, cops)
