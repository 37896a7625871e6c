"""A foot's sole and what the machine knows of each foot (exo_drake.machine.machine)."""

from dataclasses import dataclass

import numpy as np

from exo_drake.math.validation import require_in_range

__all__ = ["SOLE_TOLERANCE", "FootSole", "Foot"]

#: How far (m) the sole may reach beyond the foot's contact points, and the
#: sole plane lie from their lowest points, before it is an error.
SOLE_TOLERANCE = 0.002


@dataclass(frozen=True)
class FootSole:
    """A rectangular sole: centre and half extents in the sole frame, m."""

    half_length: float  # along the foot frame's x
    half_width: float  # along the foot frame's y
    centre_x: float = 0.0
    centre_y: float = 0.0

    def __post_init__(self):
        for name in ("half_length", "half_width"):
            require_in_range(name, getattr(self, name), low=0.0, low_inclusive=False)
        for name in ("centre_x", "centre_y"):
            require_in_range(name, getattr(self, name))

    def corners_F(self):
        """The four sole corners in the sole frame (z = 0), 4 x 3."""
        a, b = self.half_length, self.half_width
        return np.array(
            [
                [self.centre_x + sx * a, self.centre_y + sy * b, 0.0]
                for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))
            ]
        )


@dataclass(frozen=True)
class Foot:
    side: str
    body: str
    sole_position: np.ndarray  # (3,) the sole frame's origin in the foot frame
    sole: FootSole  # about the sole frame's origin
    sole_source: str  # "description" or "collision"
    fsr_points_F: np.ndarray  # noqa: N815 (n, 3) insole sensors in the foot frame, m
    contact_points_F: np.ndarray  # noqa: N815 (k, 3) lowest points of its collision shapes
    friction: float  # its collision shapes' (smallest) static friction coefficient
