"""A small multisine force probe on one backpack axis.

Added to the operator's spring force, it lets the simulated closed loop be
measured the way hardware is: from the backpack displacement X and the
probe force F at the excited frequencies, G = X / F is the compliance of
the exoskeleton in parallel with the operator's spring K_r, and the
human-side compliance follows as C_H = G / (1 - G K_r) (x = C_H (f_h + f_p),
f_h = -K_r x). The amplitude is kept small so the estimate is that of the
loop's local linearization (including the LP's active set at the pose).
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import LeafSystem

from exo_drake.math.spatial_force import BACKPACK_AXES
from exo_drake.math.validation import require_in_range

__all__ = ["ProbeConfig", "MultisineProbe"]


@dataclass
class ProbeConfig:
    # Probed backpack axis (one of tx ty tz fx fy fz); empty: no probe.
    axis: str = ""
    # Amplitude of each sine, N m or N.
    amplitude: float = 1.0
    # The multisine's base frequency, Hz: its period is the measurement
    # window, and every excited frequency is a harmonic of it.
    base_frequency_hz: float = 0.25
    # Excited harmonics of the base frequency.
    harmonics: list[int] = field(
        default_factory=lambda: [2, 3, 4, 6, 8, 10, 13, 16, 20, 25, 32, 40]
    )
    # The probe starts here (after the stance settles), s.
    start: float = 2.0

    def validate(self, name="probe"):
        if self.axis and self.axis not in BACKPACK_AXES:
            raise ValueError(
                f"{name}.axis must be one of {BACKPACK_AXES}, got {self.axis!r}"
            )
        require_in_range(
            f"{name}.amplitude", self.amplitude, low=0.0, low_inclusive=False
        )
        require_in_range(
            f"{name}.base_frequency_hz",
            self.base_frequency_hz,
            low=0.0,
            low_inclusive=False,
        )
        h = np.asarray(self.harmonics)
        if h.size == 0 or np.any(h < 1) or len(set(h.tolist())) != h.size:
            raise ValueError(f"{name}.harmonics must be distinct integers >= 1")
        require_in_range(f"{name}.start", self.start, low=0.0)
        return self

    def frequencies_rad_s(self):
        return 2.0 * np.pi * self.base_frequency_hz * np.asarray(self.harmonics, float)

    def phases(self):
        """Schroeder phases: a low crest factor for the same amplitudes."""
        k = np.arange(1, len(self.harmonics) + 1)
        return -np.pi * k * (k - 1) / len(self.harmonics)


class MultisineProbe(LeafSystem):
    """The probe force (6-vector, hip frame, torque first; N m or N).

    .. pydrake_system::

        name: MultisineProbe
        output_ports:
        - probe_wrench_H

    Zero before `config.start`; then sum_k amplitude sin(w_k (t - start) +
    phase_k) on `config.axis`.
    """

    def __init__(self, config):
        super().__init__()
        self._config = config.validate()
        self._axis = BACKPACK_AXES.index(config.axis)
        self._w = config.frequencies_rad_s()
        self._phase = config.phases()
        self.DeclareVectorOutputPort("probe_wrench_H", 6, self._Calc)

    def _Calc(self, context, output):
        t = context.get_time() - self._config.start
        wrench = np.zeros(6)
        if t >= 0.0:
            wrench[self._axis] = self._config.amplitude * np.sum(
                np.sin(self._w * t + self._phase)
            )
        output.SetFromVector(wrench)
