"""Benchmark: real-time factors of the exoskeleton diagrams.

`run` simulates the VI-D.1 scenario (zero torque, standing; SAP contact at
1 ms, the 6-axis human spring, foot loads, sensors) and prints the
real-time factor of the plant with the operator and its sensors read every
control period (`plant_operator_rtf`: MakeSampledPlantDiagram, the
controller's readings held as it would take them), of the diagram whose
outputs nobody reads (`plant_operator_unread_rtf`: Drake then computes no
sensor) and with the standard logging. `run_closed_loop` times, without
logging, every installed closed-loop scenario (the 1 kHz controller:
amplification filter, watchdog, inter-foot task, Shared-Body Controller
LP) over one second of its run, beside its machine's plant with the
operator and sensors alone (each machine's zero-torque standing scenario,
sensors read), the two alternating run by run, and prints each
`closed_loop_rtf_<scenario>`, the plant's `plant_operator_rtf_beside_<scenario>`
and `closed_loop_over_plant_<scenario>` = the median of the ratios of
adjacent runs, and the smallest of each. Each figure is the median of
`repeat` runs (5 for the closed loops); simulated time excludes
building the diagram.
"""

import statistics
import time
from pathlib import Path

from pydrake.systems.analysis import Simulator

from exo_drake.analysis._common import print_figures, program_main
from exo_drake.diagrams.exo_station import MakeExoStation
from exo_drake.diagrams.sampled_plant import MakeSampledPlantDiagram
from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides
from exo_drake.diagrams.simulate_exo import SimulateScenario


def _rtf(fn, duration, repeat):
    rates = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        rates.append(duration / (time.perf_counter() - start))
    return statistics.median(rates)


#: Each machine's zero-torque standing scenario: the plant with the
#: operator and sensors, no controller (plant_operator_rtf).
PLANT_ONLY = {
    "exo_p5": "vi_d1.yaml",
    "exo_s8": "exo_s8_d1.yaml",
    "exo_r10": "exo_r10_d1.yaml",
}


def _machine(scenario):
    return Path(scenario.plant.exoskeleton).stem


def _timed_run(built, duration, start=0.0):
    """The real-time factor of one run of what was built (an object with
    `diagram` and `create_context()`) for `duration` s after `start` s
    (untimed), from its initial context."""
    simulator = Simulator(built.diagram, built.create_context())
    if start > 0.0:
        simulator.AdvanceTo(start)
    begin = time.perf_counter()
    simulator.AdvanceTo(start + duration)
    return duration / (time.perf_counter() - begin)


def _built_rtf(make, scenario, duration, repeat, start=0.0):
    """The median real-time factor of `repeat` runs of what `make(scenario)`
    builds (building excluded; see _timed_run)."""
    built = make(scenario)
    return statistics.median(_timed_run(built, duration, start) for _ in range(repeat))


def _paired_rtf(closed_loop, plant, duration, repeat, start):
    """(closed-loop rtf, plant rtf, their ratio): medians of `repeat` runs of
    each, the two alternating (plant, closed loop, plant, ...), and the
    median of each adjacent pair's ratio, so that a drift of the machine's
    speed during the benchmark (this shared machine's speed drifts by 10-20 %
    within minutes) reaches both figures of a ratio alike."""
    closed, alone = [], []
    for _ in range(repeat):
        alone.append(_timed_run(plant, duration))
        closed.append(_timed_run(closed_loop, duration, start))
    ratios = [c / a for c, a in zip(closed, alone, strict=True)]
    return (
        statistics.median(closed),
        statistics.median(alone),
        statistics.median(ratios),
    )


def _bare_rtf(scenario, duration, repeat):
    """The diagram alone: no output is read, so no sensor is computed."""
    return _built_rtf(MakeExoStation, scenario, duration, repeat)


def _sampled_rtf(scenario, duration, repeat):
    """The plant with the operator and its sensors read every control
    period, as the controller reads them (MakeSampledPlantDiagram)."""
    return _built_rtf(MakeSampledPlantDiagram, scenario, duration, repeat)


