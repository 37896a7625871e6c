"""The Shared-Body Controller LP's per-tick rows, compiled (numba).

SharedBodyLP.update() in double precision: the affine maps f = f_0 + F x
and tau = tau_0 + T x (eqs. 39, 42) and the rows they give the torque
bounds and the contact limits, scaled (exo_drake.control.sbc.scale_rows).
Compiled because the tick runs them 1000 times a second on 6 x 36 to
18 x 37 arrays, where numpy's per-call cost dominated; sbc.py keeps the
same arithmetic for its AutoDiffXd linearization and the tests compare
the two.
"""

import numpy as np
from numba import njit

__all__ = ["affine_maps", "scaled_rows", "contact_rows_both_feet"]


@njit(cache=True)
def affine_maps(JT, g_e, base, joints, G_inv, target, D_a, D_d):
    """(f_0, F, tau_0, T, all finite) of SharedBodyLP._affine_maps: the
    foot forces from [G^-1's f_d rows; the floating base's equilibrium],
    one solve for the offset and the 36 columns."""
    n_cols = D_a.shape[1]
    JT_base = np.empty((base.size, JT.shape[1]))
    for i in range(base.size):
        JT_base[i] = JT[base[i]]
    N = np.empty((12, 12))
    N[:6] = G_inv[6:12]
    N[6:] = JT_base[:, 6:18]
    A = np.ascontiguousarray(JT_base[:, 0:6])
    rhs = np.zeros((12, 1 + n_cols))
    rhs[6:, 0] = g_e[base] - A @ target
    rhs[:6, 1:] = D_d
    rhs[6:, 1:] = -(A @ D_a)
    feet = np.linalg.solve(N, rhs)
    f_0 = np.empty(18)
    f_0[:6], f_0[6:] = target, feet[:, 0]
    f_x = np.empty((18, n_cols))
    f_x[:6], f_x[6:] = D_a, feet[:, 1:]
    JT_joints = np.empty((joints.size, JT.shape[1]))
    for i in range(joints.size):
        JT_joints[i] = JT[joints[i]]
    tau_0 = g_e[joints] - JT_joints @ f_0
    tau_x = -(JT_joints @ f_x)
    finite = (
        np.isfinite(f_0).all()
        and np.isfinite(f_x).all()
        and np.isfinite(tau_0).all()
        and np.isfinite(tau_x).all()
    )
    return f_0, f_x, tau_0, tau_x, finite


@njit(cache=True)
def scaled_rows(rows, lower, upper):
    """scale_rows for rows with a lower and an upper bound."""
    out, lo, hi = rows.copy(), lower.copy(), upper.copy()
    for i in range(rows.shape[0]):
        scale = np.max(np.abs(rows[i]))
        if scale == 0.0:
            scale = 1.0
        out[i] /= scale
        lo[i] /= scale
        hi[i] /= scale
    return out, lo, hi


@njit(cache=True)
def contact_rows_both_feet(C, c, f_0, f_x, shared, loaded):
    """C f_i >= c for f_i = f_0,i + shared_i + F_i x on each loaded foot
    (rows 11 per foot, scaled; an unloaded foot's rows are 0 >= -inf)."""
    n, n_cols = C.shape[0], f_x.shape[1]
    rows = np.zeros((2 * n, n_cols))
    lower = np.full(2 * n, -np.inf)
    for i in range(2):
        if not loaded[i]:
            continue
        foot = slice(6 + 6 * i, 12 + 6 * i)
        block = C @ np.ascontiguousarray(f_x[foot])
        bound = c - C @ (f_0[foot] + shared[6 * i : 6 * i + 6])
        for r in range(n):
            scale = np.max(np.abs(block[r]))
            if scale == 0.0:
                scale = 1.0
            rows[n * i + r] = block[r] / scale
            lower[n * i + r] = bound[r] / scale
    return rows, lower
