"""exo-drake: design and check strength-amplification controllers.

Each subcommand runs one program of exo_drake.analysis with the options that
`python -m exo_drake.analysis.<module>` takes (both parsers are built by the
module's add_arguments), or one of the composite commands figures, demo and
bench, which run several programs in turn. `exo-drake COMMAND --help` lists
a command's options.
"""

import argparse
import io
import os
import sys
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from contextlib import redirect_stdout
from dataclasses import dataclass
from pathlib import Path

from exo_drake.analysis import (
    check_model,
    contact_comparison,
    faults,
    frequency_response,
    linearize,
    machine_runs,
    onset,
    scenarios,
    sensitivity,
    simulate,
    tune,
    warmup,
)
from exo_drake.analysis._common import (
    add_figure_arguments,
    add_testbed_scenario_argument,
    shared_pool,
    single_threaded_blas,
)
from exo_drake.analysis.bench import linearize as bench_linearize
from exo_drake.analysis.bench import margins as bench_margins
from exo_drake.analysis.bench import plant as bench_plant
from exo_drake.analysis.bench import sbc as bench_sbc
from exo_drake.analysis.bench import tick as bench_tick
from exo_drake.analysis.paper import (
    fig2_shaping,
    fig3_tuning,
    interfoot,
    margins,
    reproduce,
)
from exo_drake.analysis.quality import fuzz, mutation
from exo_drake.diagrams.linearized_limits import BandwidthWarning


@dataclass(frozen=True)
class Composite:
    """A command made of several programs, defined here: its description,
    options and runner. `same_options_as`: the programs it hands its parsed
    options to, which take the same options."""

    description: str
    add_arguments: Callable
    run_from_args: Callable
    same_options_as: tuple = ()


def _run_figures(args):
    for module in (fig2_shaping, fig3_tuning):
        module.run_from_args(args)


def _add_demo_arguments(parser):
    add_testbed_scenario_argument(parser)
    parser.add_argument("--out", default="out", help="output directory")
    return parser


def _printed(program, *args):
    """What `program(*args)` prints, captured (for a program run in another
    process, shown later)."""
    printed = io.StringIO()
    with redirect_stdout(printed):
        program(*args)
    return printed.getvalue()


def _early_programs(args):
    """The demo's one-process programs (margins, Figs. 2-3, the inter-foot
    report: ~13 s)."""
    out = Path(args.out)
    margins.run(
        scenario_file=args.scenario,
        scenario_text=args.scenario_text,
        json_out=str(out / "margins.json"),
    )
    _run_figures(args)
    interfoot.run(json_out=str(out / "interfoot.json"))


def _in_the_background():
    """The second machine's process (and the pool it opens): single-threaded
    BLAS, and a lower priority, so it takes a core when reproduce's
    programs leave one idle (their own steps: results, reports, figures)
    rather than slowing them."""
    os.nice(10)
    single_threaded_blas()


def _second_machine(out):
    """machine_runs (exo_s8) into OUT/machine."""
    machine_runs.run(out_dir=Path(out) / "machine")


def _run_demo(args):
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # The second machine's programs in a process of their own (with its own
    # pool, at a lower priority) beside reproduce's: whenever reproduce runs
    # a step of its own (results, reports, figures) the other's jobs keep the
    # cores busy. And the one-process programs on a worker of reproduce's
    # pool, beside its first runs.
    with (
        ProcessPoolExecutor(1, initializer=_in_the_background) as second,
        shared_pool() as pool,
    ):
        machine = second.submit(_printed, _second_machine, out)
        early = pool.submit(_printed, _early_programs, args)
        reproduce.run(out_dir=out / "reproduce")
        print(early.result(), end="")
        print(machine.result(), end="")


BENCH_SUITES = (
    "all",
    "margins",
    "plant",
    "sbc",
    "closed_loop",
    "linearize",
    "tick",
)


def _add_bench_arguments(parser):
    add_testbed_scenario_argument(parser)
    parser.add_argument(
        "--repeat", type=int, default=20, help="repeats of the margin timing"
    )
    parser.add_argument("--suite", choices=BENCH_SUITES, default="all")
    parser.add_argument(
        "--tick-scenario",
        default="vi_d4_shared_slow.yaml",
        help="the closed-loop scenario the tick suite times (--scenario is the "
        "testbed's, for the margins suite)",
    )
    parser.add_argument(
        "--tick-start",
        type=float,
        default=6.0,
        help="s simulated before the tick suite times",
    )
    return parser


def _run_bench(args):
    def chosen(suite):
        return args.suite in ("all", suite)

    if chosen("margins"):
        bench_margins.run(scenario_file=args.scenario, repeat=args.repeat)
    if chosen("plant"):
        bench_plant.run()
    if chosen("closed_loop"):
        bench_plant.run_closed_loop()
    if chosen("sbc"):
        bench_sbc.run()
    if chosen("linearize"):
        bench_linearize.run()
    if chosen("tick"):
        bench_tick.run(scenario_file=args.tick_scenario, start=args.tick_start)


