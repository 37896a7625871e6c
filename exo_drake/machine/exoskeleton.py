"""The lower-body exoskeleton plant (models/exo_p5.sdf) and its names.

Twelve joints, six per leg from the torso (paper Sec. VI-A): hip
abduction/adduction, hip flexion/extension, hip internal/external rotation
(passive), knee, ankle flexion/extension, ankle roll (passive). The floating
base is the backpack interface body, welded to the hip by the
`backpack_sensor` joint whose reaction force is the 6-axis F/T reading.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import LeafSystem, ValueProducer

from exo_drake.math.validation import require_in_range
from exo_drake.resources import AddExoDrakeModels

__all__ = [
    "LEG_JOINTS",
    "PASSIVE_LEG_JOINTS",
    "SIDES",
    "joint_names",
    "actuated_joint_names",
    "gravity_acceleration",
    "EXO_MODEL_URL",
    "FootSole",
    "SOLE",
    "SOLE_CENTRE_F",
    "ExoPlantConfig",
    "AddExoskeletonModel",
    "ExoskeletonPlant",
    "AddExoskeleton",
    "FootContactForces",
    "FootSolePoses",
]

SIDES = ("left", "right")
LEG_JOINTS = (
    "hip_abduction",
    "hip_flexion",
    "hip_rotation",
    "knee",
    "ankle_flexion",
    "ankle_roll",
)
PASSIVE_LEG_JOINTS = ("hip_rotation", "ankle_roll")
#: The exoskeleton's description, unless a scenario names another.
EXO_MODEL_URL = "package://exo_drake_models/exo_p5.sdf"


@dataclass(frozen=True)
class FootSole:
    """A rectangular sole: centre and half extents in the sole frame, m."""

    half_length: float  # along the foot frame's x
    half_width: float  # along the foot frame's y
    centre_x: float = 0.0
    centre_y: float = 0.0

    def __post_init__(self):
        for name in ("half_length", "half_width"):
            require_in_range(name, getattr(self, name), low=0.0, low_inclusive=False)
        for name in ("centre_x", "centre_y"):
            require_in_range(name, getattr(self, name))

    def corners_F(self):
        """The four sole corners in the foot frame (z = 0), 4 x 3."""
        a, b = self.half_length, self.half_width
        return np.array(
            [
                [self.centre_x + sx * a, self.centre_y + sy * b, 0.0]
                for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
            ]
        )


#: Sole-plane height below the ankle axis and the sole centre's x in the
#: foot frame, m (models/make_exo_sdf.py; its sole contact spheres span SOLE
#: about this centre, which tests/test_exoskeleton.py checks).
ANKLE_HEIGHT = 0.07
SOLE_CENTRE_X = 0.04
#: The sole frame's origin in the foot frame (the sole centre), m: where the
#: foot's ground reaction, the operator's plate load and the controller's
#: foot Jacobians are taken.
SOLE_CENTRE_F = np.array([SOLE_CENTRE_X, 0.0, -ANKLE_HEIGHT])
SOLE_CENTRE_F.setflags(write=False)
#: The sole rectangle about SOLE_CENTRE_F.
SOLE = FootSole(half_length=0.13, half_width=0.055)


def joint_names():
    """The 12 joints, left leg then right, each from the torso down."""
    return [f"{side}_{joint}" for side in SIDES for joint in LEG_JOINTS]


def actuated_joint_names():
    """The 8 actuated joints, in the order of the plant's actuation input."""
    return [
        f"{side}_{joint}"
        for side in SIDES
        for joint in LEG_JOINTS
        if joint not in PASSIVE_LEG_JOINTS
    ]


def gravity_acceleration(plant):
    """The plant's gravitational acceleration, m/s^2 (its field is along -z)."""
    g = plant.gravity_field().gravity_vector()
    if g[0] != 0.0 or g[1] != 0.0:
        raise ValueError(f"the plant's gravity must point along -z, got {g}")
    return float(-g[2])


#: Drake's contact models and discrete contact approximations ("": Drake's
#: default for the contact model).
CONTACT_MODELS = ("point", "hydroelastic", "hydroelastic_with_fallback")
DISCRETE_CONTACT_APPROXIMATIONS = ("", "tamsi", "sap", "similar", "lagged")


