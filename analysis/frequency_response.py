"""The human-side compliance of the simulated closed loop, measured.

Runs a scenario with a multisine probe on one backpack axis (ProbeConfig,
exo_drake.frequency.probe), and from the logged probe force F and backpack
displacement X over whole probe periods estimates G = X/F at each excited
frequency, then the human-side compliance (Definition 1) C_H = G / (1 - G
K_r) with K_r the operator spring's own (discrete, ZOH) stiffness on that
axis (exo_drake.frequency.exo_linearization.compliance_from_closed_loop, as
the linearization computes it), and the human phase margin (Definition 2)
of C_H against the scenario's ComplexStiffnessHuman. This is the frequency
response of the same diagram that is simulated (its local linearization at
the probe's small amplitude), not an analytic linearization.
"""

from dataclasses import dataclass

import control
import numpy as np

from exo_drake.analysis._common import (
    add_scenario_text_argument,
    print_figures,
    program_main,
)
from exo_drake.frequency.exo_linearization import (
    DiscreteSpring,
    compliance_from_closed_loop,
)
from exo_drake.frequency.margins import human_phase_margin
from exo_drake.human.stiffness import ComplexStiffnessHuman, HumanSpring
from exo_drake.math.spatial_force import BACKPACK_AXES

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
    spring = HumanSpring(scenario.backpack_springs(), period=scenario.plant.time_step)
    system = spring.axis_state_space(axis).to_control()
    return DiscreteSpring(system).stiffness_response(omega)


def estimate_compliance(log, scenario, *, periods=2):
    """MeasuredCompliance from a probed run's log (the last `periods` whole
    probe periods: the earlier ones hold the start-up transient)."""
    probe = scenario.probe
    axis = BACKPACK_AXES.index(probe.axis)
    name = BACKPACK_AXES[axis]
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
    C_H = compliance_from_closed_loop(G, _spring_response(scenario, axis, omega))
    human = ComplexStiffnessHuman(
        scenario.human.stiffness[axis], scenario.human.phase_lag_deg
    )
    margin = human_phase_margin(control.frd(C_H, omega), human, omega=omega)
    return MeasuredCompliance(
        name, omega, G, C_H, margin.margin_deg, margin.crossover_rad_s
    )


def measure(scenario_file, axis, *, amplitude=None, bandwidth=None, scenario_text=None):
    """Simulates the scenario with the probe on `axis`; MeasuredCompliance."""
    from dataclasses import replace

    from exo_drake.diagrams.scenario import LoadScenario, ScenarioOverrides
    from exo_drake.diagrams.simulate_exo import SimulateScenario

    probe = dict(axis=axis)
    if amplitude is not None:
        probe["amplitude"] = float(amplitude)
    loaded = LoadScenario(
        scenario_file, data=[scenario_text, ScenarioOverrides(probe=probe)]
    )
    # The run's settings that follow from the loaded probe, as a new
    # scenario (the loaded one is left as it is).
    scenario = replace(
        loaded,
        operator=replace(loaded.operator, keyframes=loaded.operator.keyframes[:1]),
        simulation=replace(
            loaded.simulation,
            duration=loaded.probe.start + 3.0 / loaded.probe.base_frequency_hz,
            log_period=loaded.plant.time_step,
            meshcat_replay=False,
        ),
    )
    if bandwidth is not None:
        scenario = replace(
            scenario,
            controller=replace(scenario.controller, bandwidth=float(bandwidth)),
        )
    log, _ = SimulateScenario(scenario)
    return estimate_compliance(log, scenario)


def add_arguments(parser):
    """The command-line options (`exo-drake frequency-response` takes the
    same)."""
    parser.add_argument(
        "--scenario", default="vi_d4_shared_slow.yaml", help="exo scenario"
    )
    parser.add_argument(
        "--axis", default="ty", choices=BACKPACK_AXES, help="probed backpack axis"
    )
    parser.add_argument("--amplitude", type=float, help="override probe.amplitude")
    parser.add_argument("--bandwidth", type=float, help="override lambda, rad/s")
    add_scenario_text_argument(parser)
    return parser


def run_from_args(args):
    result = measure(
        args.scenario,
        args.axis,
        amplitude=args.amplitude,
        bandwidth=args.bandwidth,
        scenario_text=args.scenario_text,
    )
    print_figures(
        {
            f"measured_margin_deg_{result.axis}": result.margin_deg,
            f"measured_crossover_rad_s_{result.axis}": result.crossover_rad_s,
        }
    )
    return result


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
