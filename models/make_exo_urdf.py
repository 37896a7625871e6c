"""Writes models/exo_s8.urdf, a generic lower-body powered exoskeleton.

Run `python models/make_exo_urdf.py` after changing a dimension or mass.
A second machine, structurally different from exo_p5 (make_exo_sdf.py):
URDF, no passive joints, and no name shared with exo_p5.

Frames: the pelvis (backpack/hip frame) has x forward, y left, z up, its
origin at the operator interface. The root link `torso_interface` is the
operator's side of the force/torque sensor; the fixed joint
`hip_ft_sensor` welds it to the pelvis, and its reaction is the F/T
reading. Per leg, torso down: hip abduction (x), hip flexion (y), knee (y),
ankle (y): 8 joints, all actuated. Each link's frame is its parent joint's
frame. Knee positive bends the knee; standing with hip_flex = -b/2,
knee = b, ankle = -b/2 keeps the foot flat.

Anthropometry: a 1.65 m operator (Winter, "Biomechanics and Motor Control
of Human Movement", segment lengths as fractions of the height H: thigh
0.245 H, shank 0.246 H, ankle height 0.039 H, foot length 0.152 H, foot
breadth 0.055 H), rounded to the millimetre. The legs stand under the
operator's hip joint centres, 0.105 H apart (about 55 % of Winter's hip
width 0.191 H, which is the pelvis's outer breadth; assumed): a narrower
stance than the pelvis, as people stand. The sole
rectangle is the foot's length and breadth, its centre 0.05 m forward of
the ankle (assumed). The hip joints are 0.10 m below the interface
(assumed).

Masses: assumed, of the order of published totals of powered lower-body
exoskeletons (Ekso GT ~23 kg, HULC ~24 kg, Indego ~12 kg): about 22.6 kg,
of which the backpack/hip frame is 10 kg with its centre of mass behind
and above the interface (not calibrated). Inertias: uniform boxes.

Effort limits: assumed, of the order of the published peak joint torques
of powered lower-limb exoskeletons (hip flexion 150, knee 150, ankle 100,
hip abduction 80 N m). Joint ranges as exo_p5. Damping 0.5 N m s/rad
(transmission friction, assumed). Foot/ground friction 0.8 (rubber sole).
"""

from pathlib import Path

HEIGHT = 1.65  # m, operator


def _mm(x):
    return round(x, 3)


THIGH = _mm(0.245 * HEIGHT)  # hip to knee
SHANK = _mm(0.246 * HEIGHT)  # knee to ankle
ANKLE_HEIGHT = _mm(0.039 * HEIGHT)  # ankle axis above the sole
HIP_HALF_WIDTH = _mm(0.5 * 0.105 * HEIGHT)  # hip joints at y = +-this
HIP_DROP = 0.10  # hip joints below the interface
SOLE = dict(
    half_length=_mm(0.5 * 0.152 * HEIGHT),
    half_width=_mm(0.5 * 0.055 * HEIGHT),
    centre_x=0.05,
)
MU = 0.8  # foot/ground friction
CONTACT_RADIUS = 0.01  # m, sole spheres
JOINT_DAMPING = 0.5  # N m s / rad

# name: mass (kg), centre of mass in the link frame (m), box size (m)
INTERFACE = ("torso_interface", 0.2, (0.0, 0.0, 0.0), (0.05, 0.05, 0.05))
PELVIS = ("pelvis", 10.0, (-0.15, 0.0, 0.10), (0.25, 0.40, 0.45))
SEGMENTS = {
    "hip_abd_link": (0.5, (0.0, 0.0, 0.0), (0.08, 0.08, 0.08)),
    "thigh": (2.6, (0.0, 0.0, _mm(-0.43 * THIGH)), (0.08, 0.08, THIGH)),
    "shank": (2.0, (0.0, 0.0, _mm(-0.43 * SHANK)), (0.07, 0.07, SHANK)),
    "foot": (
        1.1,
        (SOLE["centre_x"], 0.0, _mm(-0.5 * ANKLE_HEIGHT)),
        (2 * SOLE["half_length"], 2 * SOLE["half_width"], ANKLE_HEIGHT),
    ),
}
# name, parent, child, axis, origin in parent (None: the hip), range (rad),
# effort limit (N m)
JOINTS = [
    ("hip_abd", "pelvis", "hip_abd_link", "1 0 0", None, (-0.4, 0.4), 80.0),
    ("hip_flex", "hip_abd_link", "thigh", "0 1 0", (0, 0, 0), (-2.0, 0.6), 150.0),
    ("knee", "thigh", "shank", "0 1 0", (0, 0, -THIGH), (0.0, 2.3), 150.0),
    ("ankle", "shank", "foot", "0 1 0", (0, 0, -SHANK), (-0.8, 0.8), 100.0),
]


