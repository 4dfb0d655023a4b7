"""Greenwood-Williamson functions F_n(t), THEORY.md §2.9 (chapter Eq. 12).

    F_n(t) = int_t^inf (x - t)^n phi(x) dx      (phi a standardised pdf)

Gaussian phi, two methods:

* ``"pbdv"``: the closed form F_n(t) = Gamma(n+1)/sqrt(2 pi) exp(-t^2/4)
  D_{-n-1}(t) with scipy.special.pbdv (THEORY.md §2.9), used on [-20, 35], a
  six-term asymptotic expansion below -20, the large-t asymptote above 35.
  Note: the pbdv route is often quoted at ~1e-13 accuracy on [-8, 35]; with scipy 1.17 it has
  relative errors up to 3.4e-9 on 5 < t < 6.5 and up to 9e-9 (n = -1/2) on
  -8 < t < -5 (checked against two independent quadratures).
* ``"quadrature"`` (default for n other than 0 and 1): after the substitution
  x = t + s^2, F_n(t) = phi(t) int_0^inf 2 s^(2n+1) exp(-s^2 t - s^4/2) ds, a
  smooth integrand, by 200-point Gauss-Legendre on [0, s_max(t)]: ~2e-13
  relative for all t >= -20 and finite in log form for any t.

F_0 and F_1 use erfc closed forms.  :func:`gw_gaussian` returns 0 for t > 35
(F_n < 1e-260, THEORY.md §2.9); :func:`log_gw_gaussian` stays finite for the
root solvers.  Empirical phi:
F_n(t) = mean(max(x_i - t, 0)^n) over standardised samples.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import special

from ...errors import ModelError

__all__ = ["gw_gaussian", "log_gw_gaussian", "gw_empirical", "EmpiricalGW", "greenwood_williamson"]

_T_LOW, _T_HIGH = -20.0, 35.0
_T_ZERO = 35.0


def _series_negative(n, t):
    """F_n(t) for t << 0: (-t)^n sum_k C(n, 2k) (2k-1)!! t^-2k (tail below t ~ e^{-t^2/2})."""
    total = np.ones_like(t)
    coef, moment = 1.0, 1.0
    for k in range(1, 7):
        coef *= (n - 2 * k + 2) * (n - 2 * k + 1) / ((2 * k - 1) * (2 * k))
        moment *= 2 * k - 1
        total = total + coef * moment / t ** (2 * k)
    return (-t) ** n * total


_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(200)


def _log_gw_quadrature(n, t, chunk=20_000):
    """ln F_n(t) by Gauss-Legendre after x = t + s^2 (see module docstring); t >= -20."""
    out = np.empty(t.shape)
    flat_t, flat_o = t.ravel(), out.reshape(-1)
    x01 = 0.5 * (_GL_NODES + 1.0)
    w01 = 0.5 * _GL_WEIGHTS
    for a in range(0, flat_t.size, chunk):
        tt = flat_t[a:a + chunk, None]
        smax = np.sqrt(np.sqrt(tt * tt + 100.0) - tt)
        sv = x01[None, :] * smax
        f = 2.0 * sv ** (2 * n + 1) * np.exp(-sv * sv * tt - 0.5 * sv**4)
        flat_o[a:a + chunk] = (-0.5 * tt[:, 0] ** 2 - 0.5 * np.log(2 * np.pi)
                               + np.log(smax[:, 0] * (f @ w01)))
    return out


def log_gw_gaussian(n, t, method="quadrature"):
    """ln F_n(t) for a standard normal pdf (THEORY.md §2.9), finite for all finite t.

    Parameters
    ----------
    n : float
        Order, n > -1 (0, 1/2, 1, 3/2 used by the model).
    t : array_like
        Normalised separation [1].
    method : {'quadrature', 'pbdv'}
        Evaluation of orders other than 0 (see the module docstring).
    """
    t = np.asarray(t, dtype=float)
    out = np.empty_like(t)
    if n == 0:
        return special.log_ndtr(-t)
    if method == "quadrature":
        lo = t < _T_LOW
        if np.any(lo):
            out[lo] = np.log(_series_negative(n, t[lo]))
        if np.any(~lo):
            out[~lo] = _log_gw_quadrature(n, t[~lo])
        return out
    lo = t < _T_LOW
    hi = t > _T_HIGH
    mid = ~(lo | hi)
    lg = math.lgamma(n + 1.0) - 0.5 * math.log(2.0 * math.pi)
    if np.any(mid):
        tm = t[mid]
        out[mid] = lg - 0.25 * tm * tm + np.log(special.pbdv(-n - 1.0, tm)[0])
    if np.any(lo):
        out[lo] = np.log(_series_negative(n, t[lo]))
    if np.any(hi):
        th = t[hi]
        # D_nu(t) ~ t^nu e^{-t^2/4} [1 - nu(nu-1)/(2 t^2) + nu(nu-1)(nu-2)(nu-3)/(8 t^4)]
        nu = -n - 1.0
        corr = 1.0 - nu * (nu - 1) / (2 * th**2) + nu * (nu - 1) * (nu - 2) * (nu - 3) / (8 * th**4)
        out[hi] = lg - 0.5 * th * th + nu * np.log(th) + np.log(corr)
    return out


def gw_gaussian(n, t, method="quadrature"):
    """F_n(t) for a standard normal pdf (THEORY.md §2.9); 0 for t > 35 (F_n < 1e-260 there)."""
    t = np.asarray(t, dtype=float)
    if n == 0:
        return np.where(t > _T_ZERO, 0.0, special.ndtr(-t))
    if n == 1:
        return np.where(t > _T_ZERO, 0.0, f1_gaussian(t))
    return np.where(t > _T_ZERO, 0.0, np.exp(log_gw_gaussian(n, t, method)))


def _standardise(samples):
    x = np.asarray(samples, dtype=float).ravel()
    x = x[np.isfinite(x)]
    if x.size < 16:
        raise ModelError(f"empirical Greenwood-Williamson functions: only {x.size} finite height samples; give at least 16.")
    sd = x.std()
    if not sd > 0:
        raise ModelError("empirical Greenwood-Williamson functions: the height samples have zero spread.")
    return np.sort((x - x.mean()) / sd)


def gw_empirical(n, t, samples, *, standardise=True, chunk=4_000_000):
    """Exact F_n(t) of the empirical distribution of ``samples`` (THEORY.md §2.9).

    F_n(t) = (1/N) sum_i max(x_i - t, 0)^n  (n = 0 counts x_i > t).

    Parameters
    ----------
    n : float
        Order >= 0.
    t : array_like
        Normalised separations.
    samples : array_like
        Height samples (standardised here to zero mean and unit std unless
        ``standardise=False``).
    """
    x = _standardise(samples) if standardise else np.sort(np.asarray(samples, dtype=float).ravel())
    t = np.asarray(t, dtype=float)
    flat = t.ravel()
    N = x.size
    idx = np.searchsorted(x, flat, side="right")
    if n == 0:
        return ((N - idx) / N).reshape(t.shape)
    if n == 1:
        csum = np.concatenate([[0.0], np.cumsum(x[::-1])])[::-1]  # csum[i] = sum x[i:]
        return ((csum[idx] - (N - idx) * flat) / N).reshape(t.shape)
    out = np.empty(flat.size)
    step = max(1, chunk // N)
    for s in range(0, flat.size, step):
        d = x[None, :] - flat[s:s + step, None]
        out[s:s + step] = np.where(d > 0, np.abs(d), 0.0) ** n @ np.ones(N) / N
    return out.reshape(t.shape)


class EmpiricalGW:
    """Tabulated empirical F_n for fast vectorised use inside the solvers.

    F_0 and F_1 are exact (sorted samples, cumulative sums); F_1/2 and F_3/2
    are tabulated exactly on a uniform t grid (step ``h``) for the empirical
    distribution of at most ``max_samples`` equal-probability quantiles of the
    samples (all samples if fewer) and interpolated (F_3/2 cubic Hermite with
    dF_3/2/dt = -1.5 F_1/2, F_1/2 linear).
    """

    def __init__(self, samples, *, h=0.01, max_samples=200_000, t_low=-8.0):
        self.x = _standardise(samples)
        N = self.x.size
        # equal-probability quantiles of the (sorted) samples, by interpolation of the order statistics
        xq = self.x if N <= max_samples else np.interp((np.arange(max_samples) + 0.5) / max_samples * N - 0.5,
                                                       np.arange(N), self.x)
        self.t0 = min(t_low, self.x[0] - 1.0)
        self.t_max = self.x[-1]
        self.h = h
        self.grid = np.arange(self.t0, self.t_max + h, h)
        # grid is increasing, xq sorted
        from .._numba import empirical_half_orders_nb  # compiled on use: a sample can hold millions of heights

        self.f12, self.f32 = empirical_half_orders_nb(np.ascontiguousarray(np.sort(xq)), self.grid)
        self._csum = np.concatenate([[0.0], np.cumsum(self.x[::-1])])[::-1]

    def __call__(self, n, t):
        t = np.asarray(t, dtype=float)
        if n == 0 or n == 1:
            N = self.x.size
            idx = np.searchsorted(self.x, t, side="right")
            if n == 0:
                return (N - idx) / N
            return (self._csum[idx] - (N - idx) * t) / N
        u = np.clip((t - self.t0) / self.h, 0.0, self.grid.size - 1.000001)
        i = np.minimum(u.astype(np.intp), self.grid.size - 2)
        w = u - i
        if n == 0.5:
            val = (1 - w) * self.f12[i] + w * self.f12[i + 1]
        elif n == 1.5:
            y0, y1 = self.f32[i], self.f32[i + 1]
            d0, d1 = -1.5 * self.f12[i] * self.h, -1.5 * self.f12[i + 1] * self.h
            w2, w3 = w * w, w * w * w
            val = (2 * w3 - 3 * w2 + 1) * y0 + (w3 - 2 * w2 + w) * d0 + (-2 * w3 + 3 * w2) * y1 + (w3 - w2) * d1
        else:
            raise ModelError(f"EmpiricalGW: order n={n} is not tabulated; use 0, 0.5, 1 or 1.5 (or gw_empirical).")
        val = np.where(t >= self.t_max, 0.0, np.maximum(val, 0.0))
        below = t < self.t0
        if np.any(below):
            val = np.where(below, gw_empirical(n, np.where(below, t, self.t0), self.x, standardise=False), val)
        return val


@functools.lru_cache(maxsize=8)
def gaussian_log_table(n, lo=-8.0, hi=30.0, h=5e-3):
    """Cached (grid, ln F_n(grid)) of the Gaussian F_n, used for starting values of the solvers."""
    grid = np.arange(lo, hi + h / 2, h)
    return grid, log_gw_gaussian(n, grid)


def greenwood_williamson(n, t, samples=None, *, standardise=True, method="quadrature"):
    """Greenwood-Williamson function F_n(t), THEORY.md §2.9 (chapter Eq. 12).

    Parameters
    ----------
    n : float
        Order (0, 1, 3/2 in the model; any n >= 0 allowed, n > -1 for the
        Gaussian form).
    t : array_like or xarray.DataArray
        Normalised separation (gap distance over sigma) [1].
    samples : array_like or xarray.DataArray, optional
        Measured heights; if given, the exact empirical F_n of their
        standardised distribution is returned, otherwise the Gaussian one.
    standardise : bool
        Standardise ``samples`` to zero mean and unit std (default).
    method : {'quadrature', 'pbdv'}
        Gaussian evaluation of orders other than 0 and 1 (module docstring).

    Returns
    -------
    ndarray or DataArray (like ``t``)
        F_n(t) [1].

    Examples
    --------
    >>> import numpy as np
    >>> f0, f1 = greenwood_williamson(0, 0.0), greenwood_williamson(1, 0.0)
    >>> round(float(f0), 6), round(float(f1 * np.sqrt(2 * np.pi)), 6)   # Gaussian: 1/2 and 1/sqrt(2 pi) at t = 0
    (0.5, 1.0)
    """
    import xarray as xr

    if isinstance(n, bool) or not isinstance(n, (int, float, np.number)) or not (np.isfinite(n) and n > -1):
        raise ModelError(f"greenwood_williamson: order n={n} must be > -1.")
    if samples is not None and n < 0:
        raise ModelError(f"greenwood_williamson: empirical F_n needs n >= 0, got n={n}.")

    def kernel(tt):
        if samples is None:
            return gw_gaussian(float(n), tt, method)
        s = samples.values if isinstance(samples, xr.DataArray) else samples
        return gw_empirical(float(n), tt, s, standardise=standardise)

    if isinstance(t, xr.DataArray):
        out = xr.apply_ufunc(kernel, t, dask="parallelized", output_dtypes=[float])
        out.attrs = {"units": "1", "long_name": f"Greenwood-Williamson function F_{n:g}"}
        return out.rename(f"F_{n:g}")
    return kernel(np.asarray(t, dtype=float))


@functools.lru_cache(maxsize=2)
def _f32_table(lo=-8.5, hi=30.5, h=0.02):
    grid = np.arange(lo, hi + h / 2, h)
    l32 = log_gw_gaussian(1.5, grid)
    r12 = np.exp(log_gw_gaussian(0.5, grid) - l32)     # F_1/2 / F_3/2
    rm12 = np.exp(log_gw_gaussian(-0.5, grid) - l32)   # F_-1/2 / F_3/2
    d1 = -1.5 * r12                                     # (ln F_3/2)'
    d2 = 0.75 * rm12 - d1 * d1                          # (ln F_3/2)''
    return grid, l32, d1, d2


def log_f32_fast(t, *, derivative=False):
    """ln F_3/2(t) (Gaussian) by quintic Hermite interpolation of a cached table (step 0.02).

    Uses the exact derivatives dF_n/dt = -n F_{n-1} at the nodes; agrees with
    :func:`log_gw_gaussian` to ~1e-14 on [-8.5, 30.5] (exact function outside).
    With ``derivative=True`` also returns d ln F_3/2/dt = -1.5 F_1/2/F_3/2 of
    the interpolant (consistent with the values, for Newton steps).
    """
    grid, y, d1, d2 = _f32_table()
    t = np.asarray(t, dtype=float)
    h = grid[1] - grid[0]
    u = (t - grid[0]) / h
    inside = (u >= 0) & (u <= grid.size - 1)
    i = np.clip(np.floor(u).astype(np.intp), 0, grid.size - 2)
    w = np.clip(u - i, 0.0, 1.0)
    w2, w3 = w * w, w * w * w
    w4, w5 = w3 * w, w3 * w2
    val = ((1 - 10 * w3 + 15 * w4 - 6 * w5) * y[i] + (w - 6 * w3 + 8 * w4 - 3 * w5) * h * d1[i]
           + 0.5 * (w2 - 3 * w3 + 3 * w4 - w5) * h * h * d2[i] + (10 * w3 - 15 * w4 + 6 * w5) * y[i + 1]
           + (-4 * w3 + 7 * w4 - 3 * w5) * h * d1[i + 1] + 0.5 * (w3 - 2 * w4 + w5) * h * h * d2[i + 1])
    if not np.all(inside):
        val = np.where(inside, val, log_gw_gaussian(1.5, np.where(inside, 0.0, t)))
    if not derivative:
        return val
    der = ((-30 * w2 + 60 * w3 - 30 * w4) * y[i] / h + (1 - 18 * w2 + 32 * w3 - 15 * w4) * d1[i]
           + 0.5 * (2 * w - 9 * w2 + 12 * w3 - 5 * w4) * h * d2[i] + (30 * w2 - 60 * w3 + 30 * w4) * y[i + 1] / h
           + (-12 * w2 + 28 * w3 - 15 * w4) * d1[i + 1] + 0.5 * (3 * w2 - 8 * w3 + 5 * w4) * h * d2[i + 1])
    if not np.all(inside):
        tt = np.where(inside, 0.0, t)
        der = np.where(inside, der, -1.5 * np.exp(log_gw_gaussian(0.5, tt) - log_gw_gaussian(1.5, tt)))
    return val, der


def f1_gaussian(t):
    """F_1(t) = phi(t) - t F_0(t) for a standard normal pdf, without underflow trouble (erfcx form)."""
    t = np.asarray(t, dtype=float)
    x = t / np.sqrt(2.0)
    with np.errstate(under="ignore", over="ignore", invalid="ignore"):
        big = np.exp(-0.5 * t * t) * (1.0 / np.sqrt(2 * np.pi) - 0.5 * t * special.erfcx(x))
        neg = np.exp(-0.5 * t * t) / np.sqrt(2 * np.pi) - t * special.ndtr(-t)
    return np.where(t > 0, big, neg)
