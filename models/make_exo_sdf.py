"""Writes models/exo_p5.sdf, a Sagittarius-P5-like lower-body exoskeleton.

Run `python models/make_exo_sdf.py` after changing a dimension or mass; a
test checks that the committed SDF is what this script writes.

Frames: the hip (backpack) frame H has x forward, y left, z up, its origin
at the backpack interface. Per leg, from the torso (paper Sec. VI-A): hip
abduction/adduction (x), hip flexion/extension (y), hip internal/external
rotation (z, passive), knee flexion/extension (y), ankle flexion/extension
(y), ankle roll (x, passive): 12 joints, 8 actuated.

Anthropometry: a 1.75 m operator (Winter, "Biomechanics and Motor Control
of Human Movement": thigh 0.245 H, shank 0.246 H, ankle height 0.039 H,
hip width 0.191 H). Link masses: actuated aluminium linkages of a
Sagittarius-class exoskeleton (assumed). The backpack mass and the x of
its centre of mass are calibrated so that, standing with zero joint torque
(diagrams/vi_d1.yaml: 0.2 rad knee bend, 75 kg operator at even
weight), the backpack interface carries 300 N and 35 N m (paper Fig. 8.A):
two Newton steps on (mass, x) from the settled VI-D.1 simulation, Fz and
Ty being linear in them (tests/test_exoskeleton.py checks the result).
"""

from pathlib import Path

HEIGHT = 1.75  # m, operator
THIGH = round(0.245 * HEIGHT, 4)  # hip to knee
SHANK = round(0.246 * HEIGHT, 4)  # knee to ankle
ANKLE_HEIGHT = 0.07  # ankle axis above the sole
HIP_HALF_WIDTH = 0.10  # hip joints at y = +-0.10 m
HIP_DROP = 0.10  # hip joints below the backpack interface
MU = 0.8  # foot/ground friction (rubber sole on floor)

# Calibrated (see the module docstring): mass and the centre of mass's x.
BACKPACK = dict(mass=18.56, com=(-0.186, 0.0, 0.10), box=(0.25, 0.40, 0.45))
SEGMENTS = {
    # name: mass (kg), centre of mass in the link frame (m), box size (m)
    "hip_abduction_link": (1.0, (0.0, 0.0, 0.0), (0.08, 0.08, 0.08)),
    "hip_flexion_link": (1.0, (0.0, 0.0, 0.0), (0.08, 0.08, 0.08)),
    "thigh": (4.0, (0.0, 0.0, -0.43 * THIGH), (0.08, 0.08, THIGH)),
    "shank": (3.0, (0.0, 0.0, -0.43 * SHANK), (0.07, 0.07, SHANK)),
    "ankle_link": (0.5, (0.0, 0.0, 0.0), (0.06, 0.06, 0.06)),
    "foot": (1.5, (0.04, 0.0, -0.5 * ANKLE_HEIGHT), (0.26, 0.11, 0.02)),
}
SOLE = dict(half_length=0.13, half_width=0.055, centre_x=0.04)
#: Effort limits, N m (0: passive, no actuator). Ranges, rad.
JOINTS = [
    # name, parent, child, axis, origin in parent, (lower, upper), effort
    ("hip_abduction", "hip", "hip_abduction_link", (1, 0, 0), None, (-0.5, 0.5), 150.0),
    (
        "hip_flexion",
        "hip_abduction_link",
        "hip_flexion_link",
        (0, 1, 0),
        (0, 0, 0),
        (-2.0, 0.6),
        200.0,
    ),
    (
        "hip_rotation",
        "hip_flexion_link",
        "thigh",
        (0, 0, 1),
        (0, 0, 0),
        (-0.6, 0.6),
        0.0,
    ),
    ("knee", "thigh", "shank", (0, 1, 0), (0, 0, -THIGH), (0.0, 2.3), 200.0),
    (
        "ankle_flexion",
        "shank",
        "ankle_link",
        (0, 1, 0),
        (0, 0, -SHANK),
        (-0.8, 0.8),
        120.0,
    ),
    ("ankle_roll", "ankle_link", "foot", (1, 0, 0), (0, 0, 0), (-0.4, 0.4), 0.0),
]
JOINT_DAMPING = 0.5  # N m s / rad, transmission friction


def _inertia(mass, box):
    a, b, c = box
    return (
        mass * (b * b + c * c) / 12,
        mass * (a * a + c * c) / 12,
        mass * (a * a + b * b) / 12,
    )


