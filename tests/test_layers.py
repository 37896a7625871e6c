"""The package's layers, enforced: every import (function-level ones
included) points down.

    models  <-  exo_drake (math <- machine <- human <- control <- frequency)
            <-  diagrams  <-  analysis

and no program of analysis/ imports another program (a module with a
`main()`); only the command table (analysis/cli.py) and `reproduce` (every
experiment in turn) reach them.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Rank of each layer; an import may only reach an equal or lower rank.
LIBRARY_RANKS = {"math": 1.1, "machine": 1.2, "human": 1.3, "control": 1.4}
LIBRARY_RANKS["frequency"] = 1.5
FOLDER_RANKS = {"models": 0.0, "exo_drake": 1.0, "diagrams": 2.0, "analysis": 3.0}
#: Installed names of the top-level folders (pyproject's package-dir).
INSTALLED_FOLDERS = {"diagrams", "analysis", "models"}
#: Modules allowed to import programs: the command table, its runner,
#: `reproduce`, which is by definition every experiment run in turn,
#: `machine_runs`, every experiment of one machine run in turn, and
#: `contact_comparison`, linearize run once per contact model.
COMMAND_TABLE = {"cli", "__main__", "reproduce", "machine_runs", "contact_comparison"}


def module_layer(parts):
    """(rank, name) of a dotted module path as a tuple of its parts."""
    if parts[0] != "exo_drake":
        return None
    if len(parts) > 1 and parts[1] in INSTALLED_FOLDERS:
        return FOLDER_RANKS[parts[1]], parts[1]
    if len(parts) > 1 and parts[1] in LIBRARY_RANKS:
        return LIBRARY_RANKS[parts[1]], f"exo_drake.{parts[1]}"
    return FOLDER_RANKS["exo_drake"], "exo_drake"


def file_module(root, path):
    """The installed dotted name of a source file under root."""
    rel = path.relative_to(root).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"]
    if parts[0] in INSTALLED_FOLDERS:
        parts = ["exo_drake", *parts]
    return tuple(parts)


def imported_modules(tree):
    """(line, dotted names) of every import statement in a module's tree:
    `from a import b` names both a.b (b may be a module) and a."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, [alias.name]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                yield node.lineno, ["<relative>"]
            elif node.module:
                names = [f"{node.module}.{alias.name}" for alias in node.names]
                yield node.lineno, [*names, node.module]


def is_program(path):
    tree = ast.parse(path.read_text())
    return any(isinstance(n, ast.FunctionDef) and n.name == "main" for n in tree.body)


def layer_violations(root):
    """Every import in root's layered folders that runs up, as text lines."""
    root = Path(root)
    files = [
        f for folder in FOLDER_RANKS for f in sorted((root / folder).rglob("*.py"))
    ]
    programs = {
        file_module(root, f)
        for f in files
        if root / "analysis" in f.parents and is_program(f)
    }
    found = []
    for f in files:
        here = file_module(root, f)
        for line, names in imported_modules(ast.parse(f.read_text())):
            problems = (import_problem(here, name, programs) for name in names)
            problem = next((p for p in problems if p), None)
            if problem:
                found.append(f"{f.relative_to(root)}:{line} imports {problem}")
    return found


def import_problem(here, name, programs):
    """What is wrong with module `here` importing `name`, or None."""
    if name == "<relative>":
        return "relatively (use absolute imports)"
    target = tuple(name.split("."))
    layer = module_layer(target)
    if layer is None:
        return None
    if layer[0] > module_layer(here)[0]:
        return f"{name} (layer {layer[1]} is above this one)"
    if target in programs and here[-1] not in COMMAND_TABLE and target != here:
        return f"{name} (a program imports a program)"
    return None


def test_every_import_points_down_the_layers():
    violations = layer_violations(ROOT)
    assert violations == [], "\n".join(violations)


@pytest.mark.parametrize(
    ("folder", "source", "fragment"),
    [
        ("exo_drake/machine", "from exo_drake.diagrams import x", "diagrams"),
        ("exo_drake/math", "def f():\n    import exo_drake.control.sbc.lp", "control"),
        ("diagrams", "from exo_drake.analysis.cli import main", "analysis"),
        ("analysis", "from exo_drake.analysis import other", "program"),
        ("exo_drake", "from . import resources", "relative"),
    ],
)
def test_a_violating_import_is_reported(tmp_path, folder, source, fragment):
    for name in FOLDER_RANKS:
        (tmp_path / name).mkdir()
    (tmp_path / "analysis" / "other.py").write_text("def main():\n    pass\n")
    (tmp_path / folder).mkdir(parents=True, exist_ok=True)
    (tmp_path / folder / "bad.py").write_text(source + "\n")
    violations = layer_violations(tmp_path)
    assert len(violations) == 1, violations
    assert fragment in violations[0]


#: Drake's lookups of a subsystem or port by its name.
NAME_LOOKUPS = {
    "GetSubsystemByName",
    "HasSubsystemNamed",
    "GetInputPort",
    "GetOutputPort",
    "HasInputPort",
    "HasOutputPort",
}


def named_lookups(source):
    """(line, method) of every call of a NAME_LOOKUPS method with a string
    literal argument: a dependency on how some diagram named its parts,
    which no import shows."""
    return [
        (node.lineno, node.func.attr)
        for node in ast.walk(ast.parse(source))
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Attribute)
        and node.func.attr in NAME_LOOKUPS
        and any(
            isinstance(a, ast.Constant) and isinstance(a.value, str) for a in node.args
        )
    ]


def test_the_library_looks_up_no_subsystem_or_port_by_a_name_it_spells():
    """exo_drake/ takes the systems and ports it needs as handles (the
    linearizer: ExoStation's controller, amplification, operator_spring,
    monitor, wrench_perturbation_input, pose_error_output); a system's own
    ports come from the getters of the ports it declares."""
    found = {
        str(path.relative_to(ROOT)): hits
        for path in sorted((ROOT / "exo_drake").rglob("*.py"))
        if (hits := named_lookups(path.read_text()))
    }
    assert not found, found
    # And the check finds one.
    assert named_lookups('d.GetSubsystemByName("shared_body_controller")') == [
        (1, "GetSubsystemByName")
    ]


def scenario_shaped_dicts(source, sections):
    """(line, keys) of each dict (a literal, or a dict() call's keywords)
    with two or more of `sections` as keys: a scenario's sections spelled
    out, an override of them."""
    hits = []
    for node in ast.walk(ast.parse(source)):
        keys = []
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "dict":
            keys = [k.arg for k in node.keywords]
        elif isinstance(node, ast.Dict):
            keys = [k.value for k in node.keys if isinstance(k, ast.Constant)]
        named = sorted(set(keys) & sections)
        if len(named) >= 2:
            hits.append((node.lineno, named))
    return hits


def test_the_library_spells_no_scenario_sections():
    """exo_drake/ takes a loaded scenario's typed sections; the overrides a
    linearization needs (diagrams.loop_scenario) and every other spelling
    of the scenario's keys live in the diagrams layer that defines it."""
    import dataclasses

    from exo_drake.diagrams.exo_scenario import ExoScenario

    sections = {f.name for f in dataclasses.fields(ExoScenario)}
    found = {
        str(path.relative_to(ROOT)): hits
        for path in sorted((ROOT / "exo_drake").rglob("*.py"))
        if (hits := scenario_shaped_dicts(path.read_text(), sections))
    }
    assert not found, found
    # And the check finds the overrides where they live.
    moved = (ROOT / "diagrams" / "loop_scenario.py").read_text()
    assert scenario_shaped_dicts(moved, sections)
