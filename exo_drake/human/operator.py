"""The simulated operator, modelled at the interfaces the paper names.

Backpack: a 6-axis HumanSpring (one complex-stiffness realization per axis,
[rx, ry, rz, x, y, z], expressed in the hip frame H) pulling the backpack
interface toward the operator's pelvis reference. Feet: the operator's
weight on the two foot plates, shared by a centre-of-pressure schedule, and
foot straps that lift an exoskeleton foot during swing.
"""

import sys
from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem, LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from exo_drake.human.operator_kernel import pose_error
from exo_drake.machine.exoskeleton import (
    gravity_acceleration,
)
from exo_drake.math.rotation_kernel import rotation
from exo_drake.math.spatial_force import rotation_from_quaternion
from exo_drake.math.system_tree import python_object_value

__all__ = [
    "Keyframe",
    "OperatorSchedule",
    "BackpackPoseError",
    "BackpackWrenchToGeneralizedForce",
    "OperatorFootLoads",
    "ExternalPush",
]


@dataclass
class Keyframe:
    # Time, s; values are interpolated linearly between keyframes.
    time: float = 0.0
    # Operator's weight share on the left foot, [0, 1].
    left_share: float = 0.5
    # Pelvis reference offset from the standing pose, hip frame, m.
    pelvis_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Pelvis pitch (about hip y) from the standing pose, rad.
    pelvis_pitch: float = 0.0
    # Centre-of-pressure offset along each foot from the sole centre, m.
    cop_offset: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # Height the strap lifts each foot to (0: foot on the ground), m.
    swing_height: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # Where the operator places each foot: forward (world x) of its start, m.
    # A swing or unloaded plate follows it; a loaded one stays where it is.
    foot_advance: list[float] = field(default_factory=lambda: [0.0, 0.0])


class OperatorSchedule(LeafSystem):
    """Time-scheduled operator intent from keyframes.

    .. pydrake_system::

        name: OperatorSchedule
        output_ports:
        - pelvis_reference_W
        - foot_weight_shares
        - foot_cop_offsets
        - swing_heights
        - foot_advances

    pelvis_reference_W is [qw qx qy qz x y z] of the operator's intended
    backpack pose; the rest are per foot (left, right): weight share,
    centre-of-pressure offset along the foot (m), swing height (m) and
    forward placement (m, world x, from the start).
    """

    def __init__(self, keyframes, standing_pose_W):
        super().__init__()
        keyframes = sorted(keyframes, key=lambda k: k.time)
        if not keyframes:
            raise ValueError("keyframes must not be empty")
        for k in keyframes:
            if not 0.0 <= k.left_share <= 1.0:
                raise ValueError(f"left_share must be in [0, 1], got {k.left_share}")
            if len(k.pelvis_offset) != 3 or len(k.cop_offset) != 2:
                raise ValueError("pelvis_offset needs 3 values and cop_offset 2")
            if len(k.swing_height) != 2 or min(k.swing_height) < 0:
                raise ValueError("swing_height needs 2 values >= 0 (m)")
            if len(k.foot_advance) != 2:
                raise ValueError("foot_advance needs 2 values (m)")
        self._times = np.array([k.time for k in keyframes])
        self._values = np.array(
            [
                [
                    k.left_share,
                    *k.pelvis_offset,
                    k.pelvis_pitch,
                    *k.cop_offset,
                    *k.swing_height,
                    *k.foot_advance,
                ]
                for k in keyframes
            ]
        )
        self._time_list = self._times.tolist()  # bisect's: no numpy per call
        self._standing = np.asarray(standing_pose_W, float)
        # The five outputs read one interpolation per time.
        self._now = self.DeclareCacheEntry(
            "scheduled values now",
            ValueProducer(allocate=python_object_value, calc=self._CalcNow),
            {self.time_ticket()},
        )
        prerequisites = {self._now.ticket()}
        for name, size, calc in (
            ("pelvis_reference_W", 7, self._CalcPelvis),
            ("foot_weight_shares", 2, self._CalcShares),
            ("foot_cop_offsets", 2, self._CalcCop),
            ("swing_heights", 2, self._CalcSwing),
            ("foot_advances", 2, self._CalcAdvance),
        ):
            self.DeclareVectorOutputPort(name, size, calc, prerequisites)

    def values_at(self, t):
        """Every scheduled value at time t (held before the first keyframe
        and after the last), linearly interpolated."""
        k = bisect_right(self._time_list, t)
        if k == 0:
            return self._values[0]
        if k == len(self._times):
            return self._values[-1]
        t0, t1 = self._times[k - 1], self._times[k]
        s = (t - t0) / (t1 - t0)
        return (1.0 - s) * self._values[k - 1] + s * self._values[k]

    def _CalcNow(self, context, abstract_value):
        abstract_value.set_value(self.values_at(context.get_time()))

    def _CalcPelvis(self, context, output):
        v = self._now.Eval(context)
        half = 0.5 * v[4]
        output.SetFromVector(
            np.concatenate(
                [[np.cos(half), 0.0, np.sin(half), 0.0], self._standing[4:] + v[1:4]]
            )
        )

    def _CalcShares(self, context, output):
        left = self._now.Eval(context)[0]
        output.SetFromVector([left, 1.0 - left])

    def _CalcCop(self, context, output):
        output.SetFromVector(self._now.Eval(context)[5:7])

    def _CalcSwing(self, context, output):
        output.SetFromVector(self._now.Eval(context)[7:9])

    def _CalcAdvance(self, context, output):
        output.SetFromVector(self._now.Eval(context)[9:11])


