"""The second machine (models/exo_s8.yaml: a URDF, 8 joints, all actuated)
through the pipeline, and the controller's statics for a machine of fewer
than twelve leg joints (exo_drake.control.sbc.model.ReactionMap)."""

import numpy as np
import pytest
from pydrake.solvers import ClarabelSolver, MathematicalProgram
from pydrake.systems.framework import DiagramBuilder

from exo_drake.control.interfoot import (
    InterFootConfig,
    MakeInterFootDecomposition,
    dead_zone_widths,
)
from exo_drake.control.sbc.lp import SharedBodyLP
from exo_drake.control.sbc.model import ExoControllerModel
from exo_drake.diagrams.exo_scenario import ExoScenario
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.simulate_exo import SimulateScenario
from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig

S8 = "package://exo_drake_models/exo_s8.yaml"
CONFIG = ExoPlantConfig(exoskeleton=S8)
STIFFNESS = ExoScenario().human.stiffness
MODEL = ExoControllerModel(CONFIG, STIFFNESS)
EXO = AddExoskeleton(DiagramBuilder(), CONFIG)


def test_the_machine_is_what_its_description_and_urdf_say():
    machine = MODEL.machine
    assert len(machine.joints) == 8 and machine.actuated == machine.joints
    assert machine.passive == {}
    assert EXO.plant.num_velocities() == 6 + 8
    np.testing.assert_allclose(machine.effort_limits, [80, 150, 150, 100] * 2)
    np.testing.assert_allclose(EXO.exoskeleton_mass(), 22.6, rtol=1e-12)
    np.testing.assert_allclose(
        [machine.sole.half_length, machine.sole.half_width], [0.125, 0.045]
    )


def test_operator_stiffness_is_required_below_twelve_joints():
    with pytest.raises(ValueError, match="operator_stiffness"):
        ExoControllerModel(CONFIG)


def test_the_statics_are_the_compliance_weighted_solution():
    """f(tau) against a second solver: the least complementary energy
    1/2 f^T C f subject to the statics J^T f = g_e - S tau (a QP solved by
    MathematicalProgram and Clarabel), whose optimum is the compatible split."""
    q = EXO.standing_positions(0.3)
    reaction = MODEL.reaction_map(q)
    tau = np.random.default_rng(3).uniform(-20.0, 20.0, 8)
    f = reaction.offset + reaction.gain @ tau
    rhs = reaction.g_e - reaction.S @ tau
    np.testing.assert_allclose(reaction.J.T @ f, rhs, atol=1e-8 * np.abs(rhs).max())
    # In y = C^(1/2) f the energy is 1/2 |y|^2 (C spans 1e-8 to 1e-2).
    root = np.sqrt(reaction.compliance)
    prog = MathematicalProgram()
    y = prog.NewContinuousVariables(18, "y")
    prog.AddQuadraticCost(np.eye(18), np.zeros(18), y)
    prog.AddLinearEqualityConstraint(reaction.J.T / root, rhs, y)
    result = ClarabelSolver().Solve(prog)  # interior point, not our algebra
    assert result.is_success()
    f_qp = result.GetSolution(y) / root
    np.testing.assert_allclose(f, f_qp, atol=1e-5 * np.abs(f).max())
    # The structure's internal forces carry no compliance-weighted part.
    Z = reaction.internal_forces
    assert Z.shape == (18, 4)
    np.testing.assert_allclose(Z.T @ (reaction.compliance * f), 0.0, atol=1e-12)


def test_the_lp_predicts_the_compatible_forces_of_its_own_torques():
    q = EXO.standing_positions(0.2)
    poses = MODEL.sole_poses(q)
    config = InterFootConfig()
    for w1 in (0.5, 0.7, 1.0):
        d = MakeInterFootDecomposition(*poses, w1, 1 - w1, config)
        machine = MODEL.machine
        lp = SharedBodyLP(sole=machine.sole, torque_limits=machine.torque_limits())
        reaction = MODEL.reaction_map(q)
        loaded = [w1 > 0.02, w1 < 0.98]
        target = np.array([0.0, -5.0, 0.0, 0.0, 0.0, -20.0])
        lp.update(
            reaction, d.G_inv, target, dead_zone_widths(w1, 1 - w1, config), loaded
        )
        solution = lp.solve()
        assert solution.success
        forces, _ = lp.evaluate(solution.tau)
        np.testing.assert_allclose(solution.forces, forces, atol=1e-6)


