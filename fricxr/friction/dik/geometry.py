"""Surface-geometry kernels of the DIK model (THEORY.md §2.5-2.8, §4.3, §4.5).

Plain numpy, broadcasting over all arguments; lengths in m, omega in rad/s.
"""

from __future__ import annotations

import numpy as np

from ...surface.bifractal import bifractal_hdc, spectrum_velocity_frame

__all__ = ["K_L", "hdc_model", "log_spectrum", "spectrum", "log_cascade", "cascade",
           "summit_density", "bifractal_factor", "sigma_from_xi_perp"]

#: Load-balance constant of THEORY.md §4.5: (0.09 pi)^(-2/3) (808 pi)^(-1/3) = 0.170171.
K_L = (0.09 * np.pi) ** (-2.0 / 3.0) * (808.0 * np.pi) ** (-1.0 / 3.0)
#: Prefactor of Eq. (11).
C11 = 0.09 * np.pi
#: Denominator constant of Eq. (14).
C14 = 808.0 * np.pi


def hdc_model(lam, xi_perp, xi_par, lambda2, D1, D2):
    """Bifractal C_z(lambda) [m^2] (THEORY.md §2.5): :func:`fricxr.surface.bifractal_hdc` in contact-equation order."""
    return bifractal_hdc(lam, D1, D2, xi_perp, xi_par, lambda2)


def spectrum(omega, velocity, xi_perp, xi_par, lambda2, D1, D2):
    """S(omega) [s] (THEORY.md §2.6): :func:`fricxr.surface.spectrum_velocity_frame` in contact-equation order."""
    return spectrum_velocity_frame(omega, D1, D2, xi_perp, xi_par, lambda2, velocity)


def log_spectrum(omega, velocity, xi_perp, xi_par, lambda2, D1, D2):
    """ln S(omega); -inf below omega_min = 2 pi v/xi_par."""
    with np.errstate(divide="ignore"):
        return np.log(spectrum(omega, velocity, xi_perp, xi_par, lambda2, D1, D2))


def log_cascade(lam, xi_par, lambda2, D1, D2):
    """ln Psi(lambda) of the cascade function of Eq. (11) (THEORY.md §4.3); Psi(xi_par) = 1."""
    lam = np.asarray(lam, dtype=float)
    meso = (3 * D1 - 6) * np.log(lam / xi_par)
    micro = (3 * D1 - 6) * np.log(lambda2 / xi_par) + (3 * D2 - 6) * np.log(lam / lambda2)
    return np.where(lam < lambda2, micro, meso)


def cascade(lam, xi_par, lambda2, D1, D2):
    """Psi(lambda) [1] (THEORY.md §4.3)."""
    return np.exp(log_cascade(lam, xi_par, lambda2, D1, D2))


def summit_density(D2):
    """Dimensionless summit density n_s = (3 - beta2)/(5 - beta2) = (D2 - 2)/(D2 - 1) (THEORY.md §2.8, A6)."""
    D2 = np.asarray(D2, dtype=float)
    return (D2 - 2.0) / (D2 - 1.0)


def bifractal_factor(xi_par, lambda2, D1, D2):
    """Lambda = (lambda2/xi_par)^(3 (D2 - D1)) of Eq. (11) (THEORY.md §4.3)."""
    return (np.asarray(lambda2) / xi_par) ** (3.0 * (np.asarray(D2) - D1))


def sigma_from_xi_perp(xi_perp):
    """sigma_HD = xi_perp/sqrt(2) [m] when no height data are given (A3, THEORY.md §2.2)."""
    return np.asarray(xi_perp, dtype=float) / np.sqrt(2.0)
