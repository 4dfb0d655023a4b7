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

__all__ = ["PHYSICAL_RANGES", "PARAMETER_UNITS", "PLAUSIBLE_RANGES", "MU_BOUND", "check_parameter", "implausible"]


_INF = float("inf")

#: name -> (low, high, low_inclusive, high_inclusive, meaning); every parameter must
#: also be finite.  One table for every model and fit of fricxr.
PHYSICAL_RANGES: dict[str, tuple[float, float, bool, bool, str]] = {
    "b": (0.0, _INF, False, False, "excitation-depth factor (THEORY.md §4.2)"),
    "tau0": (0.0, _INF, False, False, "interfacial shear strength [Pa]"),
    "vc": (0.0, _INF, False, False, "critical velocity of adhesion [m/s]"),
    "modulus_ratio": (0.0, _INF, False, False, "modulus step E_inf/E_0"),
    "n": (0.0, 0.5, False, True, "adhesion exponent n = (1 - m)/(2 - m)"),
    "m": (0.0, 1.0, False, False, "slope of the relaxation spectrum"),
    "storage_modulus": (0.0, _INF, False, False, "storage modulus [Pa]"),
    "equilibrium_modulus": (0.0, _INF, False, False, "equilibrium modulus [Pa]"),
    "relaxation_strength": (0.0, _INF, True, False, "Prony relaxation strength [Pa]"),
    "relaxation_time": (0.0, _INF, False, False, "relaxation time [s]"),
    "temperature": (-273.15, _INF, False, False, "temperature [degC]"),
    "reference_temperature": (-273.15, _INF, False, False, "reference temperature [degC]"),
    "pressure": (0.0, _INF, False, False, "nominal pressure [Pa]"),
    "velocity": (0.0, _INF, False, False, "sliding velocity [m/s]"),
    "D1": (2.0, 3.0, True, False, "fractal dimension of the mesoscopic range"),
    "D2": (2.0, 3.0, True, False, "fractal dimension of the microscopic range"),
    "D": (2.0, 3.0, True, False, "fractal dimension"),
    "xi_perp": (0.0, _INF, False, False, "vertical cut-off length [m]"),
    "xi_par": (0.0, _INF, False, False, "lateral cut-off length [m]"),
    "lambda2": (0.0, _INF, False, False, "cross-over length [m]"),
    "s": (0.0, _INF, False, False, "affine summit parameter"),
    "sigma_hd": (0.0, _INF, False, False, "standard deviation of the height distribution [m]"),
    "poisson": (0.0, 0.5, True, True, "Poisson ratio"),
    "wavenumber": (0.0, _INF, False, False, "wavenumber [1/m]"),
    "gamma": (0.0, 1.0, True, True, "weight of Persson's area correction S = gamma + (1 - gamma) P^2"),
    # surface: sampling, lags and the fixed point of the summit map
    "rms_slope": (0.0, _INF, False, False, "rms slope of the surface [1]"),
    "dx": (0.0, _INF, False, False, "sampling step [m]"),
    "lag": (0.0, _INF, False, False, "lateral lag [m]"),
    "z_max": (-_INF, _INF, False, False, "fixed point of the summit map [m]"),
    "max_fraction": (0.0, 1.0, False, True, "largest lag as a fraction of the line length"),
}


#: canonical unit of each parameter of :data:`PHYSICAL_RANGES` (what a plain number means;
#: a labelled scalar, a DataArray with ``attrs["units"]`` or a string such as ``"12.3 kPa"``
#: is converted to it by :func:`check_parameter`).
PARAMETER_UNITS: dict[str, str] = {
    "b": "1", "tau0": "Pa", "vc": "m/s", "modulus_ratio": "1", "n": "1", "m": "1",
    "storage_modulus": "Pa", "equilibrium_modulus": "Pa", "relaxation_strength": "Pa", "relaxation_time": "s",
    "temperature": "degC", "reference_temperature": "degC", "pressure": "Pa", "velocity": "m/s",
    "D1": "1", "D2": "1", "D": "1", "xi_perp": "m", "xi_par": "m", "lambda2": "m", "s": "1", "sigma_hd": "m",
    "poisson": "1", "wavenumber": "1/m", "gamma": "1", "dx": "m", "lag": "m", "z_max": "m", "max_fraction": "1",
}

#: Plausible ranges of fitted parameters (low, high) [canonical unit]: a best value outside
#: them is physically possible but implausible for rubber on a road or lab track and is
#: flagged (``parameter_implausible``) with a warning.  b: Table 4 of the reference study
#: spans 4.5-70 (THEORY.md §0.1); tau0: 5.9e3-4.2e5 Pa there, and no interfacial shear
#: strength of rubber exceeds its ~100 MPa glassy modulus; vc: 2e-5-9e-3 m/s there.
PLAUSIBLE_RANGES: dict[str, tuple[float, float]] = {
    "b": (1.0, 300.0),
    "tau0": (10.0, 1e8),
    "vc": (1e-12, 100.0),
}

#: Largest friction coefficient fricxr reports without a flag (every model and fit).
MU_BOUND = 10.0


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
    if name not in PHYSICAL_RANGES:
        raise SchemaError(f"{label}no physical range is known for parameter {name!r}; known are {sorted(PHYSICAL_RANGES)}.")
    low, high, low_inc, high_inc, meaning = PHYSICAL_RANGES[name]
    if allow is not None:
        low, high, low_inc, high_inc = float(allow[0]), float(allow[1]), True, True
    is_da = isinstance(value, xr.DataArray)
    from .quantity import as_dataarray, magnitude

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