@pytest.mark.slow
def test_gravity_compensation_and_the_predicted_split_at_a_short_duration():
    """exo_s8 at zero torque (exo_s8_d1, 1 s) and with the Shared-Body
    Controller at alpha0 = 1 standing 70/30 (1.5 s): gravity compensation
    removes >= 90 % of the zero-torque backpack Fz and Ty; and the
    controller's compatible statics (its predicted foot normal forces)
    agree with Drake's contact solution (the ground's force less the
    operator's plate load) within 2 N of ~110 N."""
    zero = LoadScenario("exo_s8_d1.yaml", data="{simulation: {duration: 1.0}}")
    log0, _ = SimulateScenario(zero)
    scenario = LoadScenario(
        "exo_s8_weight_shift.yaml",
        data="{operator: {keyframes: [{time: 0.0, left_share: 0.7}]}, "
        "simulation: {duration: 1.5, meshcat_replay: false}}",
    )
    log, _ = SimulateScenario(scenario)
    for axis, floor in (("fz", 100.0), ("ty", 5.0)):
        unloaded = log0.mean(f"backpack_{axis}", 0.5)
        assert unloaded > floor  # the machine rests on the operator
        assert abs(log.mean(f"backpack_{axis}", 1.0)) <= 0.1 * unloaded, axis
    for side in ("left", "right"):
        simulated = log[f"grf_{side}_z"][-1] + log[f"operator_force_{side}_z"][-1]
        np.testing.assert_allclose(log[f"sbc_f_{side}_fz"][-1], simulated, atol=2.0)
    # The split follows the operator's 70/30 up to the limit penalty's dead
    # zone (Sec. VI-C; 2 x 0.3 x 40 N on f_d's z-force at 70/30), inside
    # which the LP trades it for the amplification task's x-torque.
    width = dead_zone_widths(0.7, 0.3, scenario.controller.interfoot)[5]
    np.testing.assert_allclose(width, 24.0, rtol=1e-12)  # 40 N x 2 min(w1, w2)
    assert abs(log["sbc_e_interfoot_fz"][-1]) <= width + 1e-6
    share = log["sbc_f_left_fz"][-1] / (
        log["sbc_f_left_fz"][-1] + log["sbc_f_right_fz"][-1]
    )
    assert 0.5 < share <= 0.7 + 1e-9


@pytest.mark.slow
def test_a_symmetric_stance_stays_symmetric_until_pushed_to_the_dead_zones_edge():
    """exo_s8_d4 (ty, fx, fz amplified, the payload, standing still) is
    mirror-symmetric, and both feet carry the same load to roundoff. A
    sideways push of 0.001 N for 10 ms at the backpack decays (the feet
    within 1e-6 N at 1.5 s); one of 0.01 N sends the loop to where the
    inter-foot error sits on the dead zone's edges (InterFootConfig's
    dead_zone_max at even weight: ty 5 N m, fx 20 N, fz 40 N), 30 N or
    more apart between the feet, and there it stays: inside the dead zone
    the task pulls neither way."""
    ends, before = {}, {}
    for push in (0.001, 0.01):
        scenario = LoadScenario(
            "exo_s8_d4.yaml",
            data="{simulation: {duration: 1.5, meshcat_replay: false}, push: "
            f"{{body: torso_interface, force_W: [0, {push}, 0], start: 0.5, "
            "stop: 0.51}}",
        )
        log, _ = SimulateScenario(scenario)
        ends[push] = {c: log[c][-1] for c in log.columns if c.startswith("sbc_")}
        k = np.searchsorted(log.time, 0.5) - 1  # the last sample before the push
        before[push] = log["sbc_f_left_fz"][k] - log["sbc_f_right_fz"][k]
    for push in (0.001, 0.01):  # symmetric to roundoff until pushed
        assert abs(before[push]) < 1e-6, (push, before[push])
    gap = ends[0.001]["sbc_f_left_fz"] - ends[0.001]["sbc_f_right_fz"]
    assert abs(gap) < 1e-6, gap  # the small push decayed
    pushed = ends[0.01]
    assert abs(pushed["sbc_f_left_fz"] - pushed["sbc_f_right_fz"]) > 30.0, pushed
    edges = [abs(pushed[f"sbc_e_interfoot_{axis}"]) for axis in ("ty", "fx", "fz")]
    np.testing.assert_allclose(edges, [5.0, 20.0, 40.0], rtol=1e-9)


