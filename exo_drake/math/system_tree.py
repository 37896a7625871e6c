"""Walking a Drake Diagram's tree of systems."""

__all__ = ["leaf_systems"]


def leaf_systems(system):
    """Every leaf system of a Diagram, at any depth, in the diagram's order."""
    for child in system.GetSystems():
        if hasattr(child, "GetSystems"):  # a Diagram inside
            yield from leaf_systems(child)
        else:
            yield child
