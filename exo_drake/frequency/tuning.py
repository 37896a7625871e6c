"""Robust bandwidth tuning per amplification axis (Sec. III-E).

Each backpack axis is taken as the paper's one-DOF model (eqs. 7-9) with
the exoskeleton's task-space inertia at that axis: the feet held on the
ground, the backpack's 6-DOF motion is the null space N of the feet's
Jacobian, and Lambda = (J_a N)^-T (N^T M N) (J_a N)^-1 (kg, kg m^2). The
axis inertia is Lambda_ii (the other axes held by the operator's stiff
backpack springs). A sweep evaluates, for every operator stiffness and
phase lag, pose (knee bend) and payload, the largest bandwidth that keeps
a target human phase margin; the recommendation per axis is the smallest.

The sweep runs through any concurrent.futures.Executor (a process pool by
default; `dask.distributed.Client(address).get_executor()` for a cluster).
This is the one-DOF theory at each pose; exo_drake.frequency.exo_linearization
linearizes the simulated closed-loop diagram itself.
"""

from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, replace

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

from exo_drake.frequency.margins import (
    OneDofCompliance,
    human_phase_margin,
    max_stable_bandwidth,
)
from exo_drake.human.stiffness import ComplexStiffnessHuman
from exo_drake.machine.actuator import ActuatorModel
from exo_drake.machine.exoskeleton import AddExoskeleton
from exo_drake.math.spatial_force import BACKPACK_AXES

__all__ = [
    "task_space_inertia",
    "TuningCase",
    "CaseResult",
    "evaluate_case",
    "sweep_cases",
    "robust_tuning",
    "stability_map",
]


def task_space_inertia(plant_config, knee_bend):
    """Lambda (6 x 6) at the backpack (hip frame, torque first), feet fixed.

    On a machine whose legs leave the hip fewer than six motions with both
    feet still (exo_s8: three, the sagittal ones), the axes it cannot move
    along carry the structure's reaction, not an inertia: their rows and
    columns are inf."""
    exo = AddExoskeleton(DiagramBuilder(), plant_config)
    plant, machine = exo.plant, exo.machine
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, exo.standing_positions(knee_bend, context))
    world, hip = plant.world_frame(), plant.GetFrameByName(machine.hip_frame)
    J_a = plant.CalcJacobianSpatialVelocity(
        context, JacobianWrtVariable.kV, hip, np.zeros(3), world, hip
    )
    J_f = np.vstack(
        [
            plant.CalcJacobianSpatialVelocity(
                context,
                JacobianWrtVariable.kV,
                plant.GetFrameByName(foot.body),
                foot.sole_position,
                world,
                plant.GetFrameByName(foot.body),
            )
            for foot in machine.feet
        ]
    )
    _, sigma, Vt = np.linalg.svd(J_f)
    rank = int(np.sum(sigma > 1e-9 * sigma[0]))
    N = Vt[rank:].T  # the motions that keep both feet still
    M_r = N.T @ plant.CalcMassMatrix(context) @ N
    JN = J_a @ N
    if JN.shape == (6, 6):
        JN_inv = np.linalg.inv(JN)
        return JN_inv.T @ M_r @ JN_inv
    JN_inv = np.linalg.pinv(JN)
    Lam = JN_inv.T @ M_r @ JN_inv
    # An axis the hip cannot move along alone (e_i outside J_a N's range).
    blocked = np.linalg.norm(JN @ JN_inv - np.eye(6), axis=0) > 1e-6
    Lam[blocked, :] = Lam[:, blocked] = np.inf
    return Lam


@dataclass(frozen=True)
class TuningCase:
    axis: str  # one of BACKPACK_AXES
    inertia: float  # kg or kg m^2 (Lambda_ii at the pose)
    stiffness: float  # operator's |K_h| on this axis, N/m or N m/rad
    phase_lag_deg: float  # in (-90, 0)
    knee_bend: float  # rad, the pose
    payload: bool
    alpha0: float
    zeta: float
    actuator: tuple  # (torque_bandwidth rad/s, damping, delay s)
    target_margin_deg: float


@dataclass(frozen=True)
class CaseResult:
    case: TuningCase
    # Largest bandwidth keeping the target margin (0: none can: the margin
    # tends to |phase lag| as the bandwidth goes to 0).
    bandwidth: float

    def as_dict(self):
        return asdict(self.case) | {"bandwidth": self.bandwidth}


