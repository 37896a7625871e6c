"""Writes models/exo_r10.urdf, a lower-body exoskeleton exported as ROS does.

Run `python models/make_exo_r10_urdf.py` after changing a dimension or
mass. A third machine, unlike exo_p5 (make_exo_sdf.py) and exo_s8
(make_exo_urdf.py), and written the way a ROS/xacro export is:

- the root `base_link` floats: the operator's side of the backpack's 6-axis
  F/T sensor; the fixed joint `ft_sensor_joint` welds it to `pelvis_link`,
  whose frame is the hip centre (x forward, y left, z up standing), and its
  reaction is the F/T reading;
- per leg, torso down: hip abduction/adduction (x), hip flexion/extension
  (y), knee (y), ankle flexion (y), all actuated, each through a
  `<transmission>` (SimpleTransmission, joint, actuator, mechanicalReduction:
  Drake's URDF parser makes one JointActuator of each, its effort limit the
  joint's `<limit effort>`), and ankle inversion/eversion (x), passive (no
  transmission: the operator's share is in models/exo_r10.yaml);
- frame links without `<inertial>` on fixed joints (a sole, toe and heel
  frame per foot, a camera and its optical frame on the pelvis): massless
  bodies welded to a body with mass, which Drake accepts;
- joint damping in `<dynamics damping>`; no meshes: boxes to look at,
  collision spheres at the soles (the contact points, with Drake's
  friction properties).
Each link's frame is its parent joint's frame. Knee positive bends the
knee; standing with hip_fe = -b/2, knee = b, ankle_fe = -b/2 keeps the foot
flat.

Where each number comes from:

Anthropometry: a 1.80 m operator (Winter, "Biomechanics and Motor Control
of Human Movement", 4th ed., Fig. 4.1: thigh 0.245 H, shank 0.246 H, ankle
height 0.039 H, foot length 0.152 H, foot breadth 0.055 H), rounded to the
millimetre. The hip joint centres 0.36 of the inter-ASIS breadth either
side of the midline (Bell, Pedersen and Brand, J. Biomech. 23(6), 1990),
with an inter-ASIS breadth of 0.25 m (assumed, 0.22-0.28 m for adult men):
0.09 m. The ankle 0.29 of the foot length from the heel (assumed, 0.25-0.33),
so the sole centre is 0.058 m forward of the ankle. The hip joints 0.12 m
below the interface (assumed, 0.08-0.15 m: the backpack's F/T plate sits at
the operator's lumbar level).

Masses: assumed, of the order of published totals of powered lower-body
exoskeletons (Ekso GT ~23 kg, HULC ~24 kg, Indego ~12 kg; this one larger
for the larger operator, 20-35 kg plausible): 28.7 kg, of which the
pelvis/backpack is 12 kg (batteries, electronics; its centre of mass
behind and above the hip centre, not calibrated) and the F/T plate 0.3 kg.
Inertias: uniform boxes of the visual size.

Effort limits: assumed, of the order of the published peak joint torques of
powered lower-limb exoskeletons for a heavier operator (hip flexion 180,
knee 180, ankle flexion 110, hip abduction 90 N m; 0.7-1.3 times these
plausible). Joint ranges: assumed, the human range of motion less a margin.
Damping: 0.8 N m s/rad at the actuated joints (harmonic-drive friction,
assumed, 0.2-2), 0.3 at the passive ankle inversion (a bearing, assumed,
0.1-1). Foot/ground friction 0.8 (rubber sole on a floor, assumed 0.6-1.0).

mechanicalReduction: 1. The `<limit effort>` is the joint-side torque, the
gearbox's ratio folded in; MultibodyPlant supports no other reduction (it
warns and ignores one) and the actuators' own dynamics are eta(s) of the
scenario (exo_drake.machine.actuator).
"""

import math
from pathlib import Path

HEIGHT = 1.80  # m, operator


def _mm(x):
    return round(x, 3)


