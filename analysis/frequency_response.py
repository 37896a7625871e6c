"""The human-side compliance of the simulated closed loop, measured.

Runs a scenario with a multisine probe on one backpack axis (ProbeConfig,
exo_drake.frequency.probe), and from the logged probe force F and backpack
displacement X over whole probe periods estimates G = X/F at each excited
frequency, then C_H = G / (1 - G K_r) with K_r the operator spring's own
(discrete, ZOH) stiffness on that axis, and the human phase margin of C_H
against the scenario's ComplexStiffnessHuman. This is the frequency
response of the same diagram that is simulated (its local linearization at
the probe's small amplitude), not an analytic linearization.
"""

import argparse
from dataclasses import dataclass

import control
import numpy as np

from exo_drake.analysis._common import print_figures
from exo_drake.frequency.margins import human_phase_margin
from exo_drake.frequency.probe import PROBE_AXES
from exo_drake.human.stiffness import ComplexStiffnessHuman

__all__ = ["MeasuredCompliance", "estimate_compliance", "measure"]


@dataclass(frozen=True)
class MeasuredCompliance:
    axis: str
    omega: np.ndarray  # rad/s, the excited frequencies
    parallel: np.ndarray  # G = X / F (exoskeleton with the operator's spring)
    compliance: np.ndarray  # C_H(j omega)
    margin_deg: float  # human phase margin against the exact human
    crossover_rad_s: float

    def frd(self):
        return control.frd(self.compliance, self.omega)


def _spring_response(scenario, axis, omega):
    """K_r(e^{j w T}) of the simulated (ZOH-discrete) operator spring."""
    from exo_drake.frequency.exo_linearization import DiscreteSpring
    from exo_drake.human.stiffness import HumanSpring

    spring = HumanSpring(scenario.backpack_springs(), period=scenario.plant.time_step)
    system = spring.axis_state_space(axis).to_control()
    return DiscreteSpring(system).stiffness_response(omega)


def estimate_compliance(log, scenario, *, periods=2):
    """MeasuredCompliance from a probed run's log (the last `periods` whole
    probe periods: the earlier ones hold the start-up transient)."""
    probe = scenario.probe
    axis = PROBE_AXES.index(probe.axis)
    name = PROBE_AXES[axis]
    period = 1.0 / probe.base_frequency_hz
    end = log.time[-1]
    start = end - periods * period
    if start < probe.start + period:
        raise ValueError(
            f"simulation.duration must exceed probe.start + {periods + 1} probe "
            f"periods ({probe.start + (periods + 1) * period:g} s)"
        )
    window = (log.time > start + 1e-9) & (log.time <= end + 1e-9)
    t = log.time[window]
    force = log[f"probe_{name}"][window]
    displacement = log[f"pose_error_{name}"][window]
    omega = probe.frequencies_rad_s()
    basis = np.exp(-1j * np.outer(omega, t))  # DFT at the excited frequencies
    F, X = basis @ force, basis @ (displacement - displacement.mean())
    G = X / F
    K_r = _spring_response(scenario, axis, omega)
    C_H = G / (1.0 - G * K_r)
    human = ComplexStiffnessHuman(
        scenario.human.stiffness[axis], scenario.human.phase_lag_deg
    )
    margin = human_phase_margin(control.frd(C_H, omega), human, omega=omega)
    return MeasuredCompliance(
        name, omega, G, C_H, margin.margin_deg, margin.crossover_rad_s
    )


def measure(scenario_file, axis, *, amplitude=None, bandwidth=None):
    """Simulates the scenario with the probe on `axis`; MeasuredCompliance."""
    from exo_drake.diagrams.exo_scenario import LoadExoScenario
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    scenario = LoadExoScenario(scenario_file)
    scenario.probe.axis = axis
    if amplitude is not None:
        scenario.probe.amplitude = amplitude
    if bandwidth is not None:
        scenario.controller.bandwidth = bandwidth
    scenario.operator.keyframes = scenario.operator.keyframes[:1]  # stand still
    scenario.simulation.duration = (
        scenario.probe.start + 3.0 / scenario.probe.base_frequency_hz
    )
    scenario.simulation.log_period = scenario.plant.time_step
    scenario.simulation.meshcat_replay = False
    scenario.validate()
    log, _ = SimulateScenario(scenario)
    return estimate_compliance(log, scenario)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default="exo_vi_d4_shared_slow.yaml")
    parser.add_argument("--axis", default="ty", choices=PROBE_AXES)
    parser.add_argument("--amplitude", type=float)
    parser.add_argument("--bandwidth", type=float, help="override lambda, rad/s")
    args = parser.parse_args(argv)
    result = measure(
        args.scenario, args.axis, amplitude=args.amplitude, bandwidth=args.bandwidth
    )
    print_figures(
        {
            f"measured_margin_deg_{result.axis}": result.margin_deg,
            f"measured_crossover_rad_s_{result.axis}": result.crossover_rad_s,
        }
    )
    return result


if __name__ == "__main__":
    main()
