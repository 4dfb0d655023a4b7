"""Height-difference correlation C_z(λ), THEORY.md §2.3, Eq. (2).

Kernel: exact direct summation ``Σ (z_{i+k} - z_i)²`` over the valid pairs of
every line, compiled with numba in :mod:`fricxr.surface._hdc_numba` (parallel
over blocks of points; only reassociation of each block's sum is allowed, so it
vectorises; every difference and square is IEEE as written), or by numpy for
lines too short to pay numba's start-up.  Dropouts are NaN: the masked
kernel skips a pair by a select on ``d == d`` and counts pairs as integers.
The FFT route ``2[R(0) - R(k)]`` is available as ``method="fft"`` for the
all-lags mode of long profiles, but it cancels digits at small lags (about
3e-4 relative at 2^22 points) and is never the default.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, FricxrTypeError, SchemaError
from ..quantity import magnitude
from ._common import dask_kwargs, height_of, note_undefined, pooled_dims, spacing

#: default number of lags per decade of the log-spaced grid
PER_DECADE = 15
#: default largest lag as a fraction of the line length L (THEORY.md §2.3: at most L/4 ... L/2)
MAX_FRACTION = 0.25
#: points per block of the summation kernel (fits the L1/L2 cache)
BLOCK = 16384
#: below this many pair operations (points x lags) a line is summed by numpy, not numba
SMALL_WORK = 3_000_000



# --------------------------------------------------------------------------
# kernels
# --------------------------------------------------------------------------

def default_lags(n: int, per_decade: int = PER_DECADE, max_fraction: float = MAX_FRACTION) -> np.ndarray:
    """Log-spaced integer sample lags from 1 to ``floor(max_fraction * (n - 1))``.

    ``per_decade`` points per decade are placed on a logarithmic grid and
    rounded to whole samples; duplicates at small lags are removed, so the
    smallest lags 1, 2, 3, ... are all present.  For n = 2^22, 15/decade and
    L/4 this gives 85 lags.

    Examples
    --------
    >>> default_lags(1001, per_decade=2).tolist()                   # up to a quarter of the line
    [1, 3, 9, 27, 83, 250]
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not isinstance(max_fraction, (int, float, np.number)):
        raise SchemaError(f"default_lags: n={n!r} must be a whole number of points and max_fraction a number.")
    kmax = int(math.floor(max_fraction * (n - 1)))
    if kmax < 1:
        raise SchemaError(f"hdc: a line of {n} points has no lag up to {max_fraction} of its length; "
                          "use a longer profile or a larger max_fraction.")
    m = int(math.ceil(math.log10(kmax) * per_decade)) + 1 if kmax > 1 else 1
    return np.unique(np.round(np.logspace(0.0, math.log10(kmax), m)).astype(np.int64))