THIGH = _mm(0.245 * HEIGHT)  # hip to knee
SHANK = _mm(0.246 * HEIGHT)  # knee to ankle
ANKLE_HEIGHT = _mm(0.039 * HEIGHT)  # ankle axes above the sole
FOOT_LENGTH = _mm(0.152 * HEIGHT)
FOOT_BREADTH = _mm(0.055 * HEIGHT)
HIP_HALF_WIDTH = _mm(0.36 * 0.25)  # hip joints at y = +-this (Bell et al.)
HIP_DROP = 0.12  # hip joints below the interface
SOLE = dict(
    half_length=_mm(0.5 * FOOT_LENGTH),
    half_width=_mm(0.5 * FOOT_BREADTH),
    centre_x=_mm(0.5 * FOOT_LENGTH - 0.29 * FOOT_LENGTH),
)
MU = 0.8  # foot/ground friction
CONTACT_RADIUS = 0.012  # m, sole spheres
ACTUATED_DAMPING = 0.8  # N m s / rad
PASSIVE_DAMPING = 0.3  # N m s / rad
VELOCITY_LIMIT = 6.0  # rad/s, ROS's required <limit velocity> (assumed)

# name: mass (kg), centre of mass in the link frame (m), box size (m)
BASE = ("base_link", 0.3, (0.0, 0.0, 0.0), (0.06, 0.06, 0.03))
PELVIS = ("pelvis_link", 12.0, (-0.16, 0.0, 0.10), (0.28, 0.42, 0.48))
SEGMENTS = {
    "hip_aa_link": (0.9, (0.0, 0.0, 0.0), (0.09, 0.09, 0.09)),
    "thigh_link": (3.2, (0.0, 0.0, _mm(-0.43 * THIGH)), (0.09, 0.09, THIGH)),
    "shank_link": (2.4, (0.0, 0.0, _mm(-0.43 * SHANK)), (0.08, 0.08, SHANK)),
    "ankle_link": (0.4, (0.0, 0.0, 0.0), (0.06, 0.06, 0.06)),
    "foot_link": (
        1.3,
        (SOLE["centre_x"], 0.0, _mm(-0.5 * ANKLE_HEIGHT)),
        (FOOT_LENGTH, FOOT_BREADTH, ANKLE_HEIGHT),
    ),
}
# name, parent, child, axis, origin in parent (None: the hip), range (rad),
# effort limit (N m; None: passive, no transmission)
JOINTS = [
    ("hip_aa_joint", "pelvis_link", "hip_aa_link", "1 0 0", None, (-0.45, 0.45), 90.0),
    (
        "hip_fe_joint",
        "hip_aa_link",
        "thigh_link",
        "0 1 0",
        (0, 0, 0),
        (-2.1, 0.5),
        180.0,
    ),
    (
        "knee_joint",
        "thigh_link",
        "shank_link",
        "0 1 0",
        (0, 0, -THIGH),
        (0.0, 2.3),
        180.0,
    ),
    (
        "ankle_fe_joint",
        "shank_link",
        "ankle_link",
        "0 1 0",
        (0, 0, -SHANK),
        (-0.7, 0.6),
        110.0,
    ),
    (
        "ankle_inv_joint",
        "ankle_link",
        "foot_link",
        "1 0 0",
        (0, 0, 0),
        (-0.35, 0.35),
        None,
    ),
]
# Massless frame links of each foot: name, origin in the foot link (m).
FOOT_FRAMES = [
    ("sole_link", (SOLE["centre_x"], 0.0, -ANKLE_HEIGHT)),
    ("toe_link", (_mm(SOLE["centre_x"] + SOLE["half_length"]), 0.0, -ANKLE_HEIGHT)),
    ("heel_link", (_mm(SOLE["centre_x"] - SOLE["half_length"]), 0.0, -ANKLE_HEIGHT)),
]
# The camera on the pelvis's front, pitched down 0.3 rad (assumed), and its
# optical frame (z forward, x right: REP 103's camera convention).
HALF_PI = round(math.pi / 2, 4)
CAMERA = ("camera_link", "pelvis_link", (0.14, 0.0, 0.30), (0.0, 0.3, 0.0))
OPTICAL = ("camera_optical_frame", "camera_link", (0, 0, 0), (-HALF_PI, 0, -HALF_PI))


def _xyz(v):
    return " ".join(f"{x:g}" for x in v)


def _link(name, mass, com, box, extra=""):
    a, b, c = box
    ixx, iyy, izz = (mass * (q * q + r * r) / 12 for q, r in ((b, c), (a, c), (a, b)))
    return f"""  <link name="{name}">
    <inertial>
      <origin xyz="{_xyz(com)}" rpy="0 0 0"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>
    </inertial>
    <visual>
      <origin xyz="{_xyz(com)}" rpy="0 0 0"/>
      <geometry><box size="{_xyz(box)}"/></geometry>
    </visual>
{extra}  </link>
"""


