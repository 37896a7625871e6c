"""The closed-loop fault campaign: faults injected at FAULT_TIME in the
VI-D.4 variant standing and in a weight shift (single support on the left
foot), each run beside the same scenario without the fault.

Per fault and scenario: the ticks from injection to the first non-OK
status (the SBC's or the inter-foot task's; none for a fault the
controller cannot observe), the fallback taken (the worst SbcStatus after
the fault), the peak change of the true backpack force and torque against
the fault-free run, the lowest stance-foot normal force, slip, tilt, a
fall, the torque-limit excess (SafetyMonitor) and non-finite commands.
Writes DIR/faults.json and DIR/report.md; the exit status is 1 when a
target is missed (an observable fault flagged after more than 5 ticks, a
fall, a limit excess, a non-finite command).
"""

import json
from pathlib import Path

import numpy as np

from exo_drake.analysis._common import (
    finite_json,
    output_folder,
    parallel_executor,
    program_main,
)
from exo_drake.analysis.paper.reproduce_results import (
    FALL_DROP_M,
    FALL_TILT_DEG,
    _load,
    per_tick_figures,
)
from exo_drake.control.monitor import tilt_deg

FAULT_TIME = 2.0  # s: standing amplified in VI-D.4's variant; left single support
AFTER = 1.5  # s simulated after it
SCENARIOS = ("vi_d4_shared_slow", "weight_shift_slow")
FT = list(range(6))
LEFT_INSOLE = list(range(12))  # FsrInsoles: the left foot's 12 first
#: name -> (fault (FaultConfig fields), whether the controller can see it).
FAULTS = {
    "ft_nan": (dict(signal="backpack", kind="nan", entries=FT), True),
    "ft_stuck": (dict(signal="backpack", kind="stuck", entries=FT), False),
    "ft_dropout": (dict(signal="backpack", kind="zero", entries=FT), False),
    "ft_spike_10x": (
        dict(signal="backpack", kind="spike", entries=FT, value=10.0),
        False,
    ),
    "ft_saturated": (
        dict(signal="backpack", kind="saturate", entries=FT, value=20.0),
        False,
    ),
    "fsr_left_dead": (dict(signal="fsr", kind="zero", entries=LEFT_INSOLE), False),
    "fsr_left_nan": (dict(signal="fsr", kind="nan", entries=LEFT_INSOLE), True),
    "encoder_nan": (dict(signal="state", kind="nan", entries=[9]), True),
    "actuator_lost": (dict(signal="actuator", kind="zero", entries=[1]), False),
    "actuator_stuck": (dict(signal="actuator", kind="stuck", entries=[1]), False),
    "cop_outside": (dict(signal="cop", kind="offset", entries=[0], value=1.0), True),
}
#: Not a signal fault: the machine with its actuators unpowered (1 mN m,
#: models/exo_p5_unpowered.yaml), the conservative contact model and a
#: minimum normal force of 100 N per foot: no torque within those limits
#: meets the contact limits, so every tick's LP is infeasible from the
#: start. (Within the real limits the LP
#: cannot turn infeasible during a run: the backpack force is free and
#: zero actuator torque meets the default contact rows, so no fault at a
#: set time reaches this path.)
INFEASIBLE = (
    "{plant: {exoskeleton: package://exo_drake_models/exo_p5_unpowered.yaml}, "
    "controller: {limits: {min_normal_force: 100.0, count_operator_weight: false}}}"
)
#: The faults that end in a fallback, run again with the other one
#: (controller.fallback) for docs/command-line.md's choice of the default.
COMPARED_FALLBACK = "decay_to_zero"
FALLBACK_FAULTS = ("ft_nan", "encoder_nan")
DETECT_TICKS = 5


def _text(name):
    base = f"{{simulation: {{duration: {FAULT_TIME + AFTER}, log_period: 0.001}}}}"
    name, _, fallback = name.partition("@")
    texts = [base]
    if fallback:
        texts.append(f"{{controller: {{fallback: {fallback}}}}}")
    if name == "lp_infeasible":
        texts.append(INFEASIBLE)
    elif name != "none":
        fault = dict(FAULTS[name][0], time=FAULT_TIME)
        texts.append(json.dumps({"faults": [fault]}))
    return texts


def fault_names():
    """The runs of one scenario beside its fault-free one: every fault with
    the default fallback, then FALLBACK_FAULTS with COMPARED_FALLBACK."""
    compared = [f"{name}@{COMPARED_FALLBACK}" for name in FALLBACK_FAULTS]
    return [*FAULTS, "lp_infeasible", *compared]


