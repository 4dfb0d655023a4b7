"""Williams-Ferry relaxation spectrum and its flank slope (THEORY.md §3.4, Eqs. 17-19)."""

from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np
import xarray as xr
from scipy.special import gamma

from .. import schema
from ..errors import FitError, FitWarning, SchemaError
from ..ranges import PHYSICAL_RANGES
from ..rules import numbers
from .common import find_peaks, log10_positive
from .representations import evaluate, fit_polynomial, fit_prony, polynomial_log_moduli


def correction_factor(m):
    """A(m) = (2 - m) / [2 Gamma(2 - m/2) Gamma(1 + m/2)] = 2 sin(pi m/2)/(pi m) (THEORY.md §3.4, Eq. 19).

    Examples
    --------
    >>> round(float(correction_factor(0.5)), 4)                      # 2 sin(pi m/2)/(pi m)
    0.9003
    >>> round(float(correction_factor(1e-9)), 6)                      # -> 1 as m -> 0
    1.0
    """
    m = numbers(m, "m", "correction_factor")
    return (2.0 - m) / (2.0 * gamma(2.0 - m / 2.0) * gamma(1.0 + m / 2.0))


def williams_ferry(log_omega, storage, dlog_storage, iterations=2):
    """Williams-Ferry spectrum H(tau = 1/omega) per d ln tau, iterated (THEORY.md §3.4, Eq. 18).

    Parameters
    ----------
    log_omega : ndarray (K,)
        log10 angular frequency, increasing, log-uniform.
    storage : ndarray (..., K)
        Smoothed G'(omega) [Pa].
    dlog_storage : ndarray (..., K)
        d log10 G' / d log10 omega.
    iterations : int
        Number of A(m) corrections (two in THEORY.md §3.4).

    Returns
    -------
    H : ndarray (..., K)   spectrum [Pa], on tau = 1/omega (same order as omega)
    m : ndarray (..., K)   local negative slope -dlog H/dlog tau used in A
    """
    base = storage * dlog_storage  # = dG'/d ln omega
    H = base.copy()
    m = np.zeros_like(H)
    log_tau = -log_omega
    for _ in range(iterations):
        logH = log10_positive(H)
        m = -np.gradient(logH, log_tau, axis=-1)
        m = np.clip(np.nan_to_num(m, nan=0.0), -1.0 + 1e-6, 1.99)
        H = correction_factor(m) * base
    return H, m


def relaxation_spectrum(master, *, smoothing="prony", degree=8, per_decade=20, iterations=2) -> xr.Dataset:
    """Relaxation spectrum H(tau) per d ln tau by Williams-Ferry with A(m), iterated (THEORY.md §3.4).

    Parameters
    ----------
    master : xarray.Dataset
        A master curve (smoothed first, see ``smoothing``) or a representation
        from :func:`fit_polynomial` / :func:`fit_prony`.
    smoothing : {'prony', 'polynomial'}
        How a tabulated master curve is smoothed before differentiating:
        a non-negative Prony fit (default; G' is then monotone, so H >= 0
        everywhere) or the chapter's log-log polynomial of ``degree``
        (can oscillate and turn negative near the ends of a wide master curve).
    per_decade : int
        Points per decade of the log-uniform evaluation grid (>= 20).
    iterations : int
        Number of A(m) iteration steps (two in THEORY.md §3.4).

    Returns
    -------
    xarray.Dataset
        ``relaxation_spectrum`` [Pa] and ``local_slope`` m(tau) over
        ``relaxation_time`` [s] (ascending), covering the data range only.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> master = fricxr.dma.master_curve(sweeps, fricxr.dma.shift_factors(sweeps, 20.0))
    >>> spectrum = fricxr.dma.relaxation_spectrum(master)
    >>> spectrum["relaxation_spectrum"].dims, spectrum["relaxation_spectrum"].attrs["units"]
    (('relaxation_time',), 'Pa')
    """
    if not (np.isfinite(per_decade) and per_decade >= 1) or int(iterations) != iterations or iterations < 0:
        raise SchemaError(f"relaxation_spectrum: per_decade={per_decade!r}, iterations={iterations!r}; give "
                          "per_decade >= 1 (20 or more recommended) and an integer iterations >= 0.")
    rep = master
    kind = master.attrs.get("representation") if isinstance(master, xr.Dataset) else None
    if kind is None:
        if smoothing == "polynomial":
            rep, kind = fit_polynomial(master, degree=degree), "loglog_polynomial"
        elif smoothing == "prony":
            rep, kind = fit_prony(master), "prony"
        else:
            raise SchemaError(f"relaxation_spectrum: smoothing={smoothing!r}; use 'prony' or 'polynomial'.")
    fmin, fmax = rep.attrs["frequency_min"], rep.attrs["frequency_max"]
    n = max(3, int(np.ceil(np.log10(fmax / fmin) * per_decade)) + 1)
    logf = np.linspace(np.log10(fmin), np.log10(fmax), n)
    log_omega = logf + np.log10(2 * np.pi)
    if kind == "loglog_polynomial":
        (ls, dls), _ = polynomial_log_moduli(rep, logf, derivative=True)
        S = 10.0 ** ls
    else:
        ev = evaluate(rep, 10.0 ** logf)
        S = ev["storage_modulus"].transpose(..., "frequency").values
        dls = np.gradient(np.log10(S), logf, axis=-1)
    H, m = williams_ferry(log_omega, S, dls, iterations=iterations)
    tau = 1.0 / 10.0 ** log_omega
    H, m, tau = H[..., ::-1], m[..., ::-1], tau[::-1]
    lead = [d for d in (rep["storage_coefficients"] if kind == "loglog_polynomial" else rep["relaxation_strength"]).dims
            if d not in ("degree", "relaxation_time")]
    dims = lead + ["relaxation_time"]
    ds = xr.Dataset({"relaxation_spectrum": (dims, H), "local_slope": (dims, m)},
                    coords={**{d: rep[d] for d in lead if d in rep.coords}, "relaxation_time": tau})
    ds["local_slope"].attrs = {"units": "1", "long_name": "local negative slope -dlog H/dlog tau"}
    ds.attrs = {"reference_temperature": rep.attrs.get("reference_temperature"),
                "deformation": rep.attrs.get("deformation", "shear"), "method": "Williams-Ferry, A(m) iterated",
                "iterations": iterations, "representation": kind}
    ds = schema.annotate(ds)
    return schema.add_provenance(ds, "dma.relaxation_spectrum", parameters={"smoothing": smoothing, "degree": degree,
                                                                         "per_decade": per_decade,
                                                                         "iterations": iterations})


