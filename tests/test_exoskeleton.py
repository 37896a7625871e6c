"""The exoskeleton model, the worn-exoskeleton diagram and its sensors."""

import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.systems.framework import DiagramBuilder

from exo_drake.diagrams.exo_scenario import ExoScenario, PushConfig
from exo_drake.diagrams.exo_station import MakeExoStation
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.simulate_exo import SimulateScenario
from exo_drake.human.operator import Keyframe
from exo_drake.machine.exoskeleton import AddExoskeleton, ExoPlantConfig
from exo_drake.machine.machine import LoadMachine
from exo_drake.machine.sensors import SensorChannelConfig
from exo_drake.math.spatial_force import rotation_from_quaternion

#: Standard gravity, m/s^2 (Drake's default field).
GRAVITY = 9.81

REPO = Path(__file__).resolve().parents[1]
LINK_MASSES = {  # models/make_exo_sdf.py: backpack, interface, 2 x leg links
    "backpack": 18.56,
    "interface": 0.2,
    "legs": 2 * (1.0 + 1.0 + 4.0 + 3.0 + 0.5 + 1.5),
}
EXO_MASS = sum(LINK_MASSES.values())
#: The paper's machine, from models/exo_p5.yaml.
MACHINE = LoadMachine()
SOLE, SOLE_CENTRE_F = MACHINE.sole, MACHINE.feet[0].sole_position


def _plant(config=None):
    builder = DiagramBuilder()
    return AddExoskeleton(builder, config)


def test_model_joints_actuators_and_mass():
    exo = _plant()
    plant = exo.plant
    names = list(MACHINE.joints)
    assert len(names) == 12
    assert names[:6] == [
        "left_hip_abduction",
        "left_hip_flexion",
        "left_hip_rotation",
        "left_knee",
        "left_ankle_flexion",
        "left_ankle_roll",
    ]
    for name in names:
        joint = plant.GetJointByName(name)
        assert joint.type_name() == "revolute"
        assert np.all(np.isfinite(joint.position_lower_limits()))
    assert plant.num_positions() == 7 + 12 and plant.num_velocities() == 6 + 12
    actuated = [
        plant.get_joint_actuator(i).joint().name()
        for i in plant.GetJointActuatorIndices()
    ]
    assert actuated == list(MACHINE.actuated) and len(actuated) == 8
    assert not {"left_hip_rotation", "left_ankle_roll", "right_hip_rotation"} & set(
        actuated
    )
    for name in actuated:
        assert plant.GetJointActuatorByName(name).effort_limit() > 0
    np.testing.assert_allclose(exo.exoskeleton_mass(), EXO_MASS, rtol=1e-12)
    with_payload = _plant(ExoPlantConfig(payload_attached=True))
    np.testing.assert_allclose(with_payload.exoskeleton_mass(), EXO_MASS + 11.0)


def test_sole_friction_is_what_the_model_says():
    exo = _plant()
    plant, scene_graph = exo.plant, exo.scene_graph
    inspector = scene_graph.model_inspector()
    for side in ("left", "right"):
        ids = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(f"{side}_foot"))
        assert len(ids) == 6  # several contact points per foot
        for geometry in ids:
            props = inspector.GetProperties(geometry, Role.kProximity)
            friction = props.GetProperty("material", "coulomb_friction")
            np.testing.assert_allclose(friction.dynamic_friction(), 0.8)
            np.testing.assert_allclose(friction.static_friction(), 0.8)


def test_the_library_sole_is_the_one_the_model_stands_on():
    """The description's sole (models/exo_p5.yaml) against
    the model file's sole contact spheres: they touch the sole plane and
    span the rectangle (the SDF writes positions to 0.1 mm)."""
    exo = _plant()
    plant, inspector = exo.plant, exo.scene_graph.model_inspector()
    for side in ("left", "right"):
        ids = plant.GetCollisionGeometriesForBody(plant.GetBodyByName(f"{side}_foot"))
        centres = np.array([inspector.GetPoseInFrame(g).translation() for g in ids])
        radii = np.array([inspector.GetShape(g).radius() for g in ids])
        offsets = centres - SOLE_CENTRE_F
        np.testing.assert_allclose(offsets[:, 2] - radii, 0.0, atol=1e-12)
        np.testing.assert_allclose(
            [offsets[:, 0].max(), -offsets[:, 0].min()], SOLE.half_length, atol=1e-4
        )
        np.testing.assert_allclose(
            [offsets[:, 1].max(), -offsets[:, 1].min()], SOLE.half_width, atol=1e-4
        )


