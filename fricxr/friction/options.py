"""The options of the friction theories, held once: :class:`SimulateOptions` and :class:`PerssonOptions`.

Each dataclass is the single source of its defaults.  :func:`simulate`,
:func:`persson` and :func:`fit` take ``options=`` (an instance, or a dict of
fields) and keyword overrides (``simulate(..., penetration="summit")``), which
:func:`resolve_options` checks against the dataclass's fields: a new field needs
no signature edit.  Numerical defaults that mean the same thing in both theories
(the modulus-table density, the WLF constants) are module constants read by both.
The model choices are the switchable ones of THEORY.md §10 (A5, A9, A10, A12, A28).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable, Union

from ..errors import ModelError
from ..rules import check, check_fields

__all__ = ["CLOSURES", "SimulateOptions", "PerssonOptions", "DEFAULTS", "PERSSON_DEFAULT_OPTIONS", "DEFAULT_OPTIONS",
           "WLF_CHAPTER", "MODULUS_PER_DECADE", "NUMBA_MIN_POINTS", "resolved_engine", "resolve_options"]

#: chapter's WLF constants in Ferry's convention (C1 > 0, C2 [K]), T_ref = 20 degC (THEORY.md §3.2, A11)
WLF_CHAPTER = (3.85, 91.2)

#: nodes per decade of the modulus table E(omega) (THEORY.md §4.6), the same for both theories
MODULUS_PER_DECADE = 128

_PENETRATION = ("nominal", "conditional", "summit")
_ENGINES = ("auto", "numba", "numpy")
#: with engine="auto", problems of at least this many points run the compiled loops; smaller ones the
#: numpy arrays (same results to ~1e-15), which spares numba's start-up of ~0.3 s per process where
#: the compiled loops cannot win it back (at 1000 points numpy takes ~0.04 s, numba ~0.02 s)
NUMBA_MIN_POINTS = 1000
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
    engine : {'auto', 'numba', 'numpy'}
        Compiled per-point loops, numpy arrays, or (default) numba from
        :data:`NUMBA_MIN_POINTS` points on and numpy below.
    wlf : (float, float)
        Ferry WLF constants (C1 [1], C2 [K]) used when a temperature is given without ``shifts``.
    material_representation : {None, 'tabulated', 'prony'}
        How a tabulated master curve enters (THEORY.md §16.6): None (default) = 'tabulated' for a
        master curve, a Prony Dataset as it is; 'prony' = refit with ``fricxr.dma.fit_prony``.
    material_smoothing : float or None
        Robust smoothing width of a tabulated curve [decades of frequency] (None: none).
    allow : dict or None
        Explicitly allowed ranges replacing the physical ones, e.g. ``{"n": (0, 1)}``.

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
    scan_per_decade: int = 20
    hysteresis_per_decade: int = 64
    table_per_decade: int = MODULUS_PER_DECADE
    engine: str = "auto"
    wlf: tuple = WLF_CHAPTER
    material_representation: Any = None
    material_smoothing: Any = None
    allow: Any = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "allow", _allow(self.allow))
        _check_representation(self)
        if not ((isinstance(self.closure, str) and self.closure in CLOSURES) or callable(self.closure)):
            raise ModelError(f"closure={self.closure!r}: use 'chapter' (the implied load balance, THEORY.md §4.5), "
                             "'persson' (Persson's exact-elastic mean separation, §15) or a callable "
                             "closure(pressure, modulus, surface) -> gap distance [m].")
        if not _choice(self.penetration, _PENETRATION):
            raise ModelError(f"penetration={self.penetration!r}: use 'nominal' (default, A9), 'conditional' or 'summit'.")
        if not _choice(self.engine, _ENGINES):
            raise ModelError(f"engine={self.engine!r}: use 'auto', 'numba' or 'numpy'.")
        if not _choice(self.modulus_ratio_source, _SOURCES):
            raise ModelError(f"modulus_ratio_source={self.modulus_ratio_source!r}: use 'tsweep' (A12 default) or 'fsweep'.")
        check_fields(self, ("s_exponents", "wlf"), what="SimulateOptions")
        check_fields(self, ("z_max", "lambda_floor", "resolution"), what="SimulateOptions")
        check_fields(self, ("scan_per_decade", "hysteresis_per_decade", "table_per_decade"), what="SimulateOptions")

    @property
    def closure_label(self) -> str:
        """The closure as recorded in the result's attrs."""
        if isinstance(self.closure, str):
            return self.closure
        return f"user: {getattr(self.closure, '__name__', repr(self.closure))}"

    def record(self) -> dict:
        """JSON-friendly dict of the options (``friction.simulate_parameters`` of the result)."""
        out = dataclasses.asdict(self)
        out["closure"] = self.closure if isinstance(self.closure, str) else "user"
        if out["allow"] is None:
            del out["allow"]   # the physical ranges (as recorded before ``allow`` was an option)
        else:
            out["allow"] = {k: list(v) for k, v in out["allow"].items()}
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}


