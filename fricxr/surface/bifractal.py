"""Bifractal roughness model: HDC C_z(λ) and velocity-frame spectrum S(ω).

Kernels (plain numpy, no units, SI) for MODEL.md §2.4-2.6 and the lmfit
fits of a measured HDC to the three-regime model (§2.5).
"""

from __future__ import annotations

import numpy as np


def bifractal_hdc(lag, D1, D2, xi_perp, xi_par, lambda2):
    """Bifractal height-difference correlation, MODEL.md §2.5, Eqs. (3), (4).

    ``C_z = ξ⊥²`` for λ ≥ ξ∥; ``ξ⊥² (λ/ξ∥)^{2H1}`` for λ2 ≤ λ < ξ∥;
    ``ξ⊥² (λ2/ξ∥)^{2H1} (λ/λ2)^{2H2}`` for λ < λ2 (typo A1 corrected),
    with ``H_i = 3 - D_i`` (Eq. 1).  Continuous at λ2 and ξ∥.

    Parameters
    ----------
    lag : array_like
        Lateral lag λ [m], > 0.
    D1, D2 : float or array_like
        Fractal dimensions of the mesoscopic and microscopic ranges [1].
    xi_perp, xi_par, lambda2 : float or array_like
        Vertical cut-off ξ⊥, lateral cut-off ξ∥ and cross-over λ2 [m].

    Returns
    -------
    numpy.ndarray
        C_z(λ) [m^2], broadcast over all arguments.
    """
    lag = np.asarray(lag, dtype=float)
    H1 = 3.0 - np.asarray(D1, dtype=float)
    H2 = 3.0 - np.asarray(D2, dtype=float)
    xi_perp = np.asarray(xi_perp, dtype=float)
    xi_par = np.asarray(xi_par, dtype=float)
    lambda2 = np.asarray(lambda2, dtype=float)
    u = np.log(lag)
    log_meso = 2.0 * H1 * (u - np.log(xi_par))
    log_micro = 2.0 * H1 * (np.log(lambda2) - np.log(xi_par)) + 2.0 * H2 * (u - np.log(lambda2))
    log_rel = np.where(lag >= xi_par, 0.0, np.where(lag >= lambda2, log_meso, log_micro))
    return xi_perp**2 * np.exp(log_rel)


def monofractal_hdc(lag, D, xi_perp, xi_par):
    """Monofractal HDC: ``ξ⊥² min(λ/ξ∥, 1)^{2(3-D)}`` [m^2] (MODEL.md §2.5 with λ2 → 0)."""
    lag = np.asarray(lag, dtype=float)
    H = 3.0 - np.asarray(D, dtype=float)
    rel = np.minimum(lag / np.asarray(xi_par, dtype=float), 1.0)
    return np.asarray(xi_perp, dtype=float) ** 2 * rel ** (2.0 * H)


def spectrum_velocity_frame(omega, D1, D2, xi_perp, xi_par, lambda2, velocity):
    """Velocity-frame spectrum S(ω) of z/ξ∥, MODEL.md §2.6, Eqs. (5), (6).

    ``S0 = (3-D1) ξ⊥² / (2π v ξ∥)`` [s]; ``S = 0`` below ``ω_min = 2πv/ξ∥``,
    ``S0 (ω/ω_min)^{-β1}`` up to ``ω2 = 2πv/λ2`` and
    ``S0 (ω_min/ω2)^{β1} (ω/ω2)^{-β2}`` above (A2), ``β_i = 7 - 2 D_i``.

    Parameters
    ----------
    omega : array_like
        Angular frequency ω [rad/s].
    D1, D2, xi_perp, xi_par, lambda2 : float
        Descriptors (see :func:`bifractal_hdc`).
    velocity : float or array_like
        Sliding velocity v [m/s].

    Returns
    -------
    numpy.ndarray
        S(ω) [s] (per rad/s), broadcast over the arguments.
    """
    omega = np.asarray(omega, dtype=float)
    v = np.asarray(velocity, dtype=float)
    b1 = 7.0 - 2.0 * np.asarray(D1, dtype=float)
    b2 = 7.0 - 2.0 * np.asarray(D2, dtype=float)
    w_min = 2.0 * np.pi * v / np.asarray(xi_par, dtype=float)
    w2 = 2.0 * np.pi * v / np.asarray(lambda2, dtype=float)
    S0 = (3.0 - np.asarray(D1, dtype=float)) * np.asarray(xi_perp, dtype=float) ** 2 / (
        2.0 * np.pi * v * np.asarray(xi_par, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        s1 = S0 * (omega / w_min) ** (-b1)
        s2 = S0 * (w_min / w2) ** b1 * (omega / w2) ** (-b2)
    return np.where(omega < w_min, 0.0, np.where(omega <= w2, s1, s2))


__all__ = ["bifractal_hdc", "monofractal_hdc", "spectrum_velocity_frame"]
