"""The operator's and the sensors' blocks against hand-computed values and
an independent route (the plant's own Jacobian) (issue 17)."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

from exo_drake.human.operator import (
    BackpackPoseError,
    BackpackWrenchToGeneralizedForce,
    Keyframe,
    OperatorSchedule,
)
from exo_drake.machine.exoskeleton import AddExoskeleton
from exo_drake.machine.machine import LoadMachine
from exo_drake.machine.sensors import CopEstimator, FsrInsoles

MACHINE = LoadMachine()
EXO = AddExoskeleton(DiagramBuilder())
PLANT = EXO.plant
STANDING = np.array([1.0, 0.0, 0.0, 0.0, 0.1, -0.2, 1.0])


def _schedule_at(schedule, t):
    context = schedule.CreateDefaultContext()
    context.SetTime(t)
    return {
        port: schedule.GetOutputPort(port).Eval(context)
        for port in (
            "pelvis_reference_W",
            "foot_weight_shares",
            "foot_cop_offsets",
            "swing_heights",
            "foot_advances",
        )
    }


def test_the_schedule_interpolates_linearly_and_holds_outside_its_keyframes():
    keyframes = [  # given out of order: sorted by time
        Keyframe(time=3.0, left_share=1.0, pelvis_pitch=-0.1),
        Keyframe(time=0.0, left_share=0.5),
        Keyframe(
            time=1.0,
            left_share=0.0,
            pelvis_offset=[0.0, 0.0, -0.1],
            pelvis_pitch=0.2,
            cop_offset=[0.02, -0.04],
            swing_height=[0.05, 0.0],
            foot_advance=[0.3, 0.0],
        ),
    ]
    schedule = OperatorSchedule(keyframes, STANDING)
    at = _schedule_at(schedule, 0.25)  # a quarter of the way to t = 1
    np.testing.assert_allclose(at["foot_weight_shares"], [0.375, 0.625])
    np.testing.assert_allclose(at["foot_cop_offsets"], [0.005, -0.01])
    np.testing.assert_allclose(at["swing_heights"], [0.0125, 0.0])
    np.testing.assert_allclose(at["foot_advances"], [0.075, 0.0])
    pitch = 0.05
    np.testing.assert_allclose(
        at["pelvis_reference_W"],
        [math.cos(pitch / 2), 0.0, math.sin(pitch / 2), 0.0, 0.1, -0.2, 0.975],
    )
    at = _schedule_at(schedule, 2.0)  # halfway from t = 1 to t = 3
    np.testing.assert_allclose(at["foot_weight_shares"], [0.5, 0.5])
    np.testing.assert_allclose(at["pelvis_reference_W"][4:], [0.1, -0.2, 0.95])
    for t, left in ((-1.0, 0.5), (10.0, 1.0)):  # held before and after
        np.testing.assert_allclose(
            _schedule_at(schedule, t)["foot_weight_shares"][0], left
        )


def _base_state(quaternion, position):
    x = np.zeros(PLANT.num_multibody_states())
    x[: PLANT.num_positions()] = EXO.standing_positions()
    base = EXO.base_joint()
    x[base.position_start() : base.position_start() + 7] = [*quaternion, *position]
    return x, base


def test_the_pose_error_is_the_small_rotation_and_the_offset_in_the_hip_frame():
    """H rotated a about world y from the reference and displaced d: theta =
    (0, sin a, 0) (the skew part of R_RH) and the offset R_WH^T d."""
    a = 0.03
    quaternion = [math.cos(a / 2), 0.0, math.sin(a / 2), 0.0]
    d = np.array([0.01, -0.02, 0.005])
    x, base = _base_state(quaternion, STANDING[4:] + d)
    error = BackpackPoseError(x.size, base.position_start())
    context = error.CreateDefaultContext()
    error.get_input_port(0).FixValue(context, x)
    error.get_input_port(1).FixValue(context, STANDING)
    R_WH = RollPitchYaw(0.0, a, 0.0).ToRotationMatrix().matrix()
    np.testing.assert_allclose(
        error.get_output_port().Eval(context),
        [0.0, math.sin(a), 0.0, *(R_WH.T @ d)],
        atol=1e-15,
    )


def test_the_backpack_wrench_maps_to_generalized_forces_as_j_transpose():
    """tau = J_V^T F_W (the base body's spatial-velocity Jacobian from the
    plant, Drake's own route) for a wrench given in the hip frame H."""
    rpy = RollPitchYaw(0.1, -0.2, 0.3)
    q = rpy.ToQuaternion()
    x, base = _base_state([q.w(), q.x(), q.y(), q.z()], [0.2, 0.1, 0.9])
    nv = PLANT.num_velocities()
    system = BackpackWrenchToGeneralizedForce(
        x.size, nv, base.position_start(), base.velocity_start()
    )
    context = system.CreateDefaultContext()
    wrench_H = np.array([3.0, -4.0, 5.0, 60.0, -70.0, 80.0])
    system.get_input_port(0).FixValue(context, x)
    system.get_input_port(1).FixValue(context, wrench_H)
    plant_context = PLANT.CreateDefaultContext()
    PLANT.SetPositionsAndVelocities(plant_context, x)
    body = base.child_body()
    J = PLANT.CalcJacobianSpatialVelocity(
        plant_context,
        JacobianWrtVariable.kV,
        body.body_frame(),
        np.zeros(3),
        PLANT.world_frame(),
        PLANT.world_frame(),
    )
    R_WH = rpy.ToRotationMatrix().matrix()
    F_W = np.concatenate([R_WH @ wrench_H[:3], R_WH @ wrench_H[3:]])
    np.testing.assert_allclose(
        system.get_output_port().Eval(context), J.T @ F_W, atol=1e-12
    )


def _insoles(shares, cops, swings):
    insoles = FsrInsoles(700.0, MACHINE)
    context = insoles.CreateDefaultContext()
    insoles.GetInputPort("foot_weight_shares").FixValue(context, shares)
    insoles.GetInputPort("foot_cop_offsets").FixValue(context, cops)
    insoles.GetInputPort("swing_heights").FixValue(context, swings)
    readings = insoles.get_output_port().Eval(context)
    n = MACHINE.num_fsr
    return readings[:n], readings[n:]


def test_the_insoles_carry_each_foots_share_and_lean_toward_its_cop():
    left, right = _insoles([0.3, 0.7], [0.0, 0.04], [0.0, 0.0])
    np.testing.assert_allclose([left.sum(), right.sum()], [210.0, 490.0], rtol=1e-12)
    assert np.all(left >= 0) and np.all(right >= 0)
    foot = MACHINE.feet[0]
    x = foot.fsr_points_F[:, 0]
    centre = foot.sole_position[0]
    # COP at the sole centre: the sensors are symmetric about it.
    np.testing.assert_allclose(left @ x / left.sum(), centre, atol=1e-12)
    # 40 mm forward: the estimate moves forward, by less (a sampled kernel).
    shift = right @ MACHINE.feet[1].fsr_points_F[:, 0] / right.sum() - centre
    assert 0.0 < shift < 0.04
    # A swing foot reads nothing, whatever its share.
    left, right = _insoles([0.5, 0.5], [0.0, 0.0], [0.05, 0.0])
    assert np.all(left == 0.0) and right.sum() == pytest.approx(350.0, rel=1e-12)


def _cop(forces, left_pose, right_pose):
    estimator = CopEstimator(PLANT, MACHINE)
    context = estimator.CreateDefaultContext()
    poses = [RigidTransform()] * PLANT.num_bodies()
    for foot, pose in zip(MACHINE.feet, (left_pose, right_pose), strict=True):
        poses[PLANT.GetBodyByName(foot.body).index()] = pose
    estimator.GetInputPort("fsr_forces").FixValue(context, forces)
    port = estimator.GetInputPort("body_poses")
    value = port.Allocate()  # the plant's std::vector<RigidTransform>
    value.set_value(poses)
    port.FixValue(context, value)
    return estimator.get_output_port().Eval(context)


def test_the_cop_is_the_force_weighted_mean_of_the_sensor_points_in_world():
    n = MACHINE.num_fsr
    left_pose = RigidTransform(RollPitchYaw(0, 0, 0.3), [0.1, 0.15, 0.0])
    right_pose = RigidTransform([0.0, -0.15, 0.0])
    p_left = left_pose.multiply(MACHINE.feet[0].fsr_points_F[0])
    p_right = right_pose.multiply(MACHINE.feet[1].fsr_points_F[n - 1])
    forces = np.zeros(2 * n)
    forces[0], forces[2 * n - 1] = 300.0, 100.0  # one sensor on each foot
    np.testing.assert_allclose(
        _cop(forces, left_pose, right_pose), 0.75 * p_left + 0.25 * p_right, atol=1e-12
    )
    # Under min_load (20 N): the mean of every sensor point.
    forces[:] = 0.5
    points = np.vstack(
        [
            pose.multiply(foot.fsr_points_F.T).T
            for foot, pose in zip(MACHINE.feet, (left_pose, right_pose), strict=True)
        ]
    )
    np.testing.assert_allclose(
        _cop(forces, left_pose, right_pose), points.mean(axis=0), atol=1e-12
    )