def sliding_slopes(log_tau, log_h, width=1.0):
    """Least-squares slopes of log H vs log tau in sliding windows ``width`` decades wide (kernel).

    ``log_tau`` is a (nearly) uniform grid; a window holds the points within
    ``width`` of its first point (rounded to the grid).  Returns (start
    index, slope) arrays for every window that fits in the data.
    """
    n = log_tau.size
    if n < 3:
        return np.array([], dtype=int), np.array([])
    step = np.median(np.diff(log_tau))
    k = max(3, int(round(width / step)) + 1)
    starts, slopes = [], []
    for i in range(0, n - k + 1):
        x, y = log_tau[i:i + k], log_h[i:i + k]
        ok = np.isfinite(y)
        if ok.sum() >= 3:
            starts.append(i)
            slopes.append(np.polyfit(x[ok], y[ok], 1)[0])
    return np.array(starts, dtype=int), np.array(slopes)


def _smooth(y, log_tau, decades=0.25):
    """Running mean of ``y`` over ``decades`` (the ripples of a discrete or noisy spectrum removed)."""
    step = np.median(np.diff(log_tau))
    w = max(1, int(round(0.5 * decades / step)))
    pad = np.r_[np.full(w, y[0]), y, np.full(w, y[-1])]
    return np.convolve(pad, np.ones(2 * w + 1) / (2 * w + 1), mode="valid")


class FlankWindow(NamedTuple):
    """The default flank window [log10 s] and how its end was found."""

    lo: float
    hi: float
    end: str        #: 'minimum', 'knee' or 'data end'


