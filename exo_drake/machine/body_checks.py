"""Bodies and joints of a machine's model, for exo_drake.machine.machine_checks:
masses and frame links, joint damping, the standing pose against the joint
limits, and where the hip frame sits relative to the hip joints.

A ROS export carries frame links: a sole, toe or camera frame as a link
without `<inertial>` on a fixed joint. Drake parses such a link as a
massless body, fine welded to a body with mass (the composite has the
inertia); on a moving joint a massless body makes the mass matrix singular.
Drake also replaces an `<inertial>` of zero or negative mass by its default
(1 kg, with a warning), so the declared mass is read from the file itself.
"""

import math
import xml.etree.ElementTree as ET

import numpy as np

__all__ = [
    "declared_masses",
    "check_bodies",
    "joint_damping",
    "check_standing_limits",
    "hip_frame_from_hip_joints",
]


def declared_masses(path):
    """{link name: the mass its <inertial> states (kg; nan if unreadable),
    or None without one} of a URDF (`<mass value=...>`) or SDF (`<mass>`
    text) file; {} for a file that is not XML."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError):
        return {}  # the parse's own error names it
    masses = {}
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            masses[link.get("name")] = None
            continue
        mass = inertial.find("mass")
        text = None if mass is None else mass.get("value", mass.text)
        try:
            masses[link.get("name")] = float(text)
        except (TypeError, ValueError):
            masses[link.get("name")] = math.nan
    return masses


def _inbound_joint(plant, instance, body):
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        if joint.child_body().index() == body.index():
            return joint
    return None


def _weld_anchor(plant, instance, body):
    """(the body with mass `body` is welded to through fixed joints, or
    None; the first moving joint met on the way, or None)."""
    while True:
        joint = _inbound_joint(plant, instance, body)
        if joint is None:
            return None, None
        if joint.type_name() != "weld":
            return None, joint
        body = joint.parent_body()
        if body.default_mass() > 0:
            return body, None


def check_bodies(plant, instance, declared, problems):
    """(masses {body: kg}, frames {massless body: the body with mass it is
    welded to}); appends a line per link of a non-positive declared mass,
    per massless body not welded to a body with mass, and per body of mass
    without a positive definite rotational inertia."""
    masses, frames = {}, {}
    for index in plant.GetBodyIndices(instance):
        body = plant.get_body(index)
        name, mass = body.name(), body.default_mass()
        stated = declared.get(name)
        if stated is not None and not stated > 0:
            problems.append(
                f"model: link {name!r} has an <inertial> of mass {stated} kg: it "
                "must be > 0 (a frame link has no <inertial>)"
            )
            continue
        if mass > 0:
            inertia = body.default_rotational_inertia().CopyToFullMatrix3()
            if not np.all(np.linalg.eigvalsh(inertia) > 0):
                problems.append(
                    f"model: body {name!r} has no inertia (mass {mass} kg, "
                    "rotational inertia not positive definite)"
                )
            masses[name] = float(mass)
            continue
        anchor, joint = _weld_anchor(plant, instance, body)
        if anchor is not None:
            frames[name] = anchor.name()
            continue
        how = (
            f"moves on the {joint.type_name()} joint {joint.name()!r}"
            if joint is not None
            else "is welded to no body with mass"
        )
        problems.append(
            f"model: body {name!r} has no inertia (mass {mass} kg) and {how}: "
            "a massless body is a frame only welded (a fixed joint) to a body "
            "with mass"
        )
    return masses, frames


def joint_damping(plant, instance):
    """{joint: damping} of every one-degree joint, N m s/rad (N s/m if
    prismatic): the model's `<dynamics damping>`. The floating base's joint
    is the operator's, not the machine's, and is left out."""
    damping = {}
    for index in plant.GetJointIndices(instance):
        joint = plant.get_joint(index)
        if joint.num_velocities() == 1:
            damping[joint.name()] = float(joint.default_damping_vector()[0])
    return damping


def check_standing_limits(description, plant, instance, problems):
    """Appends a line per leg joint whose standing angle (the description's
    rule at its knee bend; joints it names not at 0) is outside the joint's
    position limits: the plant would start against its limit stop."""
    standing = description.standing
    for name in description.joints():
        angle = (
            standing.angles.get(name, 0.0)
            + standing.bend.get(name, 0.0) * standing.knee_bend
        )
        joint = plant.GetJointByName(name, instance)
        low = float(joint.position_lower_limits()[0])
        high = float(joint.position_upper_limits()[0])
        if not low <= angle <= high:
            problems.append(
                f"standing: {name!r} stands at {angle:.4g} rad, outside its "
                f"limits [{low:g}, {high:g}] rad (standing rule at knee bend "
                f"{standing.knee_bend} rad)"
            )


def _hip_joints(description):
    """Each leg's hip flexion joint: the first joint the standing rule bends
    (the sagittal chain torso down), else the leg's first joint."""
    bend = description.standing.bend
    return tuple(
        next((j for j in leg.joints if bend.get(j, 0.0)), leg.joints[0])
        for leg in description.legs
    )


def hip_frame_from_hip_joints(description, plant, context, hip):
    """(hip joints, p): the hip frame's origin (the sensor weld's child
    frame: the backpack wrench's and the amplification task's frame) from
    the midpoint of the two hip flexion joints' origins, in the hip frame,
    m, at the standing positions in `context`."""
    joints = _hip_joints(description)
    origins = [
        plant.GetJointByName(j).frame_on_child().CalcPoseInWorld(context).translation()
        for j in joints
    ]
    X_WH = plant.GetBodyByName(hip).body_frame().CalcPoseInWorld(context)
    p_W = X_WH.translation() - 0.5 * (origins[0] + origins[1])
    return joints, X_WH.rotation().inverse().multiply(p_W)
