"""exo-drake: design and check strength-amplification controllers.

Subcommands:
  margins   human phase margin and bandwidth limit of a testbed scenario
  figures   the paper's Fig. 2 (H-K) and Fig. 3 as PNG files
  demo      margins, figures, inter-foot figures and reproduce (make demo)
  bench     benchmarks: margin timing, SBC LP tick, real-time factors
  interfoot inter-foot task figures: worst cond(G), single-support share
  simulate  run an exoskeleton scenario: logs, Fig. 8 rows, Meshcat replay
  tune      robust amplification bandwidth per axis (one-DOF per axis at the
            task-space inertia; local process pool or a Dask cluster)
  linearize the simulated loop linearized: per-axis C_H, human phase margins,
            max stable bandwidth, recommended bandwidth per operating point
  reproduce the paper's experiments (Table VI, Figs. 2-3, 8-10): report.md,
            results.json, fig8.png, weight_shift.png, per-run logs and replays
"""

import argparse
import sys


def _add_scenario(parser):
    parser.add_argument("--scenario", help="scenario YAML (default: the installed one)")


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="exo-drake",
        description=__doc__,
        formatter_class=argparse.RawTextHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("margins", help="human phase margin and max stable bandwidth")
    _add_scenario(p)
    p.add_argument("--target-margin", type=float, default=10.0, help="degrees")
    p.add_argument("--json", help="also write the report as JSON here")

    p = sub.add_parser("figures", help="Fig. 2 (H-K) and Fig. 3 as PNG")
    _add_scenario(p)
    p.add_argument("--out", default="out", help="output directory")

    p = sub.add_parser("demo", help="margins report and figures")
    _add_scenario(p)
    p.add_argument("--out", default="out", help="output directory")

    p = sub.add_parser("bench", help="benchmarks: margins and plant real-time factor")
    _add_scenario(p)
    p.add_argument(
        "--repeat", type=int, default=20, help="repeats of the margin timing"
    )
    p.add_argument(
        "--suite",
        choices=("all", "margins", "plant", "sbc", "closed_loop", "linearize"),
        default="all",
    )

    p = sub.add_parser("interfoot", help="inter-foot task acceptance figures")
    p.add_argument("--samples", type=int, default=2000)
    p.add_argument("--json", help="also write the figures as JSON here")

    p = sub.add_parser("simulate", help="simulate an exoskeleton scenario file")
    p.add_argument("scenario", help="scenario YAML (or an installed one's name)")
    p.add_argument("--out", default="out/simulation", help="output directory")
    p.add_argument("--duration", type=float, help="override the duration, s")
    p.add_argument("--no-replay", action="store_true", help="skip replay.html")

    from exo_drake.analysis import tune

    tune.add_arguments(
        sub.add_parser(
            "tune", help="robust bandwidth per axis over operators, poses, payloads"
        )
    )

    from exo_drake.analysis import linearize

    linearize.add_arguments(
        sub.add_parser(
            "linearize", help="the simulated loop linearized: C_H, margins, limits"
        )
    )

    p = sub.add_parser(
        "reproduce", help="re-run the paper's experiments (Table VI, Figs. 2-3, 8-10)"
    )
    _add_scenario(p)
    p.add_argument("--out", default="out/reproduce", help="output directory")
    p.add_argument("--duration", type=float, help="override every run's duration, s")
    p.add_argument("--no-replay", action="store_true", help="skip replay.html files")
    p.add_argument(
        "--linearize-points",
        nargs="+",
        default=["standing", "squat", "single_support"],
        help="operating points linearized (linearize/); 'standing' adds the "
        "bandwidth limits",
    )

    args = parser.parse_args(argv)
    try:
        return _dispatch(args)
    except ValueError as e:
        print(f"exo-drake: error: {e}", file=sys.stderr)
        return 2


def _dispatch(args):
    import matplotlib

    matplotlib.use("Agg")
    from exo_drake.analysis import (
        bench_margins,
        fig2_shaping,
        fig3_tuning,
        margin_report,
    )

    if args.command == "margins":
        margin_report.run(
            scenario_file=args.scenario,
            target_margin_deg=args.target_margin,
            json_out=args.json,
        )
    elif args.command in ("figures", "demo"):
        if args.command == "demo":
            from pathlib import Path

            Path(args.out).mkdir(parents=True, exist_ok=True)
            margin_report.run(
                scenario_file=args.scenario,
                json_out=str(Path(args.out) / "margins.json"),
            )
        for module in (fig2_shaping, fig3_tuning):
            print(module.run(scenario_file=args.scenario, out_dir=args.out))
        if args.command == "demo":
            from pathlib import Path

            from exo_drake.analysis import interfoot_report, reproduce

            interfoot_report.run(json_out=str(Path(args.out) / "interfoot.json"))
            reproduce.run(out_dir=Path(args.out) / "reproduce")
    elif args.command == "interfoot":
        from exo_drake.analysis import interfoot_report

        interfoot_report.run(samples=args.samples, json_out=args.json)
    elif args.command == "simulate":
        from exo_drake.analysis import simulate

        simulate.run(
            scenario_file=args.scenario,
            out_dir=args.out,
            duration=args.duration,
            replay=not args.no_replay,
        )
    elif args.command == "tune":
        from exo_drake.analysis import tune

        tune.run_from_args(args)
    elif args.command == "linearize":
        from exo_drake.analysis import linearize

        options = vars(args).copy()
        options.pop("command")
        linearize.run(**options)
    elif args.command == "reproduce":
        from exo_drake.analysis import reproduce

        for module in (fig2_shaping, fig3_tuning):  # the 1-DOF figures too
            print(module.run(scenario_file=args.scenario, out_dir=args.out))
        reproduce.run(
            out_dir=args.out,
            duration=args.duration,
            replay=not args.no_replay,
            linearize_points=args.linearize_points,
        )
    elif args.command == "bench":
        if args.suite in ("all", "margins"):
            bench_margins.run(scenario_file=args.scenario, repeat=args.repeat)
        if args.suite in ("all", "plant"):
            from exo_drake.analysis import bench_plant

            bench_plant.run()
        if args.suite in ("all", "closed_loop"):
            from exo_drake.analysis import bench_plant

            bench_plant.run_closed_loop()
        if args.suite in ("all", "sbc"):
            from exo_drake.analysis import bench_sbc

            bench_sbc.run()
        if args.suite in ("all", "linearize"):
            from exo_drake.analysis import bench_linearize

            bench_linearize.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
