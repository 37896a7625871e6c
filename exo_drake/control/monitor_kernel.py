"""SafetyMonitor's per-tick arithmetic, compiled (numba).

The monitor runs at every 1 kHz tick of every closed-loop run; its scalar
numpy (a torque ratio, each foot's slip, the predicted contact rows) cost
more than the arithmetic. These kernels keep Python's semantics exactly: a
running maximum takes a new value only when it is larger (a NaN never is),
and a maximum over values with a NaN is NaN, as numpy's. The tilt's arccos
stays in numpy (exo_drake.control.monitor.tilt_deg): numba's libm arccos
differs from numpy's in the last bit.
"""

import numpy as np
from numba import njit

__all__ = ["update_figures"]


@njit(cache=True)
def _running_max(held, value):
    """Python's max(held, value)."""
    return value if value > held else held


@njit(cache=True)
def _nan_max(values):
    """np.max(values): NaN if one is."""
    worst = -np.inf
    for v in values:
        if v != v:
            return np.nan
        worst = _running_max(worst, v)
    return worst


@njit(cache=True)
def _feet(x, grf, soles, period, stance_force, touchdown, anchors, tilt_cos):
    """Each foot's stance anchor, time in stance and slip maximum (in x);
    tilt_cos[i]: the cosine of foot i's tilt where it counts (in stance past
    touchdown), else 2.0."""
    for i in range(2):
        pose = soles[i]
        a = anchors + 3 * i
        tilt_cos[i] = 2.0
        if grf[3 * i + 2] <= stance_force:
            x[a] = x[a + 1] = x[a + 2] = 0.0
            continue
        if x[a] == 0.0:  # stance begins: anchor the sole here
            x[a + 1], x[a + 2] = pose[4], pose[5]
        x[a] += period  # time in this stance, s
        slip = np.hypot(pose[4] - x[a + 1], pose[5] - x[a + 2])
        x[2 + i] = _running_max(x[2 + i], slip)
        if x[a] <= touchdown + 1e-9:  # (sums of the period)
            continue
        qx, qy = pose[1], pose[2]
        # R_zz = 1 - 2 (qx^2 + qy^2), clipped as Python's min(max(., -1), 1)
        c = 1.0 - 2.0 * (qx * qx + qy * qy)
        c = -1.0 if -1.0 > c else c
        tilt_cos[i] = 1.0 if 1.0 < c else c


@njit(cache=True)
def _contact_violation(predicted, extra, loaded, C, c):
    """The worst excess of C f >= c over the loaded feet (f the predicted
    reaction plus the operator's wrench), 0.0 when none is."""
    worst = 0.0
    for i in range(2):
        if loaded[i] < 0.5:
            continue
        f = predicted[6 + 6 * i : 12 + 6 * i] + extra[6 * i : 6 * i + 6]
        worst = _running_max(worst, _nan_max(c - C @ f))
    return worst


@njit(cache=True)
def update_figures(x, tau, limit, grf, soles, constants, check, predicted, C, c):
    """One tick of the monitor's figures in x (in place): the torque-limit
    ratio, each foot's slip and anchor, and with `check` the contact
    violation of the previous tick's loaded feet and operator wrench (held
    in x). `constants`: [period, STANCE_FORCE, TOUCHDOWN_S, the index of
    the anchors in x, of the loaded flags, of the operator wrenches].
    Returns each foot's tilt cosine (2.0: not counted)."""
    x[0] = _running_max(x[0], _nan_max(np.abs(tau) / limit))
    anchors, loaded, operator = int(constants[3]), int(constants[4]), int(constants[5])
    tilt_cos = np.empty(2)
    _feet(x, grf, soles, constants[0], constants[1], constants[2], anchors, tilt_cos)
    if check:
        violation = _contact_violation(
            predicted, x[operator : operator + 12], x[loaded : loaded + 2], C, c
        )
        x[1] = _running_max(x[1], violation)
    return tilt_cos