def test_task_space_inertia_is_inf_along_the_axes_the_legs_block():
    """With both feet down, exo_s8's legs leave the hip its three sagittal
    motions (x, z, pitch); across the body (y, roll, yaw) the structure
    carries the load and there is no inertia to amplify against."""
    from exo_drake.frequency.tuning import one_dof_predictions, task_space_inertia

    Lam = task_space_inertia(CONFIG, 0.2)
    diagonal = dict(
        zip(("tx", "ty", "tz", "fx", "fy", "fz"), np.diag(Lam), strict=True)
    )
    for axis in ("tx", "tz", "fy"):
        assert np.isinf(diagonal[axis])
    for axis in ("ty", "fx", "fz"):
        assert np.isfinite(diagonal[axis]) and diagonal[axis] > 0
    # A vertical hip motion of the nearly straight legs (0.2 rad knee bend)
    # swings the knees forward several times as fast: more than the mass.
    assert diagonal["fz"] > EXO.exoskeleton_mass()
    limits = one_dof_predictions(LoadScenario("exo_s8_d4.yaml"))
    assert all(np.isfinite(b) and b > 0 for b in limits.values()), limits


@pytest.mark.slow
def test_machine_runs_recomputes_its_rows_from_the_saved_logs(tmp_path):
    """exo-drake machine-runs at 1 s per run (its linearize and tune are
    the programs reproduce's test runs; the tutorial linearizes exo_s8): the
    saved rows are what its logs give again, and the report has them all."""
    import json

    from exo_drake.analysis import machine_runs
    from exo_drake.analysis.cli import main

    out = tmp_path / "machine"
    argv = ["machine-runs", "--out", str(out), "--duration", "1.0", "--no-analyses"]
    status = main(argv)
    saved = json.loads((out / "results.json").read_text())
    # 1 s runs do not settle: some rows fail, and the exit status says so.
    failed = [r["quantity"] for r in saved["rows"] if r["passed"] is False]
    assert status == (1 if failed else 0), failed
    again = machine_runs.machine_results(out, "exo_s8")
    assert [r["quantity"] for r in saved["rows"]] == [r[0] for r in again["rows"]]
    np.testing.assert_allclose(
        [r["ours"] for r in saved["rows"]], [r[1] for r in again["rows"]], rtol=1e-12
    )
    assert set(saved["per_tick"]) == {f"exo_s8_{run}" for run in machine_runs.RUNS}
    assert (out / "report.md").read_text().count("\n| ") == len(saved["rows"]) + 1


def test_the_bandwidth_rows_hold_the_scenario_to_the_recommendation():
    """exo_s8_d4 runs 1.2856 rad/s: a recommendation at or above it passes,
    one below it fails; tune's one-DOF figures are reported, not judged."""
    from exo_drake.analysis.machine_runs import _bandwidth_rows

    bandwidth = LoadScenario("exo_s8_d4.yaml").controller.bandwidth
    linearized = {"ty": bandwidth, "fx": 2.0, "fz": 0.99 * bandwidth}
    rows = _bandwidth_rows("exo_s8", linearized, {"ty": 0.9, "fx": 1.4, "fz": 1.2})
    verdicts = {row[0]: row[3] for row in rows}
    assert verdicts["linearize: recommended bandwidth, ty (rad/s)"] is True
    assert verdicts["linearize: recommended bandwidth, fx (rad/s)"] is True
    assert verdicts["linearize: recommended bandwidth, fz (rad/s)"] is False
    assert verdicts["tune: recommended bandwidth, fz (rad/s)"] is None