#: The runs of a scenario that share its first FAULT_TIME s (the same
#: diagram and controller until the fault; the fallback, a parameter of
#: the context, changes nothing but the held target before the first hold
#: or gravity-compensation tick, and every fault is off until FAULT_TIME):
#: one simulation to FAULT_TIME, then each from a clone of its context
#: (SimulateBranches).
SHARED = ("none", *FAULTS, *(f"{n}@{COMPARED_FALLBACK}" for n in FALLBACK_FAULTS))


def jobs(out):
    """Per scenario, the SHARED runs as one job (its run directories), then
    each other run (another machine: a diagram of its own)."""
    shared = [
        ([str(out / f"{scenario}__{name}") for name in SHARED], f"{scenario}.yaml")
        for scenario in SCENARIOS
    ]
    others = [
        ([str(out / f"{scenario}__{name}")], f"{scenario}.yaml")
        for scenario in SCENARIOS
        for name in fault_names()
        if name not in SHARED
    ]
    return shared + others


def _run_name(directory):
    return Path(directory).name.partition("__")[2]


def _simulate(job):
    """Simulates a job's runs; each run directory complete or absent."""
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    directories, scenario_file = job
    scenarios = {
        d: LoadScenario(scenario_file, data=_text(_run_name(d))) for d in directories
    }
    names = [Path(d).name for d in directories]
    if len(directories) == 1:
        (directory,) = directories
        with output_folder(directory) as partial:
            _write_scenario(partial, scenarios[directory])
            SimulateScenario(scenarios[directory], out_dir=partial)
        return names
    faults = {d: s.faults[0] if s.faults else None for d, s in scenarios.items()}
    fallbacks = {d: s.controller.fallback for d, s in scenarios.items()}
    logs = simulate_shared(scenario_file, _text("none"), faults, fallbacks)
    for directory, log in logs.items():
        with output_folder(directory) as partial:
            _write_scenario(partial, scenarios[directory])
            log.save(partial)
    return names


def simulate_shared(scenario_file, texts, faults, fallbacks=None):
    """{key: log} of the runs of a scenario (with the `texts` merged) that
    differ only in a fault (faults[key], a FaultConfig or None) from one
    time on, and in the controller's fallback (fallbacks[key], one of
    FALLBACKS; default: the scenario's): one diagram with an injector on
    each of their signals, all off until half a step before that time,
    where each run, from a clone of the context, switches its own on and
    sets its fallback (SimulateBranches). Each log is, to the bit, the
    run's own: the scenario with `faults: [faults[key]]` and that fallback
    simulated alone (tests/test_faults.py compares them)."""
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import (
        SetFallback,
        SetFaults,
        SimulateBranches,
    )

    times = {f.time for f in faults.values() if f is not None}
    if len(times) != 1:
        raise ValueError(f"faults must all start at one time, got {sorted(times)}")
    (fault_time,) = times
    signals = sorted({f.signal for f in faults.values() if f is not None})
    off = dict.fromkeys(signals)
    placeholders = [dict(signal=signal, time=fault_time) for signal in signals]
    campaign = LoadScenario(
        scenario_file, data=[*texts, json.dumps({"faults": placeholders})]
    )

    def switch_on(fault, fallback=None):
        changes = off if fault is None else {**off, fault.signal: fault}

        def edit(diagram, context):
            SetFaults(diagram, context, changes)
            if fallback is not None and fallback != campaign.controller.fallback:
                SetFallback(diagram, context, fallback)

        return edit

    fallbacks = {k: f for k, f in (fallbacks or {}).items() if f is not None}
    unknown = sorted(set(fallbacks) - set(faults))
    if unknown:
        raise ValueError(f"fallbacks: no run {unknown} among the faults' keys")
    # set_fallback's exact switches: to the scenario's own, or to zero.
    exact = {campaign.controller.fallback, "decay_to_zero"}
    inexact = sorted({f for f in fallbacks.values() if f not in exact})
    if inexact:
        raise ValueError(
            f"fallbacks: a branch can only keep the scenario's fallback "
            f"({campaign.controller.fallback!r}) or switch to 'decay_to_zero', "
            f"got {inexact}"
        )
    branches = {
        key: switch_on(fault, fallbacks.get(key)) for key, fault in faults.items()
    }
    branch_time = fault_time - 0.5 * campaign.plant.time_step
    return SimulateBranches(campaign, branch_time, branches, shared=switch_on(None))


def _write_scenario(out, scenario):
    from pydrake.common.yaml import yaml_dump_typed

    (out / "scenario.yaml").write_text(yaml_dump_typed(scenario))


