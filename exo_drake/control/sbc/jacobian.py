"""The exact local Jacobian of the LP's solution (paper Sec. V).

An LP's optimum is piecewise linear in its data: at a nondegenerate vertex
it is x = G_B^-1 h_B for the basis B of active constraints, and stays so
while B stays optimal. With B fixed, x(theta) is smooth in the data theta,
and its derivative is taken by central differences of the data (the
reaction map and the task map are smooth in q) solving on the same basis:
exact for the local linear piece up to O(h^2), never crossing into another
piece (no re-solve).
"""

import numpy as np
from scipy.linalg import qr

__all__ = [
    "active_basis",
    "solution_on_basis",
    "central_difference_jacobian",
]


def active_basis(G, h, x, *, tolerance=1e-7):
    """Indices of n linearly independent active rows of G x >= h at x, or
    None when fewer are active (a non-vertex optimum: no unique Jacobian)."""
    n = G.shape[1]
    residual = G @ x - h
    active = np.flatnonzero(np.abs(residual) <= tolerance * (1.0 + np.abs(h)))
    if active.size < n:
        return None
    _, r, pivots = qr(G[active].T, pivoting=True, mode="economic")
    rank = int(np.sum(np.abs(np.diag(r)) > 1e-9 * np.abs(r[0, 0])))
    if rank < n:
        return None
    return active[np.sort(pivots[:n])]


def solution_on_basis(G, h, basis):
    """The vertex x = G_B^-1 h_B of a basis B (rows of G x >= h)."""
    return np.linalg.solve(G[basis], h[basis])


def central_difference_jacobian(function, theta, *, step=1e-6, directions=None):
    """d function / d theta by central differences, steps relative to
    max(1, |theta_k|); columns outside `directions` are zero."""
    theta = np.asarray(theta, float)
    value = np.asarray(function(theta))
    jacobian = np.zeros((value.size, theta.size))
    for k in range(theta.size) if directions is None else directions:
        dk = step * max(1.0, abs(theta[k]))
        plus, minus = theta.copy(), theta.copy()
        plus[k] += dk
        minus[k] -= dk
        jacobian[:, k] = (np.asarray(function(plus)) - np.asarray(function(minus))) / (
            2 * dk
        )
    return value, jacobian
