"""exo-drake reproduce: the report is recomputed from the logs it saved."""

import json

import numpy as np

from exo_drake.analysis import reproduce
from exo_drake.cli import main


def test_report_numbers_are_recomputed_from_the_saved_logs(tmp_path):
    out = tmp_path / "reproduce"
    assert (
        main(["reproduce", "--out", str(out), "--duration", "1.5", "--no-replay"]) == 0
    )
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
    # And independently of results_from_logs: VI-D.1 Fz is the log's window mean.
    data = np.load(out / "vi_d1" / "log.npz")
    window = data["time"] >= data["time"][-1] - reproduce.WINDOW_S
    np.testing.assert_allclose(
        saved["means"]["vi_d1_fz"], np.mean(data["backpack_fz"][window]), rtol=1e-12
    )
    report = (out / "report.md").read_text()
    assert report.count("\n| VI-D.") == len(saved["rows"])
    assert (out / "fig8.png").read_bytes()[:4] == b"\x89PNG"
