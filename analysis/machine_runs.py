"""exo-drake machine-runs: one machine through the whole pipeline, from its
scenario files alone.

For a machine whose scenario files are PREFIX_d1.yaml (zero torque),
PREFIX_d2.yaml (gravity compensation), PREFIX_d3.yaml (the payload,
gravity compensation), PREFIX_d4.yaml (amplification at the bandwidth its
own linearization recommends) and PREFIX_weight_shift.yaml (the installed
exo_s8_* are the worked example), it simulates each into DIR/<run>/, then
runs `linearize` and `tune` on PREFIX_d4.yaml, and writes DIR/results.json
and DIR/report.md: the zero-torque backpack load, the gravity-compensation
reduction of Fz and Ty (>= 90 %), the amplification ratio (D4 - D2) /
(D3 - D2) of Fz (within 10 % of 1 / alpha0), D4's stability (Fz
peak-to-peak < 10 N standing, the LP solved every tick), the weight
shift's largest share error (<= 0.10), the SafetyMonitor's per-tick limits,
and the recommended bandwidth per axis against the one PREFIX_d4 runs.
"""

import json
import time
from pathlib import Path

import numpy as np

from exo_drake.analysis._common import output_folder, parallel_executor, program_main
from exo_drake.analysis.paper.reproduce_results import (
    _load,
    _summary,
    per_tick_figures,
    table_vi_figures,
)
from exo_drake.analysis.paper.weight_shift import share_checks

RUNS = ("d1", "d2", "d3", "d4", "weight_shift")
#: A standing window whose Fz varies more than this is oscillating, N.
STEADY_FZ_P2P_N = 10.0


def _rows(prefix, logs, mean, spread):
    """(quantity, ours, criterion, passed) rows of one machine's runs."""

    def m(run, axis):
        return mean[f"{prefix}_{run}_{axis}"]

    rows = [
        ("zero torque: backpack Fz (N)", m("d1", "fz"), "reported", None),
        ("zero torque: backpack Ty (N m)", m("d1", "ty"), "reported", None),
    ]
    for axis in ("fz", "ty"):
        reduction = 1.0 - abs(m("d2", axis)) / abs(m("d1", axis))
        rows.append(
            (
                f"gravity compensation: backpack {axis} reduced by (fraction)",
                reduction,
                ">= 0.90",
                reduction >= 0.9,
            )
        )
    log4, scenario4 = logs[f"{prefix}_d4"]
    alpha0 = scenario4.controller.alpha0
    ratio = (m("d4", "fz") - m("d2", "fz")) / (m("d3", "fz") - m("d2", "fz"))
    ty_ratio = (m("d4", "ty") - m("d2", "ty")) / (m("d3", "ty") - m("d2", "ty"))
    rows += [
        (
            f"amplification alpha0 {alpha0:g}: Fz ratio (D4-D2)/(D3-D2)",
            ratio,
            f"within 10 % of 1/{alpha0:g}",
            abs(ratio * alpha0 - 1.0) <= 0.1,
        ),
        # Judged since the contact is the soles' own compliance: on SAP's
        # near-rigid contact exo_s8_d4 settled into an asymmetric standing
        # equilibrium whose Ty was not amplified (ratio 0.89; 0.345 now).
        (
            f"amplification alpha0 {alpha0:g}: Ty ratio (D4-D2)/(D3-D2)",
            ty_ratio,
            f"within 10 % of 1/{alpha0:g}",
            abs(ty_ratio * alpha0 - 1.0) <= 0.1,
        ),
        (
            "amplification: Fz peak-to-peak, standing window (N)",
            spread[f"{prefix}_d4_fz"],
            f"< {STEADY_FZ_P2P_N:g} (stable)",
            spread[f"{prefix}_d4_fz"] < STEADY_FZ_P2P_N,
        ),
        (
            "amplification: ticks the LP did not solve",
            float(np.count_nonzero(log4["sbc_status"])),
            "== 0",
            not np.any(log4["sbc_status"]),
        ),
    ]
    windows = share_checks(*logs[f"{prefix}_weight_shift"])
    error = max(w.max_share_error for w in windows)
    shares = ", ".join(f"{w.operator_left_share:g}" for w in windows)
    rows.append(
        (
            f"weight shift: max abs(exo share - operator share) (left {shares})",
            error,
            "<= 0.10",
            error <= 0.1,
        )
    )
    return rows


def machine_results(out_dir, prefix):
    """Every reported number of the runs saved under out_dir."""
    out = Path(out_dir)
    names = [f"{prefix}_{run}" for run in RUNS]
    logs = {name: _load(out, name) for name in names}
    mean, spread = table_vi_figures(logs)
    rows = _rows(prefix, logs, mean, spread)
    per_tick = {
        name: per_tick_figures(log, _summary(out, name))
        for name, (log, _) in logs.items()
    }
    passing = sum(f["passed"] for f in per_tick.values())
    rows.append(
        (
            "per-tick limits (torque, contact, slip, tilt): runs passing",
            float(passing),
            f"== {len(per_tick)}",
            passing == len(per_tick),
        )
    )
    return {"means": mean, "peak_to_peak": spread, "per_tick": per_tick, "rows": rows}


