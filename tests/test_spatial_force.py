"""exo_drake.math.spatial_force in float and AutoDiffXd, against Drake's
own RotationMatrix and closed forms."""

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, InitializeAutoDiff
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix

from exo_drake.math.spatial_force import (
    force_transform,
    matrix_inverse,
    rotation_from_quaternion,
    values_of,
)


def test_a_quaternion_of_any_norm_gives_drakes_rotation():
    q = np.array([0.8, -0.2, 0.4, 0.4])
    q /= np.linalg.norm(q)
    expected = RotationMatrix(Quaternion(q)).matrix()
    for scale in (1.0, 2.5, 0.3):  # normalized here, whatever the scale
        np.testing.assert_allclose(
            rotation_from_quaternion(scale * q), expected, rtol=0, atol=1e-14
        )


def test_matrix_inverse_in_float_and_autodiff():
    M = np.array([[2.0, 1.0, 0.0], [0.0, 3.0, 1.0], [1.0, 0.0, 4.0]])
    np.testing.assert_allclose(matrix_inverse(M) @ M, np.eye(3), atol=1e-14)
    # d(M^-1)/dM_00 = -M^-1 E_00 M^-1, with M_00 the one seeded entry.
    seeded = np.array(
        [
            [AutoDiffXd(m, [1.0 if (i, j) == (0, 0) else 0.0]) for j, m in enumerate(r)]
            for i, r in enumerate(M)
        ],
        dtype=object,
    )
    inverse = matrix_inverse(seeded)
    Minv = np.linalg.inv(M)
    np.testing.assert_allclose(values_of(inverse), Minv, atol=1e-14)
    E = np.zeros((3, 3))
    E[0, 0] = 1.0
    gradient = np.array([[x.derivatives()[0] for x in row] for row in inverse])
    np.testing.assert_allclose(gradient, -Minv @ E @ Minv, atol=1e-14)


def test_values_of_an_empty_autodiff_array_is_an_empty_float_array():
    values = values_of(np.array([], dtype=object))
    assert values.shape == (0,) and values.dtype == float


def test_the_autodiff_force_transform_has_exact_zero_blocks():
    # A quarter turn about z: R[0, 0] = 0 exactly. The lower-left block of
    # [R 0; [p]x R R]^T-form is zero, with zero derivatives.
    R = RotationMatrix.MakeZRotation(np.pi / 2).matrix()
    R[np.abs(R) < 1e-15] = 0.0
    R_ad = InitializeAutoDiff(R.reshape(-1)).reshape(3, 3)
    X = force_transform(R_ad, np.array([0.1, -0.2, 0.3]))
    np.testing.assert_array_equal(values_of(X[3:, :3]), np.zeros((3, 3)))
    zero_block = np.vstack([ExtractGradient(X[3:, j]) for j in range(3)])
    np.testing.assert_array_equal(zero_block, 0.0)
    np.testing.assert_allclose(
        values_of(X), force_transform(R, np.array([0.1, -0.2, 0.3])), atol=1e-15
    )
