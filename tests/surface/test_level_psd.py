"""Levelling (THEORY.md §2.1), rms values, PSD normalisation and converters (§2.6)."""

import numpy as np
import pytest
import xarray as xr
from scipy import integrate

from fricxr import constructors, schema
from fricxr.surface import level, psd, rms_height, rms_slope, to_surfacetopography, to_velocity_frame
from fricxr.surface.bifractal import spectrum_velocity_frame
from fricxr.surface.synthetic import designed_psd




def test_level_lines_zero_mean_and_slope():
    rng = np.random.default_rng(0)
    x = np.arange(500) * 1e-5
    z = rng.standard_normal((3, 500)) * 1e-6 + 2e-3 + np.array([[1e-2], [-3e-2], [0.0]]) * x
    z[1, rng.random(500) < 0.2] = np.nan
    p = constructors.profile_dataset(z, x)
    out = level(p)
    for row in out["height"].values:
        ok = np.isfinite(row)
        assert abs(row[ok].mean()) < 1e-18
        assert abs(np.polyfit(x[ok], row[ok], 1)[0]) < 1e-15
    assert np.array_equal(np.isnan(out["height"].values), np.isnan(z))
    assert np.isfinite(p["height"].values[0]).all() and p["height"].values[0, 0] == z[0, 0]  # input untouched


def test_level_plane_and_dask():
    rng = np.random.default_rng(1)
    x, y = np.arange(40) * 1e-6, np.arange(30) * 1e-6
    X, Y = np.meshgrid(x, y)
    z = 1e-3 + 0.02 * X - 0.05 * Y + rng.standard_normal(X.shape) * 1e-7
    out = level(constructors.areal_profile_dataset(z, x, y))["height"].values
    A = np.column_stack([np.ones(z.size), X.ravel(), Y.ravel()])
    coef = np.linalg.lstsq(A, out.ravel(), rcond=None)[0]
    assert np.all(np.abs(coef) < 1e-13)   # removed slopes were 0.02 and 0.05
    pytest.importorskip("dask")
    lines = constructors.profile_dataset(rng.standard_normal((4, 100)) + np.arange(100) * 0.1, dx=1e-6)
    xr.testing.assert_allclose(level(lines.chunk(line=1)).compute(), level(lines))


def test_dektak_rms_against_surfacetopography(dektak_profile):
    p = dektak_profile   # not levelled: the reference values are for the raw, tilted scan
    assert float(rms_height(p)) == pytest.approx(4.763596e-6, rel=1e-5)
    assert float(rms_slope(p)) == pytest.approx(0.015448, rel=1e-4)


def test_psd_parseval_and_dropouts():
    rng = np.random.default_rng(2)
    z = np.cumsum(rng.standard_normal(4096)) * 1e-6
    z -= z.mean()
    p = constructors.profile_dataset(z, dx=1e-6)
    c = psd(p, window=None)
    dq = float(c["wavenumber"][1] - c["wavenumber"][0])
    assert float(c["psd"].sum()) * dq == pytest.approx(z.var(), rel=1e-12)
    zn = z.copy()
    zn[rng.random(z.size) < 0.08] = np.nan
    cn = psd(constructors.profile_dataset(zn, dx=1e-6), window=None)   # gaps bridged: Parseval of the bridged line
    from fricxr.surface.psd import fill_gaps
    assert float(cn["psd"].sum()) * dq == pytest.approx(np.var(fill_gaps(zn)), rel=1e-12)


@pytest.mark.parametrize(("dropouts", "tol"), [("interpolate", 0.12), ("mask", 0.22)])
def test_psd_recovers_designed_spectrum_with_dropouts(dropouts, tol):
    from fricxr.surface.synthetic import _calibrated, synthetic_profile
    args = (2.37, 2.14, 310e-6, 2490e-6, 93e-6)
    p = synthetic_profile(*args, 2**17, 2e-6, seed=3, lines=8)
    z = p["height"].values.copy()
    z[np.random.default_rng(0).random(z.shape) < 0.08] = np.nan
    qp, theta, _ = _calibrated(*args, 2**17, 2e-6)
    c = psd(p.copy(data={"height": z}), dropouts=dropouts)
    q = c["wavenumber"].values
    ratio = c["psd"].values / designed_psd(q, qp, theta)
    edges = np.logspace(np.log10(2 * np.pi / 5e-3), np.log10(np.pi / 2e-6), 12)
    idx = np.digitize(q, edges)
    means = np.array([ratio[idx == i].mean() for i in range(1, 12)])
    assert np.all(np.abs(means - 1) < tol), means


