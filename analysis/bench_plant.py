"""Benchmark: real-time factors of the exoskeleton diagrams.

`run` simulates the VI-D.1 scenario (zero torque, standing; SAP contact at
1 ms, the 6-axis human spring, foot loads, sensors) and prints the
real-time factor with the standard logging and without any logging (the
diagram alone). `run_closed_loop` does the same, without logging, for the
closed loop at the 1 kHz control rate (amplification filter, inter-foot
task, Shared-Body Controller LP) in the standing (VI-D.2), squat (VI-D.4
variant, from its squat) and weight-shift scenarios, and prints each and
`closed_loop_rtf`, the smallest. Each figure is the median of `repeat`
runs; simulated time excludes building the diagram.
"""

import statistics
import time

from pydrake.systems.analysis import Simulator

from exo_drake.analysis._common import print_figures, program_main
from exo_drake.diagrams.exoskeleton import MakeExoskeletonDiagram
from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides
from exo_drake.diagrams.simulate_exo import SimulateScenario


def _rtf(fn, duration, repeat):
    rates = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        rates.append(duration / (time.perf_counter() - start))
    return statistics.median(rates)


def run(*, duration=5.0, repeat=3):
    scenario = LoadScenario(
        "vi_d1.yaml", data=ScenarioOverrides(simulation=dict(duration=float(duration)))
    )

    def bare():
        exo = MakeExoskeletonDiagram(scenario)
        Simulator(exo.diagram, exo.create_context()).AdvanceTo(duration)

    results = {
        "plant_operator_rtf": _rtf(bare, duration, repeat),
        "plant_operator_logged_rtf": _rtf(
            lambda: SimulateScenario(scenario), duration, repeat
        ),
        "simulated_seconds": duration,
    }
    print_figures(results)
    return results


#: Closed-loop scenario -> the start time of its benchmarked interval, s.
CLOSED_LOOP = {
    "vi_d2.yaml": 0.0,
    "vi_d4_shared_slow.yaml": 6.0,
    "weight_shift_fast.yaml": 2.5,
}


def _advance_rtf(scenario_file, start, duration, repeat):
    scenario = LoadScenario(scenario_file)
    exo = MakeExoskeletonDiagram(scenario)
    rates = []
    for _ in range(repeat):
        simulator = Simulator(exo.diagram, exo.create_context())
        simulator.AdvanceTo(start)
        begin = time.perf_counter()
        simulator.AdvanceTo(start + duration)
        rates.append(duration / (time.perf_counter() - begin))
    return statistics.median(rates)


def run_closed_loop(*, duration=2.0, repeat=3):
    results = {}
    for scenario_file, start in CLOSED_LOOP.items():
        name = scenario_file.removeprefix("exo_").removesuffix(".yaml")
        results[f"closed_loop_rtf_{name}"] = _advance_rtf(
            scenario_file, start, duration, repeat
        )
    results = {"closed_loop_rtf": min(results.values())} | results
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