def test_committed_sdf_is_what_the_generator_writes():
    sys.path.insert(0, str(REPO / "models"))
    try:
        import make_exo_sdf
    finally:
        sys.path.pop(0)
    assert (REPO / "models" / "exo_p5.sdf").read_text() == make_exo_sdf.make_sdf()


def _settled_vi_d1(duration=3.0):
    scenario = LoadScenario(REPO / "diagrams" / "vi_d1.yaml")
    scenario.simulation.duration = duration
    return SimulateScenario(scenario)


@pytest.mark.slow
def test_vi_d1_statics_balance_and_calibration():
    log, exo_diagram = _settled_vi_d1()
    since = 2.0
    # The operator carries the interface body and the backpack's reaction; the
    # ground carries the rest of the exoskeleton and the operator's weight.
    operator_weight = exo_diagram.scenario.operator.mass * GRAVITY
    late = log.time >= since
    quaternion = [np.mean(log[f"hip_q{c}"][late]) for c in "wxyz"]
    R_WH = rotation_from_quaternion(quaternion)
    backpack_W = R_WH @ [np.mean(log[f"backpack_true_f{c}"][late]) for c in "xyz"]
    ground_W = [
        log.mean(f"grf_left_{c}", since) + log.mean(f"grf_right_{c}", since)
        for c in "xyz"
    ]
    weights = (EXO_MASS - LINK_MASSES["interface"]) * GRAVITY + operator_weight
    # Vertical: ground + backpack carry every weight (within 1 %).
    np.testing.assert_allclose(ground_W[2] + backpack_W[2], weights, rtol=0.01)
    # Horizontal: nothing else pushes.
    np.testing.assert_allclose(ground_W[:2], -backpack_W[:2], atol=0.01 * weights)
    backpack = log.mean("backpack_true_fz", since)
    # Fig. 8.A: about 300 N and 35 N m with zero torque, the calibration
    # targets models/exo_p5.yaml states (and the paper's numbers).
    calibration = MACHINE.description.calibration
    assert (
        calibration.zero_torque_backpack_fz,
        calibration.zero_torque_backpack_ty,
    ) == (
        300.0,
        35.0,
    )
    np.testing.assert_allclose(backpack, calibration.zero_torque_backpack_fz, rtol=0.03)
    np.testing.assert_allclose(
        log.mean("backpack_true_ty", since),
        calibration.zero_torque_backpack_ty,
        rtol=0.05,
    )
    np.testing.assert_allclose(log["tau_applied_left_knee"], 0.0, atol=0)


@pytest.mark.slow
def test_friction_holds_a_20_newton_push_without_sliding():
    scenario = ExoScenario()
    scenario.simulation.duration = 3.0
    scenario.push = PushConfig(
        body="left_foot",
        force_W=[20.0, 0, 0],
        point_B=[0.04, 0, -0.07],
        start=1.0,
        stop=3.0,
    )
    diagram = MakeExoStation(scenario)
    from pydrake.systems.analysis import Simulator

    context = diagram.create_context()
    simulator = Simulator(diagram.diagram, context)
    plant = diagram.plant
    foot = plant.GetBodyByName("left_foot")

    def foot_xy():
        pose = plant.EvalBodyPoseInWorld(plant.GetMyContextFromRoot(context), foot)
        return pose.translation()[:2].copy()

    simulator.AdvanceTo(0.99)
    before = foot_xy()
    grf_before = diagram.diagram.GetOutputPort("foot_contact_forces_W").Eval(context)[0]
    simulator.AdvanceTo(3.0)
    assert np.linalg.norm(foot_xy() - before) < 1e-3
    grf = diagram.diagram.GetOutputPort("foot_contact_forces_W").Eval(context)[0]
    np.testing.assert_allclose(grf - grf_before, -20.0, atol=0.5)  # friction took it


