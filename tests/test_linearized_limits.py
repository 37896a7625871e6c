"""The linearized bandwidth limits on record and the load-time warning beyond
them (issue 15, item 3)."""

import re
import warnings
from pathlib import Path

import numpy as np

from exo_drake.diagrams.linearized_limits import (
    BandwidthWarning,
    bandwidth_warning,
    load_records,
    loop_fingerprint,
)
from exo_drake.diagrams.scenario import LoadScenario

RECORDS = load_records()
SHARED = "vi_d4_shared_slow.yaml"


def test_every_record_matches_its_scenario_file():
    """A record whose scenario (or a default, or the machine's description)
    changed is stale: re-run `exo-drake linearize` and copy its limits.yaml."""
    assert {r.scenario for r in RECORDS} >= {SHARED}
    for record in RECORDS:
        assert record.fingerprint == loop_fingerprint(LoadScenario(record.scenario))
        assert set(record.limits) <= {"ty", "fx", "fz", "ty_fx_fz"}
        assert all(np.isfinite(v) and v > 0 for v in record.limits.values())


def _warns(text):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        LoadScenario(SHARED, data=text, warn_beyond_limit=True)
    return [str(w.message) for w in caught if w.category is BandwidthWarning]


def test_a_bandwidth_beyond_the_limit_of_its_axes_warns_at_load():
    limits = next(r for r in RECORDS if r.scenario == SHARED).limits
    both = limits["ty_fx_fz"] * 1.05
    (message,) = _warns(f"{{controller: {{bandwidth: {both}}}}}")
    assert f"linearized limit {limits['ty_fx_fz']:.3g} rad/s" in message
    assert "ty_fx_fz" in message and "controller.bandwidth" in message
    assert _warns(f"{{controller: {{bandwidth: {limits['ty_fx_fz'] * 0.95}}}}}") == []
    # Pitch alone has the higher limit of its own set.
    assert _warns(f"{{controller: {{bandwidth: {both}, amplified_axes: [ty]}}}}") == []
    high = limits["ty"] * 1.05
    assert _warns(f"{{controller: {{bandwidth: {high}, amplified_axes: [ty]}}}}")
    # Settings outside the loop keep the record; a changed loop silences it.
    assert _warns(f"{{controller: {{bandwidth: {both}}}, simulation: {{duration: 1}}}}")
    assert _warns(f"{{controller: {{bandwidth: {both}, alpha0: 1.0}}}}") == []
    changed = "{human: {stiffness: [300, 300, 300, 2000, 2000, 2000]}}"
    scenario = LoadScenario(
        SHARED, data=[changed, f"{{controller: {{bandwidth: {both}}}}}"]
    )
    assert bandwidth_warning(scenario) is None


def test_the_readme_states_the_recorded_limits():
    """The documentation's table of linearized limits (docs/command-line.md)
    gives the record's figures."""
    limits = next(r for r in RECORDS if r.scenario == SHARED).limits
    readme = (Path(__file__).parents[1] / "docs" / "command-line.md").read_text()
    for key, row in (
        ("ty", "ty"),
        ("fx", "fx"),
        ("fz", "fz"),
        ("ty_fx_fz", "ty, fx, fz"),
    ):
        match = re.search(rf"^\| {re.escape(row)} \| ([0-9.]+) ", readme, re.MULTILINE)
        assert match, row
        np.testing.assert_allclose(float(match.group(1)), limits[key], atol=0.005)


def test_simulate_warns_in_one_line_and_programs_trials_do_not(tmp_path, capsys):
    from exo_drake.analysis.cli import main

    argv = ["simulate", SHARED, "--out", str(tmp_path / "run"), "--no-replay"]
    text = "{controller: {bandwidth: 3.0}, simulation: {duration: 0.02}}"
    assert main([*argv, "--scenario-text", text]) == 0
    warned = [
        line
        for line in capsys.readouterr().err.splitlines()
        if line.startswith("exo-drake: warning:")
    ]
    limit = next(r for r in RECORDS if r.scenario == SHARED).limits["ty_fx_fz"]
    assert len(warned) == 1 and f"linearized limit {limit:.3g} rad/s" in warned[0]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        LoadScenario(SHARED, data="{controller: {bandwidth: 3.0}}")  # a trial
    assert not [w for w in caught if w.category is BandwidthWarning]
