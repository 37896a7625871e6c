"""The compiled per-tick forms (numba) against the generic ones they
replace in double precision, and against closed forms."""

import numpy as np
import pytest
from pydrake.autodiffutils import InitializeAutoDiff

from exo_drake.control import interfoot
from exo_drake.control.interfoot import (
    FootPose,
    InterFootConfig,
    decomposition,
    weight_distribution,
)
from exo_drake.control.interfoot_kernel import distance_outside
from exo_drake.control.interfoot_system import InterFootTask
from exo_drake.control.sbc.lp import SharedBodyLP
from exo_drake.control.sbc.model import ExoControllerModel
from exo_drake.human.operator import BackpackPoseError, BackpackWrenchToGeneralizedForce
from exo_drake.machine.exoskeleton import ExoPlantConfig
from exo_drake.machine.feet import FootSole
from exo_drake.math.spatial_force import values_of

SOLE = FootSole(0.13, 0.055, 0.02, 0.0)
RNG = np.random.default_rng(7)


def _pose(rng, y):
    q = np.array([1.0, *rng.uniform(-0.15, 0.15, 3)])
    q /= np.linalg.norm(q)
    return FootPose(q, np.array([rng.uniform(-0.2, 0.2), y, rng.uniform(0, 0.05)]))


def _autodiff(*poses, cop=None):
    """The poses (and a COP) in AutoDiffXd with one derivative vector over
    all of them (Drake's AutoDiff needs the same size throughout)."""
    parts = [np.concatenate([p.quaternion_wxyz, p.position]) for p in poses]
    ad = InitializeAutoDiff(np.concatenate([*parts, [] if cop is None else cop]))
    ad = ad.ravel()
    out = [FootPose.from_vector(ad[7 * k : 7 * k + 7]) for k in range(len(poses))]
    return (*out, ad[7 * len(poses) :]) if cop is not None else tuple(out)


def _values(x):
    return values_of(x) if np.asarray(x).dtype == object else np.asarray(x)


@pytest.mark.parametrize("projection", ["paper", "q_weighted"])
def test_the_compiled_decomposition_is_the_generic_one(projection):
    """The double-precision tick (interfoot_kernel) against the same
    equations evaluated in AutoDiffXd (the generic numpy path), on random
    foot placements and weight splits: equal to rounding."""
    config = InterFootConfig()
    for _ in range(20):
        pose1, pose2 = _pose(RNG, 0.1), _pose(RNG, -0.1)
        w1 = float(RNG.choice([0.0, 1.0, RNG.uniform()]))
        ours = decomposition(pose1, pose2, w1, 1.0 - w1, config, projection)
        theirs = decomposition(
            *_autodiff(pose1, pose2), w1, 1.0 - w1, config, projection
        )
        for name in ("X", "Gamma", "X_bar", "X_tilde", "G", "G_inv"):
            a, b = getattr(ours, name), _values(getattr(theirs, name))
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())
        for frame in ("pose_s", "pose_d"):
            np.testing.assert_allclose(
                getattr(ours, frame).position,
                _values(getattr(theirs, frame).position),
                atol=1e-14,
            )
        np.testing.assert_allclose(ours.G @ ours.G_inv, np.eye(12), atol=1e-9)


def test_the_compiled_weight_share_and_support_are_the_generic_ones():
    config = InterFootConfig()
    outside = 0
    for _ in range(40):
        pose1, pose2 = _pose(RNG, 0.1), _pose(RNG, -0.1)
        cop = np.array([*RNG.uniform([-0.3, -0.3], [0.3, 0.3]), 0.0])
        ours = weight_distribution(cop, pose1, pose2, SOLE, config, strict=False)
        ad1, ad2, ad_cop = _autodiff(pose1, pose2, cop=cop)
        theirs = weight_distribution(
            ad_cop,
            ad1,
            ad2,
            SOLE,
            config,
            strict=False,
        )
        np.testing.assert_allclose(ours.w2, _values(theirs.w2), atol=1e-14)
        assert ours.cop_inside == theirs.cop_inside
        np.testing.assert_allclose(
            ours.distance_outside, theirs.distance_outside, atol=1e-14
        )
        outside += not ours.cop_inside
    assert 5 <= outside <= 35  # both branches were exercised


