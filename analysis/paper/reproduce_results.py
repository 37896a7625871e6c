"""The numbers of `exo-drake reproduce`, computed from saved logs.

`results_from_logs(DIR)` reads DIR/<run>/log.npz and scenario.yaml (and
summary.json for the real-time factors) and returns every row of the
report: each paper number beside ours, its criterion and verdict; the
per-run SafetyMonitor worst cases. Windows come from the scenarios'
keyframes (see exo_drake.analysis.paper.weight_shift.steady_windows).
"""

import json
from pathlib import Path

import numpy as np

from exo_drake.analysis._common import SETTLED_FZ_P2P_N
from exo_drake.analysis.paper.weight_shift import share_checks, steady_windows
from exo_drake.control.monitor import MONITOR_FIGURES as MONITOR_NAMES
from exo_drake.control.monitor import tilt_deg

#: Run directory -> scenario file. Table VI first, then the VI-D.4 variant
#: and the weight shifts of Figs. 9-10.
#: The runs, each the installed scenario of that name (diagrams/<run>.yaml).
RUNS = (
    "vi_d1",
    "vi_d2",
    "vi_d3",
    "vi_d4",
    "vi_d4_shared_slow",
    "vi_d3_force_leak",
    "vi_d4_watchdog",
    "weight_shift_fast",
    "weight_shift_slow",
    "stepping_in_place",
    "walk",
)
EXPERIMENTS = ("vi_d1", "vi_d2", "vi_d3", "vi_d4")
WEIGHT_SHIFTS = ("weight_shift_fast", "weight_shift_slow")
LOCOMOTION = ("stepping_in_place", "walk")
#: A fall: the hip drops this far below its start, or tilts this far from
#: level, m / deg: well beyond a walk's stepping pitch, well short of a
#: toppled exoskeleton's ~90 deg.
FALL_DROP_M = 0.10
FALL_TILT_DEG = 45.0
#: The standing window: the last `WINDOW_S` seconds of the last steady
#: standing interval (or of the run, when it holds no steady interval).
WINDOW_S = 2.0
#: Per-tick limits (SafetyMonitor): contact excess in N, slip in m, tilt.
CONTACT_TOLERANCE_N = 1e-3
SLIP_LIMIT_M = 1e-3
TILT_LIMIT_DEG = 1.0


def _load(out, run):
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulationLog

    return (
        SimulationLog.load(out / run / "log.npz"),
        LoadScenario(out / run / "scenario.yaml"),
    )


def standing_window(log, scenario):
    """(start, stop) of the standing window (see WINDOW_S)."""
    standing = [
        (start, stop)
        for start, stop, frame in steady_windows(
            scenario.operator.keyframes, log.time[-1]
        )
        if not any(frame.pelvis_offset) and not any(frame.swing_height)
    ]
    stop = standing[-1][1] if standing else log.time[-1]
    start = max(standing[-1][0], stop - WINDOW_S) if standing else stop - WINDOW_S
    return start, stop


def squat_windows(log, scenario):
    return [
        (start, stop)
        for start, stop, frame in steady_windows(
            scenario.operator.keyframes, log.time[-1]
        )
        if frame.pelvis_offset[2] < 0.0
    ]


def table_vi_figures(logs):
    """Backpack means and spreads of every run in its standing window."""
    mean, spread = {}, {}
    for run, (log, scenario) in logs.items():
        window = standing_window(log, scenario)
        for axis in ("fz", "ty"):
            values = log.window(f"backpack_{axis}", window)
            mean[f"{run}_{axis}"] = float(np.mean(values))
            spread[f"{run}_{axis}"] = float(np.ptp(values))
    return mean, spread


