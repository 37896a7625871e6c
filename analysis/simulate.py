"""Simulate an exoskeleton scenario file; write logs, plots and a replay.

Writes to --out: log.npz and log.csv (named columns), fig8_rows.png (the
rows of paper Fig. 8), replay.html (self-contained Meshcat replay, opens
offline), scenario.yaml (the scenario as run) and summary.json (the
backpack's mean sagittal load over the last half of the run, wall time).
"""

import argparse
import json
import time
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from exo_drake.analysis.exo_plots import save_fig8_rows
from exo_drake.diagrams.exoskeleton import LoadExoScenario
from exo_drake.diagrams.simulate_exo import SimulateScenario


def summarize(log, duration):
    since = 0.5 * duration
    return {
        name: log.mean(f"backpack_{name}", since)
        for name in ("fx", "fz", "ty", "tx", "tz", "fy")
    } | {f"true_{n}": log.mean(f"backpack_true_{n}", since) for n in ("fz", "ty")}


def run(
    *,
    scenario_file,
    out_dir="out/simulation",
    duration=None,
    replay=True,
    progress=True,
):
    scenario = LoadExoScenario(scenario_file)
    if duration is not None:
        scenario.simulation.duration = duration
    scenario.simulation.meshcat_replay = replay
    meshcat = None
    if replay:
        from pydrake.geometry import Meshcat, MeshcatParams

        meshcat = Meshcat(MeshcatParams(host="localhost"))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "scenario.yaml").write_text(yaml_dump_typed(scenario))  # as run
    start = time.perf_counter()
    log, _ = SimulateScenario(scenario, out_dir=out, progress=progress, meshcat=meshcat)
    wall = time.perf_counter() - start  # incl. building and saving the logs
    save_fig8_rows(log, out / "fig8_rows.png", title=scenario.name)
    summary = {
        "scenario": scenario.name,
        "duration_s": scenario.simulation.duration,
        "wall_time_s": wall,
    }
    summary["backpack_mean_last_half"] = summarize(log, scenario.simulation.duration)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    b = summary["backpack_mean_last_half"]
    print(
        f"{scenario.name}: backpack Fz {b['fz']:.2f} N, Ty {b['ty']:.2f} N m -> {out}"
    )
    return log, summary


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument(
        "scenario", help="scenario YAML (or the name of an installed one)"
    )
    parser.add_argument("--out", default="out/simulation")
    parser.add_argument(
        "--duration", type=float, help="override simulation.duration, s"
    )
    parser.add_argument("--no-replay", action="store_true", help="skip replay.html")
    args = parser.parse_args(argv)
    run(
        scenario_file=args.scenario,
        out_dir=args.out,
        duration=args.duration,
        replay=not args.no_replay,
    )


if __name__ == "__main__":
    main()
