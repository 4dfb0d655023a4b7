"""Per-point scalar reference of Persson's friction (THEORY.md §16.3), for tests and benchmarks.

Independent of the tabulated kernels: the modulus is the exact Prony sum at
every frequency, the angular integrals are adaptive ``scipy.integrate.quad_vec``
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


__all__ = ["persson_point"]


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
    q = np.asarray(q, float)
    lq, lc = np.log(q), np.log(np.asarray(c, float))
    lo = math.log(q[0] if q0 is None else q0)
    hi = math.log(q[-1] if q1 is None else q1)
    e_s = (1.0 - poisson**2) * pressure
    aT = 10.0**log_aT

    tau = np.asarray(tau, float)
    g = factor * np.asarray(g, float)
    ge = factor * float(ge)

    def integrand(p, omega):
        x = omega * math.cos(p) * tau
        den = 1.0 / (1.0 + x * x)
        loss = float(g @ (x * den))
        storage = ge + float(g @ (x * x * den))
        return np.array([math.cos(p) * loss, storage * storage + loss * loss])

    def phis(omega):
        val = scipy.integrate.quad_vec(integrand, 0.0, math.pi / 2, epsabs=0.0, epsrel=1e-10, args=(omega,),
                                       norm="max")[0]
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
