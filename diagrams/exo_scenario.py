"""The typed scenario of the worn exoskeleton (diagrams/exo_*.yaml).

Every field is documented with its meaning and SI unit; LoadScenario
rejects unknown keys and bad values, naming them.
"""

from dataclasses import dataclass, field, fields

import numpy as np
from pydrake.multibody.tree import UniformGravityFieldElement
from pydrake.systems.analysis import SimulatorConfig

from exo_drake.control.interfoot import InterFootConfig
from exo_drake.control.sbc.lexicographic import PRIORITIES
from exo_drake.control.sbc.lp import SbcLimits, SbcWeights
from exo_drake.control.sbc.system import FALLBACKS
from exo_drake.control.watchdog import WatchdogConfig
from exo_drake.frequency.probe import ProbeConfig
from exo_drake.human.operator import Keyframe
from exo_drake.human.stiffness import HumanConfig
from exo_drake.machine.actuator import ActuatorConfig
from exo_drake.machine.exoskeleton import ExoPlantConfig
from exo_drake.machine.faults import FaultConfig
from exo_drake.machine.sensors import SensorChannelConfig
from exo_drake.math.spatial_force import BACKPACK_AXES
from exo_drake.math.validation import require_in_range

__all__ = [
    "OperatorConfig",
    "SensorsConfig",
    "PushConfig",
    "ControllerConfig",
    "SimulationConfig",
    "ExoScenario",
    "BACKPACK_AXES",
]

# BACKPACK_AXES: the order of the backpack wrench and the human spring
# axes (torque first), exo_drake.math.spatial_force's.


@dataclass
class OperatorConfig:
    # Operator body mass, kg (their weight rests on the foot plates).
    mass: float = 75.0
    # Keyframes of the operator's intent; a single one holds still.
    keyframes: list[Keyframe] = field(default_factory=lambda: [Keyframe()])
    # Foot straps: N/m and N s/m.
    strap_stiffness: float = 5000.0
    strap_damping: float = 200.0

    def validate(self, prefix="operator"):
        """Raises ValueError naming the first bad field (`prefix`.field)."""
        require_in_range(f"{prefix}.mass", self.mass, low=0.0, low_inclusive=False)
        times = [k.time for k in self.keyframes]
        if any(b <= a for a, b in zip(times, times[1:], strict=False)):
            raise ValueError(
                f"{prefix}.keyframes times must increase strictly, got {times}"
            )
        require_in_range(f"{prefix}.strap_stiffness", self.strap_stiffness, low=0.0)
        require_in_range(f"{prefix}.strap_damping", self.strap_damping, low=0.0)
        return self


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

    @classmethod
    def channels(cls):
        """The names of the sections that are sensor channels
        (SensorChannelConfig: bias, noise, saturation)."""
        return tuple(
            f.name for f in fields(cls) if f.default_factory is SensorChannelConfig
        )

    def validate(self, prefix="sensors"):
        """Raises ValueError naming the first bad field (`prefix`.field)."""
        require_in_range(f"{prefix}.seed", self.seed, low=0, high=2**32 - 1)
        if int(self.seed) != self.seed:
            raise ValueError(f"{prefix}.seed must be an integer, got {self.seed}")
        for name in self.channels():
            getattr(self, name).validate(f"{prefix}.{name}")
        if len(self.force_leak) != 6:
            raise ValueError(f"{prefix}.force_leak must have 6 entries")
        return self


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
    # How the weights' priorities are met: "weighted", eq. 40's one LP (the
    # paper), or "lexicographic", Table V's six levels solved in strict
    # order (beyond the paper; the weighted LP is its fallback).
    priorities: str = "weighted"
    # Weighted only, a diagnostic: solve the lexicographic sequence as well
    # every tick and count priority-inversion events (sbc_priority_inversions).
    check_priorities: bool = False
    # What a tick whose data cannot be used falls back to (FALLBACKS in
    # exo_drake.control.sbc.system): "gravity_compensation" or
    # "decay_to_zero"; a hold decays toward it with this time constant, s.
    fallback: str = "gravity_compensation"
    decay_time: float = 0.2
    # The inter-foot force task's weights and schedules (Sec. IV).
    interfoot: InterFootConfig = field(default_factory=InterFootConfig)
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

    def validate(self, machine, time_step, operator_mass, prefix="controller"):
        """Raises ValueError naming the first bad field (`prefix`.field),
        against the `machine` (its sole, its mass), the plant's
        `time_step` (s) and the operator's mass (kg)."""
        require_in_range(f"{prefix}.alpha0", self.alpha0, low=1.0)
        for name in ("bandwidth", "zeta"):
            value = getattr(self, name)
            require_in_range(f"{prefix}.{name}", value, low=0.0, low_inclusive=False)
        self.watchdog.validate(f"{prefix}.watchdog")
        self.weights.validate(f"{prefix}.weights.")
        self.limits.validate(f"{prefix}.limits.")
        self.limits.cop_half_extents(machine.sole, f"{prefix}.limits.")
        self.interfoot.validate(f"{prefix}.interfoot.")
        self._validate_timing_and_axes(time_step, prefix)
        if self.priorities not in PRIORITIES:
            raise ValueError(
                f"{prefix}.priorities must be one of {PRIORITIES}, "
                f"got {self.priorities!r}"
            )
        if self.check_priorities and self.priorities != "weighted":
            raise ValueError(
                f"{prefix}.check_priorities needs {prefix}.priorities: weighted"
            )
        if self.fallback not in FALLBACKS:
            raise ValueError(
                f"{prefix}.fallback must be one of {FALLBACKS}, got {self.fallback!r}"
            )
        require_in_range(
            f"{prefix}.decay_time", self.decay_time, low=0.0, low_inclusive=False
        )
        self._validate_min_normal_force(machine, operator_mass, prefix)
        self.validate_bandwidth_steps()
        return self

    def _validate_min_normal_force(self, machine, operator_mass, prefix):
        """Both feet loaded, each must carry at least min_normal_force of
        the weight the contact model counts (the machine's; with
        count_operator_weight the operator's too): more than half of it
        can only be met by pushing the operator up (the LP would plan it)."""
        limits = self.limits
        mass = machine.total_mass()
        if limits.count_operator_weight:
            mass += operator_mass
        half_weight = 0.5 * mass * UniformGravityFieldElement.kDefaultStrength
        if limits.min_normal_force >= half_weight:
            raise ValueError(
                f"{prefix}.limits.min_normal_force must be in [0, "
                f"{half_weight:.0f}) N (half the weight the contact model "
                f"counts), got {limits.min_normal_force}"
            )

    def _validate_timing_and_axes(self, time_step, prefix):
        axes = list(self.amplified_axes)
        for axis in axes:
            if axis not in BACKPACK_AXES:
                raise ValueError(
                    f"{prefix}.amplified_axes: {axis!r} is not one of "
                    f"{list(BACKPACK_AXES)}"
                )
        if len(set(axes)) != len(axes):
            raise ValueError(f"{prefix}.amplified_axes repeats an axis: {axes}")
        require_in_range(f"{prefix}.period", self.period, low=0.0, low_inclusive=False)
        if (
            time_step > 0
            and abs(self.period / time_step - round(self.period / time_step)) > 1e-9
        ):
            raise ValueError(
                f"{prefix}.period ({self.period} s) must be a whole multiple of "
                f"plant.multibody.time_step ({time_step} s)"
            )