def run(*, duration=5.0, repeat=3):
    scenario = LoadScenario(
        "vi_d1.yaml", data=ScenarioOverrides(simulation=dict(duration=float(duration)))
    )
    results = {
        "plant_operator_rtf": _sampled_rtf(scenario, duration, repeat),
        "plant_operator_unread_rtf": _bare_rtf(scenario, duration, repeat),
        "plant_operator_logged_rtf": _rtf(
            lambda: SimulateScenario(scenario), duration, repeat
        ),
        "simulated_seconds": duration,
    }
    print_figures(results)
    return results


#: Where a closed-loop scenario's benchmarked interval starts, s (others:
#: DEFAULT_START): inside its amplified or moving phase.
STARTS = {"vi_d4_shared_slow.yaml": 6.0, "weight_shift_fast.yaml": 2.5}
DEFAULT_START = 0.5


def closed_loop_scenarios():
    """{file name: ExoScenario} of every installed scenario that runs the
    Shared-Body Controller (the testbed's files are another schema)."""
    from exo_drake.diagrams import installed_scenarios

    found = {}
    for path in installed_scenarios():
        if path.name.startswith("testbed"):
            continue
        scenario = LoadScenario(path.name)
        if scenario.controller.enabled:
            found[path.name] = scenario
    return found


def run_closed_loop(*, duration=1.0, repeat=5):
    """closed_loop_rtf per closed-loop scenario and, beside it, its
    machine's plant_operator_rtf, their runs alternating (_paired_rtf: the
    ratio holds across machines and through a drift of this one's speed);
    closed_loop_over_plant per scenario; the smallest of each."""
    plant_only = {
        machine: LoadScenario(
            name, data=ScenarioOverrides(simulation=dict(duration=2.0))
        )
        for machine, name in PLANT_ONLY.items()
    }
    sampled = {m: MakeSampledPlantDiagram(s) for m, s in plant_only.items()}
    unread = {m: _bare_rtf(s, 2.0, repeat) for m, s in plant_only.items()}
    results = {f"plant_operator_unread_rtf_{m}": rtf for m, rtf in unread.items()}
    rtf, plant, over, over_unread, machines = {}, {}, {}, {}, {}
    for name, scenario in closed_loop_scenarios().items():
        key = name.removesuffix(".yaml")
        machine = machines[key] = _machine(scenario)
        start = STARTS.get(name, DEFAULT_START)
        rtf[key], plant[key], over[key] = _paired_rtf(
            MakeExoStation(scenario), sampled[machine], duration, repeat, start
        )
        over_unread[key] = rtf[key] / unread[machine]
    for machine in PLANT_ONLY:  # over the runs beside its scenarios
        beside = [plant[k] for k in rtf if machines[k] == machine]
        results[f"plant_operator_rtf_{machine}"] = statistics.median(beside)
    results["closed_loop_rtf"] = min(rtf.values())
    results["closed_loop_over_plant"] = min(over.values())
    # Against the diagram whose sensors nobody reads (the figure before the
    # baseline read them; for comparison with earlier notes).
    results["closed_loop_over_unread_plant"] = min(over_unread.values())
    for key in rtf:
        results[f"closed_loop_rtf_{key}"] = rtf[key]
        results[f"plant_operator_rtf_beside_{key}"] = plant[key]
        results[f"closed_loop_over_plant_{key}"] = over[key]
    results["closed_loop_simulated_seconds"] = duration
    print_figures(results)
    return results


def add_arguments(parser):
    """The command-line options."""
    parser.add_argument(
        "--duration", type=float, default=5.0, help="simulated time of `run`, s"
    )
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure")
    return parser


def run_from_args(args):
    """`run`, then `run_closed_loop` (its default duration)."""
    results = run(duration=args.duration, repeat=args.repeat)
    return results | run_closed_loop(repeat=args.repeat)


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
