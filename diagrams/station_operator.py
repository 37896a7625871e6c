"""The station's operator: the schedule, the backpack's spring, the probe,
the weight and straps on the feet, the push (MakeExoStation's AddOperator).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import ExternallyAppliedSpatialForceMultiplexer
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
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

__all__ = ["OperatorParts", "AddOperator"]


@dataclass(frozen=True)
class OperatorParts:
    """AddOperator's systems and ports."""

    schedule: OperatorSchedule
    pose_error: BackpackPoseError
    spring: HumanSpring  # the backpack's 6 axes
    to_generalized_force: BackpackWrenchToGeneralizedForce
    foot_loads: OperatorFootLoads
    probe: object  # MultisineProbe, or None
    push: object  # ExternalPush, or None
    # The builder's exported input of a force added to the operator's (with
    # wrench_perturbation), or None; the exported pose error output.
    wrench_perturbation_index: object
    pose_error_index: object


def AddOperator(
    builder, exo, scenario, *, standing_positions, wrench_perturbation=False
):
    """The operator, about the machine's `standing_positions` (q0): the
    schedule of the pelvis reference and the feet's loads, the backpack's
    spring (scenario.human) between the reference and
    the machine, the probe's force added to the spring's (scenario.probe),
    the weight and straps on the feet (scenario.operator), the push
    (scenario.push). With `wrench_perturbation`, an exported input
    `operator_wrench_perturbation_H` (hip frame, [N m x3; N x3]) added to
    the spring's force: where the linearization opens the human loop."""
    plant = exo.plant
    base = exo.base_joint()
    nx, nv = plant.num_multibody_states(), plant.num_velocities()
    start = base.position_start()
    standing_pose = standing_positions[start : start + 7]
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
    operator_wrench, probe = _add_probe(builder, scenario.probe, spring)
    perturbation = None
    if wrench_perturbation:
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
    feet, push = _add_foot_loads(builder, exo, scenario, schedule, standing_positions)
    return OperatorParts(
        schedule,
        error,
        spring,
        wrench,
        feet,
        probe,
        push,
        perturbation,
        pose_error_index,
    )


def _add_probe(builder, probe_config, spring):
    """(the operator's force output, the MultisineProbe or None): the
    spring's force, plus the probe's when scenario.probe names an axis."""
    operator_wrench = spring.get_human_force_output_port()
    if not probe_config.axis:
        return operator_wrench, None
    probe = builder.AddNamedSystem("probe", MultisineProbe(probe_config))
    total = builder.AddNamedSystem("probe_adder", Adder(2, 6))
    builder.Connect(operator_wrench, total.GetInputPort("u0"))
    builder.Connect(probe.GetOutputPort("probe_wrench_H"), total.GetInputPort("u1"))
    builder.ExportOutput(probe.GetOutputPort("probe_wrench_H"), "probe_wrench_H")
    return total.GetOutputPort("sum"), probe


def _sole_centre(plant, context, foot):
    X_WF = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(foot.body))
    return X_WF.multiply(foot.sole_position)


def _add_foot_loads(builder, exo, scenario, schedule, standing_positions):
    """(OperatorFootLoads, ExternalPush or None): the operator's weight and
    straps on the feet (about the sole centres standing), and the
    scenario's push, into the plant."""
    plant, machine = exo.plant, exo.machine
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, standing_positions)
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
    for name in ("foot_weight_shares", "foot_cop_offsets", "swing_heights"):
        builder.Connect(schedule.GetOutputPort(name), feet.GetInputPort(name))
    builder.Connect(
        schedule.GetOutputPort("foot_advances"), feet.GetInputPort("foot_advances")
    )
    builder.Connect(plant.get_body_poses_output_port(), feet.GetInputPort("body_poses"))
    builder.Connect(
        plant.get_body_spatial_velocities_output_port(),
        feet.GetInputPort("body_spatial_velocities"),
    )
    spatial_forces = feet.GetOutputPort("spatial_forces")
    builder.ExportOutput(
        feet.GetOutputPort("operator_foot_forces_W"), "operator_foot_forces_W"
    )
    pusher = None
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
    return feet, pusher
