"""The measured master curve as given: modulus tables by monotone log-log interpolation (THEORY.md §16.6).

A tabulated master curve (``storage_modulus``, ``loss_modulus`` over reduced
``frequency``) is used without a model fitted to it.  Per compound:

1. the points with finite, positive E′ and E″ are sorted by frequency; points
   less than 0.01 decade beyond the first point of their cluster (overlapping
   temperature segments) are merged into one at the mean of their logarithms
   (frequency and modulus) — clusters never chain, so a densely sampled
   stretch keeps one point per 0.01 decade;
2. optionally (``smoothing`` = a width w in decades) ln E′ and ln E″ are
   smoothed by a local-quadratic regression in log f with Gaussian weights of
   standard deviation w and one robust (bisquare) reweighting, so isolated
   outliers lose their pull; no other point moves by more than three times
   the data's own scatter, so a clean curve is returned as it is;
3. ln E′ and ln E″ are interpolated over ln ω by PCHIP (Fritsch–Carlson), which
   is monotone between the points and never overshoots them;
4. beyond the first and last point each is continued as a power law with the
   slope of a least-squares line through the outermost decade of points,
   clipped to the bounds of a linear viscoelastic solid (E′: 0 … 2, E″: −1 … 1);
   this continuation is extrapolation and flagged as such by the models.

The result is the same ln|E*|, ln E″ table over a uniform ln ω grid as the
Prony route of :func:`fricxr.friction.material.tables.modulus_table`, so the DIK and
Persson kernels read it unchanged.  :func:`representation_deviation` measures,
for either route, the largest relative deviation of the table from the data at
the data frequencies a model sampled.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ...errors import ModelError
from .lookup import interp_uniform

__all__ = ["is_tabulated", "tabulated_table", "representation_deviation", "smooth_loglog", "DEVIATION_LIMIT",
           "END_SLOPE_BOUNDS", "MATERIAL_REPRESENTATIONS"]

#: above this largest relative deviation of E′ or E″ from the data a model warns and flags
DEVIATION_LIMIT = 0.05
#: power-law slopes d ln E / d ln ω allowed beyond the data (linear viscoelastic solid)
END_SLOPE_BOUNDS = {"storage": (0.0, 2.0), "loss": (-1.0, 1.0)}
#: points of a master curve closer than this [decades of frequency] are merged (overlapping segments)
MERGE_DECADES = 0.01
#: the choices of ``material_representation``
MATERIAL_REPRESENTATIONS = ("tabulated", "prony")


def is_tabulated(material) -> bool:
    """True for a master curve (``storage_modulus`` over ``frequency``), False for a Prony Dataset."""
    return (isinstance(material, xr.Dataset) and "storage_modulus" in material and "frequency" in material.dims
            and "relaxation_strength" not in material)


def smooth_loglog(x, y, width, *, robust=True):
    """Local-quadratic Gaussian-weighted smoothing of y(x) evaluated at x (kernel; x in decades).

    A weighted quadratic about each point (Gaussian weights of standard deviation ``width``) follows
    the curvature of a loss peak, which a local line flattens; one bisquare reweighting on the residuals
    (scale: 6 median absolute residuals, at least 6 times the data's own scatter) takes the pull of
    isolated outliers.  Then no point moves by more than 3 times the scatter of the data (robust
    spread of its second differences), except an isolated outlier: a clean curve (no scatter) stays
    as it is, a noisy one is smoothed within its noise.

    Parameters
    ----------
    x, y : ndarray (N,)
        log10 frequency and ln modulus (finite).
    width : float
        Standard deviation of the Gaussian weights [decades] (> 0).
    robust : bool
        One bisquare reweighting on the residuals against outliers.

    Examples
    --------
    >>> x = np.linspace(0.0, 4.0, 41); y = 0.3 * x
    >>> y[20] += 1.0                                           # one outlier
    >>> sm = smooth_loglog(x, y, 0.3)
    >>> bool(abs(sm[20] - 0.3 * x[20]) < 0.05), bool(np.allclose(sm[:10], y[:10], atol=1e-6))
    (True, True)
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    base = np.exp(-0.5 * ((x[:, None] - x[None, :]) / width) ** 2)
    noise = _scatter(y)
    rw = np.ones_like(y)
    out, u = y, np.zeros_like(y)
    for _ in range(2 if robust else 1):
        out = _local_quadratic(x, y, base * rw[None, :])
        resid = y - out
        scale = max(6.0 * float(np.median(np.abs(resid))), 6.0 * noise, 1e-12)
        u = np.clip(resid / scale, -1.0, 1.0)
        rw = (1.0 - u * u) ** 2
    big = np.abs(u) >= 1.0
    near = np.zeros_like(big)
    near[1:] |= big[:-1]
    near[:-1] |= big[1:]
    isolated = big & ~near                 # an outlier: far off while its neighbours are not
    band = 3.0 * noise
    return np.where(isolated, out, y + np.clip(out - y, -band, band))


def _scatter(y):
    """Robust scatter of y about a smooth curve: 1.4826 MAD of the second differences / sqrt(6) (0: clean)."""
    if y.size < 5:
        return 0.0
    d2 = y[2:] - 2.0 * y[1:-1] + y[:-2]
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0))


