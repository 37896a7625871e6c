"""Paper Fig. 3: one-parameter tuning, three bandwidths rising to instability.

For each bandwidth lambda: the human compliance H ("Human"), the
human-side compliance C_H of the linearized testbed diagram ("Robot") and
their parallel interconnection 1/(1/C_H + 1/H) ("System"), with the human
phase margin (Definition 2) marked at the human crossover. The fractions of
the maximum stable bandwidth show the margin falling as lambda rises, the
premise of one-parameter tuning (Sec. III-E).
"""

from dataclasses import dataclass

import numpy as np

from exo_drake.analysis._common import add_figure_arguments, program_main, save_figure
from exo_drake.diagrams.scenario import LoadScenario
from exo_drake.diagrams.testbed_1dof import (
    MakeTestbedDiagram,
    TestbedCompliance,
    TestbedScenario,
)
from exo_drake.frequency.margins import (
    human_phase_margin,
    human_side_compliance,
    max_stable_bandwidth,
    unwrapped_phase_deg,
)

#: The three tuning steps, as fractions of the maximum stable bandwidth.
DEFAULT_FRACTIONS = (0.5, 0.9, 1.2)


@dataclass(frozen=True)
class TuningStep:
    bandwidth: float
    robot: np.ndarray  # C_H(j omega)
    human: np.ndarray  # H(j omega)
    system: np.ndarray  # parallel interconnection
    robot_phase_deg: np.ndarray  # unwrapped from low frequency
    margin: object  # HumanPhaseMargin


@dataclass(frozen=True)
class Fig3Data:
    omega: np.ndarray
    max_stable_bandwidth: float
    steps: tuple


def compute_fig3(scenario, fractions=DEFAULT_FRACTIONS, omega=None):
    omega = np.geomspace(1.0, 200.0, 1500) if omega is None else omega
    human = scenario.exact_human()
    limit = max_stable_bandwidth(TestbedCompliance(scenario), human).bandwidth
    steps = []
    for fraction in fractions:
        lam = fraction * limit
        testbed = MakeTestbedDiagram(scenario.with_bandwidth(lam), open_human_loop=True)
        C_H = human_side_compliance(testbed.diagram, testbed.create_context())
        robot = np.squeeze(C_H(1j * omega))
        H = human.compliance(omega)
        margin = human_phase_margin(C_H, human)
        phase = unwrapped_phase_deg(omega, robot)
        steps.append(
            TuningStep(lam, robot, H, 1.0 / (1.0 / robot + 1.0 / H), phase, margin)
        )
    return Fig3Data(omega, limit, tuple(steps))


def plot_fig3(data, axes):
    """Draws each tuning step on a column of a 2 x n array of axes."""
    from exo_drake.frequency.plotting import mark_human_phase_margin, plot_bode

    for column, step in enumerate(data.steps):
        ax_m, ax_p = axes[0, column], axes[1, column]
        plot_bode(ax_m, ax_p, data.omega, step.human, label="Human", color="C2")
        plot_bode(
            ax_m,
            ax_p,
            data.omega,
            step.robot,
            phase_deg=step.robot_phase_deg,
            label="Robot",
            color="C0",
        )
        system_phase = unwrapped_phase_deg(data.omega, step.system)
        plot_bode(
            ax_m,
            ax_p,
            data.omega,
            step.system,
            phase_deg=system_phase,
            label="System",
            color="C3",
            ls="--",
        )
        ax_p.axhline(
            np.degrees(np.angle(step.human[0])) - 180.0, color="0.5", lw=0.8, ls=":"
        )
        mark_human_phase_margin(
            ax_m, ax_p, step.margin, human_magnitude=abs(step.human[0]), color="k"
        )
        ratio = step.bandwidth / data.max_stable_bandwidth
        ax_m.set_title(f"lambda = {step.bandwidth:.2f} rad/s ({ratio:.1f} x limit)")
        ax_m.legend(fontsize=7)
        ax_p.set_ylim(-300, 90)
        for ax in (ax_m, ax_p):
            ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("compliance (m/N)")
    axes[1, 0].set_ylabel("phase (deg)")
    return axes


def run(*, scenario_file=None, out_dir="out", scenario_text=None):
    import matplotlib.pyplot as plt

    scenario = LoadScenario(scenario_file, data=scenario_text, schema=TestbedScenario)
    data = compute_fig3(scenario)
    fig, axes = plt.subplots(2, len(data.steps), figsize=(15, 7), sharex=True)
    plot_fig3(data, axes)
    fig.suptitle(
        "One-parameter tuning; max stable bandwidth "
        f"{data.max_stable_bandwidth:.3f} rad/s"
    )
    fig.tight_layout()
    return save_figure(fig, out_dir, "fig3_tuning.png")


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
