"""One-sided 1-D power spectral density of profiles with dropouts, and converters.

Convention (fricxr)
-------------------
Wavenumber ``q = 2π/λ`` [1/m] (angular), one-sided, normalised so that

    ∫_0^∞ C(q) dq = σ²          (variance of the windowed, mean-free heights)

Estimator: the windowed periodogram.  Per line, with the window w_i (Hann by
default) and the heights z_i minus their mean,

    C(q_j) = Δx / (π U) · |Σ_i w_i z_i e^{-i q_j x_i}|²,   U = Σ_i w_i²,

at ``q_j = 2π j/(N Δx)``, j = 1 … N/2 (the Nyquist term counted once), so
that Parseval holds exactly for the windowed heights.  Lines are averaged
with weights U.

Dropouts (NaN), ``dropouts=``:

* ``"interpolate"`` (default): gaps are bridged linearly (end gaps take the
  nearest valid height) before the periodogram, as in ISO 13473-1 practice.
  Bridged points carry no short-wavelength power, so C is low by about the
  dropout fraction at the largest q (measured on synthetic bifractal
  profiles: ≤ 10 % low for 8 % scattered dropouts, ≤ 5 % for 4.5 % clustered
  gaps; ≤ 3 % elsewhere).
* ``"mask"``: Lomb-type masking with prewhitening — the periodogram of the
  first differences over the valid pairs only (mask m, U = Σ w² m), divided by
  ``4 sin²(qΔx/2)``.  Masking the heights themselves would spread the large
  long-wavelength power of a red spectrum over all q through the mask's
  spectrum (a floor 10-10^4 times the true high-q PSD); the differences have a
  nearly flat spectrum, so the leakage stays within about ±20 % (8 % scattered
  dropouts; the bias is low at long and high at short wavelengths).

SurfaceTopography's C1D uses the two-sided normalisation ⟨h²⟩ = (1/π)∫_0^∞ C1D dq,
i.e. C1D = π C (:func:`to_surfacetopography`); it refuses dropouts.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import schema
from ..errors import SchemaError
from ._common import dask_kwargs, height_of, note_undefined, pooled_dims, spacing


def _window(name, n):
    """Periodic window of ``n`` points (the form SurfaceTopography uses)."""
    if name is None or name == "none":
        return np.ones(n)
    if name in ("hann", "hanning"):                  # the default, without importing scipy.signal (0.8 s)
        return 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)
    import scipy.signal

    return scipy.signal.get_window(name, n)


def fill_gaps(z):
    """Linear interpolation across NaN gaps along the last axis (ends: nearest valid value)."""
    z = np.array(z, dtype=float)
    flat = z.reshape(-1, z.shape[-1])
    i = np.arange(z.shape[-1])
    for row in flat:
        ok = np.isfinite(row)
        if not ok.all() and ok.any():
            row[~ok] = np.interp(i[~ok], i[ok], row[ok])
    return z


def psd_sums(z, dx, window="hann", dropouts="interpolate"):
    """Windowed periodogram of every row of ``z``: weighted power and weights (module docstring).

    Parameters
    ----------
    z : array_like, shape (..., n)
        Heights [m]; NaN marks dropouts.
    dx : float
        Sampling step [m].
    window : str or None
        scipy window name ('hann' default) or None.
    dropouts : {'interpolate', 'mask'}
        How NaN points are treated.

    Returns
    -------
    power : numpy.ndarray, shape (..., n//2)
        ``U · C(q_j)`` [m^3] at j = 1 … n//2.
    weight : numpy.ndarray, shape (..., 1)
        U per row.
    """
    z = np.asarray(z, dtype=float)
    n = z.shape[-1]
    if dropouts == "interpolate":
        g = fill_gaps(z)
        prewhiten = False
    elif dropouts == "mask":
        g = np.concatenate([np.diff(z, axis=-1), np.full(z.shape[:-1] + (1,), np.nan)], axis=-1)
        prewhiten = True
    else:
        raise SchemaError(f"psd: dropouts={dropouts!r}; use 'interpolate' or 'mask'.")
    m = np.isfinite(g)
    cnt = m.sum(axis=-1, keepdims=True)
    mean = np.divide(np.where(m, g, 0.0).sum(axis=-1, keepdims=True), cnt, out=np.zeros(cnt.shape), where=cnt > 0)
    w = _window(window, n)
    g = np.where(m, (g - mean) * w, 0.0)
    U = (m * w * w).sum(axis=-1, keepdims=True)
    F = np.fft.rfft(g, axis=-1)[..., 1:n // 2 + 1]
    power = dx / np.pi * np.abs(F) ** 2
    if n % 2 == 0:
        power[..., -1] /= 2.0  # Nyquist term is its own mirror
    if prewhiten:
        q = 2 * np.pi * np.arange(1, n // 2 + 1) / (n * dx)
        power = power / (4.0 * np.sin(q * dx / 2.0) ** 2)
    return power, U


def psd_kernel(z, dx, window="hann", dropouts="interpolate"):
    """(q [1/m], C(q) [m^3]) of the lines along the last axis of ``z``, averaged with weights U."""
    p, U = psd_sums(np.reshape(z, (-1, np.shape(z)[-1])), dx, window, dropouts)
    n = np.shape(z)[-1]
    q = 2 * np.pi * np.arange(1, n // 2 + 1) / (n * dx)
    return q, p.sum(axis=0) / U.sum()


def log_bin(q, per_decade):
    """Bin index of every wavenumber for ``per_decade`` logarithmic bins per decade (bins aligned to decades).

    Returns (index (nq,), number of non-empty bins, geometric-mean wavenumber of each non-empty bin, counts).
    """
    q = np.asarray(q, dtype=float)
    k = np.floor(np.log10(q) * per_decade + 1e-9).astype(np.int64)
    uniq, idx, counts = np.unique(k, return_inverse=True, return_counts=True)
    centre = np.exp(np.bincount(idx, np.log(q)) / counts)
    return idx, uniq.size, centre, counts


def bin_psd(out: xr.Dataset, per_decade: int) -> xr.Dataset:
    """Average a PSD Dataset over logarithmic wavenumber bins (``per_decade`` per decade).

    Each bin holds the arithmetic mean of the periodogram values in it, at the
    geometric mean of their wavenumbers; ``count`` gives how many were averaged.
    """
    if not (isinstance(per_decade, (int, np.integer)) and per_decade > 0):
        raise SchemaError(f"psd: bins={per_decade!r}; give the number of logarithmic bins per decade (e.g. 10).")
    q = out["wavenumber"].values
    idx, nb, centre, counts = log_bin(q, int(per_decade))
    order = np.argsort(idx, kind="stable")
    starts = np.searchsorted(idx[order], np.arange(nb))

    def bin_means(values):   # sums over each bin's run of wavenumbers (no bins x wavenumbers matrix)
        return np.add.reduceat(values[..., order], starts, axis=-1) / counts

    value = xr.apply_ufunc(bin_means, out["psd"], input_core_dims=[["wavenumber"]], output_core_dims=[["bin"]],
                           dask="parallelized", output_dtypes=[float],
                           dask_gufunc_kwargs={"output_sizes": {"bin": nb}}).rename(bin="wavenumber")
    value.attrs = dict(out["psd"].attrs, binning=f"{per_decade} logarithmic bins per decade")
    coord = ("wavenumber", centre, dict(out["wavenumber"].attrs))
    res = xr.Dataset({"psd": value.assign_coords(wavenumber=coord).transpose(..., "wavenumber")}, attrs=dict(out.attrs))
    res["count"] = xr.DataArray(counts, dims="wavenumber", attrs={"units": "1", "long_name": "periodogram values averaged in the bin"})
    res.attrs["bins_per_decade"] = int(per_decade)
    return res


def psd(profile, *, window: str | None = "hann", dropouts: str = "interpolate", average: bool = True,
        axis: str = "x", bins: int | None = None) -> xr.Dataset:
    """One-sided 1-D PSD ``psd`` [m^3] over ``wavenumber`` q = 2π/λ [1/m] (THEORY.md §2.6).

    Normalisation ∫_0^∞ C dq = σ² (Parseval exact for the windowed heights);
    window and dropout handling as described in :mod:`fricxr.surface.psd`.  Level the profile first to remove a tilt.

    Parameters
    ----------
    profile : xarray.Dataset or DataArray
        ``height`` [m] over ``x`` (and ``line`` or ``y``); NaN = dropout.
    window : str or None
        Window applied along the line ('hann' default, None for none).
    dropouts : {'interpolate', 'mask'}
        Treatment of NaN points (see :mod:`fricxr.surface.psd`).
    average : bool
        Average the scans of one surface (``line``, the other axis of an areal
        scan) with weights U (valid window energy); case dims such as
        ``substrate`` are kept.
    axis : {'x', 'y'}
        Direction of the lines of an areal scan.
    bins : int, optional
        Log-binned output with this many bins per decade (10-20 are usual):
        ``psd`` is the mean of the periodogram values in each bin, at the
        geometric mean of their wavenumbers, and ``count`` says how many there
        were (empty bins are left out).  Default: the raw periodogram.

    Returns
    -------
    xarray.Dataset
        ``psd`` [m^3] over ``wavenumber`` [1/m] (attrs ``psd_dimension = 1``),
        with ``count`` when binned.

    Examples
    --------
    >>> import numpy as np
    >>> from fricxr import schema
    >>> n, dx = 4096, 1e-6
    >>> h = 1e-6 * np.sin(2 * np.pi * 64 * np.arange(n) / n)           # one sine: all power at q = 2 pi 64/(n dx)
    >>> spectrum = fricxr.surface.psd(fricxr.constructors.profile_dataset(h, dx=dx), window=None)
    >>> q_peak = float(spectrum["psd"].idxmax("wavenumber"))
    >>> round(q_peak * n * dx / (2 * np.pi))
    64
    >>> area = float(spectrum["psd"].integrate("wavenumber"))         # Parseval: = h_rms^2
    >>> round(area / 0.5e-12, 3)
    1.0
    """
    height = height_of(profile)
    if axis not in height.dims:
        raise SchemaError(f"psd: axis {axis!r} is not a dimension of height {height.dims}.")
    dx = spacing(height, axis)
    n = height.sizes[axis]
    nq = n // 2
    q = 2 * np.pi * np.arange(1, nq + 1) / (n * dx)
    power, U = xr.apply_ufunc(
        lambda z: psd_sums(z, dx, window, dropouts), height, input_core_dims=[[axis]],
        output_core_dims=[["wavenumber"], ["one"]], dask="parallelized", output_dtypes=[float, float],
        dask_gufunc_kwargs=dask_kwargs(height, wavenumber=nq, one=1))
    U = U.isel(one=0)
    if average:
        rest = pooled_dims(power, axis, "wavenumber")
        value = power.sum(rest) / U.sum(rest)
    else:
        value = power / U.where(U > 0)   # a line without valid points stays NaN
    value = value.rename("psd").assign_coords(
        wavenumber=("wavenumber", q, {"units": "1/m", "long_name": "wavenumber q = 2 pi / wavelength"}))
    out = xr.Dataset({"psd": schema.set_attrs(value, "psd", convention="one-sided, integral over q = variance",
                                              window=str(window), dropouts=dropouts)}).transpose(..., "wavenumber")
    out.attrs.update(sampling_step=dx, window=str(window), dropouts=dropouts, psd_dimension=1)
    note_undefined(out, height)
    out["psd"].attrs["psd_dimension"] = 1
    if bins is not None:
        out = bin_psd(out, bins)
    return schema.add_provenance(out, "surface.psd", parameters={"window": window, "dropouts": dropouts,
                                                                  "average": average, "axis": axis, "bins": bins})


def to_surfacetopography(obj):
    """Convert fricxr's ``hdc`` or ``psd`` to SurfaceTopography's conventions.

    * HDC → ST's "autocorrelation" A(r) = ½⟨(h(x+r) − h(x))²⟩ = C_z/2.
    * PSD → ST's C1D with ⟨h²⟩ = (1/π)∫_0^∞ C1D dq, i.e. π C.

    Accepts the Dataset returned by :func:`fricxr.surface.hdc` or :func:`psd`
    and returns a DataArray named ``acf`` or ``psd_st``.

    Examples
    --------
    >>> import fricxr
    >>> road = fricxr.surface.synthetic_profile(2.3, 2.6, 1e-4, 1e-3, 1e-5, 2**14, 1e-6, seed=0)
    >>> c = fricxr.surface.hdc(road)
    >>> acf = fricxr.surface.to_surfacetopography(c)                  # A(r) = C_z/2
    >>> bool(abs(acf * 2 / c["hdc"] - 1).max() < 1e-12)
    True
    """
    if not isinstance(obj, (xr.Dataset, xr.DataArray)):
        raise SchemaError(f"to_surfacetopography: expected an HDC or PSD Dataset, got {type(obj).__name__}.")
    if "hdc" in obj:
        out = obj["hdc"] / 2.0
        out.attrs = {"units": "m^2", "long_name": "SurfaceTopography autocorrelation (half the HDC)"}
        return out.rename("acf")
    if "psd" in obj:
        out = obj["psd"] * np.pi
        out.attrs = {"units": "m^3", "long_name": "SurfaceTopography 1D PSD (two-sided normalisation)"}
        return out.rename("psd_st")
    raise SchemaError("to_surfacetopography: expected a Dataset with 'hdc' or 'psd'.")


def to_velocity_frame(spectrum, velocity, xi_par) -> xr.DataArray:
    """Velocity-frame spectrum S(ω) [s] of z/ξ∥ from a PSD, THEORY.md §2.6.

    With ω = v q and ∫ S dω = ∫ C dq / ξ∥² (one-sided both),

        S(ω) = C(q = ω/v) / (v ξ∥²).

    Parameters
    ----------
    spectrum : xarray.Dataset
        Output of :func:`psd` (``psd`` over ``wavenumber``).
    velocity : float, DataArray or str
        Sliding velocity v [m/s] (units attrs and strings such as ``"1 mm/s"`` converted).
    xi_par : float, DataArray or str
        Lateral cut-off ξ∥ [m] used to make heights dimensionless (units converted).

    Returns
    -------
    xarray.DataArray
        ``velocity_spectrum`` [s] over ``omega`` [rad/s].

    Examples
    --------
    >>> import numpy as np
    >>> from fricxr import schema
    >>> h = 1e-6 * np.random.default_rng(0).standard_normal(2048)
    >>> spectrum = fricxr.surface.psd(fricxr.constructors.profile_dataset(h, dx=1e-6), window=None)
    >>> s = fricxr.surface.to_velocity_frame(spectrum, 0.01, 1e-3)   # v = 1 cm/s, xi_par = 1 mm
    >>> ratio = float(s.integrate("omega")) / float(spectrum["psd"].integrate("wavenumber") / 1e-3**2)
    >>> round(ratio, 6)                                              # same variance in both frames
    1.0
    """
    v = schema.check_parameter("velocity", velocity, what="to_velocity_frame", scalar=True)   # units converted
    xi = schema.check_parameter("xi_par", xi_par, what="to_velocity_frame", scalar=True)
    c = spectrum["psd"]
    omega = c["wavenumber"].values * v
    out = (c / (v * xi * xi)).rename({"wavenumber": "omega"}).assign_coords(
        omega=("omega", omega, {"units": "rad/s", "long_name": "angular frequency"}))
    out.name = "velocity_spectrum"
    out.attrs = {"units": "s", "long_name": "velocity-frame spectrum of z/xi_par per rad/s (THEORY.md §2.6)",
                 "velocity": v, "xi_par": xi}
    return out


__all__ = ["psd", "psd_sums", "fill_gaps", "psd_kernel", "to_surfacetopography", "to_velocity_frame", "bin_psd", "log_bin"]
