"""The description-against-model checks of exo_drake.machine.machine.

check_model reads each item the description names from the finalized
model and returns (the Machine's fields, [problem, ...]); each problem is
one line that names the item (the key in the description, the body or
joint in the model) and what is wrong with it. The bodies' and joints' own
checks (masses and frame links, damping, limits standing, the hip frame's
place) are exo_drake.machine.body_checks.
"""

import numpy as np
from pydrake.geometry import Box, Sphere
from pydrake.math import RigidTransform

from exo_drake.machine.body_checks import (
    check_bodies,
    check_standing_limits,
    declared_masses,
    hip_frame_from_hip_joints,
    joint_damping,
)
from exo_drake.machine.description import resolve_description_path
from exo_drake.machine.feet import SOLE_TOLERANCE, Foot, FootSole

__all__ = ["check_model", "standing_positions", "foot_contact_points"]


def check_model(description, plant, scene_graph, instance):
    problems = []
    joints = description.joints()
    interface, hip = _check_interface(description, plant, instance, problems)
    _check_joints(description, plant, instance, problems)
    actuated, effort = _check_actuators(description, plant, instance, problems)
    declared = declared_masses(_model_path(description))
    masses, frames = check_bodies(plant, instance, declared, problems)
    feet = _check_feet(description, plant, scene_graph, instance, problems)
    payload = description.payload
    if payload.frame and not plant.HasFrameNamed(payload.frame, instance):
        problems.append(f"payload.frame: no frame {payload.frame!r} in the model")
    if len(joints) > 12:
        problems.append(
            f"legs[].joints: {len(joints)} leg joints; the Shared-Body "
            "Controller's statics take at most twelve (six per leg)"
        )
    hip_joints, hip_offset = (), np.full(3, np.nan)
    if not problems:
        _check_chains(description, plant, instance, hip, problems)
        check_standing_limits(description, plant, instance, problems)
    if not problems:
        context = _check_standing(description, plant, feet, interface, hip, problems)
        hip_joints, hip_offset = hip_frame_from_hip_joints(
            description, plant, context, hip
        )
    facts = dict(
        model_name=plant.GetModelInstanceName(instance),
        joints=tuple(joints),
        actuated=tuple(actuated),
        passive={
            j: float(s) for leg in description.legs for j, s in leg.passive.items()
        },
        effort_limits=_frozen(effort),
        interface_body=description.interface.body,
        sensor_joint=description.interface.sensor_joint,
        hip_frame=hip,
        feet=tuple(feet),
        payload_frame=payload.frame or hip,
        payload_offset=_frozen(payload.offset),
        payload_mass=float(payload.mass),
        masses=masses,
        frames=frames,
        joint_damping=joint_damping(plant, instance),
        hip_joints=tuple(hip_joints),
        hip_frame_from_hip_joints=_frozen(hip_offset),
    )
    return facts, problems


def _model_path(description):
    """The model file's path (a package URL resolved)."""
    kind, location = description.model_location()
    return resolve_description_path(location) if kind == "url" else location


def _check_chains(description, plant, instance, hip, problems):
    """Each leg's joints are the joints from the hip down to its foot."""
    for i, leg in enumerate(description.legs):
        body, chain = plant.GetBodyByName(leg.foot.body, instance), []
        while body.name() != hip and body.index() != plant.world_body().index():
            joint = next(
                plant.get_joint(j)
                for j in plant.GetJointIndices(instance)
                if plant.get_joint(j).child_body().index() == body.index()
            )
            if joint.num_velocities() == 1:
                chain.append(joint.name())
            body = joint.parent_body()
        if sorted(chain) != sorted(leg.joints):
            problems.append(
                f"legs[{i}].joints: {leg.joints} are not the joints from the hip "
                f"to {leg.foot.body!r} ({chain[::-1]})"
            )


def _frozen(values):
    array = np.array(values, float)
    array.setflags(write=False)
    return array


