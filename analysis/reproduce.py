"""Reproduce the paper's Table VI experiments (VI-D.1 to VI-D.4) in simulation.

Runs the four scenarios (diagrams/exo_vi_d1.yaml .. exo_vi_d4.yaml), writes
each run's logs, Fig. 8 rows and replay under DIR/<experiment>/, the Fig. 8
analog (columns A-D) as DIR/fig8.png, and DIR/results.json and
DIR/report.md: each of the paper's numbers beside ours, with the scenario
that produced it and whether the acceptance criterion holds. Every number
is computed from the saved logs by `results_from_logs`, so the report can
be recomputed from DIR alone.
"""

import argparse
import json
from pathlib import Path

import numpy as np

EXPERIMENTS = ("vi_d1", "vi_d2", "vi_d3", "vi_d4")
#: The steady window: the last `window` seconds of every run.
WINDOW_S = 2.0


def _steady(log_npz, name):
    data = np.load(log_npz)
    time = data["time"]
    window = time >= time[-1] - WINDOW_S
    return data[name][window]


def results_from_logs(out_dir, alpha0=3.0):
    """Every reported number, from DIR/<experiment>/log.npz."""
    out = Path(out_dir)
    mean, spread = {}, {}
    for experiment in EXPERIMENTS:
        for axis in ("fz", "ty"):
            values = _steady(out / experiment / "log.npz", f"backpack_{axis}")
            mean[f"{experiment}_{axis}"] = float(np.mean(values))
            spread[f"{experiment}_{axis}"] = float(np.ptp(values))
    ratio = {
        axis: (mean[f"vi_d4_{axis}"] - mean[f"vi_d2_{axis}"])
        / (mean[f"vi_d3_{axis}"] - mean[f"vi_d2_{axis}"])
        for axis in ("fz", "ty")
    }
    rows = [
        ("VI-D.1 backpack Fz (N)", "~300", mean["vi_d1_fz"], "reported", None, "vi_d1"),
        (
            "VI-D.1 backpack Ty (N m)",
            "~35",
            mean["vi_d1_ty"],
            "reported",
            None,
            "vi_d1",
        ),
        (
            "VI-D.2 backpack Fz (N)",
            "~0",
            mean["vi_d2_fz"],
            "abs(Fz) <= 10 % of VI-D.1",
            abs(mean["vi_d2_fz"]) <= 0.1 * abs(mean["vi_d1_fz"]),
            "vi_d2",
        ),
        (
            "VI-D.2 backpack Ty (N m)",
            "~0 (drop ~40)",
            mean["vi_d2_ty"],
            "abs(Ty) <= 10 % of VI-D.1",
            abs(mean["vi_d2_ty"]) <= 0.1 * abs(mean["vi_d1_ty"]),
            "vi_d2",
        ),
        (
            "VI-D.3 - VI-D.2 backpack Ty (N m)",
            "~30",
            mean["vi_d3_ty"] - mean["vi_d2_ty"],
            "reported",
            None,
            "vi_d3",
        ),
        (
            "VI-D.4 Ty ratio (D4-D2)/(D3-D2)",
            f"~1/{alpha0:g}",
            ratio["ty"],
            "within 10 % of 1/alpha0",
            abs(ratio["ty"] * alpha0 - 1.0) <= 0.1,
            "vi_d4",
        ),
        (
            "VI-D.4 Fz ratio (D4-D2)/(D3-D2)",
            "(force leak in the paper)",
            ratio["fz"],
            "within 10 % of 1/alpha0",
            abs(ratio["fz"] * alpha0 - 1.0) <= 0.1,
            "vi_d4",
        ),
        (
            "VI-D.4 backpack Ty (N m)",
            "10-15",
            mean["vi_d4_ty"],
            "in [10, 15]",
            10.0 <= mean["vi_d4_ty"] <= 15.0,
            "vi_d4",
        ),
        (
            "VI-D.4 Fz peak-to-peak, steady window (N)",
            "steady",
            spread["vi_d4_fz"],
            "< 10 N (no oscillation)",
            spread["vi_d4_fz"] < 10.0,
            "vi_d4",
        ),
    ]
    return {
        "window_s": WINDOW_S,
        "means": mean,
        "peak_to_peak": spread,
        "rows": [
            dict(quantity=q, paper=p, ours=o, criterion=c, passed=ok, scenario=s)
            for q, p, o, c, ok, s in rows
        ],
    }


def write_report(results, out_dir):
    out = Path(out_dir)
    (out / "results.json").write_text(json.dumps(results, indent=2))
    lines = [
        "# Table VI / Fig. 8 in simulation",
        "",
        f"Means over the last {results['window_s']:g} s of each run; "
        "scenarios in diagrams/exo_<scenario>.yaml.",
        "",
        "| quantity | paper | ours | criterion | result | scenario |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for row in results["rows"]:
        verdict = {None: "-", True: "pass", False: "FAIL"}[row["passed"]]
        lines.append(
            f"| {row['quantity']} | {row['paper']} | {row['ours']:.2f} | "
            f"{row['criterion']} | {verdict} | {row['scenario']} |"
        )
    (out / "report.md").write_text("\n".join(lines) + "\n")
    return out / "report.md"


def plot_fig8(out_dir):
    import matplotlib.pyplot as plt

    from exo_drake.analysis._common import save_figure
    from exo_drake.analysis.exo_plots import plot_fig8_rows
    from exo_drake.diagrams.simulate_exo import SimulationLog

    fig, axes = plt.subplots(3, 4, figsize=(20, 10), sharex=True)
    for column, experiment in enumerate(EXPERIMENTS):
        log = SimulationLog.load(Path(out_dir) / experiment / "log.npz")
        plot_fig8_rows(log, axes[:, column], title=f"{'ABCD'[column]}: {experiment}")
    fig.tight_layout()
    return save_figure(fig, out_dir, "fig8.png")


def run(*, out_dir="out/reproduce", duration=None, replay=True):
    from exo_drake.analysis import simulate

    for experiment in EXPERIMENTS:
        simulate.run(
            scenario_file=f"exo_{experiment}.yaml",
            out_dir=Path(out_dir) / experiment,
            duration=duration,
            replay=replay,
        )
    results = results_from_logs(out_dir)
    report = write_report(results, out_dir)
    plot_fig8(out_dir)
    print(report.read_text())
    return results


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="out/reproduce")
    parser.add_argument(
        "--duration", type=float, help="override every run's duration, s"
    )
    parser.add_argument("--no-replay", action="store_true")
    args = parser.parse_args(argv)
    run(out_dir=args.out, duration=args.duration, replay=not args.no_replay)


if __name__ == "__main__":
    main()
