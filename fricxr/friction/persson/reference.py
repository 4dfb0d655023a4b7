"""Per-point scalar reference of Persson's friction (THEORY.md §16.3), for tests and benchmarks.

Independent of the tabulated kernels: the modulus is the exact Prony sum at
every frequency (:func:`persson_point`) or the measured master curve itself,
interpolated at every frequency by its own PCHIP in log-log with the
continuation rule of THEORY.md §16.6 (:func:`persson_point_tabulated`), the angular integrals are adaptive ``scipy.integrate.quad_vec``
over φ ∈ (0, π/2), and G and μ are integrated together in ln q as an ODE
(``solve_ivp``, DOP853):

    dG/d ln q = q^4 C Φ_G / (8 E_s²),     dμ/d ln q = q^4 C erf(1/(2√G)) Φ_μ / (2 E_s).

Slow (about a second per point) and accurate to ~1e-8.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.integrate
import scipy.special


__all__ = ["persson_point", "persson_point_tabulated", "persson_point_modulus", "tabulated_modulus"]


def persson_point(q, c, velocity, pressure, tau, g, ge, *, factor=1.0, poisson=0.5, log_aT=0.0, q0=None,
                  q1=None, rtol=1e-9):
    """μ and P(q1) of one case.

    Parameters
    ----------
    q, c : ndarray
        Wavenumbers [1/m] and areal PSD [m^4] (log-log interpolated between them).
    velocity, pressure : float
        v [m/s], σ0 [Pa].
    tau, g, ge : ndarray, ndarray, float
        Prony relaxation times [s], strengths and equilibrium modulus [Pa].
    factor : float
        Multiplies the Prony moduli (2(1 + ν) for shear data).
    log_aT : float
        log10 a_T of the test temperature.

    Returns
    -------
    (mu, contact_area_ratio) : (float, float)
    """
    tau = np.asarray(tau, float)
    g = factor * np.asarray(g, float)
    ge = factor * float(ge)

    def modulus(omega):
        x = omega * tau
        den = 1.0 / (1.0 + x * x)
        return ge + float(g @ (x * x * den)), float(g @ (x * den))

    return persson_point_modulus(q, c, velocity, pressure, modulus, poisson=poisson, log_aT=log_aT, q0=q0, q1=q1,
                                 rtol=rtol)


def tabulated_modulus(frequency, storage, loss, factor=1.0):
    """E'(ω), E''(ω) [Pa] of a tabulated master curve: PCHIP of ln E over ln ω through the points (runs
    closer than 0.01 decade merged to their mean),
    beyond them the power law of a least-squares line through the outermost decade (E' slope clipped to
    [0, 2], E'' to [-1, 1]); the rule of THEORY.md §16.6, written out again here."""
    from scipy.interpolate import PchipInterpolator

    def one(y, bounds):
        f = np.asarray(frequency, float)
        y = np.asarray(y, float)
        ok = np.isfinite(f) & np.isfinite(y) & (f > 0) & (y > 0)
        x, ly = np.log(2 * math.pi * f[ok]), np.log(y[ok])
        order = np.argsort(x)
        x, ly = x[order], ly[order]
        ux, uy, run = [], [], [0]          # runs of points < 0.01 decade apart become their mean
        for k in range(1, x.size + 1):
            if k == x.size or x[k] - x[k - 1] >= 0.01 * math.log(10):
                ux.append(x[run].mean())
                uy.append(ly[run].mean())
                run = [k]
            else:
                run.append(k)
        ux, uy = np.array(ux), np.array(uy)
        spline = PchipInterpolator(ux, uy, extrapolate=False)

        def end(side):
            sel = ux <= ux[0] + math.log(10) if side == 0 else ux >= ux[-1] - math.log(10)
            if sel.sum() < 3:
                sel = np.arange(ux.size) < 3 if side == 0 else np.arange(ux.size) >= ux.size - 3
            return float(np.clip(np.polyfit(ux[sel], uy[sel], 1)[0], *bounds))

        lo, hi = end(0), end(1)

        def ev(lw):
            lw = np.asarray(lw, float)
            out = spline(np.clip(lw, ux[0], ux[-1]))
            out = np.where(lw < ux[0], uy[0] + lo * (lw - ux[0]), out)
            return np.exp(np.where(lw > ux[-1], uy[-1] + hi * (lw - ux[-1]), out))

        return ev

    e1, e2 = one(storage, (0.0, 2.0)), one(loss, (-1.0, 1.0))

    def modulus(omega):
        lw = np.log(omega)
        return factor * e1(lw), factor * e2(lw)

    return modulus


def _dense_angle_rule(n_phi=400, per_unit=24, y_max=28.0):
    """Nodes x = cos φ, weights for ∫_0^{π/2} f(cos φ) dφ: Gauss–Legendre in φ on [0, π/3] and in y = −ln x
    on [ln 2, y_max] (composite, unit panels) — a dense rule for non-smooth (interpolated) moduli."""
    g, w = np.polynomial.legendre.leggauss(n_phi)
    phi = (g + 1) * math.pi / 6
    xs, ws = [np.cos(phi)], [w * math.pi / 6]
    g2, w2 = np.polynomial.legendre.leggauss(per_unit)
    edges = np.r_[math.log(2.0), np.arange(1.0, y_max + 1.0)]
    for a, b in zip(edges[:-1], edges[1:]):
        y = a + (g2 + 1) * (b - a) / 2
        x = np.exp(-y)
        xs.append(x)
        ws.append(w2 * (b - a) / 2 * x / np.sqrt(1 - x * x))
    return np.concatenate(xs), np.concatenate(ws)


def persson_point_tabulated(q, c, velocity, pressure, frequency, storage, loss, *, factor=1.0, poisson=0.5,
                            log_aT=0.0, q0=None, q1=None, rtol=1e-9):
    """μ and P(q1) of one case on a tabulated master curve (frequency [Hz], E' and E'' [Pa] as measured)."""
    return persson_point_modulus(q, c, velocity, pressure, tabulated_modulus(frequency, storage, loss, factor),
                                 poisson=poisson, log_aT=log_aT, q0=q0, q1=q1, rtol=rtol, angle="dense")


def persson_point_modulus(q, c, velocity, pressure, modulus, *, poisson=0.5, log_aT=0.0, q0=None, q1=None,
                          rtol=1e-9, angle="adaptive"):
    """μ and P(q1) of one case for any ``modulus(omega) -> (E', E'')`` [Pa] (module docstring).

    ``angle='adaptive'``: quad_vec over φ (scalar modulus calls); ``'dense'``: a dense fixed rule
    (:func:`_dense_angle_rule`, 1000 nodes; the modulus called on arrays).
    """
    q = np.asarray(q, float)
    lq, lc = np.log(q), np.log(np.asarray(c, float))
    lo = math.log(q[0] if q0 is None else q0)
    hi = math.log(q[-1] if q1 is None else q1)
    e_s = (1.0 - poisson**2) * pressure
    aT = 10.0**log_aT

    def integrand(p, omega):
        w = omega * math.cos(p)
        if w <= 0:
            return np.zeros(2)
        storage, loss = modulus(w)
        return np.array([math.cos(p) * loss, storage * storage + loss * loss])

    xs, ws = _dense_angle_rule() if angle == "dense" else (None, None)

    def phis(omega):
        if angle == "dense":
            storage, loss = modulus(omega * xs)
            return 4.0 * float(ws @ (xs * loss)), 4.0 * float(ws @ (storage * storage + loss * loss))
        val = scipy.integrate.quad_vec(integrand, 0.0, math.pi / 2, epsabs=0.0, epsrel=max(rtol * 0.1, 1e-12),
                                       args=(omega,), norm="max")[0]
        return 4.0 * val[0], 4.0 * val[1]

    def rhs(x, y):
        qq = math.exp(x)
        cc = math.exp(np.interp(x, lq, lc))
        pm, pg = phis(qq * velocity * aT)
        G = max(y[0], 0.0)
        P = 1.0 if G == 0.0 else math.erf(0.5 / math.sqrt(G))
        return [qq**4 * cc * pg / (8.0 * e_s**2), qq**4 * cc * P * pm / (2.0 * e_s)]

    sol = scipy.integrate.solve_ivp(rhs, (lo, hi), [0.0, 0.0], method="DOP853", rtol=rtol, atol=1e-30,
                                    max_step=math.log(10.0) / 8)
    G, mu = sol.y[0, -1], sol.y[1, -1]
    return float(mu), float(math.erf(0.5 / math.sqrt(G)))
