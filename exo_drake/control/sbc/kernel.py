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

__all__ = [
    "affine_maps",
    "scaled_rows",
    "contact_rows_both_feet",
    "tick_rows",
    "certified_vertex",
    "basis_at",
    "null_space",
    "compatibility_rows",
]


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


@njit(cache=True)
def tick_rows(
    JT, g_e, base, joints, G_inv, target, D_a, D_d, limit, C, c, shared, loaded, C_g
):
    """One tick's LP data in one call (the kernels above, in order):
    (f_0, F, tau_0, T, all finite, rows, lower, upper), the rows being the
    n torque bounds -limit <= tau_0 + T x <= limit, the 11 contact rows of
    each foot (loaded: per foot, whether its rows bind), and for a machine
    of fewer than twelve joints (`C_g`: its groundings' compliance, else
    empty) the 12 - n compatibility rows as equalities, all scaled."""
    f_0, f_x, tau_0, tau_x, finite = affine_maps(
        JT, g_e, base, joints, G_inv, target, D_a, D_d
    )
    torque, torque_lower, torque_upper = scaled_rows(
        tau_x, -limit - tau_0, limit - tau_0
    )
    contact, contact_lower = contact_rows_both_feet(C, c, f_0, f_x, shared, loaded)
    n, m = torque.shape[0], contact.shape[0]
    k = JT.shape[1] - JT.shape[0] if C_g.size else 0
    rows = np.empty((n + m + k, torque.shape[1]))
    rows[:n], rows[n : n + m] = torque, contact
    lower, upper = np.empty(n + m + k), np.full(n + m + k, np.inf)
    lower[:n], lower[n : n + m] = torque_lower, contact_lower
    upper[:n] = torque_upper
    if k:
        equal, rhs = compatibility_rows(JT, C_g, f_0, f_x)
        rows[n + m :], lower[n + m :], upper[n + m :] = equal, rhs, rhs
    return f_0, f_x, tau_0, tau_x, finite, rows, lower, upper


#: The warm start's tolerances: primal feasibility (relative to 1 + |bound|,
#: on rows scaled to a largest coefficient of 1) and the multipliers'
#: sign (absolute; Table V's smallest weight is 1e-6). With 1e-9 the
#: certified vertices of the closed-loop runs matched Clp's to 1e-13.
PRIMAL_TOLERANCE = 1e-9
DUAL_TOLERANCE = 1e-9
#: An equality row's (the compatibility rows, lower = upper) primal
#: tolerance: Clp's own primal tolerance (1e-7), which its answer would
#: meet. A vertex of the column bounds alone (a standing tick) meets them
#: only to the roundoff of their right-hand side, -Z^T C f_0 (from an SVD
#: each tick): on exo_s8 1e-9 to 2e-7, which failed 87 % of its ticks'
#: certifications at PRIMAL_TOLERANCE and sent them to Clp.
EQUALITY_TOLERANCE = 1e-7


@njit(cache=True)
def _constraint(A, lower, upper, col_upper, k):
    """(a, b) of constraint k, a x >= b: k indexes [rows >= lower (m);
    -rows >= -upper (m); x >= 0 (n); -x >= -col_upper (n)]."""
    m, n = A.shape
    a = np.zeros(n)
    if k < m:
        a[:] = A[k]
        return a, lower[k]
    if k < 2 * m:
        a[:] = -A[k - m]
        return a, -upper[k - m]
    if k < 2 * m + n:
        a[k - 2 * m] = 1.0
        return a, 0.0
    a[k - 2 * m - n] = -1.0
    return a, -col_upper[k - 2 * m - n]


@njit(cache=True)
def _basis_rows(A, lower, upper, col_upper, basis):
    """(M, b, whether every bound is finite): the constraints `basis`
    (indices as in _constraint) as M x >= b."""
    n = A.shape[1]
    M, b = np.zeros((n, n)), np.zeros(n)
    for i in range(n):
        M[i], b[i] = _constraint(A, lower, upper, col_upper, basis[i])
    return M, b, np.isfinite(b).all()


@njit(cache=True)
def _bound_vertex(m, n, col_upper, cost, basis):
    """(x, y) of a basis of column bounds alone, one per column (M a signed
    permutation: a standing tick's optimum, every column at a bound), in
    closed form: x_j = 0 or col_upper_j, y_i = +-cost_j. The same values as
    the general solve, whose inverse of such an M is exact, zeros +0.0 as
    its sums give them. Empty arrays for any other basis (and an infinite
    bound, which the general path refuses)."""
    x, y = np.zeros(n), np.zeros(n)
    seen = np.zeros(n, np.bool_)
    for i in range(n):
        k = basis[i] - 2 * m
        if k < 0:  # a row of A
            return np.empty(0), np.empty(0)
        j = k if k < n else k - n
        if seen[j]:  # two bounds of one column: singular, the general solve
            return np.empty(0), np.empty(0)
        seen[j] = True
        if k < n:  # x_j >= 0
            y[i] = cost[j] + 0.0
        elif not np.isfinite(col_upper[j]):  # no such bound: not a vertex
            return np.empty(0), np.empty(0)
        else:  # -x_j >= -col_upper_j
            x[j] = col_upper[j] + 0.0
            y[i] = 0.0 - cost[j]
    return x, y


