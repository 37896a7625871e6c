"""Benchmark: one linearization of the simulated exoskeleton loop plus its
margin check.

Settles the VI-D.4 variant standing (alpha0 3, payload, all three sagittal
axes amplified; the settle is a simulation and is timed apart as settle_s),
then times, `repeat` times, one ExoLoopLinearizer.linearize_directly
(central differences of the whole 1 kHz diagram step) followed by the
human phase margin of every amplified axis against the scenario's
operator: `linearize_margin_s` is the median. Beside it, the same at a
bandwidth of its own each time from the loop differenced once
(`linearize`: the filter's rows changed, `rebandwidth_margin_s`, and
`rebandwidth_speedup`, the ratio), and one whole max_stable_bandwidth
search (`bandwidth_search_s`). Also printed: each half, the number of
states, and the margins themselves (a check that the timed work is real).
"""

import statistics
import time

from exo_drake.analysis._common import print_figures
from exo_drake.diagrams.exo_station import MakeExoLoopLinearizer
from exo_drake.frequency.exo_linearization import LINEARIZED_AXES


def run(*, scenario_file="vi_d4_shared_slow.yaml", repeat=5):
    start = time.perf_counter()
    linearizer = MakeExoLoopLinearizer(scenario_file)
    settle = time.perf_counter() - start
    bandwidth = linearizer.nominal_bandwidth
    totals, linearize, margins = [], [], None
    for _ in range(repeat):
        start = time.perf_counter()
        lin = linearizer.linearize_directly(bandwidth)
        middle = time.perf_counter()
        margins = {axis: lin.margin(axis) for axis in LINEARIZED_AXES}
        end = time.perf_counter()
        totals.append(end - start)
        linearize.append(middle - start)
    linearizer.linearize(bandwidth)  # the one differencing, untimed
    rebandwidth = []
    for k in range(repeat):  # a new bandwidth each time
        start = time.perf_counter()
        lin_k = linearizer.linearize(bandwidth * (0.9 + 0.02 * k))
        for axis in LINEARIZED_AXES:
            lin_k.margin(axis)
        rebandwidth.append(time.perf_counter() - start)
    start = time.perf_counter()
    linearizer.max_stable_bandwidth()
    search = time.perf_counter() - start
    results = {
        "linearize_margin_s": statistics.median(totals),
        "linearize_s": statistics.median(linearize),
        "margin_check_s": statistics.median(totals) - statistics.median(linearize),
        "rebandwidth_margin_s": statistics.median(rebandwidth),
        "rebandwidth_speedup": statistics.median(totals)
        / statistics.median(rebandwidth),
        "bandwidth_search_s": search,
        "linearized_states": lin.loop.nstates,
        "settle_s": settle,
        **{f"margin_deg_{a}": m.margin_deg for a, m in margins.items()},
    }
    print_figures(results)
    return results