def _check_interface(description, plant, instance, problems):
    body_name = description.interface.body
    joint_name = description.interface.sensor_joint
    hip = None
    if not plant.HasBodyNamed(body_name, instance):
        problems.append(f"interface.body: no body {body_name!r} in the model")
    elif not plant.GetBodyByName(body_name, instance).is_floating_base_body():
        problems.append(
            f"interface.body: {body_name!r} is not the model's floating base "
            "(the operator holds it; nothing may join it to the world)"
        )
    if not plant.HasJointNamed(joint_name, instance):
        problems.append(f"interface.sensor_joint: no joint {joint_name!r} in the model")
        return body_name, hip
    joint = plant.GetJointByName(joint_name, instance)
    if joint.type_name() != "weld":
        problems.append(
            f"interface.sensor_joint: {joint_name!r} is a {joint.type_name()} "
            "joint; the F/T sensor is modelled as a weld's reaction"
        )
    if joint.parent_body().name() != body_name:
        problems.append(
            f"interface.sensor_joint: {joint_name!r} must join {body_name!r} "
            f"(parent) to the hip, its parent is {joint.parent_body().name()!r}"
        )
    child = joint.frame_on_child()
    if not child.GetFixedPoseInBodyFrame().IsExactlyIdentity():
        problems.append(
            f"interface.sensor_joint: {joint_name!r}'s child frame must be its "
            "child body's frame (the hip centre, where the wrench is read)"
        )
    hip = joint.child_body().name()
    return body_name, hip


def _check_joints(description, plant, instance, problems):
    named = set(description.joints())
    for name in description.joints():
        if not plant.HasJointNamed(name, instance):
            problems.append(f"legs[].joints: no joint {name!r} in the model")
        elif plant.GetJointByName(name, instance).num_velocities() != 1:
            problems.append(f"legs[].joints: {name!r} is not a one-degree joint")
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        if joint.num_velocities() == 0 or joint.name() in named:
            continue
        if joint.child_body().is_floating_base_body():
            continue
        problems.append(
            f"legs[].joints: the model's joint {joint.name()!r} is in no leg"
        )


def _check_actuators(description, plant, instance, problems):
    passive = {j for leg in description.legs for j in leg.passive}
    actuated, effort = [], []
    for index in plant.GetJointActuatorIndices(instance):
        actuator = plant.get_joint_actuator(index)
        name = actuator.joint().name()
        if name in passive:
            problems.append(
                f"legs[].passive: {name!r} is marked passive but the model "
                f"has an actuator on it ({actuator.name()!r})"
            )
            continue
        limit = description.effort_limits.get(name, actuator.effort_limit())
        if not np.isfinite(limit) or limit <= 0:
            problems.append(
                f"effort_limits.{name}: the effort limit must be finite and > 0"
                f" N m (the model gives {actuator.effort_limit()})"
            )
        actuated.append(name)
        effort.append(limit)
    for name in description.joints():
        if name not in actuated and name not in passive:
            if plant.HasJointNamed(name, instance):
                problems.append(
                    f"legs[].passive: {name!r} has no actuator in the model and "
                    "is not marked passive (give the operator's share, N m)"
                )
    for name in description.effort_limits:
        if name not in actuated:
            problems.append(f"effort_limits.{name}: not an actuated joint")
    return actuated, effort


