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

__all__ = [
    "__version__", "validate", "to_canonical_units", "schema", "units",
    "FricxrError", "FricxrValueError", "FricxrTypeError", "SchemaError", "UnitError",
    "ReadError", "FitError", "ModelError", "FricxrWarning", "DataQualityWarning",
    "ExtrapolationWarning", "FitWarning",
]
