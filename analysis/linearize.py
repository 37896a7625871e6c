"""exo-drake linearize: the simulated loop's C_H, margins and bandwidth limits.

Linearizes the exoskeleton diagram that is simulated
(exo_drake.frequency.exo_linearization) and reports:

1. The maximum stable bandwidth of the linearized loop for each amplified
   axis alone and for all three, at each operating point: the bandwidth at
   which a closed-loop mode oscillating at >= 1 rad/s starts to grow.
   Beside it the one-DOF theory (eqs. 7-9) at the task-space inertia
   (exo_drake.frequency.tuning) and, given --onset (an onset.json of
   exo_drake.analysis.onset), the simulated onset and the ratio
   linearized / simulated.
2. Per operating point (standing, squat, single support) and payload (off,
   on), all three axes amplified: per axis the human phase margin
   (Definition 2) of C_H (Definition 1) at the scenario's bandwidth against
   the scenario's operator and against the simulated spring, and the
   recommended bandwidth: the largest on a bandwidth grid below which every
   operator of the set (stiffness scales x phase lags, as `exo-drake tune`)
   keeps the target margin and the loop is stable. Every margin lies in
   (-180, 180] and is positive exactly when the loop closed by that
   operator is stable (the encirclement count, exo_drake.frequency.margins);
   at every grid point the margin against the simulated spring must agree
   with the linearized closed loop's poles, or the program stops naming the
   point, axis and bandwidth. A point whose
   loop is unstable at every bandwidth of the grid is reported (growth
   rate, dominant pole) and left out of the overall recommendation, since
   no amplification bandwidth causes its growth. `kinks` counts the
   columns whose step has a kink at the operating point: the LP's active
   set is held while the loop is differenced (the settled basis, so the
   linearization is the piece the loop rests on), and a kink shows where
   that set stops being optimal. A point whose settle does not reach rest stops the
   run, one line naming it (or, with run(unsettled="report"), is a row
   saying why, left out of the recommendation).
3. DIR/linearized_compliance.png: per axis, C_H of the linearized loop at
   the scenario's bandwidth for every operating point against the
   operators' compliances (dashed: 1/K_h; dotted: phi - 180 deg); and
   DIR/linearized_stability_map.png: per axis, the margin over bandwidth x
   operator stiffness (standing, the scenario's payload).

Jobs (one per settled operating point) run on a local process pool, or a
Dask cluster with --scheduler. Writes DIR/linearize.json and
DIR/limits.yaml (the bandwidth limits as records for
diagrams/records/linearized_limits.yaml, which warns at load of a scenario
beyond them).
"""

import json
from pathlib import Path

import numpy as np

from exo_drake.analysis._common import (
    VI_D4_VARIANT,
    add_exo_scenario_argument,
    check_output_folder,
    output_folder,
    parallel_executor,
    print_figures,
    program_main,
    run_options,
    save_figure,
    write_json,
)
from exo_drake.diagrams.exo_station import MakeLoopStation
from exo_drake.diagrams.linearized_limits import (
    linearized_limit_record,
    write_records,
)
from exo_drake.diagrams.loop_scenario import LoadLoopScenario
from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides, scenario_texts
from exo_drake.frequency.exo_linearization import AXIS_SETS, ExoLoopLinearizer
from exo_drake.frequency.tuning import DEFAULT_SWEEP, one_dof_predictions
from exo_drake.math.bisection import log_midpoint
from exo_drake.math.spatial_force import BACKPACK_AXES
from exo_drake.math.validation import require_int_in_range

POINTS = ("standing", "squat", "single_support")
MAP_SCALES = np.geomspace(0.25, 4.0, 13)  # of the operator's stiffness
#: The recommendation's bandwidth grid: GRID_POINTS from 0.1 to 4 rad/s,
#: geometric (a coarser grid is faster and recommends more cautiously).
GRID_POINTS = 14


def bandwidth_grid(points=GRID_POINTS):
    """The recommendation's bandwidth grid, rad/s."""
    points = require_int_in_range("grid_points", points, low=2, high=200)
    return np.geomspace(0.1, 4.0, points)


def _loop_scenario(scenario_file, text, axes, point, payload=None):
    """The scenario linearized: `axes` amplified, the payload as given."""
    overrides = dict(controller=dict(amplified_axes=list(axes)))
    if payload is not None:
        overrides["plant"] = dict(payload_attached=bool(payload))
    return LoadLoopScenario(
        scenario_file,
        point,
        data=[*scenario_texts(text), ScenarioOverrides(**overrides)],
    )


