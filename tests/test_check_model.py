"""exo-drake check-model: the report of a good description, and one error
line naming the item for each kind of broken one."""

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from exo_drake.analysis.cli import main
from exo_drake.resources import models_path


def _check(path, capsys):
    status = main(["check-model", str(path), "--settle", "0.5"])
    return status, capsys.readouterr().out


def _urdf_masses():
    """Each link's <mass value> in models/exo_s8.urdf, read as XML (not
    through Drake)."""
    root = ET.parse(models_path() / "exo_s8.urdf").getroot()
    return {
        link.get("name"): float(link.find("inertial/mass").get("value"))
        for link in root.iter("link")
    }


@pytest.mark.slow
def test_the_second_machine_checks_clean(capsys):
    status, out = _check(models_path() / "exo_s8.yaml", capsys)
    assert status == 0, out
    assert "0 error(s)" in out
    for joint in ("l_hip_abd", "l_hip_flex", "l_knee", "l_ankle", "r_ankle"):
        assert f"  {joint} " in out and "actuated (model)" in out
    assert "passive" not in out  # no passive joints on this machine
    masses = _urdf_masses()
    assert f"mass: {sum(masses.values()):.2f} kg in total" in out
    assert "sole 0.250 x 0.090 m (from the description)" in out
    assert "LP feasible" in out and "(stands)" in out


def _misspell_knee(data):
    data["legs"][0]["joints"][2] = "l_kne"
    data["standing"]["bend"]["l_kne"] = data["standing"]["bend"].pop("l_knee")


def _edit_leg(key, value, leg=0):
    def edit(data):
        data["legs"][leg][key] = value

    return edit


@pytest.mark.parametrize(
    "edit, message",
    [
        (_misspell_knee, "legs[].joints: no joint 'l_kne' in the model"),
        (
            lambda d: d["legs"][0]["foot"].__setitem__("body", "l_toe"),
            "legs[0].foot.body: no body 'l_toe' in the model",
        ),
        (
            _edit_leg("passive", {"l_knee": 10.0}),
            "legs[].passive: 'l_knee' is marked passive but the model has an "
            "actuator on it",
        ),
        (
            lambda d: d["legs"][1]["foot"]["sole"].__setitem__("half_length", 0.2),
            "legs[1].foot.sole: the rectangle 0.400 x 0.090 m reaches outside "
            "the foot's contact points",
        ),
        (
            lambda d: d["interface"].__setitem__("sensor_joint", "l_knee"),
            "interface.sensor_joint: 'l_knee' is a revolute joint",
        ),
        (
            lambda d: d["legs"][0]["foot"].__setitem__(
                "sole_position", [0.05, 0.0, -0.03]
            ),
            "legs[0].foot.sole_position: the sole plane is -0.0340 m from the "
            "lowest contact point of 'l_foot'",
        ),
    ],
)
def test_each_broken_description_is_one_error_line(
    edited_description, capsys, edit, message
):
    status, out = _check(edited_description(edit, machine="exo_s8"), capsys)
    assert status == 1
    errors = [line for line in out.splitlines() if line.startswith("error: ")]
    assert any(message in line for line in errors), out


def test_a_body_without_inertia_is_named(edited_description, tmp_path, capsys):
    """A link exported with no inertia (mass and inertia zero, as CAD
    exports of dummy links are; Drake replaces a zero mass with a nonzero
    inertia by its default, so both are zeroed)."""
    urdf = (models_path() / "exo_s8.urdf").read_text()
    start = urdf.index('<link name="l_shank">')
    end = urdf.index("</inertial>", start)
    block = re.sub(r'<mass value="[^"]*"/>', '<mass value="0"/>', urdf[start:end])
    block = re.sub(r'(i[xyz]{2})="[^"]*"', r'\1="0"', block)
    broken = tmp_path / "massless_shank.urdf"
    broken.write_text(urdf[:start] + block + urdf[end:])
    path = edited_description(lambda d: d.update(model=str(broken)), machine="exo_s8")
    status, out = _check(path, capsys)
    assert status == 1
    assert "error: model: body 'l_shank' has no inertia (mass 0.0 kg" in out


def test_a_slippery_sole_is_named(tmp_path, edited_description, capsys):
    """Soles of friction 0.3 on the 0.8 ground: contact 0.44, below the
    controller's default 0.6 pyramid."""
    urdf = (models_path() / "exo_s8.urdf").read_text()
    assert urdf.count('<drake:mu_static value="0.8"/>') == 12
    slippery = tmp_path / "slippery.urdf"
    slippery.write_text(
        urdf.replace(
            '<drake:mu_static value="0.8"/>', '<drake:mu_static value="0.3"/>'
        ).replace('<drake:mu_dynamic value="0.8"/>', '<drake:mu_dynamic value="0.3"/>')
    )
    path = edited_description(lambda d: d.update(model=str(slippery)), machine="exo_s8")
    status, out = _check(path, capsys)
    assert status == 1
    assert (
        "error: legs[0].foot: controller.limits.friction 0.6 exceeds the contact's "
        "friction coefficient 0.436 (sole 0.3, ground 0.8)"
    ) in out


def test_unknown_keys_and_missing_files_are_one_line(
    edited_description, tmp_path, capsys
):
    path = edited_description(lambda d: d.update(soles=1), machine="exo_s8")
    status, out = _check(path, capsys)
    assert status == 1 and "error: " in out and "soles" in out
    status = main(["check-model", str(tmp_path / "absent.yaml")])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "absent.yaml" in err
    # A model file given where the description goes: one line, not a trace.
    status, out = _check(models_path() / "exo_s8.urdf", capsys)
    assert status == 1
    assert "error: " in out and "not a valid exoskeleton description" in out


@pytest.mark.slow
def test_a_machine_that_falls_over_at_zero_torque(edited_description, capsys):
    """A 300 kg backpack 0.3 m behind the hip: 880 N m on the operator's
    400 N m/rad pitch spring, far more than 10 deg."""
    urdf = (models_path() / "exo_s8.urdf").read_text()
    assert urdf.count('<mass value="10.0"/>') == 1  # the pelvis
    heavy = urdf.replace('<mass value="10.0"/>', '<mass value="300.0"/>')
    heavy = heavy.replace('<origin xyz="-0.15 0 0.1"/>', '<origin xyz="-0.3 0 0.1"/>')
    path = edited_description(None, machine="exo_s8")
    model = path.with_name("heavy.urdf")
    model.write_text(heavy)
    text = path.read_text().replace(str(models_path() / "exo_s8.urdf"), str(model))
    path.write_text(text)
    status, out = _check(path, capsys)
    assert status == 1, out
    assert "error: standing: the machine falls over at zero torque" in out
    tilt = float(out.split("tilt ")[1].split(" deg")[0])
    assert tilt > 10.0
    np.testing.assert_array_less(10.0, tilt)


@pytest.mark.slow
def test_the_papers_machine_checks_clean(capsys):
    status, out = _check(models_path() / "exo_p5.yaml", capsys)
    assert status == 0, out
    assert out.count("passive (operator's share)") == 4
    assert "mass: 40.76 kg in total" in out  # models/make_exo_sdf.py's links
    assert "(stands)" in out and "LP feasible" in out
