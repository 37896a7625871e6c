"""The inter-foot force task: the virtual single-foot split (paper Sec. IV).

Two feet carry 12 reaction-force components; the virtual single foot uses 6
of them (the sum f_s, in frame s) and the other 6 (the inter-foot error f_d,
in frame d) are driven to zero by the Shared-Body Controller.

    split (eqs. 18-25):  f = X_bar f_s,  X = (^sX_1*, ^sX_2*),
                         Gamma = (X Q^-1 X^T)^-1,  X_bar = Q^-1 X^T Gamma
    error (eqs. 26-29):  f = G (f_s; f_d),  G = (X_bar, P X_tilde^T)
    X_tilde^T = (w2 ^1X_d*; -w1 ^2X_d*)          (eq. 27, see below)

Spatial forces are [torque; force] (Drake's SpatialForce order). Foot force
f_i is expressed in foot frame F_i, f = (f_1; f_2).

Reading of eq. 27: "^dX_1^{-*}" is taken as the map of a spatial force in
frame d into foot frame 1, (^dX_1*)^-1 = ^1X_d*, so that X_tilde^T f_d pushes
+w2 f_d into foot 1 and -w1 f_d into foot 2 (a difference of loads).

P, the projection in eq. 29: "paper" is eq. 29 as printed, the Euclidean
projector onto range(X_bar)^perp. Then f_d = 0 exactly when f = X_bar f_s,
but the f_s returned by G^-1 is the true sum X f only when f_d = 0 (or
Q1 = Q2 = q I). "q_weighted" uses P = I - X_bar X, the Q-orthogonal
complement, with which X G (f_s; f_d) = f_s for every f_d; both give the
same set {f_d = 0}.

Scheduling (Secs. IV, VI-C, VI-F): the operator's weight shares w1 + w2 = 1
come from their centre of pressure (COP) projected on the line between the
sole centres. Q_i = Q0 / (w_i + epsilon) penalizes the foot the weight is
leaving; frames s and d sit at w1 p1 + w2 p2 and w2 p1 + w1 p2 (mirror
images, both at mid-foot at even weight), oriented by the normalized linear
interpolation of the foot quaternions; the limit-penalty dead zone is
dead_zone_max * 2 min(w1, w2) (zero in single support, widest at even
weight, linear in between).
"""

import math
from dataclasses import dataclass, field

import numpy as np

from exo_drake.control.interfoot_kernel import (
    decomposition_arrays,
    distance_outside,
    weight_share,
)
from exo_drake.math.spatial_force import (
    force_transform,
    matrix_inverse,
    relative_pose,
    rotation_from_quaternion,
    scalar_value,
    values_of,
)
from exo_drake.math.validation import require_in_range

__all__ = [
    "InterFootConfig",
    "FootPose",
    "WeightDistribution",
    "InterFootDecomposition",
    "weight_distribution",
    "dead_zone_widths",
    "MakeInterFootDecomposition",
    "PROJECTIONS",
]

PROJECTIONS = ("paper", "q_weighted")


