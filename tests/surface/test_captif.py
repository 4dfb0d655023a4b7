"""Real road profiles (CAPTIF SLP, ../shared/datasets/external/captif-slp-road-profiles).

Plates trimmed by the reader (captif-slp rule: 30 mm threshold, 2 mm buffer),
dropouts kept as NaN, each line levelled; 37.5 µm sampling, ~48 230 points.
"""

import numpy as np
import pytest

import fricxr.surface as S
from fricxr.surface.hdc import hdc_bruteforce

pytestmark = pytest.mark.external


@pytest.fixture(scope="module")
def levelled(captif_profiles):
    return {k: S.level(p) for k, p in captif_profiles.items()}


def test_trim_and_dropouts(captif_profiles):
    starts = {"0": 62.32e-3, "1": 70.38e-3, "10": 61.907e-3}   # SOURCE.md (station 0: captif-slp's test)
    for k, p in captif_profiles.items():
        z = p["height"].values
        assert np.nanmax(z) < 30e-3
        assert 0.04 < np.isnan(z).mean() < 0.08                   # 4.8 / 6.1 / 7.0 % (SOURCE.md)
        assert float(p["x"][0]) >= starts[k] - 1e-9


def test_hdc_exact_on_real_dropouts(levelled):
    p = levelled["0"]
    h = S.hdc(p)
    z = p["height"].values
    k = np.rint(h["lag"].values / h.attrs["sampling_step"]).astype(int)
    sel = [0, 1, 10, 30, len(k) - 1]
    ref, cnt = hdc_bruteforce(z, k[sel])
    assert np.array_equal(h["pair_count"].values[sel], cnt)
    assert np.allclose(h["hdc"].values[sel], ref, rtol=1e-14, atol=0)   # exact sums (achieved ~1e-16)


#: fitted descriptors of the three stations (deterministic fits; checked to 0.01 in D, 5 % in lengths)
CAPTIF_FITS = {
    "0": dict(mono_D1=2.3212, mono_xi_par=6.669e-3, bi_D2=2.3078, bi_lambda2=4.907e-3),
    "1": dict(mono_D1=2.3891, mono_xi_par=6.155e-3, bi_D2=2.3823, bi_lambda2=3.812e-3),
    "10": dict(mono_D1=2.3797, mono_xi_par=6.071e-3, bi_D2=2.3753, bi_lambda2=5.015e-3),
}


@pytest.mark.filterwarnings("ignore::fricxr.errors.FitWarning")
def test_descriptors(levelled):
    for key, p in levelled.items():
        want = CAPTIF_FITS[key]
        h = S.hdc(p)
        sigma = float(p["height"].std())
        # the HDC saturates near 2 σ² (THEORY.md §2.2, A3)
        assert float(h["hdc"][-10:].mean()) == pytest.approx(2 * sigma**2, rel=0.25)
        mono = S.fit_monofractal(h, lag_max="all")   # the values above: every lag to L/4
        assert float(mono["D1"]) == pytest.approx(want["mono_D1"], abs=0.01)
        assert float(mono["xi_par"]) == pytest.approx(want["mono_xi_par"], rel=0.05)
        assert float(mono["xi_perp"]) / np.sqrt(2) == pytest.approx(sigma, rel=0.25)
        assert int(mono["roughness_flag"]) == 0
        bi = S.fit_bifractal(h, lag_max="all")
        assert float(bi["D2"]) == pytest.approx(want["bi_D2"], abs=0.01)      # the rising (microscopic) range
        assert float(bi["lambda2"]) == pytest.approx(want["bi_lambda2"], rel=0.05)
        assert bi.attrs["redchi"] < 2e-3
        c = S.psd(p)
        q = c["wavenumber"].values
        sel = (q > 2 * np.pi / 2e-3) & (q < 2 * np.pi / 0.3e-3)
        beta = -np.polyfit(np.log(q[sel]), np.log(c["psd"].values[sel]), 1)[0]
        assert beta == pytest.approx(7 - 2 * float(bi["D2"]), abs=0.5)


@pytest.mark.filterwarnings("ignore::fricxr.errors.FitWarning")
def test_automatic_lag_window(levelled):
    """The default window ends near the first plateau (8.8-13.8 mm here), so the bifractal fit is
    determined (all lags: station 0 puts xi_par at 0.52 m with a 'poorly determined' flag)."""
    for key, p in levelled.items():
        h = S.hdc(p)
        bi = S.fit_bifractal(h)
        assert bi.attrs["lag_window"].startswith("auto: plateau from")
        assert 0.02 < bi.attrs["fit_lag_max"] < 0.06
        assert int(bi["roughness_flag"]) == 0
        assert 5e-3 < float(bi["xi_par"]) < 2e-2
        assert float(bi["D2"]) == pytest.approx(CAPTIF_FITS[key]["bi_D2"], abs=0.01)
        mono = S.fit_monofractal(h)
        assert float(mono["xi_par"]) == pytest.approx(CAPTIF_FITS[key]["mono_xi_par"], rel=0.15)


def test_hdc_twice_surfacetopography_acf(levelled):
    st = pytest.importorskip("SurfaceTopography")   # runs in the benchmark venv
    p = levelled["0"]
    z = p["height"].values
    dx = S.hdc(p).attrs["sampling_step"]
    t = st.UniformLineScan(np.ma.masked_invalid(z), z.size * dx, periodic=False)
    r, acf = t.autocorrelation_from_profile(resampling_method=None, reliable=False)
    h = S.hdc(p, lags=r[1:2000])
    assert np.allclose(h["hdc"].values, 2 * np.asarray(acf[1:2000]), rtol=1e-6)


def test_flat_meso_range_is_flagged(levelled):
    from fricxr.errors import FitWarning
    # station 0 over every lag to L/4: above λ2 ≈ 5 mm the HDC barely rises (D1 ≈ 2.93) up to the
    # megatexture, so ξ∥ and ξ⊥ of the three-regime model are not determined; the fit says so
    # (the default window stops after the plateau at ~14 mm: test_automatic_lag_window)
    with pytest.warns(FitWarning, match="poorly determined"):
        fit = S.fit_bifractal(S.hdc(levelled["0"]), lag_max="all")
    assert float(fit["D1"]) > 2.85
    assert bool(fit["flag_poorly_determined"]) and int(fit["roughness_flag"]) == S.fit.ROUGHNESS_FIT_FLAGS.bit("poorly_determined")
