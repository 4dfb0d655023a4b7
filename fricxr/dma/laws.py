"""Shift-factor laws (kernels on plain arrays; THEORY.md §3.2).

Conventions
-----------
* Horizontal: reduced frequency = a_T · f, a_T < 1 above the reference
  temperature.  WLF in Ferry's form with C1 > 0 (THEORY.md §3.2)::

      log10 a_T = -C1 (T - Tr) / (C2 + T - Tr)

  The chapter writes the same law with the sign absorbed, C1_signed = -C1;
  :func:`wlf_from_signed` / :func:`wlf_to_signed` convert.
* Arrhenius (horizontal below Tg, or the vertical shifts of THEORY.md §3.2)::

      log10 a = A (1/T - 1/Tr),  T in K,  A = E_a / (R ln 10)  [K]

* Density-temperature (Ferry) vertical shift: b_T = rho T / (rho0 T0).
"""

from __future__ import annotations

import numpy as np

from ..rules import numbers

#: Gas constant [J/(mol K)].
R_GAS = 8.314462618
#: 0 degC in kelvin.
T0_KELVIN = 273.15


def wlf_log_aT(temperature, C1, C2, reference_temperature):
    """WLF horizontal shift, Ferry's convention (THEORY.md §3.2).

    Parameters
    ----------
    temperature : array_like
        Temperature T [degC].
    C1 : float or array_like
        Ferry's C1 > 0 [1] (the chapter's signed C1 = -3.85 is C1 = +3.85 here).
    C2 : float or array_like
        C2 [K].
    reference_temperature : float or array_like
        Tr [degC].

    Returns
    -------
    ndarray
        log10 a_T = -C1 (T - Tr)/(C2 + T - Tr) [1]; NaN where T - Tr <= -C2
        (beyond the WLF singularity, where the law has no meaning).

    Examples
    --------
    >>> round(float(wlf_log_aT(40.0, 3.85, 91.2, 20.0)), 4)           # the chapter's constants, 20 K above Tr
    -0.6924
    >>> abs(float(wlf_log_aT(20.0, 3.85, 91.2, 20.0)))
    0.0
    """
    dt = numbers(temperature, "temperature", "wlf_log_aT") - numbers(reference_temperature, "reference_temperature", "wlf_log_aT")
    denom = numbers(C2, "C2", "wlf_log_aT") + dt
    with np.errstate(divide="ignore", invalid="ignore"):
        out = -numbers(C1, "C1", "wlf_log_aT") * dt / denom
    return np.where(denom > 0, out, np.nan)


def wlf_from_signed(C1_signed, C2):
    """Convert the chapter's signed WLF constants (log a_T = C1 ΔT/(C2+ΔT)) to Ferry's (C1 > 0).

    Examples
    --------
    >>> c1, c2 = wlf_from_signed(-3.85, 91.2)
    >>> float(c1), float(c2)
    (3.85, 91.2)
    """
    return -numbers(C1_signed, "C1_signed", "wlf_from_signed"), numbers(C2, "C2", "wlf_from_signed")


def wlf_to_signed(C1, C2):
    """Convert Ferry's WLF constants (C1 > 0) to the chapter's signed form (C1_signed = -C1).

    Examples
    --------
    >>> c1, c2 = wlf_to_signed(3.85, 91.2)
    >>> float(c1), float(c2)
    (-3.85, 91.2)
    """
    return -numbers(C1, "C1", "wlf_to_signed"), numbers(C2, "C2", "wlf_to_signed")


def wlf_shift_reference(C1, C2, reference_temperature, new_reference):
    """Re-express WLF constants at another reference temperature (Ferry 11-21).

    C2' = C2 + (T'r - Tr), C1' = C1 C2 / C2'.
    """
    c2n = numbers(C2, "C2", "wlf_shift_reference") + (np.asarray(new_reference, float) - np.asarray(reference_temperature, float))
    return numbers(C1, "C1", "wlf_shift_reference") * numbers(C2, "C2", "wlf_shift_reference") / c2n, c2n


def arrhenius_log(temperature, slope, reference_temperature):
    """Arrhenius law log10 a = A (1/T - 1/Tr) with T in K (THEORY.md §3.2).

    Parameters
    ----------
    temperature, reference_temperature : array_like
        [degC].
    slope : float or array_like
        A = E_a/(R ln 10) [K].
    """
    tk = numbers(temperature, "temperature", "arrhenius_log") + T0_KELVIN
    trk = numbers(reference_temperature, "reference_temperature", "arrhenius_log") + T0_KELVIN
    return numbers(slope, "slope", "arrhenius_log") * (1.0 / tk - 1.0 / trk)


def activation_energy(slope):
    """E_a [J/mol] from the Arrhenius slope A [K] (A = E_a/(R ln 10))."""
    return numbers(slope, "slope", "activation_energy") * R_GAS * np.log(10.0)


def arrhenius_slope(activation_energy_j_mol):
    """Arrhenius slope A [K] from the activation energy E_a [J/mol]."""
    return numbers(activation_energy_j_mol, "activation_energy_j_mol", "arrhenius_slope") / (R_GAS * np.log(10.0))


def density_log_bT(temperature, reference_temperature, density=None, reference_density=None,
                   expansion_coefficient=None):
    """Ferry's vertical shift log10 b_T = log10(rho T / (rho0 T0)), T in K.

    ``density`` (array over temperature) and ``reference_density`` may be
    given directly, or the volumetric ``expansion_coefficient`` alpha [1/K]
    with rho/rho0 = exp(-alpha (T - T0)).  With neither, rho = rho0.
    """
    tk = numbers(temperature, "temperature", "density_log_bT") + T0_KELVIN
    trk = numbers(reference_temperature, "reference_temperature", "density_log_bT") + T0_KELVIN
    if density is not None:
        rho0 = np.asarray(reference_density if reference_density is not None else 1.0, dtype=float)
        ratio = numbers(density, "density", "density_log_bT") / rho0
    elif expansion_coefficient is not None:
        ratio = np.exp(-float(expansion_coefficient) * (tk - trk))
    else:
        ratio = np.ones_like(tk)
    return np.log10(ratio * tk / trk)


__all__ = ["wlf_log_aT", "wlf_from_signed", "wlf_to_signed", "wlf_shift_reference", "arrhenius_log",
           "activation_energy", "arrhenius_slope", "density_log_bT", "R_GAS", "T0_KELVIN"]