def _local_quadratic(x, y, w):
    """Value at each x_i of the weighted least-squares quadratic in (x - x_i) with weights ``w[i]``."""
    dx = x[None, :] - x[:, None]
    m = [(w * dx**k).sum(1) for k in range(5)]
    t = [(w * dx**k * y[None, :]).sum(1) for k in range(3)]
    a = np.stack([np.stack(m[r:r + 3], -1) for r in range(3)], -2)
    b = np.stack(t, -1)
    ok = np.linalg.cond(a) < 1e10          # too few weighted points for a quadratic: the weighted mean
    out = t[0] / np.where(m[0] > 0, m[0], 1.0)
    if ok.any():
        out = out.copy()
        out[ok] = np.linalg.solve(a[ok], b[ok][..., None])[:, 0, 0]
    return out


def _end_slope(lw, ly, end, bounds):
    """Least-squares slope of ly(lw) over the outermost decade at ``end`` ('lo' or 'hi'), clipped."""
    span = np.log(10.0)
    sel = lw <= lw[0] + span if end == "lo" else lw >= lw[-1] - span
    if sel.sum() < 3:
        sel = np.zeros(lw.size, bool)   # the outermost three points of that end (all three of a 3-point curve)
        if end == "lo":
            sel[:3] = True
        else:
            sel[-3:] = True
    x, y = lw[sel], ly[sel]
    slope = np.polyfit(x, y, 1)[0] if np.ptp(x) > 0 else 0.0
    return float(np.clip(slope, *bounds))


def _clean(f, y):
    """ln ω and ln y of the finite, positive points, sorted; points closer than MERGE_DECADES merged (mean logs)."""
    ok = np.isfinite(f) & (f > 0) & np.isfinite(y) & (y > 0)
    lw, ly = np.log(2 * np.pi * f[ok]), np.log(y[ok])
    order = np.argsort(lw, kind="stable")
    lw, ly = lw[order], ly[order]
    group = merge_groups(lw, MERGE_DECADES * np.log(10.0))
    if lw.size and group[-1] + 1 < lw.size:
        n = np.bincount(group)
        lw, ly = np.bincount(group, lw) / n, np.bincount(group, ly) / n
    return lw, ly


def merge_groups(lw, tol):
    """Cluster index of each sorted ln ω: a cluster spans less than ``tol`` from its first point (no chaining).

    A new cluster starts at the first point ``tol`` or more beyond the current cluster's first point, so
    a densely sampled stretch (200 points per decade) is merged pairwise, not into one point.

    >>> merge_groups(np.log(10.0) * np.arange(0, 0.05, 0.005), 0.01 * np.log(10.0)).tolist()
    [0, 0, 1, 1, 2, 2, 3, 3, 4, 4]
    """
    group = np.zeros(lw.size, dtype=np.intp)
    if lw.size < 2:
        return group
    if np.all(np.diff(lw) >= tol):     # the common case: nothing to merge
        return np.arange(lw.size)
    start, k = lw[0], 0
    for i in range(1, lw.size):
        if lw[i] - start >= tol * (1 - 1e-12):
            start, k = lw[i], k + 1
        group[i] = k
    return group


