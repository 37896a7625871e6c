"""The inter-foot task at its edges: the weight split's generic
(AutoDiffXd) path against the compiled one at its clip points and for
coincident feet, a strict COP far outside, quaternions in opposite
hemispheres, the decomposition's own fields, the foot shares' sum, and the
config's checks at their ends."""

import numpy as np
import pytest
from pydrake.autodiffutils import InitializeAutoDiff

from exo_drake.control.interfoot import (
    FootPose,
    InterFootConfig,
    MakeInterFootDecomposition,
    decomposition,
    weight_distribution,
)
from exo_drake.machine.machine import LoadMachine
from exo_drake.math.spatial_force import values_of

SOLE = LoadMachine().sole
CONFIG = InterFootConfig()
LEVEL = np.array([1.0, 0.0, 0.0, 0.0])
LEFT = FootPose(LEVEL, np.array([0.0, 0.1, 0.0]))
RIGHT = FootPose(LEVEL, np.array([0.0, -0.1, 0.0]))


def _sole_centre(pose):
    return pose.position[:2] + [SOLE.centre_x, SOLE.centre_y]


def _shares(cop, pose1=LEFT, pose2=RIGHT, autodiff=False):
    cop = np.asarray(cop, float)
    if autodiff:  # the generic path: an AutoDiffXd COP
        cop = InitializeAutoDiff(cop).ravel()
    d = weight_distribution(cop, pose1, pose2, SOLE, CONFIG)
    return float(values_of(np.array([d.w1]))[0]), float(values_of(np.array([d.w2]))[0])


@pytest.mark.parametrize(
    "cop",
    [
        _sole_centre(LEFT),  # w2 exactly 0
        _sole_centre(RIGHT),  # w2 exactly 1
        _sole_centre(RIGHT) + [0.0, -0.03],  # beyond foot 2: clipped to 1
        0.5 * (_sole_centre(LEFT) + _sole_centre(RIGHT)) + [0.01, 0.02],
    ],
)
def test_the_generic_split_is_the_compiled_one_at_its_clip_points(cop):
    compiled, generic = _shares(cop), _shares(cop, autodiff=True)
    np.testing.assert_allclose(generic, compiled, rtol=0, atol=1e-12)
    assert all(np.isfinite(generic)) and abs(sum(generic) - 1.0) < 1e-12


def test_coincident_feet_share_the_weight_evenly_on_both_paths():
    for autodiff in (False, True):
        w1, w2 = _shares(_sole_centre(LEFT), LEFT, LEFT, autodiff=autodiff)
        assert (w1, w2) == (0.5, 0.5)


@pytest.mark.parametrize("autodiff", [False, True])
def test_a_strict_cop_far_outside_is_refused_naming_it(autodiff):
    cop = np.array([1.0, 1.0])
    if autodiff:
        cop = InitializeAutoDiff(cop).ravel()
    with pytest.raises(ValueError, match=r"cop_W \[1.0, 1.0\] is .* outside both feet"):
        weight_distribution(cop, LEFT, RIGHT, SOLE, CONFIG)
    relaxed = weight_distribution(
        np.array([1.0, 1.0]), LEFT, RIGHT, SOLE, CONFIG, strict=False
    )
    assert not relaxed.cop_inside


@pytest.mark.parametrize("autodiff", [False, True])
def test_a_foot_quaternion_in_the_other_hemisphere_is_the_same_stance(autodiff):
    # -q is the same rotation: frames s and d, and G, do not change; on the
    # compiled path and on the generic one (AutoDiffXd weights).
    yawed = FootPose(np.array([np.cos(0.2), 0.0, 0.0, np.sin(0.2)]), RIGHT.position)
    flipped = FootPose(-yawed.quaternion_wxyz, yawed.position)
    w1, w2 = 0.7, 0.3
    if autodiff:
        w1, w2 = InitializeAutoDiff(np.array([w1, w2])).ravel()
    a = decomposition(LEFT, yawed, w1, w2, CONFIG, "paper")
    b = decomposition(LEFT, flipped, w1, w2, CONFIG, "paper")
    for frame in ("pose_d", "pose_s"):
        Ra, Rb = (values_of(getattr(x, frame).rotation()) for x in (a, b))
        np.testing.assert_allclose(Rb, Ra, atol=1e-14)
        q = values_of(getattr(a, frame).quaternion_wxyz)
        np.testing.assert_allclose(np.linalg.norm(q), 1.0, rtol=1e-14)
    np.testing.assert_allclose(values_of(b.G), values_of(a.G), atol=1e-12)


@pytest.mark.parametrize("generic", [False, True])
def test_the_decomposition_keeps_its_weights_and_costs_and_the_shares_sum(generic):
    w1, w2 = 0.7, 0.3
    if generic:  # the numpy / AutoDiffXd form, fed AutoDiffXd weights
        w1, w2 = InitializeAutoDiff(np.array([w1, w2])).ravel()
    d = decomposition(LEFT, RIGHT, w1, w2, CONFIG, "paper")
    assert float(values_of(np.array([d.w1]))[0]) == 0.7
    assert float(values_of(np.array([d.w2]))[0]) == 0.3
    Q1, Q2 = CONFIG.foot_costs(0.7, 0.3)
    np.testing.assert_allclose(values_of(d.Q1), Q1, rtol=1e-14)
    np.testing.assert_allclose(values_of(d.Q2), Q2, rtol=1e-14)
    # X X_bar = I: the two feet's parts of f_s add up to f_s.
    total = values_of(d.foot_share(1)) + values_of(d.foot_share(2))
    np.testing.assert_allclose(total, np.eye(6), atol=1e-10)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        # 6 x 6 but not finite: refused as that, before the definiteness test.
        (dict(base_cost=np.full((6, 6), np.nan)), "base_cost must be a finite"),
        (dict(dead_zone_max=(1, 1, 1, 1, 1, np.nan)), "dead_zone_max"),
        (dict(cop_tolerance=-0.01), r"cop_tolerance must be in"),
    ],
)
def test_config_refuses_at_its_ends(kwargs, message):
    with pytest.raises(ValueError, match=message):
        InterFootConfig(**kwargs)


def test_config_accepts_zero_dead_zones_and_a_full_cost_matrix():
    assert InterFootConfig(dead_zone_max=[0.0] * 6).dead_zone_max == [0.0] * 6
    assert InterFootConfig(dead_zone_max=[0.5] * 6).dead_zone_max == [0.5] * 6
    Q0 = np.diag([2.0, 2.0, 2.0, 1.0, 1.0, 1.0]) + 0.1 * np.ones((6, 6))
    np.testing.assert_array_equal(InterFootConfig(base_cost=Q0).base_cost_matrix(), Q0)


def test_weights_are_checked_by_name_and_the_projection_by_its_choices():
    with pytest.raises(ValueError, match="w1"):
        MakeInterFootDecomposition(LEFT, RIGHT, -0.1, 1.1, CONFIG)
    with pytest.raises(ValueError, match="projection must be one of"):
        MakeInterFootDecomposition(LEFT, RIGHT, 0.5, 0.5, CONFIG, projection="mean")
