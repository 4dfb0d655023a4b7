"""The options of the DIK model: :class:`SimulateOptions`, the single source of :func:`simulate`'s defaults.

The model choices are the switchable ones of THEORY.md §10 (A5, A9, A10, A12, A28); the mechanism that
resolves ``options=`` and keyword overrides is :func:`fricxr.friction.options.resolve_options`.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable, Union

from ...errors import ModelError
from ...rules import check
from ..options import (MODULUS_PER_DECADE, WLF_CHAPTER, _check_representation, _choice, _count, _finite, _in_unit,
                       _pair, resolve_options)

__all__ = ["CLOSURES", "SimulateOptions", "DEFAULT_OPTIONS", "DEFAULT_RESOLUTION", "SAMPLE_THICKNESS",
           "NOMINAL_AREA", "FINE_NUMERICS"]

_PENETRATION = ("nominal", "conditional", "summit")
_MODULI = ("young", "shear")
#: thickness of the chapter's samples (50 × 50 × 2 mm) [m], against which b⟨z_p⟩ is checked
SAMPLE_THICKNESS = 2e-3
#: nominal area of the chapter's samples (50 × 50 mm) [m²], the area of the mean-field check
NOMINAL_AREA = 50e-3 * 50e-3
_ENGINES = ("auto", "numba", "numpy")
_SOURCES = ("tsweep", "fsweep")
#: the built-in closures for the gap distance (A10, A28)
CLOSURES = ("chapter", "persson")


@dataclasses.dataclass(frozen=True)
class SimulateOptions:
    """Model choices and numerics of one :func:`~fricxr.friction.simulate` call (THEORY.md §4.6, §10).

    Attributes
    ----------
    closure : 'chapter', 'persson' or callable
        Closure for the gap distance (A10/A28): the implied load balance of THEORY.md §4.5,
        Persson's mean separation ū(σ0) on the bifractal PSD of the descriptors (§15, §16.6),
        or ``closure(pressure, modulus, surface) -> d [m]``.
    s_exponents : (float, float)
        Exponents of s in the denominators of Eqs. (11) and (14) (A10).
    penetration : {'nominal', 'conditional', 'summit'}
        Mean penetration depth (A9).
    z_max : 'mode' or float
        Fixed point of Eq. (7) (A5): the mode, or z_max/sigma_HD.
    modulus_ratio_source : {'tsweep', 'fsweep'}
        Which E_inf/E_0 of a materials table enters Eq. (16) (A12).
    lambda_floor : float
        Numerical floor of lambda_min [m] (THEORY.md §4.6).
    resolution : float or None
        Profile resolution lambda_c [m] (flag only; None: the sampling step the surface's
        descriptors or heights carry, else :data:`DEFAULT_RESOLUTION`).
    scan_per_decade, hysteresis_per_decade, table_per_decade : int
        Nodes per decade of the Eq. (11) scan, the Eq. (9) Simpson rule and the modulus table.
        The defaults 10 and 16 keep |Δμ/μ| below 1e-6 of a converged run (512 and 160 per decade;
        measured 3e-7 on the study's compounds and substrates, 1e-6 … 10 m/s; the test
        ``test_node_densities_are_converged`` checks it).
    engine : {'auto', 'numba', 'numpy'}
        Compiled per-point loops, numpy arrays, or (default) the one that saves time on the whole
        grid of points (every case dimension counted): numba from :data:`NUMBA_MIN_POINTS` points
        once its loops are loaded in the process, from :data:`NUMBA_COLD_POINTS` points while its
        start (~0.7 s, once per process) is still to be paid (:func:`~fricxr.friction.options.resolved_engine`).
    wlf : (float, float)
        Ferry WLF constants (C1 [1], C2 [K]) used when a temperature is given without ``shifts``.
    material_representation : {None, 'tabulated', 'prony'}
        How a tabulated master curve enters (THEORY.md §16.6): None (default) = 'tabulated' for a
        master curve, a Prony Dataset as it is; 'prony' = refit with ``fricxr.dma.fit_prony``.
    material_smoothing : float or None
        Robust smoothing width of a tabulated curve [decades of frequency] (None: none).
    allow : dict or None
        Explicitly allowed ranges replacing the physical ones, e.g. ``{"n": (0, 1)}``.
    modulus_ratio, n : float or None
        E_inf/E_0 and the adhesion exponent of Eq. (16) (None: from the material; n from Eq. 17 of its m);
        also a DataArray, or a materials table such as ``fricxr.datasets.load("busse2010_materials")`` as
        modulus_ratio (its column of modulus_ratio_source and its printed n, A12/A13).
    heights : xarray.Dataset, DataArray or None
        Measured heights (a profile): the empirical Greenwood-Williamson functions (THEORY.md §2.9)
        replace the Gaussian ones and sigma_hd becomes their std (unless the surface gives it).
    psd : xarray.Dataset or None
        Measured areal PSD (psd over wavenumber; a profile PSD is converted with psd_2d) for
        closure='persson' instead of the descriptors' bifractal PSD.
    modulus : {'young', 'shear'}
        Which modulus enters Eqs. (9), (11), (13), (14) and the load balance: Young's
        E = 3G (default, A26) or, as a reproduction setting that tests a reading of the
        chapter, the shear modulus G = E/3 (incompressible, ν = ½, the same assumption
        as A26; a shear master curve is then used as measured).  THEORY.md §10, A26.
    sample_thickness : float
        Rubber thickness [m] against which the excitation depth b⟨z_p⟩ is checked
        (flag ``excitation_depth``; default 2 mm, the chapter's 50 × 50 × 2 mm samples).
    nominal_area : float
        Nominal contact area A0 [m²] of the mean-field check of a physical gap (flag
        ``gap_mean_field_limit``, THEORY.md §15; default 50 × 50 mm, the chapter's samples).
        Give the area actually in contact: for a comparison with a periodic boundary-element
        box, the box's area.

    Examples
    --------
    >>> opts = SimulateOptions(penetration="summit")
    >>> opts.penetration, opts.table_per_decade
    ('summit', 128)
    >>> resolve_options(SimulateOptions, opts, {"engine": "numpy"}, what="simulate").engine
    'numpy'
    """

    closure: Union[str, Callable] = "chapter"
    s_exponents: tuple = (1.5, 1.5)
    penetration: str = "nominal"
    z_max: Any = "mode"
    modulus_ratio_source: str = "tsweep"
    lambda_floor: float = 1e-9
    resolution: Any = None
    scan_per_decade: int = 10
    hysteresis_per_decade: int = 16
    table_per_decade: int = MODULUS_PER_DECADE
    engine: str = "auto"
    wlf: tuple = WLF_CHAPTER
    material_representation: Any = None
    material_smoothing: Any = None
    allow: Any = None
    modulus_ratio: Any = None
    n: Any = None
    heights: Any = None
    psd: Any = None
    modulus: str = dataclasses.field(default="young", metadata={
        "help": "'young' (E = 3G, A26) or 'shear' (G in place of E; a reading of the chapter to test)",
        "choices": _MODULI})
    sample_thickness: float = dataclasses.field(default=SAMPLE_THICKNESS, metadata={
        "help": "rubber thickness against which b<z_p> is checked (flag excitation_depth)", "units": "m"})
    nominal_area: float = dataclasses.field(default=NOMINAL_AREA, metadata={
        "help": "nominal area A0 of the mean-field check of a physical gap (flag gap_mean_field_limit)",
        "units": "m^2"})

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "allow", _allow(self.allow))
        _check_representation(self)
        _check_data_fields(self)
        if not ((isinstance(self.closure, str) and self.closure in CLOSURES) or callable(self.closure)):
            raise ModelError(f"closure={self.closure!r}: use 'chapter' (the implied load balance, THEORY.md §4.5), "
                             "'persson' (Persson's exact-elastic mean separation, §15) or a callable "
                             "closure(pressure, modulus, surface) -> gap distance [m].")
        if not _choice(self.penetration, _PENETRATION):
            raise ModelError(f"penetration={self.penetration!r}: use 'nominal' (default, A9), 'conditional' or 'summit'.")
        if not _choice(self.modulus, _MODULI):
            raise ModelError(f"modulus={self.modulus!r}: use 'young' (default, E = 3G, A26) or 'shear' (G in place "
                             "of E, a reproduction setting).")
        for name, unit in (("sample_thickness", "m"), ("nominal_area", "m^2")):
            value = _finite(_in_unit(getattr(self, name), name, unit), name, f"a positive value [{unit}]")
            if not value > 0:
                raise ModelError(f"{name}={value}: must be positive [{unit}].")
            set_(self, name, value)
        if not _choice(self.engine, _ENGINES):
            raise ModelError(f"engine={self.engine!r}: use 'auto', 'numba' or 'numpy'.")
        if not _choice(self.modulus_ratio_source, _SOURCES):
            raise ModelError(f"modulus_ratio_source={self.modulus_ratio_source!r}: use 'tsweep' (A12 default) or 'fsweep'.")
        set_(self, "s_exponents", _pair(self.s_exponents, "s_exponents"))
        set_(self, "wlf", _pair(self.wlf, "wlf"))
        if not self.wlf[1] > 0:
            raise ModelError(f"wlf={self.wlf}: C2 must be positive [K] (Ferry's convention, THEORY.md §3.2).")
        if not (isinstance(self.z_max, str) and self.z_max == "mode"):
            set_(self, "z_max", _finite(_in_unit(self.z_max, "z_max", "1"), "z_max",
                                        "'mode' or z_max/sigma_HD as a finite number"))
        for name in ("lambda_floor", "resolution")[: 1 if self.resolution is None else 2]:
            value = _finite(_in_unit(getattr(self, name), name, "m"), name, "a positive length [m]")
            if not value > 0:
                raise ModelError(f"{name}={value}: must be a positive length [m].")
            set_(self, name, value)
        for name in ("scan_per_decade", "hysteresis_per_decade", "table_per_decade"):
            set_(self, name, _count(_in_unit(getattr(self, name), name, "1"), name))

    @property
    def closure_label(self) -> str:
        """The closure as recorded in the result's attrs."""
        if isinstance(self.closure, str):
            return self.closure
        return f"user: {getattr(self.closure, '__name__', repr(self.closure))}"

    def record(self) -> dict:
        """JSON-friendly dict of the options (``friction.simulate_parameters`` of the result)."""
        data = ("modulus_ratio", "n", "heights", "psd")      # data-valued: recorded by the result's variables
        out = dataclasses.asdict(dataclasses.replace(self, **{k: None for k in data}))
        for k in data:
            value = getattr(self, k)
            if value is None or isinstance(value, (int, float)):
                out[k] = value
            else:
                out[k] = "given"
        out = {k: v for k, v in out.items() if not (k in data and v is None)}
        out["closure"] = self.closure if isinstance(self.closure, str) else "user"
        if out["allow"] is None:
            del out["allow"]   # the physical ranges (as recorded before ``allow`` was an option)
        else:
            out["allow"] = {k: list(v) for k, v in out["allow"].items()}
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}


def _check_data_fields(opts):
    """The data-valued fields at construction: no bool, NaN or inf as modulus_ratio/n, data (not a number) as
    heights and psd; their values and units are checked by simulate's input rule when it runs."""
    import math

    import numpy as np

    for name in ("modulus_ratio", "n"):
        value = getattr(opts, name)
        if isinstance(value, (bool, np.bool_)) or (isinstance(value, float) and not math.isfinite(value)):
            raise ModelError(f"{name}={value!r}: give a finite number, a DataArray or a materials table, or None.")
    for name in ("heights", "psd"):
        value = getattr(opts, name)
        if value is not None and (isinstance(value, (bool, np.bool_, int, float, str, dict)) or np.ndim(value) == 0
                                  if not hasattr(value, "dims") else False):
            raise ModelError(f"{name}={value!r}: give measured data (a Dataset or DataArray"
                             f"{', or an array of heights [m]' if name == 'heights' else ''}) or None.")


def _allow(allow):
    """``allow`` as a fresh dict parameter -> (low, high), or None."""
    if allow is None:
        return None
    if not isinstance(allow, dict):
        raise ModelError(f"simulate: allow={allow!r}: give a dict parameter -> (low, high), e.g. allow={{'n': (0, 1)}}.")
    check("allow", allow, what="allow")   # unknown parameters are errors listing the known ones (fricxr.rules)
    out = {}
    for k, v in allow.items():
        if isinstance(v, (str, bytes)) or not hasattr(v, "__len__") or len(v) != 2:
            raise ModelError(f"allow[{k!r}]={v!r}: give (low, high), e.g. allow={{'n': (0, 1)}}.")
        out[str(k)] = (check("s_exponent", v[0], what=f"allow[{k!r}]"), check("s_exponent", v[1], what=f"allow[{k!r}]"))
    return out


#: lambda_c [m] of the resolution flag when neither the options nor the surface give a sampling step
DEFAULT_RESOLUTION = 1e-6

#: denser nodes than the defaults (64 Simpson and 20 scan nodes per decade, the defaults before issue 29):
#: simulate then matches the scalar quadrature reference (dik/reference.py) to ~1e-9 instead of ~3e-7, at
#: about 2x the time; pass ``options=FINE_NUMERICS`` where the last digits matter (checks against references)
FINE_NUMERICS = {"hysteresis_per_decade": 64, "scan_per_decade": 20}

#: the defaults as a plain dict (public since issue 5)
DEFAULT_OPTIONS = {k: v for k, v in dataclasses.asdict(SimulateOptions()).items()
                   if k not in ("wlf", "allow", "material_representation", "material_smoothing", "modulus",
                                "sample_thickness", "nominal_area", "modulus_ratio", "n", "heights", "psd")}
