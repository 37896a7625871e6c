"""Paper Fig. 2 panels H-K: compliance shaping of the one-DOF testbed.

H: environment-side compliance C_E and actuation compliance C_A = C_E eta.
I: the controller K(s), the desired alpha_hat(s) and realized alpha(s).
J: C_E, the human-side compliance C_H (linearized testbed diagram) and the
   human compliance H.
K: C_E, the reflected human alpha^-1 H and the total X/F_E (eq. 14).
"""

from dataclasses import dataclass

import numpy as np

from exo_drake.analysis._common import add_figure_arguments, program_main, save_figure
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.testbed_1dof import (
    MakeTestbedDiagram,
    TestbedScenario,
)
from exo_drake.frequency.margins import human_side_compliance, unwrapped_phase_deg


@dataclass(frozen=True)
class Fig2Data:
    omega: np.ndarray
    panels: dict  # panel letter -> {label: complex response on omega}


def compute_fig2(scenario, omega=None):
    omega = np.geomspace(0.1, 1000.0, 1500) if omega is None else omega
    s = 1j * omega
    shape = scenario.amplification_shape()
    actuator = scenario.actuator_model()
    human = scenario.exact_human()
    C_E = 1.0 / (scenario.mass * s**2)
    eta = actuator.frequency_response(omega)
    K = shape.controller_tf()(s)
    alpha = shape.realized_amplification_response(omega, actuator)
    testbed = MakeTestbedDiagram(scenario, open_human_loop=True)
    C_H = np.squeeze(
        human_side_compliance(testbed.diagram, testbed.create_context())(s)
    )
    H = human.compliance(omega)
    reflected = H / alpha
    panels = {
        "H": {"C_E": C_E, "C_A = C_E eta": C_E * eta},
        "I": {
            "K": K,
            "alpha_hat": shape.desired_amplification_tf()(s),
            "alpha (realized)": alpha,
        },
        "J": {"C_E": C_E, "C_H (diagram)": C_H, "H (human)": H},
        "K": {
            "C_E": C_E,
            "alpha^-1 H": reflected,
            "X/F_E (eq. 14)": 1.0 / (1.0 / C_E + 1.0 / reflected),
        },
    }
    return Fig2Data(omega, panels)


def plot_fig2(data, axes):
    """Draws the four panels on a 2 x 4 array of axes (magnitude, phase)."""
    from exo_drake.frequency.plotting import plot_bode

    for column, (letter, curves) in enumerate(data.panels.items()):
        ax_m, ax_p = axes[0, column], axes[1, column]
        for label, response in curves.items():
            phase = unwrapped_phase_deg(data.omega, response)
            plot_bode(ax_m, ax_p, data.omega, response, phase_deg=phase, label=label)
        ax_m.set_title(f"Fig. 2.{letter}")
        ax_m.legend(fontsize=7)
        ax_m.grid(True, which="both", alpha=0.3)
        ax_p.grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("magnitude")
    axes[1, 0].set_ylabel("phase (deg)")
    return axes


def run(*, scenario_file=None, out_dir="out", scenario_text=None):
    import matplotlib.pyplot as plt

    scenario = LoadScenario(scenario_file, data=scenario_text, schema=TestbedScenario)
    data = compute_fig2(scenario)
    fig, axes = plt.subplots(2, 4, figsize=(16, 7), sharex=True)
    plot_fig2(data, axes)
    fig.tight_layout()
    return save_figure(fig, out_dir, "fig2_shaping.png")


def add_arguments(parser):
    """The command-line options (`exo-drake figures` takes the same)."""
    return add_figure_arguments(parser)


def run_from_args(args):
    path = run(
        scenario_file=args.scenario, out_dir=args.out, scenario_text=args.scenario_text
    )
    print(path)
    return path


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