def _linearizer(scenario, point, **options):
    return ExoLoopLinearizer(scenario, point, make_diagram=MakeLoopStation, **options)


def _row_scenario(row):
    """The scenario a result row was linearized from."""
    return LoadScenario(row["scenario"], data=row.get("scenario_text"))


def onset_job(args):
    """(axes, point, lambda_max rad/s, oscillation frequency rad/s, kinks)."""
    scenario_file, text, axes, point = args
    linearizer = _linearizer(_loop_scenario(scenario_file, text, axes, point), point)
    bandwidth, lin = linearizer.max_stable_bandwidth(0.5, linearizer.ceiling)
    frequency, kinks = np.nan, []
    if lin is not None:
        frequency, kinks = _dominant(lin)[1], lin.kinks
    return tuple(axes), point, float(bandwidth), frequency, len(kinks)


def _operators(scenario, i):
    from exo_drake.human.stiffness import ComplexStiffnessHuman

    k = scenario.human.stiffness[i]
    return [
        ComplexStiffnessHuman(k * scale, phi)
        for scale in DEFAULT_SWEEP["stiffness_scales"]
        for phi in DEFAULT_SWEEP["phase_lags_deg"]
    ]


def point_job(args):
    """Margins, recommendation and C_H of one operating point (dict)."""
    from exo_drake.frequency.exo_linearization import (
        LINEARIZED_AXES,
        DiscreteSpring,
        LoopNotSettledError,
    )

    scenario_file, text, point, payload, grid, target, omega, unsettled = args
    scenario = _loop_scenario(scenario_file, text, LINEARIZED_AXES, point, payload)
    # The scenario's own bandwidth, where the margins are reported:
    # differenced there.
    nominal = scenario.controller.bandwidth
    out = {"point": point, "payload": bool(payload), "bandwidth": nominal}
    try:
        linearizer = _linearizer(scenario, point, differenced_bandwidth=nominal)
    except LoopNotSettledError as error:
        if unsettled != "report":
            raise
        return {**out, "settled": False, "not_settled": str(error)}
    out["settled"] = True
    lin = linearizer.linearize(nominal)
    out["growth_rate"] = lin.growth_rate(1.0)
    out["dominant_pole"] = _dominant(lin)
    out["kinks"] = lin.kinks
    for axis in LINEARIZED_AXES:
        i = BACKPACK_AXES.index(axis)
        exact = lin.margin(axis)
        realized = lin.margin(axis, DiscreteSpring(lin.springs[i]))
        response = lin.compliance_response(axis, omega)
        unstable = lin.open_loop_unstable_poles(axis)
        out[axis] = dict(
            applicable=lin.margin_applicable(axis),
            margin_deg=exact.margin_deg,
            crossover_rad_s=exact.crossover_rad_s,
            realized_margin_deg=realized.margin_deg,
            compliance_unstable_poles=[[p.real, p.imag] for p in unstable],
            compliance=[response.real.tolist(), response.imag.tolist()],
        )
    worst, maps = scan_margins(linearizer, grid)
    for axis in LINEARIZED_AXES:
        out[axis]["recommended_bandwidth"] = recommend(grid, worst[axis], target)
        out[axis]["worst_margin_deg"] = list(worst[axis])
        out[axis]["margin_map_deg"] = maps[axis]
    out["unstable_at_every_bandwidth"] = bool(np.isneginf(worst["ty"][0]))
    return out


def scan_margins(linearizer, grid, *, with_maps=True):
    """Per axis, over the bandwidth grid: the worst margin over the `tune`
    operator set, and the margin against the scenario's operator at
    MAP_SCALES of its stiffness (the other axes' operators as they are);
    -inf where the loop is unstable, NaN where the margin does not apply.
    Without `with_maps`, only the worst margins (each map row empty)."""
    from exo_drake.frequency.exo_linearization import LINEARIZED_AXES
    from exo_drake.human.stiffness import ComplexStiffnessHuman

    scenario = linearizer.scenario
    worst = {a: [] for a in LINEARIZED_AXES}
    maps = {a: [] for a in LINEARIZED_AXES}
    scales = MAP_SCALES if with_maps else ()
    for bandwidth in grid:
        lin = linearizer.linearize(bandwidth)
        stable = lin.stable
        for axis in LINEARIZED_AXES:
            i = BACKPACK_AXES.index(axis)
            require_margin_agrees(lin, axis, linearizer)
            if not stable:
                value = -np.inf
                worst[axis].append(value)
                maps[axis].append([value] * len(scales))
                continue
            humans = _operators(scenario, i)
            worst[axis].append(min(lin.margin(axis, h).margin_deg for h in humans))
            k, phi = scenario.human.stiffness[i], scenario.human.phase_lag_deg
            maps[axis].append(
                [
                    lin.margin(axis, ComplexStiffnessHuman(k * m, phi)).margin_deg
                    for m in scales
                ]
            )
    return worst, maps


