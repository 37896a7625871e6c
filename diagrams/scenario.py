"""Loading typed scenarios, after Drake's convention (manipulation's
`LoadScenario`, drake's examples/hardware_sim): a file of one scenario or
of several named ones, YAML text merged on top (the command line's
`--scenario-text`), unknown keys refused, every value validated at load.

A scenario's identifier is its file stem (or, in a file of several, its
key): it is the scenario's `name` and the run's key in reports. (A file
that states `name:`, as the copy a run saves beside its logs does, keeps
it.)

A relative `plant.exoskeleton` a scenario file names is relative to that
file's folder (stored resolved: the copy a run saves loads anywhere); one
given in `data` is relative to the working directory.
"""

import dataclasses
from pathlib import Path

from pydrake.common.yaml import yaml_dump, yaml_load_typed

from exo_drake.diagrams import resolve_scenario_path
from exo_drake.diagrams.exo_scenario import ExoScenario
from exo_drake.diagrams.linearized_limits import warn_if_beyond_linearized_limit
from exo_drake.diagrams.scenario_types import check_scenario_text

__all__ = ["LoadScenario", "ScenarioOverrides", "scenario_texts"]


def LoadScenario(
    filename=None,
    *,
    data=None,
    scenario_name=None,
    schema=ExoScenario,
    warn_beyond_limit=False,
):
    """A validated scenario of type `schema` (ExoScenario, or the testbed's
    TestbedScenario).

    Args:
        filename: a scenario file: a path, or the bare file name of an
            installed scenario (diagrams/*.yaml). None: the schema's
            defaults.
        data: YAML text merged on top of the file, e.g.
            "{controller: {bandwidth: 2.0}}" (keys as in the file), or a
            sequence of such texts merged in turn (None entries skipped).
        scenario_name: in a file holding several scenarios as top-level
            keys, the one to load.
        schema: the scenario dataclass.
        warn_beyond_limit: warn (BandwidthWarning) when the bandwidth
            exceeds the linearized limit on record for the scenario's loop
            (exo_drake.diagrams.linearized_limits): for a scenario a user
            runs as given, not for a program's own trial bandwidths.

    Raises:
        ValueError naming the file (or the text), the key path, the value
        and the allowed range; FileNotFoundError if the file is missing.
    """
    scenario, source, identifier = schema(), "defaults", None
    if filename is not None:
        path = resolve_scenario_path(filename)
        if not path.is_file():
            raise FileNotFoundError(f"scenario file not found: {filename}")
        source, identifier = str(path), scenario_name or path.stem
        before = _exoskeleton(scenario)
        scenario = _load(
            source,
            dict(filename=str(path), child_name=scenario_name),
            schema,
            scenario,
        )
        if _exoskeleton(scenario) != before:
            _anchor_exoskeleton(scenario.plant, path.parent)
    for text in scenario_texts(data):
        if text:
            source = f"{source} + --scenario-text {text!r}"
            scenario = _load(source, dict(data=text), schema, scenario)
    if identifier is not None and scenario.name == schema().name:
        scenario.name = identifier  # a file that names itself keeps its name
    try:
        scenario.validate()
    except ValueError as e:
        raise ValueError(f"{source}: {e}") from None
    if warn_beyond_limit and schema is ExoScenario:
        warn_if_beyond_linearized_limit(scenario)
    return scenario


def _exoskeleton(scenario):
    """The machine a scenario names (None for a schema without a plant)."""
    return getattr(getattr(scenario, "plant", None), "exoskeleton", None)


def _anchor_exoskeleton(plant, folder):
    """A relative description path (not package://) is the scenario file's
    folder's: made absolute, so the error of a missing file says where it
    looked."""
    location = plant.exoskeleton
    if location.startswith("package://") or Path(location).is_absolute():
        return
    plant.exoskeleton = str((Path(folder) / location).resolve())


def _load(source, where, schema, defaults):
    try:
        check_scenario_text(schema, **where)
        return yaml_load_typed(schema=schema, defaults=defaults, **where)
    except (RuntimeError, ValueError, OSError) as e:
        message = " ".join(str(e).split())  # one line
        raise ValueError(f"{source}: {message}") from None


def scenario_texts(data):
    """LoadScenario's `data` as a list of texts: one text, a sequence of
    them, or None (none); so that a caller can add overrides of its own."""
    return [data] if isinstance(data, str) else list(data or ())


def ScenarioOverrides(**sections):
    """YAML text for LoadScenario's `data` from nested values: dicts,
    sequences, numbers, strings and dataclasses (e.g. a Keyframe), so a
    program sets what it needs the way a user would on the command line.
    ScenarioOverrides(controller=dict(bandwidth=2.0)) is
    "controller:\n  bandwidth: 2.0\n"."""
    return yaml_dump(_plain(sections))


def _plain(value):
    if dataclasses.is_dataclass(value):
        return _plain(dataclasses.asdict(value))
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "item"):  # a numpy scalar
        return value.item()
    return value
