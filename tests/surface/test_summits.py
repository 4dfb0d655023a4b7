"""Height and summit distributions, the s-map of THEORY.md §2.7, Eq. (7)."""

import numpy as np
import pytest
from scipy import stats

from fricxr import constructors, schema
from fricxr.errors import SchemaError
from fricxr.surface import fit_s_parameter, height_distribution, summit_height_distribution, summits
from fricxr.surface.summits import fit_s_arrays, histogram_density, s_transform_density, summit_mask


def test_summit_mask_strict_and_nan():
    z = np.array([0, 1, 0, 2, 2, 0, 3, np.nan, 1, 5, 1.0])
    m = summit_mask(z)
    assert np.flatnonzero(m).tolist() == [1, 9]   # plateau (2, 2) and the NaN neighbour are no summits


def test_s_map_closed_form_gaussian():
    # φ Gaussian (σ), z_max = 0: φ_s is Gaussian with σ/s and integrates to 1 (THEORY.md §2.7)
    z = np.linspace(-8, 8, 4001)
    phi = stats.norm.pdf(z)
    for s in (1.0, 1.25, 2.0):
        ps = s_transform_density(z, z, phi, s, 0.0)
        assert np.allclose(ps, stats.norm.pdf(z, scale=1 / s), atol=1e-6)
        assert np.trapezoid(ps, z) == pytest.approx(1.0, abs=1e-6)


def test_fit_s_arrays_recovers_known_s():
    rng = np.random.default_rng(0)
    heights = rng.standard_normal(400000) * 200e-6
    summit_h = 50e-6 + (rng.standard_normal(40000) * 200e-6) / 1.25   # Eq. 7 with z_max = 50 µm
    heights += 50e-6
    edges = np.linspace(-1e-3, 1.1e-3, 121)
    z = 0.5 * (edges[1:] + edges[:-1])
    res = fit_s_arrays(z, histogram_density(heights, edges), histogram_density(summit_h, edges), 50e-6, 1.0)
    assert res.params["s"].value == pytest.approx(1.25, abs=0.02)


def test_labelled_distributions_on_a_profile():
    rng = np.random.default_rng(1)
    z = rng.standard_normal((2, 5000)) * 1e-4
    z[0, :10] = np.nan
    p = constructors.profile_dataset(z, dx=1e-5)
    hd = height_distribution(p)
    assert hd["height_pdf"].attrs["units"] == "1/m"
    assert float(hd["height_pdf"].integrate("z")) == pytest.approx(1.0, abs=0.02)
    assert float(hd["sigma_hd"]) == pytest.approx(np.nanstd(z), rel=1e-12)
    assert abs(float(hd["z_max"])) < 0.2e-4            # mode of a Gaussian is near 0
    assert float(height_distribution(p, z_max="highest")["z_max"]) == np.nanmax(z)
    sm = summits(p)
    # iid heights: one point in three is a strict local maximum
    assert sm.sizes["summit"] / (2 * 4990) == pytest.approx(1 / 3, abs=0.02)
    d = summit_height_distribution(p, s=1.3)
    assert {"summit_pdf", "height_pdf_transformed"} <= set(d.data_vars)
    fit = fit_s_parameter(p)
    # maxima of iid samples (density 3 φ Φ², shifted up) are no affine image of φ; the fitted s is the
    # least-squares optimum of the smooth objective: 1 % either way is worse, and so is s = 1
    from fricxr.surface.summits import smooth_density
    zz, target = fit["z"].values, fit["summit_pdf"].values
    zm, s_fit = float(fit["z_max"]), float(fit["s"])
    phi = smooth_density(z[np.isfinite(z)])
    def sse(s):
        return np.sum((s_transform_density(zz, zz, phi, s, zm) - target) ** 2)
    assert np.sum((fit["height_pdf_transformed"].values - target) ** 2) == pytest.approx(sse(s_fit), rel=1e-12)
    assert sse(s_fit) < min(sse(0.99 * s_fit), sse(1.01 * s_fit), sse(1.0))
    assert int(fit["roughness_flag"]) == 0
    assert {"s", "s_stderr", "correlation", "sigma_hd", "z_max"} <= set(fit.variables)
    with pytest.raises(SchemaError, match="z_max"):
        height_distribution(p, z_max="top")


def test_z_max_options():
    rng = np.random.default_rng(3)
    p = constructors.profile_dataset(rng.standard_normal(4000) * 1e-4, dx=1e-5)
    sigma = float(height_distribution(p)["sigma_hd"])
    assert float(height_distribution(p, z_max="1.5sigma")["z_max"]) == pytest.approx(1.5 * sigma)
    assert float(height_distribution(p, z_max=2e-5)["z_max"]) == 2e-5
    fit = fit_s_parameter(p, z_max="highest")
    assert float(fit["z_max"]) == pytest.approx(float(p["height"].max()))


def test_distributions_and_s_are_per_case():
    import warnings

    import xarray as xr

    import fricxr

    a = fricxr.surface.synthetic_profile(2.3, 2.1, 3e-4, 2e-3, 1e-4, n=2**13, dx=1e-5, seed=1, lines=2)
    b = fricxr.surface.synthetic_profile(2.3, 2.1, 6e-4, 2e-3, 1e-4, n=2**13, dx=1e-5, seed=2, lines=2)
    both = xr.concat([a, b], dim=xr.DataArray(["A", "B"], dims="substrate", name="substrate"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fricxr.FitWarning)
        fit = fricxr.surface.fit_s_parameter(both)
        alone = fricxr.surface.fit_s_parameter(both.sel(substrate="B"))
    assert fit["s"].dims == ("substrate",) and set(fit["summit_pdf"].dims) == {"substrate", "z"}
    for sub in ("A", "B"):  # each case's own heights, not the pooled ones
        assert float(fit.sigma_hd.sel(substrate=sub)) == pytest.approx(float(both.height.sel(substrate=sub).std()), rel=1e-6)
    assert float(fit.s.sel(substrate="B")) == pytest.approx(float(alone.s), abs=0.02)  # bins differ slightly
