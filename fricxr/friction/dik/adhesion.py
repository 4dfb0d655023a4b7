"""Adhesion friction, THEORY.md §6 (chapter Eqs. 15-17).  Plain numpy kernels."""

from __future__ import annotations

import numpy as np

from ...rules import numbers

# Eq. (17), n from the flank slope m, is fricxr.dma.adhesion_exponent (labelled; kernel dma.spectrum.exponent_from_slope)

__all__ = ["shear_strength", "adhesion_friction"]


def shear_strength(velocity, tau0, vc, modulus_ratio, n):
    """Velocity-dependent interfacial shear strength, Eq. (16).

        tau_s(v) = tau0 [1 + (E_inf/E_0) / (1 + v_c/v)^n]

    Parameters
    ----------
    velocity : array_like
        Sliding velocity v [m/s], > 0.
    tau0 : array_like
        Shear strength at low velocity [Pa].
    vc : array_like
        Critical velocity v_c [m/s], > 0.
    modulus_ratio : array_like
        E_inf/E_0 [1] (Table 3, A12).
    n : array_like
        Adhesion exponent [1], Eq. (17).

    Returns
    -------
    ndarray
        tau_s [Pa], broadcast over all inputs.  Computed as
        (v/(v+v_c))^n to stay finite for v -> 0 and v -> inf.

    Examples
    --------
    >>> import numpy as np
    >>> tau = shear_strength(np.array([1e-40, 1e-3, 1e30]), 2e4, 1e-3, 400.0, 0.3)  # tau0 [Pa], vc [m/s], E_inf/E_0, n
    >>> (tau / 2e4).round(1).tolist()                # tau0 ... tau0 (1 + E_inf/E_0 / 2^n) ... tau0 (1 + E_inf/E_0)
    [1.0, 325.9, 401.0]
    """
    v = numbers(velocity, "velocity", "shear_strength")
    vc = numbers(vc, "vc", "shear_strength")
    frac = np.power(v / (v + vc), numbers(n, "n", "shear_strength"))
    return numbers(tau0, "tau0", "shear_strength") * (1.0 + numbers(modulus_ratio, "modulus_ratio", "shear_strength") * frac)


def adhesion_friction(shear, contact_area_ratio, pressure):
    """Adhesion friction coefficient, Eq. (15): mu_adh = tau_s (A_c/A_0) / sigma_0 [1].

    Parameters
    ----------
    shear : array_like
        tau_s [Pa].
    contact_area_ratio : array_like
        A_c/A_0 [1].
    pressure : array_like
        Nominal pressure sigma_0 [Pa].

    Examples
    --------
    >>> float(adhesion_friction(1.0e5, 0.02, 12.3e3))                 # tau_s A_c/A_0 / sigma_0
    0.16260162601626016
    """
    return numbers(shear, "shear", "adhesion_friction") * numbers(contact_area_ratio, "contact_area_ratio", "adhesion_friction") / numbers(pressure, "pressure", "adhesion_friction")
