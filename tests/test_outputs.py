"""Output folders are complete or absent; JSON holds no NaN (issue 15,
item 1)."""

import json
import math
import os

import pytest

from exo_drake.analysis._common import OUTPUT_MARKER, finite_json, output_folder
from exo_drake.analysis.cli import main


def _complete(path, marker):  # an earlier run's folder
    path.mkdir()
    (path / OUTPUT_MARKER).write_text("")
    (path / "summary.json").write_text(marker)
    (path / "replay.html").write_text("old replay")


def test_a_finished_run_replaces_the_folder_whole(tmp_path):
    out = tmp_path / "run"
    _complete(out, "old")
    with output_folder(out) as partial:
        assert partial != out and not (partial / "summary.json").exists()
        (partial / "summary.json").write_text("new")
        assert (out / "summary.json").read_text() == "old"  # untouched so far
    assert (out / "summary.json").read_text() == "new"
    assert not (out / "replay.html").exists()  # only this run's files
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.parametrize("error", [RuntimeError("mid-run"), KeyboardInterrupt()])
def test_an_interrupted_run_leaves_the_previous_folder_and_no_partial(tmp_path, error):
    out = tmp_path / "run"
    _complete(out, "old")
    with pytest.raises(type(error)), output_folder(out) as partial:
        (partial / "summary.json").write_text("half")
        raise error
    assert (out / "summary.json").read_text() == "old"
    assert (out / "replay.html").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_a_second_writer_is_refused_and_a_dead_writers_lock_taken_over(tmp_path):
    out = tmp_path / "run"
    with output_folder(out), pytest.raises(ValueError, match="being written"):
        with output_folder(out):
            pass
    assert out.is_dir()
    lock = tmp_path / ".run.lock"
    lock.write_text("999999999")  # no such process
    with output_folder(out) as partial:
        (partial / "x").write_text("1")
    assert (out / "x").exists() and not lock.exists()


def test_an_out_that_is_a_file_or_empty_is_refused(tmp_path):
    path = tmp_path / "file"
    path.write_text("data")
    with pytest.raises(ValueError, match="is a file"), output_folder(path):
        pass
    with pytest.raises(ValueError, match="must name a folder"), output_folder(""):
        pass
    assert path.read_text() == "data"


def test_a_folder_of_other_files_or_the_working_folder_is_never_replaced(
    tmp_path, monkeypatch
):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    with pytest.raises(ValueError, match="did not write"), output_folder(mine):
        pass
    monkeypatch.chdir(mine)
    for here in (".", str(mine), str(tmp_path)):
        with pytest.raises(ValueError, match="working folder"), output_folder(here):
            pass
    assert (mine / "thesis.tex").read_text() == "years of work"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]
    empty = tmp_path / "empty"
    empty.mkdir()
    with output_folder(empty) as partial:
        (partial / "x").write_text("1")
    assert sorted(p.name for p in empty.iterdir()) == [OUTPUT_MARKER, "x"]


def test_json_never_holds_nan():
    value, paths = finite_json({"a": 1.0, "b": [math.nan, 2.0], "c": {"d": math.inf}})
    assert value == {"a": 1.0, "b": [None, 2.0], "c": {"d": None}}
    assert paths == ["b[0]", "c.d"]
    json.loads(json.dumps(value, allow_nan=False))


@pytest.mark.slow
def test_a_run_with_non_finite_figures_exits_2_and_says_so(tmp_path, capsys):
    out = tmp_path / "nan"
    argv = ["simulate", "vi_d1.yaml", "--out", str(out), "--duration", "0.05"]
    argv += [
        "--no-replay",
        "--scenario-text",
        "{sensors: {backpack: {noise_std: .inf}}}",
    ]
    assert main(argv) == 2
    line = capsys.readouterr().err.splitlines()[-1]  # after the progress lines
    assert line.startswith("exo-drake: error:")
    assert "not finite" in line and str(out) in line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["non_finite"] and summary["backpack_mean_last_half"]["fz"] is None
    assert not any(p.name.startswith(".") for p in tmp_path.iterdir())
    assert os.listdir(out)


def test_progress_without_a_terminal_is_a_line_per_tenth(capsys):
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    scenario = LoadScenario("vi_d1.yaml", data="{simulation: {duration: 0.05}}")
    SimulateScenario(scenario, progress=True)
    lines = capsys.readouterr().err.splitlines()
    assert lines == [f"simulated {p}%" for p in range(10, 101, 10)]


def test_a_full_disk_is_one_line_and_leaves_no_folder(tmp_path, capsys, monkeypatch):
    import errno
    import pathlib

    write_text = pathlib.Path.write_text

    def full(self, *args, **kwargs):  # the disk fills as the summary is written
        if self.name == "summary.json":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self))
        return write_text(self, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "write_text", full)
    out = tmp_path / "full"
    argv = ["simulate", "vi_d1.yaml", "--out", str(out), "--duration", "0.02"]
    assert main([*argv, "--no-replay"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[-1].startswith("exo-drake: error: No space left on device: ")
    assert err[-1].endswith("summary.json")
    assert not any("Traceback" in line for line in err)
    assert list(tmp_path.iterdir()) == []  # no folder, no partial, no lock