def _flank_window(log_tau, log_h, width=1.0, prominence=0.1):
    """THEORY.md §3.4 (i), A14: one decade above the maximum to one decade before the next minimum.

    Extrema are found on the spectrum smoothed over a quarter decade and
    shallower than ``prominence`` decades are ignored.  Minima that would
    leave a window shorter than ``width`` are skipped (ripples just after the
    maximum).  Without such a minimum, the flank ends one decade before its
    knee into a terminal tail (the largest upward curvature, when clear), or
    half a decade before the end of the data.  Raises FitError, saying why,
    when no window of ``width`` decades fits.
    """
    finite = np.isfinite(log_h)
    if finite.sum() < 5:
        raise FitError(f"spectrum_slope: only {int(finite.sum())} positive spectrum values; the flank slope needs "
                       "a relaxation spectrum over several decades.")
    y = _smooth(np.where(finite, log_h, np.nanmin(log_h)), log_tau)
    peaks = find_peaks(np.r_[-np.inf, y, -np.inf], prominence=prominence)
    k = int(peaks[np.argmax(y[peaks - 1])] - 1) if peaks.size else int(np.argmax(y))
    lo = log_tau[k] + 1.0
    minima = find_peaks(-y[k:], prominence=prominence)
    for j in minima:
        if log_tau[k + j] - 1.0 - lo >= width - 1e-9:
            return FlankWindow(lo, log_tau[k + j] - 1.0, "minimum")
    room = log_tau[-1] - lo
    if room < width + 0.5 - 1e-9:
        raise FitError(
            f"spectrum_slope: no flank window of width={width} decades: the spectrum maximum is at tau = "
            f"{10 ** log_tau[k]:.3g} s and the data end at {10 ** log_tau[-1]:.3g} s, leaving {max(room, 0):.2f} "
            f"decades after the window start (one decade above the maximum){' before a minimum' if minima.size else ''}. "
            "Extend the master curve to longer times (warmer isotherms / lower frequencies), or give "
            "window=(tau_min, tau_max) [s] or a smaller width.")
    broad = y
    curv = np.gradient(np.gradient(broad, log_tau), log_tau)
    candidates = find_peaks(curv, height=0.5)
    for knee in candidates[np.argsort(-curv[candidates])]:          # the sharpest knee first
        t = log_tau[knee]
        span = min(1.0, log_tau[-1] - t)
        if t - 1.0 - lo < width - 1e-9 or span < 0.3:
            continue
        before = np.interp(t - 1.0, log_tau, broad) - broad[knee]           # fall over the decade before
        after = (broad[knee] - np.interp(t + span, log_tau, broad)) / span   # and per decade after
        if before > 0 and after < before:                                    # a knee into a flatter tail
            return FlankWindow(lo, t - 1.0, "knee")
    return FlankWindow(lo, log_tau[-1] - 0.5, "data end")


def spectrum_slope(spectrum, *, window=None, width=1.0) -> xr.DataArray:
    """Flank slope m of the relaxation spectrum (THEORY.md §3.4, A14).

    The largest negative least-squares slope of log H vs log tau in sliding
    windows ``width`` decades wide inside the flank window.

    Parameters
    ----------
    spectrum : xarray.Dataset or DataArray
        From :func:`relaxation_spectrum` (``relaxation_spectrum`` over ``relaxation_time``).
    window : (float, float), optional
        Flank window [s]; default from one decade above the spectrum maximum
        to one decade before the first local minimum after it (or its knee
        into a terminal tail, or the end of the data); see ``window_end``.
    width : float
        Width of the sliding windows [decades].

    Returns
    -------
    xarray.DataArray
        ``m`` over the extra dims with the boolean coordinate
        ``outside_range`` (m outside (0, 1), with a FitWarning); attrs
        ``window_min``, ``window_max`` [s], ``window_end`` (how the default
        window ended) and ``steepest_window`` (tau range [s] of the steepest
        sliding window, flattened pairs when there are several cases).

    Raises
    ------
    FitError
        When no window of ``width`` decades fits, saying why.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> master = fricxr.dma.master_curve(sweeps, fricxr.dma.shift_factors(sweeps, 20.0))
    >>> round(float(fricxr.dma.spectrum_slope(fricxr.dma.relaxation_spectrum(master))), 2)
    0.73
    """
    if isinstance(spectrum, xr.Dataset) and "relaxation_spectrum" not in spectrum:
        raise SchemaError("spectrum_slope: the Dataset has no 'relaxation_spectrum'; give the output of "
                          "fricxr.dma.relaxation_spectrum.")
    H = spectrum["relaxation_spectrum"] if isinstance(spectrum, xr.Dataset) else spectrum
    if not isinstance(H, xr.DataArray) or "relaxation_time" not in H.dims:
        raise SchemaError("spectrum_slope: expected a spectrum over 'relaxation_time' (from relaxation_spectrum).")
    width = float(width)
    if not (np.isfinite(width) and width > 0):
        raise SchemaError(f"spectrum_slope: width={width!r}; give a positive window width [decades].")
    if window is not None:
        window = tuple(float(v) for v in schema.check_parameter("relaxation_time", np.asarray(window, float),
                                                                 what="spectrum_slope: window"))
        if not window[0] < window[1]:
            raise SchemaError(f"spectrum_slope: window={window}; give (tau_min, tau_max) with tau_min < tau_max [s].")
    H = H.sortby("relaxation_time").transpose(..., "relaxation_time")
    log_tau = np.log10(H["relaxation_time"].values)
    extra = [d for d in H.dims if d != "relaxation_time"]
    ms, wins, ends = [], [], []
    for row in H.values.reshape(-1, log_tau.size):
        lh = log10_positive(row)
        fw = FlankWindow(np.log10(window[0]), np.log10(window[1]), "given") if window is not None \
            else _flank_window(log_tau, lh, width)
        sel = (log_tau >= fw.lo - 1e-9) & (log_tau <= fw.hi + 1e-9)
        if fw.hi - fw.lo < width - 1e-9 or sel.sum() < 3:
            raise FitError(f"spectrum_slope: the window [{10 ** fw.lo:.3g}, {10 ** fw.hi:.3g}] s spans "
                           f"{fw.hi - fw.lo:.2f} decades, less than width={width}; give a wider window or a "
                           "smaller width.")
        starts, slopes = sliding_slopes(log_tau[sel], lh[sel], width)
        if slopes.size == 0:
            raise FitError("spectrum_slope: no complete sliding window with three finite points inside the flank "
                           "window; give a wider window or a smaller width.")
        k = int(np.argmax(-slopes))
        ms.append(float(-slopes[k]))
        t0 = log_tau[sel][starts[k]]
        wins.append((10 ** fw.lo, 10 ** fw.hi, 10 ** t0, 10 ** (t0 + width)))
        ends.append(fw.end)
    shape = [H.sizes[d] for d in extra]
    m = xr.DataArray(np.array(ms).reshape(shape), dims=extra, coords={d: H[d] for d in extra if d in H.coords})
    m = schema.set_attrs(m.rename("m"), "m", width=width)
    m.attrs.update(window_min=float(min(w[0] for w in wins)), window_max=float(max(w[1] for w in wins)),
                   window_end=ends[0] if len(set(ends)) == 1 else ",".join(ends))
    steep = [(w[2], w[3]) for w in wins]
    m.attrs["steepest_window"] = [float(v) for v in steep[0]] if len(steep) == 1 else [float(v) for w in steep for v in w]
    return _range_flag(m, "m", "the flank slope of THEORY.md §3.4 lies in (0, 1); check the window")


