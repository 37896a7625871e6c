"""Compile the numba kernels of the control tick into their on-disk cache
(`make setup` runs it, so the first test or demo does not pay ~10 s per
process): 20 ms of the VI-D.4 variant in closed loop (the inter-foot task,
the LP's rows, the watchdog), writing nothing else."""

import time

from exo_drake.analysis._common import print_figures, program_main


def run():
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    start = time.perf_counter()
    scenario = LoadScenario(
        "vi_d4_shared_slow.yaml", data="{simulation: {duration: 0.02}}"
    )
    SimulateScenario(scenario)
    results = {"warmup_seconds": time.perf_counter() - start}
    print_figures(results)
    return results


def add_arguments(parser):
    return parser


def run_from_args(args):
    return run()


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
