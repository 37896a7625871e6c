"""The exoskeleton plant, from the machine a scenario names.

The machine's description (models/*.yaml, exo_drake.machine.description)
names its model file, the backpack interface body (the floating base,
welded to the hip by the F/T sensor joint whose reaction is the 6-axis
reading), each leg's joints and feet; exo_drake.machine.machine checks it
against the model. The default is the paper's machine (models/exo_p5.yaml:
twelve joints, six per leg, Sec. VI-A).
"""

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import LeafSystem, ValueProducer

from exo_drake.machine.description import DEFAULT_EXOSKELETON, SIDES
from exo_drake.machine.machine import FootSole, LoadMachine, ParseModel
from exo_drake.machine.machine_checks import standing_positions
from exo_drake.math.system_tree import python_object_value
from exo_drake.math.validation import require_in_range

__all__ = [
    "SIDES",
    "DEFAULT_EXOSKELETON",
    "gravity_acceleration",
    "FootSole",
    "ExoPlantConfig",
    "AddExoskeletonModel",
    "ExoskeletonPlant",
    "AddExoskeleton",
    "FootContactForces",
    "FootSolePoses",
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
DISCRETE_CONTACT_APPROXIMATIONS = ("", "sap", "similar", "lagged")


@dataclass
class ExoPlantConfig:
    # The machine: its description file (package://..., or a path; a
    # relative path in a scenario file is relative to that file's folder).
    exoskeleton: str = DEFAULT_EXOSKELETON
    # Drake's plant configuration: a discrete step, s (1 kHz like the paper's
    # controller), point contact at the soles' spheres solved by SAP
    # (hydroelastic feet cost ~3x), and use_sampled_output_ports (True:
    # reaction and contact forces of the last step, held in abstract state;
    # False: computed from the current state and inputs, no abstract state,
    # as linearization needs, the forces one tick earlier than sampled).
    # SAP's near-rigid regime off (sap_near_rigid_threshold 0; Drake's
    # default 1.0): with it on, SAP softens each stiff contact to a stiffness
    # set by that contact's Delassus diagonal instead of the soles' point
    # stiffness, which the SBC's compatibility rows and lagged/similar
    # contact keep (exo_p5's margins differed from lagged's by up to 2.2 deg
    # with it on, 0.3 off; docs/model.md). Drake's documentation of the
    # field names 0 as the remedy for "artificial softening".
    multibody: MultibodyPlantConfig = field(
        default_factory=lambda: MultibodyPlantConfig(
            time_step=0.001,
            contact_model="point",
            discrete_contact_approximation="sap",
            sap_near_rigid_threshold=0.0,
        )
    )
    # Ground friction coefficient (the soles carry theirs in the SDF).
    ground_friction: float = 0.8
    # Attach the payload behind the backpack (paper Fig. 7)?
    payload_attached: bool = False
    # Its mass, kg (unset: the description's default; exo_p5's is VI-D.3/4's
    # 11 kg, 110 N) and position in the description's payload frame (exo_p5:
    # the hip), m (empty: the description's).
    payload_mass: float | None = None
    payload_offset: list[float] = field(default_factory=list)

    @property
    def time_step(self):
        """The plant's discrete step, s."""
        return self.multibody.time_step

    def machine(self):
        """The Machine this plant section names (read once per file)."""
        return LoadMachine(self.exoskeleton)

    def payload(self):
        """(mass kg, offset m in the payload frame), defaults filled in."""
        machine = self.machine()
        mass = machine.payload_mass if self.payload_mass is None else self.payload_mass
        offset = self.payload_offset or machine.payload_offset
        return float(mass), np.asarray(offset, float)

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
        require_in_range(
            f"{prefix}multibody.sap_near_rigid_threshold",
            m.sap_near_rigid_threshold,
            low=0.0,
        )
        require_in_range(f"{prefix}ground_friction", self.ground_friction, low=0.0)
        if self.payload_mass is not None:
            require_in_range(f"{prefix}payload_mass", self.payload_mass, low=0.0)
        if self.payload_offset and len(self.payload_offset) != 3:
            raise ValueError(
                f"{prefix}payload_offset must be 3 numbers (m, the payload frame), "
                f"got {self.payload_offset!r}"
            )
        try:
            self.machine()
        except (ValueError, FileNotFoundError) as e:
            raise ValueError(f"{prefix}exoskeleton: {e}") from None
        return self


@dataclass
class ExoskeletonPlant:
    """What AddExoskeleton added."""

    plant: object
    scene_graph: object
    model_instance: object
    payload_body: object  # None without a payload
    machine: object  # the Machine (exo_drake.machine.machine)

    def joint(self, name):
        return self.plant.GetJointByName(name)

    def base_joint(self):
        """The interface body's floating joint."""
        body = self.plant.GetBodyByName(self.machine.interface_body)
        return self.plant.get_joint(
            next(
                j
                for j in self.plant.GetJointIndices(self.model_instance)
                if self.plant.get_joint(j).child_body().index() == body.index()
            )
        )

    def sensor_joint(self):
        return self.plant.GetJointByName(self.machine.sensor_joint)

    def joint_position_indices(self):
        return [self.joint(n).position_start() for n in self.machine.joints]

    def joint_velocity_indices(self):
        return [self.joint(n).velocity_start() for n in self.machine.joints]

    def exoskeleton_mass(self, context=None):
        context = context or self.plant.CreateDefaultContext()
        return self.plant.CalcTotalMass(context, [self.model_instance])

    def standing_positions(self, knee_bend=None, context=None):
        """Positions with both soles flat on z = 0 and the machine's
        standing rule at `knee_bend` rad (None: its nominal bend)."""
        machine = self.machine
        knee_bend = machine.knee_bend if knee_bend is None else knee_bend
        return standing_positions(
            self.plant,
            machine.description.standing,
            knee_bend,
            context or self.plant.CreateDefaultContext(),
            machine.interface_body,
            machine.feet,
        )


def AddExoskeletonModel(plant, config):
    """Parses the description's model into `plant` (not finalized); returns its
    model instance. The simulated plant and the controller's own model are
    both made by this, from the same scenario plant section."""
    return ParseModel(plant, config.machine().description)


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
    machine, payload = config.machine(), None
    mass, offset = config.payload()
    if config.payload_attached and mass > 0:
        payload = plant.AddRigidBody(
            "payload", instance, SpatialInertia.SolidSphereWithMass(mass, 0.1)
        )
        plant.WeldFrames(
            plant.GetFrameByName(machine.payload_frame, instance),
            payload.body_frame(),
            RigidTransform(offset),
        )
    plant.Finalize()
    return ExoskeletonPlant(plant, scene_graph, instance, payload, machine)


@njit(cache=True)
def foot_contact_sums(foot_of_body, bodies, forces, points):
    """(forces (2, 3), sum of p * f_z (2, 3)) over each foot's contacts, in
    contact order: contact k's force (on body B, minus on body A: Drake's
    contact_force()) at its point, bodies[k] = [A, B]."""
    sums, moments = np.zeros((2, 3)), np.zeros((2, 3))
    for k in range(bodies.shape[0]):
        for body, sign in ((bodies[k, 1], 1.0), (bodies[k, 0], -1.0)):
            i = foot_of_body[body]
            if i < 0:
                continue
            force_z = sign * forces[k, 2]
            for j in range(3):
                sums[i, j] += sign * forces[k, j]
                moments[i, j] += force_z * points[k, j]
    return sums, moments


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

    def __init__(self, plant, machine):
        super().__init__()
        # The foot (0, 1) of each body index, -1 for the others.
        self._foot_of_body = np.full(plant.num_bodies(), -1, dtype=np.int64)
        for i, foot in enumerate(machine.feet):
            self._foot_of_body[int(plant.GetBodyByName(foot.body).index())] = i
        self._contacts = self.DeclareAbstractInputPort(
            "contact_results", plant.get_contact_results_output_port().Allocate()
        )
        # Both outputs read one pass over the contacts.
        self._sums = self.DeclareCacheEntry(
            "per-foot contact sums",
            ValueProducer(allocate=python_object_value, calc=self._CalcSums),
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
        n = results.num_point_pair_contacts()
        bodies = np.empty((n, 2), dtype=np.int64)  # [A, B] per contact
        forces, points = np.empty((n, 3)), np.empty((n, 3))
        for k in range(n):
            info = results.point_pair_contact_info(k)
            bodies[k] = int(info.bodyA_index()), int(info.bodyB_index())
            forces[k] = info.contact_force()
            points[k] = info.contact_point()
        abstract_value.set_value(
            foot_contact_sums(self._foot_of_body, bodies, forces, points)
        )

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

    def __init__(self, plant, machine):
        super().__init__()
        self._feet = [plant.GetBodyByName(foot.body).index() for foot in machine.feet]
        self._sole_F = [foot.sole_position for foot in machine.feet]
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        # Functions of the body poses alone (not of time): a log's read after
        # a step stays valid for the next step's update.
        inputs = {self.all_input_ports_ticket()}
        for i, name in enumerate(("pose_WF1", "pose_WF2")):
            self.DeclareVectorOutputPort(
                name, 7, self._make_calc(i), prerequisites_of_calc=inputs
            )

    def _make_calc(self, i):
        def calc(context, output):
            X_WF = self._poses.Eval(context)[self._feet[i]]
            q = X_WF.rotation().ToQuaternion()
            output.SetFromVector(
                np.concatenate([q.wxyz(), X_WF.multiply(self._sole_F[i])])
            )

        return calc
