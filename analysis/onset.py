"""Onset of growing oscillation in the full simulation, per amplified axis.

For a set of amplified axes (each alone, and all three), the closed loop
of a scenario (default: the VI-D.4 variant, vi_d4_shared_slow.yaml, the
watchdog off) is simulated at trial bandwidths; the backpack's Fz and Ty
peak-to-peak over successive 1 s windows after the start-up transient tell
whether the oscillation dies out. A trial oscillates when its last window
still holds more than SETTLED_FZ_P2P_N of Fz and has not fallen to half of
the largest window since (a fast-saturating limit cycle has no growth rate
to measure, so the rate alone is not the test). The onset is bracketed by
bisection between a settling and an oscillating trial. With --protocol
step a trial instead settles at 0.8 rad/s for 3 s, steps to its bandwidth
and oscillates when the Fz peak-to-peak grows from 1 s after the step (the
small-signal question the linearization answers, without the start-up
transient's large motion), or when it has already saturated into a limit
cycle (the start-up protocol's test, from 1 s after the step);
--unsampled runs the plant's outputs unsampled as the linearized diagram
has them.
Beside it: the one-DOF prediction at the task-space inertia
(exo_drake.frequency.tuning) for the same operator. Trials run through any
concurrent.futures.Executor (a process pool by default; a Dask cluster
with --scheduler), one bisection round at a time.
"""

import math

import numpy as np

from exo_drake.analysis._common import (
    SETTLED_FZ_P2P_N,
    VI_D4_VARIANT,
    add_exo_scenario_argument,
    check_output_folder,
    output_folder,
    parallel_executor,
    print_figures,
    program_main,
    run_options,
    write_json,
)
from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides
from exo_drake.frequency.exo_linearization import AXIS_SETS
from exo_drake.frequency.tuning import one_dof_predictions
from exo_drake.math.bisection import LogBracket, require_log_bracket
from exo_drake.math.validation import require_int_in_range

SETTLE_BANDWIDTH, STEP_TIME = 0.8, 3.0  # rad/s, s (the "step" protocol)
#: A step trial whose Fz peak-to-peak grows to this factor times the window
#: before the step oscillates, whatever it does after (grows_after_step):
#: a settling loop's motion does not double after the step.
GROWTH_FACTOR = 2.0


def oscillates(log, *, start=2.0, window=1.0):
    """(oscillating, rate 1/s): the verdict of the module docstring, and the
    slope of log(Fz peak-to-peak) over the windows from `start`."""
    p2p, rate = _fz_growth(log, start, window, floor=1e-9)
    verdict = bool(p2p[-1] > SETTLED_FZ_P2P_N and p2p[-1] > 0.5 * p2p.max())
    return verdict, rate


def grows_after_step(log, *, step_time, window=1.0):
    """(oscillating, rate 1/s) of a step trial, over the 1 s windows of Fz
    peak-to-peak from 1 s after the step. Oscillating: it grows (the slope
    of log peak-to-peak > 0); or it has already saturated into a limit cycle
    (the last window above SETTLED_FZ_P2P_N and not below half the largest
    since: its falling peak-to-peak reads as a negative rate); or, from the
    step on, it grew above SETTLED_FZ_P2P_N and to GROWTH_FACTOR times the
    window before the step, whatever it did next: a loop unstable about its
    equilibrium that left for another one and settled there (exo_r10
    standing at 4.5 rad/s, all three axes, grew from 19 to 289 N in 5 s,
    then fell to 5 N; exo_s8 at 12 rad/s rose from 1 to 3400 N in the
    first second and then held 700 N, under half its peak). The
    rate is that of the growth phase (the windows up to the largest) when
    it grew, else of all windows."""
    starts, p2p = log.windowed_peak_to_peak(
        "backpack_fz", start=step_time + 1.0, window=window
    )
    saturated = bool(p2p[-1] > SETTLED_FZ_P2P_N and p2p[-1] > 0.5 * p2p.max())
    _, before = log.windowed_peak_to_peak(
        "backpack_fz", start=step_time - window, window=window
    )
    peak = before[1:].max()  # the windows from the step on
    grew = bool(peak > SETTLED_FZ_P2P_N and peak >= GROWTH_FACTOR * before[0])
    largest = int(np.argmax(p2p))
    phase = slice(0, largest + 1) if grew and largest > 0 else slice(None)
    rate = _log_slope(starts[phase], p2p[phase], floor=1e-12)
    return rate > 0.0 or saturated or grew, rate


def _fz_growth(log, start, window, *, floor):
    """(Fz peak-to-peak per window from `start`, the slope of its log, 1/s)."""
    starts, p2p = log.windowed_peak_to_peak("backpack_fz", start=start, window=window)
    return p2p, _log_slope(starts, p2p, floor=floor)


def _log_slope(starts, p2p, *, floor):
    """The slope of log(peak-to-peak) over the window starts, 1/s;
    peak-to-peaks below `floor` N count as `floor`."""
    return float(np.polyfit(starts, np.log(np.maximum(p2p, floor)), 1)[0])