@dataclass
class ExoPlantConfig:
    # Robot description.
    model_url: str = EXO_MODEL_URL
    # Drake's plant configuration: a discrete step, s (1 kHz like the paper's
    # controller), point contact at the soles' spheres solved by SAP
    # (hydroelastic feet cost ~3x), and use_sampled_output_ports (True:
    # reaction and contact forces of the last step, held in abstract state;
    # False: computed from the current state and inputs, no abstract state,
    # as linearization needs, the forces one tick earlier than sampled).
    multibody: MultibodyPlantConfig = field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=0.001, contact_model="point", discrete_contact_approximation="sap"
        )
    )
    # Ground friction coefficient (the soles carry theirs in the SDF).
    ground_friction: float = 0.8
    # Attach the payload behind the backpack (paper Fig. 7)?
    payload_attached: bool = False
    # Its mass, kg (VI-D.3/4: 11 kg, 110 N).
    payload_mass: float = 11.0
    # Payload position in the hip frame, m.
    payload_offset: list[float] = field(default_factory=lambda: [-0.30, 0.0, -0.10])

    @property
    def time_step(self):
        """The plant's discrete step, s."""
        return self.multibody.time_step

    def validate(self, prefix="plant."):
        """Raises ValueError naming the bad field; returns self."""
        m = self.multibody
        require_in_range(
            f"{prefix}multibody.time_step", m.time_step, low=0.0, low_inclusive=False
        )
        for name, allowed in (
            ("contact_model", CONTACT_MODELS),
            ("discrete_contact_approximation", DISCRETE_CONTACT_APPROXIMATIONS),
        ):
            if getattr(m, name) not in allowed:
                raise ValueError(
                    f"{prefix}multibody.{name} must be one of {allowed}, "
                    f"got {getattr(m, name)!r}"
                )
        require_in_range(f"{prefix}ground_friction", self.ground_friction, low=0.0)
        require_in_range(f"{prefix}payload_mass", self.payload_mass, low=0.0)
        if len(self.payload_offset) != 3:
            raise ValueError(
                f"{prefix}payload_offset must be 3 numbers (m, hip frame), "
                f"got {self.payload_offset!r}"
            )
        return self


@dataclass
class ExoskeletonPlant:
    """What AddExoskeleton added."""

    plant: object
    scene_graph: object
    model_instance: object
    payload_body: object  # None without a payload

    def joint(self, name):
        return self.plant.GetJointByName(name)

    def base_joint(self):
        return self.plant.GetJointByName("backpack_interface")

    def sensor_joint(self):
        return self.plant.GetJointByName("backpack_sensor")

    def joint_position_indices(self):
        return [self.joint(n).position_start() for n in joint_names()]

    def joint_velocity_indices(self):
        return [self.joint(n).velocity_start() for n in joint_names()]

    def exoskeleton_mass(self, context=None):
        context = context or self.plant.CreateDefaultContext()
        return self.plant.CalcTotalMass(context, [self.model_instance])

    def standing_positions(self, knee_bend=0.2, context=None):
        """Positions with both soles flat on z = 0 and the knees bent by
        `knee_bend` rad (hip and ankle take half each, so feet stay flat)."""
        plant = self.plant
        context = context or plant.CreateDefaultContext()
        for side in SIDES:
            self.joint(f"{side}_hip_flexion").set_angle(context, -0.5 * knee_bend)
            self.joint(f"{side}_knee").set_angle(context, knee_bend)
            self.joint(f"{side}_ankle_flexion").set_angle(context, -0.5 * knee_bend)
        plant.SetFreeBodyPose(
            context, plant.GetBodyByName("backpack_interface"), RigidTransform()
        )
        foot = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("left_foot"))
        height = -(foot.translation()[2] - ANKLE_HEIGHT)
        plant.SetFreeBodyPose(
            context,
            plant.GetBodyByName("backpack_interface"),
            RigidTransform([0.0, 0.0, height]),
        )
        return plant.GetPositions(context)


def AddExoskeletonModel(plant, config):
    """Parses config.model_url into `plant` (not finalized); returns its
    model instance. The simulated plant and the controller's own model are
    both made by this, from the same scenario plant section."""
    parser = Parser(plant)
    AddExoDrakeModels(parser.package_map())
    (instance,) = parser.AddModels(url=config.model_url)
    return instance


