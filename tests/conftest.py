import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def standing_linearizer():
    """The VI-D.4 variant's loop (alpha0 3, payload, optimistic contact, all
    three sagittal axes amplified) settled standing, ready to linearize."""
    from exo_drake.diagrams.exoskeleton import MakeExoskeletonDiagram
    from exo_drake.diagrams.scenario import LoadScenario
    from exo_drake.frequency.exo_linearization import ExoLoopLinearizer

    return ExoLoopLinearizer(
        LoadScenario("vi_d4_shared_slow.yaml"),
        make_diagram=MakeExoskeletonDiagram,
    )
