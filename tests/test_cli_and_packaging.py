"""The exo-drake command and a non-editable install of the package."""

import argparse
import json
import os
import runpy
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from exo_drake.analysis import cli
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
def test_scenario_text_overrides_reach_the_program(tmp_path):
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.testbed_1dof import TestbedScenario
    from exo_drake.frequency.margins import human_phase_margin

    out = tmp_path / "margins.json"
    text = "{amplification: {bandwidth: 1.0}}"
    assert main(["margins", "--scenario-text", text, "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert report["bandwidth_rad_s"] == 1.0
    scenario = LoadScenario("testbed_1dof.yaml", data=text, schema=TestbedScenario)
    analytic = human_phase_margin(
        scenario.one_dof_compliance()(1.0), scenario.exact_human()
    )
    np.testing.assert_allclose(
        report["human_phase_margin_deg"], analytic.margin_deg, atol=0.5
    )
    assert main(["margins", "--scenario-text", "{mass: -1}"]) != 0


@pytest.mark.slow
def test_figures_command_writes_pngs(tmp_path):
    assert main(["figures", "--out", str(tmp_path)]) == 0
    for name in ("fig2_shaping.png", "fig3_tuning.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def _options(parser):
    """Each option of a parser as (option strings, or the positional's dest;
    dest, default, type, nargs, choices, action), sorted."""
    return sorted(
        (
            tuple(a.option_strings) or (a.dest,),
            a.dest,
            repr(a.default),
            getattr(a.type, "__name__", a.type),
            a.nargs,
            repr(a.choices),
            type(a).__name__,
        )
        for a in parser._actions
    )


def _help_parser(monkeypatch, run):
    """The parser that prints --help when `run()` is called."""
    printed = []
    monkeypatch.setattr(
        argparse.ArgumentParser,
        "print_help",
        lambda self, file=None: printed.append(self),
    )
    with pytest.raises(SystemExit) as exit_:
        run()
    assert exit_.value.code == 0 and len(printed) == 1
    return printed[0]


def _run_as_main(monkeypatch, module, argv):
    """`python -m module *argv` in this process."""
    monkeypatch.setattr(sys, "argv", [module.__file__, *argv])
    runpy.run_module(module.__name__, run_name="__main__")


@pytest.mark.filterwarnings("ignore:.*found in sys.modules:RuntimeWarning")
@pytest.mark.parametrize("name", list(cli.COMMANDS))
def test_each_command_takes_the_options_of_its_program(name, monkeypatch):
    command, _ = cli.COMMANDS[name]
    options = _options(_help_parser(monkeypatch, lambda: main([name, "--help"])))
    assert ("-h", "--help") in {o[0] for o in options}
    if isinstance(command, cli.Composite):
        programs = command.same_options_as  # defined in cli.py only
    else:
        programs = (command,)
    for program in programs:
        parser = _help_parser(
            monkeypatch, lambda p=program: _run_as_main(monkeypatch, p, ["--help"])
        )
        assert _options(parser) == options, program.__name__


def _analysis_name(module_name):
    """exo_drake.analysis.bench.tick -> bench.tick"""
    return module_name.removeprefix("exo_drake.analysis.")


def test_every_program_is_a_command_or_part_of_one():
    root = Path(cli.__file__).parent
    programs = {
        ".".join(path.relative_to(root).with_suffix("").parts)
        for path in root.rglob("*.py")
        if "\ndef main(" in path.read_text()
    } - {"cli"}
    reached = set()
    for command, _ in cli.COMMANDS.values():
        if isinstance(command, cli.Composite):
            reached |= {_analysis_name(m.__name__) for m in command.same_options_as}
        else:
            reached.add(_analysis_name(command.__name__))
    # The benchmarks are run (with their default options) by `exo-drake bench`.
    assert programs - reached == {
        "bench.margins",
        "bench.plant",
        "bench.sbc",
        "bench.tick",
    }


def test_each_command_is_named_as_its_module():
    """A command's name is its program's module name (a hyphen for an
    underscore), wherever in analysis/ the module sits."""
    for name, (command, _) in cli.COMMANDS.items():
        if not isinstance(command, cli.Composite):
            assert command.__name__.rsplit(".", 1)[1] == name.replace("-", "_")


def test_unknown_command_is_one_line_on_stderr(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["no-such-command"])
    assert exit_.value.code != 0
    captured = capsys.readouterr()
    assert captured.out == ""
    (line,) = captured.err.splitlines()
    assert line.startswith("exo-drake: error:") and "no-such-command" in line


def test_bad_scenario_is_a_clear_error(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("amplification:\n  zeta: -1\n")
    assert main(["margins", "--scenario", str(path)]) == 2
    assert "zeta" in capsys.readouterr().err


@pytest.mark.parametrize(
    "content", [b"controller: {alpha0: [\n", b"\x00binary", b"controller: {x: 1}\n"]
)
def test_a_malformed_or_unknown_scenario_is_one_line_and_exit_2(
    tmp_path, capsys, content
):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    argv = ["simulate", str(path), "--out", str(tmp_path / "out"), "--no-replay"]
    assert main(argv) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("exo-drake: error:") and str(path) in line
    assert not (tmp_path / "out").exists()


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
        "exo_drake/analysis/paper/fig3_tuning.py",
        "exo_drake/analysis/bench/tick.py",
        "exo_drake/analysis/quality/mutation.py",
        "exo_drake/control/sbc/system.py",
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


def test_scenarios_lists_every_installed_file(capsys):
    from exo_drake.diagrams import SCENARIOS_DIR

    assert main(["scenarios"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == sorted(p.name for p in SCENARIOS_DIR.glob("*.yaml"))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["interfoot", "--samples", "0"], "--samples must be >= 1"),
        (["tune", "--phase-lags", "20"], "--phase-lags must be in (-90, 0)"),
        (["tune", "--stiffness-scales", "0"], "--stiffness-scales must be > 0"),
        (["fuzz", "--seed", "-1"], "--seed must be >= 0"),
    ],
)
def test_bad_options_are_refused_before_anything_is_written(
    tmp_path, capsys, argv, message
):
    out = tmp_path / "out"
    if argv[0] == "tune":
        argv = [*argv, "--out", str(out)]
    assert main(argv) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("exo-drake: error:") and message in line
    assert not out.exists()


def test_a_push_on_an_unknown_body_names_the_key_and_the_bodies(tmp_path, capsys):
    out = tmp_path / "out"
    text = "{push: {body: nobody, force_W: [1, 0, 0], stop: 1.0}}"
    argv = ["simulate", "vi_d1.yaml", "--out", str(out), "--duration", "0.05"]
    assert main([*argv, "--no-replay", "--scenario-text", text]) == 2
    line = capsys.readouterr().err.splitlines()[-1]
    assert "push.body 'nobody' is not a body" in line and "left_foot" in line
    assert not out.exists() and not list(tmp_path.glob(".out*"))


@pytest.mark.parametrize(
    ("scenario", "text", "message"),
    [
        ("no_such_dir/vi_d1.yaml", None, "scenario file not found: no_such_dir"),
        ("DIR", None, "scenario file not found"),  # a directory
        (
            "vi_d1.yaml",
            "{plant: {exoskeleton: package://exo_drake_models/nope.yaml}}",
            "plant.exoskeleton",
        ),
        ("vi_d1.yaml", "{sensors: {seed: -3}}", "sensors.seed must be in"),
    ],
)
def test_ordinary_mistakes_are_one_line_and_exit_2(
    tmp_path, capsys, scenario, text, message
):
    out = tmp_path / "out"
    argv = ["simulate", str(tmp_path) if scenario == "DIR" else scenario]
    argv += ["--out", str(out), "--no-replay"]
    if text:
        argv += ["--scenario-text", text]
    assert main(argv) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert line.startswith("exo-drake: error:") and message in line
    assert not out.exists()


def test_ctrl_c_is_one_line_and_exit_130(tmp_path, capsys, monkeypatch):
    from exo_drake.analysis import simulate

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(simulate, "run_from_args", interrupted)
    assert main(["simulate", "vi_d1.yaml", "--out", str(tmp_path / "x")]) == 130
    assert capsys.readouterr().err.splitlines() == ["exo-drake: interrupted"]


def test_make_mutation_mutates_the_modules_of_the_core_math():
    """Issue 17's list, in pyproject's [tool.mutmut] (what exo-drake mutation
    reads), each an existing module."""
    from exo_drake.analysis.quality.mutation import ROOT, configured_modules

    modules = configured_modules()
    stems = {Path(m).stem for m in modules}
    assert stems == {
        "amplification",
        "stiffness",
        "actuator",
        "margins",
        "interfoot",
        "spatial_force",
        "lp",
        "model",
        "monitor",
    }
    assert all((ROOT / m).is_file() for m in modules)


def _worker_pid(_):
    import os

    return os.getpid()


def test_a_shared_pool_serves_every_program_inside_it():
    """Inside shared_pool, each program's parallel_executor is that one pool
    (one executor: its workers start once), and it stays open across
    programs; outside, each program has a pool of its own, closed when it
    ends."""
    from exo_drake.analysis._common import parallel_executor, shared_pool

    with shared_pool() as pool:
        with parallel_executor() as first:
            assert set(first.map(_worker_pid, range(4)))  # it runs jobs
        with parallel_executor() as second, shared_pool() as nested:
            assert first is pool and second is pool and nested is pool
        assert pool.submit(_worker_pid, 0).result()  # open after a program
    with parallel_executor() as own:
        assert own is not pool
    with pytest.raises(RuntimeError):  # closed with its block
        pool.submit(_worker_pid, 0)


def _blas_threads(_):
    from threadpoolctl import threadpool_info

    return sorted(
        {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}
    )


def test_pool_workers_run_single_threaded_blas():
    """Each worker of a local pool limits its BLAS libraries to one thread
    (a pool of one worker per core must not oversubscribe the cores)."""
    from threadpoolctl import threadpool_limits

    from exo_drake.analysis._common import parallel_executor

    # Two threads in this process first (the tests run with one), which a
    # forked worker inherits unless its initializer limits them.
    with threadpool_limits(limits=2, user_api="blas"):
        assert _blas_threads(0) == [2]
        with parallel_executor() as pool:
            assert list(pool.map(_blas_threads, range(2))) == [[1], [1]]
