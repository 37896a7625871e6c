"""Benchmark: the cost of each block of the closed loop per 1 kHz tick.

`exo-drake bench --suite tick` runs a closed-loop scenario (default the
VI-D.4 variant standing, from 6 s) with every Python system of exo_drake
timed inside the running loop: each of their Calc and Update callbacks
(and, inside the Shared-Body Controller, its LP update, LP solve and
reaction map) is wrapped before the diagram is built, and its exclusive
time (its own, less the blocks it evaluates upstream) is summed per
simulator step. The rest of each step (the MultibodyPlant with SAP
contact, Drake's C++ primitives, the simulator) is `plant_and_drake`.

Printed per block: median and p99 over the ticks, microseconds; and the
figures `controller_tick_median_ms` / `_p99_ms` (amplification filter,
watchdog, inter-foot task, the SBC with its LP: from the sensor readings
to the torque command; the operator-wrench map in its path is Drake's
Saturation and MatrixGain, whose ~1 us a tick falls in plant_and_drake
with every C++ system), `plant_step_median_ms`
(everything else: plant, operator, sensors, monitor) and
`controller_over_plant`, their ratio. Then PRIORITIES_WINDOW (a weight
shift) in both modes, weighted and controller.priorities: lexicographic:
the lexicographic controller tick and LP tick (reaction map + update +
solve) and their ratios to the weighted mode's.
Wrapping costs ~1 us per call.
"""

import time
from contextlib import contextmanager

import numpy as np
from pydrake.systems.analysis import Simulator

from exo_drake.analysis._common import print_figures, program_main

#: Blocks of the controller: from the sensor readings to the torque command.
CONTROLLER_BLOCKS = (
    "AmplificationFilter",
    "VibrationWatchdog",
    "InterFootTask",
    "SharedBodyController",
    "sbc_lp_update",
    "sbc_lp_solve",
    "sbc_reaction_map",
)
CALLBACK_PREFIXES = ("_Calc", "_Update", "_Publish", "_make")


class _Timer:
    """Exclusive time per label, summed over the current step."""

    def __init__(self):
        self.stack, self.step, self.ticks = [], {}, []

    def wrap(self, label, function, *, returns_callback=False):
        def timed(*args, **kwargs):
            frame = [time.perf_counter(), 0.0]
            self.stack.append(frame)
            try:
                result = function(*args, **kwargs)
            finally:
                self.stack.pop()
                elapsed = time.perf_counter() - frame[0]
                self.step[label] = self.step.get(label, 0.0) + elapsed - frame[1]
                if self.stack:
                    self.stack[-1][1] += elapsed
            if returns_callback:
                return self.wrap(label, result)
            return result

        return timed

    def end_step(self, wall):
        self.ticks.append((wall, self.step))
        self.step = {}


def _label(cls):
    """The system's name: InterFootTask for InterFootTask_[float]."""
    return cls.__name__.split("_\U0001d4e3")[0].rstrip("_")


@contextmanager
def timed_blocks(classes, timer):
    """Wraps the callbacks of `classes` (and the SBC's LP steps) while open."""
    from exo_drake.control.sbc.lp import SharedBodyLP
    from exo_drake.control.sbc.model import ExoControllerModel

    saved = []

    def patch(owner, name, label, **kw):
        # Set on `owner` itself, so a callback a base class (a mixin) defines
        # is timed under each system's own name.
        saved.append((owner, name, owner.__dict__.get(name)))
        setattr(owner, name, timer.wrap(label, getattr(owner, name), **kw))

    for cls in classes:
        for name in dir(cls):
            value = getattr(cls, name)
            ours = getattr(value, "__module__", "") or ""
            if callable(value) and name.startswith(CALLBACK_PREFIXES):
                if ours.startswith("exo_drake"):
                    make = name.startswith("_make")
                    patch(cls, name, _label(cls), returns_callback=make)
    patch(SharedBodyLP, "update", "sbc_lp_update")
    patch(SharedBodyLP, "solve", "sbc_lp_solve")
    patch(ExoControllerModel, "reaction_map", "sbc_reaction_map")
    try:
        yield timer
    finally:
        for owner, name, value in reversed(saved):
            if value is None:
                delattr(owner, name)
            else:
                setattr(owner, name, value)


def _our_classes(diagram):
    classes = set()
    for system in diagram.GetSystems():
        cls = type(system)
        if cls.__module__.startswith("exo_drake"):
            classes.add(cls)
    return sorted(classes, key=lambda c: c.__name__)


