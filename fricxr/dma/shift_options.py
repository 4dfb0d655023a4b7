"""The search and fit settings of :func:`fricxr.dma.shift_factors`, held once: :class:`ShiftOptions`.

Grouped the way the friction theories' options are (:class:`fricxr.friction.SimulateOptions`):
``shift_factors(sweeps, reference_temperature, vertical, options=..., **overrides)``
resolves them with :func:`fricxr._options.resolve_options`, and ``fricxr mastercurve``
generates one flag per field.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from .._options import resolve_options
from ..errors import ModelError, SchemaError

__all__ = ["ShiftOptions", "QUANTITIES", "shift_options"]

#: what the shifting can match (log10 of each)
QUANTITIES = ("storage", "loss", "tan_delta")
_DENSITY_KEYS = {"density", "reference_density", "expansion_coefficient"}
#: the keywords of shift_factors before issue 25 -> their field now
RENAMED = {"overrides": "pinned", "wlf": "fixed_wlf"}


@dataclasses.dataclass(frozen=True)
class ShiftOptions:
    """How :func:`~fricxr.dma.shift_factors` searches and fits the shifts (THEORY.md §3.2).

    Attributes
    ----------
    quantities : list of {'storage', 'loss', 'tan_delta'}
        What is matched (log10 of each).
    bounds : (float, float)
        Allowed range of each neighbour step s_j - s_i [decades]; default unbounded (limited only by the
        frequency windows and min_overlap).
    min_overlap : float
        Smallest overlap of two frequency windows that counts [decades].
    neighbours : int
        Match first (1) or first and second (2) neighbours.
    pinned : dict or None
        Manual shifts {temperature [degC]: log_aT [decades]} of single isotherms, kept exactly (flag override).
    fixed : xarray.Dataset, array_like or None
        All horizontal shifts given (a shift table, or an array over temperature); only the vertical law and
        the residuals are computed (flag fixed).
    fixed_wlf : (float, float) or None
        Horizontal shifts from a WLF law (C1 [1], C2 [K], Ferry's convention) at the reference temperature;
        like fixed.
    density : dict or None
        For vertical='density': 'density' and 'reference_density' arrays over temperature, or
        'expansion_coefficient' [1/K].
    refine : bool
        Refine the pairwise network solution by the global master-curve fit (step 3b).

    Examples
    --------
    >>> ShiftOptions(quantities=["storage"]).quantities
    ('storage',)
    >>> ShiftOptions(pinned={"50": -1}).pinned
    {50.0: -1.0}
    """

    quantities: tuple = QUANTITIES
    bounds: tuple = (-np.inf, np.inf)
    min_overlap: float = 0.3
    neighbours: int = 2
    pinned: Any = None
    fixed: Any = None
    fixed_wlf: Any = None
    density: Any = None
    refine: bool = True

    def __post_init__(self):
        set_ = object.__setattr__
        quantities = (self.quantities,) if isinstance(self.quantities, str) else tuple(self.quantities)
        bad = [q for q in quantities if q not in QUANTITIES]
        if bad or not quantities:
            raise SchemaError(f"shift_factors: unknown quantities {bad}; choose from {QUANTITIES}.")
        set_(self, "quantities", quantities)
        try:
            bounds = tuple(float(b) for b in self.bounds)
        except (TypeError, ValueError):
            bounds = ()
        if len(bounds) != 2 or not bounds[0] < bounds[1]:
            raise SchemaError(f"shift_factors: bounds={self.bounds!r}; give (lower, upper) with lower < upper "
                              "[decades].")
        set_(self, "bounds", bounds)
        if isinstance(self.min_overlap, bool) or not isinstance(self.min_overlap, (int, float, np.number)) \
                or not (np.isfinite(self.min_overlap) and self.min_overlap >= 0):
            raise SchemaError(f"shift_factors: min_overlap={self.min_overlap!r}; give a finite overlap >= 0 [decades].")
        set_(self, "min_overlap", float(self.min_overlap))
        if self.neighbours not in (1, 2) or isinstance(self.neighbours, bool):
            raise SchemaError(f"shift_factors: neighbours={self.neighbours!r}; use 1 or 2.")
        set_(self, "neighbours", int(self.neighbours))
        set_(self, "pinned", _pinned(self.pinned))
        if self.fixed_wlf is not None:
            try:
                c1, c2 = (float(c) for c in self.fixed_wlf)
            except (TypeError, ValueError):
                raise SchemaError(f"shift_factors: fixed_wlf={self.fixed_wlf!r}; give (C1, C2 [K]).") from None
            set_(self, "fixed_wlf", (c1, c2))
        if self.fixed is not None and self.fixed_wlf is not None:
            raise SchemaError("shift_factors: give either fixed= or fixed_wlf=, not both.")
        if self.density is not None and (not isinstance(self.density, dict) or set(self.density) - _DENSITY_KEYS):
            raise SchemaError(f"shift_factors: density={self.density!r}; give a dict with 'density' and "
                              "'reference_density' (arrays over temperature) or 'expansion_coefficient' [1/K].")
        set_(self, "refine", bool(self.refine))

    def record(self) -> dict:
        """JSON-friendly dict of the options (the provenance of the shift table)."""
        return {"quantities": list(self.quantities), "bounds": list(self.bounds), "min_overlap": self.min_overlap,
                "neighbours": self.neighbours, "pinned": {str(k): v for k, v in (self.pinned or {}).items()},
                "fixed": None if self.fixed is None else "given", "fixed_wlf": self.fixed_wlf,
                "refine": self.refine}


def _pinned(pinned):
    """``{temperature: log_aT}`` with float keys and values (JSON gives string keys), or None."""
    if pinned is None:
        return None
    if not isinstance(pinned, dict):
        raise SchemaError(f"shift_factors: pinned={pinned!r}; give a dict {{temperature [degC]: log_aT}}.")
    out = {}
    for t, val in pinned.items():
        try:
            out[float(t)] = float(val)
        except (TypeError, ValueError):
            raise ModelError(f"shift_factors: pinned {t!r}: {val!r} is not a number pair; give "
                             "{temperature [degC]: log_aT [decades]}.") from None
    return out


def shift_options(options=None, overrides=None) -> ShiftOptions:
    """The :class:`ShiftOptions` of one ``shift_factors`` call (an unknown or renamed keyword is a SchemaError)."""
    return resolve_options(ShiftOptions, options, overrides, what="shift_factors", error=SchemaError,
                           renamed=RENAMED)