def _range_flag(da, name, hint):
    """Attach the boolean coordinate ``outside_range`` and warn (FitWarning) where ``da`` leaves the model range
    of ``name`` (:data:`fricxr.ranges.PHYSICAL_RANGES`)."""
    low, high, low_closed, high_closed = PHYSICAL_RANGES[name][:4]
    v = da.values
    below = v < low if low_closed else v <= low
    above = v > high if high_closed else v >= high
    bad = np.isfinite(v) & (below | above)
    if bad.any():
        rng = f"{'[' if low_closed else '('}{low:g}, {high:g}{']' if high_closed else ')'}"
        warnings.warn(f"{name} = {np.round(v[bad], 3).tolist()} outside {rng} (flag outside_range): {hint}.",
                      FitWarning, stacklevel=3)
    out = da.assign_coords(outside_range=(da.dims, bad))
    out["outside_range"].attrs = {"long_name": f"{name} outside its model range"}
    return out


def exponent_from_slope(m):
    """Eq. (17): n = (1 - m)/(2 - m) [1] from the spectrum slope m [1] (plain numpy kernel)."""
    m = numbers(m, "m", "exponent_from_slope")
    return (1.0 - m) / (2.0 - m)


def adhesion_exponent(m) -> xr.DataArray:
    """n = (1 - m)/(2 - m) (THEORY.md §3.4, Eq. 17), labelled and flagged outside (0, 0.5].

    Examples
    --------
    >>> round(float(adhesion_exponent(0.5)), 4)                      # n = (1 - m)/(2 - m)
    0.3333
    >>> adhesion_exponent(0.5).attrs["units"]
    '1'
    """
    if isinstance(m, xr.DataArray):
        da = m
    else:
        try:
            da = xr.DataArray(numbers(m, "m", "adhesion_exponent"))
        except (TypeError, ValueError):
            raise SchemaError(f"adhesion_exponent: m={m!r} is not numeric; give the flank slope(s) m.") from None
    da = da.drop_vars("outside_range", errors="ignore")
    n = schema.set_attrs(xr.apply_ufunc(exponent_from_slope, da, dask="parallelized", output_dtypes=[float]).rename("n"), "n")
    if isinstance(n.data, np.ndarray):
        n = _range_flag(n, "n", "the adhesion exponent of THEORY.md §3.4 lies in (0, 0.5]; m is outside (0, 1)")
    return n


__all__ = ["correction_factor", "williams_ferry", "relaxation_spectrum", "sliding_slopes", "spectrum_slope",
           "adhesion_exponent", "exponent_from_slope", "FlankWindow"]