class MarginDisagreesError(ValueError):
    """A margin whose sign is not the linearized closed loop's verdict."""


#: A closed-loop pole whose real part is within this of zero (1/s: a time
#: constant over 100 s, under 8 % over an onset trial's 8 s, |z| within
#: 1e-5 of the unit circle at 1 ms) is marginal: no run of this project
#: tells it from neutral, so either sign of the margin agrees with it.
#: exo_s8 squat with the payload at 4 rad/s has such a mode at 0.00218 +
#: 14.3j /s on SAP (0.000407 on lagged), the same at steps 3e-5, 1e-4 and
#: 3e-4: its eigenvector is in the actuators' and the SBC's command states,
#: so the human loop's margins (fx +7.9 deg) do not see it.
MARGINAL_GROWTH = 1e-2


def _marginal(lin):
    """Whether the closed loop's verdict rests on marginal poles alone: every
    growing pole, or (stable) the slowest-decaying one outside the slow
    disk, within MARGINAL_GROWTH of the imaginary axis."""
    from exo_drake.frequency.exo_linearization import SLOW_RADIUS

    growing = lin.unstable_poles()
    if growing.size:
        return bool(np.all(growing.real < MARGINAL_GROWTH))
    s = lin.poles_s()
    s = s[np.isfinite(s) & (np.abs(s) >= SLOW_RADIUS)]
    return bool(s.size and s.real.max() > -MARGINAL_GROWTH)


def require_margin_agrees(lin, axis, linearizer):
    """Refuses (MarginDisagreesError, one line naming the point, axis and
    bandwidth) a margin against the simulated spring whose sign disagrees
    with the linearized closed loop's poles: that loop is the one closed by
    this spring, so the two must say the same (margin > 0 exactly when no
    pole grows outside the slow disk), unless that verdict rests on
    marginal poles (MARGINAL_GROWTH)."""
    from exo_drake.frequency.exo_linearization import DiscreteSpring

    spring = DiscreteSpring(lin.springs[BACKPACK_AXES.index(axis)])
    margin = lin.margin(axis, spring).margin_deg
    if (margin > 0.0) == lin.stable or _marginal(lin):
        return margin
    growing = lin.unstable_poles()
    verdict = (
        "stable"
        if lin.stable
        else f"unstable (fastest pole {growing[np.argmax(growing.real)]:.3g} /s)"
    )
    payload = "payload" if linearizer.scenario.plant.payload_attached else "no payload"
    raise MarginDisagreesError(
        f"the {axis} margin at {linearizer.operating_point.name} ({payload}), "
        f"{lin.bandwidth:.4g} rad/s is {margin:.3g} deg against the simulated "
        f"spring, but the linearized closed loop is {verdict}: not reported"
    )


def plot_stability_maps(rows, grid, out_dir):
    """DIR/linearized_stability_map.png: per axis, the linearized margin over
    bandwidth x operator stiffness at the standing point with the scenario's
    payload (red where the loop is unstable, blank where the margin does not
    apply; black: margin 0)."""
    import matplotlib.pyplot as plt

    from exo_drake.frequency.plotting import plot_stability_map

    payload = _row_scenario(rows[0]).plant.payload_attached
    row = next(
        (r for r in rows if r["point"] == "standing" and r["payload"] == payload),
        rows[0],
    )
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    k = _row_scenario(row).human.stiffness
    load = "payload" if row["payload"] else "no payload"
    for ax, axis in zip(axes, ("ty", "fx", "fz"), strict=True):
        plot_stability_map(
            grid,
            MAP_SCALES * k[BACKPACK_AXES.index(axis)],
            np.array(row[axis]["margin_map_deg"], float).T,
            ax=ax,
            ylabel=f"operator stiffness, {axis}",
            title=f"{axis}: linearized loop, {row['point']}, {load}",
        )
    fig.tight_layout()
    return save_figure(fig, out_dir, "linearized_stability_map.png")


