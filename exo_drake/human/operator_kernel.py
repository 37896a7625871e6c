"""The operator's per-tick float arithmetic, compiled (numba).

BackpackPoseError's pose error and BackpackWrenchToGeneralizedForce's
rotation run at every 1 kHz tick (the first twice: see
exo_drake.analysis.bench.tick), where numpy's per-call cost on 3-vectors
and 3 x 3 matrices outweighed the arithmetic. The same operations as
exo_drake.math.spatial_force.rotation_from_quaternion and the systems'
generic (AutoDiffXd) forms, which the tests compare them with.
"""

import numpy as np
from numba import njit

from exo_drake.math.rotation_kernel import rotation

__all__ = ["pose_error"]


@njit(cache=True)
def pose_error(q, ref):
    """[theta; p] of BackpackPoseError for the base pose q and the
    reference ref (each [qw qx qy qz x y z])."""
    R_WH = rotation(q[:4])
    R = rotation(ref[:4]).T @ R_WH
    out = np.empty(6)
    out[0] = 0.5 * (R[2, 1] - R[1, 2])
    out[1] = 0.5 * (R[0, 2] - R[2, 0])
    out[2] = 0.5 * (R[1, 0] - R[0, 1])
    out[3:] = R_WH.T @ (q[4:7] - ref[4:7])
    return out
