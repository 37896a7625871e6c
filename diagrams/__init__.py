"""Diagram definitions: typed scenario files (*.yaml) and their builders.

Installed as the subpackage exo_drake.diagrams.
"""

from pathlib import Path

#: The folder of the installed scenario files.
SCENARIOS_DIR = Path(__file__).resolve().parent


def resolve_scenario_path(filename):
    """The path of a scenario file: a path as given, or a bare file name
    (no folder part) of an installed scenario. A path with a folder part
    that does not exist is an error, never an installed file's namesake."""
    path = Path(filename)
    if path.exists() or path.parent != Path("."):
        return path
    installed = SCENARIOS_DIR / path.name
    return installed if installed.exists() else path


def installed_scenarios():
    """The installed scenario files (diagrams/*.yaml), sorted by name."""
    return sorted(SCENARIOS_DIR.glob("*.yaml"))