def _check_feet(description, plant, scene_graph, instance, problems):
    feet = []
    for i, leg in enumerate(description.legs):
        key, spec = f"legs[{i}].foot", leg.foot
        if not plant.HasBodyNamed(spec.body, instance):
            problems.append(f"{key}.body: no body {spec.body!r} in the model")
            continue
        body = plant.GetBodyByName(spec.body, instance)
        unsupported = []
        points = foot_contact_points(plant, scene_graph, body, unsupported)
        if unsupported:
            problems.append(
                f"{key}.body: {spec.body!r} has collision shapes the sole is not "
                f"read from (spheres and boxes are): {', '.join(unsupported)}; "
                "give the sole contacts as spheres or boxes"
            )
            continue
        centre = np.asarray(spec.sole_position, float)
        if len(points) == 0:
            problems.append(f"{key}.body: {spec.body!r} has no collision geometry")
            continue
        sole = _sole(spec, points, centre, key, problems)
        if sole is None:
            continue
        fsr = np.array([[x, y, 0.0] for x, y in spec.fsr_points]) + centre
        outside = [
            p
            for p in spec.fsr_points
            if abs(p[0]) > sole.half_length or abs(p[1]) > sole.half_width
        ]
        if outside:
            problems.append(f"{key}.fsr_points: {outside} lie outside the sole")
        feet.append(
            Foot(
                leg.side,
                spec.body,
                _frozen(centre),
                sole,
                spec.sole.source,
                _frozen(fsr),
                _frozen(points),
                foot_friction(plant, scene_graph, body),
            )
        )
    if len(feet) == 2:
        if feet[0].sole != feet[1].sole:
            problems.append(
                "legs[1].foot.sole: the right sole must equal the left "
                f"({feet[1].sole} vs {feet[0].sole}): the controller's contact "
                "model has one sole rectangle"
            )
        if len(feet[0].fsr_points_F) != len(feet[1].fsr_points_F):
            problems.append("legs[1].foot.fsr_points: both insoles need as many")
    return feet


def _sole(spec, points, centre, key, problems):
    """The FootSole, from the description or the contact points."""
    offsets = points - centre
    low = offsets[:, 2].min()
    if abs(low) > SOLE_TOLERANCE:
        problems.append(
            f"{key}.sole_position: the sole plane is {low:+.4f} m from the "
            f"lowest contact point of {spec.body!r} (z along the foot frame)"
        )
        return None
    reach = np.abs(offsets[:, :2]).max(axis=0)
    if spec.sole.source == "collision" and np.any(reach <= SOLE_TOLERANCE):
        problems.append(
            f"{key}.sole: the contact points of {spec.body!r} span no rectangle "
            f"about the sole centre (half extents {reach.round(4).tolist()} m)"
        )
        return None
    if spec.sole.source == "collision":
        # The rectangle about the sole centre that reaches the farthest
        # contact: checked below against the contacts' span on each side.
        sole = FootSole(*reach)
    else:
        sole = FootSole(spec.sole.half_length, spec.sole.half_width)
    lo, hi = offsets[:, :2].min(axis=0), offsets[:, :2].max(axis=0)
    corners = sole.corners_F()[:, :2]
    if np.any(corners < lo - SOLE_TOLERANCE) or np.any(corners > hi + SOLE_TOLERANCE):
        problems.append(
            f"{key}.sole: the rectangle {2 * sole.half_length:.3f} x "
            f"{2 * sole.half_width:.3f} m reaches outside the foot's contact "
            f"points ({lo.round(3).tolist()} to {hi.round(3).tolist()} m about "
            "the sole centre): the controller would count on support the foot "
            "does not have"
            + (
                " (from the collision geometry: put sole_position at the "
                "contacts' centre)"
                if spec.sole.source == "collision"
                else ""
            )
        )
    return sole


def standing_positions(plant, standing, knee_bend, context, interface, feet):
    """Positions of the standing rule (a StandingDescription: angles + bend
    x knee_bend) with both soles on z = 0 (the first foot's sole frame at
    height 0), the interface body level at x = y = 0."""
    for joint in set(standing.bend) | set(standing.angles):
        angle = (
            standing.angles.get(joint, 0.0) + standing.bend.get(joint, 0.0) * knee_bend
        )
        plant.GetJointByName(joint).set_angle(context, angle)
    body = plant.GetBodyByName(interface)
    plant.SetFreeBodyPose(context, body, RigidTransform())
    foot = feet[0]
    X_WF = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(foot.body))
    height = -X_WF.multiply(foot.sole_position)[2]
    plant.SetFreeBodyPose(context, body, RigidTransform([0.0, 0.0, height]))
    return plant.GetPositions(context)