def _one_modulus(f, y, grid, smoothing, bounds):
    from scipy.interpolate import PchipInterpolator

    lw, ly = _clean(f, y)
    if lw.size < 3:
        raise ModelError("material: a compound of the master curve has fewer than 3 finite, positive values of "
                         "E' or E''; check the data (mask bad points with NaN).")
    if smoothing:
        ly = smooth_loglog(lw / np.log(10.0), ly, smoothing)
    out = PchipInterpolator(lw, ly, extrapolate=False)(grid)
    lo, hi = grid < lw[0], grid > lw[-1]
    out[lo] = ly[0] + _end_slope(lw, ly, "lo", bounds) * (grid[lo] - lw[0])
    out[hi] = ly[-1] + _end_slope(lw, ly, "hi", bounds) * (grid[hi] - lw[-1])
    return out


def _table_kernel(storage, loss, f, *, grid, factor, smoothing):
    ls = _one_modulus(f, storage, grid, smoothing, END_SLOPE_BOUNDS["storage"])
    ll = _one_modulus(f, loss, grid, smoothing, END_SLOPE_BOUNDS["loss"])
    ln_abs = np.log(factor) + 0.5 * np.logaddexp(2 * ls, 2 * ll)
    return ln_abs, np.log(factor) + ll


def tabulated_table(master: xr.Dataset, *, log10_range, per_decade, smoothing=None) -> xr.Dataset:
    """ln|E*| and ln E″ of a tabulated master curve on a uniform ln ω grid (module docstring).

    Parameters
    ----------
    master : xarray.Dataset
        Master curve in SI (``storage_modulus``, ``loss_modulus`` [Pa] over ``frequency`` [Hz]);
        other dims (``filler``) give one table row each.  Shear moduli are converted E = 3G.
    log10_range : (float, float)
        log10 of the angular-frequency range [rad/s].
    per_decade : int
        Table nodes per decade.
    smoothing : float, optional
        Width of the robust local-linear smoothing [decades of frequency]; None: the data as given.

    Returns
    -------
    xarray.Dataset
        ``ln_abs_modulus``, ``ln_loss_modulus`` over (..., ``omega_node``); attrs as
        :func:`fricxr.friction.material.tables.modulus_table` plus ``representation="tabulated"``.

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> f = np.logspace(-2, 6, 33)
    >>> mc = fricxr.constructors.master_curve_dataset(f, 1e6 * (1 + f**0.3), 3e5 * f**0.3, reference_temperature=20.0)
    >>> tab = tabulated_table(mc, log10_range=(-3.0, 9.0), per_decade=16)
    >>> w = 2 * np.pi * 100.0                                   # a data frequency: the data returned
    >>> k = round((np.log(w) - tab.attrs["ln_omega0"]) / tab.attrs["ln_omega_step"])
    >>> lw = tab.attrs["ln_omega0"] + k * tab.attrs["ln_omega_step"]
    >>> bool(abs(np.exp(tab.ln_loss_modulus.values[k]) / 3 / (3e5 * (np.exp(lw) / 2 / np.pi) ** 0.3) - 1) < 1e-3)
    True
    """
    lo, hi = log10_range
    grid = np.linspace(lo, hi, int(round((hi - lo) * per_decade)) + 1) * np.log(10.0)
    factor = 3.0 if master.attrs.get("deformation", "shear") == "shear" else 1.0
    if smoothing is not None and not (np.isfinite(smoothing) and smoothing > 0):
        raise ModelError(f"material_smoothing={smoothing!r}: give a positive width in decades of frequency "
                         "(e.g. 0.25) or None for the data as given.")
    ln_abs, ln_loss = xr.apply_ufunc(
        _table_kernel, master["storage_modulus"].astype(float), master["loss_modulus"].astype(float),
        master["frequency"].astype(float), input_core_dims=[["frequency"]] * 3,
        output_core_dims=[["omega_node"], ["omega_node"]], vectorize=True,
        kwargs=dict(grid=grid, factor=factor, smoothing=smoothing))
    f = master["frequency"].values
    out = xr.Dataset({"ln_abs_modulus": ln_abs.drop_vars("frequency", errors="ignore"),
                      "ln_loss_modulus": ln_loss.drop_vars("frequency", errors="ignore")})
    out.attrs.update(ln_omega0=float(grid[0]), ln_omega_step=float(grid[1] - grid[0]), deformation_factor=factor,
                     deformation=master.attrs.get("deformation", "shear"),
                     frequency_min=float(np.nanmin(f)), frequency_max=float(np.nanmax(f)),
                     reference_temperature=float(master.attrs.get("reference_temperature", np.nan)),
                     representation="tabulated")
    return out


