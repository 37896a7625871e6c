"""The Shared-Body Controller's own model of the exoskeleton (Sec. V-D).

The steady-state reaction-force map of eq. 39, with J invertible (eq. 43):

    J^T f = g_e - S tau,    f = J^-T g_e - J^-T S tau

f = (f_a; f_1; f_2): the spatial forces [torque; force] ON the exoskeleton
at its three groundings (Fig. 6.d): the backpack interface (hip frame, at
its origin) and each foot (foot frame, at the sole centre). tau holds all
12 joint torques (the passive ones as the operator's share). g_e is the
generalized gravity force (Drake's -CalcGravityGeneralizedForces).
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from exo_drake.machine.exoskeleton import (
    SIDES,
    SOLE_CENTRE_F,
    AddExoskeletonModel,
    joint_names,
)

__all__ = ["ExoControllerModel", "ReactionMap"]


@dataclass(frozen=True)
class ReactionMap:
    """The statics J^T f = g_e - S tau at one pose (eq. 39), and its
    solution f(tau) = offset + gain @ tau (eq. 43), formed on first use
    (the LP itself never inverts J: see exo_drake.control.sbc)."""

    J: np.ndarray  # (18, 18), rows: hip, left sole, right sole
    g_e: np.ndarray  # (18,) generalized gravity force, -tau_g
    S: np.ndarray  # (18, 12) joint torques -> generalized forces
    base: np.ndarray  # the floating base's velocity indices (S's zero rows)

    @cached_property
    def offset(self):  # (18,)
        return np.linalg.solve(self.J.T, self.g_e)

    @cached_property
    def gain(self):  # (18, 12)
        return -np.linalg.solve(self.J.T, self.S)


class ExoControllerModel:
    """A separate MultibodyPlant (no SceneGraph) of the exoskeleton, parsed
    from the same plant configuration (ExoPlantConfig: model URL) as the
    simulated one. The payload is not part of it: the controller is not
    told of the load the operator carries."""

    def __init__(self, plant_config):
        plant = MultibodyPlant(time_step=0.0)
        AddExoskeletonModel(plant, plant_config)
        plant.Finalize()
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self._hip = plant.GetFrameByName("hip")
        self._feet = [plant.GetFrameByName(f"{side}_foot") for side in SIDES]
        nv = plant.num_velocities()
        self._S = np.zeros((nv, 12))
        for j, name in enumerate(joint_names()):
            self._S[plant.GetJointByName(name).velocity_start(), j] = 1.0
        self._base = np.flatnonzero(~self._S.any(axis=1))

    def reaction_map(self, q):
        """The affine map tau -> f at positions q (eqs. 39, 43)."""
        plant, context = self.plant, self.context
        plant.SetPositions(context, q)
        world = plant.world_frame()
        rows = [
            plant.CalcJacobianSpatialVelocity(
                context,
                JacobianWrtVariable.kV,
                self._hip,
                np.zeros(3),
                world,
                self._hip,
            )
        ]
        for foot in self._feet:
            rows.append(
                plant.CalcJacobianSpatialVelocity(
                    context, JacobianWrtVariable.kV, foot, SOLE_CENTRE_F, world, foot
                )
            )
        J = np.vstack(rows)
        g_e = -plant.CalcGravityGeneralizedForces(context)
        return ReactionMap(J, g_e, self._S, self._base)

    def sole_poses(self, q):
        """Both sole frames in world as FootPose (InterFootTask's inputs)."""
        from exo_drake.control.interfoot import FootPose

        plant, context = self.plant, self.context
        plant.SetPositions(context, q)
        poses = []
        for foot in self._feet:
            X = plant.CalcRelativeTransform(context, plant.world_frame(), foot)
            poses.append(
                FootPose(X.rotation().ToQuaternion().wxyz(), X.multiply(SOLE_CENTRE_F))
            )
        return poses
