"""Synthetic bifractal self-affine profiles with known descriptors (THEORY.md §2.4-2.6).

Method: Fourier filtering of Gaussian white noise with a PSD designed from
the bifractal HDC itself.  For a stationary profile with the one-sided PSD
C(q) (∫C dq = σ², :mod:`fricxr.surface.psd`) the expected HDC is

    C_z(λ) = 2 ∫_0^∞ C(q) (1 − cos qλ) dq.

The sharp-cornered model of §2.5 is not exactly the HDC of any stationary
process (its covariance ξ⊥²/2 − C_z/2 has a concave corner at ξ∥ with
2H1 > 1 and is not positive definite), so log C(q) is chosen — piecewise
linear in log q, 16 nodes per decade between 2π/L and the Nyquist wavenumber
π/Δx, with a weak curvature penalty — by least squares of
``log C_z[C](λ_k) − log C_model(λ_k)`` over the default HDC lags (Δx … L/4).
The start is the three-range power law of THEORY.md §2.6, Eqs. (5)-(6) mapped to q
(exponents β_i = 7 − 2D_i) with amplitudes from the asymptotic matching
``C_z ≈ 2 C0 q0^β I(β) λ^(β−1)``, ``I(β) = π/(2Γ(β) sin(π(β−1)/2))``.
With 16 nodes per decade and a curvature weight 0.05 the designed
HDC follows the model within 5 % (granite) / 7 % (asphalt) at the corners and
far better elsewhere, and its bifractal fit returns the descriptors to better
than 1 % (attrs ``calibration_error``: the largest deviation, absolute for D,
in log for the lengths).  The profile is
drawn on a periodic grid of 2n points and its first n are kept, so the two
ends are not correlated.
"""

from __future__ import annotations

import contextlib
import functools
import math

import numpy as np
import scipy.special
import xarray as xr

from .. import constructors, schema
from ..errors import ModelError
from .bifractal import bifractal_hdc, fit_bifractal_arrays
from .hdc import default_lags


def _I(beta):
    return math.pi / (2.0 * scipy.special.gamma(beta) * math.sin(math.pi * (beta - 1.0) / 2.0))


def psd_three_range(q, C0, q0, q2, beta1, beta2):
    """The three-range power-law PSD of the module docstring [m^3] at wavenumbers q [1/m]."""
    q = np.asarray(q, dtype=float)
    with np.errstate(divide="ignore", over="ignore"):
        meso = C0 * (q / q0) ** (-beta1)
        micro = C0 * (q2 / q0) ** (-beta1) * (q / q2) ** (-beta2)
    return np.where(q < q0, C0, np.where(q < q2, meso, micro))


def _variance(C0, q0, q2, b1, b2):
    return C0 * q0 * (1.0 + (1.0 - (q2 / q0) ** (1.0 - b1)) / (b1 - 1.0) + (q2 / q0) ** (1.0 - b1) / (b2 - 1.0))


def _asymptotic_start(D1, D2, xi_perp, xi_par, lambda2):
    H1, H2 = 3.0 - D1, 3.0 - D2
    b1, b2 = 1.0 + 2 * H1, 1.0 + 2 * H2
    K = xi_perp**2 * xi_par ** (-2 * H1) / (2.0 * _I(b1))          # C0 q0^b1
    if abs(b2 - b1) > 1e-6:
        q2 = (_I(b1) / _I(b2)) ** (1.0 / (b2 - b1)) / lambda2
    else:
        q2 = 2 * math.pi / lambda2

    def f(lq0):
        q0 = math.exp(lq0)
        return math.log(_variance(K * q0 ** (-b1), q0, q2, b1, b2)) - math.log(xi_perp**2 / 2)

    lo, hi = math.log(q2) - 40, math.log(q2) - 1e-9
    if f(lo) * f(hi) > 0:  # meso range too short for the matching: start without it
        q0 = q2 * (1 - 1e-9)
        return [xi_perp**2 / 2 / _variance(1.0, q0, q2, b1, b2), q0, q2, b1, b2]
    import scipy.optimize

    q0 = math.exp(scipy.optimize.brentq(f, lo, hi))
    return [K * q0 ** (-b1), q0, q2, b1, b2]


