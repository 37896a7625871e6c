import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def standing_linearizer():
    """The VI-D.4 variant's loop (alpha0 3, payload, optimistic contact, all
    three sagittal axes amplified) settled standing, ready to linearize."""
    from exo_drake.diagrams.exoskeleton import MakeExoLoopLinearizer

    return MakeExoLoopLinearizer("vi_d4_shared_slow.yaml")