def _angle_deg(R):
    """The rotation angle of a rotation matrix, deg."""
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))))


def _check_standing(description, plant, feet, interface, hip, problems):
    """Appends what is wrong with the standing rule's pose; returns the
    plant context at it."""
    context = plant.CreateDefaultContext()
    standing = description.standing
    standing_positions(plant, standing, standing.knee_bend, context, interface, feet)
    heights = []
    if hip is not None:
        R_WH = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(hip))
        angle = _angle_deg(R_WH.rotation().matrix())
        if angle > 0.1:
            problems.append(
                f"interface.sensor_joint: the hip frame ({hip!r}) is turned "
                f"{angle:.1f} deg from the world's standing (the backpack axes "
                "need x forward, z up: rotate the frame in the model)"
            )
    for foot in feet:
        X_WF = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(foot.body))
        z_axis = X_WF.rotation().matrix()[:, 2]
        tilt = np.degrees(np.arccos(np.clip(z_axis[2], -1.0, 1.0)))
        if tilt > 0.1:
            problems.append(
                f"standing.bend: the {foot.side} sole is tilted {tilt:.2f} deg "
                f"from level at knee bend {standing.knee_bend} rad"
            )
        elif _angle_deg(X_WF.rotation().matrix()) > 0.1:
            problems.append(
                f"legs[].foot.body: {foot.body!r}'s frame does not point x "
                "forward standing (its sole rectangle is along its x)"
            )
        heights.append(X_WF.multiply(foot.sole_position)[2])
    if abs(heights[0] - heights[1]) > SOLE_TOLERANCE:
        problems.append(
            "standing.bend: the soles are at different heights "
            f"({heights[0]:.4f}, {heights[1]:.4f} m) standing"
        )
    return context


def foot_friction(plant, scene_graph, body):
    """The smallest static friction coefficient of `body`'s collision
    shapes (Drake's coulomb_friction property; nan when none states one)."""
    inspector = scene_graph.model_inspector()
    values = []
    for geometry in plant.GetCollisionGeometriesForBody(body):
        props = inspector.GetProximityProperties(geometry)
        if props is not None and props.HasProperty("material", "coulomb_friction"):
            friction = props.GetProperty("material", "coulomb_friction")
            values.append(friction.static_friction())
    return float(min(values)) if values else float("nan")


def foot_contact_points(plant, scene_graph, body, unsupported=None):
    """(k, 3) where each collision shape of `body` touches a plane below it,
    in the body frame: a sphere's bottom, a box's bottom corners (each box
    corner, for a rotated box, below its centre). Other shapes' names go to
    `unsupported` (a list) and add no point."""
    inspector = scene_graph.model_inspector()
    points = []
    for geometry in plant.GetCollisionGeometriesForBody(body):
        X_BG = inspector.GetPoseInFrame(geometry)
        shape = inspector.GetShape(geometry)
        if isinstance(shape, Sphere):
            p = X_BG.translation().copy()
            p[2] -= shape.radius()
            points.append(p)
        elif isinstance(shape, Box):
            half = np.array([shape.width(), shape.depth(), shape.height()]) / 2
            corners = [
                X_BG.multiply(half * np.array([sx, sy, sz]))
                for sx in (-1, 1)
                for sy in (-1, 1)
                for sz in (-1, 1)
            ]
            centre_z = X_BG.translation()[2]
            points += [c for c in corners if c[2] < centre_z]
        elif unsupported is not None:
            unsupported.append(
                f"{inspector.GetName(geometry)} ({type(shape).__name__})"
            )
    return np.array(points).reshape(-1, 3)
