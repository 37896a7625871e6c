"""InterFootTask: outputs against the math module, AutoDiff, faults."""

import math

import numpy as np
import pytest
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, ExtractValue

from exo_drake.control.interfoot import (
    FootPose,
    InterFootConfig,
    MakeInterFootDecomposition,
    weight_distribution,
)
from exo_drake.control.interfoot_system import InterFootStatus, InterFootTask
from exo_drake.machine.machine import LoadMachine

#: The paper's machine's sole (models/exo_p5.yaml).
SOLE = LoadMachine().sole

POSE1 = np.array([math.cos(0.1), 0, 0, math.sin(0.1), 0.05, 0.14, 0.0])
POSE2 = np.array([1.0, 0, 0, 0, -0.05, -0.15, 0.02])
OUTPUTS = [
    "foot_force_to_task_map",
    "virtual_split_map",
    "dead_zone_widths",
    "foot_weights",
    "loaded_feet",
    "status",
]


def _context(system, pose1, pose2, cop):
    context = system.CreateDefaultContext()
    system.GetInputPort("pose_WF1").FixValue(context, pose1)
    system.GetInputPort("pose_WF2").FixValue(context, pose2)
    system.GetInputPort("human_cop_W").FixValue(context, cop)
    return context


def test_ports_and_outputs_match_the_math_module():
    system = InterFootTask(SOLE)
    assert [system.get_output_port(i).get_name() for i in range(6)] == OUTPUTS
    cop = np.array([0.0, 0.05, 0.0])
    context = _context(system, POSE1, POSE2, cop)
    p1, p2 = FootPose.from_vector(POSE1), FootPose.from_vector(POSE2)
    dist = weight_distribution(cop, p1, p2, SOLE, InterFootConfig())
    d = MakeInterFootDecomposition(p1, p2, dist.w1, dist.w2, InterFootConfig())
    out = {name: system.GetOutputPort(name).Eval(context) for name in OUTPUTS}
    np.testing.assert_allclose(out["foot_force_to_task_map"].reshape(12, 12), d.G_inv)
    np.testing.assert_allclose(out["virtual_split_map"].reshape(12, 6), d.X_bar)
    np.testing.assert_allclose(out["foot_weights"], [dist.w1, dist.w2])
    np.testing.assert_array_equal(out["loaded_feet"], [1.0, 1.0])
    assert out["status"][0] == InterFootStatus.OK


def test_single_support_marks_the_unloaded_foot():
    system = InterFootTask(SOLE)
    context = _context(system, POSE1, POSE2, POSE2[4:7])  # COP on foot 2
    np.testing.assert_array_equal(
        system.GetOutputPort("loaded_feet").Eval(context), [0, 1]
    )
    np.testing.assert_allclose(
        system.GetOutputPort("dead_zone_widths").Eval(context), 0.0
    )


def test_autodiff_map_derivative_matches_central_differences():
    system = InterFootTask(SOLE)
    ad = system.ToAutoDiffXd()
    cop = np.array([0.01, 0.03, 0.0])
    context = ad.CreateDefaultContext()
    ad.GetInputPort("pose_WF1").FixValue(
        context, [AutoDiffXd(v, np.zeros(2)) for v in POSE1]
    )
    ad.GetInputPort("pose_WF2").FixValue(
        context, [AutoDiffXd(v, np.zeros(2)) for v in POSE2]
    )
    seeded = [AutoDiffXd(cop[i], np.eye(3)[i, :2]) for i in range(3)]
    ad.GetInputPort("human_cop_W").FixValue(context, seeded)
    value = ad.GetOutputPort("foot_force_to_task_map").Eval(context)
    gradient = ExtractGradient(value)
    h = 1e-6

    def map_at(c):
        ctx = _context(system, POSE1, POSE2, c)
        return system.GetOutputPort("foot_force_to_task_map").Eval(ctx)

    for k in range(2):
        step = np.eye(3)[k] * h
        numeric = (map_at(cop + step) - map_at(cop - step)) / (2 * h)
        np.testing.assert_allclose(gradient[:, k], numeric, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(
        ExtractValue(value).ravel(), map_at(cop), rtol=1e-10, atol=1e-14
    )


def test_faults_give_finite_outputs_and_a_status():
    system = InterFootTask(SOLE, nominal_pose1=POSE1, nominal_pose2=POSE2)
    context = _context(system, POSE1, POSE2, [0.6, 0.0, 0.0])
    assert system.GetOutputPort("status").Eval(context)[0] == (
        InterFootStatus.COP_OUTSIDE_SUPPORT
    )
    assert np.all(
        np.isfinite(system.GetOutputPort("foot_force_to_task_map").Eval(context))
    )
    bad = POSE2.copy()
    bad[5] = math.nan
    context = _context(system, POSE1, bad, [0.0, 0.0, 0.0])
    assert (
        system.GetOutputPort("status").Eval(context)[0]
        == InterFootStatus.NON_FINITE_INPUT
    )
    for name in OUTPUTS:
        assert np.all(np.isfinite(system.GetOutputPort(name).Eval(context)))
    np.testing.assert_array_equal(
        system.GetOutputPort("loaded_feet").Eval(context), [1, 1]
    )
    np.testing.assert_allclose(system.GetOutputPort("foot_weights").Eval(context), 0.5)


def test_construction_errors_name_the_argument():
    with pytest.raises(ValueError, match="nominal_pose1"):
        InterFootTask(SOLE, nominal_pose1=(1, 0, 0, 0, 0, 0))
    with pytest.raises(ValueError, match="nominal_pose2"):
        InterFootTask(SOLE, nominal_pose2=(2, 0, 0, 0, 0, 0, 0))
    with pytest.raises(ValueError, match="projection"):
        InterFootTask(SOLE, projection="oblique")
    with pytest.raises(ValueError, match="config"):
        InterFootTask(SOLE, config={"unloaded_floor": 1})
