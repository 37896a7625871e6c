"""A scenario text's syntax and value types, checked before Drake reads it.

Drake's yaml_load_typed reports a malformed file with PyYAML's multi-line
trace, a wrong type without the key ("could not convert string to float:
'three'"), and accepts a quoted number ("3.0") as a float. This pass reads
the same text with PyYAML and walks it against the scenario dataclasses:
an error names the key path, the value and the type it must have. Keys
the schema does not know, and values of Drake's own config types, are left
to yaml_load_typed.
"""

import dataclasses
import re
import typing

import yaml

__all__ = ["check_scenario_text"]


class _Loader(yaml.SafeLoader):
    """YAML 1.1 as Drake reads it: 1e-3 (no dot) is a float too."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?$"),
    list("-+0123456789."),
)


def check_scenario_text(schema, *, filename=None, data=None, child_name=None):
    """Raises ValueError (one line) for malformed YAML or a value of the
    wrong type in a scenario file or text of dataclass `schema`."""
    try:
        if filename is not None:
            with open(filename, "rb") as f:
                node = yaml.load(f, Loader=_Loader)
        else:
            node = yaml.load(data, Loader=_Loader)
    except yaml.YAMLError as e:
        where = getattr(e, "problem_mark", None)
        at = f" at line {where.line + 1}, column {where.column + 1}" if where else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ValueError(f"malformed YAML{at}: {problem}") from None
    if child_name is not None and isinstance(node, dict):
        node = node.get(child_name)
    if node is not None and not isinstance(node, dict):
        raise ValueError(f"a scenario must be a mapping of sections, got {node!r}")
    _check_fields(schema, node or {}, "")


def _check_fields(schema, node, prefix):
    hints = typing.get_type_hints(schema)
    for key, value in node.items():
        if key in hints:
            _check_value(hints[key], value, f"{prefix}{key}")


def _check_value(kind, value, path):
    if dataclasses.is_dataclass(kind):
        if not isinstance(value, dict):
            raise ValueError(f"{path} must be a mapping, got {value!r}")
        _check_fields(kind, value, f"{path}.")
        return
    if typing.get_origin(kind) is list:
        if not isinstance(value, list):
            raise ValueError(f"{path} must be a list, got {value!r}")
        (item,) = typing.get_args(kind) or (None,)
        for i, entry in enumerate(value):
            _check_value(item, entry, f"{path}[{i}]")
        return
    expected = {float: "a number", int: "an integer", bool: "true or false"}
    if kind in expected:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if kind is int:
            ok = isinstance(value, int) and not isinstance(value, bool)
        if kind is bool:
            ok = isinstance(value, bool)
        if not ok:
            raise ValueError(f"{path} must be {expected[kind]}, got {value!r}")
    elif kind is str and not isinstance(value, str):
        raise ValueError(f"{path} must be a string, got {value!r}")
