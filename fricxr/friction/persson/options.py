"""The options of Persson's theory: :class:`PerssonOptions`, the single source of :func:`persson`'s defaults.

The mechanism that resolves ``options=`` and keyword overrides is
:func:`fricxr.friction.options.resolve_options` (THEORY.md §16).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from ...errors import ModelError
from ...ranges import check_parameter
from ...rules import check_fields
from ..options import MODULUS_PER_DECADE, WLF_CHAPTER, _check_representation, _count, _finite, _in_unit, _pair

__all__ = ["PerssonOptions"]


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
    >>> PerssonOptions(gamma=0.5).modulus_per_decade == MODULUS_PER_DECADE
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
        for name in ("q1_from_slope",):
            value = getattr(self, name)
            if value is not None:
                value = _finite(_in_unit(value, name, "1"), name, "a positive number or None")
                if not value > 0:
                    raise ModelError(f"{name}={value}: give a positive number or None.")
                set_(self, name, value)
        # units honoured ('1.15 g/cm^3'), bools real, bounds of the registry (the one input rule, fricxr.rules)
        check_fields(self, ("flash_temperature", "thermal_conductivity", "density", "heat_capacity", "flash_tolerance",
                            "flash_max_rise", "flash_max_iterations"), what="PerssonOptions")
        if self.strain_softening is not None:
            from .strain_softening import softening_table

            set_(self, "strain_softening", softening_table(self.strain_softening))
        set_(self, "poisson", check_parameter("poisson", _in_unit(self.poisson, "poisson", "1"), what="persson",
                                              scalar=True))
        if self.gamma is not None:
            set_(self, "gamma", check_parameter("gamma", _in_unit(self.gamma, "gamma", "1"), what="persson",
                                                scalar=True))
        set_(self, "wlf", _pair(self.wlf, "wlf"))
        if not self.wlf[1] > 0:
            raise ModelError(f"wlf={self.wlf}: C2 must be positive [K] (Ferry's convention, THEORY.md §3.2).")
        for name in ("q_per_decade", "angle_nodes", "angle_per_decade", "table_per_decade", "modulus_per_decade"):
            value = _count(_in_unit(getattr(self, name), name, "1"), name)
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


