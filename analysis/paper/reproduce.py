"""Reproduce the paper's experiments (Table VI, Figs. 2-3, 8-10) in simulation.

The command first writes Figs. 2-3 of the one-DOF testbed (--scenario)
into DIR; `run` then runs the scenarios of RUNS (diagrams/<run>.yaml)
and writes each run's
logs, Fig. 8 rows, scenario.yaml (as run) and replay under DIR/<run>/, the
Fig. 8 analog (columns A-D) as DIR/fig8.png, the weight-shift figure as
DIR/weight_shift.png, the watchdog run as DIR/watchdog.png, the one-DOF
tuning under DIR/tune/ (stability map, per-axis C_H), the simulated loop
linearized under DIR/linearize/ (linearized_compliance.png: per-axis C_H
Bode plots against the operator range at every operating point;
linearized_stability_map.png; linearize.json), and DIR/results.json and
DIR/report.md: each of the paper's numbers beside ours, with the scenario
that produced it and whether the acceptance criterion holds. Every number
is computed from the saved logs and scenarios by `results_from_logs`, so
the report can be recomputed from DIR alone. The weight shifts, stepping
in place and the VI-D.4 variant also run with strict priorities
(DIR/<run>_lexicographic, compared in the report), and DIR/faults/ holds
the fault campaign (exo-drake faults; --no-faults skips it), and
DIR/sensitivity/ the parameter sensitivity at its range ends (exo-drake
sensitivity --reduced; --no-sensitivity skips it).
"""

import argparse
import json
import time
from pathlib import Path

from exo_drake.analysis._common import (
    add_testbed_scenario_argument,
    output_folder,
    parallel_executor,
    program_main,
)
from exo_drake.analysis.paper.priorities import (
    CHECK_PRIORITIES,
    LEXICOGRAPHIC,
    LEXICOGRAPHIC_SUFFIX,
    PRIORITY_RUNS,
    lexicographic_run,
    priority_results,
    report_lines,
)
from exo_drake.analysis.paper.reproduce_results import (  # noqa: F401 (re-exported)
    EXPERIMENTS,
    RUNS,
    WEIGHT_SHIFTS,
    WINDOW_S,
    _load,
    _locomotion_rows,
    per_tick_figures,
    results_from_logs,
    settle_time,
    squat_windows,
    standing_window,
)
from exo_drake.analysis.simulate import simulate_job