def _frame(name, parent, origin, rpy=(0, 0, 0)):
    """A massless frame link: no <inertial>, on a fixed joint."""
    return f"""  <link name="{name}"/>
  <joint name="{name.removesuffix("_link")}_joint" type="fixed">
    <parent link="{parent}"/>
    <child link="{name}"/>
    <origin xyz="{_xyz(origin)}" rpy="{_xyz(rpy)}"/>
  </joint>
"""


def _sole_contacts(prefix):
    a, b, cx = SOLE["half_length"], SOLE["half_width"], SOLE["centre_x"]
    points = [(cx + sx * a, sy * b) for sx in (1, -1) for sy in (1, -1)]
    points += [(cx, b), (cx, -b)]  # mid-sides: six points per foot
    z = _mm(-ANKLE_HEIGHT + CONTACT_RADIUS)  # spheres touch the sole plane
    out = ""
    for i, (x, y) in enumerate(points):
        out += f"""    <collision name="{prefix}_sole_contact_{i}">
      <origin xyz="{_xyz((_mm(x), _mm(y), z))}" rpy="0 0 0"/>
      <geometry><sphere radius="{CONTACT_RADIUS}"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="{MU}"/>
        <drake:mu_static value="{MU}"/>
      </drake:proximity_properties>
    </collision>
"""
    return out


def _joint(name, parent, child, axis, origin, limits, effort):
    damping = PASSIVE_DAMPING if effort is None else ACTUATED_DAMPING
    # A passive joint still states ROS's required effort: 0 makes Drake's
    # parser skip any transmission on it (there is none).
    return f"""  <joint name="{name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{child}"/>
    <origin xyz="{_xyz(origin)}" rpy="0 0 0"/>
    <axis xyz="{axis}"/>
    <limit lower="{limits[0]}" upper="{limits[1]}" effort="{effort or 0}" \
velocity="{VELOCITY_LIMIT}"/>
    <dynamics damping="{damping}" friction="0"/>
  </joint>
"""


def _transmission(joint):
    interface = "<hardwareInterface>hardware_interface/EffortJointInterface"
    interface += "</hardwareInterface>"
    return f"""  <transmission name="{joint.removesuffix("_joint")}_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="{joint}">
      {interface}
    </joint>
    <actuator name="{joint.removesuffix("_joint")}_motor">
      {interface}
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
"""


def _leg(prefix, side):
    body, actuated = "", []
    for name, parent, child, axis, origin, limits, effort in JOINTS:
        if origin is None:
            origin = (0.0, side * HIP_HALF_WIDTH, -HIP_DROP)
        else:
            parent = f"{prefix}_{parent}"
        extra = _sole_contacts(prefix) if child == "foot_link" else ""
        name, link = f"{prefix}_{name}", f"{prefix}_{child}"
        body += _link(link, *SEGMENTS[child], extra)
        body += _joint(name, parent, link, axis, origin, limits, effort)
        if effort is not None:
            actuated.append(name)
    for frame, origin in FOOT_FRAMES:
        body += _frame(f"{prefix}_{frame}", f"{prefix}_foot_link", origin)
    return body, actuated


def make_urdf():
    body = _link(*BASE) + _link(*PELVIS)
    body += """  <joint name="ft_sensor_joint" type="fixed">
    <!-- The backpack's 6-axis F/T sensor: this weld's reaction force. -->
    <parent link="base_link"/>
    <child link="pelvis_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
"""
    body += _frame(*CAMERA[:3], CAMERA[3]) + _frame(*OPTICAL)
    actuated = []
    for prefix, side in (("l", 1.0), ("r", -1.0)):
        leg, names = _leg(prefix, side)
        body += leg
        actuated += names
    body += "".join(_transmission(name) for name in actuated)
    return (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by models/make_exo_r10_urdf.py: edit that, not this. -->\n"
        '<robot name="exo_r10" xmlns:drake="http://drake.mit.edu">\n'
        + body
        + "</robot>\n"
    )


if __name__ == "__main__":
    path = Path(__file__).with_name("exo_r10.urdf")
    path.write_text(make_urdf())
    print(path)