def _link(name, mass, com, box, extra="", pose_relative_to=None):
    ixx, iyy, izz = _inertia(mass, box)
    x, y, z = com
    pose = (
        f'\n      <pose relative_to="{pose_relative_to}"/>' if pose_relative_to else ""
    )
    return f"""    <link name="{name}">{pose}
      <inertial>
        <pose>{x} {y} {z} 0 0 0</pose>
        <mass>{mass}</mass>
        <inertia>
          <ixx>{ixx:.6g}</ixx><iyy>{iyy:.6g}</iyy><izz>{izz:.6g}</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz>
        </inertia>
      </inertial>
      <visual name="{name}_visual">
        <pose>{x} {y} {z} 0 0 0</pose>
        <geometry><box><size>{box[0]} {box[1]} {box[2]}</size></box></geometry>
      </visual>
{extra}    </link>
"""


def _sole_contacts():
    a, b, cx = SOLE["half_length"], SOLE["half_width"], SOLE["centre_x"]
    points = [(cx + sx * a, sy * b) for sx in (1, -1) for sy in (1, -1)]
    points += [(cx, b), (cx, -b)]  # mid-sides: six points per foot
    out = ""
    for i, (x, y) in enumerate(points):
        z = -ANKLE_HEIGHT + 0.01
        out += f"""      <collision name="sole_{i}">
        <pose>{x:.4f} {y:.4f} {z:.4f} 0 0 0</pose>
        <geometry><sphere><radius>0.01</radius></sphere></geometry>
        <drake:proximity_properties>
          <drake:mu_dynamic>{MU}</drake:mu_dynamic>
          <drake:mu_static>{MU}</drake:mu_static>
        </drake:proximity_properties>
      </collision>
"""
    return out


def _joint(prefix, name, parent, child, axis, origin, limits, effort, side):
    parent = parent if parent == "hip" else f"{prefix}_{parent}"
    if origin is None:
        origin = (0.0, side * HIP_HALF_WIDTH, -HIP_DROP)
    x, y, z = origin
    return f"""    <joint name="{prefix}_{name}" type="revolute">
      <parent>{parent}</parent>
      <child>{prefix}_{child}</child>
      <pose relative_to="{parent}">{x} {y} {z} 0 0 0</pose>
      <axis>
        <xyz>{axis[0]} {axis[1]} {axis[2]}</xyz>
        <limit>
          <lower>{limits[0]}</lower>
          <upper>{limits[1]}</upper>
          <effort>{effort}</effort>
        </limit>
        <dynamics><damping>{JOINT_DAMPING}</damping></dynamics>
      </axis>
    </joint>
"""


INTERFACE = """    <link name="backpack_interface">
      <!-- The operator's side of the backpack force/torque sensor. -->
      <inertial>
        <mass>0.2</mass>
        <inertia>
          <ixx>1e-4</ixx><iyy>1e-4</iyy><izz>1e-4</izz>
          <ixy>0</ixy><ixz>0</ixz><iyz>0</iyz>
        </inertia>
      </inertial>
    </link>
    <joint name="backpack_sensor" type="fixed">
      <!-- Read the 6-axis F/T sensor as this weld's reaction force. -->
      <parent>backpack_interface</parent>
      <child>hip</child>
    </joint>
"""


def make_sdf():
    body = INTERFACE + _link("hip", BACKPACK["mass"], BACKPACK["com"], BACKPACK["box"])
    for prefix, side in (("left", 1.0), ("right", -1.0)):
        child_joint = {spec[2]: spec[0] for spec in JOINTS}
        for name, (mass, com, box) in SEGMENTS.items():
            extra = _sole_contacts() if name == "foot" else ""
            # Each link's frame is its parent joint's frame.
            body += _link(
                f"{prefix}_{name}",
                mass,
                com,
                box,
                extra,
                f"{prefix}_{child_joint[name]}",
            )
        for spec in JOINTS:
            body += _joint(prefix, *spec, side)
    header = (
        '<?xml version="1.0"?>\n<!-- Generated by models/make_exo_sdf.py: edit that, '
        "not this. -->\n"
    )
    return (
        header
        + '<sdf version="1.9" xmlns:drake="http://drake.mit.edu">\n'
        + '  <model name="exo_p5">\n'
        + body
        + "  </model>\n</sdf>\n"
    )


if __name__ == "__main__":
    path = Path(__file__).with_name("exo_p5.sdf")
    path.write_text(make_sdf())
    print(path)
