"""Isotropic areal PSD computed directly from a topography map, THEORY.md §16.1a.

Estimator (the route of contact.engineering / SurfaceTopography's
``power_spectrum_from_area``, in fricxr's normalisation): the heights of a
map over (y, x), minus the mean of the defined pixels, are multiplied by a
rotationally symmetric Hann window

    w(r) = [1 + cos(π r / r_max)] / 2   for r < r_max = min(L_x, L_y)/2, else 0,

(r the distance from the grid point (n_x//2, n_y//2)), transformed by a 2-D FFT,

    C(q) = Δx Δy / ((2π)² U) · |Σ_ij w_ij z_ij e^{-i q·r_ij}|²,    U = Σ_ij m_ij w_ij²,

and averaged over the wavevectors whose modulus |q| falls in each
logarithmic bin (``bins`` per decade, aligned to decades) from 2π/min(L_x, L_y)
(the longest wavelength the window spans; on a non-square map the |q| below it
lie along the long axis only, inside the window's leakage, and would be biased
several-fold) up to the Nyquist wavenumber of the coarser axis, π/max(Δx, Δy).  With this U Parseval holds
for the windowed heights, Σ_q C Δq_x Δq_y = Σ (w z)²/U, so the result obeys
fricxr's areal convention ⟨h²⟩ = 2π ∫ q C(q) dq; SurfaceTopography's areal
PSD is (2π)² times it.

Undefined pixels (NaN, m_ij = 0) are set to the mean of the defined pixels
(they then carry no power) and left out of U; their number is
``attrs["undefined_count"]``.  This is a masked estimate: the mask's own
spectrum spreads a little power across q, negligible for scattered dropouts
of a few per cent (a DataQualityWarning is given above 5 %).
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, SchemaError
from ._common import height_of, spacing, undefined_count
from .psd import log_bin
from .psd_convert import psd_dataset

#: undefined-pixel fraction above which the areal PSD warns (mask leakage)
UNDEFINED_WARN_FRACTION = 0.05


def radial_hann(ny, nx, dy, dx):
    """Rotationally symmetric Hann window (ny, nx) of radius min(L_x, L_y)/2 (module docstring)."""
    y = (np.arange(ny) - ny // 2) * dy
    x = (np.arange(nx) - nx // 2) * dx
    r = np.hypot(y[:, None], x[None, :])
    r_max = min(nx * dx, ny * dy) / 2.0
    return np.where(r < r_max, 0.5 * (1.0 + np.cos(np.pi * r / r_max)), 0.0)


def _window(name, ny, nx, dy, dx):
    if name is None or name == "none":
        return np.ones((ny, nx))
    if name in ("hann", "hanning"):
        return radial_hann(ny, nx, dy, dx)
    raise SchemaError(f"areal_psd: window={name!r}; use 'hann' (radial, default) or None.")


def wavevector_bins(ny, nx, dy, dx, per_decade):
    """Bins of the half-plane wavevectors of ``numpy.fft.rfft2`` (module docstring).

    Returns (bin index per wavevector, -1 outside 0 < |q| <= q_Nyquist; multiplicity 1 or 2 —
    a half-plane column stands for its mirror too; number of bins; centres [1/m]; wavevectors
    of the full plane per bin).
    """
    qy = 2 * np.pi * np.fft.fftfreq(ny, dy)
    qx = 2 * np.pi * np.fft.rfftfreq(nx, dx)
    qabs = np.hypot(qy[:, None], qx[None, :])
    mult = np.full(qabs.shape, 2.0)
    mult[:, 0] = 1.0
    if nx % 2 == 0:
        mult[:, -1] = 1.0          # the Nyquist column is its own mirror
    # from the longest wavelength the window resolves (its diameter, the shorter side) to the coarser Nyquist:
    # on a non-square map the |q| below 2 pi / L_short come from the long axis alone, inside the window's
    # leakage (biased several-fold), so they are left out
    q_low = 2 * np.pi / min(nx * dx, ny * dy)
    keep = (qabs >= q_low * (1 - 1e-9)) & (qabs <= np.pi / max(dx, dy) * (1 + 1e-12))
    idx = np.full(qabs.shape, -1, np.int64)
    sel, nb, _, _ = log_bin(qabs[keep], per_decade)
    idx[keep] = sel
    w = mult[keep]
    counts = np.bincount(sel, weights=w, minlength=nb)
    centre = np.exp(np.bincount(sel, weights=w * np.log(qabs[keep]), minlength=nb) / counts)
    return idx, mult, nb, centre, counts


def areal_psd_arrays(z, dx, dy, bins, window="hann"):
    """Radially averaged areal PSD [m^4] of one map ``z`` (ny, nx) on ``bins`` (:func:`wavevector_bins`)."""
    idx, mult, nb, _, counts = bins
    z = np.asarray(z, dtype=float)
    ny, nx = z.shape
    m = np.isfinite(z)
    if not m.any():
        return np.full(nb, np.nan)
    w = _window(window, ny, nx, dy, dx)
    g = np.where(m, (z - z[m].mean()) * w, 0.0)
    U = float((w * w * m).sum())
    if not U > 0:   # every defined pixel lies where the window is zero (a map mostly NaN)
        raise SchemaError("areal_psd: no defined (non-NaN) pixel lies inside the window (the central disk of "
                          "diameter min(L_x, L_y)); crop the map to its measured region, or use window=None.")
    power = dx * dy / ((2 * np.pi) ** 2 * U) * np.abs(np.fft.rfft2(g)) ** 2
    keep = idx >= 0
    return np.bincount(idx[keep], weights=(power * mult)[keep], minlength=nb) / counts


def areal_psd(profile, *, window: str | None = "hann", bins: int = 10) -> xr.Dataset:
    """Isotropic areal PSD ``psd`` [m^4] of a map by 2-D FFT, radially averaged (THEORY.md §16.1a).

    The direct route beside :func:`fricxr.surface.psd_2d` (line PSD + Abel
    inversion); both give ``psd_dimension = 2`` with ⟨h²⟩ = 2π ∫ q C dq.
    Level the map first (:func:`fricxr.surface.level`): a tilt leaks into
    every wavenumber.

    Parameters
    ----------
    profile : xarray.Dataset or DataArray
        ``height`` over (``y``, ``x``) [m; other length units converted]; NaN
        pixels are undefined (module docstring); other dims (``substrate``)
        are kept.
    window : {'hann', None}
        Radial Hann window (default) or none (periodic maps only).
    bins : int
        Logarithmic bins per decade of |q|.

    Returns
    -------
    xarray.Dataset
        ``psd`` [m^4] and ``count`` (wavevectors per bin) over ``wavenumber``
        [1/m] (geometric mean of |q| in each bin); attrs ``psd_dimension = 2``,
        ``estimator``, ``window``, ``sampling_step``, ``undefined_count``.

    Examples
    --------
    >>> import numpy as np
    >>> from fricxr import schema
    >>> from fricxr.surface import areal_psd, synthetic_map
    >>> m = synthetic_map(128, 1e-6, hurst=0.8, rms_height=1e-6, seed=1)
    >>> c = areal_psd(m)
    >>> q = c.wavenumber.values
    >>> var = 2 * np.pi * np.trapezoid(q * c.psd.values, q)   # close to the variance
    >>> c.attrs["psd_dimension"], bool(0.5 < var / float(m.height.var()) < 1.5)
    (2, True)
    """
    height = height_of(profile)
    if not {"x", "y"} <= set(height.dims):
        raise SchemaError(f"areal_psd: needs a map over (y, x); height has dims {height.dims}. "
                          "For a line profile use fricxr.surface.psd and psd_2d (Abel route).")
    if not (isinstance(bins, (int, np.integer)) and not isinstance(bins, bool) and bins > 0):
        raise SchemaError(f"areal_psd: bins={bins!r}; give the number of logarithmic bins per decade (e.g. 10).")
    dx, dy = spacing(height, "x"), spacing(height, "y")
    ny, nx = height.sizes["y"], height.sizes["x"]
    _window(window, 1, 1, 1.0, 1.0)   # validate the name before any work
    grid = wavevector_bins(ny, nx, dy, dx, int(bins))
    _, _, nb, centre, counts = grid
    value = xr.apply_ufunc(lambda z: areal_psd_arrays(z, dx, dy, grid, window), height,
                           input_core_dims=[["y", "x"]], output_core_dims=[["wavenumber"]], vectorize=True,
                           dask="parallelized", output_dtypes=[float],
                           dask_gufunc_kwargs={"output_sizes": {"wavenumber": nb}, "allow_rechunk": True})
    value = value.assign_coords(wavenumber=("wavenumber", centre))
    undefined = undefined_count(height)       # None for a lazy (dask) map: not computed here
    if undefined is not None and undefined / height.size > UNDEFINED_WARN_FRACTION:
        fraction = undefined / height.size
        warnings.warn(f"areal_psd: {100 * fraction:.1f} % of the pixels are undefined (NaN); they are set to the "
                      "mean of the defined pixels, and the mask's spectrum spreads some power over all "
                      "wavenumbers. Crop the map to a well-measured region if you can.",
                      DataQualityWarning, stacklevel=2)
    out = psd_dataset(value.transpose(..., "wavenumber"), 2, step="surface.areal_psd",
                      parameters={"window": window, "bins": int(bins)},
                      estimator="2-D FFT, radially averaged in logarithmic bins", window=str(window),
                      sampling_step=max(dx, dy), bins_per_decade=int(bins),
                      dropouts="undefined pixels set to the mean of the defined pixels, left out of U",
                      **({} if undefined is None else {"undefined_count": undefined}))
    out["count"] = xr.DataArray(counts, dims="wavenumber",
                                attrs={"units": "1", "long_name": "wavevectors averaged in the bin"})
    return out


def synthetic_map(n, dx, *, hurst=0.8, rms_height=1e-6, rolloff=4.0, seed=None) -> xr.Dataset:
    """A periodic, isotropic self-affine map (n × n, step ``dx`` [m]) with a known areal PSD.

    C(q) ∝ q^{-2(1+H)} between the roll-off q0 = ``rolloff`` · 2π/L and the
    Nyquist wavenumber π/dx (flat below q0, zero above), scaled so that the
    expected rms height is ``rms_height`` [m]; Fourier filtering of complex
    Gaussian noise.  The expected areal PSD is
    ``true_psd_amplitude · min(1, (q/q0)^{-2(1+H)})`` [m^4] (fricxr's
    convention, THEORY.md §16.1); H, q0 and the amplitude are in attrs
    ``true_hurst``, ``true_q0``, ``true_psd_amplitude``.

    Examples
    --------
    >>> from fricxr.surface import synthetic_map
    >>> m = synthetic_map(64, 1e-6, seed=0)
    >>> m.height.dims, bool(0.7e-6 < float(m.height.std()) < 1.3e-6)
    (('y', 'x'), True)
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise SchemaError(f"synthetic_map: n={n!r}; give the number of pixels per side as a whole number (>= 16).")
    n = int(n)
    if n < 16:
        raise SchemaError(f"synthetic_map: n = {n}; at least 16 points per side are needed.")
    L = n * dx
    q = 2 * np.pi * np.fft.fftfreq(n, dx)
    qabs = np.hypot(q[:, None], q[None, :])
    q0 = rolloff * 2 * np.pi / L
    shape = np.where(qabs < q0, 1.0, (np.maximum(qabs, q0) / q0) ** (-2.0 * (1.0 + hurst)))
    shape[(qabs == 0) | (qabs > np.pi / dx)] = 0.0
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))
    dq = 2 * np.pi / L
    amplitude = rms_height ** 2 / (shape.sum() * dq * dq)   # C(q) = amplitude * shape: Σ C Δq² = rms²
    # E|noise|² = 2 and the real part keeps half: E z² = Σ amplitude·shape·dq² = rms² per pixel
    z = np.fft.ifft2(noise * np.sqrt(amplitude * shape) * dq * n * n).real
    coords = {"x": ("x", np.arange(n) * dx, {"units": "m"}), "y": ("y", np.arange(n) * dx, {"units": "m"})}
    ds = xr.Dataset({"height": (("y", "x"), z, {"units": "m"})}, coords=coords,
                    attrs={"true_hurst": float(hurst), "true_q0": float(q0), "true_psd_amplitude": float(amplitude),
                           "periodic": 1})
    ds = schema.annotate(ds)
    return schema.add_provenance(ds, "surface.synthetic_map",
                                 parameters={"n": n, "dx": float(dx), "hurst": float(hurst),
                                             "rms_height": float(rms_height), "rolloff": float(rolloff),
                                             "seed": seed if isinstance(seed, (int, type(None))) else repr(seed)})


__all__ = ["areal_psd", "areal_psd_arrays", "radial_hann", "wavevector_bins", "synthetic_map"]