def tick_costs(
    scenario_file="vi_d4_shared_slow.yaml", start=6.0, duration=1.0, data=None
):
    """{block: per-tick seconds (array)} over `duration` s of the closed
    loop after `start` s, and 'total' (each simulator step's wall time).
    `data`: YAML merged onto the scenario (LoadScenario's)."""
    from exo_drake.diagrams.exo_station import MakeExoStation
    from exo_drake.diagrams.scenario import LoadScenario

    scenario = LoadScenario(scenario_file, data=data)
    classes = _our_classes(MakeExoStation(scenario).diagram)
    timer = _Timer()
    with timed_blocks(classes, timer):
        exo = MakeExoStation(scenario)
        simulator = Simulator(exo.diagram, exo.create_context())
        simulator.AdvanceTo(start)
        timer.step = {}
        last = [time.perf_counter()]

        def monitor(context):
            now = time.perf_counter()
            timer.end_step(now - last[0])
            last[0] = now

        simulator.set_monitor(monitor)
        simulator.AdvanceTo(start + duration)
    ticks = timer.ticks[1:]  # the first spans the monitor's installation
    labels = sorted({label for _, step in ticks for label in step})
    costs = {
        label: np.array([step.get(label, 0.0) for _, step in ticks]) for label in labels
    }
    costs["total"] = np.array([wall for wall, _ in ticks])
    ours = sum(costs[label] for label in labels)
    costs["plant_and_drake"] = costs["total"] - ours
    return costs


def figures_from_costs(costs):
    """The figures of the module docstring (ms) and the per-block table (us)."""
    controller = sum(costs[b] for b in CONTROLLER_BLOCKS if b in costs)
    plant = costs["total"] - controller
    table = {
        block: (1e6 * float(np.median(v)), 1e6 * float(np.percentile(v, 99)))
        for block, v in costs.items()
    }
    figures = {
        "controller_tick_median_ms": 1e3 * float(np.median(controller)),
        "controller_tick_p99_ms": 1e3 * float(np.percentile(controller, 99)),
        "plant_step_median_ms": 1e3 * float(np.median(plant)),
        "controller_over_plant": float(np.median(controller) / np.median(plant)),
        "ticks": float(len(plant)),
    }
    return figures, table


#: The SBC's LP tick inside the controller's: reaction map, update, solve.
LP_BLOCKS = ("sbc_reaction_map", "sbc_lp_update", "sbc_lp_solve")
LEXICOGRAPHIC = "{controller: {priorities: lexicographic}}"


def lexicographic_figures(weighted, strict):
    """The lexicographic mode's ticks against the weighted mode's, from
    the costs of one run in each (same scenario, same window)."""

    def median(costs, blocks):
        return float(np.median(sum(costs[b] for b in blocks if b in costs)))

    controller = [median(c, CONTROLLER_BLOCKS) for c in (weighted, strict)]
    lp = [median(c, LP_BLOCKS) for c in (weighted, strict)]
    return {
        "lexicographic_controller_tick_median_ms": 1e3 * controller[1],
        "lexicographic_controller_over_weighted": controller[1] / controller[0],
        "lexicographic_lp_tick_median_ms": 1e3 * lp[1],
        "lexicographic_lp_tick_over_weighted": lp[1] / lp[0],
    }


#: Where the two priority modes are timed side by side: the slow weight
#: shift from 1.0 s (the transfer to the left foot and its single support),
#: where Table V's levels are not all met at once (standing, every task is
#: met and one LP of the sequence suffices).
PRIORITIES_WINDOW = ("weight_shift_slow.yaml", 1.0, 2.0)


def run(*, scenario_file="vi_d4_shared_slow.yaml", start=6.0, duration=1.0):
    costs = tick_costs(scenario_file, start, duration)
    figures, table = figures_from_costs(costs)
    shift, shift_start, shift_duration = PRIORITIES_WINDOW
    weighted = tick_costs(shift, shift_start, shift_duration)
    strict = tick_costs(shift, shift_start, shift_duration, data=LEXICOGRAPHIC)
    figures.update(lexicographic_figures(weighted, strict))
    print(f"{'block':<36} {'median us':>10} {'p99 us':>10}")
    for block, (median, p99) in sorted(table.items(), key=lambda kv: -kv[1][0]):
        print(f"{block:<36} {median:10.1f} {p99:10.1f}")
    print_figures(figures)
    return figures, table


def add_arguments(parser):
    parser.add_argument(
        "--scenario", dest="scenario_file", default="vi_d4_shared_slow.yaml"
    )
    parser.add_argument("--start", type=float, default=6.0, help="s before timing")
    parser.add_argument("--duration", type=float, default=1.0, help="s timed")
    return parser


def run_from_args(args):
    return run(
        scenario_file=args.scenario_file, start=args.start, duration=args.duration
    )


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
