"""Prony (generalized Maxwell) representation of a linear viscoelastic solid.

This is the material currency of fricxr: the friction model (THEORY.md §5, §4)
evaluates storage and loss moduli from it at any angular frequency.

    G'(w)  = G_e + sum_i g_i w^2 tau_i^2 / (1 + w^2 tau_i^2)
    G''(w) =       sum_i g_i w tau_i   / (1 + w^2 tau_i^2)

(THEORY.md §11.2; w in rad/s, tau in s, g and G_e in Pa.)
"""

from __future__ import annotations

import numpy as np

from ..errors import SchemaError
from ..rules import numbers

__all__ = ["prony_kernels", "prony_moduli", "prony_complex_modulus", "decade_grid"]


def prony_kernels(omega, tau):
    """Kernel matrices of the storage and loss moduli of a Prony series (THEORY.md §11.2).

    Returns ``(storage_kernel, loss_kernel)`` of shape (K, N) with
    G'(w_k) = G_e + sum_i g_i S_ki and G''(w_k) = sum_i g_i L_ki, where
    S = (w tau)^2/(1 + (w tau)^2) and L = w tau/(1 + (w tau)^2).
    """
    x = np.asarray(omega, dtype=float)[:, None] * np.asarray(tau, dtype=float)[None, :]
    den = 1.0 / (1.0 + x * x)
    return 1.0 - den, x * den


def decade_grid(tau_min, tau_max, per_decade):
    """Relaxation times 10^(k/per_decade) for every integer k covering [tau_min, tau_max] [s].

    Grids of different compounds fitted with the same ``per_decade`` coincide
    where they overlap, so their Prony series stack on one ``sample`` dim.
    """
    lo = np.floor(np.log10(tau_min) * per_decade + 1e-9)
    hi = np.ceil(np.log10(tau_max) * per_decade - 1e-9)
    return 10.0 ** (np.arange(lo, max(hi, lo + 1) + 1) / per_decade)


def prony_moduli(omega, tau, g, ge, *, chunk: int = 2_000_000):
    """Storage and loss modulus of a Prony series (THEORY.md §11.2).

    Parameters
    ----------
    omega : array_like, shape (..., K)
        Angular frequency [rad/s].  Its leading dims broadcast against those
        of ``g``/``ge``; a 1-D ``omega`` is evaluated for every material.
    tau : array_like, shape (N,) or (..., N)
        Relaxation times [s] (last axis = Prony terms).
    g : array_like, shape (..., N)
        Relaxation strengths [Pa].
    ge : array_like, shape (...)
        Equilibrium modulus [Pa].
    chunk : int
        Largest number of frequency × term products formed at once.

    Returns
    -------
    storage, loss : ndarray, shape broadcast(omega.shape, ge.shape + (K,))
        G'(w), G''(w) [Pa] (or E', E'' if the strengths are tensile).

    Examples
    --------
    >>> import numpy as np
    >>> storage, loss = prony_moduli(np.array([1e3]), np.array([1e-3]), np.array([1e6]), 1e5)
    >>> float(storage[0]), float(loss[0])                           # omega tau = 1: g/2 each
    (600000.0, 500000.0)
    """
    omega = numbers(omega, "omega", "prony_moduli")
    tau = numbers(tau, "tau", "prony_moduli")
    g = numbers(g, "g", "prony_moduli")
    ge = numbers(ge, "ge", "prony_moduli")
    if tau.ndim == 0 or g.ndim == 0 or tau.shape[-1] != g.shape[-1] or tau.shape[-1] == 0 or omega.size == 0:
        raise SchemaError(f"prony_moduli: tau {tau.shape} and g {g.shape} must hold the same number (>= 1) of Prony terms "
                          "along their last axis.")
    scalar = omega.ndim == 0
    if scalar:
        omega = omega[None]
    if tau.ndim == 1 and omega.ndim == 1:
        # shared relaxation times and frequencies: two matrix products for all materials
        stor_k, loss_k = prony_kernels(omega, tau)
        lead = np.broadcast_shapes(g.shape[:-1], ge.shape)
        g2 = np.broadcast_to(g, lead + g.shape[-1:]).reshape(-1, g.shape[-1])
        storage = (g2 @ stor_k.T).reshape(lead + omega.shape) + np.broadcast_to(ge, lead)[..., None]
        loss = (g2 @ loss_k.T).reshape(lead + omega.shape)
        if scalar:
            return storage[..., 0], loss[..., 0]
        return storage, loss
    lead = np.broadcast_shapes(g.shape[:-1], tau.shape[:-1], ge.shape)
    shape = np.broadcast_shapes(lead + (1,), omega.shape)
    om = np.broadcast_to(omega, shape)
    tau_b = np.broadcast_to(tau, shape[:-1] + (tau.shape[-1],))
    g_b = np.broadcast_to(g, shape[:-1] + (g.shape[-1],))
    ge_b = np.broadcast_to(ge, shape[:-1])
    storage = np.empty(shape)
    loss = np.empty(shape)
    k_total, n_terms = shape[-1], tau.shape[-1]
    n_lead = int(np.prod(shape[:-1], dtype=np.int64)) or 1
    step = max(1, chunk // max(1, n_terms * n_lead))
    for start in range(0, k_total, step):
        sl = slice(start, min(k_total, start + step))
        x = om[..., sl, None] * tau_b[..., None, :]
        x2 = x * x
        den = 1.0 / (1.0 + x2)
        storage[..., sl] = ge_b[..., None] + np.einsum("...kn,...n->...k", x2 * den, g_b)
        loss[..., sl] = np.einsum("...kn,...n->...k", x * den, g_b)
    if scalar:
        return storage[..., 0], loss[..., 0]
    return storage, loss


def prony_complex_modulus(omega, tau, g, ge):
    """Magnitude |G*| = sqrt(G'^2 + G''^2) [Pa] of a Prony series (see :func:`prony_moduli`)."""
    storage, loss = prony_moduli(omega, tau, g, ge)
    return np.hypot(storage, loss)
