"""The one exception and warning hierarchy of fricxr.

Every error names the variable, file or line concerned, says what is wrong and
how to fix it.  All errors derive from :class:`FricxrError`; the concrete
classes are also ``ValueError`` or ``TypeError`` so that generic handlers keep
working.
"""

from __future__ import annotations


class FricxrError(Exception):
    """Base class of every error raised by fricxr.

    Examples
    --------
    >>> import fricxr
    >>> try:
    ...     fricxr.dma.synthetic_compound(-1.0, 0.5)
    ... except fricxr.errors.FricxrError as exc:             # every fricxr error, one handler
    ...     print(type(exc).__name__, isinstance(exc, ValueError))
    ModelError True
    """


class FricxrValueError(FricxrError, ValueError):
    """A value, array or file content is not acceptable."""


class FricxrTypeError(FricxrError, TypeError):
    """An argument has the wrong type (for example a DataArray where a Dataset is needed)."""


class SchemaError(FricxrValueError):
    """A dataset does not follow the fricxr data model (names, dims, coordinates, signs)."""


class UnitError(FricxrValueError):
    """A unit is missing, unknown or not convertible to the canonical one."""


class ReadError(FricxrValueError):
    """A file cannot be read: missing, empty, truncated or of an unexpected layout."""


class FitError(FricxrValueError):
    """A fit cannot determine its parameters (too few points, no signal, degenerate)."""


class ModelError(FricxrValueError):
    """Inputs of a physical model lie outside its range of validity."""


class FricxrWarning(UserWarning):
    """Base class of fricxr warnings: suspicious but usable data or results.

    Examples
    --------
    >>> import warnings, fricxr
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warnings.warn("3 dropouts", fricxr.errors.DataQualityWarning)
    >>> issubclass(caught[0].category, fricxr.errors.FricxrWarning)
    True
    """


class DataQualityWarning(FricxrWarning):
    """Dropouts, masked points, non-uniform sampling and similar issues in measured data."""


class ExtrapolationWarning(FricxrWarning):
    """A smooth representation was evaluated outside the range of its data."""


class FitWarning(FricxrWarning):
    """A fit converged but is poorly determined (parameter at a bound, large errors)."""


class WriteError(FricxrError, OSError):
    """A file cannot be written (missing folder, no permission, unsupported content); nothing was replaced."""


class OutputExistsError(WriteError, FileExistsError):
    """The output file exists and ``overwrite=True`` was not given."""


__all__ = [
    "FricxrError",
    "FricxrValueError",
    "FricxrTypeError",
    "SchemaError",
    "UnitError",
    "ReadError",
    "FitError",
    "ModelError",
    "FricxrWarning",
    "DataQualityWarning",
    "ExtrapolationWarning",
    "FitWarning",
    "WriteError",
    "OutputExistsError",
]
