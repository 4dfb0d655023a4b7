"""Physical ranges of model and fit parameters: one table, one check.

Every model (DIK, Persson) and every fit checks its scalar or array
parameters here before computing, so that an excitation-depth factor of -1,
an adhesion exponent of 0.7 or a temperature below absolute zero gives a
:class:`~fricxr.errors.ModelError` naming the parameter, the allowed range
and the fix, rather than NaN or a silent nonsense result.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .errors import FricxrTypeError, ModelError, SchemaError
from .quantity import as_dataarray, magnitude
from .registry import MU_BOUND, PARAMETER_UNITS, PHYSICAL_RANGES, PLAUSIBLE_RANGES

#: the tables live in the leaf module :mod:`fricxr.registry`

__all__ = ["PHYSICAL_RANGES", "PARAMETER_UNITS", "PLAUSIBLE_RANGES", "MU_BOUND", "check_parameter", "implausible"]


def implausible(name: str, value) -> bool:
    """True if a finite ``value`` of ``name`` lies outside :data:`PLAUSIBLE_RANGES` (NaN: False).

    >>> implausible("b", 758.0), implausible("b", 7.0), implausible("b", float("nan"))
    (True, False, False)
    """
    low, high = PLAUSIBLE_RANGES[name]
    arr = np.asarray(value, dtype=float)
    return bool(np.any(np.isfinite(arr) & ((arr < low) | (arr > high))))


def _range_text(low, high, low_inc, high_inc):
    return f"{'[' if low_inc else '('}{low:g}, {high:g}{']' if high_inc else ')'}"


def check_parameter(name: str, value, *, allow: tuple[float, float] | None = None, what: str | None = None,
                    scalar: bool = False):
    """Check a model or fit parameter against :data:`PHYSICAL_RANGES`.

    Parameters
    ----------
    name : str
        Parameter name (a key of :data:`PHYSICAL_RANGES`).
    value : float, array or DataArray
        The value(s); NaN and inf are rejected.
    allow : (low, high), optional
        Explicitly allowed closed range replacing the physical one (e.g.
        ``allow=(0, 1)`` for an adhesion exponent outside the model's range).
    what : str, optional
        Context for the message (e.g. ``"simulate"``).
    scalar : bool
        Require one number and return it as a float.

    Returns
    -------
    numpy.ndarray, DataArray or float
        ``value`` as float in the canonical unit of :data:`PARAMETER_UNITS` (a DataArray
        stays a DataArray; units attrs and strings such as ``"50 degF"`` are converted).

    Raises
    ------
    ModelError
        Naming the parameter, the offending value, the allowed range and the fix.

    Examples
    --------
    >>> float(check_parameter("b", 10.0))
    10.0
    >>> check_parameter("reference_temperature", "50 degF", scalar=True)
    10.0
    >>> check_parameter("n", 0.7)
    Traceback (most recent call last):
    ...
    fricxr.errors.ModelError: n = 0.7 is outside (0, 0.5] (adhesion exponent n = (1 - m)/(2 - m)); ...
    """
    label = f"{what}: " if what else ""
    if not isinstance(name, str) or name not in PHYSICAL_RANGES:
        raise SchemaError(f"{label}no physical range is known for parameter {str(name)[:40]!r}; known are {sorted(PHYSICAL_RANGES)}.")
    low, high, low_inc, high_inc, meaning = PHYSICAL_RANGES[name]
    if allow is not None:
        low, high, low_inc, high_inc = float(allow[0]), float(allow[1]), True, True
    is_da = isinstance(value, xr.DataArray)
    unit = PARAMETER_UNITS.get(name, "1")
    try:
        if is_da:
            value = as_dataarray(value, name, unit, what=what or "check_parameter")
            arr = np.asarray(value.values, dtype=float)
        else:
            arr = magnitude(value, unit, name=name, what=what or "check_parameter")
    except FricxrTypeError:
        raise ModelError(f"{label}{name} = {value!r} is not a number; give a float ({meaning}).") from None
    if scalar and arr.size != 1:
        raise ModelError(f"{label}{name}: give one number ({meaning}), not {arr.size} values {arr.ravel()[:3].tolist()}.")
    bad = ~np.isfinite(arr)
    if np.any(bad):
        raise ModelError(f"{label}{name} contains NaN or inf ({arr[bad].ravel()[:3]}); give finite values ({meaning}).")
    below = arr < low if low_inc else arr <= low
    above = arr > high if high_inc else arr >= high
    out_of_range = below | above
    if np.any(out_of_range):
        sample = arr[out_of_range].ravel()
        shown = f"{sample[0]:g}" if sample.size == 1 else f"{sample[:3].tolist()}"
        fix = " or pass allow=(low, high) to accept it explicitly" if name in ("n", "m") else ""
        raise ModelError(f"{label}{name} = {shown} is outside {_range_text(low, high, low_inc, high_inc)} ({meaning}); "
                         f"check the value and its unit{fix}.")
    if scalar:
        return float(arr.reshape(()))
    return value if is_da else arr
