"""The exo-drake command and a non-editable install of the package."""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from exo_drake.analysis.cli import main

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_margins_command_writes_the_report(tmp_path, capsys):
    out = tmp_path / "margins.json"
    assert main(["margins", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["max_stable_bandwidth_rad_s"] > report["bandwidth_rad_s"]
    assert report["human_phase_margin_deg"] > 0
    assert "human phase margin" in capsys.readouterr().out


@pytest.mark.slow
def test_figures_command_writes_pngs(tmp_path):
    assert main(["figures", "--out", str(tmp_path)]) == 0
    for name in ("fig2_shaping.png", "fig3_tuning.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_bad_scenario_is_a_clear_error(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("amplification:\n  zeta: -1\n")
    assert main(["margins", "--scenario", str(path)]) == 2
    assert "zeta" in capsys.readouterr().err


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """`pip install .` (a wheel, not editable) into a fresh target folder."""
    root = tmp_path_factory.mktemp("install")
    wheels, target = root / "wheels", root / "target"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", wheels, REPO],
        check=True,
    )
    (wheel,) = wheels.glob("exo_drake-*.whl")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--no-deps",
            "-q",
            "--target",
            target,
            wheel,
        ],
        check=True,
    )
    return wheel, target


@pytest.mark.slow
def test_wheel_carries_models_scenarios_and_entry_point(installed):
    wheel, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    for required in (
        "exo_drake/models/package.xml",
        "exo_drake/models/testbed_1dof.sdf",
        "exo_drake/diagrams/testbed_1dof.yaml",
        "exo_drake/diagrams/testbed_1dof.py",
        "exo_drake/analysis/fig3_tuning.py",
    ):
        assert required in names
    (entry_points,) = [n for n in names if n.endswith("entry_points.txt")]
    text = zipfile.ZipFile(wheel).read(entry_points).decode()
    assert "exo-drake = exo_drake.analysis.cli:main" in text


@pytest.mark.slow
def test_installed_copy_runs_from_anywhere(installed, tmp_path):
    _, target = installed
    env = dict(os.environ, PYTHONPATH=str(target))
    script = (
        "import exo_drake, sys; from exo_drake.analysis.cli import main;"
        "print(exo_drake.__file__); sys.exit(main(['margins']))"
    )
    result = subprocess.run(
        [sys.executable, "-c", script],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    assert result.stdout.splitlines()[0].startswith(str(target))
    assert "max stable bandwidth (diagram)" in result.stdout
    # The console script pip installed runs the installed copy too.
    result = subprocess.run(
        [str(target / "bin" / "exo-drake"), "figures", "--out", str(tmp_path / "f")],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    assert (tmp_path / "f" / "fig3_tuning.png").stat().st_size > 20_000


def test_interfoot_command_reports_the_acceptance_figures(tmp_path):
    out = tmp_path / "interfoot.json"
    assert main(["interfoot", "--samples", "60", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["samples"] == 60
    assert 1.0 <= report["worst_condition_paper"] < 1e3
    assert report["worst_unloaded_share"] < 0.01
