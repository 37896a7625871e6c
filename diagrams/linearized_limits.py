"""The linearized bandwidth limits on record, and the load-time warning of a
scenario whose bandwidth exceeds the one for its loop.

`exo-drake linearize` finds, per set of amplified axes, the largest
amplification bandwidth at which the linearized closed loop of a scenario
standing is stable (exo_drake.frequency.exo_linearization) and writes it
as a LinearizedLimit to DIR/limits.yaml; records/linearized_limits.yaml
holds the ones this project has measured. A record applies to a scenario
whose loop is the same: its fingerprint (loop_fingerprint) hashes every
setting that enters the linearized loop, so a changed operator, actuator,
contact model, payload or gain makes the record silent rather than wrong
(tests/test_linearized_limits.py checks each record against its scenario
file, so a stale record fails the tests).
"""

import functools
import hashlib
import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed, yaml_load, yaml_load_typed

from exo_drake.diagrams import SCENARIOS_DIR
from exo_drake.machine.machine import model_file
from exo_drake.math.spatial_force import BACKPACK_AXES

__all__ = [
    "BandwidthWarning",
    "LinearizedLimit",
    "LinearizedLimits",
    "RECORDS_FILE",
    "axes_key",
    "bandwidth_warning",
    "load_records",
    "loop_fingerprint",
]

RECORDS_FILE = SCENARIOS_DIR / "records" / "linearized_limits.yaml"

#: Settings that do not enter the linearized loop (key paths): what and how
#: long it simulates, the operator's schedule (the operating point replaces
#: it), the bandwidth itself and what changes it at run time, the amplified
#: axes (a record gives a limit per set), the fallbacks and noise.
NOT_IN_LOOP = (
    ("name",),
    ("simulation",),
    ("push",),
    ("probe",),
    ("faults",),
    ("operator", "keyframes"),
    ("controller", "bandwidth"),
    ("controller", "amplified_axes"),
    ("controller", "watchdog"),
    ("controller", "bandwidth_steps"),
    ("controller", "priorities"),
    ("controller", "check_priorities"),
    ("controller", "fallback"),
    ("controller", "decay_time"),
    ("sensors", "seed"),
)


class BandwidthWarning(UserWarning):
    """A scenario's bandwidth exceeds the linearized limit of its loop."""


@dataclass
class LinearizedLimit:
    # The scenario file linearized (installed name) and its loop_fingerprint.
    scenario: str = ""
    fingerprint: str = ""
    point: str = "standing"
    # lambda_max, rad/s, per set of amplified axes (axes_key: "ty", "ty_fx_fz").
    limits: dict[str, float] = field(default_factory=dict)
    source: str = ""  # the command (and commit) that measured it


@dataclass
class LinearizedLimits:
    records: list[LinearizedLimit] = field(default_factory=list)


def load_records(path=RECORDS_FILE):
    """The records of a file (none if it is absent)."""
    path = Path(path)
    if not path.is_file():
        return []
    return list(_records(str(path), path.stat().st_mtime_ns))


@functools.lru_cache(maxsize=4)
def _records(path, mtime):  # read once per process and version of the file
    return tuple(yaml_load_typed(schema=LinearizedLimits, filename=path).records)


def write_records(records, path):
    path.write_text(yaml_dump_typed(LinearizedLimits(records=list(records))))


def axes_key(axes):
    """The limits' key of a set of amplified axes, in BACKPACK_AXES order."""
    return "_".join(a for a in BACKPACK_AXES if a in set(axes))


def loop_fingerprint(scenario):
    """A hash of the scenario's settings that enter the linearized loop,
    the machine's description (its YAML, as loaded) included."""
    data = yaml_load(data=yaml_dump_typed(scenario))
    description = scenario.plant.machine().description
    machine = yaml_load(data=yaml_dump_typed(description))
    machine.pop("path", None)  # where this checkout keeps it: not the loop
    machine["model_sha256"] = _model_digest(description)
    data["machine_description"] = machine
    for path in NOT_IN_LOOP:
        parent = data
        for key in path[:-1]:
            parent = parent.get(key, {})
        parent.pop(path[-1], None)
    text = json.dumps(data, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _model_digest(description):
    """sha256 of the machine's model file (its SDF or URDF text)."""
    return hashlib.sha256(model_file(description).read_bytes()).hexdigest()


def bandwidth_warning(scenario, records=None):
    """The warning text when an amplifying scenario's bandwidth exceeds the
    linearized limit on record for its loop and amplified axes, else None."""
    c = scenario.controller
    if not (c.enabled and c.alpha0 > 1.0):
        return None
    fingerprint, key = loop_fingerprint(scenario), axes_key(c.amplified_axes)
    for record in load_records() if records is None else records:
        limit = record.limits.get(key)
        if record.fingerprint == fingerprint and limit is not None:
            if c.bandwidth > limit:
                return (
                    f"controller.bandwidth {c.bandwidth:.3g} rad/s exceeds the "
                    f"linearized limit {limit:.3g} rad/s of this loop "
                    f"({record.point}, amplified axes {key}; measured on "
                    f"{record.scenario}, {RECORDS_FILE.name}): expect it to "
                    "oscillate"
                )
    return None


def warn_if_beyond_linearized_limit(scenario):
    message = bandwidth_warning(scenario)
    if message:
        warnings.warn(BandwidthWarning(message), stacklevel=3)
    return scenario


def linearized_limit_record(scenario_file, scenario, point, limits, source):
    """A LinearizedLimit of a scenario (LoadScenario's) and its limits
    {axes tuple: lambda_max}."""
    return LinearizedLimit(
        scenario=str(scenario_file),
        fingerprint=loop_fingerprint(scenario),
        point=point,
        limits={axes_key(axes): float(v) for axes, v in limits.items()},
        source=source,
    )
