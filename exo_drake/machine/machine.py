"""A machine: an exoskeleton description checked against its model file.

MakeMachine reads what the description names from the parsed model (the
actuators and their effort limits, the feet's contact points, the bodies'
masses) and returns a Machine, the one object every part of the pipeline
reads its facts from: the plant, the controller's own model, the
inter-foot task, the sensors, the operator, the monitor and the tuning.
machine_problems lists every inconsistency as one line naming the item,
for `exo-drake check-model`. A massless body welded to a body with mass is
a frame (a ROS export's sole or camera link), listed apart from the masses.
"""

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from exo_drake.machine.description import (
    DEFAULT_EXOSKELETON,
    LoadExoskeletonDescription,
    description_not_found,
    resolve_description_path,
)
from exo_drake.machine.feet import SOLE_TOLERANCE, Foot, FootSole
from exo_drake.machine.machine_checks import check_model
from exo_drake.resources import AddExoDrakeModels

__all__ = [
    "SOLE_TOLERANCE",
    "FootSole",
    "Foot",
    "Machine",
    "MakeMachine",
    "LoadMachine",
    "machine_problems",
    "ParseModel",
    "model_file",
]


@dataclass(frozen=True)
class Machine:
    """One exoskeleton's facts, from its description and model file."""

    description: object  # the ExoskeletonDescription
    model_name: str
    joints: tuple  # every leg joint: the controller's order
    actuated: tuple  # the actuated joints in the plant's actuation order
    passive: dict  # passive joint -> the operator's share, N m
    effort_limits: np.ndarray  # per actuated joint, N m (model or override)
    interface_body: str
    sensor_joint: str
    hip_frame: str  # the sensor weld's child body: the backpack task frame
    feet: tuple  # (left Foot, right Foot)
    payload_frame: str
    payload_offset: np.ndarray
    payload_mass: float
    masses: dict  # body name -> kg (bodies with mass)
    # Massless bodies welded to a body with mass (a ROS export's sole, toe
    # or camera links): frame -> that body.
    frames: dict = field(default_factory=dict)
    # Every one-degree joint's damping, N m s/rad (the model's).
    joint_damping: dict = field(default_factory=dict)
    # Each leg's hip flexion joint, and the hip frame's origin from the
    # midpoint of their origins standing, in the hip frame, m.
    hip_joints: tuple = ()
    hip_frame_from_hip_joints: np.ndarray = field(
        default_factory=lambda: np.full(3, np.nan)
    )

    @property
    def knee_bend(self):
        """The nominal standing knee bend, rad (the description's)."""
        return float(self.description.standing.knee_bend)

    @property
    def sides(self):
        return tuple(foot.side for foot in self.feet)

    @property
    def sole(self):
        """The sole rectangle (the same on both feet; MakeMachine checks)."""
        return self.feet[0].sole

    @property
    def num_fsr(self):
        """Insole sensors per foot."""
        return len(self.feet[0].fsr_points_F)

    def torque_limits(self):
        """|tau| limit per joint in the controller's order, N m: actuated,
        the effort limit; passive, the operator's share."""
        effort = dict(zip(self.actuated, self.effort_limits, strict=True))
        return np.array([effort.get(j, self.passive.get(j)) for j in self.joints])

    def sagittal_joints(self):
        """The joints the standing rule bends (the legs' sagittal chains),
        in the joint order."""
        bend = self.description.standing.bend
        return tuple(j for j in self.joints if bend.get(j, 0.0))

    def actuated_indices(self):
        """Positions of the actuated joints (plant order) in self.joints."""
        return [self.joints.index(j) for j in self.actuated]

    def total_mass(self):
        return float(sum(self.masses.values()))


def ParseModel(plant, description):
    """Parses the description's model file into `plant` (not finalized);
    returns its model instance."""
    parser = Parser(plant)
    AddExoDrakeModels(parser.package_map())
    kind, location = description.model_location()
    instances = (
        parser.AddModels(url=location)
        if kind == "url"
        else parser.AddModels(file_name=location)
    )
    if len(instances) != 1:
        raise ValueError(
            f"model: {location} holds {len(instances)} models; a machine's file "
            "holds one"
        )
    return instances[0]


@lru_cache(maxsize=16)
def _description(path, mtime):
    del mtime  # part of the key: an edited description is read again
    return LoadExoskeletonDescription(path)


@lru_cache(maxsize=16)
def _load(path, mtime, model_mtime):
    del model_mtime  # part of the key: an edited model file is read again
    return MakeMachine(_description(path, mtime))


def model_file(description):
    """The path of a description's model file (its package URL resolved)."""
    kind, location = description.model_location()
    if kind == "url":
        location = resolve_description_path(location)
    return Path(location)


def _model_mtime(description):
    location = model_file(description)
    return location.stat().st_mtime_ns if location.is_file() else 0


def LoadMachine(location=DEFAULT_EXOSKELETON):
    """The Machine of the description at `location` (package:// or path),
    checked; cached per file (read again when it or its model file changes).

    Raises ValueError listing the problems, FileNotFoundError if missing."""
    path = resolve_description_path(location)
    if not path.is_file():
        raise description_not_found(location, path)
    path = path.resolve()
    mtime = path.stat().st_mtime_ns
    model_mtime = _model_mtime(_description(str(path), mtime))
    return _load(str(path), mtime, model_mtime)


def MakeMachine(description):
    """The Machine of a validated description; raises ValueError listing
    every problem machine_problems finds (one per line)."""
    machine, problems = machine_problems(description)
    if problems:
        raise ValueError(
            f"{description.path or 'exoskeleton description'}: " + "; ".join(problems)
        )
    return machine


def _parsed(description):
    """(plant, scene_graph, instance) of the model, finalized, or raises
    ValueError naming the model file."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    kind, location = description.model_location()
    if kind == "file" and not Path(location).is_file():
        raise ValueError(f"model: file not found: {location}")
    try:
        instance = ParseModel(plant, description)
        plant.Finalize()
    except RuntimeError as e:
        raise ValueError(f"model: {location} does not parse: {e}") from None
    return plant, scene_graph, instance


def machine_problems(description):
    """(Machine or None, [problem, ...]): every item of the description
    missing from the model or inconsistent with it, one line each."""
    try:
        plant, scene_graph, instance = _parsed(description)
    except ValueError as e:
        return None, [str(e)]
    facts, problems = check_model(description, plant, scene_graph, instance)
    if problems:
        return None, problems
    return Machine(description=description, **facts), []