def _interleaved(nb: int) -> np.ndarray:
    # late blocks see fewer lags: alternate from both ends so that static chunks balance
    idx = np.arange(nb, dtype=np.int64)
    order = np.empty(nb, np.int64)
    order[0::2] = idx[: (nb + 1) // 2]
    order[1::2] = idx[::-1][: nb // 2]
    return order


def _sums_numpy(line, lags):
    """Sums and pair counts of one line by numpy (pairwise summation: exact to a few ulp)."""
    sums = np.empty(lags.size)
    counts = np.empty(lags.size)
    for j, k in enumerate(lags):
        d = line[k:] - line[:-k]
        bad = np.isnan(d)
        if bad.any():
            d[bad] = 0.0
        sums[j] = np.add.reduce(d * d)
        counts[j] = d.size - np.count_nonzero(bad)
    return sums, counts


def hdc_sums(z, lags, block: int = BLOCK, *, small_work: int = SMALL_WORK):
    """Sums of squared height differences and valid-pair counts, THEORY.md §2.3, Eq. (2).

    Parameters
    ----------
    z : array_like, shape (..., n)
        Heights [m] along the last axis; NaN marks dropouts.
    lags : array_like of int, shape (K,)
        Sample lags k >= 1, increasing.
    block : int
        Points per block of the kernel (performance only).
    small_work : int
        Below this many pair operations (points x lags) per line numpy sums
        the line instead of the compiled kernel (performance only; both are
        exact to a few ulp).

    Returns
    -------
    sums : numpy.ndarray, shape (..., K)
        ``Σ_i (z_{i+k} - z_i)²`` over pairs with both points finite [m^2].
    counts : numpy.ndarray, shape (..., K)
        Number of those pairs (float, exact below 2^53).
    """
    z = np.asarray(z, dtype=float)
    lags = np.ascontiguousarray(lags, dtype=np.int64)
    if lags.ndim != 1 or lags.size == 0 or np.any(lags < 1) or np.any(np.diff(lags) <= 0):
        raise SchemaError("hdc: sample lags must be a non-empty increasing sequence of integers >= 1.")
    lead = z.shape[:-1]
    n = z.shape[-1]
    flat = z.reshape(-1, n)
    sums = np.zeros((flat.shape[0], lags.size))
    counts = np.zeros((flat.shape[0], lags.size))
    nb = (n + block - 1) // block
    order = _interleaved(nb)
    valid_lags = lags < n
    use = lags[valid_lags]
    if use.size == 0:
        return sums.reshape(lead + (lags.size,)), counts.reshape(lead + (lags.size,))
    # a small sum is done by numpy: no numba dispatch (its first use in a process costs
    # ~0.2-0.5 s of imports) and no thread pool to wake
    small = n * use.size < small_work
    for r in range(flat.shape[0]):
        line = np.ascontiguousarray(flat[r])
        with np.errstate(over="ignore", invalid="ignore"):
            dense = math.isfinite(float(np.add.reduce(line)))  # a finite sum: every height is finite
        if not dense:
            inf = np.isinf(line)
            if inf.any():  # infinite heights are dropouts like NaN
                line = np.where(inf, np.nan, line)
        if small:
            sums[r, valid_lags], counts[r, valid_lags] = _sums_numpy(line, use)
            continue
        from ._hdc_numba import block_sums

        sums[r, valid_lags], counts[r, valid_lags] = block_sums(line, use, block, order, dense)
    return sums.reshape(lead + (lags.size,)), counts.reshape(lead + (lags.size,))


def hdc_sums_fft(z, lags):
    """FFT version of :func:`hdc_sums` (masked autocorrelations; approximate).

    With w the validity mask and z zero at dropouts,
    ``Σ w_i w_{i+k}(z_{i+k}-z_i)² = A(w, wz²) + A(wz², w) - 2 A(wz, wz)``
    with ``A(a, b)_k = Σ_i a_i b_{i+k}``.  O(n log n) for all lags, but the
    difference of large sums loses digits at small lags (THEORY.md §2.3).
    Heights are centred on the valid mean first to limit that loss.
    """
    z = np.asarray(z, dtype=float)
    lags = np.asarray(lags, dtype=np.int64)
    n = z.shape[-1]
    w = np.isfinite(z).astype(float)
    mean = np.nansum(z, axis=-1, keepdims=True) / np.maximum(w.sum(axis=-1, keepdims=True), 1.0)
    zc = np.where(w > 0, z - mean, 0.0)
    nfft = 1 << int(math.ceil(math.log2(2 * n)))

    def corr(a, b):  # Σ_i a_i b_{i+k}
        fa = np.fft.rfft(a, nfft)
        fb = np.fft.rfft(b, nfft)
        return np.fft.irfft(np.conj(fa) * fb, nfft)[..., :n]

    z2 = w * zc * zc
    s = corr(w, z2) + corr(z2, w) - 2.0 * corr(w * zc, w * zc)
    c = np.rint(corr(w, w))
    k = np.clip(lags, 0, n - 1)
    sums = np.where(lags < n, np.maximum(s[..., k], 0.0), 0.0)
    counts = np.where(lags < n, c[..., k], 0.0)
    return sums, counts


def hdc_bruteforce(z, lags):
    """Reference C_z at the given sample lags by exactly rounded summation (``math.fsum``).

    Only for tests and benchmarks: O(n K) in Python-level reductions.
    Returns ``(hdc, counts)`` for a 1-D ``z``; NaN pairs are skipped.
    """
    z = np.asarray(z, dtype=float)
    out = np.empty(len(lags))
    cnt = np.empty(len(lags))
    for j, k in enumerate(lags):
        d = z[k:] - z[:-k]
        d = d[np.isfinite(d)]
        cnt[j] = d.size
        out[j] = math.fsum((d * d).tolist()) / d.size if d.size else np.nan
    return out, cnt


def hdc_kernel(z, lags=None, method: str = "direct"):
    """C_z [m^2] of one line or of the lines along the last axis pooled, at sample lags ``lags``."""
    z = np.asarray(z, dtype=float)
    lags = default_lags(z.shape[-1]) if lags is None else np.asarray(lags, dtype=np.int64)
    f = hdc_sums if method == "direct" else hdc_sums_fft
    s, c = f(z.reshape(-1, z.shape[-1]), lags)
    s, c = s.sum(axis=0), c.sum(axis=0)
    return np.divide(s, c, out=np.full(s.shape, np.nan), where=c > 0), c


# --------------------------------------------------------------------------
# labelled function
# --------------------------------------------------------------------------

def _check_options(per_decade, max_fraction):
    if isinstance(per_decade, bool) or not isinstance(per_decade, (int, np.integer)) or per_decade < 1:
        raise SchemaError(f"hdc: per_decade = {per_decade!r}; give a whole number of lags per decade >= 1 "
                          f"(default {PER_DECADE}).")
    schema.check_parameter("max_fraction", max_fraction, what="hdc")


def _sample_lags(lags, n, dx, per_decade, max_fraction):
    if lags is None:
        return default_lags(n, per_decade, max_fraction)
    if isinstance(lags, str) and lags.strip() == "all":
        kmax = int(math.floor(max_fraction * (n - 1)))
        return np.arange(1, max(kmax, 1) + 1, dtype=np.int64)
    try:
        values = np.atleast_1d(magnitude(lags, "m", name="lags", what="hdc"))  # units attrs, '10 um' strings
    except FricxrTypeError:
        raise SchemaError(f"hdc: lags={lags!r}; use None (log-spaced), 'all' or lag lengths in m "
                          "(numbers, a DataArray with units or a quantity such as '10 um').") from None
    if values.ndim != 1 or values.size == 0:
        raise SchemaError("hdc: lags must be a non-empty 1-D sequence of lengths in m (or None, 'all').")
    if np.any(~np.isfinite(values)) or np.any(values <= 0):
        raise SchemaError(f"hdc: lags must be positive, finite lengths in m; got {values[~(values > 0) | ~np.isfinite(values)][:3]}.")
    k = np.unique(np.rint(values / dx).astype(np.int64))
    if k[0] < 1 or np.any(np.abs(values / dx - np.rint(values / dx)) > 1e-6 * np.maximum(1, values / dx)):
        warnings.warn(f"hdc: lags were rounded to whole multiples of the sampling step {dx:.6g} m.",
                      DataQualityWarning, stacklevel=3)
        k = k[k >= 1]
    if k.size == 0 or k[0] >= n:
        raise SchemaError(f"hdc: no requested lag lies between dx = {dx:.6g} m and the line length.")
    return k


def _quiet(f):
    def g(*args):
        with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported by hdc
            return f(*args)
    return g


def _directional(height, core, lags_k, method):
    f = hdc_sums if method == "direct" else _quiet(hdc_sums_fft)
    kw = dict(input_core_dims=[[core]], output_core_dims=[["lag"], ["lag"]], dask="parallelized",
              vectorize=False, output_dtypes=[float, float],
              dask_gufunc_kwargs=dask_kwargs(height, lag=lags_k.size))
    return xr.apply_ufunc(lambda z: f(z, lags_k), height, **kw)


def hdc(profile, lags=None, *, axis: str = "x", average: bool = True, per_decade: int = PER_DECADE,
        max_fraction: float = MAX_FRACTION, method: str = "direct") -> xr.Dataset:
    """Height-difference correlation C_z(λ) = ⟨(z(x+λ) − z(x))²⟩, THEORY.md §2.3, Eq. (2).

    Exact direct summation over the valid pairs of every lag (see the module
    docstring); dropouts (NaN) remove only the pairs they touch.

    Parameters
    ----------
    profile : xarray.Dataset or DataArray
        A ``profile`` (``height`` over ``x``, optionally ``line`` or ``y``);
        NaN marks dropouts.  Heights and positions in other length units
        (``attrs["units"]`` such as mm, um, nm) are converted to m.  Level
        it first (:func:`fricxr.surface.level`) if the raw data are tilted;
        C_z is insensitive to the mean only.
    lags : None, 'all', array_like, DataArray or str
        None: log-spaced, ``per_decade`` per decade from the sampling step dx to
        ``max_fraction`` of the line length (default 15 per decade up to L/4);
        'all': every multiple of dx up to that length; array: lags in m
        (rounded to multiples of dx); a DataArray's ``attrs["units"]`` and a
        quantity string such as ``"10 um"`` are converted to m.
    axis : {'x', 'y', 'both'}
        Direction of the differences for areal scans; 'both' pools the two
        directions (isotropy, THEORY.md §2.3) and needs dx = dy.
    average : bool
        Pool the scans of one surface (``line``, and the other axis of an areal
        scan) with pair-count weights, ``C = Σ_lines S / Σ_lines N`` (each valid
        pair weighs the same); labelled case dims such as ``substrate`` are
        kept.  False keeps C per line.
    method : {'direct', 'fft'}
        'direct' (default) is the exact summation; 'fft' uses masked FFT
        autocorrelations (fast for all lags, about 1e-4 relative error at small
        lags of very long lines).

    Returns
    -------
    xarray.Dataset
        ``hdc`` [m^2] and ``pair_count`` [1] over ``lag`` [m]; with
        ``average=False`` also over the other dims.  Lags without any valid
        pair hold NaN (reported with a :class:`DataQualityWarning`).

    Raises
    ------
    SchemaError, UnitError
        Invalid profile (too few points, all NaN, non-uniform or repeated
        positions, unknown units) or options.

    Examples
    --------
    A line that alternates 0, 1 µm: every odd lag pairs opposite heights.

    >>> import numpy as np
    >>> from fricxr import constructors
    >>> from fricxr.surface import hdc
    >>> p = constructors.profile_dataset(np.tile([0.0, 1.0], 50), dx=1.0, height_unit="um", x_unit="um")
    >>> c = hdc(p, lags=[1e-6, 2e-6, 3e-6])
    >>> (c.hdc.values * 1e12).round(12).tolist(), c.pair_count.values.tolist()
    ([1.0, 0.0, 1.0], [99.0, 98.0, 97.0])
    """
    if method not in ("direct", "fft"):
        raise SchemaError(f"hdc: method={method!r}; use 'direct' or 'fft'.")
    _check_options(per_decade, max_fraction)
    height = height_of(profile)
    if axis not in ("x", "y", "both"):
        raise SchemaError(f"hdc: axis={axis!r}; use 'x', 'y' or 'both'.")
    cores = ["x", "y"] if axis == "both" else [axis]
    for core in cores:
        if core not in height.dims:
            raise SchemaError(f"hdc: axis {core!r} is not a dimension of height {height.dims}.")
    steps = [spacing(height, core) for core in cores]
    if len(steps) == 2 and not math.isclose(steps[0], steps[1], rel_tol=1e-6):
        raise SchemaError(f"hdc: axis='both' needs equal steps, got dx = {steps[0]:.6g} m, dy = {steps[1]:.6g} m; "
                          "use axis='x' and axis='y' separately.")
    dx = steps[0]
    n = min(height.sizes[c] for c in cores)
    lags_k = _sample_lags(lags, n, dx, per_decade, max_fraction)
    sums = counts = None
    for core in cores:
        s, c = _directional(height, core, lags_k, method)
        if average:
            rest = pooled_dims(s, core, "lag")
            s, c = s.sum(rest), c.sum(rest)
        elif axis == "both":
            raise SchemaError("hdc: axis='both' pools the directions; it needs average=True.")
        sums = s if sums is None else sums + s
        counts = c if counts is None else counts + c
    value = sums / counts.where(counts > 0)
    lag = schema.set_attrs(xr.DataArray(lags_k * dx, dims="lag"), "lag")
    out = xr.Dataset({"hdc": schema.set_attrs(value.rename("hdc"), "hdc"),
                      "pair_count": schema.set_attrs(counts.rename("pair_count"), "pair_count")})
    out = out.assign_coords(lag=lag).transpose(..., "lag")
    out.attrs.update(sampling_step=dx, lag_rule=(
        f"{per_decade}/decade log-spaced from dx to {max_fraction} L" if lags is None else
        ("every multiple of dx" if isinstance(lags, str) and lags.strip() == "all" else "user lags rounded to multiples of dx")),
        method=method, axis=axis)
    if out["hdc"].chunks is None and np.any(~np.isfinite(out["hdc"].values) & (out["pair_count"].values > 0)):
        raise SchemaError("hdc: squared height differences overflow (heights beyond ~1e150 m); "
                          "check the height unit of the profile.")
    if out["pair_count"].chunks is None and np.any(out["pair_count"].values == 0):
        warnings.warn("hdc: some lags have no valid pair (dropouts); their hdc is NaN.",
                      DataQualityWarning, stacklevel=2)
    note_undefined(out, height)
    return schema.add_provenance(out, "surface.hdc", parameters={
        "lags": "default" if lags is None else ("all" if isinstance(lags, str) and lags.strip() == "all" else "given"),
        "axis": axis, "average": average, "per_decade": per_decade, "max_fraction": max_fraction,
        "method": method})


__all__ = ["hdc", "hdc_sums", "hdc_sums_fft", "hdc_kernel", "hdc_bruteforce", "default_lags"]
