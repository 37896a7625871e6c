"""Runs an exoskeleton scenario: logs (npz, CSV), plots and a Meshcat replay."""

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import VectorLogSink

from exo_drake.control.monitor import MONITOR_FIGURES
from exo_drake.control.sbc.system import SharedBodyController
from exo_drake.control.watchdog import WATCHDOG_FIGURES
from exo_drake.diagrams.exo_station import MakeExoStation
from exo_drake.machine.exoskeleton import SIDES
from exo_drake.machine.faults import FaultInjector
from exo_drake.math.spatial_force import BACKPACK_AXES
from exo_drake.math.system_tree import leaf_systems

__all__ = [
    "SimulationLog",
    "logged_signals",
    "CONTROLLER_SIGNALS",
    "WATCHDOG_SIGNALS",
    "SimulateScenario",
    "SimulateBranches",
    "SetFaults",
    "SetFallback",
]


def logged_signals(machine):
    """Exported output -> the named columns it fills in the log, for the
    Machine's joints."""
    axes = ["x", "y", "z"]
    return {
        "backpack_wrench_H": [f"backpack_{a}" for a in BACKPACK_AXES],
        "backpack_wrench_true_H": [f"backpack_true_{a}" for a in BACKPACK_AXES],
        "joint_positions": [f"q_{n}" for n in machine.joints],
        "actuator_torques": [f"tau_{n}" for n in machine.actuated],
        "actuator_torque_applied": [f"tau_applied_{n}" for n in machine.actuated],
        "human_cop_W": [f"cop_{a}" for a in axes],
        "foot_weight_shares": [f"share_{s}" for s in SIDES],
        "foot_contact_forces_W": [f"grf_{s}_{a}" for s in SIDES for a in axes],
        "foot_cops_W": [f"foot_cop_{s}_{a}" for s in SIDES for a in axes],
        "operator_foot_forces_W": [
            f"operator_force_{s}_{a}" for s in SIDES for a in axes
        ],
        **{
            f"sole_pose_{s}_W": [
                f"sole_{s}_{c}" for c in ("qw", "qx", "qy", "qz", "x", "y", "z")
            ]
            for s in SIDES
        },
        "safety_worst_case": [f"monitor_{name}" for name in MONITOR_FIGURES],
        "base_pose_W": [
            "hip_qw",
            "hip_qx",
            "hip_qy",
            "hip_qz",
            "hip_x",
            "hip_y",
            "hip_z",
        ],
    }


#: Logged as well when the scenario runs the Shared-Body Controller.
CONTROLLER_SIGNALS = {
    "sbc_status": ["sbc_status"],
    "inter_foot_status": ["inter_foot_status"],
    "sbc_priority_inversions": ["sbc_priority_inversions"],
    "sbc_lexicographic_fallbacks": ["sbc_lexicographic_fallbacks"],
    "sbc_lp_solves": ["sbc_lp_solves"],
    "sbc_predicted_reaction_forces": [
        f"sbc_f_{where}_{a}" for where in ("backpack", *SIDES) for a in BACKPACK_AXES
    ],
    "sbc_task_errors": [
        f"sbc_e_{task}_{a}"
        for task in ("interfoot", "amplification", "limit")
        for a in BACKPACK_AXES
    ],
}


#: Logged as well when the scenario runs the vibration watchdog.
WATCHDOG_SIGNALS = {
    "watchdog_state": [f"watchdog_{name}" for name in WATCHDOG_FIGURES],
}


#: Logged as well when the scenario runs the force probe.
PROBE_SIGNALS = {
    "probe_wrench_H": [f"probe_{a}" for a in BACKPACK_AXES],
    "backpack_pose_error_H": [f"pose_error_{a}" for a in BACKPACK_AXES],
}


