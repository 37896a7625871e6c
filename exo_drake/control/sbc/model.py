"""The Shared-Body Controller's own model of the exoskeleton (Sec. V-D).

The steady-state reaction-force map of eq. 39, with J invertible (eq. 43):

    J^T f = g_e - S tau,    f = J^-T g_e - J^-T S tau

f = (f_a; f_1; f_2): the spatial forces [torque; force] ON the exoskeleton
at its three groundings (Fig. 6.d): the backpack interface (hip frame, at
its origin) and each foot (foot frame, at the sole centre). tau holds
every leg joint's torque (the passive ones as the operator's share), in
the machine's joint order. g_e is the generalized gravity force (Drake's
-CalcGravityGeneralizedForces). J is square (18 x 18) when the legs have
twelve joints, as the paper's machine; a machine with fewer (exo_s8: 8)
has J^T of 6 + n rows, and the statics leave 12 - n internal force
directions to the structure (see exo_drake.control.sbc.lp).
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from exo_drake.control.sbc.kernel import null_space
from exo_drake.machine.exoskeleton import AddExoskeletonModel

__all__ = ["ExoControllerModel", "ReactionMap", "grounding_compliance"]


@dataclass(frozen=True)
class ReactionMap:
    """The statics J^T f = g_e - S tau at one pose (eq. 39), and its
    solution f(tau) = offset + gain @ tau (eq. 43), formed on first use
    (the LP itself never inverts J: see exo_drake.control.sbc.lp)."""

    J: np.ndarray  # (18, nv), rows: hip, left sole, right sole
    g_e: np.ndarray  # (nv,) generalized gravity force, -tau_g
    S: np.ndarray  # (nv, n) joint torques -> generalized forces
    base: np.ndarray  # the floating base's velocity indices (S's zero rows)
    # (18,) the groundings' compliance (grounding_compliance), for a J with
    # fewer columns than rows; None for a square J.
    compliance: np.ndarray = None
    # Each joint's velocity index (S's one 1 per column): S^T v = v[joint_rows].
    joint_rows: np.ndarray = None

    @cached_property
    def offset(self):  # (18,)
        return self._solve(self.g_e)

    @cached_property
    def gain(self):  # (18, n)
        return -self._solve(self.S)

    def _solve(self, rhs):
        """f with J^T f = rhs: eq. 43 for a square J; else the one whose
        groundings' deflections C f are a rigid motion J u of the machine
        (compatibility, Z^T C f = 0 for Z spanning null(J^T))."""
        if self.square:
            return np.linalg.solve(self.J.T, rhs)
        W = self.J / self.compliance[:, None]  # C^-1 J
        return W @ np.linalg.solve(self.J.T @ W, rhs)

    @cached_property
    def internal_forces(self):
        """(18, 12 - n) an orthonormal basis of null(J^T): the forces the
        structure carries between the groundings with no joint torque
        (kernel.null_space, the basis the controller's rows use)."""
        return null_space(np.ascontiguousarray(self.J.T, dtype=float))

    @property
    def square(self):
        """J^T f = g_e - S tau fixes f (eq. 43): twelve leg joints."""
        return self.J.shape[0] == self.J.shape[1]


class ExoControllerModel:
    """A separate MultibodyPlant (no SceneGraph) of the exoskeleton, parsed
    from the same plant configuration (ExoPlantConfig: model URL) as the
    simulated one. The payload is not part of it: the controller is not
    told of the load the operator carries."""

    def __init__(self, plant_config, operator_stiffness=None):
        """`operator_stiffness`: |K_h| per backpack axis (6, torque first,
        N m/rad and N/m), the compliance of the backpack grounding for a
        machine of fewer than twelve leg joints (see ReactionMap)."""
        plant = MultibodyPlant(time_step=0.0)
        AddExoskeletonModel(plant, plant_config)
        plant.Finalize()
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        machine = plant_config.machine()
        self.machine = machine
        self._hip = plant.GetFrameByName(machine.hip_frame)
        self._feet = [plant.GetFrameByName(foot.body) for foot in machine.feet]
        self._sole_F = [foot.sole_position for foot in machine.feet]
        nv = plant.num_velocities()
        self._S = np.zeros((nv, len(machine.joints)))
        for j, name in enumerate(machine.joints):
            self._S[plant.GetJointByName(name).velocity_start(), j] = 1.0
        self._base = np.flatnonzero(~self._S.any(axis=1))
        self._joint_rows = np.argmax(self._S, axis=0)
        self._compliance = None
        if nv < 18:
            if operator_stiffness is None:
                raise ValueError(
                    "operator_stiffness (6 values) is needed for a machine of "
                    f"{len(machine.joints)} leg joints (fewer than twelve)"
                )
            self._compliance = grounding_compliance(machine, operator_stiffness)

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
        for foot, sole in zip(self._feet, self._sole_F, strict=True):
            rows.append(
                plant.CalcJacobianSpatialVelocity(
                    context, JacobianWrtVariable.kV, foot, sole, world, foot
                )
            )
        J = np.vstack(rows)
        g_e = -plant.CalcGravityGeneralizedForces(context)
        return ReactionMap(
            J, g_e, self._S, self._base, self._compliance, self._joint_rows
        )

    def sole_poses(self, q):
        """Both sole frames in world as FootPose (InterFootTask's inputs)."""
        from exo_drake.control.interfoot import FootPose

        plant, context = self.plant, self.context
        plant.SetPositions(context, q)
        poses = []
        for foot, sole in zip(self._feet, self._sole_F, strict=True):
            X = plant.CalcRelativeTransform(context, plant.world_frame(), foot)
            poses.append(FootPose(X.rotation().ToQuaternion().wxyz(), X.multiply(sole)))
        return poses


def grounding_compliance(machine, operator_stiffness):
    """(18,) the compliance of the three groundings, [backpack; left sole;
    right sole], each [tx ty tz fx fy fz] (rad/N m, m/N): the operator's
    1/K_h at the backpack; at each sole its contact points as springs of
    the machine's contact_stiffness k (translation 1/(m k); rotation about
    x, y, z 1/(k sum y^2), 1/(k sum x^2), 1/(k sum (x^2 + y^2)), points
    about the sole centre)."""
    k_h = np.asarray(operator_stiffness, float)
    if k_h.shape != (6,) or not np.all(k_h > 0):
        raise ValueError(f"operator_stiffness must be 6 values > 0, got {k_h}")
    k = machine.description.contact_stiffness
    parts = [1.0 / k_h]
    for foot in machine.feet:
        r = foot.contact_points_F - foot.sole_position
        x2, y2 = np.sum(r[:, 0] ** 2), np.sum(r[:, 1] ** 2)
        m = len(r)
        parts.append(1.0 / (k * np.array([y2, x2, x2 + y2, m, m, m])))
    return np.concatenate(parts)