@dataclass
class InterFootConfig:
    """Weights and schedules of the inter-foot force task.

    base_cost: Q0, the cost of one foot's spatial force: a 6-vector (its
        diagonal, [torque (1/(N m)^2) x3, force (1/N^2) x3]) or a symmetric
        positive-definite 6 x 6 matrix. Default: torques weighted as forces
        at a 0.1 m lever.
    unloaded_floor: epsilon in Q_i = Q0 / (w_i + epsilon), > 0; the
        unloaded foot's share of f_s in single support is about epsilon.
    dead_zone_max: limit-penalty dead-zone half widths at even weight,
        [N m x3, N x3], >= 0.
    load_threshold: a foot counts as loaded when its weight share is
        above this, in [0, 0.5).
    cop_tolerance: how far (m) the COP may lie outside the two soles'
        support hull before it counts as outside both feet.
    """

    base_cost: list[float] = field(
        default_factory=lambda: [100.0, 100.0, 100.0, 1.0, 1.0, 1.0]
    )
    unloaded_floor: float = 1e-4
    dead_zone_max: list[float] = field(
        default_factory=lambda: [5.0, 5.0, 5.0, 20.0, 20.0, 40.0]
    )
    load_threshold: float = 0.02
    cop_tolerance: float = 0.01

    def __post_init__(self):
        self.validate()

    def validate(self, prefix=""):
        """Raises ValueError naming the bad field (under `prefix`, e.g.
        "controller.interfoot."); returns self. A scenario file's values
        are set after construction, so its loader calls this again."""
        Q0 = np.asarray(self.base_cost, float)
        if Q0.shape == (6,):
            Q0 = np.diag(Q0)
        if Q0.shape != (6, 6) or not np.all(np.isfinite(Q0)):
            raise ValueError(
                f"{prefix}base_cost must be a finite 6-vector or 6x6 matrix, "
                f"got {self.base_cost!r}"
            )
        if not np.allclose(Q0, Q0.T) or np.linalg.eigvalsh(Q0).min() <= 0:
            raise ValueError(
                f"{prefix}base_cost must be symmetric positive definite, "
                f"got {self.base_cost!r}"
            )
        require_in_range(
            f"{prefix}unloaded_floor",
            self.unloaded_floor,
            low=0.0,
            low_inclusive=False,
        )
        widths = np.asarray(self.dead_zone_max, float)
        if (
            widths.shape != (6,)
            or not np.all(np.isfinite(widths))
            or np.any(widths < 0)
        ):
            raise ValueError(
                f"{prefix}dead_zone_max must be 6 finite values >= 0, "
                f"got {self.dead_zone_max!r}"
            )
        require_in_range(
            f"{prefix}load_threshold",
            self.load_threshold,
            low=0.0,
            high=0.5,
            high_inclusive=False,
        )
        require_in_range(f"{prefix}cop_tolerance", self.cop_tolerance, low=0.0)
        return self

    def base_cost_matrix(self):
        Q0 = np.asarray(self.base_cost, float)
        return np.diag(Q0) if Q0.shape == (6,) else Q0

    def base_cost_inverse(self):
        """Q0^-1 (float)."""
        return np.linalg.inv(self.base_cost_matrix())

    def foot_costs(self, w1, w2):
        """(Q1, Q2): the foot the weight leaves costs more (Sec. VI-F)."""
        Q0, eps = self.base_cost_matrix(), self.unloaded_floor
        return Q0 / (w1 + eps), Q0 / (w2 + eps)


@dataclass(frozen=True)
class FootPose:
    """A foot frame in world: unit quaternion [w, x, y, z] and position, m."""

    quaternion_wxyz: np.ndarray
    position: np.ndarray

    @staticmethod
    def from_vector(q):
        """From Drake's floating-base layout [qw, qx, qy, qz, x, y, z]."""
        q = np.asarray(q)
        return FootPose(q[:4], q[4:7])

    def rotation(self):
        """R_WF, computed once (the split, the support and frames s, d use
        it; functools.cached_property takes a lock on every read)."""
        R = self.__dict__.get("_R_WF")
        if R is None:
            R = rotation_from_quaternion(self.quaternion_wxyz)
            object.__setattr__(self, "_R_WF", R)
        return R


@dataclass(frozen=True)
class WeightDistribution:
    w1: object
    w2: object
    cop_inside: bool  # within cop_tolerance of the support hull
    distance_outside: float  # m, 0 when inside


def _support_hull(pose1, pose2, sole):
    """The 8 sole corners in world (x, y), as floats."""
    corners = sole.corners_F()
    points = [
        (corners @ values_of(pose.rotation()).T + values_of(pose.position))[:, :2]
        for pose in (pose1, pose2)
    ]
    return np.vstack(points)


def _convex_hull(points):
    """Counter-clockwise hull vertices of 2-D points (Andrew's monotone chain),
    a list of (x, y) tuples of floats."""
    pts = sorted(map(tuple, points))

    def half(sequence):
        chain = []
        for q in sequence:
            while len(chain) >= 2 and _cross(chain[-2], chain[-1], q) <= 0:
                chain.pop()
            chain.append(q)
        return chain[:-1]

    return half(pts) + half(reversed(pts))