def representation_deviation(table: xr.Dataset, data: xr.Dataset, omega_range) -> xr.DataArray:
    """Largest relative deviation |E_table/E_data − 1| of E′ and E″ at the data frequencies in ``omega_range``.

    The data are taken as the table's rule takes them (points < 0.01 decade apart merged), so the
    scatter between overlapping segments is not counted as a deviation of the representation.

    Parameters
    ----------
    table : xarray.Dataset
        Modulus table (:func:`tabulated_table` or :func:`fricxr.friction.material.tables.modulus_table`).
    data : xarray.Dataset
        The master curve (SI) the table stands for.
    omega_range : (float, float)
        Angular frequencies [rad/s] the model sampled (reduced, at the reference temperature).

    Returns
    -------
    xarray.DataArray
        ``material_deviation`` [1] over the compound dims (0 where no data point lies in the range).

    Examples
    --------
    >>> f = np.logspace(-2, 6, 33)
    >>> mc = fricxr.constructors.master_curve_dataset(f, 1e6 * (1 + f**0.3), 3e5 * f**0.3, reference_temperature=20.0)
    >>> tab = tabulated_table(mc, log10_range=(-3.0, 9.0), per_decade=128)
    >>> bool(representation_deviation(tab, mc, (1.0, 1e5)) < 1e-3)
    True
    """
    x0, h = table.attrs["ln_omega0"], table.attrs["ln_omega_step"]
    factor = table.attrs["deformation_factor"]
    lw_lo, lw_hi = np.log(omega_range[0]), np.log(omega_range[1])

    def one(ln_abs, ln_loss, storage, loss, f):
        worst = 0.0
        for y, is_loss in ((storage, False), (loss, True)):
            lw, ly = _clean(f, y)
            inside = (lw >= lw_lo) & (lw <= lw_hi)
            if not inside.any():
                continue
            lw, ly = lw[inside], ly[inside]
            rows = np.zeros(lw.size, np.intp)
            e2 = np.exp(interp_uniform(ln_loss[None, :], rows, lw, x0, h)) / factor
            if is_loss:
                model = e2
            else:
                a = np.exp(interp_uniform(ln_abs[None, :], rows, lw, x0, h)) / factor
                model = np.sqrt(np.maximum(a * a - e2 * e2, 0.0))
            worst = max(worst, float(np.abs(model / np.exp(ly) - 1.0).max()))
        return worst

    dev = xr.apply_ufunc(one, table["ln_abs_modulus"], table["ln_loss_modulus"],
                         data["storage_modulus"].astype(float), data["loss_modulus"].astype(float),
                         data["frequency"].astype(float),
                         input_core_dims=[["omega_node"], ["omega_node"], ["frequency"], ["frequency"], ["frequency"]],
                         vectorize=True)
    dev = dev.drop_vars([c for c in dev.coords if c not in dev.dims])
    return dev.assign_attrs(units="1", long_name="largest relative deviation of E' or E'' of the model's "
                                                 "material representation from the data it sampled")

