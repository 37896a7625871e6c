"""Fault injection (exo_drake.machine.faults) and the campaign's figures."""

import math

import numpy as np
import pytest

from exo_drake.machine.faults import FaultConfig, FaultInjector

STEP = 0.001


def _outputs(fault, inputs, times):
    """The injector's output at each time, its input held at inputs[k]
    (the latch updated each step before the output is read)."""
    injector = FaultInjector(3, fault, STEP)
    context = injector.CreateDefaultContext()
    out = []
    for u, t in zip(inputs, times, strict=True):
        context.SetTime(t)
        injector.get_input_port().FixValue(context, u)
        values = injector.EvalUniquePeriodicDiscreteUpdate(context)
        out.append(injector.get_output_port().Eval(context).copy())
        context.SetDiscreteState(values.get_vector().CopyToVector())
    return np.array(out)


TIMES = np.arange(6) * STEP
INPUTS = [np.array([1.0, 2.0, 3.0]) * (k + 1) for k in range(6)]


@pytest.mark.parametrize(
    ("kind", "value", "after"),
    [
        ("nan", 0.0, lambda u, k: [math.nan, u[1], u[2]]),
        ("zero", 0.0, lambda u, k: [0.0, u[1], u[2]]),
        ("stuck", 0.0, lambda u, k: [2.0, u[1], u[2]]),  # the value at 0.001
        ("spike", 10.0, lambda u, k: [u[0] * (10 if k == 2 else 1), u[1], u[2]]),
        ("saturate", 2.5, lambda u, k: [min(u[0], 2.5), u[1], u[2]]),
        ("offset", 0.5, lambda u, k: [u[0] + 0.5, u[1], u[2]]),
    ],
)
def test_each_fault_from_its_time_on_its_entries(kind, value, after):
    fault = FaultConfig(
        signal="backpack", kind=kind, time=0.002, entries=[0], value=value
    )
    out = _outputs(fault, INPUTS, TIMES)
    np.testing.assert_array_equal(out[:2], INPUTS[:2])  # before: pass through
    for k in range(2, 6):
        np.testing.assert_array_equal(out[k], after(INPUTS[k], k))


def test_bad_faults_are_refused_by_name():
    with pytest.raises(ValueError, match="faults.signal must be one of"):
        FaultConfig(signal="gps").validate()
    with pytest.raises(ValueError, match="faults.kind must be one of"):
        FaultConfig(kind="melt").validate()
    with pytest.raises(ValueError, match=r"faults.entries must be in \[0, 3\)"):
        FaultInjector(3, FaultConfig(entries=[3]), STEP)
    from exo_drake.diagrams.scenario import LoadScenario

    with pytest.raises(ValueError, match=r"faults\[0\].kind"):
        LoadScenario("vi_d2.yaml", data="{faults: [{kind: melt}]}")


def test_a_faulted_encoder_is_flagged_on_the_next_tick_and_the_command_stays_finite():
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    text = (
        "{faults: [{signal: state, kind: nan, time: 0.2, entries: [9]}],"
        " simulation: {duration: 0.3, log_period: 0.001}}"
    )
    log, _ = SimulateScenario(LoadScenario("vi_d2.yaml", data=text))
    after = log.time >= 0.2 - 1e-9
    flagged = np.flatnonzero(after & (log["sbc_status"] != 0))
    assert flagged.size and round((log.time[flagged[0]] - 0.2) / STEP) <= 1
    assert np.all(log["sbc_status"][log.time >= 0.202] == 2.0)  # held, decaying
    for column in log.columns:
        if column.startswith("tau_"):
            assert np.all(np.isfinite(log[column])), column


def _log(n, **columns):
    from exo_drake.control.monitor import MONITOR_FIGURES
    from exo_drake.diagrams.simulate_exo import SimulationLog

    base = dict(
        sbc_status=np.zeros(n),
        inter_foot_status=np.zeros(n),
        backpack_true_fz=np.zeros(n),
        backpack_true_ty=np.zeros(n),
        grf_left_z=np.full(n, 300.0),
        grf_right_z=np.full(n, 200.0),
        share_left=np.full(n, 0.5),
        share_right=np.full(n, 0.5),
        hip_z=np.full(n, 0.9),
        hip_qx=np.zeros(n),
        hip_qy=np.zeros(n),
        tau_knee=np.zeros(n),
    )
    base |= {f"monitor_{m}": np.zeros(n) for m in MONITOR_FIGURES}
    return SimulationLog(np.arange(n) * STEP, base | columns)


def test_the_campaign_figures_of_a_synthetic_run():
    """Closed forms on a made-up log: flagged 3 ticks after the fault, the
    backpack 50 N off the fault-free run, the right foot down to 120 N,
    one non-finite torque sample."""
    from exo_drake.analysis.faults import fault_figures

    n, start = 20, 10 * STEP
    status = np.zeros(n)
    status[13:] = 2.0
    fz = np.zeros(n)
    fz[12:] = 50.0
    right = np.full(n, 200.0)
    right[15] = 120.0
    tau = np.zeros(n)
    tau[18] = math.nan
    log = _log(
        n, sbc_status=status, backpack_true_fz=fz, grf_right_z=right, tau_knee=tau
    )
    figures = fault_figures(log, _log(n), start, STEP)
    assert figures["ticks_to_status"] == 3 and figures["fallback_status"] == 2.0
    np.testing.assert_allclose(figures["backpack_fz_change_N"], 50.0, rtol=1e-12)
    np.testing.assert_allclose(figures["lowest_stance_normal_force_N"], 120.0)
    assert figures["non_finite_commands"] == 1 and not figures["fell"]
    unflagged = fault_figures(_log(n), _log(n), start, STEP)
    assert unflagged["ticks_to_status"] is None


