"""Surface-geometry kernels of the DIK model (MODEL.md §2.5-2.8, §4.3, §4.5).

Plain numpy, broadcasting over all arguments; lengths in m, omega in rad/s.
"""

from __future__ import annotations

import numpy as np

__all__ = ["K_L", "hdc_model", "log_spectrum", "spectrum", "log_cascade", "cascade",
           "summit_density", "bifractal_factor", "sigma_from_xi_perp"]

#: Load-balance constant of MODEL.md §4.5: (0.09 pi)^(-2/3) (808 pi)^(-1/3) = 0.170171.
K_L = (0.09 * np.pi) ** (-2.0 / 3.0) * (808.0 * np.pi) ** (-1.0 / 3.0)
#: Prefactor of Eq. (11).
C11 = 0.09 * np.pi
#: Denominator constant of Eq. (14).
C14 = 808.0 * np.pi


def hdc_model(lam, xi_perp, xi_par, lambda2, D1, D2):
    """Bifractal height-difference correlation C_z(lambda) [m^2], Eqs. (3)-(4) with A1 (MODEL.md §2.5)."""
    lam = np.asarray(lam, dtype=float)
    H1, H2 = 3.0 - np.asarray(D1), 3.0 - np.asarray(D2)
    meso = xi_perp**2 * (np.minimum(lam, xi_par) / xi_par) ** (2 * H1)
    micro = xi_perp**2 * (lambda2 / xi_par) ** (2 * H1) * (lam / lambda2) ** (2 * H2)
    return np.where(lam < lambda2, micro, meso)


def log_spectrum(omega, velocity, xi_perp, xi_par, lambda2, D1, D2):
    """ln S(omega) of the velocity-frame spectrum, Eqs. (5)-(6) with A2 (MODEL.md §2.6).

    S [s] is the spectral density of z/xi_par seen at sliding velocity v; it
    vanishes below omega_min = 2 pi v/xi_par (returns -inf there).
    """
    omega = np.asarray(omega, dtype=float)
    b1, b2 = 7.0 - 2.0 * np.asarray(D1), 7.0 - 2.0 * np.asarray(D2)
    w_min = 2 * np.pi * velocity / xi_par
    w2 = 2 * np.pi * velocity / lambda2
    ln_s0 = np.log((3.0 - D1) * xi_perp**2 / (2 * np.pi * velocity * xi_par))
    lw = np.log(omega)
    s1 = ln_s0 - b1 * (lw - np.log(w_min))
    s2 = ln_s0 - b1 * np.log(w2 / w_min) - b2 * (lw - np.log(w2))
    out = np.where(omega > w2, s2, s1)
    return np.where(omega < w_min, -np.inf, out)


def spectrum(omega, velocity, xi_perp, xi_par, lambda2, D1, D2):
    """S(omega) [s], Eqs. (5)-(6) (MODEL.md §2.6)."""
    return np.exp(log_spectrum(omega, velocity, xi_perp, xi_par, lambda2, D1, D2))


def log_cascade(lam, xi_par, lambda2, D1, D2):
    """ln Psi(lambda) of the cascade function of Eq. (11) (MODEL.md §4.3); Psi(xi_par) = 1."""
    lam = np.asarray(lam, dtype=float)
    meso = (3 * D1 - 6) * np.log(lam / xi_par)
    micro = (3 * D1 - 6) * np.log(lambda2 / xi_par) + (3 * D2 - 6) * np.log(lam / lambda2)
    return np.where(lam < lambda2, micro, meso)


def cascade(lam, xi_par, lambda2, D1, D2):
    """Psi(lambda) [1] (MODEL.md §4.3)."""
    return np.exp(log_cascade(lam, xi_par, lambda2, D1, D2))


def summit_density(D2):
    """Dimensionless summit density n_s = (3 - beta2)/(5 - beta2) = (D2 - 2)/(D2 - 1) (MODEL.md §2.8, A6)."""
    D2 = np.asarray(D2, dtype=float)
    return (D2 - 2.0) / (D2 - 1.0)


def bifractal_factor(xi_par, lambda2, D1, D2):
    """Lambda = (lambda2/xi_par)^(3 (D2 - D1)) of Eq. (11) (MODEL.md §4.3)."""
    return (np.asarray(lambda2) / xi_par) ** (3.0 * (np.asarray(D2) - D1))


def sigma_from_xi_perp(xi_perp):
    """sigma_HD = xi_perp/sqrt(2) [m] when no height data are given (A3, MODEL.md §2.2)."""
    return np.asarray(xi_perp, dtype=float) / np.sqrt(2.0)
