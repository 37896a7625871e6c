"""Benchmark: real-time factor of the exoskeleton plant with the operator.

Simulates the VI-D.1 scenario (zero torque, standing; SAP contact at 1 ms,
the 6-axis human spring, foot loads, sensors) and prints `name: value`
lines: the real-time factor with the standard logging, and without any
logging (the diagram alone), each the median of `--repeat` runs.
"""

import argparse
import statistics
import time

from pydrake.systems.analysis import Simulator

from exo_drake.analysis._common import print_figures
from exo_drake.diagrams.exoskeleton import LoadExoScenario, MakeExoskeletonDiagram
from exo_drake.diagrams.simulate_exo import SimulateScenario


def _rtf(fn, duration, repeat):
    rates = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        rates.append(duration / (time.perf_counter() - start))
    return statistics.median(rates)


def run(*, duration=5.0, repeat=3):
    scenario = LoadExoScenario("exo_vi_d1.yaml")
    scenario.simulation.duration = duration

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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=5.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    run(duration=args.duration, repeat=args.repeat)


if __name__ == "__main__":
    main()
