"""Inter-foot force task math (Sec. IV) against independent answers."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.math import SpatialForce
from pydrake.solvers import MathematicalProgram, Solve

from exo_drake.control.interfoot import (
    FootPose,
    InterFootConfig,
    MakeInterFootDecomposition,
    dead_zone_widths,
    weight_distribution,
)
from exo_drake.machine.exoskeleton import FootSole
from exo_drake.machine.machine import LoadMachine
from exo_drake.math.spatial_force import force_transform, inverse_force_transform

#: The paper's machine's sole (models/exo_p5.yaml).
SOLE = LoadMachine().sole

CONFIG = InterFootConfig()


def _pose(rpy, xyz):
    q = RotationMatrix(RollPitchYaw(rpy)).ToQuaternion()
    return FootPose(np.array([q.w(), q.x(), q.y(), q.z()]), np.array(xyz, float))


def _random_stance(rng):
    """Foot placements over standing, stepping and a step up or down."""
    p1 = _pose(
        rng.uniform([-0.17, -0.17, -0.5], [0.17, 0.17, 0.5]),
        rng.uniform([-0.3, 0.05, -0.2], [0.3, 0.3, 0.2]),
    )
    p2 = _pose(
        rng.uniform([-0.17, -0.17, -0.5], [0.17, 0.17, 0.5]),
        rng.uniform([-0.3, -0.3, -0.2], [0.3, -0.05, 0.2]),
    )
    return p1, p2


def test_force_transform_matches_drake_spatial_force():
    rng = np.random.default_rng(1)
    for _ in range(10):
        X_BA = RigidTransform(
            RollPitchYaw(rng.uniform(-3, 3, 3)), rng.uniform(-1, 1, 3)
        )
        F_A = SpatialForce(tau=rng.normal(size=3), f=rng.normal(size=3))
        # Drake: re-express in B, then shift the point from Ao to Bo.
        R = X_BA.rotation()
        F_rot = SpatialForce(R @ F_A.rotational(), R @ F_A.translational())
        expected = F_rot.Shift(-X_BA.translation()).get_coeffs()
        X = force_transform(R.matrix(), X_BA.translation())
        np.testing.assert_allclose(
            X @ F_A.get_coeffs(), expected, rtol=1e-12, atol=1e-12
        )
        np.testing.assert_allclose(
            inverse_force_transform(R.matrix(), X_BA.translation()) @ X,
            np.eye(6),
            atol=1e-12,
        )


def _qp_split(decomposition, f_s):
    """Eq. 18-19 solved as a generic QP by Drake's MathematicalProgram."""
    prog = MathematicalProgram()
    f = prog.NewContinuousVariables(12, "f")
    Q = np.zeros((12, 12))
    Q[:6, :6], Q[6:, 6:] = decomposition.Q1, decomposition.Q2
    prog.AddQuadraticCost(Q, np.zeros(12), f, is_convex=True)
    prog.AddLinearEqualityConstraint(decomposition.X, f_s, f)
    result = Solve(prog)
    assert result.is_success()
    return result.GetSolution(f)


def test_split_is_the_equality_constrained_qp():
    rng = np.random.default_rng(2)
    for _ in range(10):
        p1, p2 = _random_stance(rng)
        w2 = rng.uniform(0.0, 1.0)
        d = MakeInterFootDecomposition(p1, p2, 1 - w2, w2, CONFIG)
        f_s = rng.normal(size=6) * [20, 20, 20, 200, 200, 700]
        f = d.split(f_s)
        np.testing.assert_allclose(d.X @ f, f_s, rtol=0, atol=1e-9 * np.abs(f_s).max())
        # KKT system (eq. 22), solved directly.
        Q = np.zeros((12, 12))
        Q[:6, :6], Q[6:, 6:] = d.Q1, d.Q2
        kkt = np.block([[Q, d.X.T], [d.X, np.zeros((6, 6))]])
        f_kkt = np.linalg.solve(kkt, np.concatenate([np.zeros(12), f_s]))[:12]
        np.testing.assert_allclose(f, f_kkt, rtol=1e-8, atol=1e-9 * np.abs(f_s).max())
        # A second solver: Drake's QP.
        f_qp = _qp_split(d, f_s)
        np.testing.assert_allclose(f, f_qp, rtol=1e-5, atol=1e-5 * np.abs(f_s).max())


