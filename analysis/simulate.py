"""Simulate an exoskeleton scenario file; write logs, plots and a replay.

Writes to --out: log.npz and log.csv (named columns), fig8_rows.png (the
rows of paper Fig. 8), replay.html (self-contained Meshcat replay, opens
offline), scenario.yaml (the scenario as run) and summary.json (the
backpack's mean sagittal load over the last half of the run, wall time).
"""

import json
import time
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from exo_drake.analysis._common import (
    add_scenario_text_argument,
    finite_json,
    output_folder,
    program_main,
    run_options,
)
from exo_drake.analysis.exo_plots import save_fig8_rows
from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides
from exo_drake.diagrams.simulate_exo import SimulateScenario


def summarize(log, duration):
    since = 0.5 * duration
    return {
        name: log.mean(f"backpack_{name}", since)
        for name in ("fx", "fz", "ty", "tx", "tz", "fy")
    } | {f"true_{n}": log.mean(f"backpack_true_{n}", since) for n in ("fz", "ty")}


def simulate_job(job):
    """`run` for a pool's worker: job = (out_dir, scenario_file,
    scenario_text, duration, replay); returns a one-line summary."""
    out, scenario_file, text, duration, replay = job
    _, summary = run(
        scenario_file=scenario_file,
        out_dir=out,
        duration=duration,
        replay=replay,
        progress=False,
        scenario_text=text,
    )
    return f"{Path(out).name}: {summary['wall_time_s']:.0f} s"


def run(
    *,
    scenario_file,
    out_dir="out/simulation",
    duration=None,
    replay=True,
    progress=True,
    scenario_text=None,
):
    simulation = dict(meshcat_replay=bool(replay))
    if duration is not None:
        simulation["duration"] = float(duration)
    scenario = LoadScenario(
        scenario_file,
        data=[scenario_text, ScenarioOverrides(simulation=simulation)],
        warn_beyond_limit=True,
    )
    meshcat = None
    if replay:
        from pydrake.geometry import Meshcat, MeshcatParams

        meshcat = Meshcat(MeshcatParams(host="localhost"))
    with output_folder(out_dir) as out:  # complete or absent
        (out / "scenario.yaml").write_text(yaml_dump_typed(scenario))  # as run
        start = time.perf_counter()
        log, _ = SimulateScenario(
            scenario, out_dir=out, progress=progress, meshcat=meshcat
        )
        wall = time.perf_counter() - start  # incl. building and saving the logs
        save_fig8_rows(
            log,
            out / "fig8_rows.png",
            joints=scenario.plant.machine().sagittal_joints(),
            title=scenario.name,
        )
        summary = {
            "scenario": scenario.name,
            "duration_s": scenario.simulation.duration,
            "wall_time_s": wall,
        }
        means = summarize(log, scenario.simulation.duration)
        summary["backpack_mean_last_half"] = means
        text, non_finite = finite_json(summary)
        text["non_finite"] = non_finite
        (out / "summary.json").write_text(json.dumps(text, indent=2))
    out = Path(out_dir)
    if non_finite:
        names = ", ".join(non_finite)
        raise ValueError(
            f"{scenario.name}: the run's figures are not finite ({names}); "
            f"its logs are in {out}"
        )
    b = summary["backpack_mean_last_half"]
    print(
        f"{scenario.name}: backpack Fz {b['fz']:.2f} N, Ty {b['ty']:.2f} N m -> {out}"
    )
    return log, summary


def add_arguments(parser):
    """The command-line options (`exo-drake simulate` takes the same)."""
    parser.add_argument(
        "scenario_file",
        metavar="scenario",
        help="scenario YAML (or the name of an installed one)",
    )
    parser.add_argument(
        "--out", dest="out_dir", default="out/simulation", help="output directory"
    )
    parser.add_argument(
        "--duration", type=float, help="override simulation.duration, s"
    )
    parser.add_argument(
        "--no-replay", dest="replay", action="store_false", help="skip replay.html"
    )
    add_scenario_text_argument(parser)
    return parser


def run_from_args(args):
    return run(**run_options(args))


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
