"""exo-drake sensitivity (issue 16): the overrides set exactly one
parameter, the elasticity is the log-log slope, the outputs are whole. (Its
linearizations are ExoLoopLinearizer's, tested in test_exo_linearization.py;
a run of all 43 takes ~15 min, measured in docs/model.md.)"""

import json

import numpy as np
import pytest

from exo_drake.analysis import sensitivity
from exo_drake.diagrams.scenario import LoadScenario

SCENARIO = "vi_d4_shared_slow.yaml"


@pytest.mark.parametrize("parameter", sensitivity.PARAMETERS, ids=lambda p: p.name)
def test_each_override_sets_its_parameter_and_nothing_else(parameter):
    from pydrake.common.yaml import yaml_dump_typed

    scenario = LoadScenario(SCENARIO)
    for end in ("low", "high"):
        value = sensitivity._value(scenario, parameter, end)
        changed = LoadScenario(
            SCENARIO, data=sensitivity.override(scenario, parameter, value)
        )
        assert sensitivity.default_value(changed, parameter) == pytest.approx(value)
        # Set the value back by hand: the rest of the scenario is untouched.
        back = LoadScenario(
            SCENARIO,
            data=[
                sensitivity.override(scenario, parameter, value),
                sensitivity.override(
                    scenario, parameter, sensitivity.default_value(scenario, parameter)
                ),
            ],
        )
        assert yaml_dump_typed(back) == yaml_dump_typed(
            LoadScenario(
                SCENARIO,
                data=sensitivity.override(
                    scenario, parameter, sensitivity.default_value(scenario, parameter)
                ),
            )
        )


def test_the_elasticity_is_the_log_log_slope():
    """lambda_max = c p^e at p (1 +- step): the table's elasticity is e."""
    scenario = LoadScenario(SCENARIO)
    parameters = sensitivity.selected(["actuator delay"])
    down, up = parameters[0].elasticity_factors
    e = -0.7
    results = [(("default", None), 2.0, {})]
    ends = (("low", 1 / 3), ("high", 5 / 3), (f"x{down:g}", down), (f"x{up:g}", up))
    for end, factor in ends:
        results.append((("actuator delay", end), 2.0 * factor**e, {}))
    table = sensitivity.tabulate(scenario, results, parameters)
    np.testing.assert_allclose(
        table["parameters"]["actuator delay"]["elasticity"], e, rtol=1e-12
    )


def test_an_unknown_parameter_is_refused_by_name():
    with pytest.raises(ValueError, match="unknown \\['stifness'\\]"):
        sensitivity.selected(["stifness"])


def test_the_outputs_are_written_whole_with_a_tornado(tmp_path):
    scenario = LoadScenario(SCENARIO)
    margins = {"ty": 10.0, "fx": float("nan"), "fz": 20.0}
    results = [(("default", None), 2.75, margins)]
    for p in sensitivity.PARAMETERS:
        for end, lam in (("low", 2.0), ("high", 3.5)):
            results.append(((p.name, end), lam, margins))
    table = sensitivity.tabulate(scenario, results)
    out = tmp_path / "sensitivity"
    sensitivity.write_outputs(table, out)
    saved = json.loads((out / "sensitivity.json").read_text())
    assert saved["lambda_max"] == 2.75 and saved["margins"]["fx"] is None
    assert set(saved["parameters"]) == {p.name for p in sensitivity.PARAMETERS}
    assert (out / "tornado.png").read_bytes()[:4] == b"\x89PNG"
