"""The inter-foot task's per-tick float arithmetic, compiled (numba).

The same equations as exo_drake.control.interfoot (its docstring has them;
eq. numbers are the paper's), for double-precision inputs only: the control
tick runs them 1000 times a second, where numpy's cost of ~1-2 us per call
on 3 x 3 to 12 x 12 arrays made the task the largest block of the closed
loop (`exo-drake bench --suite tick`). interfoot.py keeps the generic form
(float or AutoDiffXd), which the linearization uses and the tests check
these against.
"""

import numpy as np
from numba import njit

from exo_drake.math.rotation_kernel import rotation

__all__ = ["decomposition_arrays", "weight_share", "distance_outside", "input_fault"]


@njit(cache=True)
def input_fault(values):
    """0 for usable inputs [q1 (4), p1, q2 (4), p2, cop]; 1 when one is not
    finite; 2 when a foot quaternion's norm is outside [0.5, 2]."""
    for v in values:
        if not np.isfinite(v):
            return 1
    for start in (0, 7):
        n = np.sqrt(values[start : start + 4] @ values[start : start + 4])
        if n < 0.5 or n > 2.0:
            return 2
    return 0


@njit(cache=True)
def _nlerp(q1, q2, t):
    if q1 @ q2 < 0:
        q2 = -q2
    q = (1.0 - t) * q1 + t * q2
    return q / np.sqrt(q @ q)


@njit(cache=True)
def _force_transform(R_WB, p_WB, R_WA, p_WA):
    """^B X_A^* of frames A, B given in W (spatial_force.force_transform)."""
    R_BW = np.ascontiguousarray(R_WB.T)
    R = R_BW @ R_WA
    p = R_BW @ (p_WA - p_WB)
    S = np.zeros((3, 3))
    S[0, 1], S[0, 2], S[1, 0] = -p[2], p[1], p[2]
    S[1, 2], S[2, 0], S[2, 1] = -p[0], -p[1], p[0]
    X = np.zeros((6, 6))
    X[:3, :3] = R
    X[3:, 3:] = R
    X[:3, 3:] = S @ R
    return X


@njit(cache=True)
def decomposition_arrays(q1, p1, q2, p2, w1, w2, Q0_inv, eps, paper):
    """Frames s, d and the maps of eqs. 21-29, 42 for foot poses (q_i wxyz,
    p_i) and weights w1 + w2 = 1; Q_i^-1 = Q0^-1 (w_i + eps). Returns
    (q_s, p_s, q_d, p_d, X, Gamma, X_bar, X_tilde^T, G, G^-1)."""
    q_s, q_d = _nlerp(q1, q2, w2), _nlerp(q1, q2, w1)
    p_s, p_d = w1 * p1 + w2 * p2, w2 * p1 + w1 * p2
    R1, R2, R_s, R_d = rotation(q1), rotation(q2), rotation(q_s), rotation(q_d)
    X1 = _force_transform(R_s, p_s, R1, p1)
    X2 = _force_transform(R_s, p_s, R2, p2)
    X = np.empty((6, 12))
    X[:, :6], X[:, 6:] = X1, X2
    Q_inv_XT = np.empty((12, 6))  # Q^-1 X^T by blocks (Q block diagonal)
    Q_inv_XT[:6] = (Q0_inv * (w1 + eps)) @ np.ascontiguousarray(X1.T)
    Q_inv_XT[6:] = (Q0_inv * (w2 + eps)) @ np.ascontiguousarray(X2.T)
    Gamma = np.linalg.inv(X @ Q_inv_XT)
    X_bar = Q_inv_XT @ Gamma
    X_tilde_T = np.empty((12, 6))
    X_tilde_T[:6] = w2 * _force_transform(R1, p1, R_d, p_d)
    X_tilde_T[6:] = -w1 * _force_transform(R2, p2, R_d, p_d)
    if paper:
        X_bar_T = np.ascontiguousarray(X_bar.T)
        P = np.eye(12) - X_bar @ np.linalg.inv(X_bar_T @ X_bar) @ X_bar_T
    else:
        P = np.eye(12) - X_bar @ X
    G = np.empty((12, 12))
    G[:, :6], G[:, 6:] = X_bar, P @ X_tilde_T
    return q_s, p_s, q_d, p_d, X, Gamma, X_bar, X_tilde_T, G, np.linalg.inv(G)