@TemplateSystem.define("BackpackPoseError_", scope=sys.modules[__name__])
def BackpackPoseError_(T):
    class Impl(LeafSystem_[T]):
        """Pose of the backpack interface relative to the pelvis reference.

        .. pydrake_system::

            name: BackpackPoseError
            input_ports:
            - plant_state
            - pelvis_reference_W
            output_ports:
            - pose_error_H

        pose_error_H = [theta (rad, small-angle rotation of H from the
        reference); p_WH - p_ref expressed in H (m)], torque-first order.
        """

        def _construct(self, num_states, base_position_start, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._num_states = num_states
            self._start = base_position_start
            self._state_port = self.DeclareVectorInputPort("plant_state", num_states)
            self._ref_port = self.DeclareVectorInputPort("pelvis_reference_W", 7)
            self.DeclareVectorOutputPort("pose_error_H", 6, self._CalcError)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._num_states, other._start, converter)

        def _CalcError(self, context, output):
            q = self._state_port.Eval(context)[self._start : self._start + 7]
            ref = self._ref_port.Eval(context)
            if T is float:  # the same arithmetic, compiled (operator_kernel)
                output.SetFromVector(pose_error(q, ref))
                return
            R_WH = rotation_from_quaternion(q[:4])
            R_WR = rotation_from_quaternion(ref[:4])
            R = R_WR.T @ R_WH
            theta = 0.5 * np.array(
                [R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]
            )
            position = R_WH.T @ (q[4:7] - ref[4:7])
            output.SetFromVector(np.concatenate([theta, position]))

    return Impl


BackpackPoseError = BackpackPoseError_[None]


@TemplateSystem.define("BackpackWrenchToGeneralizedForce_", scope=sys.modules[__name__])
def BackpackWrenchToGeneralizedForce_(T):
    class Impl(LeafSystem_[T]):
        """The operator's backpack wrench as generalized forces.

        .. pydrake_system::

            name: BackpackWrenchToGeneralizedForce
            input_ports:
            - plant_state
            - wrench_H
            output_ports:
            - generalized_force

        For Drake's quaternion floating base the first six generalized forces
        are [torque_W; force_W] at the base origin (the backpack interface).
        """

        def _construct(
            self,
            num_states,
            num_velocities,
            base_position_start,
            base_velocity_start,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter)
            self._args = (
                num_states,
                num_velocities,
                base_position_start,
                base_velocity_start,
            )
            self._state_port = self.DeclareVectorInputPort("plant_state", num_states)
            self._wrench_port = self.DeclareVectorInputPort("wrench_H", 6)
            self.DeclareVectorOutputPort(
                "generalized_force", num_velocities, self._Calc
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, *other._args, converter)

        def _Calc(self, context, output):
            _, nv, q0, v0 = self._args
            q = self._state_port.Eval(context)[q0 : q0 + 4]
            R_WH = rotation(q) if T is float else rotation_from_quaternion(q)
            w = self._wrench_port.Eval(context)
            tau = np.full(nv, 0.0 * w[0])  # float or AutoDiffXd zeros
            tau[v0 : v0 + 3] = R_WH @ w[:3]
            tau[v0 + 3 : v0 + 6] = R_WH @ w[3:]
            output.SetFromVector(tau)

    return Impl


BackpackWrenchToGeneralizedForce = BackpackWrenchToGeneralizedForce_[None]


#: A foot whose weight share is at most this is unloaded: its plate follows
#: the operator's foot through the strap instead of carrying weight.
UNLOADED_SHARE = 0.02