@dataclass
class SimulationConfig:
    # Simulated time, s.
    duration: float = 5.0
    # Logging period, s.
    log_period: float = 0.01
    # Knee flexion of the initial standing posture, rad (unset: the
    # machine's nominal, its description's standing.knee_bend).
    knee_bend: float | None = None
    # Write a self-contained Meshcat HTML replay.
    meshcat_replay: bool = True
    # Drake's simulator settings (integrator for any continuous state,
    # target real-time rate, publishing); every block of this diagram is
    # discrete, so the defaults advance it step by step.
    simulator: SimulatorConfig = field(default_factory=SimulatorConfig)

    def validate(self, prefix="simulation"):
        """Raises ValueError naming the first bad field (`prefix`.field)."""
        for name in ("duration", "log_period"):
            value = getattr(self, name)
            require_in_range(f"{prefix}.{name}", value, low=0.0, low_inclusive=False)
        if self.log_period >= self.duration:
            raise ValueError(
                f"{prefix}.log_period ({self.log_period} s) must be "
                f"shorter than {prefix}.duration ({self.duration} s)"
            )
        if self.knee_bend is not None:
            require_in_range(f"{prefix}.knee_bend", self.knee_bend, low=0.0, high=1.5)
        return self


@dataclass
class ExoScenario:
    # The scenario's identifier (its file stem when loaded from a file: a
    # run's key in reports).
    name: str = "exoskeleton"
    plant: ExoPlantConfig = field(default_factory=ExoPlantConfig)
    # The operator at the backpack, six axes [rx, ry, rz (N m/rad), x, y, z
    # (N/m)] (assumed: a backpack strapped to the pelvis and shoulders); a
    # 2-section realization over 2 decades at 20 rad/s (near the expected
    # crossover) keeps its static stiffness near K_h.
    human: HumanConfig = field(
        default_factory=lambda: HumanConfig(
            stiffness=[400.0, 400.0, 300.0, 15000.0, 15000.0, 40000.0],
            realization_centre=20.0,
            realization_sections=2,
            realization_fit_decades=2.0,
        )
    )
    operator: OperatorConfig = field(default_factory=OperatorConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    # eta(s) of every actuated joint (delay: a whole number of plant steps).
    actuators: ActuatorConfig = field(default_factory=ActuatorConfig)
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    push: PushConfig = field(default_factory=PushConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    # A multisine force probe on one backpack axis (frequency response).
    probe: ProbeConfig = field(default_factory=ProbeConfig)
    # Faults injected in the sensing and actuation paths (exo-drake faults).
    faults: list[FaultConfig] = field(default_factory=list)

    def validate(self):
        """Raises ValueError naming the first bad field: each section checks
        its own (with its key path), then what ties sections together."""
        self.plant.validate()
        for i, fault in enumerate(self.faults):
            fault.validate(f"faults[{i}]")
        self.human.validate("human.", axes=len(BACKPACK_AXES))
        require_in_range(
            "human.realization_centre",
            self.human.realization_centre,
            low=0.0,
            low_inclusive=False,
        )
        self.backpack_springs()
        self.operator.validate()
        self.sensors.validate()
        self.actuator_model().delay_samples(self.plant.time_step)
        self.controller.validate(
            self.plant.machine(), self.plant.time_step, self.operator.mass
        )
        self.probe.validate("probe")
        self.simulation.validate()
        return self

    def knee_bend(self):
        """The standing knee bend, rad: the scenario's, else the machine's."""
        bend = self.simulation.knee_bend
        return self.plant.machine().knee_bend if bend is None else bend

    def backpack_springs(self):
        """The realized operator spring of each backpack axis."""
        return [self.human.realized(i) for i in range(len(self.human.stiffness))]

    def actuator_model(self):
        return self.actuators.model()