def _bandwidth_rows(prefix, recommended_linearized, recommended_tune):
    from exo_drake.diagrams.scenario import LoadScenario

    scenario = LoadScenario(f"{prefix}_d4.yaml")
    bandwidth = scenario.controller.bandwidth
    rows = []
    for axis in scenario.controller.amplified_axes:
        recommended = recommended_linearized[axis]
        rows.append(
            (
                f"linearize: recommended bandwidth, {axis} (rad/s)",
                recommended,
                f">= the {prefix}_d4 bandwidth {bandwidth:g}",
                recommended >= bandwidth,
            )
        )
        rows.append(
            (f"tune: recommended bandwidth, {axis} (rad/s)", recommended_tune[axis])
            + ("one-DOF model, reported", None)
        )
    return rows


def _settle_rows(points):
    """One row per linearized operating point: whether its settle reached
    rest (a point that did not is left out of the recommendation; the
    reason is in linearize/linearize.json and printed here)."""
    rows = []
    for row in points:
        load = "payload" if row["payload"] else "no payload"
        if not row["settled"]:
            print(f"linearize: {row['not_settled']} ({load})", flush=True)
        rows.append(
            (
                f"linearize: the loop settles at {row['point']}, {load}",
                float(row["settled"]),
                "== 1 (else left out of the recommendation)",
                row["settled"],
            )
        )
    return rows


def write_report(prefix, results, out_dir):
    lines = [
        f"# {prefix}: the pipeline from its scenario files",
        "",
        "| quantity | ours | criterion | verdict |",
        "|---|---|---|---|",
    ]
    for quantity, ours, criterion, passed in results["rows"]:
        verdict = "-" if passed is None else ("pass" if passed else "FAIL")
        lines.append(f"| {quantity} | {ours:.4g} | {criterion} | {verdict} |")
    path = Path(out_dir) / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def run(
    *,
    prefix="exo_s8",
    out_dir="out/machine",
    duration=None,
    replay=False,
    linearize_points=("standing", "squat", "single_support"),
    analyses=True,
    linearize_grid_points=None,
):
    """Simulates the runs, then linearize and tune on PREFIX_d4 (unless not
    `analyses`); returns the results (dict). DIR is complete or absent."""
    with output_folder(out_dir) as partial:
        return _run(
            partial,
            prefix,
            duration,
            replay,
            linearize_points,
            analyses,
            linearize_grid_points,
        )


def _run(out, prefix, duration, replay, linearize_points, analyses, grid_points):
    from exo_drake.analysis import linearize, tune
    from exo_drake.analysis.simulate import simulate_job

    start = time.perf_counter()
    names = [f"{prefix}_{run_name}" for run_name in RUNS]
    jobs = [(str(out / n), f"{n}.yaml", None, duration, replay) for n in names]
    with parallel_executor() as executor:
        for k, line in enumerate(executor.map(simulate_job, jobs)):
            print(f"[{k + 1}/{len(jobs)}] {line}", flush=True)
    print(f"all runs: {time.perf_counter() - start:.0f} s")
    results = machine_results(out, prefix)
    if analyses:
        # tune first: its one-process steps then run while other work is
        # left (exo-drake demo runs this beside reproduce), not last.
        recommended, _ = tune.run(
            scenario_file=f"{prefix}_d4.yaml", out_dir=out / "tune"
        )
        figures, points = linearize.run(
            scenario_file=f"{prefix}_d4.yaml",
            out_dir=out / "linearize",
            points=tuple(linearize_points),
            onset_points=(),
            grid_points=grid_points or linearize.GRID_POINTS,
            unsettled="report",
        )
        linearized = {a: figures[f"recommended_bandwidth_{a}"] for a in recommended}
        results["rows"] += _settle_rows(points)
        results["rows"] += _bandwidth_rows(prefix, linearized, recommended)
    results["rows"] = [
        dict(quantity=q, ours=o, criterion=c, passed=p)
        for q, o, c, p in results["rows"]
    ]
    (out / "results.json").write_text(json.dumps(results, indent=2))
    table = [
        (r["quantity"], r["ours"], r["criterion"], r["passed"]) for r in results["rows"]
    ]
    report = write_report(prefix, {"rows": table}, out)
    print(report.read_text())
    return results


def add_arguments(parser):
    parser.add_argument(
        "--prefix", default="exo_s8", help="the machine's scenario files' prefix"
    )
    parser.add_argument(
        "--out", dest="out_dir", default="out/machine", help="output directory"
    )
    parser.add_argument(
        "--duration", type=float, help="override every run's duration, s"
    )
    parser.add_argument(
        "--replay", action="store_true", help="write replay.html per run"
    )
    parser.add_argument(
        "--linearize-points",
        nargs="+",
        default=["standing", "squat", "single_support"],
        help="operating points",
    )
    parser.add_argument(
        "--linearize-grid-points",
        type=int,
        help="bandwidths of linearize's recommendation grid (default: its 14)",
    )
    parser.add_argument(
        "--no-analyses",
        dest="analyses",
        action="store_false",
        help="skip linearize and tune",
    )
    return parser


def run_from_args(args):
    """Runs; the exit status: 1 when a row fails its criterion, else 0."""
    results = run(
        prefix=args.prefix,
        out_dir=args.out_dir,
        duration=args.duration,
        replay=args.replay,
        linearize_points=args.linearize_points,
        analyses=args.analyses,
        linearize_grid_points=args.linearize_grid_points,
    )
    return 1 if any(row["passed"] is False for row in results["rows"]) else 0


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
