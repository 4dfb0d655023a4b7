"""The DIK friction model as the fits see it (THEORY.md §8; Eqs. 8, 15, 16).

The fits never solve contact mechanics: they take ``mu1(v)``, the
hysteresis friction computed with b = 1 (exact because mu_Hys is linear in
b, THEORY §10, A18), and the contact-area ratio ``ac(v)`` from one
simulation, and combine them with b, tau0 and v_c here.  ``pressure`` may be
a scalar or one value per point (several pressures fitted together).
"""

from __future__ import annotations

import numpy as np

from ..dik.adhesion import shear_strength

LN10 = np.log(10.0)
RESIDUALS = ("log", "linear")


def adhesion_basis(velocity, ac, vc, modulus_ratio, n, pressure):
    """mu_Adh per unit tau0 [1/Pa]: ``beta = tau_s(v; tau0=1) A_c/A0 / sigma0`` (Eqs. 15, 16).

    Parameters
    ----------
    velocity : array_like [m/s]
    ac : array_like [1]
        Real over nominal contact area A_c/A0 at ``velocity``.
    vc : float or array_like [m/s]
        Critical velocity; an array with a trailing length-1 axis gives a
        grid of bases (used by the tau0 profile).
    modulus_ratio, n : float
        E_inf/E0 and the adhesion exponent (from DMA, not fitted).
    pressure : float or array_like [Pa]
        Nominal pressure sigma0 (one value, or one per point).
    """
    return shear_strength(velocity, 1.0, vc, modulus_ratio, n) * np.asarray(ac, dtype=float) / pressure


def friction_model(velocity, mu1, ac, b, tau0, vc, modulus_ratio, n, pressure):
    """Total friction mu = b mu1 + tau_s A_c/(sigma0 A0), THEORY.md Eqs. (8), (10), (15), (16).

    Returns ``(mu, mu_hys, mu_adh)``; with ``tau0 = 0`` this is wet friction.
    """
    mu_hys = b * np.asarray(mu1, dtype=float)
    mu_adh = tau0 * adhesion_basis(velocity, ac, vc, modulus_ratio, n, pressure)
    return mu_hys + mu_adh, mu_hys, mu_adh


def jacobian_dry(vm, x, a, b, tau0, lv, modulus_ratio, n, pressure):
    """d mu / d(b, tau0, log10_vc) of the dry model (Eqs. 8, 15, 16), shape (N, 3)."""
    vc = 10.0 ** lv
    u = 1.0 + vc / vm
    beta = adhesion_basis(vm, a, vc, modulus_ratio, n, pressure)
    d_beta_dlv = a / pressure * modulus_ratio * (-n) * u ** (-n - 1.0) * (vc / vm) * LN10
    return np.stack([np.broadcast_to(x, beta.shape), beta, tau0 * d_beta_dlv], axis=-1)


def residuals(measured, model, weights, residual):
    """Weighted residuals ``w (ln y - ln m)`` or ``w (y - m)``."""
    if residual == "log":
        return weights * (np.log(measured) - np.log(np.maximum(model, 1e-300)))
    return weights * (measured - model)


__all__ = ["adhesion_basis", "friction_model", "jacobian_dry", "residuals", "LN10", "RESIDUALS"]
