"""Robust tuning: the task-space inertia against the plant's kinetic energy,
each case's bandwidth against the margin it promises, and the sweep on a
Dask LocalCluster against a local pool."""

import json

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.frequency.margins import OneDofCompliance, human_phase_margin
from exo_drake.frequency.tuning import (
    TuningCase,
    evaluate_case,
    robust_tuning,
    sweep_cases,
    task_space_inertia,
)
from exo_drake.human.stiffness import ComplexStiffnessHuman
from exo_drake.machine.actuator import ActuatorModel
from exo_drake.machine.exoskeleton import SIDES, AddExoskeleton

SCENARIO = LoadScenario("vi_d4.yaml")


def test_task_space_inertia_is_the_kinetic_energy_of_a_feet_fixed_motion():
    from pydrake.multibody.tree import JacobianWrtVariable

    Lam = task_space_inertia(SCENARIO.plant, 0.3)
    np.testing.assert_allclose(Lam, Lam.T, rtol=1e-9, atol=1e-9)
    assert np.all(np.linalg.eigvalsh(Lam) > 0)
    exo = AddExoskeleton(DiagramBuilder(), SCENARIO.plant)
    plant = exo.plant
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, exo.standing_positions(0.3, context))
    hip = plant.GetFrameByName("hip")
    J_a = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, hip, np.zeros(3), plant.world_frame(), hip
    )
    J_f = np.vstack(
        [
            plant.CalcJacobianSpatialVelocity(
                context,
                JacobianWrtVariable.kV,
                plant.GetFrameByName(f"{s}_foot"),
                np.zeros(3),
                plant.world_frame(),
                plant.world_frame(),
            )
            for s in SIDES
        ]
    )
    rng = np.random.default_rng(3)
    for _ in range(3):
        V = rng.normal(size=6)
        # The generalized velocity that moves the hip by V with both feet
        # still: least squares on [J_a; J_f] v = [V; 0] (exact: 18 x 18).
        v = np.linalg.solve(np.vstack([J_a, J_f]), np.concatenate([V, np.zeros(12)]))
        plant.SetVelocities(context, v)
        np.testing.assert_allclose(
            0.5 * V @ Lam @ V, plant.CalcKineticEnergy(context), rtol=1e-8
        )


def _case(**changes):
    base = dict(
        axis="ty",
        inertia=2.5,
        stiffness=400.0,
        phase_lag_deg=-45.0,
        knee_bend=0.2,
        payload=True,
        alpha0=3.0,
        zeta=0.7,
        actuator=(2 * np.pi * 20.0, 0.7, 0.003),
        target_margin_deg=30.0,
    )
    return TuningCase(**(base | changes))


def test_a_case_bandwidth_keeps_its_target_margin_and_no_more():
    case = _case()
    result = evaluate_case(case)
    compliance = OneDofCompliance(
        case.inertia, case.alpha0, case.zeta, ActuatorModel(*case.actuator)
    )
    human = ComplexStiffnessHuman(case.stiffness, case.phase_lag_deg)
    at = human_phase_margin(compliance(result.bandwidth), human).margin_deg
    above = human_phase_margin(compliance(1.05 * result.bandwidth), human).margin_deg
    assert at >= 30.0 - 1e-6 and above < 30.0
    # A target at or above |phase lag| cannot be kept by any bandwidth.
    assert evaluate_case(_case(phase_lag_deg=-20.0)).bandwidth == 0.0


@pytest.mark.slow
def test_the_sweep_on_a_dask_cluster_matches_a_local_pool():
    # The test extra installs it (pyproject): a missing one is a failure.
    import distributed

    cases = sweep_cases(
        SCENARIO,
        axes=("ty", "fz"),
        stiffness_scales=(0.5, 1.0),
        phase_lags_deg=(-40.0,),
        knee_bends=(0.2,),
        payloads=(True,),
        target_margin_deg=30.0,
    )
    local, local_results = robust_tuning(cases)
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote, remote_results = robust_tuning(cases, client.get_executor())
    assert local == remote
    assert [r.bandwidth for r in local_results] == [r.bandwidth for r in remote_results]
    # The recommendation is the worst case: the softer operator, per axis.
    for axis in ("ty", "fz"):
        worst = min(r.bandwidth for r in local_results if r.case.axis == axis)
        assert local[axis] == worst > 0.0


@pytest.mark.slow
def test_tune_command_writes_the_cases_and_the_stability_map(tmp_path):
    from exo_drake.analysis.cli import main

    out = tmp_path / "tune"
    argv = ["tune", "--axes", "ty", "--phase-lags", "-40", "--stiffness-scales", "1"]
    assert main(argv + ["--out", str(out)]) == 0
    data = json.loads((out / "tuning.json").read_text())
    assert len(data["cases"]) == 4  # 2 poses x 2 payloads
    assert data["recommended"]["ty"] == min(c["bandwidth"] for c in data["cases"])
    assert (out / "stability_map.png").read_bytes()[:4] == b"\x89PNG"
