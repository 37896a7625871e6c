"""Benchmark: one linearization of the simulated exoskeleton loop plus its
margin check.

Settles the VI-D.4 variant standing (alpha0 3, payload, all three sagittal
axes amplified; the settle is a simulation and is timed apart as settle_s),
then times, `repeat` times, one ExoLoopLinearizer.linearize (central
differences of the whole 1 kHz diagram step) followed by the human phase
margin of every amplified axis against the scenario's operator:
`linearize_margin_s` is the median. Also printed: each half, the number of
states, and the margins themselves (a check that the timed work is real).
"""

import statistics
import time

from exo_drake.analysis._common import print_figures
from exo_drake.diagrams.exoskeleton import MakeExoLoopLinearizer
from exo_drake.frequency.exo_linearization import LINEARIZED_AXES


def run(*, scenario_file="vi_d4_shared_slow.yaml", repeat=5):
    from exo_drake.diagrams.scenario import LoadScenario

    scenario = LoadScenario(scenario_file)
    start = time.perf_counter()
    linearizer = MakeExoLoopLinearizer(scenario_file)
    settle = time.perf_counter() - start
    bandwidth = scenario.controller.bandwidth
    totals, linearize, margins = [], [], None
    for _ in range(repeat):
        start = time.perf_counter()
        lin = linearizer.linearize(bandwidth)
        middle = time.perf_counter()
        margins = {axis: lin.margin(axis) for axis in LINEARIZED_AXES}
        end = time.perf_counter()
        totals.append(end - start)
        linearize.append(middle - start)
    results = {
        "linearize_margin_s": statistics.median(totals),
        "linearize_s": statistics.median(linearize),
        "margin_check_s": statistics.median(totals) - statistics.median(linearize),
        "linearized_states": lin.loop.nstates,
        "settle_s": settle,
        **{f"margin_deg_{a}": m.margin_deg for a, m in margins.items()},
    }
    print_figures(results)
    return results