def test_the_compiled_hull_distance_is_the_python_one_and_a_closed_form():
    # The unit square: inside, on an edge, beyond an edge and a corner.
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [1, 0]], float)
    for p, distance in (
        ((0.3, 0.6), 0.0),
        ((1.0, 0.5), 0.0),
        ((1.5, 0.5), 0.5),
        ((2.0, 2.0), np.sqrt(2.0)),
    ):
        np.testing.assert_allclose(
            distance_outside(square, np.array(p)), distance, atol=1e-15
        )
    for _ in range(200):
        points = RNG.uniform(-1, 1, (8, 2))
        p = RNG.uniform(-2, 2, 2)
        np.testing.assert_allclose(
            distance_outside(points, p),
            interfoot._distance_outside(points, p),
            atol=1e-14,
        )


@pytest.mark.parametrize("projection", ["paper", "q_weighted"])
def test_the_compiled_task_tick_is_the_autodiff_systems(projection):
    """InterFootTask's float tick (interfoot_kernel.task_tick, one call)
    against its AutoDiffXd form (the generic numpy path), every output, on
    random placements with the COP anywhere from inside both soles to far
    outside (so both statuses, both single supports and the dead zones'
    min(w1, w2) branches come up), and a non-finite and a zero quaternion
    (the nominal stance, status and all)."""
    system = InterFootTask(SOLE, projection=projection)
    autodiff = system.ToAutoDiffXd()
    statuses, loaded = set(), set()
    cases = []
    for _ in range(30):
        pose1, pose2 = _pose(RNG, 0.1), _pose(RNG, -0.1)
        cop = np.array([*RNG.uniform([-0.25, -0.3], [0.25, 0.3]), 0.0])
        cases.append((_vector(pose1), _vector(pose2), cop))
    bad = cases[0][1].copy()
    bad[5] = np.nan
    cases.append((cases[0][0], bad, cases[0][2]))
    bad = cases[0][1].copy()
    bad[:4] = 0.0
    cases.append((cases[0][0], bad, cases[0][2]))
    for q1, q2, cop in cases:
        ours = _system_outputs(system, q1, q2, cop)
        theirs = _system_outputs(autodiff, q1, q2, cop)
        for name, value in ours.items():
            np.testing.assert_allclose(
                value, _values(theirs[name]), rtol=1e-9, atol=1e-9, err_msg=name
            )
        statuses.add(int(ours["status"][0]))
        loaded.add(tuple(ours["loaded_feet"]))
    assert statuses == {0, 1, 2, 3}
    assert {(0.0, 1.0), (1.0, 0.0), (1.0, 1.0)} <= loaded


def _vector(pose):
    return np.concatenate([pose.quaternion_wxyz, pose.position])


def _system_outputs(system, q1, q2, cop):
    context = system.CreateDefaultContext()
    for name, value in (("pose_WF1", q1), ("pose_WF2", q2), ("human_cop_W", cop)):
        system.GetInputPort(name).FixValue(context, value)
    return {
        system.get_output_port(i).get_name(): system.get_output_port(i).Eval(context)
        for i in range(system.num_output_ports())
    }


def test_the_lp_affine_maps_are_the_statics_of_eq_43():
    """f_0 + F x and tau_0 + T x from the compiled maps satisfy the
    reaction map's closed form f(tau) = J^-T (g_e - S tau) (eq. 43) for any
    columns x, and G^-1's f_d rows of the foot forces are e_d = D_d x."""
    model = ExoControllerModel(ExoPlantConfig())
    machine = model.machine
    lp = SharedBodyLP(sole=machine.sole, torque_limits=machine.torque_limits())
    q = model.plant.GetPositions(model.context).copy()
    q[0] = 1.0
    q[7:] = RNG.uniform(-0.3, 0.3, q.size - 7)
    reaction = model.reaction_map(q)
    poses = model.sole_poses(q)
    d = decomposition(*poses, 0.4, 0.6, InterFootConfig(), "paper")
    target = RNG.uniform(-20, 20, 6)
    lp.update(reaction, d.G_inv, target, np.full(6, 2.0), [True, True])
    for _ in range(5):
        x = RNG.uniform(0, 3, 36)
        tau, forces, errors = lp.outputs(x)
        np.testing.assert_allclose(
            forces, reaction.offset + reaction.gain @ tau, rtol=1e-8, atol=1e-7
        )
        e_d = x[12:18] - x[18:24] + x[24:30] - x[30:36]
        np.testing.assert_allclose(errors[:6], e_d, atol=1e-8)
        np.testing.assert_allclose(forces[:6], target + x[:6] - x[6:12], atol=1e-12)


