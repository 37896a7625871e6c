"""An exoskeleton's description: one typed YAML file per machine (models/).

The description says what the pipeline needs to know about a machine and
cannot read from its model file: which body the operator's backpack holds
and which weld is the F/T sensor, each leg's joints torso-down and the
operator's share of torque on the passive ones, each foot's sole (frame,
rectangle, insole sensors), the payload attachment and the standing
posture. Everything else (masses, effort limits, contact geometry, joint
damping) is read from the model file itself (URDF or SDF).

Loaded like the scenarios: pydrake's yaml_load_typed, unknown keys refused.
"""

from dataclasses import dataclass, field
from pathlib import Path

import yaml  # pydrake.common.yaml's parser (PyYAML, a dependency of drake)
from pydrake.common.yaml import yaml_load_typed
from pydrake.multibody.parsing import PackageMap

from exo_drake.math.validation import require_in_range
from exo_drake.resources import AddExoDrakeModels

__all__ = [
    "DEFAULT_EXOSKELETON",
    "InterfaceDescription",
    "SoleDescription",
    "FootDescription",
    "LegDescription",
    "PayloadDescription",
    "StandingDescription",
    "CalibrationDescription",
    "ExoskeletonDescription",
    "LoadExoskeletonDescription",
    "resolve_description_path",
    "description_not_found",
]

#: The machine a scenario runs unless it names another: the paper's.
DEFAULT_EXOSKELETON = "package://exo_drake_models/exo_p5.yaml"

SIDES = ("left", "right")
SENSOR_MODELS = ("weld_reaction",)
SOLE_SOURCES = ("description", "collision")


@dataclass
class InterfaceDescription:
    # The floating body the operator's backpack straps hold (the human
    # spring acts on it).
    body: str = ""
    # The weld between `body` and the hip whose reaction force is the 6-axis
    # F/T reading; its child body's frame is the hip centre, the frame of the
    # backpack wrench and of the controller's amplification task.
    sensor_joint: str = ""
    # How the sensor is modelled: "weld_reaction", the weld's reaction.
    sensor_model: str = "weld_reaction"


@dataclass
class SoleDescription:
    # "description": the rectangle below; "collision": the bounding
    # rectangle, about the sole centre, of the foot's collision geometry.
    source: str = "description"
    # Half extents along the foot frame's x and y, m.
    half_length: float = 0.0
    half_width: float = 0.0


@dataclass
class FootDescription:
    # The foot body (its frame: x forward, z up when standing level).
    body: str = ""
    # The sole centre on the sole plane, in the foot body's frame, m: the
    # sole frame's origin (axes the foot's), where the ground reaction, the
    # operator's plate load and the controller's foot Jacobians are taken.
    sole_position: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    sole: SoleDescription = field(default_factory=SoleDescription)
    # The insole force sensors, [x, y] in the sole frame, m.
    fsr_points: list[list[float]] = field(default_factory=list)


@dataclass
class LegDescription:
    side: str = ""  # "left" or "right"
    # The leg's joints, torso down: the controller's joint order is the
    # left leg's then the right's.
    joints: list[str] = field(default_factory=list)
    # Joints without an actuator: the torque the operator is expected to
    # supply there (the controller's |tau| limit), N m.
    passive: dict[str, float] = field(default_factory=dict)
    foot: FootDescription = field(default_factory=FootDescription)


@dataclass
class PayloadDescription:
    # The body frame the payload is welded to, its position there (m) and
    # its default mass (kg; a scenario may change it).
    frame: str = ""
    offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    mass: float = 0.0


@dataclass
class StandingDescription:
    # The nominal knee bend, rad, and the rule: joint angle = angles[joint]
    # + bend[joint] * knee_bend (rad; joints named in neither stay at 0);
    # the soles must stay level.
    knee_bend: float = 0.2
    bend: dict[str, float] = field(default_factory=dict)
    angles: dict[str, float] = field(default_factory=dict)


@dataclass
class CalibrationDescription:
    # What the model was calibrated to, if anything: the backpack load at
    # zero torque standing at the nominal knee bend (VI-D.1), N and N m
    # (0: not calibrated), and the operator mass that scenario used, kg.
    zero_torque_backpack_fz: float = 0.0
    zero_torque_backpack_ty: float = 0.0
    operator_mass: float = 75.0
    source: str = ""