def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _distance_outside(hull_points, p):
    """0 inside the convex hull of the points, else the distance to it, m.
    In Python floats: eight points, where numpy's per-call cost dominates."""
    vertices = _convex_hull(np.asarray(hull_points, float).tolist())
    p = tuple(np.asarray(p, float).tolist())
    edges = list(zip(vertices, vertices[1:] + vertices[:1], strict=True))
    if all(_cross(a, b, p) >= -1e-12 for a, b in edges):
        return 0.0
    best = math.inf
    for a, b in edges:
        ex, ey = b[0] - a[0], b[1] - a[1]
        t = min(
            max(((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey), 0.0),
            1.0,
        )
        best = min(best, math.hypot(a[0] + t * ex - p[0], a[1] + t * ey - p[1]))
    return best


def _sole_centre_W(pose, sole):
    return (
        pose.rotation() @ np.array([sole.centre_x, sole.centre_y, 0.0]) + pose.position
    )


def weight_distribution(cop_W, pose1, pose2, sole, config, *, strict=True):
    """The operator's weight shares (w1, w2) from their COP (world x, y).

    With `strict`, a non-finite input or a COP farther than
    config.cop_tolerance outside the two soles raises ValueError; otherwise
    the shares are those of the COP's projection on the segment between the
    sole centres and `cop_inside` reports the fault.
    """
    values = values_of(
        np.concatenate(
            [
                np.asarray(cop_W)[:2],
                pose1.quaternion_wxyz,
                pose1.position,
                pose2.quaternion_wxyz,
                pose2.position,
            ]
        )
    )
    if not np.all(np.isfinite(values)):
        raise ValueError("cop_W and the foot poses must be finite")
    parts = (cop_W, pose1.quaternion_wxyz, pose1.position)
    if _is_float(*parts, pose2.quaternion_wxyz, pose2.position):
        w2, points = weight_share(
            *(np.ascontiguousarray(a, float) for a in parts),
            np.ascontiguousarray(pose2.quaternion_wxyz),
            np.ascontiguousarray(pose2.position),
            sole.corners_F(),
            np.array([sole.centre_x, sole.centre_y, 0.0]),
        )
        outside = float(distance_outside(points, np.ascontiguousarray(values[:2])))
        return _distribution(w2, outside, values, config, strict)
    c1, c2 = _sole_centre_W(pose1, sole)[:2], _sole_centre_W(pose2, sole)[:2]
    axis = c2 - c1
    length2 = axis @ axis
    p = np.asarray(cop_W)[:2]
    if scalar_value(length2) < 1e-12:
        w2 = 0.5 + 0.0 * length2
    else:
        w2 = (p - c1) @ axis / length2
        if scalar_value(w2) <= 0.0:
            w2 = 0.0 * w2
        elif scalar_value(w2) >= 1.0:
            w2 = 0.0 * w2 + 1.0
    outside = _distance_outside(_support_hull(pose1, pose2, sole), values_of(p))
    return _distribution(w2, outside, values, config, strict)


def _distribution(w2, outside, values, config, strict):
    inside = outside <= config.cop_tolerance
    if strict and not inside:
        raise ValueError(
            f"cop_W {values[:2].tolist()} is {outside:.3f} m outside both feet "
            f"(allowed: cop_tolerance = {config.cop_tolerance} m)"
        )
    return WeightDistribution(1.0 - w2, w2, inside, outside)


def dead_zone_widths(w1, w2, config):
    """Limit-penalty dead-zone half widths (Sec. VI-C), [N m x3, N x3]."""
    share = 2.0 * (w1 if scalar_value(w1) < scalar_value(w2) else w2)
    return np.asarray(config.dead_zone_max, float) * share


def _nlerp(q1, q2, t):
    q1, q2 = np.asarray(q1), np.asarray(q2)
    if scalar_value(q1 @ q2) < 0:
        q2 = -q2
    q = (1.0 - t) * q1 + t * q2
    return q / np.sqrt(q @ q)


@dataclass(frozen=True)
class InterFootDecomposition:
    """Everything Sec. IV defines for one foot placement and weight split."""

    w1: object
    w2: object
    pose_s: FootPose  # frame s, "sum"
    pose_d: FootPose  # frame d, "difference"
    Q1: np.ndarray
    Q2: np.ndarray
    X: np.ndarray  # 6 x 12, eq. 21
    Gamma: np.ndarray  # 6 x 6
    X_bar: np.ndarray  # 12 x 6
    X_tilde: np.ndarray  # 6 x 12, eq. 27
    G: np.ndarray  # 12 x 12, eq. 29
    G_inv: np.ndarray  # 12 x 12, eq. 42

    def split(self, f_s):
        """The virtual single foot's foot forces for a sum f_s (eq. 24)."""
        return self.X_bar @ np.asarray(f_s)

    def decompose(self, f):
        """(f_s, f_d) from foot forces f = (f_1; f_2) (eq. 42)."""
        task = self.G_inv @ np.asarray(f)
        return task[:6], task[6:]

    def compose(self, f_s, f_d):
        """Foot forces from (f_s, f_d) (eq. 28)."""
        return self.G @ np.concatenate([f_s, f_d])

    def foot_share(self, foot):
        """6 x 6 map from f_s to foot `foot`'s (1 or 2) part of it, in s."""
        rows = slice(0, 6) if foot == 1 else slice(6, 12)
        block = self.X[:, rows]
        return block @ self.X_bar[rows, :]


def _decomposition_float(pose1, pose2, w1, w2, config, projection):
    q_s, p_s, q_d, p_d, X, Gamma, X_bar, X_tilde_T, G, G_inv = decomposition_arrays(
        np.ascontiguousarray(pose1.quaternion_wxyz),
        np.ascontiguousarray(pose1.position),
        np.ascontiguousarray(pose2.quaternion_wxyz),
        np.ascontiguousarray(pose2.position),
        w1,
        w2,
        config.base_cost_inverse(),
        float(config.unloaded_floor),
        projection == "paper",
    )
    Q1, Q2 = config.foot_costs(w1, w2)
    return InterFootDecomposition(
        w1,
        w2,
        FootPose(q_s, p_s),
        FootPose(q_d, p_d),
        Q1,
        Q2,
        X,
        Gamma,
        X_bar,
        X_tilde_T.T,
        G,
        G_inv,
    )


def MakeInterFootDecomposition(pose1, pose2, w1, w2, config, projection="paper"):
    """Builds frames s and d, Q1, Q2, the split and G for given weights."""
    if projection not in PROJECTIONS:
        raise ValueError(f"projection must be one of {PROJECTIONS}, got {projection!r}")
    for name, w in (("w1", w1), ("w2", w2)):
        require_in_range(name, scalar_value(w), low=0.0, high=1.0)
    if abs(scalar_value(w1) + scalar_value(w2) - 1.0) > 1e-9:
        raise ValueError(
            f"w1 + w2 must be 1, got {scalar_value(w1) + scalar_value(w2)}"
        )
    return decomposition(pose1, pose2, w1, w2, config, projection)


def _is_float(*arrays):
    return all(np.asarray(a).dtype == np.float64 for a in arrays)


def decomposition(pose1, pose2, w1, w2, config, projection):
    """MakeInterFootDecomposition without its argument checks, for the
    control tick (whose weights are shares by construction). In double
    precision the compiled form (interfoot_kernel) computes it."""
    q1, q2 = pose1.quaternion_wxyz, pose2.quaternion_wxyz
    if _is_float(q1, pose1.position, q2, pose2.position, w1, w2):
        return _decomposition_float(
            pose1, pose2, float(w1), float(w2), config, projection
        )
    q_s = _nlerp(pose1.quaternion_wxyz, pose2.quaternion_wxyz, w2)
    q_d = _nlerp(pose1.quaternion_wxyz, pose2.quaternion_wxyz, w1)
    pose_s = FootPose(q_s, w1 * pose1.position + w2 * pose2.position)
    pose_d = FootPose(q_d, w2 * pose1.position + w1 * pose2.position)

    def transform(to, frm):  # ^to X_frm^*
        return force_transform(
            *relative_pose(frm.rotation(), frm.position, to.rotation(), to.position)
        )

    X1, X2 = transform(pose_s, pose1), transform(pose_s, pose2)
    X1d, X2d = transform(pose1, pose_d), transform(pose2, pose_d)
    Q1, Q2 = config.foot_costs(w1, w2)
    # Q = diag(Q1, Q2) and Q_i^-1 = Q0^-1 (w_i + epsilon): one 6 x 6 inverse,
    # and the products by blocks.
    Q0_inv, eps = config.base_cost_inverse(), config.unloaded_floor
    Q1_inv, Q2_inv = Q0_inv * (w1 + eps), Q0_inv * (w2 + eps)
    X = np.hstack([X1, X2])
    Q_inv_XT = np.vstack([Q1_inv @ X1.T, Q2_inv @ X2.T])
    Gamma = matrix_inverse(X @ Q_inv_XT)
    X_bar = Q_inv_XT @ Gamma
    X_tilde_T = np.vstack([w2 * X1d, -w1 * X2d])
    if projection == "paper":
        P = np.eye(12) - X_bar @ matrix_inverse(X_bar.T @ X_bar) @ X_bar.T
    else:
        P = np.eye(12) - X_bar @ X
    G = np.hstack([X_bar, P @ X_tilde_T])
    return InterFootDecomposition(
        w1,
        w2,
        pose_s,
        pose_d,
        Q1,
        Q2,
        X,
        Gamma,
        X_bar,
        X_tilde_T.T,
        G,
        matrix_inverse(G),
    )
