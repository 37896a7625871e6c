"""The third machine (models/exo_r10.yaml: a URDF written as a ROS export
is, 10 joints of which 8 actuated through <transmission>s, ankle inversion
passive, massless frame links), checked against its URDF read as XML."""

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load
from pydrake.systems.framework import DiagramBuilder

from exo_drake.analysis.cli import main
from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig
from exo_drake.machine.machine import LoadMachine
from exo_drake.resources import models_path

R10 = "package://exo_drake_models/exo_r10.yaml"
URDF = ET.parse(models_path() / "exo_r10.urdf").getroot()
DESCRIPTION = yaml_load(filename=str(models_path() / "exo_r10.yaml"))


def _generator():
    models = Path(__file__).resolve().parents[1] / "models"
    sys.path.insert(0, str(models))
    try:
        import make_exo_r10_urdf
    finally:
        sys.path.pop(0)
    return make_exo_r10_urdf


def _links():
    """{link: its <inertial> mass, or None without one}."""
    out = {}
    for link in URDF.findall("link"):
        mass = link.find("inertial/mass")
        out[link.get("name")] = None if mass is None else float(mass.get("value"))
    return out


def _parent_links():
    """{child link: (parent link, joint type)} of the URDF's joints."""
    return {
        j.find("child").get("link"): (j.find("parent").get("link"), j.get("type"))
        for j in URDF.findall("joint")
    }


def test_committed_urdf_is_what_the_generator_writes():
    assert (models_path() / "exo_r10.urdf").read_text() == _generator().make_urdf()


def test_massless_frame_links_are_frames_not_masses():
    """Every link without <inertial> is a fixed-joint child whose weld
    chain reaches a link with mass: the Machine lists it as a frame on that
    link and not among the masses; the masses are the URDF's <mass> values."""
    links, parents, machine = _links(), _parent_links(), LoadMachine(R10)
    frames = {name for name, mass in links.items() if mass is None}
    assert len(frames) == 8  # sole, toe, heel per foot; camera and optical
    expected = {}
    for name in frames:
        link = name
        while links[link] is None:
            link, kind = parents[link]
            assert kind == "fixed", name
        expected[name] = link
    assert machine.frames == expected
    assert expected["camera_optical_frame"] == "pelvis_link"  # two welds up
    with_mass = {n: m for n, m in links.items() if m is not None}
    assert machine.masses == pytest.approx(with_mass, rel=1e-12)
    np.testing.assert_allclose(machine.total_mass(), 28.7, rtol=1e-12)
    exo = AddExoskeleton(DiagramBuilder(), ExoPlantConfig(exoskeleton=R10))
    np.testing.assert_allclose(exo.exoskeleton_mass(), 28.7, rtol=1e-12)


def test_the_sole_frame_link_is_the_descriptions_sole_centre():
    joint = URDF.find("joint[@name='l_sole_joint']/origin")
    sole = [float(v) for v in joint.get("xyz").split()]
    for foot in LoadMachine(R10).feet:
        np.testing.assert_allclose(foot.sole_position, sole, atol=1e-12)


def test_transmissions_give_eight_actuators_with_the_urdfs_effort_limits():
    transmissions = [t.find("joint").get("name") for t in URDF.findall("transmission")]
    effort = {
        j.get("name"): float(j.find("limit").get("effort"))
        for j in URDF.findall("joint")
        if j.get("type") == "revolute"
    }
    for t in URDF.findall("transmission"):
        assert t.find("type").text == "transmission_interface/SimpleTransmission"
        assert float(t.find("actuator/mechanicalReduction").text) == 1.0
    machine = LoadMachine(R10)
    assert len(transmissions) == 8 and machine.actuated == tuple(transmissions)
    np.testing.assert_allclose(
        machine.effort_limits, [effort[j] for j in transmissions], rtol=0
    )
    np.testing.assert_allclose(machine.effort_limits, [90, 180, 180, 110] * 2)
    exo = AddExoskeleton(DiagramBuilder(), ExoPlantConfig(exoskeleton=R10))
    assert exo.plant.num_actuators() == 8
    assert exo.plant.num_velocities() == 6 + 10


