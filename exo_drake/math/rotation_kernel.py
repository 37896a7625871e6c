"""The rotation matrix of a quaternion, compiled (numba), for the kernels
of the 1 kHz tick (exo_drake.control.interfoot_kernel,
exo_drake.human.operator_kernel): the same arithmetic as
exo_drake.math.spatial_force.rotation_from_quaternion."""

import numpy as np
from numba import njit

__all__ = ["rotation"]


@njit(cache=True)
def rotation(q):
    """R for a quaternion [w, x, y, z] (normalized here)."""
    q = q / np.sqrt(q @ q)
    w, x, y, z = q[0], q[1], q[2], q[3]
    R = np.empty((3, 3))
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = 1 - 2 * (x * x + y * y)
    return R