@dataclass
class ExoskeletonDescription:
    # The model file: package://... or a path relative to this description.
    model: str = ""
    interface: InterfaceDescription = field(default_factory=InterfaceDescription)
    # Exactly two legs, left then right.
    legs: list[LegDescription] = field(default_factory=list)
    # Effort limits that override the model's, N m, by joint name.
    effort_limits: dict[str, float] = field(default_factory=dict)
    payload: PayloadDescription = field(default_factory=PayloadDescription)
    standing: StandingDescription = field(default_factory=StandingDescription)
    calibration: CalibrationDescription = field(default_factory=CalibrationDescription)
    # Normal stiffness of one sole contact point on the ground, N/m: for the
    # controller's statics of a machine of fewer than twelve leg joints,
    # whose reaction forces the joint torques do not fix alone (the
    # structure's share goes by the groundings' compliance; Drake's point
    # contact of ~1 mm penetration under the machine's weight is this order).
    contact_stiffness: float = 1.0e6
    # Where it was loaded from (set by the loader; not a file key).
    path: str = ""

    def model_location(self):
        """("url", package://...) or ("file", absolute path) of the model."""
        if self.model.startswith("package://"):
            return "url", self.model
        return "file", str((Path(self.path).parent / self.model).resolve())

    def joints(self):
        """Every leg joint, the left leg's then the right's, torso down."""
        return [j for leg in self.legs for j in leg.joints]

    def validate(self):
        """Checks what needs no model file; raises ValueError naming the
        key; returns self. (The model-dependent checks: machine_problems.)"""
        if not self.model:
            raise ValueError("model: the model file must be given (URDF or SDF)")
        for key in ("body", "sensor_joint"):
            if not getattr(self.interface, key):
                raise ValueError(f"interface.{key} must name a body/joint")
        if self.interface.sensor_model not in SENSOR_MODELS:
            raise ValueError(
                f"interface.sensor_model must be one of {SENSOR_MODELS}, "
                f"got {self.interface.sensor_model!r}"
            )
        if [leg.side for leg in self.legs] != list(SIDES):
            raise ValueError(
                "legs must be two, sides 'left' then 'right', got "
                f"{[leg.side for leg in self.legs]}"
            )
        for i, leg in enumerate(self.legs):
            _validate_leg(leg, f"legs[{i}].")
        names = self.joints()
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"legs[].joints: {twice} named twice")
        for name, value in self.effort_limits.items():
            require_in_range(f"effort_limits.{name}", value, low=0.0)
        if len(self.payload.offset) != 3:
            raise ValueError(f"payload.offset must be 3 numbers, m: {self.payload}")
        require_in_range("payload.mass", self.payload.mass, low=0.0)
        require_in_range(
            "contact_stiffness", self.contact_stiffness, low=0.0, low_inclusive=False
        )
        require_in_range(
            "standing.knee_bend", self.standing.knee_bend, low=0.0, high=1.5
        )
        for key in ("bend", "angles"):
            for name, value in getattr(self.standing, key).items():
                if name not in names:
                    raise ValueError(
                        f"standing.{key}.{name}: not a leg joint (legs[].joints)"
                    )
                require_in_range(f"standing.{key}.{name}", value, low=-3.2, high=3.2)
        return self


def _validate_leg(leg, prefix):
    if not leg.joints:
        raise ValueError(f"{prefix}joints must name the leg's joints")
    for name, share in leg.passive.items():
        if name not in leg.joints:
            raise ValueError(f"{prefix}passive.{name}: not one of this leg's joints")
        require_in_range(f"{prefix}passive.{name}", share, low=0.0)
    foot = leg.foot
    if not foot.body:
        raise ValueError(f"{prefix}foot.body must name the foot body")
    if len(foot.sole_position) != 3:
        raise ValueError(f"{prefix}foot.sole_position must be 3 numbers, m")
    sole = foot.sole
    if sole.source not in SOLE_SOURCES:
        raise ValueError(
            f"{prefix}foot.sole.source must be one of {SOLE_SOURCES}, "
            f"got {sole.source!r}"
        )
    if sole.source == "description":
        for key in ("half_length", "half_width"):
            require_in_range(
                f"{prefix}foot.sole.{key}",
                getattr(sole, key),
                low=0.0,
                high=0.5,
                low_inclusive=False,
            )
    if not foot.fsr_points or any(len(p) != 2 for p in foot.fsr_points):
        raise ValueError(f"{prefix}foot.fsr_points must be [x, y] pairs, m")


def resolve_description_path(location):
    """The file of a description: a package:// URL (models/ registered) or
    a path."""
    if str(location).startswith("package://"):
        package_map = PackageMap()
        AddExoDrakeModels(package_map)
        package, _, rest = str(location)[len("package://") :].partition("/")
        if not package_map.Contains(package):
            raise FileNotFoundError(f"exoskeleton description: {location}")
        return Path(package_map.GetPath(package)) / rest
    return Path(location)


def description_not_found(location, path):
    """The FileNotFoundError of a description missing at `path` (resolved
    from `location`): it says where it looked, as an absolute path."""
    looked = Path(path).resolve()
    given = "" if str(location) == str(looked) else f" (given as {location})"
    return FileNotFoundError(f"exoskeleton description not found: {looked}{given}")


def LoadExoskeletonDescription(location=DEFAULT_EXOSKELETON):
    """The validated description at `location` (package:// URL or path).

    Raises FileNotFoundError for a missing file, ValueError naming the file
    and the key for anything else."""
    path = resolve_description_path(location)
    if not path.is_file():
        raise description_not_found(location, path)
    try:
        description = yaml_load_typed(schema=ExoskeletonDescription, filename=str(path))
    except (RuntimeError, yaml.YAMLError) as e:  # unknown keys, bad types; not YAML
        message = " ".join(str(e).split())
        raise ValueError(
            f"{path}: not a valid exoskeleton description: {message}"
        ) from None
    description.path = str(path.resolve())
    try:
        return description.validate()
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
