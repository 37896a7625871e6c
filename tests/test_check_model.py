"""exo-drake check-model: the report of a good description, and one error
line naming the item for each kind of broken one."""

import json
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
    lines = {
        line.split()[0]: line for line in out.splitlines() if line.startswith("  ")
    }
    for joint in ("l_hip_abd", "l_hip_flex", "l_knee", "l_ankle", "r_ankle"):
        assert "actuated (model)" in lines[joint], lines.get(joint)
    assert "passive" not in out  # no passive joints on this machine
    masses = _urdf_masses()
    assert f"mass: {sum(masses.values()):.2f} kg in total" in out
    assert "sole 0.250 x 0.090 m (from the description)" in out
    assert "LP feasible" in out and "(stands)" in out


def _drop_right_ankle(data):
    data["legs"][1]["joints"].remove("r_ankle")
    del data["standing"]["bend"]["r_ankle"]


def _right_knee_in_left_leg(data):
    left, right = data["legs"][0]["joints"], data["legs"][1]["joints"]
    left[2], right[2] = right[2], left[2]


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
        (_drop_right_ankle, "legs[].joints: the model's joint 'r_ankle' is in no leg"),
        (_right_knee_in_left_leg, "legs[0].joints: ['l_hip_abd', 'l_hip_flex', "),
        (
            lambda d: d["legs"][0]["foot"]["fsr_points"].append([0.2, 0.0]),
            "legs[0].foot.fsr_points: [[0.2, 0.0]] lie outside the sole",
        ),
        (
            lambda d: d["standing"]["bend"].__setitem__("l_ankle", -0.3),
            "standing.bend: the left sole is tilted 2.29 deg from level",
        ),
        (
            lambda d: d["standing"].__setitem__("angles", {"r_hip_abd": 0.1}),
            "standing.bend: the right sole is tilted 5.73 deg from level",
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


def test_a_passive_joint_needs_an_operator_share(edited_description, capsys):
    """exo_p5's hip rotation has no actuator: without its 15 N m share the
    description leaves the controller no limit there."""
    path = edited_description(
        lambda d: d["legs"][0]["passive"].pop("left_hip_rotation")
    )
    status, out = _check(path, capsys)
    assert status == 1
    assert (
        "error: legs[].passive: 'left_hip_rotation' has no actuator in the model "
        "and is not marked passive"
    ) in out


def test_a_hip_frame_turned_in_the_model_is_named(edited_description, tmp_path, capsys):
    """A y-up export: the pelvis welded to the interface turned 90 deg about
    x would amplify the wrong axes."""
    urdf = (models_path() / "exo_s8.urdf").read_text()
    weld = urdf.index('<joint name="hip_ft_sensor"')
    origin = urdf.index('<origin xyz="0 0 0"/>', weld)
    turned = tmp_path / "turned.urdf"
    turned.write_text(
        urdf[:origin]
        + '<origin xyz="0 0 0" rpy="1.5708 0 0"/>'
        + urdf[origin + len('<origin xyz="0 0 0"/>') :]
    )
    path = edited_description(lambda d: d.update(model=str(turned)), machine="exo_s8")
    status, out = _check(path, capsys)
    assert status == 1
    assert "error: interface.sensor_joint: the hip frame ('pelvis') is turned" in out


def test_a_body_without_inertia_is_named(edited_description, tmp_path, capsys):
    """A link exported with an <inertial> of mass and inertia zero, as CAD
    exports of dummy links are: Drake parses a massless body on the
    revolute knee; the check names the link's stated mass."""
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
    assert _errors(out) == [
        "error: model: link 'l_shank' has an <inertial> of mass 0.0 kg: it must "
        "be > 0 (a frame link has no <inertial>)"
    ], out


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
    np.testing.assert_array_less(45.0, tilt)  # reproduce's fall


@pytest.mark.slow
def test_the_papers_machine_checks_clean(capsys):
    status, out = _check(models_path() / "exo_p5.yaml", capsys)
    assert status == 0, out
    assert out.count("passive (operator's share)") == 4
    assert "mass: 40.76 kg in total" in out  # models/make_exo_sdf.py's links
    assert "(stands)" in out and "LP feasible" in out


def _r10_with(tmp_path, edited_description, edit_urdf, name="edited.urdf"):
    """A copy of exo_r10's description whose model is exo_r10.urdf after
    `edit_urdf(text)`."""
    urdf = tmp_path / name
    urdf.write_text(edit_urdf((models_path() / "exo_r10.urdf").read_text()))
    return edited_description(lambda d: d.update(model=str(urdf)), machine="exo_r10")


def _errors(out):
    return [line for line in out.splitlines() if line.startswith("error: ")]


@pytest.mark.parametrize("mass", ["0", "-1.5"])
def test_a_non_positive_inertial_mass_is_refused_by_name(
    tmp_path, edited_description, capsys, mass
):
    """Drake replaces an <inertial> of mass <= 0 (with its inertia kept) by
    its default 1 kg, a warning only: the check reads the file's number."""
    start = '<link name="l_shank_link">'

    def edit(urdf):
        assert urdf.count('<mass value="2.4"/>') == 2  # both shanks
        at = urdf.index(start)
        block = urdf[at:].replace('<mass value="2.4"/>', f'<mass value="{mass}"/>', 1)
        return urdf[:at] + block

    status, out = _check(_r10_with(tmp_path, edited_description, edit), capsys)
    assert status == 1
    assert _errors(out) == [
        f"error: model: link 'l_shank_link' has an <inertial> of mass "
        f"{float(mass)} kg: it must be > 0 (a frame link has no <inertial>)"
    ], out


def test_a_massless_link_on_a_revolute_joint_is_refused(
    tmp_path, edited_description, capsys
):
    """The ankle link without its <inertial> is massless on the revolute
    ankle flexion joint: no frame, an error; the sole, toe and heel links,
    massless too, stay frames (welded to the foot)."""

    def edit(urdf):
        at = urdf.index('<link name="l_ankle_link">')
        start, end = urdf.index("<inertial>", at), urdf.index("</inertial>", at)
        return urdf[:start] + urdf[end + len("</inertial>") :]

    status, out = _check(_r10_with(tmp_path, edited_description, edit), capsys)
    assert status == 1
    assert _errors(out) == [
        "error: model: body 'l_ankle_link' has no inertia (mass 0.0 kg) and "
        "moves on the revolute joint 'l_ankle_fe_joint': a massless body is a "
        "frame only welded (a fixed joint) to a body with mass"
    ], out


def test_a_standing_angle_outside_its_joints_limits_is_named(
    edited_description, capsys
):
    """exo_r10's ankle inversion range is [-0.35, 0.35] rad in its URDF."""
    limit = ET.parse(models_path() / "exo_r10.urdf").find(
        "joint[@name='l_ankle_inv_joint']/limit"
    )
    low, high = float(limit.get("lower")), float(limit.get("upper"))
    path = edited_description(
        lambda d: d["standing"].__setitem__("angles", {"l_ankle_inv_joint": 0.5}),
        machine="exo_r10",
    )
    status, out = _check(path, capsys)
    assert status == 1
    assert _errors(out) == [
        f"error: standing: 'l_ankle_inv_joint' stands at 0.5 rad, outside its "
        f"limits [{low:g}, {high:g}] rad (standing rule at knee bend 0.2 rad)"
    ], out
    # The knee stands at angles + bend x knee bend = -0.5 + 1.0 x 0.2 rad,
    # below the URDF's lower limit.
    lower = ET.parse(models_path() / "exo_r10.urdf").find(
        "joint[@name='r_knee_joint']/limit"
    )
    assert float(lower.get("lower")) == 0.0
    path = edited_description(
        lambda d: d["standing"].__setitem__("angles", {"r_knee_joint": -0.5}),
        machine="exo_r10",
    )
    status, out = _check(path, capsys)
    assert status == 1
    assert "error: standing: 'r_knee_joint' stands at -0.3 rad, outside its " in out


def test_a_joint_without_damping_is_a_warning_not_an_error(
    tmp_path, edited_description, capsys
):
    """exo_r10 with the left knee's <dynamics damping> at 0: one warning
    line, the knee's 0 in the report, and the exit status stays 0 (a short
    settle: the warning needs the whole check)."""

    def edit(urdf):
        at = urdf.index('<joint name="l_knee_joint"')
        block = urdf[at:].replace('damping="0.8"', 'damping="0"', 1)
        return urdf[:at] + block

    path = _r10_with(tmp_path, edited_description, edit)
    json_out = tmp_path / "report.json"
    status = main(
        ["check-model", str(path), "--settle", "0.05", "--json", str(json_out)]
    )
    out = capsys.readouterr().out
    assert status == 0, out
    warnings = [line for line in out.splitlines() if line.startswith("warning: ")]
    assert warnings == [
        "warning: joint 'l_knee_joint' has no damping (0 N m s/rad in the "
        "model): a loop without joint damping may not settle before a "
        "linearization"
    ], out
    assert "0 error(s), 1 warning(s)" in out
    report = json.loads(json_out.read_text())
    assert report["joint_damping"]["l_knee_joint"] == 0.0
    assert report["joint_damping"]["r_knee_joint"] == 0.8  # the URDF's
