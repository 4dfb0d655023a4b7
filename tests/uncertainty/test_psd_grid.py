"""Persson's PSD preparation over many spectra at once equals the per-spectrum route (to 1e-12)."""

import numpy as np
import xarray as xr

from fricxr.friction.contact import psd as P


def _spectra(n=40, seed=0):
    rng = np.random.default_rng(seed)
    q = np.logspace(2, 6, 45)
    slope = -3.6 + 0.3 * rng.standard_normal((n, 1))
    C = 1e-20 * (q / 1e2) ** slope * np.exp(0.2 * rng.standard_normal((n, q.size)))
    return q, C


def test_vectorised_grid_equals_the_per_spectrum_loop():
    q, C = _spectra()
    C[3, 10] = np.nan          # incomplete spectra take the one-by-one route inside the same call
    C[7, -1] = 0.0
    c = xr.DataArray(C.reshape(4, 10, -1), dims=("draw", "line", "wavenumber"), coords={"wavenumber": q})
    # nodes below, on and between the PSD's wavenumbers and beyond its last (the power-law tail)
    lq = np.unique(np.r_[np.log(30.0), np.log(q), np.linspace(np.log(1e2), np.log(3e7), 257)])
    grid, ext = P.psd_on_grid(c, lq)
    assert grid.dims == ("draw", "line", "qnode") and ext.dims == ("draw", "line")
    for i in range(C.shape[0]):
        one, e = P._grid_one(q, C[i], lq)
        np.testing.assert_allclose(grid.values.reshape(-1, lq.size)[i], one, rtol=1e-12, atol=0)
        assert ext.values.ravel()[i] == e


def test_tail_slope_is_the_surface_modules_fit():
    """The array-wise tail slope is tail_slope's polyfit: a pure power law continues exactly."""
    from fricxr.surface.psd_convert import tail_slope

    q, C = _spectra(5, seed=2)
    lq = np.array([np.log(q[-1]) + 1.0])
    grid, _ = P._grid_all(q, C, lq)
    for i in range(5):
        expected = np.exp(np.log(C[i, -1]) + tail_slope(q, C[i]) * 1.0 + 4.0 * lq[0])
        np.testing.assert_allclose(grid[i, 0], expected, rtol=1e-12)
