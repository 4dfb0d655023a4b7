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

__all__ = ["areal_psd", "psd_on_grid", "q1_for_slope", "Q1_SEARCH_DECADES"]

#: q1_from_slope looks this many decades beyond the PSD's last wavenumber (power-law continuation) at most
Q1_SEARCH_DECADES = 3.0


def areal_psd(psd):
    """The areal PSD C(q) DataArray of a PSD or profile input and a note on how it was obtained."""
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


def psd_on_grid(c, lq):
    """q⁴ C(q) on the ln q nodes ``lq`` (over ``qnode``) and whether q0/q1 reach beyond the PSD (per case)."""
    q = c["wavenumber"].values

    def one(v):
        qv, lv, slope = _pieces(q, v)
        out = np.interp(lq, qv, lv)
        hi = lq > qv[-1]
        out[hi] = lv[-1] + slope * (lq[hi] - qv[-1])
        extrap = bool(lq[0] < qv[0] - 1e-9 or lq[-1] > qv[-1] + 1e-9)
        return np.exp(out + 4.0 * lq), extrap

    return xr.apply_ufunc(one, c, input_core_dims=[["wavenumber"]], output_core_dims=[["qnode"], []],
                          vectorize=True)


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