def _design(D1, D2, xi_perp, xi_par, lambda2, n, dx, theta0=None, per_decade=16, fine=120, T=200.0, smooth=0.05):
    """Node wavenumbers qp [1/m] and log C at them (see module docstring)."""
    lags = default_lags(n) * dx
    target = np.log(bifractal_hdc(lags, D1, D2, xi_perp, xi_par, lambda2))
    q_lo, q_hi = 2 * math.pi / (n * dx), math.pi / dx
    nd = math.log10(q_hi / q_lo)
    qf = np.logspace(math.log10(q_lo), math.log10(q_hi), int(nd * fine) + 1)
    w = np.zeros_like(qf)
    w[:-1] += np.diff(qf) / 2
    w[1:] += np.diff(qf) / 2
    ql = qf[None, :] * lags[:, None]
    # beyond qλ = T the cosine averages out over the quadrature cells
    G = w[None, :] * 2.0 * (1.0 - np.where(ql < T, np.cos(ql), 0.0))
    G[:, 0] += 2.0 * (q_lo - np.sin(q_lo * lags) / lags)   # flat C below 2π/L
    qp = np.logspace(math.log10(q_lo), math.log10(q_hi), int(math.ceil(nd * per_decade)) + 1)
    P = _interp_matrix(np.log(qp), np.log(qf))
    if theta0 is None:
        theta0 = np.log(psd_three_range(qp, *_asymptotic_start(D1, D2, xi_perp, xi_par, lambda2)))
    D2m = np.diff(np.eye(qp.size), 2, axis=0) * smooth

    def fun(th):
        return np.r_[np.log(G @ np.exp(P @ th)) - target, D2m @ th]

    def jac(th):
        c = np.exp(P @ th)
        return np.vstack([(G * c[None, :]) @ P / (G @ c)[:, None], D2m])

    import scipy.optimize   # here, not at import: scipy.optimize costs 0.1 s and most users never synthesise

    with _one_blas_thread():
        res = scipy.optimize.least_squares(fun, theta0, jac=jac, method="trf")
    return qp, res.x, lags, np.exp(np.log(G @ np.exp(P @ res.x)))


def _interp_matrix(xp, x):
    idx = np.clip(np.searchsorted(xp, x) - 1, 0, xp.size - 2)
    t = np.clip((x - xp[idx]) / (xp[idx + 1] - xp[idx]), 0.0, 1.0)
    P = np.zeros((x.size, xp.size))
    P[np.arange(x.size), idx] = 1 - t
    P[np.arange(x.size), idx + 1] = t
    return P


def designed_psd(q, qp, theta):
    """Designed PSD [m^3] at q [1/m]: log-log linear between nodes, flat below, zero above the last node."""
    q = np.asarray(q, dtype=float)
    lq = np.log(np.clip(q, qp[0], qp[-1]))
    out = np.exp(np.interp(lq, np.log(qp), theta))
    return np.where(q > qp[-1] * (1 + 1e-12), 0.0, out)