def fault_figures(log, baseline, start, period):
    """The campaign's figures of one faulted run against its baseline."""
    after = log.time >= start - 1e-9
    status = np.maximum(log["sbc_status"], 0.0)
    flagged = after & ((status != 0) | (log["inter_foot_status"] != 0))
    first = np.flatnonzero(flagged)
    ticks = round((log.time[first[0]] - start) / period) if first.size else None
    n = min(len(log.time), len(baseline.time))
    change = {}
    for a in ("fz", "ty"):
        name = f"backpack_true_{a}"
        delta = np.abs(log[name][:n] - baseline[name][:n])[after[:n]]
        change[a] = float(np.max(delta))
    stance = [
        log[f"grf_{side}_z"][after & (log[f"share_{side}"] > 0.02)]
        for side in ("left", "right")
    ]
    lowest = min((float(s.min()) for s in stance if s.size), default=np.nan)
    drop = float(log["hip_z"][0] - np.min(log["hip_z"]))
    hip_tilt = float(np.max(tilt_deg(log["hip_qx"], log["hip_qy"])))
    torques = np.column_stack([log[c] for c in log.columns if c.startswith("tau_")])
    limits = per_tick_figures(log)  # the SafetyMonitor's worst cases
    return {
        "ticks_to_status": ticks,
        "fallback_status": float(np.max(status[after])),
        "backpack_fz_change_N": change["fz"],
        "backpack_ty_change_Nm": change["ty"],
        "lowest_stance_normal_force_N": lowest,
        "slip_mm": limits["slip_mm"],
        "tilt_deg": limits["tilt_deg"],
        "per_tick_limits": limits["passed"],  # torque, contact, slip, tilt
        "fell": bool(drop > FALL_DROP_M or hip_tilt > FALL_TILT_DEG),
        "torque_limit_excess": bool(limits["max_torque_over_limit"] > 1.0 + 1e-9),
        "non_finite_commands": int(np.count_nonzero(~np.isfinite(torques))),
    }


def campaign_results(out):
    results = {}
    for scenario in SCENARIOS:
        baseline, spec = _load(out, f"{scenario}__none")
        period = spec.controller.period
        for run in fault_names():
            log, _ = _load(out, f"{scenario}__{run}")
            name = run.partition("@")[0]
            start = 0.0 if name == "lp_infeasible" else FAULT_TIME
            figures = fault_figures(log, baseline, start, period)
            observable = name == "lp_infeasible" or (
                FAULTS[name][1]
                # At alpha0 = 1 no backpack reading enters the command.
                and (
                    FAULTS[name][0]["signal"] != "backpack"
                    or spec.controller.alpha0 != 1.0
                )
            )
            figures["observable"] = observable
            late = (
                figures["ticks_to_status"] is None
                or figures["ticks_to_status"] > DETECT_TICKS
            )
            figures["passed"] = not (
                (observable and late)
                or figures["fell"]
                or not figures["per_tick_limits"]
                or figures["torque_limit_excess"]
                or figures["non_finite_commands"]
            )
            results[f"{scenario}/{run}"] = figures
    return results


def write_report(results, out):
    lines = [
        "# Fault campaign",
        "",
        f"Faults injected at {FAULT_TIME:g} s (the infeasible LP from the start, "
        "on exo_p5_unpowered), "
        f"{AFTER:g} s after; target: every observable fault flagged within "
        f"{DETECT_TICKS} ticks, no fall, no limit excess, no non-finite command.",
        "",
        "| run | observable | ticks to status | fallback | dFz (N) | dTy (N m) "
        "| lowest stance fz (N) | slip (mm) | tilt (deg) | fall | limit excess "
        "| non-finite | result |",
        "|" + " --- |" * 13,
    ]
    for run, f in results.items():
        ticks = "-" if f["ticks_to_status"] is None else f"{f['ticks_to_status']}"
        lines.append(
            f"| {run} | {'yes' if f['observable'] else 'no'} | {ticks} | "
            f"{f['fallback_status']:.0f} | {f['backpack_fz_change_N']:.3g} | "
            f"{f['backpack_ty_change_Nm']:.3g} | "
            f"{f['lowest_stance_normal_force_N']:.3g} | "
            f"{f['slip_mm']:.2f} | {f['tilt_deg']:.2f} | {f['fell']} | "
            f"{f['torque_limit_excess']} | {f['non_finite_commands']} | "
            f"{'pass' if f['passed'] else 'FAIL'} |"
        )
    (out / "report.md").write_text("\n".join(lines) + "\n")


def run(*, out_dir="out/faults"):
    with output_folder(out_dir) as partial:  # complete or absent
        return _run(partial)


def _run(out):
    with parallel_executor() as executor:
        for names in executor.map(_simulate, jobs(out)):
            print(*names, sep="\n", flush=True)
    results = campaign_results(out)
    text, _ = finite_json(results)
    (out / "faults.json").write_text(json.dumps(text, indent=2))
    write_report(results, out)
    print((out / "report.md").read_text())
    return results


def add_arguments(parser):
    parser.add_argument("--out", default="out/faults", help="output directory")
    return parser


def run_from_args(args):
    results = run(out_dir=args.out)
    return 0 if all(f["passed"] for f in results.values()) else 1


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