@pytest.mark.slow
def test_fsr_centre_of_pressure_against_the_true_one():
    scenario = ExoScenario()
    scenario.simulation.duration = 0.05
    cases = [
        (0.5, [0.0, 0.0]),
        (0.7, [0.05, -0.04]),
        (0.2, [-0.06, 0.08]),
        (1.0, [0.03, 0.0]),
    ]
    for share, offsets in cases:
        scenario.operator.keyframes = [Keyframe(left_share=share, cop_offset=offsets)]
        log, exo_diagram = SimulateScenario(scenario)
        plant = exo_diagram.plant
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, exo_diagram.initial_positions)
        truth = np.zeros(2)
        for side, w, dx in (
            ("left", share, offsets[0]),
            ("right", 1 - share, offsets[1]),
        ):
            pose = plant.EvalBodyPoseInWorld(
                context, plant.GetBodyByName(f"{side}_foot")
            )
            truth += w * pose.multiply([0.04 + dx, 0.0, -0.07])[:2]
        estimate = np.array([log["cop_x"][-1], log["cop_y"][-1]])
        # 12 sensors sampling the pressure: within 1.5 cm, exact when centred.
        np.testing.assert_allclose(estimate, truth, atol=0.015)
    assert MACHINE.feet[0].fsr_points_F.shape == (12, 3)


@pytest.mark.slow
def test_sensor_channels_bias_noise_saturation_and_force_leak():
    scenario = ExoScenario()
    scenario.simulation.duration = 2.0
    log_clean, _ = SimulateScenario(scenario)
    scenario.sensors.backpack = SensorChannelConfig(
        bias=5.0, noise_std=2.0, saturation=250.0
    )
    scenario.sensors.force_leak = [0, 0, 0, 0, 0, 0.5]
    log, _ = SimulateScenario(scenario)
    late = log.time > 1.0
    # Force leak and saturation on Fz: (1 - 0.5) * ~300 + 5 stays under 250.
    np.testing.assert_allclose(
        np.mean(log["backpack_fz"][late]),
        0.5 * np.mean(log_clean["backpack_true_fz"][late]) + 5.0,
        atol=0.5,
    )
    # Noise: the measured spread is the configured one (100 samples, 20 %).
    residual = log["backpack_tx"][late] - log_clean["backpack_true_tx"][late] - 5.0
    np.testing.assert_allclose(np.std(residual), 2.0, rtol=0.2)
    assert np.max(np.abs(log["backpack_fz"])) <= 250.0
    np.testing.assert_array_equal(
        log["backpack_true_fz"], log_clean["backpack_true_fz"]
    )


def test_actuators_saturate_and_passive_joints_get_no_torque():
    scenario = ExoScenario()
    diagram = MakeExoStation(scenario)
    context = diagram.create_context()
    command = np.array([1e4, -1e4, 1e4, -1e4, 10.0, 0.0, 0.0, 0.0])
    diagram.diagram.GetInputPort("actuator_torque_command").FixValue(context, command)
    from pydrake.systems.analysis import Simulator

    Simulator(diagram.diagram, context).AdvanceTo(0.1)
    applied = diagram.diagram.GetOutputPort("actuator_torque_applied").Eval(context)
    limits = [
        diagram.plant.GetJointActuatorByName(n).effort_limit() for n in MACHINE.actuated
    ]
    np.testing.assert_allclose(applied[:4], np.array(limits[:4]) * np.sign(command[:4]))
    np.testing.assert_allclose(applied[4], 10.0, rtol=0.05)  # eta settled
    assert diagram.plant.get_actuation_input_port().size() == 8  # none for passive


@pytest.mark.slow
def test_same_scenario_twice_gives_identical_logs_and_seed_matters():
    scenario = ExoScenario()
    scenario.simulation.duration = 0.5
    scenario.sensors.encoders = SensorChannelConfig(noise_std=1e-3)
    first, _ = SimulateScenario(scenario)
    second, _ = SimulateScenario(scenario)
    for name in first.columns:
        np.testing.assert_array_equal(first[name], second[name])
    scenario.sensors.seed = 7
    third, _ = SimulateScenario(scenario)
    assert not np.array_equal(first["q_left_knee"], third["q_left_knee"])


def _write(tmp_path, text):
    path = tmp_path / "scenario.yaml"
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize(
    "text, message",
    [
        ("operatr:\n  mass: 70\n", "operatr"),
        ("operator:\n  weight: 70\n", "weight"),
        ("operator:\n  mass: -1\n", "operator.mass"),
        ("human:\n  stiffness: [1, 2, 3]\n", "human.stiffness"),
        ("human:\n  phase_lag_deg: 0\n", "phase_lag_deg"),
        ("actuators:\n  delay: 0.0025\n", "delay"),
        ("sensors:\n  fsr:\n    noise_std: -1\n", "sensors.fsr.noise_std"),
        ("plant:\n  payload_mass: -2\n", "payload_mass"),
        ("simulation:\n  duration: 0\n", "simulation.duration"),
    ],
)
def test_scenario_errors_name_the_field(tmp_path, text, message):
    with pytest.raises(ValueError, match=message):
        LoadScenario(_write(tmp_path, text))