@dataclass
class SimulationLog:
    """Logged signals on a common time base: `columns[name]` is a 1-D array."""

    time: np.ndarray
    columns: dict

    def __getitem__(self, name):
        return self.columns[name]

    def save(self, out_dir):
        """Writes log.npz and log.csv (header: time and the column names)."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        np.savez(out / "log.npz", time=self.time, **self.columns)
        names = list(self.columns)
        table = np.column_stack([self.time] + [self.columns[n] for n in names])
        np.savetxt(
            out / "log.csv",
            table,
            delimiter=",",
            header=",".join(["time"] + names),
            comments="",
            fmt="%.9g",
        )
        return out / "log.npz", out / "log.csv"

    @staticmethod
    def load(path):
        """A SimulationLog from a log.npz written by save()."""
        data = np.load(path)
        return SimulationLog(
            data["time"], {k: data[k] for k in data.files if k != "time"}
        )

    def mean(self, name, since=0.0):
        """Mean of a column over t >= since."""
        return float(np.mean(self.columns[name][self.time >= since]))

    def window(self, name, span):
        """The samples of a column with start <= t <= stop, span = (start, stop)."""
        start, stop = span
        return self.columns[name][(self.time >= start) & (self.time <= stop)]

    def windowed_peak_to_peak(self, name, *, start=0.0, window=1.0):
        """(window starts, peak-to-peak of the column over each [a, a + window])
        for the whole windows from `start` to the end of the log."""
        starts = np.arange(start, self.time[-1] - window + 1e-9, window)
        return starts, np.array(
            [np.ptp(self.window(name, (a, a + window))) for a in starts]
        )


def _progress(k, steps):
    """A bar redrawn in place on a terminal; a line per tenth otherwise
    (step k of `steps`, a multiple of 10)."""
    fraction = k / steps
    if sys.stderr.isatty():
        bar = "#" * int(40 * fraction)
        sys.stderr.write(f"\r[{bar:<40}] {100 * fraction:5.1f}%")
        if k == steps:
            sys.stderr.write("\n")
    elif k % (steps // 10) == 0:
        sys.stderr.write(f"simulated {100 * fraction:.0f}%\n")
    sys.stderr.flush()


def _logged_diagram(scenario, meshcat):
    """(ExoStation, the diagram with a VectorLogSink per logged signal, its
    initial context, {signal: sink}, {signal: columns})."""
    exo_diagram = MakeExoStation(scenario, meshcat=meshcat)
    builder = DiagramBuilder()
    inner = builder.AddNamedSystem("exoskeleton", exo_diagram.diagram)
    controller = exo_diagram.controller_parts
    open_loop = controller is None
    if open_loop:  # no controller: the command is an input, held at zero
        builder.ExportInput(
            inner.GetInputPort("actuator_torque_command"), "actuator_torque_command"
        )
    period = scenario.simulation.log_period
    sinks = {}
    signals = logged_signals(exo_diagram.exo.machine)
    if not open_loop:
        signals |= CONTROLLER_SIGNALS
        if controller.watchdog is not None:
            signals |= WATCHDOG_SIGNALS
    if exo_diagram.operator.probe is not None:
        signals |= PROBE_SIGNALS
    for name, columns in signals.items():
        sink = builder.AddNamedSystem(
            f"log_{name}", VectorLogSink(len(columns), period)
        )
        builder.Connect(inner.GetOutputPort(name), sink.get_input_port())
        sinks[name] = sink
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    diagram.SetRandomContext(context, RandomGenerator(scenario.sensors.seed))
    plant_context = exo_diagram.plant.GetMyMutableContextFromRoot(context)
    exo_diagram.plant.SetPositions(plant_context, exo_diagram.initial_positions)
    if open_loop:
        command = diagram.GetInputPort("actuator_torque_command")
        command.FixValue(context, np.zeros(command.size()))
    return exo_diagram, diagram, context, sinks, signals


def _simulator(scenario, diagram, context):
    """An initialized Simulator of the scenario's settings, from the
    context's time (its config's start_time, 0, would reset a branch's)."""
    time = context.get_time()
    simulator = Simulator(diagram, context)
    ApplySimulatorConfig(scenario.simulation.simulator, simulator)
    if time > 0.0:
        context.SetTime(time)
    simulator.Initialize()
    return simulator


def _log(sinks, signals, context):
    columns, time = {}, None
    for name, sink in sinks.items():
        log = sink.FindLog(context)
        time = log.sample_times()
        for i, column in enumerate(signals[name]):
            columns[column] = log.data()[i].copy()
    return SimulationLog(time.copy(), columns)


