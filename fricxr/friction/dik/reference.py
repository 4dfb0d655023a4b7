"""Straightforward per-point scalar implementation of the DIK model (validation only).

One velocity point at a time: exact Prony moduli, scipy ``brentq`` for the
load balance and Eq. (11), scipy ``quad`` for Eq. (9) — the textbook route of
THEORY.md §4.6 without any tabulation or vectorisation.  It is the baseline of
``benchmarks/bench_friction.py`` and the brute-force reference of the tests.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import integrate, optimize

from ...dma.prony import prony_moduli
from . import geometry as geo
from .adhesion import shear_strength
from .gw import gw_gaussian, log_gw_gaussian

__all__ = ["simulate_point"]


def simulate_point(v, sigma0, surface, tau, g, ge, *, factor=3.0, b=1.0, tau0=0.0, vc=1.0, modulus_ratio=0.0,
                   n=0.0, log_aT=0.0, s_exponents=(1.5, 1.5), lambda_floor=1e-9, epsrel=1e-10):
    """DIK friction at one velocity (THEORY.md §4.6 steps 1-8, §5-7), scalar reference.

    Parameters
    ----------
    v, sigma0 : float
        Velocity [m/s], pressure [Pa].
    surface : dict
        D1, D2, xi_perp, xi_par, lambda2 [m], s; optional sigma_hd [m].
    tau, g, ge : ndarray, ndarray, float
        Prony series (shear if factor = 3).
    Returns
    -------
    dict
        lambda_min, gap_distance, t, t_s, contact_area_ratio, penetration_depth, mu_hys, mu_adh, mu.
    """
    D1, D2 = surface["D1"], surface["D2"]
    xp, xi, l2, s = surface["xi_perp"], surface["xi_par"], surface["lambda2"], surface["s"]
    sig = surface.get("sigma_hd", xp / math.sqrt(2.0))
    a_exp, b_exp = s_exponents
    aT = 10.0**log_aT

    def modulus(w):
        st, lo = prony_moduli(np.array([w * aT]), tau, g, ge)
        return factor * float(np.hypot(st[0], lo[0])), factor * float(lo[0])

    r = xp / xi
    E_xi = modulus(2 * math.pi * v / xi)[0]
    target = sigma0 / (geo.K_L * s ** ((2 * a_exp - b_exp) / 3.0) * r * E_xi)
    t_s = optimize.brentq(lambda x: float(log_gw_gaussian(1.5, np.array([x]), "pbdv")[0]) - math.log(target),
                          -8.0, 30.0, xtol=1e-13, rtol=1e-15)
    d = t_s * sig / s
    t = d / sig
    F0 = float(gw_gaussian(0, t))
    F32 = float(gw_gaussian(1.5, t_s, "pbdv"))
    n_s = float(geo.summit_density(D2))
    B0 = geo.C11 * r * n_s * F0 / (s**a_exp * F32)

    def g11(u):
        lam = math.exp(u)
        return (float(geo.log_cascade(lam, xi, l2, D1, D2)) - math.log(B0)
                - math.log(modulus(2 * math.pi * v / lam)[0] / E_xi))

    u_top, u_floor = math.log(xi), math.log(lambda_floor)
    if g11(u_top) <= 0:
        u_min = u_top
    else:
        du = math.log(10.0) / 20.0
        u_prev, u = u_top, u_top - du
        u_min = u_floor
        while True:
            uu = max(u, u_floor)
            if g11(uu) <= 0:
                u_min = optimize.brentq(g11, uu, u_prev, xtol=1e-13, rtol=1e-15)
                break
            if uu == u_floor:
                break
            u_prev, u = uu, u - du
    lam = math.exp(u_min)
    E_m = modulus(2 * math.pi * v / lam)[0]
    area = (n_s**2 * F0**2 * F32 * E_xi / (r * geo.C14 * s**b_exp * E_m)) ** (1.0 / 3.0)
    zp = sig * float(gw_gaussian(1, t))
    b1, b2 = 7 - 2 * D1, 7 - 2 * D2
    w_min, w2, w_max = 2 * math.pi * v / xi, 2 * math.pi * v / l2, 2 * math.pi * v / lam
    S0 = (3 - D1) * xp**2 / (2 * math.pi * v * xi)

    def f1(u):
        w = math.exp(u)
        return w * w * modulus(w)[1] * S0 * (w / w_min) ** (-b1)

    def f2(u):
        w = math.exp(u)
        return w * w * modulus(w)[1] * S0 * (w_min / w2) ** b1 * (w / w2) ** (-b2)

    integral = integrate.quad(f1, math.log(w_min), math.log(min(w2, w_max)), epsabs=0, epsrel=epsrel, limit=200)[0]
    if w_max > w2:
        integral += integrate.quad(f2, math.log(w2), math.log(w_max), epsabs=0, epsrel=epsrel, limit=200)[0]
    mu_hys = b * zp * integral / (2 * sigma0 * v)
    mu_adh = float(shear_strength(v, tau0, vc, modulus_ratio, n)) * area / sigma0
    return {"lambda_min": lam, "gap_distance": d, "t": t, "t_s": t_s, "contact_area_ratio": area,
            "penetration_depth": zp, "mu_hys": mu_hys, "mu_adh": mu_adh, "mu": mu_hys + mu_adh}
