"""Benchmark: linearizing the testbed and computing the human phase margin.

Prints, as `name: value` lines, the median wall time over `--repeat`
runs of each step: building the open-loop testbed diagram, linearizing it,
the human phase margin, the three together, and one max_stable_bandwidth
search (diagram-based and analytic, side by side).
"""

import statistics
import time

from exo_drake.analysis._common import (
    add_testbed_scenario_argument,
    print_figures,
    program_main,
)
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.testbed_1dof import (
    MakeTestbedDiagram,
    TestbedCompliance,
    TestbedScenario,
)
from exo_drake.frequency.margins import (
    human_phase_margin,
    human_side_compliance,
    max_stable_bandwidth,
)


def _median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run(*, scenario_file=None, repeat=20):
    scenario = LoadScenario(scenario_file, schema=TestbedScenario)
    human = scenario.exact_human()
    realized = scenario.realized_human()
    testbed = MakeTestbedDiagram(
        scenario, open_human_loop=True, human_stiffness=realized
    )
    compliance = human_side_compliance(testbed.diagram, testbed.create_context())

    def build():
        MakeTestbedDiagram(scenario, open_human_loop=True, human_stiffness=realized)

    def linearize():
        human_side_compliance(testbed.diagram, testbed.create_context())

    def margin():
        human_phase_margin(compliance, human)

    def all_three():
        t = MakeTestbedDiagram(scenario, open_human_loop=True, human_stiffness=realized)
        human_phase_margin(human_side_compliance(t.diagram, t.create_context()), human)

    results = {
        "build_diagram_ms": 1e3 * _median_time(build, repeat),
        "linearize_ms": 1e3 * _median_time(linearize, repeat),
        "human_phase_margin_ms": 1e3 * _median_time(margin, repeat),
        "linearize_plus_margin_ms": 1e3 * _median_time(all_three, repeat),
        "max_stable_bandwidth_diagram_s": _median_time(
            lambda: max_stable_bandwidth(TestbedCompliance(scenario), human), 1
        ),
        "max_stable_bandwidth_analytic_s": _median_time(
            lambda: max_stable_bandwidth(scenario.one_dof_compliance(), human), 1
        ),
    }
    print_figures(results)
    return results


def add_arguments(parser):
    """The command-line options."""
    add_testbed_scenario_argument(parser)
    parser.add_argument(
        "--repeat", type=int, default=20, help="repeats of each timing (median)"
    )
    return parser


def run_from_args(args):
    return run(scenario_file=args.scenario, repeat=args.repeat)


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