def _amplification_rows(run, logs, mean, spread):
    """Sec. VI-E checks of one alpha0 = 3 run against VI-D.2 and VI-D.3."""
    log, scenario = logs[run]
    alpha0 = scenario.controller.alpha0
    ratio = {
        axis: (mean[f"{run}_{axis}"] - mean[f"vi_d2_{axis}"])
        / (mean[f"vi_d3_{axis}"] - mean[f"vi_d2_{axis}"])
        for axis in ("fz", "ty")
    }
    label = "VI-D.4" if run == "vi_d4" else f"VI-D.4 variant ({run})"
    rows = [
        (
            f"{label} Ty ratio (D4-D2)/(D3-D2)",
            f"~1/{alpha0:g}",
            ratio["ty"],
            "within 10 % of 1/alpha0",
            abs(ratio["ty"] * alpha0 - 1.0) <= 0.1,
            run,
        ),
        (
            f"{label} Fz ratio (D4-D2)/(D3-D2)",
            "(force leak in the paper)",
            ratio["fz"],
            "within 10 % of 1/alpha0",
            abs(ratio["fz"] * alpha0 - 1.0) <= 0.1,
            run,
        ),
        (
            f"{label} Fz peak-to-peak, standing window (N)",
            "steady",
            spread[f"{run}_fz"],
            "< 10 N (no oscillation)",
            spread[f"{run}_fz"] < 10.0,
            run,
        ),
    ]
    # The paper's ratio assumes only the payload is amplified; here the
    # amplification acts on the whole backpack load, VI-D.2's residual too,
    # so D4 = D3 / alpha0 and the paper's ratio is 1/alpha0 - (1 - 1/alpha0)
    # D2 / (D3 - D2). This row checks that model directly.
    total = mean[f"{run}_ty"] / mean["vi_d3_ty"]
    rows.append(
        (
            f"{label} Ty D4/D3 (the whole load amplified)",
            f"~1/{alpha0:g}",
            total,
            "within 10 % of 1/alpha0",
            abs(total * alpha0 - 1.0) <= 0.1,
            run,
        )
    )
    for k, window in enumerate(squat_windows(log, scenario)):
        ty = float(np.mean(log.window("backpack_ty", window)))
        rows.append(
            (
                f"{label} backpack Ty, squat {k + 1} (N m)",
                "10-15",
                ty,
                "in [10, 15]",
                10.0 <= ty <= 15.0,
                run,
            )
        )
    return rows


def _force_leak_rows(run_data, mean):
    """The Sec. VI-E anomaly: the payload's Fz is felt but not sensed."""
    log, scenario = run_data
    window = standing_window(log, scenario)
    sensed = float(np.mean(log.window("backpack_fz", window))) - mean["vi_d2_fz"]
    true = float(np.mean(log.window("backpack_true_fz", window))) - mean["vi_d2_fz"]
    leak = scenario.sensors.force_leak[5]
    return [
        (
            f"Force leak {leak:g} on Fz: VI-D.3 sensed Fz rise over VI-D.2 (N); "
            f"true rise {true:.1f}",
            "~0 (110 N payload)",
            sensed,
            "< 20 % of the true rise",
            abs(sensed) < 0.2 * abs(true),
            "vi_d3_force_leak",
        )
    ]


#: Runs meant to be stable at their bandwidth, in which the watchdog must
#: not trip: all but vi_d4 and vi_d4_watchdog, which run at the paper's
#: VI-D.4 bandwidth, above the simulated loop's stability limit.
NOMINAL_RUNS = tuple(r for r in RUNS if r not in ("vi_d4", "vi_d4_watchdog"))
#: The watchdog run must settle within this (from its start), s.
WATCHDOG_SETTLE_LIMIT_S = 8.0


def settle_time(log, *, window=1.0, limit=SETTLED_FZ_P2P_N):
    """Start of the first `window` after which every window's backpack Fz
    peak-to-peak stays under `limit` (inf if the run never settles)."""
    starts, p2p = log.windowed_peak_to_peak("backpack_fz", window=window)
    quiet = p2p < limit
    for k in range(len(starts)):
        if np.all(quiet[k:]):
            return float(starts[k])
    return float("inf")


