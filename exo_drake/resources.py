"""Locating the installed models (models/package.xml)."""

from importlib.resources import files
from pathlib import Path

__all__ = ["models_path", "AddExoDrakeModels", "MODELS_PACKAGE"]

#: The ROS-style package name of models/ (package://exo_drake_models/...).
MODELS_PACKAGE = "exo_drake_models"


def models_path() -> Path:
    """The directory holding models/package.xml."""
    return Path(str(files("exo_drake.models")))


def AddExoDrakeModels(package_map):
    """Registers models/ in a Drake PackageMap; returns the package name."""
    if not package_map.Contains(MODELS_PACKAGE):
        package_map.Add(MODELS_PACKAGE, str(models_path()))
    return MODELS_PACKAGE
