"""The station's controller and its observers: the amplification filter,
watchdog, inter-foot task and Shared-Body Controller; the safety monitor;
Meshcat (MakeExoStation's AddController, AddMonitor, AddVisualizer).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.primitives import (
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from exo_drake.control.amplification import AmplificationFilter, AmplificationShape
from exo_drake.control.interfoot_system import InterFootTask
from exo_drake.control.monitor import SafetyMonitor
from exo_drake.control.sbc.system import SharedBodyController
from exo_drake.control.watchdog import VibrationWatchdog
from exo_drake.machine.sensors import (
    AddOperatorFootWrenches,
)
from exo_drake.math.spatial_force import BACKPACK_AXES

__all__ = ["ControllerParts", "AddController", "AddMonitor", "AddVisualizer"]


@dataclass(frozen=True)
class ControllerParts:
    """AddController's systems and ports."""

    amplification: AmplificationFilter  # K(s)
    watchdog: object  # VibrationWatchdog, or None
    bandwidth_schedule: object  # TrajectorySource of the bandwidth's steps, or None
    interfoot: InterFootTask
    sbc: SharedBodyController
    operator_foot_wrenches: object  # output port: the operator's foot wrenches


def AddController(
    builder, exo, scenario, actuators, sensors, *, amplification_realized_at=None
):
    """The controller (scenario.controller): the amplification filter of
    the backpack reading, its watchdog and bandwidth steps, the inter-foot
    task of the sole poses and COP, and the Shared-Body Controller, whose
    torque command drives `actuators` (ActuatorParts) from `sensors`
    (SensorParts). The filter's bandwidth is its Context parameter, at
    controller.bandwidth by default (ExoStation.SetBandwidth), its states
    realized at `amplification_realized_at` rad/s (None: the bandwidth)."""
    plant, c = exo.plant, scenario.controller
    shapes = [
        AmplificationShape(c.alpha0, c.bandwidth, c.zeta)
        if axis in c.amplified_axes
        else None
        for axis in BACKPACK_AXES
    ]
    amplification = builder.AddNamedSystem(
        "amplification_filter",
        AmplificationFilter(
            shapes, period=c.period, realized_at=amplification_realized_at
        ),
    )
    builder.Connect(sensors.backpack_reading, amplification.GetInputPort("cuff_wrench"))
    watchdog = _add_watchdog(builder, c, amplification)
    bandwidth_schedule = _add_bandwidth_schedule(builder, c, amplification)
    interfoot = builder.AddNamedSystem(
        "inter_foot_task",
        InterFootTask(exo.machine.sole, c.interfoot),
    )
    for name in ("pose_WF1", "pose_WF2"):
        builder.Connect(sensors.soles.GetOutputPort(name), interfoot.GetInputPort(name))
    builder.Connect(sensors.cop_estimate, interfoot.GetInputPort("human_cop_W"))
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
    builder.Connect(sensors.controller_state, sbc.GetInputPort("plant_state"))
    builder.Connect(
        amplification.get_desired_task_wrench_output_port(),
        sbc.GetInputPort("desired_task_wrench"),
    )
    for name in ("foot_force_to_task_map", "dead_zone_widths", "loaded_feet"):
        builder.Connect(interfoot.GetOutputPort(name), sbc.GetInputPort(name))
    operator = AddOperatorFootWrenches(builder, exo.machine, sensors.fsr_reading)
    builder.Connect(operator, sbc.GetInputPort("operator_foot_wrenches"))
    builder.Connect(
        sbc.GetOutputPort("actuator_torque_command"), actuators.command_input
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
    return ControllerParts(
        amplification, watchdog, bandwidth_schedule, interfoot, sbc, operator
    )


def _add_watchdog(builder, c, amplification):
    """The VibrationWatchdog (controller.watchdog) scaling the filter's
    bandwidth, or None."""
    if not c.watchdog.enabled:
        return None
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
    return watchdog


def _add_bandwidth_schedule(builder, c, amplification):
    """The bandwidth's steps (controller.bandwidth_steps) as a zero-order
    hold of the filter's bandwidth scale, or None."""
    steps = c.validate_bandwidth_steps()
    if not len(steps):
        return None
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
    return schedule


def AddMonitor(builder, exo, scenario, actuators, contacts, sensors, controller):
    """SafetyMonitor at the control period (the plant's step without a
    controller) against the actuators' effort limits and
    scenario.controller.limits; it checks the controller's command (the
    actuators' saturation would hide an excess downstream), else the
    saturated torque."""
    period = scenario.controller.period if controller else scenario.plant.time_step
    monitor = builder.AddNamedSystem(
        "safety_monitor",
        SafetyMonitor(
            actuators.effort_limits,
            scenario.controller.limits,
            period,
            sole=exo.machine.sole,
        ),
    )
    builder.Connect(
        contacts.contact_forces, monitor.GetInputPort("foot_contact_forces_W")
    )
    for name, side in (("pose_WF1", "left"), ("pose_WF2", "right")):
        builder.Connect(
            sensors.soles.GetOutputPort(name),
            monitor.GetInputPort(f"sole_pose_{side}_W"),
        )
    if controller is None:
        torque = actuators.saturation.get_output_port()
    else:
        sbc = controller.sbc
        torque = sbc.GetOutputPort("actuator_torque_command")
        builder.Connect(
            sbc.GetOutputPort("predicted_reaction_forces"),
            monitor.GetInputPort("sbc_predicted_reaction_forces"),
        )
        builder.Connect(sbc.GetOutputPort("status"), monitor.GetInputPort("sbc_status"))
        builder.Connect(
            controller.interfoot.GetOutputPort("loaded_feet"),
            monitor.GetInputPort("loaded_feet"),
        )
        builder.Connect(
            controller.operator_foot_wrenches,
            monitor.GetInputPort("operator_foot_wrenches"),
        )
    builder.Connect(torque, monitor.GetInputPort("actuator_torques"))
    builder.ExportOutput(monitor.GetOutputPort("worst_case"), "safety_worst_case")
    return monitor


def AddVisualizer(builder, exo, sensors, contacts, meshcat):
    """Meshcat: the robot, every sole contact's force and the centres of
    pressure, recorded into the replay with the robot. Returns the
    MeshcatVisualizer."""
    from pydrake.geometry import MeshcatVisualizer
    from pydrake.multibody.meshcat import ContactVisualizer

    from exo_drake.machine.visualization import AddCopMarkers

    visualizer = MeshcatVisualizer.AddToBuilder(builder, exo.scene_graph, meshcat)
    ContactVisualizer.AddToBuilder(builder, exo.plant, meshcat)
    AddCopMarkers(
        builder,
        meshcat,
        {
            "human_cop_W": sensors.cop_estimate,
            "foot_contact_forces_W": contacts.contact_forces,
            "foot_cops_W": contacts.foot_cops,
        },
    )
    return visualizer