def _watchdog_rows(logs):
    log, scenario = logs["vi_d4_watchdog"]
    scale = float(log["watchdog_bandwidth_scale"][-1])
    settled = settle_time(log)
    nominal_trips = sum(
        float(other["watchdog_trips"][-1])
        for run, (other, _) in logs.items()
        if run in NOMINAL_RUNS and "watchdog_trips" in other.columns
    )
    return [
        (
            f"Watchdog at lambda {scenario.controller.bandwidth:.2f} rad/s "
            f"(~1.3 x the simulated limit): settled (s), "
            f"{log['watchdog_trips'][-1]:.0f} trips to "
            f"{scale * scenario.controller.bandwidth:.2f} rad/s",
            "Sec. VII-B proposal",
            settled,
            f"<= {WATCHDOG_SETTLE_LIMIT_S:g} s (Fz p2p < {SETTLED_FZ_P2P_N:g} N/s)",
            settled <= WATCHDOG_SETTLE_LIMIT_S,
            "vi_d4_watchdog",
        ),
        (
            "Watchdog trips in the nominal runs (all but vi_d4*)",
            "none",
            nominal_trips,
            "== 0",
            nominal_trips == 0,
            "all",
        ),
    ]


def _weight_shift_rows(run, log, scenario, mean):
    windows = share_checks(log, scenario)
    errors = [w.max_share_error for w in windows]
    single = [w.unloaded_fraction for w in windows if w.unloaded_fraction is not None]
    peak = [
        w.unloaded_peak_fraction for w in windows if w.unloaded_fraction is not None
    ]
    rows = []
    if errors:
        shares = ", ".join(f"{w.operator_left_share:g}" for w in windows)
        rows.append(
            (
                "Weight shift: max |exo share - operator share|, steady stance "
                f"(left shares {shares})",
                "follows",
                max(errors),
                "<= 0.10",
                max(errors) <= 0.1,
                run,
            )
        )
    if single:
        rows.append(
            (
                "Weight shift: exo weight share the unloaded foot carries "
                f"(window mean; peak {max(peak):.3f}), single support",
                "~0",
                max(single),
                "< 0.02",
                max(single) < 0.02,
                run,
            )
        )
    rows += _single_support_load_rows(run, log, windows, mean)
    return rows


def _single_support_load_rows(run, log, windows, mean):
    """The backpack's sagittal load standing on one foot (paper Sec. VI-C:
    the exoskeleton "continued to compensate for its own gravitational
    weight"), the worst single-support window's mean, against VI-D.1's."""
    single = [w for w in windows if w.unloaded_fraction is not None]
    rows = []
    for axis, unit in (("fz", "N"), ("ty", "N m")):
        if not single or f"vi_d1_{axis}" not in mean:
            continue
        loads = [
            np.mean(log.window(f"backpack_{axis}", (w.start, w.stop))) for w in single
        ]
        worst = float(max(loads, key=abs))
        rows.append(
            (
                f"Weight shift: backpack {axis.capitalize()} ({unit}), single support",
                "~0 (own weight compensated)",
                worst,
                "abs <= 10 % of VI-D.1",
                abs(worst) <= 0.1 * abs(mean[f"vi_d1_{axis}"]),
                run,
            )
        )
    return rows


def _locomotion_rows(run, log, scenario):
    """No fall, and (walking) the planned forward progress of the hip."""
    drop = float(log["hip_z"][0] - np.min(log["hip_z"]))
    tilt = float(np.max(tilt_deg(log["hip_qx"], log["hip_qy"])))
    fell = drop > FALL_DROP_M or tilt > FALL_TILT_DEG
    rows = [
        (
            f"{run}: largest hip drop (m) / tilt {tilt:.1f} deg",
            "no fall",
            drop,
            f"drop <= {FALL_DROP_M:g} m and tilt <= {FALL_TILT_DEG:g} deg",
            not fell,
            run,
        )
    ]
    planned = max(scenario.operator.keyframes, key=lambda k: k.time).pelvis_offset[0]
    if planned > 0.0:
        progress = float(log["hip_x"][-1] - log["hip_x"][0])
        rows.append(
            (
                f"{run}: hip forward progress (m), planned {planned:g}",
                "a few steps",
                progress,
                ">= 90 % of planned",
                progress >= 0.9 * planned,
                run,
            )
        )
    return rows


