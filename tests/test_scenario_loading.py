"""LoadScenario: files, named scenarios, text overrides, and load-time
validation that names the key path."""

import pytest

from exo_drake.diagrams.exo_scenario import ExoScenario
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.testbed_1dof import TestbedScenario


def test_text_overrides_merge_onto_the_file():
    base = LoadScenario("vi_d4_shared_slow.yaml")
    over = LoadScenario(
        "vi_d4_shared_slow.yaml",
        data="{controller: {bandwidth: 2.0}, plant: {multibody: {time_step: 0.0005}}}",
    )
    assert base.controller.bandwidth == 0.8 and over.controller.bandwidth == 2.0
    assert over.plant.time_step == 0.0005
    # Keys the text does not name keep the file's values, nested ones too.
    assert over.controller.limits.count_operator_weight
    assert over.plant.multibody.contact_model == "point"
    assert over.controller.alpha0 == base.controller.alpha0 == 3.0


def test_no_file_gives_the_schemas_defaults_and_text_still_applies():
    scenario = LoadScenario(data="{controller: {enabled: true}}")
    assert scenario.controller.enabled and scenario.name == ExoScenario().name
    testbed = LoadScenario(schema=TestbedScenario, data="{mass: 12.0}")
    assert testbed.mass == 12.0


def test_one_scenario_of_a_file_of_several_by_name(tmp_path):
    path = tmp_path / "family.yaml"
    path.write_text(
        "slow: {controller: {enabled: true, bandwidth: 0.5}}\n"
        "fast: {controller: {enabled: true, bandwidth: 3.0}}\n"
    )
    slow = LoadScenario(path, scenario_name="slow")
    fast = LoadScenario(path, scenario_name="fast")
    assert (slow.controller.bandwidth, fast.controller.bandwidth) == (0.5, 3.0)
    assert (slow.name, fast.name) == ("slow", "fast")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "{controller: {weights: {amplification: [1, 1, 1, -1, 1, 1]}}}",
            r"controller\.weights\.amplification\[3\] must be in \(0\.0",
        ),
        ("{controller: {limits: {friction: 0}}}", "controller.limits.friction"),
        (
            "{controller: {limits: {cop_margin_width: 0.2}}}",
            "controller.limits.cop_margin_length/cop_margin_width",
        ),
        (
            "{controller: {interfoot: {load_threshold: 0.7}}}",
            r"controller\.interfoot\.load_threshold must be in \[0\.0, 0\.5\)",
        ),
        ("{human: {stiffness: [1, 2]}}", "human.stiffness must have 6 entries"),
        ("{human: {phase_lag_deg: 10}}", "human.phase_lag_deg"),
        (
            "{plant: {multibody: {contact_model: soft}}}",
            "plant.multibody.contact_model must be one of",
        ),
        ("{plant: {multibody: {time_step: 0}}}", "plant.multibody.time_step"),
        ("{controler: {enabled: true}}", "controler"),
        # Types, named by key path (Drake's own message names no key).
        ('{controller: {alpha0: "three"}}', "controller.alpha0 must be a number"),
        ('{controller: {alpha0: "3.0"}}', "controller.alpha0 must be a number"),
        ("{controller: {enabled: 1}}", "controller.enabled must be true or false"),
        ("{controller: {amplified_axes: fz}}", "controller.amplified_axes must be"),
        (
            "{human: {stiffness: [1, 2, x, 4, 5, 6]}}",
            r"human\.stiffness\[2\] must be a number",
        ),
        # Meaning, checked at load.
        ("{controller: {amplified_axes: [qq]}}", "'qq' is not one of"),
        ("{controller: {amplified_axes: [fz, fz]}}", "repeats an axis"),
        ("{operator: {mass: 0}}", r"operator\.mass must be in \(0\.0"),
        (
            "{operator: {keyframes: [{time: 1.0}, {time: 0.5}]}}",
            "keyframes times must increase strictly",
        ),
        (
            "{operator: {keyframes: [{time: 0.0}, {time: 0.0}]}}",
            "keyframes times must increase strictly",
        ),
        ("{controller: {period: 0.0015}}", "whole multiple of plant.multibody"),
        ("{simulation: {log_period: 6.0}}", "log_period .* must be shorter"),
        ("{sensors: {seed: -1}}", r"sensors\.seed must be in \[0, 4294967295\]"),
        # exo_p5: 40.76 kg, half its weight 199.9 N (the operator's 75 kg
        # counted too, the default: 568 N).
        (
            "{controller: {limits: {min_normal_force: 200.0, "
            "count_operator_weight: false}}}",
            r"min_normal_force must be in \[0, 200\) N .* got 200\.0",
        ),
        (
            "{controller: {limits: {min_normal_force: 570.0}}}",
            r"min_normal_force must be in \[0, 568\) N",
        ),
        ("{controller: {fallback: hold}}", "controller.fallback must be one of"),
        ("{controller: {decay_time: 0}}", r"controller\.decay_time must be in \(0"),
        ("{controller: {bandwidth: -1}}", r"controller\.bandwidth must be in \(0"),
        ("{controller: {zeta: 0}}", r"controller\.zeta must be in \(0"),
        ("{controller: {alpha0: 0.5}}", r"controller\.alpha0 must be in \[1"),
        ("{simulation: {knee_bend: 2.0}}", r"simulation\.knee_bend must be in \[0"),
    ],
)
def test_bad_values_are_refused_at_load_naming_the_key_path(text, message):
    with pytest.raises(ValueError, match=message):
        LoadScenario("vi_d2.yaml", data=text)


def test_a_missing_path_is_never_an_installed_namesake(tmp_path):
    with pytest.raises(FileNotFoundError, match="no_such_dir"):
        LoadScenario("no_such_dir/vi_d3.yaml")
    with pytest.raises(FileNotFoundError, match="nope"):
        LoadScenario("nope.yaml")
    # A bare name is an installed scenario.
    assert LoadScenario("vi_d3.yaml").plant.payload_attached


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"controller: {alpha0: [\n", "malformed YAML at line 2, column 1"),
        (b"\x00\x01binary", "malformed YAML"),
        (b"- 1\n- 2\n", "a scenario must be a mapping"),
    ],
)
def test_malformed_files_are_one_line_errors(tmp_path, content, message):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=message) as error:
        LoadScenario(path)
    assert "\n" not in str(error.value) and str(path) in str(error.value)


def test_numbers_without_a_dot_are_numbers():
    scenario = LoadScenario("vi_d2.yaml", data="{simulation: {log_period: 1e-2}}")
    assert scenario.simulation.log_period == 0.01