def evaluate_case(case):
    """CaseResult of one case (module level: picklable for any executor)."""
    if case.target_margin_deg >= abs(case.phase_lag_deg):
        return CaseResult(case, 0.0)
    compliance = OneDofCompliance(
        case.inertia, case.alpha0, case.zeta, ActuatorModel(*case.actuator)
    )
    human = ComplexStiffnessHuman(case.stiffness, case.phase_lag_deg)
    limit = max_stable_bandwidth(
        compliance, human, target_margin_deg=case.target_margin_deg
    )
    return CaseResult(case, float(limit.bandwidth))


#: The operators, poses and payloads a recommended bandwidth must hold for:
#: operator stiffness x0.5/1/2 of the scenario's, phase lags -35/-45/-60 deg
#: (stiffer and more lagging than the nominal operator), two knee bends
#: (rad), payload off and on.
DEFAULT_SWEEP = dict(
    axes=("ty", "fx", "fz"),
    stiffness_scales=(0.5, 1.0, 2.0),
    phase_lags_deg=(-35.0, -45.0, -60.0),
    knee_bends=(0.2, 0.5),
    payloads=(False, True),
)


def sweep_cases(
    scenario,
    *,
    axes=DEFAULT_SWEEP["axes"],
    stiffness_scales=DEFAULT_SWEEP["stiffness_scales"],
    phase_lags_deg=DEFAULT_SWEEP["phase_lags_deg"],
    knee_bends=DEFAULT_SWEEP["knee_bends"],
    payloads=DEFAULT_SWEEP["payloads"],
    target_margin_deg,
):
    """Every combination as TuningCase, from an ExoScenario's human,
    actuator and amplification shape."""
    a = scenario.actuators
    actuator = (a.torque_bandwidth, a.damping_ratio, a.delay)
    inertia = {}
    for knee in knee_bends:
        for payload in payloads:
            config = replace(scenario.plant, payload_attached=bool(payload))
            inertia[knee, payload] = np.diag(task_space_inertia(config, knee))
    cases = []
    for axis in axes:
        i = BACKPACK_AXES.index(axis)
        if any(np.isinf(d[i]) for d in inertia.values()):
            raise ValueError(
                f"axes: {axis!r} cannot be amplified on this machine: with both "
                "feet down its legs do not let the hip move along it (the "
                "task-space inertia is infinite there)"
            )
        for (knee, payload), diagonal in inertia.items():
            for scale in stiffness_scales:
                for phi in phase_lags_deg:
                    cases.append(
                        TuningCase(
                            axis,
                            float(diagonal[i]),
                            float(scale * scenario.human.stiffness[i]),
                            float(phi),
                            float(knee),
                            bool(payload),
                            scenario.controller.alpha0,
                            scenario.controller.zeta,
                            actuator,
                            float(target_margin_deg),
                        )
                    )
    return cases


def one_dof_predictions(scenario, axes=("ty", "fx", "fz")):
    """lambda_max per axis (rad/s) from the one-DOF model at the task-space
    inertia, for the scenario's own operator, pose and payload (margin 0)."""
    cases = sweep_cases(
        scenario,
        axes=axes,
        stiffness_scales=(1.0,),
        phase_lags_deg=(scenario.human.phase_lag_deg,),
        knee_bends=(scenario.knee_bend(),),
        payloads=(scenario.plant.payload_attached,),
        target_margin_deg=0.0,
    )
    return {case.axis: evaluate_case(case).bandwidth for case in cases}


def robust_tuning(cases, executor=None):
    """(recommended bandwidth per axis, every CaseResult). Runs the cases
    through `executor` (default: a local process pool)."""
    if executor is None:
        with ProcessPoolExecutor() as pool:
            results = list(pool.map(evaluate_case, cases))
    else:
        results = list(executor.map(evaluate_case, cases))
    recommended = {}
    for result in results:
        axis = result.case.axis
        recommended[axis] = min(recommended.get(axis, np.inf), result.bandwidth)
    return recommended, results


def stability_map(case, bandwidths, stiffness_scales):
    """Human phase margin (deg) over a bandwidth x stiffness-scale grid for
    one case's axis, pose and operator phase lag: rows stiffness."""
    compliance = OneDofCompliance(
        case.inertia, case.alpha0, case.zeta, ActuatorModel(*case.actuator)
    )
    margins = np.empty((len(stiffness_scales), len(bandwidths)))
    for j, bandwidth in enumerate(bandwidths):
        C_H = compliance(bandwidth)
        for i, scale in enumerate(stiffness_scales):
            human = ComplexStiffnessHuman(case.stiffness * scale, case.phase_lag_deg)
            margins[i, j] = human_phase_margin(C_H, human).margin_deg
    return margins
