"""Walking a Drake Diagram's tree of systems; values for Python objects."""

from pydrake.common.value import AbstractValue

__all__ = ["leaf_systems", "python_object_value"]


def python_object_value():
    """An AbstractValue for a cache entry whose calc stores a Python object
    (a tuple of arrays): Value[object] holding an empty tuple until the
    first calc. pydrake's nanobind bindings (drake >= 1.52) refuse None as
    a Value[object]'s content."""
    return AbstractValue.Make(())


def leaf_systems(system):
    """Every leaf system of a Diagram, at any depth, in the diagram's order."""
    for child in system.GetSystems():
        if hasattr(child, "GetSystems"):  # a Diagram inside
            yield from leaf_systems(child)
        else:
            yield child