@njit(cache=True)
def weight_share(cop, q1, p1, q2, p2, corners_F, centre_F):
    """(w2, the 8 sole corners in world (x, y)): w2 of the COP's projection
    on the segment between the sole centres, clipped to [0, 1]."""
    points = np.empty((8, 2))
    centres = np.empty((2, 2))
    for i, (q, p) in enumerate(((q1, p1), (q2, p2))):
        R = rotation(q)
        centres[i] = (R @ centre_F + p)[:2]
        points[4 * i : 4 * i + 4] = (corners_F @ np.ascontiguousarray(R.T) + p)[:, :2]
    axis = centres[1] - centres[0]
    length2 = axis @ axis
    if length2 < 1e-12:
        return 0.5, points
    w2 = (cop[:2] - centres[0]) @ axis / length2
    return min(max(w2, 0.0), 1.0), points


@njit(cache=True)
def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


@njit(cache=True)
def distance_outside(points, p):
    """0 inside the convex hull of 2-D points, else the distance to it, m
    (Andrew's monotone chain, counter-clockwise)."""
    n = points.shape[0]
    # Lexicographic (x, then y): a stable sort by y, then by x.
    order = np.argsort(points[:, 1], kind="mergesort")
    order = order[np.argsort(points[order, 0], kind="mergesort")]
    pts = points[order]
    hull = np.empty((2 * n, 2))
    k = 0
    for i in range(n):  # lower chain
        while k >= 2 and _cross(hull[k - 2], hull[k - 1], pts[i]) <= 0:
            k -= 1
        hull[k] = pts[i]
        k += 1
    lower = k + 1
    for i in range(n - 2, -1, -1):  # upper chain
        while k >= lower and _cross(hull[k - 2], hull[k - 1], pts[i]) <= 0:
            k -= 1
        hull[k] = pts[i]
        k += 1
    m = k - 1  # the last point repeats the first
    inside = True
    for i in range(m):
        if _cross(hull[i], hull[(i + 1) % m], p) < -1e-12:
            inside = False
    if inside:
        return 0.0
    best = np.inf
    for i in range(m):
        a, b = hull[i], hull[(i + 1) % m]
        e = b - a
        t = min(max(((p - a) @ e) / (e @ e), 0.0), 1.0)
        gap = a + t * e - p
        best = min(best, np.sqrt(gap @ gap))
    return best


@njit(cache=True)
def task_tick(q1, q2, cop, corners_F, centre_F, Q0_inv, eps, paper, limits):
    """InterFootTask's whole float tick in one call (each step the function
    above of its name): (input_fault's code, G^-1, X_bar, [w1, w2], status
    0 OK / 1 COP outside the support, the dead-zone widths, loaded [0/1 x
    2]). `limits`: [cop_tolerance, load_threshold, dead_zone_max (6)]. On a
    fault (code > 0) the arrays are empty: the caller takes the nominal
    stance."""
    values = np.empty(17)
    values[:7], values[7:14], values[14:] = q1, q2, cop
    code = input_fault(values)
    if code:
        empty = np.empty(0)
        return code, np.empty((0, 0)), np.empty((0, 0)), empty, 0.0, empty, empty
    w2, corners = weight_share(cop, q1[:4], q1[4:], q2[:4], q2[4:], corners_F, centre_F)
    outside = distance_outside(corners, cop[:2].copy())
    w1 = 1.0 - w2
    arrays = decomposition_arrays(
        q1[:4], q1[4:], q2[:4], q2[4:], w1, w2, Q0_inv, eps, paper
    )
    status = 0.0 if outside <= limits[0] else 1.0
    # dead_zone_widths: dead_zone_max * 2 min(w1, w2) (Sec. VI-C)
    widths = limits[2:8] * (2.0 * (w1 if w1 < w2 else w2))
    weights = np.array([w1, w2])
    loaded = np.empty(2)
    for i in range(2):
        loaded[i] = 1.0 if weights[i] > limits[1] else 0.0
    return code, arrays[-1], arrays[6], weights, status, widths, loaded
