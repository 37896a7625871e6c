"""Human phase margin and bandwidth limit of the one-DOF testbed.

Linearizes the scenario's open-loop testbed diagram (the human-side
compliance C_H, Definition 1), computes the human phase margin
(Definition 2) against the exact complex-stiffness human, and finds the
largest stable amplification bandwidth (from the diagram and, as a check,
from the analytic eqs. 7-9 with the exact delay).
"""

import time
from dataclasses import dataclass

from exo_drake.analysis._common import (
    add_testbed_scenario_argument,
    program_main,
    write_json,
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


@dataclass(frozen=True)
class MarginReport:
    bandwidth_rad_s: float
    human_phase_margin_deg: float
    crossover_rad_s: float
    max_stable_bandwidth_rad_s: float  # from the linearized diagram
    max_stable_bandwidth_analytic_rad_s: float  # eqs. 7-9, exact delay
    crossover_at_limit_rad_s: float
    target_margin_deg: float
    recommended_bandwidth_rad_s: float  # margin >= target
    linearize_and_margin_s: float  # one linearization + one margin


def compute_margin_report(scenario, *, target_margin_deg=10.0):
    human = scenario.exact_human()
    start = time.perf_counter()
    testbed = MakeTestbedDiagram(scenario, open_human_loop=True)
    margin = human_phase_margin(
        human_side_compliance(testbed.diagram, testbed.create_context()), human
    )
    elapsed = time.perf_counter() - start
    limit = max_stable_bandwidth(TestbedCompliance(scenario), human)
    analytic = max_stable_bandwidth(scenario.one_dof_compliance(), human)
    recommended = max_stable_bandwidth(
        TestbedCompliance(scenario), human, target_margin_deg=target_margin_deg
    )
    return MarginReport(
        scenario.amplification.bandwidth,
        margin.margin_deg,
        margin.crossover_rad_s,
        limit.bandwidth,
        analytic.bandwidth,
        limit.margin.crossover_rad_s,
        target_margin_deg,
        recommended.bandwidth,
        elapsed,
    )


def format_report(report):
    r = report
    return "\n".join(
        [
            f"amplification bandwidth        {r.bandwidth_rad_s:10.4f} rad/s",
            f"human phase margin             {r.human_phase_margin_deg:10.4f} deg",
            f"human crossover frequency      {r.crossover_rad_s:10.4f} rad/s",
            "max stable bandwidth (diagram) "
            f"{r.max_stable_bandwidth_rad_s:10.4f} rad/s",
            f"max stable bandwidth (eqs 7-9) "
            f"{r.max_stable_bandwidth_analytic_rad_s:10.4f} rad/s",
            f"crossover at the limit         {r.crossover_at_limit_rad_s:10.4f} rad/s",
            f"bandwidth for {r.target_margin_deg:g} deg margin     "
            f"{r.recommended_bandwidth_rad_s:10.4f} rad/s",
            f"linearization + margin         {1e3 * r.linearize_and_margin_s:10.2f} ms",
        ]
    )


def run(
    *, scenario_file=None, target_margin_deg=10.0, json_out=None, scenario_text=None
):
    report = compute_margin_report(
        LoadScenario(scenario_file, data=scenario_text, schema=TestbedScenario),
        target_margin_deg=target_margin_deg,
    )
    print(format_report(report))
    write_json(report, json_out)
    return report


def add_arguments(parser):
    """The command-line options (`exo-drake margins` takes the same)."""
    add_testbed_scenario_argument(parser)
    parser.add_argument(
        "--target-margin",
        type=float,
        default=10.0,
        help="human phase margin of the recommended bandwidth, degrees (at most "
        "|phase lag|)",
    )
    parser.add_argument("--json", help="also write the report as JSON here")
    return parser


def run_from_args(args):
    return run(
        scenario_file=args.scenario,
        scenario_text=args.scenario_text,
        target_margin_deg=args.target_margin,
        json_out=args.json,
    )


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