@pytest.mark.parametrize("projection", ["paper", "q_weighted"])
def test_g_is_invertible_round_trips_and_zero_error_is_the_split(projection):
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(200):
        p1, p2 = _random_stance(rng)
        w2 = rng.choice([0.0, 1.0, rng.uniform()])
        d = MakeInterFootDecomposition(p1, p2, 1 - w2, w2, CONFIG, projection)
        worst = max(worst, np.linalg.cond(d.G))
        f = rng.normal(size=12) * 100
        f_s, f_d = d.decompose(f)
        np.testing.assert_allclose(d.compose(f_s, f_d), f, rtol=1e-9, atol=1e-9)
        f_s = rng.normal(size=6) * 100
        np.testing.assert_allclose(d.decompose(d.split(f_s))[1], 0.0, atol=1e-9)
        np.testing.assert_allclose(
            d.decompose(d.split(f_s))[0], f_s, rtol=1e-9, atol=1e-9
        )
        if projection == "q_weighted":  # f_s is the true sum for any f_d
            np.testing.assert_allclose(d.X @ f, d.decompose(f)[0], rtol=1e-8, atol=1e-8)
    assert worst < 1e3, worst


def test_unloaded_foot_share_below_one_percent_in_single_support():
    rng = np.random.default_rng(4)
    scale = np.diag([10.0, 10.0, 10.0, 1.0, 1.0, 1.0])  # torques at 0.1 m
    for _ in range(50):
        p1, p2 = _random_stance(rng)
        for w1, unloaded in ((1.0, 2), (0.0, 1)):
            d = MakeInterFootDecomposition(p1, p2, w1, 1 - w1, CONFIG)
            share = np.linalg.norm(
                scale @ d.foot_share(unloaded) @ np.linalg.inv(scale), 2
            )
            assert share < 0.01, share
            weight = np.array([0, 0, 0, 0, 0, 700.0])
            vertical = (d.foot_share(unloaded) @ weight)[5] / 700.0
            assert abs(vertical) < 1e-3


def test_frames_coincide_at_mid_foot_at_even_weight_and_mirror_otherwise():
    rng = np.random.default_rng(5)
    for _ in range(10):
        p1, p2 = _random_stance(rng)
        d = MakeInterFootDecomposition(p1, p2, 0.5, 0.5, CONFIG)
        middle = 0.5 * (p1.position + p2.position)
        np.testing.assert_allclose(d.pose_s.position, middle, atol=1e-14)
        np.testing.assert_allclose(d.pose_d.position, middle, atol=1e-14)
        np.testing.assert_allclose(d.pose_s.rotation(), d.pose_d.rotation(), atol=1e-14)
        d = MakeInterFootDecomposition(p1, p2, 0.8, 0.2, CONFIG)
        np.testing.assert_allclose(d.pose_s.position + d.pose_d.position, 2 * middle)
        np.testing.assert_allclose(
            d.pose_s.position, 0.8 * p1.position + 0.2 * p2.position, atol=1e-14
        )
        # At full weight on foot 1, frame s is foot 1 and frame d is foot 2.
        d = MakeInterFootDecomposition(p1, p2, 1.0, 0.0, CONFIG)
        np.testing.assert_allclose(d.pose_s.rotation(), p1.rotation(), atol=1e-12)
        np.testing.assert_allclose(d.pose_d.position, p2.position, atol=1e-14)


def test_weights_follow_the_cop_and_dead_zone_is_triangular():
    p1 = _pose([0, 0, 0], [0.0, 0.15, 0.0])
    p2 = _pose([0, 0, 0], [0.0, -0.15, 0.0])
    for y, w1 in ((0.15, 1.0), (0.075, 0.75), (0.0, 0.5), (-0.15, 0.0), (0.17, 1.0)):
        dist = weight_distribution([0.02, y, 0.0], p1, p2, SOLE, CONFIG)
        np.testing.assert_allclose([dist.w1, dist.w2], [w1, 1 - w1], atol=1e-12)
        assert dist.cop_inside
        widths = dead_zone_widths(dist.w1, dist.w2, CONFIG)
        np.testing.assert_allclose(
            widths, np.array(CONFIG.dead_zone_max) * (1 - abs(2 * w1 - 1)), atol=1e-12
        )
    outside = weight_distribution([0.5, 0.0, 0.0], p1, p2, SOLE, CONFIG, strict=False)
    assert not outside.cop_inside
    np.testing.assert_allclose(outside.distance_outside, 0.5 - SOLE.half_length)
    with pytest.raises(ValueError, match="outside both feet"):
        weight_distribution([0.5, 0.0, 0.0], p1, p2, SOLE, CONFIG)
    with pytest.raises(ValueError, match="finite"):
        weight_distribution([math.nan, 0.0, 0.0], p1, p2, SOLE, CONFIG)
    with pytest.raises(ValueError, match="w1"):
        MakeInterFootDecomposition(p1, p2, 1.5, -0.5, CONFIG)
    with pytest.raises(ValueError, match="w1 \\+ w2"):
        MakeInterFootDecomposition(p1, p2, 0.5, 0.6, CONFIG)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(base_cost=(1, 1, 1, 1, 1, 0)), "positive definite"),
        (dict(base_cost=-np.eye(6)), "positive definite"),
        (dict(base_cost=(1, 1, 1, 1, 1, math.nan)), "base_cost"),
        (dict(unloaded_floor=0.0), "unloaded_floor"),
        (dict(dead_zone_max=(1, 1, 1, 1, 1, -1)), "dead_zone_max"),
        (dict(load_threshold=0.5), "load_threshold"),
    ],
)
def test_config_rejects_bad_values(kwargs, name):
    with pytest.raises(ValueError, match=name):
        InterFootConfig(**kwargs)