def _check_representation(opts):
    """Validate (and normalise) ``material_representation`` and ``material_smoothing`` of an options object."""
    if opts.material_representation not in (None, "tabulated", "prony"):
        raise ModelError(f"material_representation={opts.material_representation!r}: use 'tabulated' (the master "
                         "curve as given), 'prony' (fit_prony) or None (tabulated for master curves).")
    check_fields(opts, ("material_smoothing",), what=type(opts).__name__)


def _allow(allow):
    """``allow`` as a fresh dict parameter -> (low, high), or None."""
    if allow is None:
        return None
    if not isinstance(allow, dict):
        raise ModelError(f"simulate: allow={allow!r}: give a dict parameter -> (low, high), e.g. allow={{'n': (0, 1)}}.")
    check("allow", allow, what="allow")   # unknown parameters are errors listing the known ones
    out = {}
    for k, v in allow.items():
        if isinstance(v, (str, bytes)) or not hasattr(v, "__len__") or len(v) != 2:
            raise ModelError(f"allow[{k!r}]={v!r}: give (low, high), e.g. allow={{'n': (0, 1)}}.")
        out[str(k)] = (check("s_exponent", v[0], what=f"allow[{k!r}]"), check("s_exponent", v[1], what=f"allow[{k!r}]"))
    return out


def _choice(value, allowed):
    return isinstance(value, str) and value in allowed


#: Upper bounds of the node counts (about 30-100x the defaults, far past any accuracy gain: doubling a
#: default moves the results by < 1e-6), so that a typo cannot allocate gigabytes or run for minutes.
MAX_NODES = {"scan_per_decade": 4096, "hysteresis_per_decade": 4096, "table_per_decade": 1024,
             "q_per_decade": 2048, "angle_nodes": 512, "angle_per_decade": 128, "modulus_per_decade": 1024}