def per_tick_figures(log, summary=None):
    """The SafetyMonitor's worst cases over a run (its last logged sample),
    each limit's verdict, and the run's real-time factor when known."""
    final = {name: float(log[f"monitor_{name}"][-1]) for name in MONITOR_NAMES}
    slip = max(final["slip_left_m"], final["slip_right_m"])
    figures = {
        "max_torque_over_limit": final["torque_limit_ratio"],
        "contact_excess_N": final["contact_violation_N"],
        "slip_mm": 1e3 * slip,
        "tilt_deg": final["tilt_deg"],
        "fallback_ticks": final["relaxed_ticks"] + final["hold_ticks"],
    }
    figures["passed"] = bool(
        final["torque_limit_ratio"] <= 1.0 + 1e-9
        and final["contact_violation_N"] <= CONTACT_TOLERANCE_N
        and slip < SLIP_LIMIT_M
        and final["tilt_deg"] < TILT_LIMIT_DEG
    )
    if summary is not None:
        figures["real_time_factor"] = summary["duration_s"] / summary["wall_time_s"]
    return figures


def _summary(out, run):
    path = out / run / "summary.json"
    return json.loads(path.read_text()) if path.exists() else None


def results_from_logs(out_dir):
    """Every reported number, from DIR/<run>/log.npz and scenario.yaml."""
    out = Path(out_dir)
    logs = {run: _load(out, run) for run in RUNS if (out / run / "log.npz").exists()}
    mean, spread = table_vi_figures(logs)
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
    ]
    for axis, unit, paper in (("fz", "N", "~0"), ("ty", "N m", "~0 (drop ~40)")):
        rows.append(
            (
                f"VI-D.2 backpack {axis.capitalize()} ({unit})",
                paper,
                mean[f"vi_d2_{axis}"],
                f"abs({axis.capitalize()}) <= 10 % of VI-D.1",
                abs(mean[f"vi_d2_{axis}"]) <= 0.1 * abs(mean[f"vi_d1_{axis}"]),
                "vi_d2",
            )
        )
    rows.append(
        (
            "VI-D.3 - VI-D.2 backpack Ty (N m)",
            "~30",
            mean["vi_d3_ty"] - mean["vi_d2_ty"],
            "reported",
            None,
            "vi_d3",
        )
    )
    for run in ("vi_d4", "vi_d4_shared_slow"):
        if run in logs:
            rows += _amplification_rows(run, logs, mean, spread)
    if "vi_d3_force_leak" in logs:
        rows += _force_leak_rows(logs["vi_d3_force_leak"], mean)
    if "vi_d4_watchdog" in logs:
        rows += _watchdog_rows(logs)
    for run in WEIGHT_SHIFTS:
        if run in logs:
            rows += _weight_shift_rows(run, *logs[run], mean)
    for run in LOCOMOTION:
        if run in logs:
            rows += _locomotion_rows(run, *logs[run])
    per_tick = {
        run: per_tick_figures(log, _summary(out, run)) for run, (log, _) in logs.items()
    }
    passing = sum(f["passed"] for f in per_tick.values())
    rows.append(
        (
            "Per-tick limits (torque, contact, slip, tilt): runs passing",
            "all",
            passing,
            f"== {len(per_tick)}",
            passing == len(per_tick),
            "all",
        )
    )
    return {
        "window_s": WINDOW_S,
        "means": mean,
        "peak_to_peak": spread,
        "per_tick": per_tick,
        "rows": [
            dict(quantity=q, paper=p, ours=o, criterion=c, passed=ok, scenario=s)
            for q, p, o, c, ok, s in rows
        ],
    }
