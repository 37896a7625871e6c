"""Shared plumbing of the programs: executors, saving, printing and common
command-line options."""

import argparse
import math
import os
import shutil
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path

#: A 1 s window is still oscillating while its Fz peak-to-peak exceeds this, N
#: (the watchdog's settling verdict and the simulated onset's).
SETTLED_FZ_P2P_N = 10.0


#: (pid of the process that opened it, the pool) while shared_pool is open.
_SHARED_POOL = []


def single_threaded_blas():
    """Limits the BLAS libraries of this process to one thread each: a
    pool's worker (its initializer) or a test worker. The pool already
    runs one worker per core; OpenBLAS's own threads on top of them
    oversubscribe the cores (exo_s8's linearize: 64 s with them, 30 s
    without, on 2 cores)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")


def _local_pool():
    return ProcessPoolExecutor(initializer=single_threaded_blas)


@contextmanager
def shared_pool():
    """One local process pool for every program run inside the block (a
    composite command: `exo-drake demo` runs seven), so each worker starts
    (imports pydrake, loads the compiled kernels: ~3 s) once, not once per
    program. Jobs must not rely on a fresh process (they do not: a pool's
    worker already runs many jobs of a program in turn)."""
    if _shared() is not None:  # already inside one
        yield _shared()
        return
    with _local_pool() as pool:
        _SHARED_POOL.append((os.getpid(), pool))
        try:
            yield pool
        finally:
            _SHARED_POOL.clear()


def _shared():
    """The open shared pool, if this process opened it (a forked worker
    inherits the list, not a live pool)."""
    if _SHARED_POOL and _SHARED_POOL[0][0] == os.getpid():
        return _SHARED_POOL[0][1]
    return None


@contextmanager
def parallel_executor(scheduler=None):
    """A concurrent.futures executor for a program's jobs: a Dask cluster's
    (`Client(scheduler).get_executor()`) for a scheduler address, else a
    local process pool (shared_pool's inside one); closed on exit (a
    shared pool when its block ends)."""
    if scheduler is None:
        if _shared() is not None:
            yield _shared()
            return
        with _local_pool() as pool:
            yield pool
        return
    from dask.distributed import Client

    with Client(scheduler) as client:
        yield client.get_executor()


@contextmanager
def output_folder(out_dir):
    """The folder a run writes, complete or absent. The body writes into a
    fresh sibling `.NAME.partial-PID`, moved into place when the body
    returns (replacing a previous DIR then); an exception or Ctrl-C removes
    it and leaves a previous DIR untouched. While a run writes DIR, the
    lock file `.NAME.lock` (its pid) makes a second run into DIR refuse.
    Only a DIR that is empty or an earlier run's (OUTPUT_MARKER) is
    replaced; any other folder, and the working folder or one holding it,
    is refused before the run."""
    out = check_output_folder(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    lock = _take_lock(out)
    partial = out.parent / f".{out.name}.partial-{os.getpid()}"
    try:
        shutil.rmtree(partial, ignore_errors=True)
        partial.mkdir()
        (partial / OUTPUT_MARKER).write_text("a folder exo-drake wrote whole\n")
        yield partial
        old = out.parent / f".{out.name}.old-{os.getpid()}"
        if out.exists():
            out.rename(old)
        partial.rename(out)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(partial, ignore_errors=True)
        lock.unlink(missing_ok=True)


#: The file every output folder holds: only a folder with it (or an empty
#: one) is replaced by a new run, never a folder of the user's own files.
OUTPUT_MARKER = ".exo-drake-output"


def check_output_folder(out_dir):
    """--out as a Path, refused (ValueError) before anything runs when a
    finished run could not replace it without destroying other files."""
    if not str(out_dir).strip():
        raise ValueError("--out must name a folder, got ''")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file, not a folder")
    resolved, here = out.resolve(), Path.cwd().resolve()
    if resolved == here or resolved in here.parents:
        raise ValueError(
            f"--out {out} holds the working folder; name a folder of its own"
        )
    if out.is_dir() and any(out.iterdir()) and not (out / OUTPUT_MARKER).exists():
        raise ValueError(
            f"--out {out} holds files exo-drake did not write (no "
            f"{OUTPUT_MARKER}); name a new folder, an empty one or an earlier "
            "run's"
        )
    return out


def _take_lock(out):
    lock = out.parent / f".{out.name}.lock"
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            pid = lock.read_text().strip() or "?"
            if pid.isdigit() and not _alive(int(pid)):
                lock.unlink(missing_ok=True)  # its writer is gone
                continue
            raise ValueError(
                f"{out} is being written by another run (pid {pid}; lock {lock})"
            ) from None
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        return lock
    raise ValueError(f"could not take the lock {lock}")


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def finite_json(value, path="", non_finite=None):
    """(value with every non-finite float replaced by None, the paths of
    those floats): JSON has no NaN or inf."""
    non_finite = [] if non_finite is None else non_finite
    if isinstance(value, dict):
        value = {
            k: finite_json(v, f"{path}.{k}" if path else k, non_finite)[0]
            for k, v in value.items()
        }
    elif isinstance(value, list | tuple):
        value = [
            finite_json(v, f"{path}[{i}]", non_finite)[0] for i, v in enumerate(value)
        ]
    elif isinstance(value, float) and not math.isfinite(value):
        non_finite.append(path)
        value = None
    return value, non_finite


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


#: The exoskeleton scenario the analysis programs default to: the VI-D.4
#: variant (its loop linearizes stable at its own bandwidth).
VI_D4_VARIANT = "vi_d4_shared_slow.yaml"


def add_exo_scenario_argument(parser, default=VI_D4_VARIANT, help="exo scenario"):
    """--scenario (to `scenario_file`), --scenario-text: an exoskeleton
    scenario of an analysis program."""
    parser.add_argument("--scenario", dest="scenario_file", default=default, help=help)
    return add_scenario_text_argument(parser)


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
