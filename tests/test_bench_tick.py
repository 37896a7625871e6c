"""exo-drake bench --suite tick: each block's cost per tick, timed inside
the running closed loop."""

import numpy as np
import pytest

from exo_drake.analysis.bench import tick as bench_tick


@pytest.mark.slow
def test_every_block_is_timed_and_the_parts_add_up():
    costs = bench_tick.tick_costs("vi_d4_shared_slow.yaml", start=0.1, duration=0.05)
    for block in (
        "AmplificationFilter",
        "InterFootTask",
        "SharedBodyController",
        "sbc_lp_update",
        "sbc_lp_solve",
        "HumanSpring",
        "SafetyMonitor",
    ):
        assert block in costs and np.all(costs[block] > 0.0), block
    assert costs["total"].size == 50  # one simulator step per 1 ms tick
    # Exclusive times: the blocks and the rest make each step's wall time.
    parts = sum(v for k, v in costs.items() if k != "total")
    np.testing.assert_allclose(parts, costs["total"], rtol=1e-9)
    assert np.all(costs["plant_and_drake"] > 0.0)
    figures, table = bench_tick.figures_from_costs(costs)
    controller = sum(costs[b] for b in bench_tick.CONTROLLER_BLOCKS if b in costs)
    np.testing.assert_allclose(
        figures["controller_tick_median_ms"], 1e3 * np.median(controller)
    )
    assert 0.0 < figures["controller_over_plant"] < np.inf
    assert set(table) == set(costs)


def test_timing_wrappers_are_removed_afterwards():
    from exo_drake.control.sbc.lp import SharedBodyLP
    from exo_drake.human.stiffness import HumanSpring

    before = (SharedBodyLP.solve, HumanSpring.__dict__.get("_CalcDiscreteStateUpdate"))
    with bench_tick.timed_blocks([HumanSpring], bench_tick._Timer()):
        assert SharedBodyLP.solve is not before[0]
        assert "_CalcDiscreteStateUpdate" in HumanSpring.__dict__
    assert SharedBodyLP.solve is before[0]
    assert HumanSpring.__dict__.get("_CalcDiscreteStateUpdate") is before[1]


def test_lexicographic_figures_are_ratios_of_the_two_runs_medians():
    ones = np.ones(5)
    weighted = {"InterFootTask": 100e-6 * ones, "sbc_lp_solve": 100e-6 * ones}
    strict = {"InterFootTask": 100e-6 * ones, "sbc_lp_solve": 400e-6 * ones}
    strict["sbc_lp_update"] = 50e-6 * ones
    figures = bench_tick.lexicographic_figures(weighted, strict)
    np.testing.assert_allclose(
        figures["lexicographic_controller_tick_median_ms"], 0.55, rtol=1e-12
    )
    np.testing.assert_allclose(
        figures["lexicographic_controller_over_weighted"], 550 / 200, rtol=1e-12
    )
    np.testing.assert_allclose(
        figures["lexicographic_lp_tick_over_weighted"], 450 / 100, rtol=1e-12
    )


def test_the_bench_command_chooses_the_tick_suites_scenario():
    """`bench --suite tick` times the closed-loop scenario it is given (the
    machine's own), apart from the testbed's --scenario."""
    from exo_drake.analysis import cli

    args = cli.build_parser().parse_args(
        ["bench", "--suite", "tick", "--tick-scenario", "exo_r10_d4.yaml"]
    )
    assert args.tick_scenario == "exo_r10_d4.yaml" and args.tick_start == 6.0
    assert args.scenario != args.tick_scenario
