"""The surface side of Persson's friction: the areal PSD on the wavenumber grid and q1 from an rms slope (THEORY.md §16.1, §16.3).

Between its wavenumbers the PSD is interpolated log-log (a power law per
interval); below the first it is continued flat, above the last as the power
law of its last decade.  On that same continued PSD the rms slope up to q,

    h′_rms(q)² = 2π ∫_{q0}^{q} q′³ C(q′) dq′,

is integrated exactly, interval by interval (∫ q³ a q^s dq is a power of q), so
:func:`q1_for_slope` finds the q1 at which it reaches a target value in closed
form inside the interval where it is crossed.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ...errors import ModelError

__all__ = ["areal_psd_of", "psd_on_grid", "q1_for_slope", "Q1_SEARCH_DECADES"]

#: q1_from_slope looks this many decades beyond the PSD's last wavenumber (power-law continuation) at most
Q1_SEARCH_DECADES = 3.0


def areal_psd_of(psd):
    """The areal PSD C(q) DataArray of a PSD or profile input and a note on how it was obtained.

    A dask-backed PSD is computed here (a PSD is a few hundred numbers per surface; the results equal
    those of the in-memory PSD).
    """
    c, note = _areal_psd(psd)
    return c.compute(), note


def _areal_psd(psd):
    from ...surface.psd_convert import psd_of, psd_2d

    if isinstance(psd, xr.Dataset) and "height" in psd and "psd" not in psd:
        from ...surface import level
        from ...surface.psd import psd as profile_psd

        if "y" in psd["height"].dims:   # a map: its areal PSD directly (THEORY.md §16.1a)
            from ...surface.psd_areal import areal_psd as map_psd

            return map_psd(level(psd), bins=10)["psd"], "map levelled (plane), areal PSD by 2-D FFT (10 bins per decade)"
        one = profile_psd(level(psd), bins=10)
        c = psd_2d(one, method="abel")["psd"]
        return c, "profile levelled, PSD binned (10 per decade) and converted with psd_2d(method='abel')"
    c, dim = psd_of(psd, what="persson")
    note = "areal PSD as given"
    if dim == 1:
        c = psd_2d(psd if isinstance(psd, xr.Dataset) else c.to_dataset(), method="abel")["psd"]
        note = "profile PSD converted with psd_2d(method='abel') (isotropic surface)"
    return c, note


def _pieces(q, c):
    """ln q and ln C of the positive values and the upper tail slope (the continuation rule)."""
    from ...surface.psd_convert import tail_slope

    ok = np.isfinite(c) & (c > 0)
    if ok.sum() < 3:
        raise ModelError("persson: a PSD case has fewer than 3 positive values.")
    return np.log(q[ok]), np.log(c[ok]), tail_slope(q[ok], c[ok])


def _grid_one(q, v, lq):
    """q⁴ C on the ln q nodes for one spectrum (any pattern of missing values) and whether it is continued."""
    qv, lv, slope = _pieces(q, v)
    out = np.interp(lq, qv, lv)
    hi = lq > qv[-1]
    out[hi] = lv[-1] + slope * (lq[hi] - qv[-1])
    extrap = bool(lq[0] < qv[0] - 1e-9 or lq[-1] > qv[-1] + 1e-9)
    return np.exp(out + 4.0 * lq), extrap


def _grid_all(q, C, lq):
    """:func:`_grid_one` for the rows of ``C`` (spectra, wavenumber) whose values are all positive, at once.

    The same arithmetic as ``np.interp`` and the least-squares tail slope of
    :func:`fricxr.surface.psd_convert.tail_slope` (same points: the last decade), on one shared
    wavenumber axis: equal to the per-spectrum route to rounding (tested to 1e-12).
    """
    x, y = np.log(q), np.log(C)
    sel = q >= q[-1] / 10.0
    if sel.sum() < 3:
        sel = np.zeros(q.size, bool)
        sel[-min(3, q.size):] = True
    xs = x[sel] - x[sel].mean()
    ys = y[:, sel] - y[:, sel].mean(axis=1, keepdims=True)
    slope = ys @ xs / (xs @ xs)
    j = np.clip(np.searchsorted(x, lq, side="right") - 1, 0, x.size - 2)
    w = (lq - x[j]) / (x[j + 1] - x[j])
    out = y[:, j] + w * (y[:, j + 1] - y[:, j])
    out[:, lq <= x[0]] = y[:, :1]
    hi = lq > x[-1]
    out[:, hi] = y[:, -1:] + slope[:, None] * (lq[hi] - x[-1])
    at_end = lq == x[-1]
    out[:, at_end] = y[:, -1:]
    extrap = bool(lq[0] < x[0] - 1e-9 or lq[-1] > x[-1] + 1e-9)
    return np.exp(out + 4.0 * lq), extrap


def _grid(C, q, lq):
    """Every spectrum of ``C`` (..., wavenumber) on the nodes: complete rows at once, the others one by one."""
    flat = C.reshape(-1, q.size)
    out = np.empty((flat.shape[0], lq.size))
    ext = np.empty(flat.shape[0], bool)
    full = np.all(np.isfinite(flat) & (flat > 0), axis=1)
    if full.any():
        out[full], ext[full] = _grid_all(q, flat[full], lq)
    for i in np.flatnonzero(~full):
        out[i], ext[i] = _grid_one(q, flat[i], lq)
    return out.reshape(C.shape[:-1] + (lq.size,)), ext.reshape(C.shape[:-1])


def psd_on_grid(c, lq):
    """q⁴ C(q) on the ln q nodes ``lq`` (over ``qnode``) and whether q0/q1 reach beyond the PSD (per case).

    Spectra with all their values positive (e.g. the drawn bifractal spectra along ``draw``) are
    prepared together, array-wise; a spectrum with missing or non-positive values on its own.
    """
    q = np.asarray(c["wavenumber"].values, float)
    return xr.apply_ufunc(_grid, c, kwargs={"q": q, "lq": np.asarray(lq, float)},
                          input_core_dims=[["wavenumber"]], output_core_dims=[["qnode"], []])


def _segment_integral(la, lc, s, lb):
    """∫_{e^la}^{e^lb} q³ C dq with ln C = lc + s (ln q − la) (a power law; exact)."""
    e = s + 4.0
    if abs(e) < 1e-12:
        return math.exp(lc + 4 * la) * (lb - la)
    return math.exp(lc + 4 * la) * math.expm1(e * (lb - la)) / e


def _solve_segment(la, lc, s, need):
    """ln q at which the integral of :func:`_segment_integral` from e^la reaches ``need``."""
    e = s + 4.0
    base = math.exp(lc + 4 * la)
    if abs(e) < 1e-12:
        return la + need / base
    arg = 1.0 + need * e / base
    return la + math.log(arg) / e if arg > 0 else math.inf


def _q1_one(c, q, lq0, target):
    qv, lv, slope = _pieces(q, c)
    need = target * target / (2 * math.pi)
    # breakpoints of the continued power law from q0 upward: flat below qv[0], PSD points, tail
    top = qv[-1] + Q1_SEARCH_DECADES * math.log(10.0)
    knots = np.r_[lq0, qv[qv > lq0 + 1e-12], top]
    total = 0.0
    for a, b in zip(knots[:-1], knots[1:]):
        if a < qv[0]:
            lc_a, s = lv[0], 0.0
        elif a >= qv[-1] - 1e-12:
            lc_a, s = lv[-1] + slope * (a - qv[-1]), slope
        else:
            k = min(np.searchsorted(qv, a, side="right") - 1, qv.size - 2)
            s = (lv[k + 1] - lv[k]) / (qv[k + 1] - qv[k])
            lc_a = lv[k] + s * (a - qv[k])
        piece = _segment_integral(a, lc_a, s, b)
        if total + piece >= need:
            return math.exp(_solve_segment(a, lc_a, s, need - total))
        total += piece
    reached = math.sqrt(2 * math.pi * total)
    raise ModelError(f"persson: q1_from_slope={target:g} is not reached: the rms slope of the PSD (continued as "
                     f"the power law of its last decade) is only {reached:.3g} at q = {math.exp(top):.3g} 1/m, "
                     f"{Q1_SEARCH_DECADES:g} decades beyond its last wavenumber; give a smaller slope or q1 directly.")


def q1_for_slope(c, q0, target):
    """q1 [1/m] per PSD case at which h′_rms(q1) = ``target`` (module docstring), as a DataArray.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> q = np.logspace(3, 6, 31)
    >>> c = xr.DataArray(1e-19 * (q / 1e3) ** -3.6, dims="wavenumber", coords={"wavenumber": q})
    >>> q1 = float(q1_for_slope(c, 1e3, 0.005))
    >>> e = 0.4                                         # closed form: 2π K (q1^e - q0^e)/e with K = 1e-19 1e3^3.6
    >>> round(float(np.sqrt(2 * np.pi * 1e-19 * 1e3**3.6 * (q1**e - 1e3**e) / e)), 6)
    0.005
    """
    target = float(target)
    if not (math.isfinite(target) and target > 0):
        raise ModelError(f"persson: q1_from_slope={target!r}: give a positive rms slope [1] (e.g. 1.0).")
    q = c["wavenumber"].values
    return xr.apply_ufunc(_q1_one, c, input_core_dims=[["wavenumber"]], vectorize=True,
                          kwargs=dict(q=q, lq0=math.log(q0), target=target))