def test_ankle_inversion_is_passive_with_its_operator_share():
    machine = LoadMachine(R10)
    shares = {j: s for leg in DESCRIPTION["legs"] for j, s in leg["passive"].items()}
    assert shares == {"l_ankle_inv_joint": 12.0, "r_ankle_inv_joint": 12.0}
    assert machine.passive == shares
    assert not set(shares) & set(machine.actuated)
    for name in shares:
        assert URDF.find(f"joint[@name='{name}']/axis").get("xyz") == "1 0 0"
        limits = machine.torque_limits()[machine.joints.index(name)]
        np.testing.assert_allclose(limits, 12.0, rtol=0)
    # Joint damping as the URDF's <dynamics>: 0.3 passive, 0.8 actuated.
    damping = {
        j.get("name"): float(j.find("dynamics").get("damping"))
        for j in URDF.findall("joint")
        if j.get("type") == "revolute"
    }
    assert machine.joint_damping == pytest.approx(damping, rel=0)
    assert {damping[j] for j in shares} == {0.3}


def test_the_hip_frame_sits_above_the_hip_flexion_joints():
    """The hip flexion joints are the hip abduction links' origins, at
    (0, +-w, -HIP_DROP) in the pelvis frame (the F/T weld's child, level
    standing): the hip frame is HIP_DROP above their midpoint."""
    generator = _generator()
    machine = LoadMachine(R10)
    assert machine.hip_frame == "pelvis_link"
    assert machine.hip_joints == ("l_hip_fe_joint", "r_hip_fe_joint")
    np.testing.assert_allclose(
        machine.hip_frame_from_hip_joints, [0.0, 0.0, generator.HIP_DROP], atol=1e-12
    )


@pytest.mark.slow
def test_check_model_is_clean_on_the_third_machine(tmp_path, capsys):
    json_out = tmp_path / "report.json"
    status = main(
        [
            "check-model",
            str(models_path() / "exo_r10.yaml"),
            "--settle",
            "0.5",
            "--json",
            str(json_out),
        ]
    )
    out = capsys.readouterr().out
    assert status == 0, out
    assert "0 error(s), 0 warning(s)" in out
    links = _links()
    total = sum(m for m in links.values() if m is not None)
    assert f"mass: {total:.2f} kg in total" in out
    assert "frames (massless, welded to a body with mass): 8" in out
    assert "sole 0.274 x 0.100 m (from the description)" in out
    assert "(stands)" in out and "LP feasible" in out
    report = json.loads(json_out.read_text())
    assert set(report["frames"]) == {n for n, m in links.items() if m is None}
    assert not set(report["frames"]) & set(report["masses"])
    np.testing.assert_allclose(
        report["hip_frame_from_hip_joints_m"], [0.0, 0.0, 0.12], atol=1e-12
    )


@pytest.mark.slow
def test_it_stands_at_zero_torque():
    """exo_r10_d1 for 1.5 s: the machine rests on the operator's springs
    without falling (reproduce's fall: 0.10 m drop or 45 deg tilt; here far
    inside both), the backpack carrying part of its weight."""
    from exo_drake.control.monitor import tilt_deg
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    scenario = LoadScenario(
        "exo_r10_d1.yaml",
        data="{simulation: {duration: 1.5, meshcat_replay: false}}",
    )
    log, _ = SimulateScenario(scenario)
    drop = log["hip_z"][0] - log["hip_z"].min()
    tilt = np.max(tilt_deg(log["hip_qx"], log["hip_qy"]))
    assert drop < 0.02 and tilt < 10.0, (drop, tilt)
    weight = 28.7 * 9.81
    fz = log.mean("backpack_fz", 1.0)
    assert 0.2 * weight < fz < weight, fz
    assert log.mean("backpack_ty", 1.0) > 0.0  # the backpack's mass sits behind