def test_committed_urdf_is_what_the_generator_writes():
    import sys
    from pathlib import Path

    models = Path(__file__).resolve().parents[1] / "models"
    sys.path.insert(0, str(models))
    try:
        import make_exo_urdf
    finally:
        sys.path.pop(0)
    assert (models / "exo_s8.urdf").read_text() == make_exo_urdf.make_urdf()


def test_an_axis_the_legs_block_is_refused_by_name():
    from exo_drake.frequency.tuning import sweep_cases

    scenario = LoadScenario("exo_s8_d4.yaml")
    with pytest.raises(ValueError, match="axes: 'tx' cannot be amplified"):
        sweep_cases(scenario, axes=("ty", "tx"), target_margin_deg=30.0)


@pytest.mark.parametrize("machine", ["exo_p5", "exo_s8"])
def test_the_groundings_compliance_is_the_inverse_of_the_point_springs_stiffness(
    machine,
):
    """At each sole, the 6 x 6 stiffness of a rigid sole on isotropic point
    springs k at its contact points r_i (about the sole centre, in the sole
    plane): K = k sum [[S_i^T S_i, S_i^T], [S_i, I]] with S_i = [r_i]x; the
    compliance the LP uses is 1 / its diagonal, after the operator's 1/K_h."""
    from exo_drake.control.sbc.model import grounding_compliance
    from exo_drake.machine.machine import LoadMachine
    from exo_drake.math.spatial_force import skew

    machine = LoadMachine(f"package://exo_drake_models/{machine}.yaml")
    k_h = np.array([300.0, 400.0, 500.0, 2000.0, 3000.0, 4000.0])
    k = machine.description.contact_stiffness
    expected = [1.0 / k_h]
    for foot in machine.feet:
        K = np.zeros((6, 6))
        for r in foot.contact_points_F - foot.sole_position:
            S = skew(r)
            K += k * np.block([[S.T @ S, S.T], [S, np.eye(3)]])
        expected.append(1.0 / np.diag(K))
    np.testing.assert_allclose(
        grounding_compliance(machine, k_h), np.concatenate(expected), rtol=1e-12
    )
    for bad in (k_h[:5], np.r_[k_h[:5], 0.0], np.r_[-1.0, k_h[1:]]):
        with pytest.raises(ValueError, match="operator_stiffness must be 6 values > 0"):
            grounding_compliance(machine, bad)


def test_the_eight_joint_lp_holds_its_compatibility_rows_at_the_optimum():
    """12 - 8 = 4 equality rows Z^T C f = 0 (both signs in G x >= h), and
    every row holds at the optimum."""
    q = EXO.standing_positions(0.2)
    config = InterFootConfig()
    d = MakeInterFootDecomposition(*MODEL.sole_poses(q), 0.6, 0.4, config)
    machine = MODEL.machine
    lp = SharedBodyLP(sole=machine.sole, torque_limits=machine.torque_limits())
    reaction = MODEL.reaction_map(q)
    target = np.array([0.0, -5.0, 0.0, 0.0, 0.0, -20.0])
    lp.update(
        reaction, d.G_inv, target, dead_zone_widths(0.6, 0.4, config), [True, True]
    )
    solution = lp.solve()
    assert solution.success
    G, h = lp.constraint_rows()
    assert G.shape == (h.size, solution.columns.size)
    np.testing.assert_array_less(h - 1e-7, G @ solution.columns)
    # The compatibility rows: the compliance-weighted forces carry no
    # internal-force part (Z^T C f = 0), as in the statics test above.
    Z = reaction.internal_forces
    np.testing.assert_allclose(
        Z.T @ (reaction.compliance * solution.forces), 0.0, atol=1e-8
    )
