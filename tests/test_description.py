"""Machine description files (models/*.yaml): what the loader refuses, and
what the Machine reads from the model file when the description defers."""

import numpy as np
import pytest

from exo_drake.machine.description import LoadExoskeletonDescription
from exo_drake.machine.machine import LoadMachine


def test_an_effort_limit_override_replaces_the_models(edited_description):
    path = edited_description(
        lambda d: d.update(effort_limits={"l_knee": 120.0}), machine="exo_s8"
    )
    machine = LoadMachine(path)
    limits = dict(zip(machine.actuated, machine.effort_limits, strict=True))
    assert limits["l_knee"] == 120.0 and limits["r_knee"] == 150.0  # the URDF's
    np.testing.assert_allclose(machine.torque_limits()[2], 120.0)


def test_a_sole_from_the_collision_geometry_is_its_contacts_span(edited_description):
    """exo_s8's six sole spheres span 0.25 x 0.09 m about the sole centre
    (models/make_exo_urdf.py), so the derived sole is the stated one."""

    def from_collision(data):
        for leg in data["legs"]:
            leg["foot"]["sole"] = {"source": "collision"}

    machine = LoadMachine(edited_description(from_collision, machine="exo_s8"))
    stated = LoadMachine("package://exo_drake_models/exo_s8.yaml").sole
    assert machine.feet[0].sole_source == "collision"
    np.testing.assert_allclose(
        [machine.sole.half_length, machine.sole.half_width],
        [stated.half_length, stated.half_width],
        atol=1e-12,
    )


def _set(path, value):
    def edit(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return edit


@pytest.mark.parametrize(
    "edit, message",
    [
        (_set(("legs", 0, "side"), "right"), "legs must be two, sides 'left' then"),
        (_set(("legs", 0, "passive"), {"r_knee": 5.0}), "legs[0].passive.r_knee"),
        (_set(("standing", "bend"), {"l_elbow": 1.0}), "standing.bend.l_elbow"),
        (_set(("payload", "mass"), -1.0), "payload.mass"),
        (_set(("legs", 1, "foot", "fsr_points"), [[0.0]]), "legs[1].foot.fsr_points"),
        (_set(("interface", "sensor_model"), "strain"), "interface.sensor_model"),
        (_set(("contact_stiffness",), 0.0), "contact_stiffness"),
        (_set(("legs", 0, "foot", "sole", "source"), "cad"), "foot.sole.source"),
    ],
)
def test_bad_descriptions_name_the_key(edited_description, edit, message):
    path = edited_description(edit, machine="exo_s8")
    with pytest.raises(ValueError) as error:
        LoadExoskeletonDescription(path)
    assert message in str(error.value) and str(path) in str(error.value)


def _machines_and_scenarios(tmp_path, exoskeleton):
    """tmp_path/machines/x.yaml (a copy of exo_s8's description, its model
    absolute) and tmp_path/scenarios/s.yaml naming `exoskeleton`."""
    from pydrake.common.yaml import yaml_dump, yaml_load

    from exo_drake.resources import models_path

    data = yaml_load(filename=str(models_path() / "exo_s8.yaml"))
    data["model"] = str(models_path() / data["model"])
    (tmp_path / "machines").mkdir()
    (tmp_path / "machines" / "x.yaml").write_text(yaml_dump(data))
    (tmp_path / "scenarios").mkdir()
    scenario = tmp_path / "scenarios" / "s.yaml"
    scenario.write_text(f"plant:\n  exoskeleton: {exoskeleton}\n")
    return scenario


def test_a_scenarios_relative_machine_path_is_its_folders(tmp_path, monkeypatch):
    """`../machines/x.yaml` in tmp_path/scenarios/s.yaml is
    tmp_path/machines/x.yaml whatever the working directory (here a third
    folder, from which the path would name nothing)."""
    from exo_drake.diagrams.scenario import LoadScenario

    scenario_file = _machines_and_scenarios(tmp_path, "../machines/x.yaml")
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    scenario = LoadScenario(scenario_file)
    expected = (tmp_path / "machines" / "x.yaml").resolve()
    assert scenario.plant.exoskeleton == str(expected)
    assert scenario.plant.machine().description.path == str(expected)
    # A relative path given as text is the working directory's, as before.
    monkeypatch.chdir(tmp_path / "scenarios")
    text = LoadScenario(
        scenario_file, data="{plant: {exoskeleton: ../machines/x.yaml}}"
    )
    assert text.plant.exoskeleton == "../machines/x.yaml"
    assert text.plant.machine().description.path == str(expected)


@pytest.mark.parametrize("kind", ["absolute", "package"])
def test_absolute_and_package_machine_paths_are_unchanged(tmp_path, kind):
    from exo_drake.diagrams.scenario import LoadScenario

    given = (
        str((tmp_path / "machines" / "x.yaml").resolve())
        if kind == "absolute"
        else "package://exo_drake_models/exo_s8.yaml"
    )
    scenario = LoadScenario(_machines_and_scenarios(tmp_path, given))
    assert scenario.plant.exoskeleton == given


def test_a_missing_machine_says_where_it_looked(tmp_path, monkeypatch):
    from exo_drake.diagrams.scenario import LoadScenario

    scenario_file = _machines_and_scenarios(tmp_path, "../machines/absent.yaml")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError) as error:
        LoadScenario(scenario_file.relative_to(tmp_path))
    looked = (tmp_path / "machines" / "absent.yaml").resolve()
    message = str(error.value)
    assert message.count("\n") == 0
    assert f"plant.exoskeleton: exoskeleton description not found: {looked}" in (
        message
    )
    # The loader alone: the resolved path, and the location as given.
    with pytest.raises(FileNotFoundError) as error:
        LoadExoskeletonDescription("machines/absent.yaml")
    assert str(error.value) == (
        f"exoskeleton description not found: {looked} (given as machines/absent.yaml)"
    )