FIGURES = Composite(
    "Paper Fig. 2 (panels H-K) and Fig. 3 of the one-DOF testbed as PNG files "
    "(fig2_shaping, then fig3_tuning).",
    add_figure_arguments,
    _run_figures,
    same_options_as=(fig2_shaping, fig3_tuning),
)
DEMO = Composite(
    "The margins report (DIR/margins.json), Figs. 2-3, the inter-foot figures "
    "(DIR/interfoot.json), reproduce into DIR/reproduce and the second "
    "machine's runs into DIR/machine (make demo).",
    _add_demo_arguments,
    _run_demo,
)
BENCH = Composite(
    "Benchmarks: margin timing (bench_margins), plant and closed-loop "
    "real-time factors (bench_plant), the SBC LP tick (bench_sbc), one "
    "linearization plus margins (bench_linearize) and each closed-loop "
    "block's cost per tick (bench_tick); --suite picks one.",
    _add_bench_arguments,
    _run_bench,
)

#: Subcommand -> (program module, or Composite; one-line help).
COMMANDS = {
    "margins": (margins, "human phase margin and max stable bandwidth"),
    "figures": (FIGURES, "Fig. 2 (H-K) and Fig. 3 as PNG"),
    "demo": (DEMO, "margins, figures, inter-foot, reproduce and machine-runs"),
    "bench": (BENCH, "benchmarks: margins, plant real-time factor, SBC tick"),
    "interfoot": (interfoot, "inter-foot task acceptance figures"),
    "simulate": (simulate, "simulate an exoskeleton scenario file"),
    "scenarios": (scenarios, "list the installed scenarios"),
    "fuzz": (fuzz, "random and degenerate inputs into the per-tick systems"),
    "faults": (faults, "the closed-loop fault campaign (sensor, actuator, LP)"),
    "warmup": (warmup, "compile the control tick's numba kernels (make setup)"),
    "mutation": (mutation, "mutation score of the core math (make mutation)"),
    "sensitivity": (sensitivity, "what limits the bandwidth: parameter sensitivity"),
    "tune": (tune, "robust bandwidth per axis over operators, poses, payloads"),
    "linearize": (linearize, "the simulated loop linearized: C_H, margins, limits"),
    "contact-comparison": (
        contact_comparison,
        "linearize on SAP, lagged and similar contact, and their differences",
    ),
    "reproduce": (
        reproduce,
        "re-run the paper's experiments (Table VI, Figs. 2-3, 8-10)",
    ),
    "machine-runs": (
        machine_runs,
        "one machine's scenario files through the pipeline (exo_s8 by default)",
    ),
    "check-model": (
        check_model,
        "check an exoskeleton description: joints, masses, feet, standing, LP",
    ),
    "onset": (onset, "simulated onset of oscillation per amplified axis"),
    "frequency-response": (
        frequency_response,
        "C_H of the simulated loop measured with a multisine probe",
    ),
}


class _CommandParser(argparse.ArgumentParser):
    """The top-level parser: its errors (an unknown or missing command) are
    one line on stderr, exit status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _description(command):
    return command.description if isinstance(command, Composite) else command.__doc__


def build_parser():
    """The exo-drake parser: a subparser per COMMANDS entry, built by its
    add_arguments."""
    parser = _CommandParser(
        prog="exo-drake",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(
        dest="command",
        metavar="COMMAND",
        required=True,
        parser_class=argparse.ArgumentParser,
    )
    for name, (command, summary) in COMMANDS.items():
        command.add_arguments(
            sub.add_parser(name, help=summary, description=_description(command))
        )
    return parser


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    print(f"exo-drake: warning: {message}", file=sys.stderr)


def main(argv=None):
    args = build_parser().parse_args(argv)
    command, _ = COMMANDS[args.command]
    try:
        import matplotlib

        matplotlib.use("Agg")
        with warnings.catch_warnings():
            warnings.simplefilter("default", BandwidthWarning)
            warnings.showwarning = _one_line_warning
            status = command.run_from_args(args)
    except (ValueError, FileNotFoundError) as e:
        # A user's mistake (a bad value, a missing scenario file): one line.
        print(f"exo-drake: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        # The machine's refusal (a full disk, no permission, a read-only
        # folder): one line naming the file; output_folder has removed what
        # the run had written.
        where = f": {e.filename}" if e.filename else ""
        print(f"exo-drake: error: {e.strerror or e}{where}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        # Ctrl-C: output folders being written are removed (output_folder).
        print("exo-drake: interrupted", file=sys.stderr)
        return 130
    # A program whose verdict is its exit status (check-model) returns it.
    return status if type(status) is int else 0


if __name__ == "__main__":
    sys.exit(main())
