"""List the installed scenarios: each file's name (give it bare to any
command), the machine it runs, whether the Shared-Body Controller is on,
its simulated duration and the first line of its description."""

from exo_drake.analysis._common import program_main


def scenario_rows():
    """(name, machine, controller, duration s, description) per installed
    scenario; the testbed's file is the one-DOF testbed's schema."""
    from pathlib import Path

    from exo_drake.diagrams import installed_scenarios
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.diagrams.testbed_1dof import TestbedScenario

    rows = []
    for path in installed_scenarios():
        lines = path.read_text().splitlines()
        comment = next((ln[1:].strip() for ln in lines if ln.startswith("#")), "")
        if path.name.startswith("testbed"):
            LoadScenario(path.name, schema=TestbedScenario)  # it loads
            rows.append((path.name, "one-DOF testbed", "-", "-", comment))
            continue
        scenario = LoadScenario(path.name)
        rows.append(
            (
                path.name,
                Path(scenario.plant.exoskeleton).stem,
                "on" if scenario.controller.enabled else "off",
                f"{scenario.simulation.duration:g}",
                comment,
            )
        )
    return rows


def add_arguments(parser):
    return parser


def run_from_args(args):
    rows = scenario_rows()
    widths = [max(len(str(r[i])) for r in rows) for i in range(4)]
    for row in rows:
        cells = [str(c).ljust(w) for c, w in zip(row[:4], widths, strict=True)]
        print("  ".join(cells + [row[4]]))
    return rows


def main(argv=None):
    return program_main(__doc__, add_arguments, run_from_args, argv)


if __name__ == "__main__":
    main()
