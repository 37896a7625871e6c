"""The typed scenario of the worn exoskeleton (diagrams/exo_*.yaml).

Every field is documented with its meaning and SI unit; LoadExoScenario
rejects unknown keys and bad values, naming them.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from exo_drake.control.sbc import SbcLimits, SbcWeights
from exo_drake.control.watchdog import WatchdogConfig
from exo_drake.diagrams import resolve_scenario_path
from exo_drake.frequency.probe import ProbeConfig
from exo_drake.human.operator import Keyframe
from exo_drake.human.stiffness import ComplexStiffnessHuman
from exo_drake.machine.actuator import ActuatorModel
from exo_drake.machine.exoskeleton import ExoPlantConfig
from exo_drake.machine.sensors import SensorChannelConfig
from exo_drake.math.spatial_force import BACKPACK_AXES
from exo_drake.math.validation import require_in_range

__all__ = [
    "BackpackHumanConfig",
    "OperatorConfig",
    "SensorsConfig",
    "ActuatorsConfig",
    "PushConfig",
    "ControllerConfig",
    "SimulationConfig",
    "ExoScenario",
    "LoadExoScenario",
    "BACKPACK_AXES",
]

# BACKPACK_AXES: the order of the backpack wrench and the human spring
# axes (torque first), exo_drake.math.spatial_force's.


@dataclass
class BackpackHumanConfig:
    # Complex stiffness magnitude per axis [rx, ry, rz (N m/rad), x, y, z (N/m)]
    # (assumed: a backpack strapped to the operator's pelvis and shoulders).
    stiffness: list[float] = field(
        default_factory=lambda: [400.0, 400.0, 300.0, 15000.0, 15000.0, 40000.0]
    )
    # Phase lag phi of every axis, degrees, in (-90, 0).
    phase_lag_deg: float = -20.0
    # Centre of the rational realizations, rad/s (near the expected crossover).
    realization_centre: float = 20.0
    # Oustaloup sections and width (decades). A narrow ladder keeps the
    # static stiffness near K_h: it is K_h * 10^(-nu * fit_decades / 2).
    realization_sections: int = 2
    realization_fit_decades: float = 2.0


@dataclass
class OperatorConfig:
    # Operator body mass, kg (their weight rests on the foot plates).
    mass: float = 75.0
    # Keyframes of the operator's intent; a single one holds still.
    keyframes: list[Keyframe] = field(default_factory=lambda: [Keyframe()])
    # Foot straps: N/m and N s/m.
    strap_stiffness: float = 5000.0
    strap_damping: float = 200.0


@dataclass
class SensorsConfig:
    # Backpack F/T sensor [N m or N]; force_leak: fraction of each axis's
    # load that bypasses the sensor (Sec. VI-E), torque first.
    backpack: SensorChannelConfig = field(default_factory=SensorChannelConfig)
    force_leak: list[float] = field(default_factory=lambda: [0.0] * 6)
    # FSR insole forces, N.
    fsr: SensorChannelConfig = field(default_factory=SensorChannelConfig)
    # Joint encoders, rad.
    encoders: SensorChannelConfig = field(default_factory=SensorChannelConfig)
    # Series-elastic actuator torque readings, N m.
    actuator_torque: SensorChannelConfig = field(default_factory=SensorChannelConfig)
    # Seed of every noise source.
    seed: int = 1


@dataclass
class ActuatorsConfig:
    # eta(s) of every actuated joint: torque bandwidth (rad/s), damping and
    # delay (s, a whole number of plant steps).
    torque_bandwidth: float = 2.0 * np.pi * 20.0
    damping_ratio: float = 0.7
    delay: float = 0.003


@dataclass
class PushConfig:
    # A disturbance: force_W (N, world) at point_B (m) of `body` for
    # start <= t < stop (s). An empty body name: no push.
    body: str = ""
    force_W: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # noqa: N815
    point_B: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # noqa: N815
    start: float = 0.0
    stop: float = 0.0


@dataclass
class ControllerConfig:
    # Run the Shared-Body Controller (off: zero torque, experiment VI-D.1).
    enabled: bool = False
    # Control period, s (a whole number of plant steps).
    period: float = 0.001
    # Amplification shape of the amplified axes (alpha0 = 1: gravity
    # compensation only, VI-D.2); bandwidth in rad/s (lambda).
    alpha0: float = 1.0
    bandwidth: float = 2.0 * np.pi / np.sqrt(3.0)
    zeta: float = 0.7
    # Amplified backpack axes (Sec. VI-B: the sagittal ones), of tx ty tz fx fy fz.
    amplified_axes: list[str] = field(default_factory=lambda: ["ty", "fx", "fz"])
    weights: SbcWeights = field(default_factory=SbcWeights)
    limits: SbcLimits = field(default_factory=SbcLimits)
    # The vibration watchdog on the amplification bandwidth (on by default;
    # enabled: false keeps the bandwidth fixed).
    watchdog: WatchdogConfig = field(default_factory=WatchdogConfig)
    # A scheduled bandwidth instead (the watchdog off): [time s, scale] pairs,
    # the bandwidth is scale * bandwidth from each time on (1 before the
    # first); e.g. [[0, 0.3], [6, 1]] ramps the amplification in.
    bandwidth_steps: list[list[float]] = field(default_factory=list)

    def validate_bandwidth_steps(self):
        steps = np.asarray(self.bandwidth_steps, float).reshape(-1, 2)
        if len(steps) == 0:
            return steps
        if self.watchdog.enabled:
            raise ValueError(
                "controller.bandwidth_steps needs controller.watchdog.enabled: false"
            )
        times, scales = steps[:, 0], steps[:, 1]
        if np.any(times < 0) or np.any(np.diff(times) <= 0):
            raise ValueError("controller.bandwidth_steps times must increase from >= 0")
        if np.any(scales <= 0) or np.any(scales > 1):
            raise ValueError("controller.bandwidth_steps scales must be in (0, 1]")
        return steps


@dataclass
class SimulationConfig:
    # Simulated time, s.
    duration: float = 5.0
    # Logging period, s.
    log_period: float = 0.01
    # Knee flexion of the initial standing posture, rad.
    knee_bend: float = 0.2
    # Write a self-contained Meshcat HTML replay.
    meshcat_replay: bool = True


@dataclass
class ExoScenario:
    # A name for logs and reports.
    name: str = "exoskeleton"
    plant: ExoPlantConfig = field(default_factory=ExoPlantConfig)
    human: BackpackHumanConfig = field(default_factory=BackpackHumanConfig)
    operator: OperatorConfig = field(default_factory=OperatorConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    actuators: ActuatorsConfig = field(default_factory=ActuatorsConfig)
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    push: PushConfig = field(default_factory=PushConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    # A multisine force probe on one backpack axis (frequency response).
    probe: ProbeConfig = field(default_factory=ProbeConfig)

    def validate(self):
        """Raises ValueError naming the first bad field."""
        self.plant.validate()
        if len(self.human.stiffness) != 6:
            raise ValueError("human.stiffness must have 6 entries [rx ry rz x y z]")
        self.backpack_springs()
        require_in_range("operator.mass", self.operator.mass, low=0.0)
        require_in_range(
            "operator.strap_stiffness", self.operator.strap_stiffness, low=0.0
        )
        require_in_range("operator.strap_damping", self.operator.strap_damping, low=0.0)
        for name in ("backpack", "fsr", "encoders", "actuator_torque"):
            getattr(self.sensors, name).validate(f"sensors.{name}")
        if len(self.sensors.force_leak) != 6:
            raise ValueError("sensors.force_leak must have 6 entries")
        self.actuator_model().delay_samples(self.plant.time_step)
        self.controller.watchdog.validate("controller.watchdog")
        self.probe.validate("probe")
        self.controller.validate_bandwidth_steps()
        require_in_range(
            "simulation.duration",
            self.simulation.duration,
            low=0.0,
            low_inclusive=False,
        )
        require_in_range(
            "simulation.log_period",
            self.simulation.log_period,
            low=0.0,
            low_inclusive=False,
        )
        require_in_range(
            "simulation.knee_bend", self.simulation.knee_bend, low=0.0, high=1.5
        )
        return self

    def backpack_springs(self):
        h = self.human
        return [
            ComplexStiffnessHuman(k, h.phase_lag_deg).realize(
                h.realization_centre,
                sections=h.realization_sections,
                fit_decades=h.realization_fit_decades,
            )
            for k in h.stiffness
        ]

    def actuator_model(self):
        a = self.actuators
        return ActuatorModel(a.torque_bandwidth, a.damping_ratio, a.delay)


def LoadExoScenario(filename):
    """Loads an ExoScenario from YAML (unknown keys are errors)."""
    path = resolve_scenario_path(filename)
    try:
        scenario = yaml_load_typed(
            schema=ExoScenario, filename=str(path), defaults=ExoScenario()
        )
    except RuntimeError as e:
        raise ValueError(f"{path}: {e}") from None
    return scenario.validate()