@njit(cache=True)
def certified_vertex(A, lower, upper, col_upper, cost, basis):
    """(certified, x): the vertex of `basis` (n constraint indices, see
    _constraint) for min cost x s.t. lower <= A x <= upper, 0 <= x <=
    col_upper, and whether it is an optimum: x meets every constraint
    (PRIMAL_TOLERANCE), and cost = M^T y with y >= -DUAL_TOLERANCE, except
    on an equality row (lower = upper), whose multiplier is free. Then
    cost x = y b <= cost x' for every feasible x' (weak duality): the
    LP's optimum, with no simplex pivot. Raises LinAlgError for a
    singular basis."""
    m, n = A.shape
    x = np.zeros(n)
    for i in range(n):
        if basis[i] < 0 or basis[i] >= 2 * (m + n):
            return False, x
    x, y = _bound_vertex(m, n, col_upper, cost, basis)
    if x.size == 0:  # (the closed form meets M x = b, M^T y = cost exactly)
        M, b, finite = _basis_rows(A, lower, upper, col_upper, basis)
        if not finite:
            return False, np.zeros(n)
        # One factorization for both solves: M x = b, M^T y = cost.
        M_inv = np.linalg.inv(M)
        MT = np.ascontiguousarray(M.T)
        x = M_inv @ b
        y = np.ascontiguousarray(M_inv.T) @ cost
        for i in range(n):  # the solves' own accuracy (a near-singular M)
            if abs(M[i] @ x - b[i]) > PRIMAL_TOLERANCE * (1.0 + abs(b[i])):
                return False, x
            if abs(MT[i] @ y - cost[i]) > DUAL_TOLERANCE * (1.0 + abs(cost[i])):
                return False, x
    for i in range(n):
        k = basis[i]
        row = k if k < m else k - m
        free = k < 2 * m and lower[row] == upper[row]
        if y[i] < -DUAL_TOLERANCE and not free:
            return False, x
    ax = A @ x
    for r in range(m):
        tolerance = EQUALITY_TOLERANCE if lower[r] == upper[r] else PRIMAL_TOLERANCE
        if ax[r] < lower[r] - tolerance * (1.0 + abs(lower[r])):
            return False, x
        if ax[r] > upper[r] + tolerance * (1.0 + abs(upper[r])):
            return False, x
    for j in range(n):
        if x[j] < -PRIMAL_TOLERANCE:
            return False, x
        if x[j] > col_upper[j] + PRIMAL_TOLERANCE * (1.0 + abs(col_upper[j])):
            return False, x
    return True, x


def basis_vertex(A, lower, upper, col_upper, basis):
    """The vertex of `basis` (as certified_vertex computes it) whether or
    not it is feasible or optimal, or None: a basis with an invalid index,
    an infinite bound or a singular matrix. The LP's solution with its
    active set held (SharedBodyLP.solve_weighted's `hold`)."""
    m, n = A.shape
    basis = np.asarray(basis)
    if basis.shape != (n,) or np.any((basis < 0) | (basis >= 2 * (m + n))):
        return None
    x, _ = _bound_vertex(m, n, col_upper, np.zeros(n), basis)
    if x.size:
        return x
    M, b, finite = _basis_rows(A, lower, upper, col_upper, basis)
    if not finite:
        return None
    try:
        x = np.linalg.inv(M) @ b
    except np.linalg.LinAlgError:
        return None
    return x if np.isfinite(x).all() else None


