"""Height and summit-height distributions and the affine s-map, THEORY.md §2.2, §2.7 (Eq. 7)."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import fitresult, schema
from ..errors import FitError, FitWarning, ModelError, SchemaError
from ._common import SCAN_DIMS, height_of


# --------------------------------------------------------------------------
# kernels
# --------------------------------------------------------------------------

def summit_mask(z):
    """Strict three-point local maxima along the last axis (both neighbours finite and lower)."""
    z = np.asarray(z, dtype=float)
    m = np.zeros(z.shape, dtype=bool)
    c, left, right = z[..., 1:-1], z[..., :-2], z[..., 2:]
    with np.errstate(invalid="ignore"):
        m[..., 1:-1] = np.isfinite(c) & np.isfinite(left) & np.isfinite(right) & (c > left) & (c > right)
    return m


def histogram_density(samples, edges):
    """Probability density [1/m] of ``samples`` on bin ``edges`` (∫ = 1 over all samples)."""
    counts, _ = np.histogram(samples, bins=edges)
    return counts / (samples.size * np.diff(edges))


def mode_of(samples):
    """Mode [m] of a sample: maximum of its kernel density (:func:`smooth_density`); A5 default of z_max."""
    s = np.asarray(samples, float)
    grid = np.linspace(s.min(), s.max(), 2049)
    return float(grid[np.argmax(smooth_density(s)(grid))])


def smooth_density(samples, nbins=4096):
    """Gaussian kernel density φ(z) [1/m] of ``samples`` as a smooth callable.

    Binned kernel estimate: a histogram on ``nbins`` fine bins smoothed with a
    Gaussian of Scott's bandwidth (1.06 σ N^-1/5), then a cubic spline
    (zero outside the padded range).
    """
    from scipy.interpolate import CubicSpline
    from scipy.ndimage import gaussian_filter1d

    s = np.asarray(samples, float)
    bw = 1.06 * np.std(s) * s.size ** (-0.2)
    lo, hi = s.min() - 5 * bw, s.max() + 5 * bw
    edges = np.linspace(lo, hi, nbins + 1)
    dens = histogram_density(s, edges)
    dens = gaussian_filter1d(dens, bw / (edges[1] - edges[0]), mode="constant")
    spline = CubicSpline(0.5 * (edges[1:] + edges[:-1]), dens, extrapolate=False)
    return lambda z: np.nan_to_num(np.maximum(spline(np.asarray(z, float)), 0.0))


def s_transform_density(z_s, heights_pdf_z, heights_pdf, s, z_max):
    """Summit density by the affine map, THEORY.md §2.7, Eq. (7): ``φ_s(z_s) = s φ(z_max + s (z_s − z_max))``.

    ``heights_pdf`` is φ tabulated at ``heights_pdf_z`` (linear interpolation,
    zero outside) or a callable φ(z) (then ``heights_pdf_z`` is ignored).
    """
    zz = z_max + s * (np.asarray(z_s, float) - z_max)
    if callable(heights_pdf):
        return s * heights_pdf(zz)
    return s * np.interp(zz, heights_pdf_z, heights_pdf, left=0.0, right=0.0)


def fit_s_arrays(z, height_pdf, summit_pdf, z_max, s0=1.25):
    """Least-squares s of THEORY.md §2.7, Eq. (7) on densities at bin centres ``z`` (lmfit MinimizerResult).

    The objective is rough in s (interpolated histograms), so the start is the
    best of a log grid 0.25 … 8 and of ``s0``; lmfit then refines it.
    """
    import lmfit

    def res(s):
        return s_transform_density(z, z, height_pdf, s, z_max) - summit_pdf

    grid = np.r_[np.geomspace(0.25, 8.0, 61), min(max(float(s0), 0.25), 8.0)]
    cost = np.array([np.sum(res(g) ** 2) for g in grid])
    if not np.any(np.isfinite(cost)):
        from ..errors import FitError

        raise FitError(f"fit_s_parameter: the s-transformed height density is not finite on the {np.size(z)} "
                       "bin(s) for any s in 0.25-8 (too few bins, or z_max outside the heights); give more bins "
                       "or another z_max.")
    start = grid[np.nanargmin(np.where(np.isfinite(cost), cost, np.nan))]
    if not np.all(np.isfinite(res(start))):
        from ..errors import FitError

        raise FitError(f"fit_s_parameter: the densities have NaN on some of the {np.size(z)} bin(s) "
                       "(too few bins?); give more bins.")
    p = lmfit.Parameters()
    p.add("s", value=float(start), min=0.2, max=20.0)
    return lmfit.minimize(lambda par: res(par["s"].value), p)


# --------------------------------------------------------------------------
# labelled functions
# --------------------------------------------------------------------------

def _pooled(profile):
    h = height_of(profile)
    z = np.asarray(h.values, float).ravel()
    return h, z[np.isfinite(z)]


#: farthest fixed point z_max of the s-map from the mean height, in sigma_HD
MAX_Z_MAX_SIGMAS = 100.0
#: most bins a default-width histogram may have (beyond it the heights are not one surface)
MAX_BINS = 1_000_000


def _spread(z, what):
    """σ_HD [m] of the pooled finite heights; SchemaError when it cannot define a distribution."""
    if z.size < 2:
        raise SchemaError(f"{what}: only {z.size} finite height(s); a distribution needs many "
                          "(check the dropouts and the trimming).")
    with np.errstate(over="ignore", invalid="ignore"):
        sigma = float(np.std(z))
    if not np.isfinite(sigma):
        raise SchemaError(f"{what}: the spread of the heights overflows ({np.min(z):.3g} ... {np.max(z):.3g} m); "
                          "check the height unit.")
    if not sigma > 0 or np.max(z) == np.min(z):
        raise SchemaError(f"{what}: every height equals {z[0]:.6g} m (sigma = 0); a flat or constant "
                          "profile has no height distribution.")
    return sigma


def _edges(z, bins, sigma):
    if bins is None:  # bin width σ/25 (THEORY.md §2.2: σ/20 ... σ/50)
        width = sigma / 25
        count = max(int(min(np.ceil((z.max() - z.min()) / width), MAX_BINS + 1)), 1)   # bins
        if count > MAX_BINS:
            raise SchemaError(f"height distribution: width sigma/25 = {width:.3g} m gives more than {MAX_BINS} bins "
                              "(a few outliers far from the surface?); give bins explicitly or remove them.")
        return z.min() + width * np.arange(count + 1)
    if isinstance(bins, (int, np.integer)) and not isinstance(bins, bool):
        if bins < 1:
            raise SchemaError(f"height distribution: bins = {bins}; give at least 1 bin (or edges in m).")
        return np.linspace(z.min(), z.max(), int(bins) + 1)
    try:
        edges = np.asarray(bins, float)
    except (TypeError, ValueError):
        raise SchemaError(f"height distribution: bins={bins!r}; give a number of bins or bin edges in m.") from None
    if edges.ndim != 1 or edges.size < 3 or not np.all(np.isfinite(edges)) or np.any(np.diff(edges) <= 0):
        raise SchemaError("height distribution: bin edges must be at least 3 finite, increasing heights in m.")
    return edges


def _z_max(z, z_max, sigma):
    if z_max is None or (isinstance(z_max, str) and z_max == "mode"):
        return mode_of(z)
    if isinstance(z_max, str):
        if z_max == "highest":
            return float(np.max(z))
        if z_max.endswith("sigma"):
            try:
                k = float(z_max[:-5])
            except ValueError:
                k = float("nan")
            if np.isfinite(k):
                return k * sigma
        raise SchemaError(f"z_max={z_max!r}: use 'mode' (default, A5), 'highest', a height in m "
                          "or a multiple of sigma_HD such as '1.5sigma'.")
    value = schema.check_parameter("z_max", z_max, what="summit map", scalar=True)
    if abs(value - float(np.mean(z))) > MAX_Z_MAX_SIGMAS * sigma:
        raise ModelError(f"summit map: z_max = {value:.4g} m lies more than {MAX_Z_MAX_SIGMAS:g} sigma_HD "
                         f"({sigma:.3g} m) from the mean height; choose a fixed point near the surface "
                         "(e.g. 'mode', 'highest' or '1.5sigma') and check its unit.")
    return value


def _min_height(z, min_height):
    if isinstance(min_height, str):
        if min_height != "mode":
            raise SchemaError(f"summits: min_height={min_height!r}; use None, 'mode' or a height in m.")
        return mode_of(z[np.isfinite(z)])
    return schema.check_parameter("z_max", min_height, what="summits: min_height", scalar=True)


def _over_cases(func):
    """Run ``func`` once per labelled case (dims other than line/x/y), on shared bin edges.

    The scans of one surface are pooled; cases such as ``substrate`` stay
    separate and are stacked back along their dims, with one common ``z`` grid.
    """
    import functools

    @functools.wraps(func)
    def wrapper(profile, bins=None, **kwargs):
        h = height_of(profile)
        cases = [d for d in h.dims if d not in SCAN_DIMS]
        if not cases:
            return func(profile, bins, **kwargs)
        stacked = h.stack(_case=cases)
        if bins is None or isinstance(bins, (int, np.integer)):
            finite = h.values[np.isfinite(h.values)]
            sigma = min(float(np.nanstd(stacked.isel(_case=i).values)) for i in range(stacked.sizes["_case"]))
            bins = _edges(finite, bins, sigma)
        parts = []
        for i in range(stacked.sizes["_case"]):
            one = stacked.isel(_case=i).drop_vars(cases + ["_case"], errors="ignore")
            parts.append(func(one, bins, **kwargs))
        out = xr.concat(parts, dim="_case", combine_attrs="override", coords="different", compat="equals")
        out = out.assign_coords(xr.Coordinates.from_pandas_multiindex(stacked.indexes["_case"], "_case"))
        return out.unstack("_case")

    return wrapper


@_over_cases
def height_distribution(profile, bins=None, *, z_max="mode") -> xr.Dataset:
    """Height distribution φ(z) of the pooled heights, THEORY.md §2.2.

    Parameters
    ----------
    profile : xarray.Dataset or DataArray
        Levelled ``height`` [m] (any dims; all finite heights are pooled).
    bins : int or array_like, optional
        Number of bins or bin edges [m]; default width σ_HD/25.
    z_max : 'mode', 'highest', float or '<k>sigma'
        Fixed point of the s-map (A5): the mode of φ (default, by a kernel
        density estimate), the highest point, a height in m, or k σ_HD
        (THEORY.md §2.7 keeps it configurable as z_max/σ_HD).

    Returns
    -------
    xarray.Dataset
        ``height_pdf`` [1/m] over ``z`` [m] (bin centres), scalars
        ``sigma_hd`` and ``z_max`` [m]; attrs ``n_samples``, ``skewness``.

    Examples
    --------
    >>> import fricxr
    >>> road = fricxr.surface.level(fricxr.datasets.load("dektak"))
    >>> phi = fricxr.surface.height_distribution(road)
    >>> round(float(phi["height_pdf"].integrate("z")), 2)                      # a probability density [1/m]
    1.0
    >>> bool(abs(float(phi["sigma_hd"]) / float(road["height"].std()) - 1) < 1e-6)
    True
    """
    h, z = _pooled(profile)
    sigma = _spread(z, "height_distribution")
    edges = _edges(z, bins, sigma)
    centres = 0.5 * (edges[1:] + edges[:-1])
    pdf = histogram_density(z, edges)
    zm = _z_max(z, z_max, sigma)
    out = schema.annotate(xr.Dataset(
        {"height_pdf": ("z", pdf), "sigma_hd": ((), sigma), "z_max": ((), zm)},
        coords={"z": ("z", centres)},
        attrs={"n_samples": int(z.size), "skewness": float(np.mean((z - z.mean()) ** 3) / sigma**3),
               "mean": float(z.mean()), "undefined_count": int(h.size - z.size)}))
    return schema.add_provenance(out, "surface.height_distribution", parameters={"z_max": z_max})


def summits(profile, *, min_height=None) -> xr.Dataset:
    """Local maxima (strict three-point) of every line, THEORY.md §2.7.

    Parameters
    ----------
    profile : xarray.Dataset or DataArray
        Levelled ``height`` [m]; maxima are taken along ``x``.
    min_height : float or 'mode', optional
        Drop summits below this height [m] ('mode': below the mode of φ;
        the chapter keeps the maxima that can touch the rubber).

    Returns
    -------
    xarray.Dataset
        Over dim ``summit``: ``summit_height`` [m], ``summit_x`` [m] and the
        index of the line/row (``summit_line``) for stacks and areal scans.

    Examples
    --------
    >>> import numpy as np
    >>> from fricxr import constructors
    >>> p = constructors.profile_dataset(np.tile([0.0, 2.0, 0.0, 1.0, 3.0, 1.0, 0.0, 0.5], 2), dx=1.0, height_unit="um",
    ...                    x_unit="um")
    >>> (fricxr.surface.summits(p)["summit_height"] * 1e6).round(3).values.tolist()   # strict three-point maxima
    [2.0, 3.0, 0.5, 2.0, 3.0]
    """
    h = height_of(profile).transpose(..., "x")
    z = np.asarray(h.values, float)
    m = summit_mask(z)
    idx = np.nonzero(m)
    heights = z[idx]
    xs = h["x"].values[idx[-1]]
    line = np.ravel_multi_index(idx[:-1], z.shape[:-1]) if z.ndim > 1 else np.zeros(heights.size, int)
    if min_height is not None:
        thr = _min_height(z, min_height)
        keep = heights >= thr
        heights, xs, line = heights[keep], xs[keep], line[keep]
    out = schema.annotate(xr.Dataset({"summit_height": ("summit", heights), "summit_x": ("summit", xs),
                                      "summit_line": ("summit", line)},
                                     attrs={"undefined_count": int(np.count_nonzero(~np.isfinite(z)))}))
    return schema.add_provenance(out, "surface.summits", parameters={"min_height": min_height})


@_over_cases
def summit_height_distribution(profile, bins=None, *, s=None, z_max="mode", min_height=None) -> xr.Dataset:
    """Summit-height distribution φ_s and, with ``s``, the s-transformed height distribution (Eq. 7).

    Returns ``summit_pdf`` [1/m] over ``z`` [m] (same bins as
    :func:`height_distribution`), ``height_pdf`` and, if ``s`` is given,
    ``height_pdf_transformed`` = s φ(z_max + s (z − z_max)), plus scalars
    ``sigma_hd``, ``z_max`` and attrs ``n_summits``, ``sigma_summits``.

    Examples
    --------
    >>> import fricxr
    >>> road = fricxr.surface.level(fricxr.datasets.load("dektak"))
    >>> phi_s = fricxr.surface.summit_height_distribution(road)
    >>> phi_s["summit_pdf"].attrs["units"], phi_s.attrs["n_summits"]
    ('1/m', 3068)
    """
    if s is not None:
        s = schema.check_parameter("s", s, what="summit_height_distribution", scalar=True)
    hd = height_distribution(profile, bins, z_max=z_max)
    sm = summits(profile, min_height=min_height)["summit_height"].values
    if sm.size < 10:
        raise FitError(f"summit_height_distribution: only {sm.size} summits found; the profile is too short or flat.")
    z = hd["z"].values
    width = np.diff(z).mean()
    edges = np.r_[z - width / 2, z[-1] + width / 2]
    counts, _ = np.histogram(sm, bins=edges)
    out = hd.copy()
    out["summit_pdf"] = schema.set_attrs(xr.DataArray(counts / (sm.size * width), dims="z"), "summit_pdf")
    if s is not None:
        out["height_pdf_transformed"] = schema.set_attrs(xr.DataArray(
            s_transform_density(z, z, hd["height_pdf"].values, s, float(hd["z_max"])), dims="z"),
            "height_pdf_transformed", s=s)
    out.attrs.update(n_summits=int(sm.size), sigma_summits=float(np.std(sm)))
    return out


@_over_cases
def fit_s_parameter(profile, bins=None, *, z_max="mode", min_height=None, s0=None) -> xr.Dataset:
    """Fit the affine summit parameter s of THEORY.md §2.7, Eq. (7) (lmfit, least squares on densities).

    The transformed height density ``s φ(z_max + s (z − z_max))`` is matched to
    the summit histogram at the bin centres; start ``s0 = σ_HD/σ_summits``
    (refined by a log grid 0.25 … 8, see :func:`fit_s_arrays`).

    Parameters
    ----------
    profile : xarray.Dataset or DataArray
        Levelled ``height`` over ``x`` (any length unit in ``attrs["units"]``).
    bins : int or array_like, optional
        As :func:`height_distribution`.
    z_max : 'mode', 'highest', float or '<k>sigma'
        Fixed point of the map (finite; see :func:`height_distribution`).
    min_height : float or 'mode', optional
        As :func:`summits`.
    s0 : float, optional
        Start value (> 0).

    Returns
    -------
    xarray.Dataset
        ``s`` with ``s_stderr`` and ``correlation`` (fricxr.fitresult), ``sigma_hd``,
        ``z_max`` [m], the densities ``height_pdf`` (histogram), ``summit_pdf``,
        ``height_pdf_transformed`` (s-map of the kernel density of the heights)
        over ``z``, and ``roughness_flag`` (:data:`fricxr.surface.fit.ROUGHNESS_FIT_FLAGS`:
        not converged, s at a bound or not moved from its start, poorly
        determined), each raised flag with a FitWarning.

    Raises
    ------
    SchemaError, ModelError, FitError
        Constant or too short profiles, non-finite ``z_max`` or ``s0`` ≤ 0,
        fewer than 10 summits.

    Examples
    --------
    Gaussian white noise with heights and positions in µm:

    >>> import numpy as np
    >>> from fricxr import constructors, schema
    >>> from fricxr.surface import fit_s_parameter
    >>> z = np.random.default_rng(0).standard_normal(20000)
    >>> fit = fit_s_parameter(constructors.profile_dataset(z, dx=1.0, height_unit="um", x_unit="um"))
    >>> round(float(fit.s), 1), int(fit.roughness_flag)
    (0.8, 0)
    """
    from .fit import ROUGHNESS_FIT_FLAGS, degenerate_flags, named

    if s0 is not None:
        s0 = schema.check_parameter("s", s0, what="fit_s_parameter: s0", scalar=True)
    d = summit_height_distribution(profile, bins, z_max=z_max, min_height=min_height)
    z = d["z"].values
    zm = float(d["z_max"])
    start = s0 or float(d["sigma_hd"]) / d.attrs["sigma_summits"]
    # a smooth φ (kernel density) makes the objective smooth in s; a histogram would
    # favour s = 1 exactly, where its own noise pattern is reproduced
    phi = smooth_density(_pooled(profile)[1])
    res = fit_s_arrays(z, phi, d["summit_pdf"].values, zm, start)
    fit = named(fitresult.to_dataset(res, names=["s"]), ["s"])
    out = fit.merge(d[["height_pdf", "summit_pdf", "sigma_hd", "z_max"]], combine_attrs="override")
    out["height_pdf_transformed"] = schema.set_attrs(
        xr.DataArray(s_transform_density(z, z, phi, float(fit["s"]), zm), dims="z"), "height_pdf_transformed")
    out.attrs.update(fit.attrs, s0=start, z_max_rule=str(z_max), n_summits=d.attrs["n_summits"],
                     undefined_count=d.attrs["undefined_count"])
    flag, notes = degenerate_flags(res, ["s"], what="fit_s_parameter", fit_range=f"(z_max = {zm:.3g} m) ")
    for note in notes:
        warnings.warn(note, FitWarning, stacklevel=3)
    out = ROUGHNESS_FIT_FLAGS.attach(out, xr.DataArray(np.int32(flag)))
    return schema.add_provenance(schema.annotate(out), "surface.fit_s_parameter",
                                 parameters={"z_max": z_max, "min_height": min_height})


__all__ = ["height_distribution", "summits", "summit_height_distribution", "fit_s_parameter",
           "summit_mask", "fit_s_arrays", "mode_of", "s_transform_density", "histogram_density"]
