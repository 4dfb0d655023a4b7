"""Areal PSD of a map by 2-D FFT (THEORY.md §16.1a) against closed forms, the line PSD + Abel
route, SurfaceTopography's power_spectrum_from_area, and through Persson's theory."""

import warnings

import numpy as np
import pytest

import fricxr
import fricxr.surface as S
from fricxr.errors import DataQualityWarning, SchemaError

SEEDS = range(16)
N, DX = 256, 1e-6


@pytest.fixture(scope="module")
def maps():
    return {H: [S.synthetic_map(N, DX, hurst=H, seed=s) for s in SEEDS] for H in (0.8, 0.3)}


def _band(q, m):
    """Wavenumbers both routes resolve: above 3 q0 (roll-off) and below 0.75 of Nyquist."""
    return (q > 3 * m.attrs["true_q0"]) & (q < 0.75 * np.pi / DX)


def test_parseval_on_a_band_limited_periodic_map(maps):
    m = maps[0.8][0]               # no power beyond the Nyquist circle, periodic: no window needed
    c = S.areal_psd(m, window=None)
    dq = 2 * np.pi / (N * DX)
    total = float(np.sum(c["psd"].values * c["count"].values) * dq * dq)
    assert total == pytest.approx(float(m["height"].var()), rel=1e-10)


@pytest.mark.parametrize("hurst", [0.8, 0.3])
def test_areal_psd_recovers_the_generating_spectrum(maps, hurst):
    runs = [S.areal_psd(m) for m in maps[hurst]]
    q = runs[0]["wavenumber"].values
    mean = np.mean([r["psd"].values for r in runs], axis=0)
    m = maps[hurst][0]
    exact = m.attrs["true_psd_amplitude"] * np.minimum(1.0, (q / m.attrs["true_q0"]) ** (-2 * (1 + hurst)))
    band = _band(q, m)
    assert band.sum() >= 8
    np.testing.assert_allclose(mean[band], exact[band], rtol=0.10)    # measured: within 9 %


@pytest.mark.parametrize("hurst", [0.8, 0.3])
def test_areal_and_abel_routes_agree(maps, hurst):
    areal, abel = [], []
    for m in maps[hurst]:
        a = S.areal_psd(m)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DataQualityWarning)   # Abel: no power at the last bin
            b = S.psd_2d(S.psd(m, bins=10))
        q, qb = a["wavenumber"].values, b["wavenumber"].values
        areal.append(a["psd"].values)
        abel.append(np.exp(np.interp(np.log(q), np.log(qb), np.log(np.maximum(b["psd"].values, 1e-300)))))
    ratio = np.mean(areal, axis=0) / np.mean(abel, axis=0)
    band = _band(q, maps[hurst][0])
    assert np.all(np.abs(ratio[band] - 1) < 0.10), ratio[band]        # measured: within 8 %


def test_against_surfacetopography(maps):
    st = pytest.importorskip("SurfaceTopography")
    m = maps[0.8][0]
    z = m["height"].values
    topo = st.Topography(z.T, (N * DX, N * DX), periodic=False, unit="m")
    qs, cs = topo.power_spectrum_from_area(window="hann", nb_points_per_decade=10)
    qs, cs = np.ma.filled(qs, np.nan), np.ma.filled(cs, np.nan)
    ok = np.isfinite(cs) & (cs > 0)
    c = S.areal_psd(m)
    q = c["wavenumber"].values
    theirs = np.exp(np.interp(np.log(q), np.log(qs[ok]), np.log(cs[ok]))) / (2 * np.pi) ** 2   # their (2π)² convention
    band = _band(q, m)
    np.testing.assert_allclose(c["psd"].values[band], theirs[band], rtol=0.08)   # measured 5.7 %: other bin edges


def test_persson_on_a_map_is_persson_on_its_areal_psd():
    compound = fricxr.dma.synthetic_compound(300.0, 0.45, 1e6, per_decade=10)
    m = S.synthetic_map(128, 2e-6, hurst=0.8, rms_height=2e-6, seed=5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a = fricxr.friction.persson(compound, m, [1e-3], 0.3e6, temperature=20.0)
        b = fricxr.friction.persson(compound, S.areal_psd(S.level(m), bins=10), [1e-3], 0.3e6, temperature=20.0)
    assert "areal PSD by 2-D FFT" in a.attrs["psd"]
    np.testing.assert_allclose(a["mu_visc"].values, b["mu_visc"].values, rtol=1e-12)
    assert float(a["mu_visc"].values.ravel()[0]) > 0


def test_dik_descriptors_from_a_map():
    """The DIK surface inputs of a map: HDC (rows along x), bifractal fit, summits and s."""
    m = S.level(S.synthetic_map(192, 1e-6, hurst=0.7, rms_height=1e-6, seed=2))
    h = S.hdc(m)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mono = S.fit_monofractal(h)
        s = S.fit_s_parameter(m)
    # a self-affine map with H = 0.7 between q0 and Nyquist: D1 = 3 - H (HDC slope 2H)
    assert float(mono["D1"]) == pytest.approx(2.3, abs=0.1)
    assert 0.5 < float(s["s"]) < 3.0
    from fricxr.pipeline.stages import surface_stage

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        stage = surface_stage(m)                     # the pipeline's surface stage on a map
    assert float(stage["descriptors"]["s"]) == pytest.approx(float(s["s"]), rel=1e-12)
    assert stage["descriptors"].attrs["sampling_step"] == pytest.approx(1e-6)
    assert m.fricxr.areal_psd()["psd"].attrs["psd_dimension"] == 2   # the accessor forwards it


def test_bad_inputs():
    m = S.synthetic_map(32, 1e-6, seed=0)
    with pytest.raises(SchemaError, match="needs a map"):
        S.areal_psd(m.isel(y=0))
    with pytest.raises(SchemaError, match="window="):
        S.areal_psd(m, window="kaiser")
    with pytest.raises(SchemaError, match="bins="):
        S.areal_psd(m, bins=0)
    holes = m.copy()
    holes["height"] = m["height"].where(np.random.default_rng(0).uniform(size=m["height"].shape) > 0.1)
    with pytest.warns(DataQualityWarning, match="undefined"):
        out = S.areal_psd(holes)
    assert out.attrs["undefined_count"] == int(np.isnan(holes["height"].values).sum())