def trial(args):
    """(axes, bandwidth, oscillating, rate) of one simulation (picklable).

    protocol "startup": the loop starts at `bandwidth` (the module
    docstring's verdict); "step": it settles at SETTLE_BANDWIDTH for
    STEP_TIME s and then steps to `bandwidth` (the filter's equilibrium is
    the same at every bandwidth, so the step only changes the loop's
    dynamics): small-signal growth, the linearization's question."""
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    scenario_file, axes, bandwidth, duration, protocol, sampled, text = args
    stand = LoadScenario(scenario_file, data=text).operator.keyframes[0]
    controller = dict(
        amplified_axes=list(axes),
        bandwidth=float(bandwidth),
        watchdog=dict(enabled=False),
    )
    if protocol == "step":
        controller["bandwidth_steps"] = [
            [0.0, min(1.0, SETTLE_BANDWIDTH / bandwidth)],
            [STEP_TIME, 1.0],
        ]
        duration = STEP_TIME + duration
    trial_overrides = ScenarioOverrides(
        controller=controller,
        plant=dict(multibody=dict(use_sampled_output_ports=bool(sampled))),
        operator=dict(keyframes=[stand]),  # stand still
        simulation=dict(duration=float(duration), meshcat_replay=False),
    )
    log, _ = SimulateScenario(LoadScenario(scenario_file, data=[text, trial_overrides]))
    if protocol == "step":
        return axes, float(bandwidth), *grows_after_step(log, step_time=STEP_TIME)
    return axes, float(bandwidth), *oscillates(log)


def onsets(
    scenario_file,
    axis_sets,
    *,
    low,
    high,
    rounds,
    duration,
    executor,
    protocol="startup",
    sampled=True,
    scenario_text=None,
):
    """{axes: (settling bandwidth, oscillating bandwidth, trials)} by
    bisection in log bandwidth (exo_drake.math.bisection.LogBracket, the
    steps of bisect_log), `rounds` trials per set, each round's trials of
    every set run together through `executor`; a set that settles at `high`
    reports (high, inf), one that oscillates at `low` reports (0, low)."""
    require_log_bracket(low, high)
    rounds = require_int_in_range("rounds", rounds, low=0, high=math.inf)
    brackets = {axes: LogBracket(low, high) for axes in axis_sets}
    history = {axes: [] for axes in axis_sets}
    options = (duration, protocol, sampled, scenario_text)
    first = [(scenario_file, a, b, *options) for a in axis_sets for b in (low, high)]
    for axes, bandwidth, verdict, rate in executor.map(trial, first):
        history[axes].append((bandwidth, verdict, rate))
    live = [
        a for a in axis_sets if _grows(history[a], high) and not _grows(history[a], low)
    ]
    for _ in range(rounds):
        # One bisect_log step of every live bracket, its trials run together.
        jobs = [
            (scenario_file, a, brackets[a].midpoint(), *options)
            for a in live
            if brackets[a].splittable()
        ]
        for axes, bandwidth, verdict, rate in executor.map(trial, jobs):
            history[axes].append((bandwidth, verdict, rate))
            brackets[axes].update(bandwidth, below=not verdict)
    out = {}
    for axes in axis_sets:
        lo, hi = brackets[axes].low, brackets[axes].high
        if axes not in live and _grows(history[axes], low):
            lo, hi = 0.0, low  # oscillates already at the low end
        elif axes not in live:
            lo, hi = high, math.inf  # settles over the whole range
        out[axes] = (lo, hi, sorted(history[axes]))
    return out


def _grows(history, bandwidth):
    return any(b == bandwidth and verdict for b, verdict, _ in history)


def run(
    *,
    scenario_file=VI_D4_VARIANT,
    low=1.0,
    high=8.0,
    rounds=4,
    duration=8.0,
    protocol="startup",
    sampled=True,
    out_dir="out/onset",
    scheduler=None,
    scenario_text=None,
):
    check_output_folder(out_dir)  # before the trials, not after
    with parallel_executor(scheduler) as executor:
        found = onsets(
            scenario_file,
            AXIS_SETS,
            low=low,
            high=high,
            rounds=rounds,
            duration=duration,
            executor=executor,
            protocol=protocol,
            sampled=sampled,
            scenario_text=scenario_text,
        )
    theory = one_dof_predictions(LoadScenario(scenario_file, data=scenario_text))
    figures = {}
    for axes, (lo, hi, _) in found.items():
        name = "_".join(axes)
        figures[f"simulated_onset_{name}_low"] = lo
        figures[f"simulated_onset_{name}_high"] = hi
    for axis, bandwidth in theory.items():
        figures[f"one_dof_lambda_max_{axis}"] = bandwidth
    print_figures(figures)
    with output_folder(out_dir) as out:  # complete or absent
        write_json(
            {
                "figures": figures,
                "trials": {"_".join(a): h for a, (_, _, h) in found.items()},
            },
            out / "onset.json",
        )
    return found, theory


def add_arguments(parser):
    """The command-line options (`exo-drake onset` takes the same)."""
    add_exo_scenario_argument(parser)
    parser.add_argument("--low", type=float, default=1.0, help="rad/s")
    parser.add_argument("--high", type=float, default=8.0, help="rad/s")
    parser.add_argument(
        "--rounds", type=int, default=4, help="bisection trials per axis set"
    )
    parser.add_argument("--duration", type=float, default=8.0, help="s per trial")
    parser.add_argument(
        "--protocol",
        choices=("startup", "step"),
        default="startup",
        help="start at the trial bandwidth, or settle and step to it",
    )
    parser.add_argument(
        "--unsampled",
        dest="sampled",
        action="store_false",
        help="the plant's outputs unsampled (as the linearization has them)",
    )
    parser.add_argument("--scheduler", help="Dask scheduler address (else local)")
    parser.add_argument(
        "--out", dest="out_dir", default="out/onset", help="output directory"
    )
    return parser


def run_from_args(args):
    return run(**run_options(args))


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