def test_sole_rejects_bad_sizes():
    with pytest.raises(ValueError, match="half_width"):
        FootSole(half_length=0.1, half_width=0.0)
    with pytest.raises(ValueError, match="half_length"):
        FootSole(half_length=math.nan, half_width=0.05)


def _yaw_of(rotation):
    return math.atan2(rotation[1, 0], rotation[0, 0])


@pytest.mark.parametrize("w1", [0.0, 0.2, 0.5, 0.8, 1.0])
def test_frames_s_and_d_orientations_interpolate_the_feet_by_the_shares(w1):
    """Feet yawed a1 and a2 about z: the normalized linear interpolation of
    their quaternions at t is the yaw 2 atan2((1-t) sin(a1/2) + t sin(a2/2),
    (1-t) cos(a1/2) + t cos(a2/2)); frame s is at t = w2 (foot 1's at full
    weight on foot 1), frame d at t = w1 (its mirror image)."""
    a1, a2 = 0.4, -0.3
    p1, p2 = _pose([0, 0, a1], [0.0, 0.12, 0.0]), _pose([0, 0, a2], [0.05, -0.12, 0.0])

    def yaw(t):
        sin = (1 - t) * math.sin(a1 / 2) + t * math.sin(a2 / 2)
        cos = (1 - t) * math.cos(a1 / 2) + t * math.cos(a2 / 2)
        return 2.0 * math.atan2(sin, cos)

    d = MakeInterFootDecomposition(p1, p2, w1, 1.0 - w1, CONFIG)
    for pose, t in ((d.pose_s, 1.0 - w1), (d.pose_d, w1)):
        rotation = pose.rotation()
        np.testing.assert_allclose(_yaw_of(rotation), yaw(t), atol=1e-12)
        np.testing.assert_allclose(rotation[2], [0.0, 0.0, 1.0], atol=1e-12)


def test_each_projection_meets_its_defining_identity_and_not_the_others():
    """Eq. 29's P as printed ("paper") is the Euclidean projector off
    range(X_bar): X_bar^T G[:, 6:] = 0. The Q-orthogonal one ("q_weighted")
    is P = I - X_bar X: X G[:, 6:] = 0. With unequal foot costs each meets
    only its own; both keep G[:, :6] = X_bar with X X_bar = I (eq. 24)."""
    rng = np.random.default_rng(11)
    for _ in range(5):
        p1, p2 = _random_stance(rng)
        paper, weighted = (
            MakeInterFootDecomposition(p1, p2, 0.7, 0.3, CONFIG, projection=p)
            for p in ("paper", "q_weighted")
        )
        for d in (paper, weighted):
            np.testing.assert_allclose(d.G[:, :6], d.X_bar, atol=1e-12)
            np.testing.assert_allclose(d.X @ d.X_bar, np.eye(6), atol=1e-9)
        scale = np.abs(paper.G[:, 6:]).max()
        np.testing.assert_allclose(
            paper.X_bar.T @ paper.G[:, 6:], 0.0, atol=1e-9 * scale
        )
        np.testing.assert_allclose(
            weighted.X @ weighted.G[:, 6:], 0.0, atol=1e-9 * scale
        )
        assert np.abs(paper.X @ paper.G[:, 6:]).max() > 1e-3 * scale
        assert np.abs(weighted.X_bar.T @ weighted.G[:, 6:]).max() > 1e-3 * scale