def _one_blas_thread():
    """Context limiting BLAS to one thread: the design's matrices are small (~100 x 700), and a
    multi-threaded BLAS spinning on a busy 2-core machine made the first call 10x slower."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # optional: without it BLAS keeps its own setting
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


@functools.lru_cache(maxsize=16)
def _calibrated(D1, D2, xi_perp, xi_par, lambda2, n, dx):
    """Designed spectrum nodes and the largest error of the bifractal fit of its expected HDC."""
    target = np.array([D1, D2, xi_perp, xi_par, lambda2])
    qp, theta, lags, cz = _design(D1, D2, xi_perp, xi_par, lambda2, n, dx)
    res = fit_bifractal_arrays(lags, cz)
    got = np.array([res.params[k].value for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2")])
    err = float(np.max(np.abs(np.r_[got[:2] - target[:2], np.log(got[2:] / target[2:])])))
    return qp, theta, err


def _whole(name, value, low):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) and not (
            isinstance(value, float) and value.is_integer()):
        raise ModelError(f"synthetic_profile: {name} = {value!r}; give a whole number >= {low}.")
    if int(value) < low:
        raise ModelError(f"synthetic_profile: {name} = {value!r}; give a whole number >= {low}.")
    return int(value)


def _checked(D1, D2, xi_perp, xi_par, lambda2, n, dx, lines):
    """Descriptors checked by :func:`fricxr.schema.check_parameter` and the resolution rule (module docstring)."""
    what = "synthetic_profile"
    vals = {k: schema.check_parameter(k, v, what=what, scalar=True) for k, v in
            (("D1", D1), ("D2", D2), ("xi_perp", xi_perp), ("xi_par", xi_par), ("lambda2", lambda2), ("dx", dx))}
    for name in ("D1", "D2"):
        if not vals[name] > 2.0:
            raise ModelError(f"{what}: {name} = {vals[name]} must lie in (2, 3) (THEORY.md §2.4, Eq. 1): "
                             "D = 2 is a smooth profile that a spectrum cannot reach.")
    if not vals["lambda2"] < vals["xi_par"]:
        raise ModelError(f"{what}: need lambda2 < xi_par (got lambda2={vals['lambda2']:.3g} m, "
                         f"xi_par={vals['xi_par']:.3g} m).")
    n = _whole("n", n, 16)
    lines = None if lines is None else _whole("lines", lines, 1)
    if not (10 * vals["dx"] <= vals["lambda2"] and 16 * vals["xi_par"] <= n * vals["dx"]):
        raise ModelError(f"{what}: resolve both ranges: need lambda2 >= 10 dx ({10 * vals['dx']:.3g} m) and "
                         f"a length n dx >= 16 xi_par ({16 * vals['xi_par']:.3g} m); got {vals['lambda2']:.3g} m "
                         f"and {n * vals['dx']:.3g} m.")
    return vals["D1"], vals["D2"], vals["xi_perp"], vals["xi_par"], vals["lambda2"], n, vals["dx"], lines


def synthetic_heights(D1, D2, xi_perp, xi_par, lambda2, n, dx, seed=None, lines=None):
    """Kernel of :func:`synthetic_profile`: array (n,) or (lines, n) of heights [m]."""
    D1, D2, xi_perp, xi_par, lambda2, n, dx, lines = _checked(D1, D2, xi_perp, xi_par, lambda2, n, dx, lines)
    qp, theta, _ = _calibrated(float(D1), float(D2), float(xi_perp), float(xi_par), float(lambda2), n, float(dx))
    import scipy.fft

    M = scipy.fft.next_fast_len(2 * n, real=True)
    dq = 2 * math.pi / (M * dx)
    q = dq * np.arange(M // 2 + 1)
    lam = designed_psd(q, qp, theta) * dq * M / 2.0   # circulant eigenvalues of the covariance
    lam[0] = 0.0
    if M % 2 == 0:
        lam[-1] *= 2.0  # the Nyquist term is its own mirror
    rng = np.random.default_rng(seed)
    nl = 1 if lines is None else int(lines)
    eps = rng.standard_normal((nl, M))
    z = scipy.fft.irfft(scipy.fft.rfft(eps, axis=-1) * np.sqrt(lam), n=M, axis=-1)[:, :n]
    return z[0] if lines is None else z


def synthetic_profile(D1, D2, xi_perp, xi_par, lambda2, n, dx, seed=None, *, lines=None) -> xr.Dataset:
    """A bifractal self-affine profile with known descriptors (THEORY.md §2.4-2.6).

    Parameters
    ----------
    D1, D2 : float
        Fractal dimensions of the mesoscopic (λ2 < λ < ξ∥) and microscopic range.
    xi_perp, xi_par, lambda2 : float
        ξ⊥, ξ∥, λ2 [m].
    n : int
        Points per line (length ``n dx`` at least 16 ξ∥).
    dx : float
        Sampling step [m] (at most λ2/10).
    seed : int or numpy.random.Generator, optional
        Random seed (reproducible output).
    lines : int, optional
        Number of independent lines; gives a ``line`` dim (stackable).

    Returns
    -------
    xarray.Dataset
        A ``profile`` with ``height`` [m] whose expected HDC, fitted with the
        bifractal model over dx … L/4, returns the given descriptors (module
        docstring); they are stored in attrs ``true_*``.

    Examples
    --------
    >>> p = synthetic_profile(2.3, 2.6, 100e-6, 1e-3, 1e-5, 2**14, 1e-6, seed=1)
    >>> p.sizes["x"], p["height"].attrs["units"]
    (16384, 'm')
    """
    D1, D2, xi_perp, xi_par, lambda2, n, dx, lines = _checked(D1, D2, xi_perp, xi_par, lambda2, n, dx, lines)
    z = synthetic_heights(D1, D2, xi_perp, xi_par, lambda2, n, dx, seed, lines)
    _, _, err = _calibrated(D1, D2, xi_perp, xi_par, lambda2, n, dx)
    truth = dict(D1=float(D1), D2=float(D2), xi_perp=float(xi_perp), xi_par=float(xi_par), lambda2=float(lambda2))
    attrs = {f"true_{k}": v for k, v in truth.items()}
    attrs.update(calibration_error=err)
    ds = constructors.profile_dataset(z, dx=dx, attrs=attrs)
    return schema.add_provenance(ds, "surface.synthetic_profile",
                                 parameters={**truth, "n": int(n), "dx": float(dx),
                                             "seed": seed if isinstance(seed, (int, type(None))) else repr(seed),
                                             "lines": lines})


__all__ = ["synthetic_profile", "synthetic_heights", "psd_three_range", "designed_psd"]
