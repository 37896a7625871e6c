"""Acceptance figures of the inter-foot force task (paper Sec. IV).

Samples foot placements (each foot: roll and pitch within +-10 degrees, yaw
within +-29 degrees, x in [-0.3, 0.3] m, |y| in [0.05, 0.3] m on its own
side, z in [-0.2, 0.2] m) and weight shares (single support on either foot,
and uniform in between), and prints the worst condition number of G
(eq. 29; raw, and with torques scaled to a 0.1 m lever) for both
projections, and the unloaded foot's share of f_s in single support.
"""

from dataclasses import asdict, dataclass

import numpy as np
from pydrake.math import RollPitchYaw, RotationMatrix

from exo_drake.analysis._common import program_main, write_json
from exo_drake.control.interfoot import (
    FootPose,
    InterFootConfig,
    MakeInterFootDecomposition,
)

_SCALE = np.diag([10.0, 10.0, 10.0, 1.0, 1.0, 1.0])  # torque at a 0.1 m lever


@dataclass(frozen=True)
class InterFootReport:
    samples: int
    worst_condition_paper: float
    worst_condition_paper_scaled: float
    worst_condition_q_weighted: float
    worst_unloaded_share: float  # induced 2-norm, torques at 0.1 m lever
    worst_unloaded_vertical_share: float  # of a pure vertical load


def _pose(rng, side):
    rpy = rng.uniform([-0.17, -0.17, -0.5], [0.17, 0.17, 0.5])
    q = RotationMatrix(RollPitchYaw(rpy)).ToQuaternion()
    y = side * rng.uniform(0.05, 0.3)
    xyz = [rng.uniform(-0.3, 0.3), y, rng.uniform(-0.2, 0.2)]
    return FootPose(np.array([q.w(), q.x(), q.y(), q.z()]), np.array(xyz))


def compute_report(samples=2000, seed=0, config=None):
    config = config or InterFootConfig()
    rng = np.random.default_rng(seed)
    cond = {"paper": 0.0, "paper_scaled": 0.0, "q_weighted": 0.0}
    share = vertical = 0.0
    scale12 = np.kron(np.eye(2), _SCALE)
    for i in range(samples):
        p1, p2 = _pose(rng, 1.0), _pose(rng, -1.0)
        w2 = (0.0, 1.0, rng.uniform())[i % 3]
        for projection in ("paper", "q_weighted"):
            d = MakeInterFootDecomposition(p1, p2, 1 - w2, w2, config, projection)
            cond[projection] = max(cond[projection], np.linalg.cond(d.G))
            if projection == "paper":
                scaled = scale12 @ d.G @ np.linalg.inv(scale12)
                cond["paper_scaled"] = max(cond["paper_scaled"], np.linalg.cond(scaled))
        if w2 in (0.0, 1.0):
            unloaded = 2 if w2 == 0.0 else 1
            S = d.foot_share(unloaded)
            share = max(share, np.linalg.norm(_SCALE @ S @ np.linalg.inv(_SCALE), 2))
            vertical = max(vertical, abs(S[5, 5]))
    return InterFootReport(
        samples,
        cond["paper"],
        cond["paper_scaled"],
        cond["q_weighted"],
        share,
        vertical,
    )


def run(*, samples=2000, json_out=None):
    report = compute_report(samples)
    for name, value in asdict(report).items():
        print(f"{name} {value:.6g}")
    write_json(report, json_out)
    return report


def add_arguments(parser):
    """The command-line options (`exo-drake interfoot` takes the same)."""
    parser.add_argument(
        "--samples", type=int, default=2000, help="sampled foot placements"
    )
    parser.add_argument("--json", help="also write the figures as JSON here")
    return parser


def run_from_args(args):
    if args.samples < 1:
        raise ValueError(f"--samples must be >= 1, got {args.samples}")
    return run(samples=args.samples, json_out=args.json)


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
