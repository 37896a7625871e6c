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