@pytest.mark.slow
def test_simulate_command_writes_logs_plots_and_replay(tmp_path):
    from exo_drake.analysis.cli import main

    out = tmp_path / "run"
    assert main(["simulate", "vi_d1.yaml", "--duration", "0.3", "--out", str(out)]) == 0
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert header[:2] == ["time", "backpack_tx"] and "q_right_ankle_roll" in header
    data = np.load(out / "log.npz")
    assert data["backpack_fz"].shape == data["time"].shape
    assert (out / "fig8_rows.png").read_bytes()[:4] == b"\x89PNG"
    html = (out / "replay.html").read_text()
    assert "<script" in html and 'src="http' not in html and len(html) > 1_000_000
    # The recorded animation moves the contact-force arrows and the centre
    # of pressure markers, not only the robot.
    import base64
    import re

    blobs = [base64.b64decode(b) for b in re.findall(r"base64,([A-Za-z0-9+/=]+)", html)]
    animation = [b for b in blobs if b"animation" in b]
    assert len(animation) == 1
    for path in (b"contact_forces", b"centres_of_pressure/operator"):
        assert path in animation[0], path
    assert (out / "scenario.yaml").read_text().startswith("name: vi_d1")


@pytest.mark.slow
def test_straps_lift_the_swing_foot_and_weight_follows_the_schedule():
    scenario = ExoScenario()
    scenario.simulation.duration = 3.5
    scenario.operator.keyframes = [
        Keyframe(time=0.0, left_share=0.5),
        Keyframe(time=1.0, left_share=0.0),
        Keyframe(time=2.0, left_share=0.0),
        Keyframe(time=2.5, left_share=0.0, swing_height=[0.05, 0.0]),
    ]
    log, exo_diagram = SimulateScenario(scenario)
    operator_weight = scenario.operator.mass * GRAVITY
    stance = (log.time > 1.5) & (log.time < 2.0)
    swing = log.time > 3.0
    # Weight on the right foot; the exoskeleton's own left leg still rests.
    assert np.all(log["grf_right_z"][stance] > operator_weight)
    np.testing.assert_allclose(log["grf_left_z"][swing], 0.0, atol=1e-6)  # lifted
    assert np.all(np.isfinite(log["backpack_true_fz"]))


@pytest.mark.slow
@pytest.mark.parametrize(
    "name",
    [
        "vi_d1.yaml",
        "vi_d2.yaml",
        "vi_d3.yaml",
        "vi_d4.yaml",
        "vi_d4_shared_slow.yaml",
        "squat_zero_torque.yaml",
        "weight_shift_zero_torque.yaml",
    ],
)
def test_shipped_scenarios_load_and_run(name):
    scenario = LoadScenario(name)  # found among the installed scenarios
    scenario.simulation.duration = 0.2
    log, _ = SimulateScenario(scenario)
    assert all(np.all(np.isfinite(column)) for column in log.columns.values())


def test_foot_contact_sums_by_hand():
    """Each contact's force acts on body B and minus on body A (Drake's
    contact_force()); a foot's sums are its forces and sum p f_z, a body
    that is no foot adds nothing."""
    from exo_drake.machine.exoskeleton import foot_contact_sums

    foot_of_body = np.array([-1, 0, -1, 1])  # bodies 1 and 3 are the feet
    bodies = np.array([[0, 1], [3, 0], [0, 1], [2, 0]])  # [A, B] per contact
    forces = np.array(
        [[1.0, 2.0, 10.0], [0.5, 0.0, -20.0], [0.0, -1.0, 30.0], [9, 9, 9]]
    )
    points = np.array([[0.1, 0.2, 0.0], [0.3, -0.1, 0.0], [-0.1, 0.0, 0.0], [5, 5, 5]])
    sums, moments = foot_contact_sums(foot_of_body, bodies, forces, points)
    np.testing.assert_allclose(sums, [[1.0, 1.0, 40.0], [-0.5, 0.0, 20.0]], atol=1e-15)
    np.testing.assert_allclose(
        moments,
        [[10 * 0.1 + 30 * -0.1, 10 * 0.2, 0.0], [20 * 0.3, 20 * -0.1, 0.0]],
        atol=1e-15,
    )