def AddExoskeleton(builder, config=None):
    """Adds the exoskeleton, ground and optional payload; returns handles."""
    config = (config or ExoPlantConfig()).validate()
    plant, scene_graph = AddMultibodyPlant(config.multibody, builder)
    instance = AddExoskeletonModel(plant, config)
    mu = config.ground_friction
    # A thick box rather than a half space: Drake warns that half spaces do
    # not support deformable contact. Its top face is z = 0.
    ground, X_WG = Box(10.0, 10.0, 1.0), RigidTransform([0.0, 0.0, -0.5])
    plant.RegisterCollisionGeometry(
        plant.world_body(), X_WG, ground, "ground", CoulombFriction(mu, mu)
    )
    plant.RegisterVisualGeometry(
        plant.world_body(), X_WG, ground, "ground", [0.7, 0.7, 0.7, 1.0]
    )
    payload = None
    if config.payload_attached and config.payload_mass > 0:
        payload = plant.AddRigidBody(
            "payload",
            instance,
            SpatialInertia.SolidSphereWithMass(config.payload_mass, 0.1),
        )
        plant.WeldFrames(
            plant.GetFrameByName("hip"),
            payload.body_frame(),
            RigidTransform(np.asarray(config.payload_offset, float)),
        )
    plant.Finalize()
    return ExoskeletonPlant(plant, scene_graph, instance, payload)


class FootContactForces(LeafSystem):
    """Ground reaction force on each foot, summed over its contact points.

    .. pydrake_system::

        name: FootContactForces
        input_ports:
        - contact_results
        output_ports:
        - foot_contact_forces_W
        - foot_cops_W

    [left fx fy fz, right fx fy fz], N, in world: the ground's force on the
    foot (the simulation's truth, not a sensor); foot_cops_W: each foot's
    centre of pressure [x y z] (m, world; zeros while unloaded).
    """

    def __init__(self, plant):
        super().__init__()
        self._feet = {
            plant.GetBodyByName(f"{side}_foot").index(): i
            for i, side in enumerate(SIDES)
        }
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", plant.get_contact_results_output_port().Allocate()
        )
        # Both outputs read one pass over the contacts.
        self._sums = self.DeclareCacheEntry(
            "per-foot contact sums",
            ValueProducer(
                allocate=lambda: AbstractValue.Make(None), calc=self._CalcSums
            ),
            {self.all_input_ports_ticket()},
        )
        prerequisites = {self._sums.ticket()}
        self.DeclareVectorOutputPort(
            "foot_contact_forces_W", 6, self._Calc, prerequisites
        )
        self.DeclareVectorOutputPort("foot_cops_W", 6, self._CalcCops, prerequisites)

    def _per_foot(self, context):
        """(forces (2, 3), sum of p * f_z (2, 3)) over each foot's contacts."""
        return self._sums.Eval(context)

    def _CalcSums(self, context, abstract_value):
        results = self._contacts.Eval(context)
        forces, moments = np.zeros((2, 3)), np.zeros((2, 3))
        for k in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(k)
            # contact_force() acts on body B, minus on body A.
            for body, sign in ((info.bodyB_index(), 1.0), (info.bodyA_index(), -1.0)):
                if body in self._feet:
                    i = self._feet[body]
                    force = sign * info.contact_force()
                    forces[i] += force
                    moments[i] += force[2] * info.contact_point()
        abstract_value.set_value((forces, moments))

    def _Calc(self, context, output):
        output.SetFromVector(self._per_foot(context)[0].ravel())

    def _CalcCops(self, context, output):
        forces, moments = self._per_foot(context)
        cops = np.zeros((2, 3))
        for i in range(2):
            if forces[i, 2] > 1e-6:
                cops[i] = moments[i] / forces[i, 2]
        output.SetFromVector(cops.ravel())


class FootSolePoses(LeafSystem):
    """Both sole frames (at the sole centre, foot orientation) in world.

    .. pydrake_system::

        name: FootSolePoses
        input_ports:
        - body_poses
        output_ports:
        - pose_WF1
        - pose_WF2

    Each as [qw qx qy qz x y z] (m), the InterFootTask's input layout.
    """

    def __init__(self, plant):
        super().__init__()
        self._feet = [plant.GetBodyByName(f"{side}_foot").index() for side in SIDES]
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        for i, name in enumerate(("pose_WF1", "pose_WF2")):
            self.DeclareVectorOutputPort(name, 7, self._make_calc(i))

    def _make_calc(self, i):
        def calc(context, output):
            X_WF = self._poses.Eval(context)[self._feet[i]]
            q = X_WF.rotation().ToQuaternion()
            output.SetFromVector(
                np.concatenate([q.wxyz(), X_WF.multiply(SOLE_CENTRE_F)])
            )

        return calc
