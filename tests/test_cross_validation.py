"""Margin sign against closed-loop eigenvalues, and against time simulation.

Item 7 of the foundation issue: for random parameter sets, the sign of the
human phase margin against the realized (rational) human spring agrees with
the eigenvalues of the linearized closed-loop diagram containing that
spring; the margin against the exact complex stiffness differs from it by
no more than the realization's stated phase accuracy; and a time-domain
simulation at 0.9 x the maximum stable bandwidth decays, at 1.1 x grows.
"""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.testbed_1dof import (
    ActuatorConfig,
    AmplificationConfig,
    HumanConfig,
    MakeTestbedDiagram,
    TestbedCompliance,
    TestbedScenario,
)
from exo_drake.frequency.linearization import LinearizePorts
from exo_drake.frequency.margins import (
    human_phase_margin,
    human_side_compliance,
    max_stable_bandwidth,
)

REALIZATION_PHASE_ACCURACY_DEG = 0.6  # stated in exo_drake.human.stiffness


def _random_scenario(rng):
    scenario = TestbedScenario(
        mass=float(rng.uniform(5.0, 80.0)),
        amplification=AmplificationConfig(
            alpha0=float(rng.uniform(1.5, 6.0)), zeta=float(rng.uniform(0.3, 1.2))
        ),
        actuator=ActuatorConfig(
            torque_bandwidth=float(2 * math.pi * rng.uniform(8.0, 40.0)),
            damping_ratio=float(rng.uniform(0.5, 1.0)),
            delay=float(rng.uniform(0.0, 0.006)),
        ),
        human=HumanConfig(
            stiffness=[float(10 ** rng.uniform(3.0, 4.7))],
            phase_lag_deg=float(rng.uniform(-60.0, -5.0)),
        ),
    )
    limit = max_stable_bandwidth(
        scenario.one_dof_compliance(), scenario.exact_human()
    ).bandwidth
    if not math.isfinite(limit):
        limit = 10.0
    # Either side of the limit, never within 15 % of it.
    factor = rng.choice([rng.uniform(0.3, 0.85), rng.uniform(1.15, 2.5)])
    return scenario.with_bandwidth(float(factor * limit))


@pytest.mark.slow
def test_margin_sign_matches_closed_loop_eigenvalues_on_random_cases():
    rng = np.random.default_rng(20261213)
    checked = stable_cases = 0
    for _ in range(24):
        scenario = _random_scenario(rng)
        realized = scenario.realized_human()
        opened = MakeTestbedDiagram(
            scenario, open_human_loop=True, human_stiffness=realized
        )
        C_H = human_side_compliance(opened.diagram, opened.create_context())
        realized_margin = human_phase_margin(C_H, realized)
        exact_margin = human_phase_margin(C_H, scenario.exact_human())

        closed = MakeTestbedDiagram(scenario, human_stiffness=realized)
        loop = LinearizePorts(
            closed.diagram,
            closed.create_context(),
            "human_equilibrium_position",
            "position",
        )
        eigenvalues = np.linalg.eigvals(loop.A)
        stable = bool(np.max(eigenvalues.real) < 0)
        assert realized_margin.stable == stable, (
            scenario,
            realized_margin,
            eigenvalues,
        )
        assert realized.accuracy().max_phase_error_deg < REALIZATION_PHASE_ACCURACY_DEG
        np.testing.assert_allclose(
            realized_margin.margin_deg,
            exact_margin.margin_deg,
            atol=realized.accuracy().max_phase_error_deg,
        )
        checked += 1
        stable_cases += stable
    assert checked == 24
    assert 4 <= stable_cases <= 20  # both verdicts are exercised


def _peak_speed(scenario, realized, duration=12.0, window=2.0):
    """Peak |velocity| in the first and last `window` s after a 0.01 m/s kick."""
    testbed = MakeTestbedDiagram(scenario, human_stiffness=realized)
    context = testbed.create_context()
    testbed.plant.SetVelocities(
        testbed.plant.GetMyMutableContextFromRoot(context), [0.01]
    )
    simulator = Simulator(testbed.diagram, context)
    velocity = testbed.diagram.GetOutputPort("velocity")
    times = np.arange(0.01, duration + 1e-9, 0.01)
    speeds = []
    for t in times:
        simulator.AdvanceTo(t)
        speeds.append(abs(velocity.Eval(context)[0]))
    speeds = np.array(speeds)
    return speeds[times <= window].max(), speeds[times > duration - window].max()


@pytest.mark.slow
def test_simulation_decays_below_and_grows_above_the_bandwidth_limit():
    scenario = LoadScenario("testbed_1dof.yaml", schema=TestbedScenario)
    exact_limit = max_stable_bandwidth(
        scenario.one_dof_compliance(), scenario.exact_human()
    ).bandwidth
    # One spring for all runs, centred at the crossover at the limit.
    realized = scenario.with_bandwidth(exact_limit).realized_human()
    limit = max_stable_bandwidth(TestbedCompliance(scenario), realized).bandwidth
    early, late = _peak_speed(scenario.with_bandwidth(0.9 * limit), realized)
    assert late < 0.1 * early, (early, late)
    early, late = _peak_speed(scenario.with_bandwidth(1.1 * limit), realized)
    assert late > 10.0 * early, (early, late)