def SimulateScenario(scenario, *, out_dir=None, progress=False, meshcat=None):
    """Simulates `scenario`; returns (SimulationLog, ExoStation).

    With `out_dir`, also writes log.npz, log.csv and, when the scenario asks
    for it and `meshcat` is given, replay.html (self-contained, offline).
    """
    exo_diagram, diagram, context, sinks, signals = _logged_diagram(scenario, meshcat)
    visualizer = exo_diagram.visualizer if scenario.simulation.meshcat_replay else None
    if visualizer is not None:
        visualizer.StartRecording(set_transforms_while_recording=False)
    simulator = _simulator(scenario, diagram, context)
    duration = scenario.simulation.duration
    steps = 50
    for k in range(1, steps + 1):
        simulator.AdvanceTo(duration * k / steps)
        if progress:
            _progress(k, steps)
    result = _log(sinks, signals, context)
    if out_dir is not None:
        result.save(out_dir)
        if visualizer is not None:
            visualizer.StopRecording()
            visualizer.PublishRecording()
            (Path(out_dir) / "replay.html").write_text(meshcat.StaticHtml())
    return result, exo_diagram


def SimulateBranches(scenario, branch_time, branches, *, shared=None):
    """Simulates `scenario` to `branch_time` s once, then each branch on to
    its duration from a clone of that context: {name: SimulationLog}, each
    log the whole run (the shared part and the branch's).

    `branches`: {name: edit}, edit(diagram, context) changing the clone
    before it goes on (SetFaults, say); `shared`, an edit of the initial
    context for the shared part. A branch is the run of the scenario that
    its edits describe from the start, to the bit, when the edit changes
    nothing before branch_time (a fault from a later time), every state is
    discrete, the simulator does not publish every step, and branch_time
    is no event time (between two steps, off the log grid): the shared part
    is then that run's, and the logs so far are in the context. (No
    replay.) The exoskeleton scenarios meet these; tests/test_faults.py
    compares branches with runs of their own.
    """
    duration = scenario.simulation.duration
    if not 0.0 < branch_time < duration:
        raise ValueError(
            f"branch_time must be in (0, {duration:g}) s (the scenario's "
            f"duration), got {branch_time}"
        )
    _, diagram, context, sinks, signals = _logged_diagram(scenario, None)
    if shared is not None:
        shared(diagram, context)
    _simulator(scenario, diagram, context).AdvanceTo(branch_time)
    logs = {}
    for name, edit in branches.items():
        branch = context.Clone()
        edit(diagram, branch)
        _simulator(scenario, diagram, branch).AdvanceTo(duration)
        logs[name] = _log(sinks, signals, branch)
    return logs


def SetFaults(diagram, context, faults):
    """Sets the fault of every FaultInjector of `diagram` (at any depth) in
    its `context`: faults[injector.signal], a FaultConfig or None (none).
    Every injector's signal must be a key and carry one injector only
    (ValueError otherwise)."""
    injectors = [s for s in leaf_systems(diagram) if isinstance(s, FaultInjector)]
    signals = [i.signal for i in injectors]
    missing = sorted(set(signals) - set(faults))
    if missing:
        raise ValueError(f"faults: no entry for the injected signals {missing}")
    doubled = sorted({signal for signal in signals if signals.count(signal) > 1})
    if doubled:  # one entry would set both: a fault applied twice
        raise ValueError(f"faults: more than one injector on the signals {doubled}")
    for injector in injectors:
        sub = injector.GetMyMutableContextFromRoot(context)
        injector.set_fault(sub, faults[injector.signal])


def SetFallback(diagram, context, fallback):
    """Sets the fallback (one of FALLBACKS) of the Shared-Body Controller of
    `diagram` (at any depth) in its `context`
    (SharedBodyController.set_fallback). The diagram must have exactly one
    (ValueError otherwise)."""
    found = [s for s in leaf_systems(diagram) if isinstance(s, SharedBodyController)]
    if len(found) != 1:
        raise ValueError(
            f"fallback: the diagram has {len(found)} SharedBodyControllers, not one"
        )
    (controller,) = found
    controller.set_fallback(controller.GetMyMutableContextFromRoot(context), fallback)