def write_report(results, out_dir):
    out = Path(out_dir)
    (out / "results.json").write_text(json.dumps(results, indent=2))
    lines = [
        "# The paper's experiments in simulation (Table VI, Figs. 8-10)",
        "",
        f"Backpack means over the last {results['window_s']:g} s of each run's "
        "standing interval, squat means over each held squat, weight-shift "
        "shares over each steady stance (windows from the keyframes); the "
        "per-tick figures are the SafetyMonitor's worst cases over the run. "
        "Scenarios as run: DIR/<scenario>/scenario.yaml (from "
        "diagrams/exo_<scenario>.yaml).",
        "",
        "| quantity | paper | ours | criterion | result | scenario |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for row in results["rows"]:
        verdict = {None: "-", True: "pass", False: "FAIL"}[row["passed"]]
        lines.append(
            f"| {row['quantity']} | {row['paper']} | {row['ours']:.4g} | "
            f"{row['criterion']} | {verdict} | {row['scenario']} |"
        )
    lines += [
        "",
        "## Per-tick worst cases (SafetyMonitor) and real-time factor",
        "",
        "| scenario | max tau/limit | contact excess (N) | slip (mm) | tilt (deg) "
        "| fallback ticks | real-time factor | limits |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for run, f in results["per_tick"].items():
        rtf = f.get("real_time_factor", float("nan"))
        lines.append(
            f"| {run} | {f['max_torque_over_limit']:.3f} | "
            f"{f['contact_excess_N']:.2g} | {f['slip_mm']:.3f} | "
            f"{f['tilt_deg']:.2f} | {f['fallback_ticks']:.0f} | {rtf:.2f} | "
            f"{'pass' if f['passed'] else 'FAIL'} |"
        )
    lines += report_lines(results.get("priorities", {}))
    (out / "report.md").write_text("\n".join(lines) + "\n")
    return out / "report.md"


def plot_fig8(out_dir):
    import matplotlib.pyplot as plt

    from exo_drake.analysis._common import save_figure
    from exo_drake.analysis.exo_plots import plot_fig8_rows
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulationLog

    fig, axes = plt.subplots(3, 4, figsize=(20, 10), sharex=True)
    for column, experiment in enumerate(EXPERIMENTS):
        log = SimulationLog.load(Path(out_dir) / experiment / "log.npz")
        machine = LoadScenario(f"{experiment}.yaml").plant.machine()
        plot_fig8_rows(
            log,
            axes[:, column],
            joints=machine.sagittal_joints(),
            title=f"{'ABCD'[column]}: {experiment}",
        )
    fig.tight_layout()
    return save_figure(fig, out_dir, "fig8.png")


def plot_weight_shifts(out_dir):
    import matplotlib.pyplot as plt

    from exo_drake.analysis._common import save_figure
    from exo_drake.analysis.paper.weight_shift import plot_weight_shift

    fig, axes = plt.subplots(3, len(WEIGHT_SHIFTS), figsize=(14, 10), sharex="col")
    for column, run in enumerate(WEIGHT_SHIFTS):
        log, _ = _load(Path(out_dir), run)
        plot_weight_shift(log, axes[:, column], title=run)
    fig.tight_layout()
    return save_figure(fig, out_dir, "weight_shift.png")


def plot_watchdog(out_dir):
    import matplotlib.pyplot as plt

    from exo_drake.analysis._common import save_figure

    log, scenario = _load(Path(out_dir), "vi_d4_watchdog")
    fig, (ax_force, ax_watch) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name in ("fx", "fz", "ty"):
        ax_force.plot(log.time, log[f"backpack_{name}"], label=f"backpack {name}")
    ax_force.set_ylabel("N, N m")
    bandwidth = scenario.controller.bandwidth * log["watchdog_bandwidth_scale"]
    ax_watch.plot(log.time, bandwidth, label="bandwidth (rad/s)")
    ax_watch.plot(log.time, log["watchdog_vibration_ratio"], label="RMS / threshold")
    ax_watch.axhline(1.0, color="0.5", ls=":")
    ax_watch.set_xlabel("time (s)")
    for ax in (ax_force, ax_watch):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    ax_force.set_title("VI-D.4 at the paper's bandwidth with the vibration watchdog")
    fig.tight_layout()
    return save_figure(fig, out_dir, "watchdog.png")


def simulation_jobs(out_dir, duration, replay):
    """(run directory, scenario file, merged text, duration, replay) of
    every simulation, longest first (the pool's workers finish together):
    RUNS (check_priorities on the ones also run lexicographic: a
    diagnostic, the same command) and the lexicographic PRIORITY_RUNS."""
    from exo_drake.diagrams.scenario import LoadScenario

    jobs = [
        (run, CHECK_PRIORITIES if run in PRIORITY_RUNS else None) for run in RUNS
    ] + [(lexicographic_run(run), LEXICOGRAPHIC) for run in PRIORITY_RUNS]
    jobs = [
        (
            str(Path(out_dir) / name),
            f"{name.removesuffix(LEXICOGRAPHIC_SUFFIX)}.yaml",
            text,
        )
        for name, text in jobs
    ]
    length = {
        job: LoadScenario(job[1]).simulation.duration * (3 if job[2] else 1)
        for job in jobs
    }
    jobs.sort(key=lambda job: -length[job])
    return [(*job, duration, replay) for job in jobs]


def run(*, out_dir="out/reproduce", testbed_figures=None, **options):
    """Everything into DIR, complete or absent (output_folder): with
    `testbed_figures` (the parsed options of fig2_shaping and fig3_tuning)
    their figures first; then `_run`'s runs, report, tuning, linearization
    and fault campaign. `options`: _run's."""
    with output_folder(out_dir) as partial:
        if testbed_figures is not None:
            from exo_drake.analysis.paper import fig2_shaping, fig3_tuning

            figure_args = argparse.Namespace(**vars(testbed_figures))
            figure_args.out = str(partial)
            for module in (fig2_shaping, fig3_tuning):
                module.run_from_args(figure_args)
        return _run(partial, **options)


def _run(
    out_dir,
    *,
    duration=None,
    replay=True,
    linearize_points=("standing", "squat", "single_support"),
    linearize_grid_points=None,
    faults=True,
    sensitivity=True,
):
    start = time.perf_counter()
    jobs = simulation_jobs(out_dir, duration, replay)
    with parallel_executor() as executor:
        for k, line in enumerate(executor.map(simulate_job, jobs)):
            print(f"[{k + 1}/{len(jobs)}] {line}", flush=True)
    print(f"all runs: {time.perf_counter() - start:.0f} s")
    results = results_from_logs(out_dir)
    results["priorities"] = priority_results(out_dir)
    report = write_report(results, out_dir)
    plot_fig8(out_dir)
    plot_weight_shifts(out_dir)
    plot_watchdog(out_dir)
    from exo_drake.analysis import linearize, tune

    tune.run(out_dir=Path(out_dir) / "tune")  # the one-DOF tuning figures
    # The simulated loop linearized: C_H Bode plots per operating point,
    # margins, bandwidth limits and recommendations.
    linearize.run(
        out_dir=Path(out_dir) / "linearize",
        points=tuple(linearize_points),
        onset_points=("standing",) if "standing" in linearize_points else (),
        grid_points=linearize_grid_points or linearize.GRID_POINTS,
    )
    if faults:  # the closed-loop fault campaign (exo-drake faults)
        from exo_drake.analysis import faults as campaign

        campaign.run(out_dir=Path(out_dir) / "faults")
    if sensitivity:  # what limits the bandwidth (exo-drake sensitivity)
        from exo_drake.analysis import sensitivity as what_limits

        what_limits.run(out_dir=Path(out_dir) / "sensitivity", reduced=True)
    print(report.read_text())
    return results


def add_arguments(parser):
    """The command-line options (`exo-drake reproduce` takes the same)."""
    add_testbed_scenario_argument(parser)
    parser.add_argument("--out", default="out/reproduce", help="output directory")
    parser.add_argument(
        "--duration", type=float, help="override every run's duration, s"
    )
    parser.add_argument("--no-replay", action="store_true", help="skip replay.html")
    parser.add_argument(
        "--linearize-points",
        nargs="+",
        default=["standing", "squat", "single_support"],
        help="operating points linearized (linearize/); 'standing' adds the "
        "bandwidth limits",
    )
    parser.add_argument(
        "--no-faults",
        dest="faults",
        action="store_false",
        help="skip the fault campaign (faults/)",
    )
    parser.add_argument(
        "--no-sensitivity",
        dest="sensitivity",
        action="store_false",
        help="skip the parameter sensitivity (sensitivity/, range ends only)",
    )
    parser.add_argument(
        "--linearize-grid-points",
        type=int,
        help="bandwidths of linearize's recommendation grid (default: its 14)",
    )
    return parser


def run_from_args(args):
    """Figs. 2-3 of the testbed (--scenario) into DIR, then `run`."""
    return run(
        out_dir=args.out,
        testbed_figures=args,  # their options are among ours
        duration=args.duration,
        replay=not args.no_replay,
        linearize_points=args.linearize_points,
        linearize_grid_points=args.linearize_grid_points,
        faults=args.faults,
        sensitivity=args.sensitivity,
    )


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
