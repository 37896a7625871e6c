"""Shared plumbing of the programs: executors, saving, printing and common
command-line options."""

import argparse
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path

#: A 1 s window is still oscillating while its Fz peak-to-peak exceeds this, N
#: (the watchdog's settling verdict and the simulated onset's).
SETTLED_FZ_P2P_N = 10.0


@contextmanager
def parallel_executor(scheduler=None):
    """A concurrent.futures executor for a program's jobs: a Dask cluster's
    (`Client(scheduler).get_executor()`) for a scheduler address, else a
    local process pool; closed on exit."""
    if scheduler is None:
        with ProcessPoolExecutor() as pool:
            yield pool
        return
    from dask.distributed import Client

    with Client(scheduler) as client:
        yield client.get_executor()


def save_figure(fig, out_dir, filename, dpi=110):
    """Writes `fig` to out_dir/filename (creating out_dir); returns the path."""
    import matplotlib.pyplot as plt

    path = Path(out_dir) / filename
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def print_figures(results):
    """Prints a benchmark's figures as `name: value` lines."""
    for name, value in results.items():
        print(f"{name}: {value:.3f}")


def write_json(data, path):
    """Writes a dict (or dataclass) as indented JSON, if `path` is given."""
    import json
    from dataclasses import asdict, is_dataclass

    if path:
        with open(path, "w") as f:
            json.dump(asdict(data) if is_dataclass(data) else data, f, indent=2)


def add_scenario_text_argument(parser):
    """--scenario-text: YAML merged onto the scenario (LoadScenario's data)."""
    parser.add_argument(
        "--scenario-text",
        dest="scenario_text",
        help="YAML merged onto the scenario, e.g. '{controller: {bandwidth: 2.0}}'",
    )
    return parser


def add_testbed_scenario_argument(parser):
    """--scenario, --scenario-text: the one-DOF testbed scenario of the
    Fig. 2-3 programs."""
    parser.add_argument(
        "--scenario", help="testbed scenario YAML (default: the installed one)"
    )
    return add_scenario_text_argument(parser)


def add_figure_arguments(parser):
    """`--scenario FILE --out DIR`: the options of a figure program."""
    add_testbed_scenario_argument(parser)
    parser.add_argument("--out", default="out", help="output directory")
    return parser


def program_main(description, add_arguments, run_from_args, argv=None):
    """A program's `python -m` entry: its options (add_arguments, the same
    that `exo-drake` builds its subcommand from), parsed, then run."""
    parser = add_arguments(argparse.ArgumentParser(description=description))
    return run_from_args(parser.parse_args(argv))


def run_options(args):
    """Parsed options as the keyword arguments of a program's run(), for
    programs whose option destinations are run()'s parameter names."""
    return {k: v for k, v in vars(args).items() if k != "command"}
