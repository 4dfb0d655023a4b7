"""fricxr: elastomer friction on rough surfaces (the DIK/Klüppel model) on labelled xarray data."""

from __future__ import annotations

__version__ = "0.1.0"

from .errors import (  # noqa: E402
    DataQualityWarning,
    ExtrapolationWarning,
    FitError,
    FitWarning,
    FricxrError,
    FricxrTypeError,
    FricxrValueError,
    FricxrWarning,
    ModelError,
    ReadError,
    SchemaError,
    UnitError,
)
from .schema import validate, to_canonical_units  # noqa: E402
from . import schema, units  # noqa: E402
from .accessor import register as _register_accessor  # noqa: E402

_register_accessor()

__all__ = [
    "__version__", "validate", "to_canonical_units", "schema", "units",
    "FricxrError", "FricxrValueError", "FricxrTypeError", "SchemaError", "UnitError",
    "ReadError", "FitError", "ModelError", "FricxrWarning", "DataQualityWarning",
    "ExtrapolationWarning", "FitWarning",
]

_SUBMODULES = {"io", "dma", "surface", "friction", "plot", "datasets", "fitresult", "pipeline", "accessor", "cli"}


def __getattr__(name):
    """Import the stage modules on first use (``fricxr.dma``, ``fricxr.surface``, ...)."""
    import importlib

    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    if name == "open_dataset":
        from .io import open_dataset

        return open_dataset
    raise AttributeError(f"module 'fricxr' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _SUBMODULES | {"open_dataset"})
