import os

os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

# The same examples every run, and no example database written into the
# tree (.hypothesis/): a property test's verdict does not change between
# runs of one commit.
settings.register_profile("exo_drake", derandomize=True, database=None)
settings.load_profile("exo_drake")

# One BLAS thread per test worker: `make test` runs one worker per core
# (analysis._common.single_threaded_blas has the measurement).
from exo_drake.analysis._common import single_threaded_blas  # noqa: E402

single_threaded_blas()


@pytest.fixture(scope="session")
def standing_linearizer():
    """The VI-D.4 variant's loop (alpha0 3, payload, whole-load contact, all
    three sagittal axes amplified) settled standing, ready to linearize."""
    from exo_drake.diagrams.exo_station import MakeExoLoopLinearizer

    return MakeExoLoopLinearizer("vi_d4_shared_slow.yaml")


@pytest.fixture
def edited_description(tmp_path):
    """A factory: edited_description(edit, machine="exo_p5", name=...)
    writes a copy of models/<machine>.yaml under tmp_path, its model file
    path made absolute, after `edit(data)` changed the loaded YAML (a dict),
    and returns the file's path."""
    from pydrake.common.yaml import yaml_dump, yaml_load

    from exo_drake.resources import models_path

    def write(edit=None, machine="exo_p5", name="edited.yaml"):
        data = yaml_load(filename=str(models_path() / f"{machine}.yaml"))
        data["model"] = str(models_path() / data["model"])
        if edit is not None:
            edit(data)
        path = tmp_path / name
        path.write_text(yaml_dump(data))
        return path

    return write