def recommend(grid, worst_margins, target):
    """The largest bandwidth of the increasing `grid` below which (itself
    included) every worst margin keeps `target` (-inf: unstable; a NaN
    never keeps it); 0 when the first already fails."""
    margins = np.asarray(worst_margins, float)
    keeps = margins >= target
    n = len(keeps) if keeps.all() else int(np.argmin(keeps))
    return float(grid[n - 1]) if n else 0.0


def _dominant(lin):
    s = lin.poles_s()
    s = s[np.abs(s.imag) >= 1.0]
    p = s[np.argmax(s.real)]
    return [float(p.real), float(abs(p.imag))]


def plot_compliances(points, omega, out_dir):
    """Per axis: the linearized C_H of every operating point against the
    operators' compliances (|H| = 1/K_h dashed, phi - 180 deg dotted)."""
    import matplotlib.pyplot as plt

    from exo_drake.frequency.plotting import mark_operator_range, plot_compliance

    axes_list = ("ty", "fx", "fz")
    fig, axes = plt.subplots(2, 3, figsize=(15, 6), sharex=True)
    for col, axis in enumerate(axes_list):
        ax_mag, ax_phase = axes[0, col], axes[1, col]
        for row in points:
            re, im = row[axis]["compliance"]
            load = "payload" if row["payload"] else "no payload"
            margin = row[axis]["margin_deg"] if row[axis]["applicable"] else np.nan
            plot_compliance(
                ax_mag,
                ax_phase,
                omega,
                np.asarray(re) + 1j * np.asarray(im),
                label=f"{row['point']}, {load}: {margin:.1f} deg",
            )
        i = BACKPACK_AXES.index(axis)
        k = _row_scenario(points[0]).human.stiffness[i]
        mark_operator_range(
            ax_mag,
            ax_phase,
            [k * scale for scale in DEFAULT_SWEEP["stiffness_scales"]],
            DEFAULT_SWEEP["phase_lags_deg"],
        )
        ax_mag.set_title(
            f"{axis}: linearized C_H at {points[0]['bandwidth']:.3g} rad/s"
        )
        ax_mag.legend(fontsize=6)
    axes[0, 0].set_ylabel("|C_H| (rad/N m, m/N)")
    axes[1, 0].set_ylabel("phase (deg)")
    fig.tight_layout()
    return save_figure(fig, out_dir, "linearized_compliance.png")


def _point_tag(row):
    """A result row's figure suffix: <point>_payload or <point>_no_payload."""
    return f"{row['point']}_{'payload' if row['payload'] else 'no_payload'}"


