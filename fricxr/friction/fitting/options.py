"""The options of :func:`fricxr.friction.fitting.fit`, held once (THEORY.md §8).

:class:`FitOptions` holds how a fit is done (residuals, ranges, bounds,
profile grid, what to do with undeterminable cases) and, as ``model``, the
:class:`~fricxr.friction.dik.options.SimulateOptions` of the simulation behind the
fitting basis.  ``fit(..., options=..., **overrides)`` goes through
:func:`fricxr.friction.options.resolve_options`: a keyword names a field of
either (no name is shared).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ...errors import FitError, FricxrTypeError
from ...quantity import magnitude
from ...rules import check_fields
from ..dik.options import SimulateOptions
from .inputs import check_range
from .model import RESIDUALS
from .settings import B_RANGE

__all__ = ["FitOptions"]


@dataclasses.dataclass(frozen=True)
class FitOptions:
    """How :func:`~fricxr.friction.fitting.fit` fits b, tau0 and v_c (THEORY.md §8).

    Attributes
    ----------
    residual : {'log', 'linear'}
        Residuals ``ln mu_meas - ln mu_model`` (default) or ``mu_meas - mu_model``.
    velocity_range : (vmin, vmax), dict {'wet': ..., 'dry': ...} or None
        Fit range [m/s]; None entries leave that side open.
    joint : bool
        Fit b, tau0, v_c together (on wet and dry data, or on dry alone).
    vc_bounds : (float, float) or None
        Search interval of v_c [m/s]; None: ``min(1e-9, 1e-4 v_min)`` to 100 m/s.
    b_range : (float, float)
        Search range of b for dry-only data [1].
    condition : str, list of str or None
        The condition of a measurement without a ``condition`` coordinate, or the
        conditions to fit of one with it.
    grid_per_decade : int
        Density of the coarse log10 v_c grid of the profile.
    min_signal : float
        tau0 must exceed this many standard errors for an adhesion signal.
    propagate_b : bool
        Add the uncertainty of b into the errors of tau0, v_c (sequential fit).
    band : float or None
        Confidence level of a delta-method band ``mu_lower``/``mu_upper``.
    errors : {'warn', 'raise'}
        Undeterminable fits give NaN, a flag and a FitWarning, or raise FitError.
    model : SimulateOptions
        Model options of the simulation of the basis (mu_hys with b = 1, A_c/A0).

    Examples
    --------
    >>> opts = FitOptions(residual="linear")
    >>> opts.residual, opts.b_range, opts.model.penetration
    ('linear', (0.1, 1000.0), 'nominal')
    """

    residual: str = "log"
    velocity_range: Any = None
    joint: bool = False
    vc_bounds: Any = None
    b_range: tuple = B_RANGE
    condition: Any = None
    grid_per_decade: int = 20
    min_signal: float = 2.0
    propagate_b: bool = True
    band: Any = None
    errors: str = "warn"
    model: SimulateOptions = SimulateOptions()

    def __post_init__(self):
        set_ = object.__setattr__
        if self.errors not in ("warn", "raise"):
            raise FitError(f"errors={self.errors!r}: use 'warn' or 'raise'.")
        if self.residual not in RESIDUALS:
            raise FitError(f"residual={self.residual!r}: use 'log' or 'linear'.")
        text = f"grid_per_decade={self.grid_per_decade!r}: give a whole number of grid points per decade in [1, 1000]."
        g = _option_number(self.grid_per_decade, text)
        if not (1 <= g <= 1000 and g == int(g)):
            raise FitError(text)
        text = f"min_signal={self.min_signal!r}: give a finite number of standard errors >= 0 (default 2)."
        if not (np.isfinite(_option_number(self.min_signal, text)) and float(self.min_signal) >= 0):
            raise FitError(text)
        text = f"band={self.band!r}: give a confidence level between 0 and 1, e.g. 0.95."
        if self.band is not None and not (0 < _option_number(self.band, text) < 1):
            raise FitError(text)
        if not isinstance(self.model, SimulateOptions):
            raise FitError(f"model={self.model!r}: give a SimulateOptions (or a dict of its fields as options=).")
        set_(self, "velocity_range", velocity_range(self.velocity_range))
        set_(self, "condition", _condition(self.condition))
        set_(self, "b_range", check_range("b_range", self.b_range, "for b [1], e.g. (0.1, 1000)"))
        if self.vc_bounds is not None:
            set_(self, "vc_bounds", check_range("vc_bounds", self.vc_bounds, "in m/s, e.g. (1e-9, 100)", unit="m/s"))
        check_fields(self, ("joint", "propagate_b"), what="FitOptions", error=FitError)   # real bools only

    def record(self) -> dict:
        """JSON-friendly dict of the fit's own options (``model`` is recorded by the simulation)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "model"}


def _option_number(value, message):
    """A plain real number option as float (FitError with ``message`` otherwise; NaN is returned as NaN)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise FitError(message)
    return float(value)


def _condition(value):
    """None, one condition name or a list of them (text only: a bool or a number is not a condition)."""
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        return list(value)
    raise FitError(f"condition={value!r}: give a condition name such as 'dry', a list of names, or None.")


def velocity_range(value):
    """``(vmin, vmax)`` [m/s] with None for an open side, or ``{'wet': ..., 'dry': ...}``; checked."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)):   # a string is never split into (vmin, vmax)
        raise FitError(f"velocity_range={value!r}: give (vmin, vmax) in m/s, None for an open side.")
    if isinstance(value, dict):
        bad = sorted(set(map(str, value)) - {"wet", "dry"})
        if bad:
            raise FitError(f"velocity_range: keys {bad} are not conditions; use 'wet' and 'dry'.")
        return {k: velocity_range(v) for k, v in value.items()}
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise FitError(f"velocity_range={value!r}: give (vmin, vmax) in m/s, None for an open side.") from None
    try:   # each side a number [m/s], a labelled scalar or a quantity such as '1 mm/s'
        lo, hi = (None if x is None else float(magnitude(x, "m/s", name="velocity_range", what="fit").reshape(()))
                  for x in (lo, hi))
    except (FricxrTypeError, ValueError):
        raise FitError(f"velocity_range={value!r}: give (vmin, vmax) in m/s, None for an open side.") from None
    if any(x is not None and not (np.isfinite(x) and x > 0) for x in (lo, hi)) or (
            lo is not None and hi is not None and lo >= hi):
        raise FitError(f"velocity_range={value!r}: give 0 < vmin < vmax in m/s (None for an open side).")
    return (lo, hi)