@dataclasses.dataclass(frozen=True)
class PerssonOptions:
    """Model choices and numerics of one :func:`~fricxr.friction.persson` call (THEORY.md §16).

    Attributes
    ----------
    gamma : float or None
        Contact-area correction S(q) = gamma + (1 - gamma) P(q)^2 in mu (None: S = 1).
    poisson : float
        Poisson ratio nu in [0, 0.5] (rubber: 0.5); E = 2(1 + nu) G for shear moduli.
    q_per_decade : int
        Gauss-Legendre panels per decade of the wavenumber integrals.
    angle_nodes, angle_per_decade : int
        Nodes of the angular integrals (fixed, and extra per decade of the integrand's range).
    table_per_decade : int
        Nodes per decade of the angular tables Phi_mu, Phi_G over ln(q v a_T).
    modulus_per_decade : int
        Nodes per decade of the modulus table E(omega).
    wlf : (float, float)
        Ferry WLF constants (C1 [1], C2 [K]) used when a temperature is given without ``shifts``.
    material_representation : {None, 'tabulated', 'prony'}
        How a tabulated master curve enters (THEORY.md §16.6): None (default) = 'tabulated' for a
        master curve (monotone log-log interpolation of the data as given), a Prony Dataset as it is;
        'prony' = refit with ``fricxr.dma.fit_prony``.
    material_smoothing : float or None
        Width [decades of frequency] of the robust local-linear smoothing of a tabulated curve
        (None: no smoothing).
    q1_from_slope : float or None
        Choose q1 per surface so that the rms slope h'_rms(q1) equals this value [1] (THEORY.md §16.3).
    flash_temperature : bool
        Include the flash temperature T(q, v) (THEORY.md §16.7; default off: isothermal).
    thermal_conductivity, density, heat_capacity : float
        Rubber's kappa [W/(m K)], rho [kg/m^3], c [J/(kg K)] for the flash temperature
        (defaults: a carbon-black filled SBR, 0.25, 1150, 1600).
    flash_tolerance, flash_max_iterations, flash_max_rise : float, int, float
        Fixed-point tolerance [K], iteration cap and the cap of the temperature rise [K] (flagged).
    strain_softening : xarray.Dataset or None
        f(strain), g(strain) of E' and E'' (THEORY.md §16.8): ``storage_factor``/``loss_factor`` or a
        measured ``storage_modulus``/``loss_modulus`` amplitude sweep over ``strain`` [1], e.g.
        :func:`fricxr.friction.strain_softening.kraus_softening` (default None: off).

    Examples
    --------
    >>> PerssonOptions(gamma=0.5).modulus_per_decade == SimulateOptions().table_per_decade
    True
    """

    gamma: Any = None
    poisson: float = 0.5
    q_per_decade: int = 24
    angle_nodes: int = 24
    angle_per_decade: int = 8
    table_per_decade: int = 64
    modulus_per_decade: int = MODULUS_PER_DECADE
    wlf: tuple = WLF_CHAPTER
    material_representation: Any = None
    material_smoothing: Any = None
    q1_from_slope: Any = None
    flash_temperature: bool = False
    thermal_conductivity: float = 0.25
    density: float = 1150.0
    heat_capacity: float = 1600.0
    flash_tolerance: float = 0.02
    flash_max_iterations: int = 60
    flash_max_rise: float = 500.0
    strain_softening: Any = None

    def __post_init__(self):
        set_ = object.__setattr__
        _check_representation(self)
        # units honoured ('1.15 g/cm^3'), bools real, bounds of the registry (fricxr.rules)
        check_fields(self, ("q1_from_slope", "flash_temperature", "thermal_conductivity", "density", "heat_capacity",
                            "flash_tolerance", "flash_max_rise", "flash_max_iterations"), what="PerssonOptions")
        if self.strain_softening is not None:
            from .strain_softening import softening_table

            set_(self, "strain_softening", softening_table(self.strain_softening))
        set_(self, "poisson", check("poisson", self.poisson, what="PerssonOptions"))
        if self.gamma is not None:
            set_(self, "gamma", check("gamma", self.gamma, what="PerssonOptions"))
        check_fields(self, ("wlf",), what="PerssonOptions")
        for name in ("q_per_decade", "angle_nodes", "angle_per_decade", "table_per_decade", "modulus_per_decade"):
            value = check(name, getattr(self, name), what="PerssonOptions")
            if value < 2:
                raise ModelError(f"{name}={value}: Persson's numerics need at least 2 nodes.")
            set_(self, name, value)

    def numerics(self) -> dict:
        """The node counts as a plain dict (the kernel's arguments)."""
        return {k: getattr(self, k) for k in ("q_per_decade", "angle_nodes", "angle_per_decade", "table_per_decade",
                                              "modulus_per_decade")}

    @property
    def diffusivity(self) -> float:
        """Thermal diffusivity D = kappa/(rho c) [m^2/s]."""
        return self.thermal_conductivity / (self.density * self.heat_capacity)

    def record(self) -> dict:
        """JSON-friendly dict of the options (recorded in the result's provenance)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if out["strain_softening"] is not None:
            law = out["strain_softening"].attrs.get("law")
            out["strain_softening"] = f"{law} {out['strain_softening'].attrs}" if law else "measured amplitude sweep"
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}


#: lambda_c [m] of the resolution flag when neither the options nor the surface give a sampling step
DEFAULT_RESOLUTION = 1e-6

#: the defaults (one instance; ``simulate``'s signature reads them from here)
DEFAULTS = SimulateOptions()

#: Persson's defaults (one instance; ``persson``'s signature reads them from here)
PERSSON_DEFAULT_OPTIONS = PerssonOptions()

#: the defaults as a plain dict (public since issue 5)
DEFAULT_OPTIONS = {k: v for k, v in dataclasses.asdict(DEFAULTS).items()
                   if k not in ("wlf", "allow", "material_representation", "material_smoothing")}


def resolve_options(cls, options=None, overrides=None, *, what: str):
    """One ``cls`` instance from ``options=`` and keyword ``overrides`` (the one mechanism of every entry point).

    Parameters
    ----------
    cls : dataclass type
        The options class (:class:`SimulateOptions`, :class:`PerssonOptions`, ``FitOptions``).
    options : cls instance, dict or None
        The starting options (None: the defaults; a dict: field -> value).  An
        instance of the type of one of ``cls``'s dataclass-valued fields (e.g. a
        :class:`SimulateOptions` given to ``fit``) fills that field.
    overrides : dict, optional
        Keyword overrides: fields of ``cls`` or of its dataclass-valued fields.
    what : str
        The calling function, for messages.

    Returns
    -------
    cls instance
        Validated (``__post_init__`` of every class involved runs again).

    Raises
    ------
    ModelError
        For an ``options`` of another type, or keywords that are not fields (the
        message lists the valid ones).

    Examples
    --------
    >>> resolve_options(SimulateOptions, {"z_max": 2.0}, {"penetration": "summit"}, what="simulate").z_max
    2.0
    >>> resolve_options(SimulateOptions, None, {"penetraton": "summit"}, what="simulate")
    Traceback (most recent call last):
    ...
    fricxr.errors.ModelError: simulate: unknown keyword 'penetraton'; the options are ...
    """
    nested = {f.name: type(f.default) for f in dataclasses.fields(cls) if dataclasses.is_dataclass(f.default)}
    if options is None:
        base = cls()
    elif isinstance(options, cls):
        base = options
    elif isinstance(options, dict):
        base = _replace(cls(), dict(options), cls, nested, what, "options field")
    else:
        into = next((name for name, typ in nested.items() if isinstance(options, typ)), None)
        if into is None:
            kinds = " or ".join([cls.__name__] + [t.__name__ for t in nested.values()])
            raise ModelError(f"{what}: options={type(options).__name__}: give a {kinds}, or a dict of its fields.")
        base = dataclasses.replace(cls(), **{into: options})
    return _replace(base, dict(overrides or {}), cls, nested, what, "keyword") if overrides else base


def _replace(base, changes, cls, nested, what, kind):
    own = {f.name for f in dataclasses.fields(cls)}
    inner = {name: {f.name for f in dataclasses.fields(typ)} for name, typ in nested.items()}
    unknown = [k for k in changes if k not in own and not any(k in fields for fields in inner.values())]
    if unknown:
        valid = sorted(own - set(nested) | set().union(*inner.values())) if inner else sorted(own)
        names = ", ".join(repr(k) for k in unknown)
        owners = " and ".join([cls.__name__] + [t.__name__ for t in nested.values()])
        raise ModelError(f"{what}: unknown {kind}{'s' if len(unknown) > 1 else ''} {names}; the options are "
                         f"{', '.join(valid)} ({owners}).")
    mine = {k: v for k, v in changes.items() if k in own}
    for name, fields in inner.items():
        sub = {k: v for k, v in changes.items() if k in fields and k not in own}
        if sub:
            start = mine.pop(name, getattr(base, name))
            if isinstance(start, dict):
                start = resolve_options(nested[name], start, None, what=what)
            mine[name] = dataclasses.replace(start, **sub)
        elif isinstance(mine.get(name), dict):
            mine[name] = resolve_options(nested[name], mine[name], None, what=what)
    return dataclasses.replace(base, **mine)


def resolved_engine(engine: str, points: int) -> str:
    """'numba' or 'numpy' for a problem of ``points`` independent points ('auto': by size)."""
    if engine != "auto":
        return engine
    return "numba" if points >= NUMBA_MIN_POINTS else "numpy"
