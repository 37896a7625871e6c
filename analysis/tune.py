"""Robust amplification bandwidth per axis over an operator/pose/payload set.

For every combination of operator stiffness (scales of the scenario's
backpack stiffness), operator phase lag, pose (knee bend) and payload, the
one-DOF model (eqs. 7-9) of each axis at its task-space inertia
(exo_drake.frequency.tuning) gives the largest bandwidth keeping the target
human phase margin (Definition 2); the recommendation per axis is the
smallest over the set (Sec. III-E). A margin of 30 degrees needs operators
with a phase lag beyond -30 degrees (the margin tends to |phi| as the
bandwidth goes to 0), so the default operator range is -35 to -60 degrees;
a case whose target cannot be met reports bandwidth 0.

Writes DIR/tuning.json (every case), DIR/axis_compliance.png (each axis's
one-DOF C_H at its recommendation against the operators' compliances:
dashed |H| = 1/K_h, dotted phi - 180 deg) and DIR/stability_map.png (the
margin over bandwidth x operator stiffness, per axis, for the middle
stiffness of the set, the first pose, payload on and the least phase lag;
red where unstable, the black line is the stability limit, margin 0).
Sweeps run on a local process pool, or on a Dask cluster with --scheduler
ADDRESS.
"""

import numpy as np

from exo_drake.analysis._common import (
    add_scenario_text_argument,
    check_output_folder,
    output_folder,
    parallel_executor,
    print_figures,
    program_main,
    run_options,
    save_figure,
    write_json,
)
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.frequency.tuning import (
    DEFAULT_SWEEP,
    robust_tuning,
    stability_map,
    sweep_cases,
)


def plot_stability_maps(results, axes_list, out_dir):
    """DIR/stability_map.png: per axis, the one-DOF margin over bandwidth x
    operator stiffness for the middle stiffness of the sweep, the first
    pose, payload on and the least phase lag."""
    import matplotlib.pyplot as plt

    from exo_drake.frequency.plotting import plot_stability_map

    fig, axes = plt.subplots(1, len(axes_list), figsize=(5 * len(axes_list), 4))
    axes = np.atleast_1d(axes)
    bandwidths = np.geomspace(0.3, 30.0, 40)
    scales = np.geomspace(0.25, 4.0, 25)
    for ax, axis in zip(axes, axes_list, strict=True):
        cases = [r.case for r in results if r.case.axis == axis]
        stiffness = sorted({c.stiffness for c in cases})
        nominal = stiffness[len(stiffness) // 2]
        case = max(
            (c for c in cases if c.stiffness == nominal),
            key=lambda c: (c.payload, -c.knee_bend, c.phase_lag_deg),
        )
        plot_stability_map(
            bandwidths,
            scales * case.stiffness,
            stability_map(case, bandwidths, scales),
            ax=ax,
            ylabel=f"operator stiffness, {axis}",
            title=f"{axis}: phi {case.phase_lag_deg:g} deg, knee {case.knee_bend:g}",
        )
    fig.tight_layout()
    return save_figure(fig, out_dir, "stability_map.png")


def plot_axis_compliances(results, recommended, out_dir):
    """Per axis: the one-DOF C_H(j w) at the recommended bandwidth against
    the operator compliances of the sweep (|H| = 1/K_h, phase phi)."""
    import matplotlib.pyplot as plt

    from exo_drake.frequency.margins import OneDofCompliance
    from exo_drake.frequency.plotting import mark_operator_range, plot_compliance
    from exo_drake.machine.actuator import ActuatorModel

    axes_list = list(recommended)
    fig, axes = plt.subplots(2, len(axes_list), figsize=(5 * len(axes_list), 6))
    axes = np.atleast_2d(axes.T).reshape(len(axes_list), 2)
    omega = np.geomspace(0.1, 300.0, 400)
    for (ax_mag, ax_phase), axis in zip(axes, axes_list, strict=True):
        cases = [r.case for r in results if r.case.axis == axis]
        bandwidth = recommended[axis]
        for inertia in sorted({c.inertia for c in cases}):
            case = next(c for c in cases if c.inertia == inertia)
            if bandwidth <= 0.0:
                continue
            compliance = OneDofCompliance(
                inertia, case.alpha0, case.zeta, ActuatorModel(*case.actuator)
            )
            plot_compliance(
                ax_mag,
                ax_phase,
                omega,
                compliance.response(bandwidth, omega),
                label=f"C_H, inertia {inertia:.3g}",
            )
        mark_operator_range(
            ax_mag,
            ax_phase,
            sorted({c.stiffness for c in cases}),
            sorted({c.phase_lag_deg for c in cases}),
        )
        ax_mag.set_title(f"{axis}: lambda = {bandwidth:.3g} rad/s")
        ax_mag.set_ylabel("compliance")
        ax_phase.set_ylabel("phase (deg); dotted: phi - 180")
        ax_mag.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out_dir, "axis_compliance.png")


def run(
    *,
    scenario_file="vi_d4.yaml",
    target_margin_deg=30.0,
    out_dir="out/tune",
    scheduler=None,
    scenario_text=None,
    **sweep,
):
    check_output_folder(out_dir)  # before the sweep, not after
    scenario = LoadScenario(scenario_file, data=scenario_text)
    options = DEFAULT_SWEEP | {k: v for k, v in sweep.items() if v is not None}
    cases = sweep_cases(scenario, target_margin_deg=target_margin_deg, **options)
    with parallel_executor(scheduler) as executor:
        recommended, results = robust_tuning(cases, executor)
    figures = {f"recommended_bandwidth_{a}": recommended[a] for a in options["axes"]}
    figures["cases"] = len(results)
    figures["target_margin_deg"] = target_margin_deg
    print_figures(figures)
    with output_folder(out_dir) as out:  # complete or absent
        write_json(
            {"recommended": recommended, "cases": [r.as_dict() for r in results]},
            out / "tuning.json",
        )
        plot_stability_maps(results, options["axes"], out)
        plot_axis_compliances(results, recommended, out)
    return recommended, results


def add_arguments(parser):
    """The command-line options (`exo-drake tune` takes the same)."""
    parser.add_argument(
        "--scenario", dest="scenario_file", default="vi_d4.yaml", help="exo scenario"
    )
    parser.add_argument(
        "--target-margin",
        dest="target_margin_deg",
        type=float,
        default=30.0,
        help="degrees",
    )
    parser.add_argument("--axes", nargs="+", help="amplification axes (ty fx fz)")
    parser.add_argument(
        "--phase-lags",
        dest="phase_lags_deg",
        type=float,
        nargs="+",
        help="phi, degrees",
    )
    parser.add_argument("--stiffness-scales", type=float, nargs="+")
    parser.add_argument("--scheduler", help="Dask scheduler address (else local)")
    parser.add_argument(
        "--out", dest="out_dir", default="out/tune", help="output directory"
    )
    add_scenario_text_argument(parser)
    return parser


def run_from_args(args):
    # Checked before anything runs (the sweep's own check came after the
    # one-DOF figures were written).
    for lag in args.phase_lags_deg or ():
        if not -90.0 < lag < 0.0:
            raise ValueError(f"--phase-lags must be in (-90, 0) degrees, got {lag}")
    for scale in args.stiffness_scales or ():
        if not scale > 0.0:
            raise ValueError(f"--stiffness-scales must be > 0, got {scale}")
    return run(**run_options(args))


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
