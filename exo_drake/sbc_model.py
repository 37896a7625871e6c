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

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from exo_drake.exoskeleton import ANKLE_HEIGHT, SIDES, SOLE_CENTRE_X, joint_names
from exo_drake.resources import AddExoDrakeModels

__all__ = ["ExoControllerModel", "ReactionMap"]

SOLE_POINT_F = np.array([SOLE_CENTRE_X, 0.0, -ANKLE_HEIGHT])


@dataclass(frozen=True)
class ReactionMap:
    """f(tau) = offset + gain @ tau (18 forces, 12 joint torques)."""

    offset: np.ndarray  # (18,)
    gain: np.ndarray  # (18, 12)
    J: np.ndarray  # (18, 18), rows: hip, left sole, right sole


class ExoControllerModel:
    """A separate MultibodyPlant (no SceneGraph) of the exoskeleton."""

    def __init__(self, model_url="package://exo_drake_models/exo_p5.sdf"):
        plant = MultibodyPlant(time_step=0.0)
        parser = Parser(plant)
        AddExoDrakeModels(parser.package_map())
        parser.AddModels(url=model_url)
        plant.Finalize()
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self._hip = plant.GetFrameByName("hip")
        self._feet = [plant.GetFrameByName(f"{side}_foot") for side in SIDES]
        nv = plant.num_velocities()
        self._S = np.zeros((nv, 12))
        for j, name in enumerate(joint_names()):
            self._S[plant.GetJointByName(name).velocity_start(), j] = 1.0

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
                    context, JacobianWrtVariable.kV, foot, SOLE_POINT_F, world, foot
                )
            )
        J = np.vstack(rows)
        g_e = -plant.CalcGravityGeneralizedForces(context)
        JT = J.T
        offset = np.linalg.solve(JT, g_e)
        gain = -np.linalg.solve(JT, self._S)
        return ReactionMap(offset, gain, J)

    def sole_poses(self, q):
        """Both sole frames in world as FootPose (InterFootTask's inputs)."""
        from exo_drake.interfoot import FootPose

        plant, context = self.plant, self.context
        plant.SetPositions(context, q)
        poses = []
        for foot in self._feet:
            X = plant.CalcRelativeTransform(context, plant.world_frame(), foot)
            poses.append(
                FootPose(X.rotation().ToQuaternion().wxyz(), X.multiply(SOLE_POINT_F))
            )
        return poses
