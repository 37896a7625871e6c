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