def test_the_compiled_compatibility_rows_are_z_transpose_c_of_the_statics():
    """Z^T C (f_0 + F x) = 0 with Z spanning null(J^T) (ReactionMap's
    internal forces), scaled as scale_rows scales: the compiled rows of a
    machine of fewer than twelve joints against the numpy form."""
    from exo_drake.control.sbc.kernel import compatibility_rows
    from exo_drake.control.sbc.lp import scale_rows
    from exo_drake.control.sbc.model import ReactionMap

    J = RNG.normal(size=(18, 14))
    compliance = RNG.uniform(1e-6, 1e-3, 18)
    f_0, f_x = RNG.normal(size=18), RNG.normal(size=(18, 36))
    reaction = ReactionMap(J, np.zeros(14), np.zeros((14, 8)), np.arange(6), compliance)
    ZC = reaction.internal_forces.T * compliance
    expected = scale_rows(ZC @ f_x, -ZC @ f_0)
    rows, rhs = compatibility_rows(np.ascontiguousarray(J.T), compliance, f_0, f_x)
    np.testing.assert_allclose(rows, expected[0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(rhs, expected[1], rtol=0, atol=1e-14)
    for _ in range(3):  # a column vector meets the rows iff it is compatible
        x = RNG.normal(size=36)
        residual = ZC @ (f_0 + f_x @ x)
        scale = np.abs(ZC @ f_x).max(axis=1)
        np.testing.assert_allclose(rows @ x - rhs, residual / scale, atol=1e-12)


def test_the_compiled_backpack_blocks_are_their_autodiff_forms():
    """BackpackPoseError's and BackpackWrenchToGeneralizedForce's float
    ticks (operator_kernel) against their AutoDiffXd forms (the generic
    numpy path) on random base poses, references and wrenches, quaternions
    off unit norm included (both normalize)."""
    nx, q0, nv, v0 = 25, 0, 18, 0
    error = BackpackPoseError(nx, q0)
    wrench = BackpackWrenchToGeneralizedForce(nx, nv, q0, v0)
    for _ in range(30):
        x = RNG.normal(size=nx)
        x[:4] *= RNG.uniform(0.5, 2.0) / np.linalg.norm(x[:4])
        reference = np.concatenate([RNG.normal(size=4), RNG.normal(size=3)])
        w = RNG.normal(size=6) * 50.0
        for system, second in ((error, reference), (wrench, w)):
            ours = _evaluated(system, x, second)
            theirs = _evaluated(system.ToAutoDiffXd(), x, second)
            np.testing.assert_allclose(ours, _values(theirs), rtol=1e-13, atol=1e-13)


def _evaluated(system, *inputs):
    context = system.CreateDefaultContext()
    for i, value in enumerate(inputs):
        system.get_input_port(i).FixValue(context, value)
    return system.get_output_port().Eval(context)


def test_the_compiled_null_space_spans_what_the_svd_spans():
    """null_space (Householder QR) against numpy's SVD: orthonormal columns,
    J^T Z = 0, and the same orthogonal projector Z Z^T as the last right
    singular vectors, for the shapes of machines of 6 to 11 leg joints
    (J^T of 12 to 17 rows, 18 columns) and a badly scaled one."""
    from exo_drake.control.sbc.kernel import null_space

    for n in range(12, 18):
        for scale in (1.0, 1e-4):
            JT = RNG.normal(size=(n, 18)) * np.logspace(0, np.log10(scale), 18)
            Z = null_space(JT)
            _, _, Vt = np.linalg.svd(JT)
            V = Vt[n:].T
            assert Z.shape == (18, 18 - n)
            np.testing.assert_allclose(Z.T @ Z, np.eye(18 - n), rtol=0, atol=1e-14)
            np.testing.assert_allclose(JT @ Z, 0.0, rtol=0, atol=1e-14)
            np.testing.assert_allclose(Z @ Z.T, V @ V.T, rtol=0, atol=1e-12)