def test_the_fault_is_a_parameter_of_the_context():
    """set_fault changes one context only (a clone keeps its own), None
    passes the input through, and a fault of another signal or with
    entries out of range is refused."""
    injector = FaultInjector(3, FaultConfig(kind="zero", time=0.0), STEP)
    context = injector.CreateDefaultContext()
    injector.get_input_port().FixValue(context, [1.0, 2.0, 3.0])
    clone = context.Clone()
    injector.set_fault(clone, None)
    np.testing.assert_array_equal(injector.get_output_port().Eval(context), 0.0)
    np.testing.assert_array_equal(
        injector.get_output_port().Eval(clone), [1.0, 2.0, 3.0]
    )
    assert injector.fault(clone) is None and injector.fault(context).kind == "zero"
    with pytest.raises(ValueError, match="fault.signal must be 'backpack'"):
        injector.set_fault(context, FaultConfig(signal="fsr"))
    with pytest.raises(ValueError, match=r"entries must be in \[0, 3\)"):
        injector.set_fault(context, FaultConfig(entries=[3]))


@pytest.mark.slow
def test_shared_runs_are_each_faults_own_run_to_the_bit():
    """The campaign's shared simulation (one run to the fault time, each
    fault from a clone) against each fault's scenario simulated alone:
    every logged column identical, for faults on four signals with a latch
    (stuck), a one-step spike, NaN and none, the encoder's NaN with the
    other fallback set at the branch (SetFallback), a fallback switch the
    branch cannot make exactly refused, and the branch refused outside the
    run."""
    import json

    from exo_drake.analysis.faults import FAULTS, simulate_shared
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SimulateBranches, SimulateScenario

    fault_time, texts = 0.2, ["{simulation: {duration: 0.35, log_period: 0.001}}"]
    names = ("ft_stuck", "encoder_nan", "actuator_stuck", "ft_spike_10x", "cop_outside")
    faults = {name: dict(FAULTS[name][0], time=fault_time) for name in names}
    configs = {name: FaultConfig(**fault) for name, fault in faults.items()}
    # The encoder's NaN again with the other fallback: set at the branch.
    decay = "encoder_nan@decay_to_zero"
    faults[decay], configs[decay] = faults["encoder_nan"], configs["encoder_nan"]
    logs = simulate_shared(
        "weight_shift_slow.yaml",
        texts,
        {"none": None, **configs},
        {decay: "decay_to_zero"},
    )
    fallback = "{controller: {fallback: decay_to_zero}}"
    for name in ("none", *names, decay):
        alone = [json.dumps({"faults": [faults[name]]})] if name != "none" else []
        alone += [fallback] if name == decay else []
        scenario = LoadScenario("weight_shift_slow.yaml", data=[*texts, *alone])
        reference, _ = SimulateScenario(scenario)
        np.testing.assert_array_equal(logs[name].time, reference.time)
        assert set(logs[name].columns) == set(reference.columns)
        for column in reference.columns:
            np.testing.assert_array_equal(logs[name][column], reference[column])
    # The faults changed the runs: the encoder's NaN is flagged a tick on.
    after = logs["none"].time >= fault_time + 0.0015
    assert np.all(logs["none"]["sbc_status"][after] == 0.0)
    assert np.all(logs["encoder_nan"]["sbc_status"][after] != 0.0)
    # ... and the two fallbacks held it differently.
    tau = [c for c in logs[decay].columns if c.startswith("tau_")]
    assert any(not np.array_equal(logs[decay][c], logs["encoder_nan"][c]) for c in tau)
    with pytest.raises(ValueError, match="or switch to 'decay_to_zero'"):
        simulate_shared(
            "weight_shift_slow.yaml",
            [*texts, fallback],
            {"none": None, decay: configs[decay]},
            {decay: "gravity_compensation"},
        )
    with pytest.raises(ValueError, match=r"fallbacks: no run \['typo'\]"):
        simulate_shared(
            "weight_shift_slow.yaml",
            texts,
            {"none": None, decay: configs[decay]},
            {"typo": "decay_to_zero"},
        )
    with pytest.raises(ValueError, match="branch_time must be in"):
        SimulateBranches(scenario, 0.35, {})


def test_set_faults_names_what_it_cannot_set():
    """SetFaults refuses a diagram whose injected signal has no entry, and
    one with two injectors on one signal (one entry would set both)."""
    import json

    from exo_drake.diagrams.exo_station import MakeExoStation
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.simulate_exo import SetFaults

    def exo(faults):
        text = json.dumps({"faults": faults})
        return MakeExoStation(LoadScenario("vi_d2.yaml", data=text))

    one = exo([dict(signal="backpack", kind="zero")])
    with pytest.raises(
        ValueError, match=r"no entry for the injected signals \['backpack'\]"
    ):
        SetFaults(one.diagram, one.diagram.CreateDefaultContext(), {"fsr": None})
    two = exo([dict(signal="fsr", kind="zero"), dict(signal="fsr", kind="nan")])
    with pytest.raises(
        ValueError, match=r"more than one injector on the signals \['fsr'\]"
    ):
        SetFaults(two.diagram, two.diagram.CreateDefaultContext(), {"fsr": None})
