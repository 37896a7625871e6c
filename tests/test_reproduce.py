"""exo-drake reproduce: the report is recomputed from the logs it saved."""

import json

import numpy as np
import pytest

from exo_drake.analysis.cli import main
from exo_drake.analysis.paper import reproduce

#: Every test here runs simulations of seconds or more.
pytestmark = pytest.mark.slow


def test_report_numbers_are_recomputed_from_the_saved_logs(tmp_path):
    out = tmp_path / "reproduce"
    assert (
        main(
            [
                "reproduce",
                "--out",
                str(out),
                "--duration",
                "1.0",
                "--no-replay",
                # One point, no onset bisections: the linearized limits are
                # tested on their own (test_exo_linearization.py).
                "--linearize-points",
                "squat",
                # A coarse recommendation grid (its 14 points: exo-drake
                # linearize's own runs).
                "--linearize-grid-points",
                "3",
                # The fault campaign runs its own 3.5 s windows (test_faults.py).
                "--no-faults",
                # And the sensitivity its own (test_sensitivity.py).
                "--no-sensitivity",
            ]
        )
        == 0
    )
    # Written whole into place: no partial folder or lock left beside it.
    assert not list(out.parent.glob(".reproduce*"))
    saved = json.loads((out / "results.json").read_text())
    recomputed = reproduce.results_from_logs(out)
    assert [r["quantity"] for r in saved["rows"]] == [
        r["quantity"] for r in recomputed["rows"]
    ]
    np.testing.assert_allclose(
        [r["ours"] for r in saved["rows"]],
        [r["ours"] for r in recomputed["rows"]],
        rtol=1e-12,
    )
    # And independently of results_from_logs: VI-D.1 (one keyframe at t = 0)
    # Fz is the mean over the last WINDOW_S s, from 0.5 s (the settling) on.
    data = np.load(out / "vi_d1" / "log.npz")
    end = data["time"][-1]
    window = data["time"] >= max(0.5, end - reproduce.WINDOW_S)
    np.testing.assert_allclose(
        saved["means"]["vi_d1_fz"], np.mean(data["backpack_fz"][window]), rtol=1e-12
    )
    report = (out / "report.md").read_text()
    main_table = report.split("## Per-tick")[0]
    table = [line for line in main_table.splitlines() if line.startswith("| ")]
    assert len(table) == len(saved["rows"]) + 2  # and the header, the rule
    assert saved["per_tick"] == recomputed["per_tick"]
    for name in (
        "fig8.png",
        "weight_shift.png",
        "watchdog.png",
        "tune/stability_map.png",
        "tune/axis_compliance.png",
        "linearize/linearized_compliance.png",
        "linearize/linearized_stability_map.png",
    ):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    assert set(saved["per_tick"]) == set(reproduce.RUNS)
    # Both priority modes of each PRIORITY_RUNS run, compared from the logs.
    from exo_drake.analysis.paper.priorities import PRIORITY_RUNS, priority_results

    assert saved["priorities"] == priority_results(out)
    assert set(saved["priorities"]) == set(PRIORITY_RUNS)
    for run, figures in saved["priorities"].items():
        weighted = np.load(out / run / "log.npz")
        strict = np.load(out / f"{run}_lexicographic" / "log.npz")
        assert figures["priority_inversions"] == weighted["sbc_priority_inversions"][-1]
        assert np.all(weighted["sbc_lp_solves"][1:] == 1.0)  # the weighted LP
        assert 1.0 <= figures["lexicographic_lp_solves_mean"] <= 13.0
        np.testing.assert_allclose(
            figures["backpack_fz_max_difference"],
            np.max(np.abs(strict["backpack_fz"] - weighted["backpack_fz"])),
            rtol=1e-12,
        )
    assert report.count("_lexicographic") == 0  # rows name the run
    section = report.split("## Strict priorities")[1]
    assert all(f"| {run} |" in section for run in PRIORITY_RUNS)
    # The linearized points are taken at the scenario's own bandwidth
    # (vi_d4_shared_slow: 0.8 rad/s), where the loop is stable.
    linearized = json.loads((out / "linearize" / "linearize.json").read_text())
    assert {(p["point"], p["payload"]) for p in linearized["points"]} == {
        ("squat", False),
        ("squat", True),
    }
    for point in linearized["points"]:
        assert point["bandwidth"] == 0.8
        assert point["growth_rate"] < 0.0, point["growth_rate"]