def _xyz(v):
    return " ".join(f"{x:g}" for x in v)


def _link(name, mass, com, box, extra=""):
    a, b, c = box
    ixx, iyy, izz = (mass * (q * q + r * r) / 12 for q, r in ((b, c), (a, c), (a, b)))
    return f"""  <link name="{name}">
    <inertial>
      <origin xyz="{_xyz(com)}"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx:.6g}" iyy="{iyy:.6g}" izz="{izz:.6g}" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="{_xyz(com)}"/>
      <geometry><box size="{_xyz(box)}"/></geometry>
    </visual>
{extra}  </link>
"""


def _sole_contacts(prefix):
    a, b, cx = SOLE["half_length"], SOLE["half_width"], SOLE["centre_x"]
    points = [(cx + sx * a, sy * b) for sx in (1, -1) for sy in (1, -1)]
    points += [(cx, b), (cx, -b)]  # mid-sides: six points per foot
    z = _mm(-ANKLE_HEIGHT + CONTACT_RADIUS)  # spheres touch the sole plane
    out = ""
    for i, (x, y) in enumerate(points):
        out += f"""    <collision name="{prefix}_sole_{i}">
      <origin xyz="{_xyz((_mm(x), _mm(y), z))}"/>
      <geometry><sphere radius="{CONTACT_RADIUS}"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="{MU}"/>
        <drake:mu_static value="{MU}"/>
      </drake:proximity_properties>
    </collision>
"""
    return out


def _joint(name, parent, child, axis, origin, limits, effort):
    return f"""  <joint name="{name}" type="revolute">
    <parent link="{parent}"/>
    <child link="{child}"/>
    <origin xyz="{_xyz(origin)}"/>
    <axis xyz="{axis}"/>
    <limit lower="{limits[0]}" upper="{limits[1]}" effort="{effort}"/>
    <dynamics damping="{JOINT_DAMPING}"/>
  </joint>
"""


def _transmission(joint):
    # Drake makes one JointActuator per SimpleTransmission, named as the
    # actuator, its effort limit the joint's <limit effort>.
    return f"""  <transmission name="{joint}_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="{joint}"/>
    <actuator name="{joint}"/>
  </transmission>
"""


def _leg(prefix, side):
    body, names = "", []
    for name, parent, child, axis, origin, limits, effort in JOINTS:
        if origin is None:
            origin = (0.0, side * HIP_HALF_WIDTH, -HIP_DROP)
        else:
            parent = f"{prefix}_{parent}"
        extra = _sole_contacts(prefix) if child == "foot" else ""
        name, link = f"{prefix}_{name}", f"{prefix}_{child}"
        body += _link(link, *SEGMENTS[child], extra)
        body += _joint(name, parent, link, axis, origin, limits, effort)
        names.append(name)
    return body, names


def make_urdf():
    body = _link(*INTERFACE) + _link(*PELVIS)
    body += """  <joint name="hip_ft_sensor" type="fixed">
    <!-- Read the 6-axis F/T sensor as this weld's reaction force. -->
    <parent link="torso_interface"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0"/>
  </joint>
"""
    actuated = []
    for prefix, side in (("l", 1.0), ("r", -1.0)):
        leg, names = _leg(prefix, side)
        body += leg
        actuated += names
    body += "".join(_transmission(name) for name in actuated)
    return (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by models/make_exo_urdf.py: edit that, not this. -->\n"
        '<robot name="exo_s8" xmlns:drake="http://drake.mit.edu">\n'
        + body
        + "</robot>\n"
    )


if __name__ == "__main__":
    path = Path(__file__).with_name("exo_s8.urdf")
    path.write_text(make_urdf())
    print(path)