class OperatorFootLoads(LeafSystem):
    """The operator's weight on the foot plates, and the swing-foot straps.

    .. pydrake_system::

        name: OperatorFootLoads
        input_ports:
        - foot_weight_shares
        - foot_cop_offsets
        - swing_heights
        - foot_advances (optional: 0)
        - body_poses
        - body_spatial_velocities
        output_ports:
        - spatial_forces
        - operator_foot_forces_W

    A stance foot (swing height 0) carries share_i * operator weight,
    vertical, at its centre of pressure on the sole. A swing or unloaded
    (share <= UNLOADED_SHARE) foot is pulled
    by its strap (a spring-damper, N/m and N s/m) toward its stance sole
    centre (`stance_sole_centres_W`, m) moved forward by the foot advance
    and raised by the swing height. Both
    plates are held level (roll and pitch; N m/rad and N m s/rad) by the
    operator's foot, stance or swing. These forces are explicit
    in the discrete plant step, so keep damping * time_step / (foot inertia)
    well below 2: the defaults give 0.25 at 1 ms.
    """

    def __init__(
        self,
        plant,
        machine,
        operator_mass,
        stance_sole_centres_W,
        strap_stiffness=5000.0,
        strap_damping=200.0,
        strap_rotational_stiffness=100.0,
        strap_rotational_damping=0.5,
    ):
        super().__init__()
        self._k_rot, self._d_rot = strap_rotational_stiffness, strap_rotational_damping
        self._stance = [np.asarray(p, float) for p in stance_sole_centres_W]
        self._weight = operator_mass * gravity_acceleration(plant)
        self._k, self._d = strap_stiffness, strap_damping
        self._feet = [plant.GetBodyByName(foot.body).index() for foot in machine.feet]
        self._sole_F = [foot.sole_position for foot in machine.feet]
        self._no_advance = np.zeros(2)
        self._shares = self.DeclareVectorInputPort("foot_weight_shares", 2)
        self._cop = self.DeclareVectorInputPort("foot_cop_offsets", 2)
        self._swing = self.DeclareVectorInputPort("swing_heights", 2)
        self._advance = self.DeclareVectorInputPort("foot_advances", 2)
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", plant.get_body_poses_output_port().Allocate()
        )
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities",
            plant.get_body_spatial_velocities_output_port().Allocate(),
        )
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._Calc,
        )
        self.DeclareVectorOutputPort("operator_foot_forces_W", 6, self._CalcForces)

    def _CalcForces(self, context, output):
        """[left fx fy fz, right fx fy fz], N, world: what the operator puts
        on each plate (weight or strap), so ground - this = the exo's own."""
        loads = self.get_output_port(0).Eval(context)
        output.SetFromVector(
            np.concatenate([load.F_Bq_W.translational() for load in loads])
        )

    def _Calc(self, context, output):
        shares = self._shares.Eval(context)
        cops = self._cop.Eval(context)
        swings = self._swing.Eval(context)
        advances = (
            self._advance.Eval(context)
            if self._advance.HasValue(context)
            else self._no_advance
        )
        forces = []
        poses, velocities = self._poses.Eval(context), self._velocities.Eval(context)
        for i, foot in enumerate(self._feet):
            sole = self._sole_F[i]
            load = ExternallyAppliedSpatialForce()
            load.body_index = foot
            X_WF, V_WF = poses[foot], velocities[foot]
            # The operator's foot keeps the plate level (roll and pitch)
            # whether it stands or swings: an unloaded stance plate would
            # otherwise rock on its edge.
            R = X_WF.rotation().matrix()
            tilt = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], 0.0])
            torque = -self._k_rot * tilt - self._d_rot * V_WF.rotational()
            if swings[i] > 0.0 or shares[i] <= UNLOADED_SHARE:
                # The strap holds the plate to the operator's foot: at the
                # sole raised by the swing height (on the ground when 0).
                p = X_WF.multiply(sole)
                v = V_WF.Shift(X_WF.rotation().multiply(sole))
                target = self._stance[i] + [advances[i], 0.0, swings[i]]
                force = self._k * (target - p) - self._d * v.translational()
                load.p_BoBq_B = sole
            else:
                force = np.array([0.0, 0.0, -shares[i] * self._weight])
                load.p_BoBq_B = sole + [cops[i], 0.0, 0.0]
            load.F_Bq_W = SpatialForce(torque, force)
            forces.append(load)
        output.set_value(forces)


class ExternalPush(LeafSystem):
    """A constant push on one body during a time window (a disturbance).

    .. pydrake_system::

        name: ExternalPush
        output_ports:
        - spatial_forces

    `force_W` (N, world) acts at `point_B` (m, body frame) of `body` for
    start <= t < stop.
    """

    def __init__(self, plant, body, force_W, point_B, start, stop):
        super().__init__()
        if not plant.HasBodyNamed(body):
            raise ValueError(
                f"push.body {body!r} is not a body of the model (one of: "
                f"{', '.join(_body_names(plant))})"
            )
        self._body = plant.GetBodyByName(body).index()
        self._force = np.asarray(force_W, float)
        self._point = np.asarray(point_B, float)
        if self._force.shape != (3,) or self._point.shape != (3,):
            raise ValueError("push force_W and point_B need 3 values each")
        self._window = (float(start), float(stop))
        self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._Calc,
        )

    def _Calc(self, context, output):
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._body
        push.p_BoBq_B = self._point
        start, stop = self._window
        active = start <= context.get_time() < stop
        push.F_Bq_W = SpatialForce(np.zeros(3), self._force if active else np.zeros(3))
        output.set_value([push])


def _body_names(plant):
    return sorted(
        plant.get_body(i).name()
        for i in map(type(plant.world_body().index()), range(plant.num_bodies()))
    )
