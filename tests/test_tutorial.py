"""The tutorial notebook (analysis/tutorial_your_exoskeleton.ipynb) runs
from top to bottom, at a short duration, and reaches its conclusions: the
second machine checks clean, and linearized at its recommended bandwidth
(exo_s8_d4, 1.286 rad/s) its loop is stable with a human phase margin on
each amplified axis, and stays stable to about 3.8 rad/s (linearize's
limit with all three axes amplified)."""

import os
import re
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
NOTEBOOK = REPO / "analysis" / "tutorial_your_exoskeleton.ipynb"


@pytest.mark.slow
def test_the_tutorial_runs_and_the_machine_checks_clean(tmp_path):
    import nbformat
    from nbclient import NotebookClient

    notebook = nbformat.read(NOTEBOOK, as_version=4)
    env = dict(
        os.environ,
        EXO_DRAKE_TUTORIAL_DURATION="1.0",
        EXO_DRAKE_TUTORIAL_REL_TOL="0.3",
        EXO_DRAKE_TUTORIAL_GRID_POINTS="3",
        MPLBACKEND="Agg",
    )
    NotebookClient(notebook, timeout=600, kernel_name="python3").execute(
        cwd=str(tmp_path), env=env
    )
    text = "\n".join(
        output.get("text", "")
        for cell in notebook.cells
        if cell.cell_type == "code"
        for output in cell.get("outputs", [])
    )
    assert "0 error(s)" in text
    growth = float(re.search(r"growth rate (\S+) 1/s", text).group(1))
    assert growth < 0.0
    for axis in ("ty", "fx", "fz"):
        found = re.search(rf"{axis} margin (\S+) deg .*applicable: True", text)
        assert found and float(found.group(1)) > 10.0, axis
    # The coarse grid 0.1, 0.63, 4 rad/s: standing with the payload, every
    # operator keeps 30 deg at 0.63 on every axis and not at 4 (ty alone is
    # stable to 4.50 rad/s there, so its margins at 4 are small).
    for axis in ("ty", "fx", "fz"):
        found = re.search(rf"{axis}: recommended (\S+) rad/s", text)
        np.testing.assert_allclose(float(found.group(1)), 0.632, atol=1e-3)
    # The search from 1.29 rad/s at the notebook's relative tolerance (0.3
    # here) against `exo-drake linearize`'s limit with all three amplified,
    # standing with the payload: 3.775 rad/s.
    limit = float(re.search(r"stable up to ~(\S+) rad/s", text).group(1))
    np.testing.assert_allclose(limit, 3.775, rtol=0.3)
    assert not any(
        output.get("output_type") == "error"
        for cell in notebook.cells
        for output in cell.get("outputs", [])
    )