@njit(cache=True)
def basis_at(A, lower, upper, col_upper, x, multipliers):
    """n linearly independent constraints active at x (indices as in
    _constraint), those of the largest multipliers first (an optimal basis
    when x and the multipliers are an optimum's), or all -1 when fewer are
    active. `multipliers`: one per constraint index, >= 0."""
    m, n = A.shape
    ax = A @ x
    K = 2 * (m + n)
    slack = np.full(K, np.inf)
    for r in range(m):
        if np.isfinite(lower[r]):
            slack[r] = abs(ax[r] - lower[r]) / (1.0 + abs(lower[r]))
        if np.isfinite(upper[r]):
            slack[m + r] = abs(ax[r] - upper[r]) / (1.0 + abs(upper[r]))
    for j in range(n):
        slack[2 * m + j] = abs(x[j])
        if np.isfinite(col_upper[j]):
            slack[2 * m + n + j] = abs(x[j] - col_upper[j]) / (1.0 + col_upper[j])
    order = np.argsort(-multipliers, kind="mergesort")
    chosen = np.full(n, -1)
    Q = np.zeros((n, n))  # orthonormal rows spanning the chosen normals
    count = 0
    for k in order:
        if slack[k] > 1e-7 or count == n:
            continue
        a, _ = _constraint(A, lower, upper, col_upper, k)
        norm = np.sqrt(a @ a)
        if count:  # Gram-Schmidt, twice (its second pass keeps it orthogonal)
            basis_rows = Q[:count]
            a -= basis_rows.T @ (basis_rows @ a)
            a -= basis_rows.T @ (basis_rows @ a)
        rest = np.sqrt(a @ a)
        if rest > 1e-9 * norm:
            Q[count] = a / rest
            chosen[count] = k
            count += 1
    if count < n:
        return np.full(n, -1)
    return chosen


def optimal_basis(rows, col_upper, x, row_duals, cost):
    """A solver's optimum x as a basis (basis_at) or None: `rows` (A,
    lower, upper), the rows' duals as Drake gives them (> 0 where a lower
    bound binds, < 0 an upper) and the LP's cost, whose reduced costs
    cost - A^T y are the column bounds' duals (one Drake call fewer). The
    duals order the active constraints, so the basis is the optimum's."""
    bound_duals = cost - rows[0].T @ row_duals
    multipliers = np.concatenate(
        [
            np.maximum(row_duals, 0.0),
            np.maximum(-row_duals, 0.0),
            np.maximum(bound_duals, 0.0),
            np.maximum(-bound_duals, 0.0),
        ]
    )
    basis = basis_at(*rows, col_upper, x, multipliers)
    return None if basis[0] < 0 else basis


@njit(cache=True)
def _reflect(v, A, j):
    """A[j:] -= 2 v[j:] (v[j:]^T A[j:]) in place: a Householder reflection."""
    for c in range(A.shape[1]):
        dot = 0.0
        for i in range(j, A.shape[0]):
            dot += v[i] * A[i, c]
        dot *= 2.0
        for i in range(j, A.shape[0]):
            A[i, c] -= dot * v[i]


@njit(cache=True)
def null_space(JT):
    """(m, m - n) an orthonormal basis Z of null(JT) for JT (n, m), n < m,
    of full row rank: the last m - n columns of Q in the Householder QR of
    JT^T (Golub and Van Loan, Matrix Computations, 4th ed., sec. 5.2.1).
    It spans the SVD's last right singular vectors at a fifth of the cost
    (10 against 46 us a tick on 16 x 18: the controller's largest single
    call on a machine of fewer than twelve joints); the basis is another,
    the same space rotated, which Z^T C f = 0 does not see."""
    n, m = JT.shape
    R = JT.T.copy()  # reduced to R column by column
    V = np.zeros((n, m))  # the reflectors' unit vectors, V[j, j:]
    for j in range(n):
        norm = 0.0
        for i in range(j, m):
            norm += R[i, j] * R[i, j]
        norm = np.sqrt(norm)
        for i in range(j, m):
            V[j, i] = R[i, j]
        V[j, j] += norm if R[j, j] >= 0.0 else -norm  # no cancellation
        length = 0.0
        for i in range(j, m):
            length += V[j, i] * V[j, i]
        if length == 0.0:
            continue  # a zero column: no reflection
        length = np.sqrt(length)
        for i in range(j, m):
            V[j, i] /= length
        _reflect(V[j], R, j)
    Z = np.zeros((m, m - n))
    for i in range(m - n):
        Z[n + i, i] = 1.0
    for j in range(n - 1, -1, -1):  # Q [0; I] = H_0 ... H_(n-1) [0; I]
        _reflect(V[j], Z, j)
    return Z


@njit(cache=True)
def compatibility_rows(JT, compliance, f_0, f_x):
    """(rows, rhs) of Z^T C (f_0 + F x) = 0, scaled (scale_rows): Z an
    orthonormal basis of null(J^T) (null_space, as ReactionMap.internal_forces),
    C the groundings' compliance."""
    ZC = np.ascontiguousarray(null_space(JT).T) * compliance  # Z^T C, row by row
    rhs = -(ZC @ f_0)
    rows, rhs, _ = scaled_rows(ZC @ f_x, rhs, rhs)
    return rows, rhs
