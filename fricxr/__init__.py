"""fricxr: elastomer friction on rough surfaces (the DIK/Klüppel model) on labelled xarray data."""

from __future__ import annotations

from ._version import __version__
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
    OutputExistsError,
    WriteError,
)
from .schema import check_parameter, conform, validate, to_canonical_units  # noqa: E402
from . import constructors, schema, units  # noqa: E402
from .accessor import register as _register_accessor  # noqa: E402
from ._warmup import warm_up  # noqa: E402

_register_accessor()

__all__ = [
    "__version__", "warm_up", "validate", "conform", "check_parameter", "to_canonical_units", "schema", "constructors", "units",
    "open_dataset", "open_datatree", "to_netcdf", "WriteError", "OutputExistsError",
    "FricxrError", "FricxrValueError", "FricxrTypeError", "SchemaError", "UnitError",
    "ReadError", "FitError", "ModelError", "FricxrWarning", "DataQualityWarning",
    "ExtrapolationWarning", "FitWarning",
]

_IO_ALIASES = {"open_dataset", "open_datatree", "to_netcdf"}
_SUBMODULES = {"io", "dma", "surface", "friction", "plot", "datasets", "fitresult", "pipeline", "accessor", "cli",
               "uncertainty"}


def __getattr__(name):
    """Import the stage modules on first use (``fricxr.dma``, ``fricxr.surface``, ...)."""
    import importlib

    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    if name in _IO_ALIASES:
        from . import io

        return getattr(io, name)
    raise AttributeError(f"module 'fricxr' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _SUBMODULES | _IO_ALIASES)