def run(
    *,
    scenario_file=VI_D4_VARIANT,
    points=POINTS,
    onset_points=("standing",),
    target_margin_deg=30.0,
    onset=None,
    out_dir="out/linearize",
    scheduler=None,
    scenario_text=None,
    grid_points=GRID_POINTS,
    unsettled="stop",
):
    """Runs the linearizations and writes DIR (module docstring); returns
    (figures, rows). `unsettled`: "stop" (a point whose settle does not
    reach rest stops the run, LoopNotSettledError naming it) or "report"
    (its row says why, `settled_<point>_<payload>` is 0 and it is left out
    of the recommendation: exo-drake machine-runs, whose report gives it a
    FAIL)."""
    if unsettled not in ("stop", "report"):
        raise ValueError(f"unsettled must be 'stop' or 'report', got {unsettled!r}")
    check_output_folder(out_dir)  # before the linearizations, not after
    grid = bandwidth_grid(grid_points)
    omega = np.geomspace(0.3, 300.0, 300)
    text = scenario_text
    jobs = [(scenario_file, text, a, p) for p in onset_points for a in AXIS_SETS]
    point_jobs = [
        (scenario_file, text, p, payload, grid, target_margin_deg, omega, unsettled)
        for p in points
        for payload in (False, True)
    ]
    with parallel_executor(scheduler) as executor:
        limits = list(executor.map(onset_job, jobs))
        rows = list(executor.map(point_job, point_jobs))
    for row in rows:
        row["scenario"], row["scenario_text"] = scenario_file, scenario_text
    figures = {}
    for axes, point, bandwidth, frequency, kinks in limits:
        name = "_".join(axes)
        figures[f"linearized_lambda_max_{point}_{name}"] = bandwidth
        figures[f"linearized_onset_frequency_{point}_{name}"] = frequency
        figures[f"linearized_onset_kinks_{point}_{name}"] = kinks
    for axis, bandwidth in one_dof_predictions(
        LoadScenario(scenario_file, data=text)
    ).items():
        figures[f"one_dof_lambda_max_{axis}"] = bandwidth
    if onset:
        simulated = json.loads(Path(onset).read_text())["figures"]
        for axes in AXIS_SETS:
            name = "_".join(axes)
            lo = simulated[f"simulated_onset_{name}_low"]
            hi = simulated[f"simulated_onset_{name}_high"]
            mid = log_midpoint(lo, hi)  # the middle of the bracket
            figures[f"simulated_onset_{name}"] = mid
            linear = figures[f"linearized_lambda_max_standing_{name}"]
            figures[f"linearized_over_simulated_{name}"] = linear / mid
    settled = [row for row in rows if row["settled"]]
    for row in rows:
        tag = _point_tag(row)
        figures[f"settled_{tag}"] = int(row["settled"])
    for row in settled:
        tag = _point_tag(row)
        figures[f"growth_rate_{tag}"] = row["growth_rate"]
        for axis in ("ty", "fx", "fz"):
            applicable = row[axis]["applicable"]
            figures[f"margin_deg_{tag}_{axis}"] = (
                row[axis]["margin_deg"] if applicable else np.nan
            )
            figures[f"recommended_bandwidth_{tag}_{axis}"] = row[axis][
                "recommended_bandwidth"
            ]
    # Points whose loop is unstable at every bandwidth (growth no bandwidth
    # causes) are reported and left out of the recommendation.
    usable = []
    for row in settled:
        tag = _point_tag(row)
        figures[f"kinks_{tag}"] = len(row["kinks"])
        if not row["unstable_at_every_bandwidth"]:
            usable.append(row)
    figures["operating_points_used"] = len(usable)
    for axis in ("ty", "fx", "fz"):
        figures[f"recommended_bandwidth_{axis}"] = min(
            (row[axis]["recommended_bandwidth"] for row in usable), default=0.0
        )
    print_figures(figures)
    records = _limit_records(scenario_file, text, limits)
    with output_folder(out_dir) as out:  # complete or absent
        write_json(
            {"figures": figures, "points": rows, "bandwidth_grid": grid.tolist()},
            out / "linearize.json",
        )
        write_records(records, out / "limits.yaml")
        if settled:
            plot_compliances(settled, omega, out)
            plot_stability_maps(settled, grid, out)
    return figures, rows


def _limit_records(scenario_file, text, limits):
    """The bandwidth limits as records for diagrams/records (one per point)."""
    scenario = LoadScenario(scenario_file, data=text)
    command = f"exo-drake linearize --scenario {scenario_file}"
    for part in scenario_texts(text):  # each merged in turn (contact-comparison's)
        command += f" --scenario-text {part!r}"
    return [
        linearized_limit_record(
            scenario_file,
            scenario,
            point,
            {axes: v for axes, p, v, *_ in limits if p == point},
            command,
        )
        for point in dict.fromkeys(p for _, p, *_ in limits)
    ]


def add_arguments(parser):
    """The command-line options (`exo-drake linearize` takes the same)."""
    add_exo_scenario_argument(parser)
    parser.add_argument(
        "--points", nargs="+", default=list(POINTS), help="operating points"
    )
    parser.add_argument(
        "--onset-points",
        nargs="*",
        default=["standing"],
        help="operating points of the bandwidth limits (none: skip them)",
    )
    parser.add_argument(
        "--target-margin",
        dest="target_margin_deg",
        type=float,
        default=30.0,
        help="degrees",
    )
    parser.add_argument("--onset", help="onset.json of onset to compare")
    parser.add_argument(
        "--grid-points",
        type=int,
        default=GRID_POINTS,
        help="bandwidths of the recommendation's grid, 0.1 to 4 rad/s",
    )
    parser.add_argument(
        "--unsettled",
        choices=("stop", "report"),
        default="stop",
        help="a point whose settle does not reach rest stops the run (stop), or "
        "is a row saying why, left out of the recommendation (report)",
    )
    parser.add_argument("--scheduler", help="Dask scheduler address (else local)")
    parser.add_argument(
        "--out", dest="out_dir", default="out/linearize", help="output directory"
    )
    return parser


def run_from_args(args):
    return run(**run_options(args))


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