def test_psd_recovers_designed_spectrum():
    from fricxr.surface.synthetic import _calibrated, synthetic_profile
    args = (2.37, 2.14, 310e-6, 2490e-6, 93e-6)
    p = synthetic_profile(*args, 2**17, 2e-6, seed=3, lines=8)
    qp, theta, _ = _calibrated(*args, 2**17, 2e-6)
    c = psd(p)
    q = c["wavenumber"].values
    sel = (q > 2 * np.pi / 2e-3) & (q < 2 * np.pi / 20e-6)
    ratio = c["psd"].values[sel] / designed_psd(q[sel], qp, theta)
    # averaged over log-q bins the estimate is unbiased to a few per cent
    edges = np.logspace(np.log10(q[sel][0]), np.log10(q[sel][-1]), 8)
    idx = np.digitize(q[sel], edges)
    means = [ratio[idx == i].mean() for i in range(1, 8) if np.any(idx == i)]
    assert np.allclose(means, 1.0, atol=0.12)


def test_converters():
    q = np.logspace(2, 6, 400)
    C = designed_psd(q, np.array([1e2, 1e6]), np.log([1e-10, 1e-22]))
    ds = xr.Dataset({"psd": ("wavenumber", C, {"units": "m^3"})}, coords={"wavenumber": q})
    st = to_surfacetopography(ds)
    assert np.allclose(st.values, np.pi * C)
    h = xr.Dataset({"hdc": ("lag", [2.0, 4.0], {"units": "m^2"})}, coords={"lag": [1e-6, 2e-6]})
    assert np.allclose(to_surfacetopography(h).values, [1.0, 2.0])
    S = to_velocity_frame(ds, velocity=1e-3, xi_par=2e-3)
    assert S.attrs["units"] == "s" and S.dims == ("omega",)
    # the two integrals agree: ∫ S dω = ∫ C dq / ξ∥²
    assert integrate.trapezoid(S.values, S["omega"].values) == pytest.approx(
        integrate.trapezoid(C, q) / 4e-6, rel=1e-12)


def test_velocity_frame_of_model_psd_is_eq5():
    # THEORY.md §2.6, Eq. (5) in q: C(q) = v ξ∥² S(vq); back-converting reproduces S (monofractal)
    v, xi_par, xi_perp, D = 1e-3, 2.49e-3, 310e-6, 2.37
    q = np.logspace(np.log10(2 * np.pi / xi_par) + 0.01, 6, 50)
    S_model = spectrum_velocity_frame(v * q, D, D, xi_perp, xi_par, 1e-6, v)
    C = v * xi_par**2 * S_model
    S = to_velocity_frame(xr.Dataset({"psd": ("wavenumber", C)}, coords={"wavenumber": q}), v, xi_par)
    assert np.allclose(S.values, S_model, rtol=1e-13)


def test_empty_line_in_a_stack_stays_nan():
    from fricxr.errors import DataQualityWarning
    rng = np.random.default_rng(5)
    z = np.cumsum(rng.standard_normal((3, 256)), axis=1) * 1e-6
    z[1] = np.nan
    p = constructors.profile_dataset(z, dx=1e-6)
    with pytest.warns(DataQualityWarning, match="fewer than two"):
        lv = level(p)
    assert np.isnan(lv["height"].values[1]).all() and np.isfinite(lv["height"].values[[0, 2]]).all()
    per_line = psd(lv, average=False)["psd"].values
    assert np.isnan(per_line[1]).all() and np.isfinite(per_line[[0, 2]]).all()
    pooled = psd(lv)["psd"].values
    assert np.isfinite(pooled).all()
