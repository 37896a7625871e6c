"""Spatial force vectors and their frame transforms (Featherstone's X^*).

A spatial force F = [tau; f] (Drake's SpatialForce order: torque first) is
a torque about a frame's origin and a force, both expressed in that frame.
The force transform ^B X_A^* re-expresses a spatial force given in frame A
in frame B (rotate, then shift the torque to B's origin):

    f_B   = R_BA f_A
    tau_B = R_BA tau_A + p_BA x (R_BA f_A),      p_BA: A's origin in B.

Every function here accepts float or AutoDiffXd (numpy object) arrays.
"""

import numpy as np
from pydrake.math import inv as _drake_inv

#: Names of a spatial force's entries in SpatialForce order (torque first):
#: the backpack wrench, the human spring and the probe axes.
BACKPACK_AXES = ("tx", "ty", "tz", "fx", "fy", "fz")

__all__ = [
    "BACKPACK_AXES",
    "skew",
    "rotation_from_quaternion",
    "force_transform",
    "inverse_force_transform",
    "relative_pose",
    "matrix_inverse",
    "scalar_value",
    "values_of",
]


def scalar_value(x):
    """The double value of a float or an AutoDiffXd."""
    return float(x.value()) if hasattr(x, "value") else float(x)


def values_of(a):
    """A float array of the values of a float or AutoDiffXd array."""
    a = np.asarray(a)
    if a.dtype == object:
        return np.vectorize(scalar_value, otypes=[float])(a)
    return a.astype(float, copy=False)


def matrix_inverse(M):
    """Inverse for float or AutoDiffXd matrices (np.linalg.inv is float only)."""
    M = np.asarray(M)
    if M.dtype == object:
        return _drake_inv(M)
    return np.linalg.inv(M)


def skew(p):
    """[p]x: skew(p) @ v == cross(p, v)."""
    x, y, z = p
    zero = 0.0 * x
    return np.array([[zero, -z, y], [z, zero, -x], [-y, x, zero]])


def rotation_from_quaternion(q_wxyz):
    """R for a quaternion [w, x, y, z] (normalized here)."""
    q = np.asarray(q_wxyz)
    q = q / np.sqrt(q @ q)
    # Python floats: the same IEEE arithmetic, without numpy's per-scalar cost.
    w, x, y, z = q.tolist() if q.dtype != object else q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def force_transform(R_BA, p_BA):
    """^B X_A^*, the 6x6 map from [tau; f] in A to [tau; f] in B."""
    R_BA = np.asarray(R_BA)
    if R_BA.dtype == object:
        X = np.full((6, 6), 0.0 * R_BA[0, 0], dtype=object)
    else:
        X = np.zeros((6, 6))
    X[:3, :3] = R_BA
    X[3:, 3:] = R_BA
    X[:3, 3:] = skew(p_BA) @ R_BA
    return X


def inverse_force_transform(R_BA, p_BA):
    """^A X_B^* = (^B X_A^*)^-1, in closed form (R^T, -R^T p)."""
    R_AB = np.asarray(R_BA).T
    return force_transform(R_AB, -R_AB @ np.asarray(p_BA))


def relative_pose(R_WA, p_WA, R_WB, p_WB):
    """(R_BA, p_BA): frame A seen from frame B, both given in W."""
    R_BW = np.asarray(R_WB).T
    return R_BW @ np.asarray(R_WA), R_BW @ (np.asarray(p_WA) - np.asarray(p_WB))
