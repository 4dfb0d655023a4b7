"""shift_factors: closed-loop recovery of known WLF/Arrhenius shifts, flags, overrides."""

import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr.dma as dma
from fricxr.dma.laws import arrhenius_log
from fricxr.errors import DataQualityWarning, FitWarning, ModelError

from ._data import synthetic_sweeps

TEMPS = np.linspace(-40, 55, 20)  # 20 isotherms, 5 K steps


def rms(a, b):
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


@pytest.mark.parametrize("seed", [1, 2])
def test_closed_loop_wlf_recovered(seed):
    sweeps, truth = synthetic_sweeps(TEMPS, C1=3.85, C2=91.2, noise=0.01, seed=seed)
    sh = dma.shift_factors(sweeps, 20.0)
    assert rms(sh.log_aT, truth) < 0.015   # achieved 0.004-0.006 (1 % noise)
    assert float(sh.log_aT.sel(temperature=20.0)) == pytest.approx(0.0, abs=1e-9)
    assert np.all(sh.log_aT_stderr.values < 0.025)   # achieved < 0.008
    assert np.all(sh.shift_flag.values == 0)
    fit = dma.fit_wlf(sh)
    assert float(fit.C1) == pytest.approx(3.85, rel=0.01)   # achieved 0.2 %
    assert float(fit.C2) == pytest.approx(91.2, rel=0.01)
    assert float(fit.C1_signed) == pytest.approx(-float(fit.C1))
    assert np.isfinite(float(fit.C1_stderr)) and np.isfinite(float(fit.C2_stderr))


def test_closed_loop_steep_wlf_and_reference_between_isotherms():
    temps = np.linspace(-30, 80, 16)  # 7.3 K steps, 20 degC is not an isotherm
    sweeps, truth = synthetic_sweeps(temps, C1=8.86, C2=101.6, noise=0.01, seed=3)
    sh = dma.shift_factors(sweeps, 20.0)
    assert rms(sh.log_aT, truth) < 0.03   # achieved 0.011
    fit = dma.fit_wlf(sh)
    assert float(fit.C1) == pytest.approx(8.86, rel=0.01)   # achieved 0.1 %
    assert float(fit.C2) == pytest.approx(101.6, rel=0.01)


@pytest.mark.parametrize("slopes", [(300.0, 300.0), (300.0, 500.0)])
def test_closed_loop_arrhenius_vertical_recovered(slopes):
    sweeps, truth = synthetic_sweeps(TEMPS, arrhenius=slopes, noise=0.01, seed=4)
    sh = dma.shift_factors(sweeps, 20.0, vertical=True)
    assert rms(sh.log_aT, truth) < 0.015   # achieved 0.005
    assert rms(sh.log_bT_storage, arrhenius_log(TEMPS, slopes[0], 20.0)) < 0.005
    assert rms(sh.log_bT_loss, arrhenius_log(TEMPS, slopes[1], 20.0)) < 0.005
    assert sh.attrs["arrhenius_slope_storage"] == pytest.approx(slopes[0], rel=0.02)   # achieved 0.2-1 %
    assert sh.attrs["arrhenius_slope_loss"] == pytest.approx(slopes[1], rel=0.02)
    fit = dma.fit_arrhenius(sh, variable="log_bT_loss")
    assert float(fit.slope) == pytest.approx(sh.attrs["arrhenius_slope_loss"], rel=1e-6)   # the law is exact
    assert float(fit.activation_energy) == pytest.approx(float(fit.slope) * 8.314462618 * np.log(10), rel=1e-12)


def test_noise_free_is_exact():
    sweeps, truth = synthetic_sweeps(TEMPS[1::2], noise=0.0)  # 10 K steps, T_ref between isotherms
    sh = dma.shift_factors(sweeps, 20.0)
    np.testing.assert_allclose(sh.log_aT, truth, atol=2e-4)   # achieved 5e-5


def test_fixed_wlf_and_overrides():
    sweeps, truth = synthetic_sweeps(TEMPS, noise=0.01, seed=5)
    sh = dma.shift_factors(sweeps, 20.0, fixed_wlf=(3.85, 91.2))
    np.testing.assert_allclose(sh.log_aT, truth, atol=1e-12)
    assert np.all(sh.shift_flag.values & dma.shifting.SHIFT_FLAGS.bit("fixed"))
    assert np.all(sh.overlap_residual.values < 0.02)  # only the noise is left
    sh2 = dma.shift_factors(sweeps, 20.0, pinned={50.0: -1.0})
    assert float(sh2.log_aT.sel(temperature=50.0)) == pytest.approx(-1.0, abs=1e-6)
    assert int(sh2.shift_flag.sel(temperature=50.0)) & dma.shifting.SHIFT_FLAGS.bit("override")
    sh3 = dma.shift_factors(sweeps, 20.0, fixed=truth)
    np.testing.assert_allclose(sh3.log_aT, truth)


def test_bound_hit_is_flagged_not_silent():
    sweeps, _ = synthetic_sweeps(TEMPS, noise=0.01, seed=6)
    with pytest.warns(FitWarning, match="at bound"):
        sh = dma.shift_factors(sweeps, 20.0, bounds=(-0.5, 0.5), refine=False)
    assert np.any(sh.shift_flag.values & dma.shifting.SHIFT_FLAGS.bit("at_bound"))


def test_non_overlapping_isotherms_are_flagged():
    # plateau-free power law whose isotherms are vertically separated: cannot overlap
    f = np.logspace(-1, 2, 10)
    temps = np.array([0.0, 10.0, 20.0])
    S = np.array([1e9, 1e8, 1e7])[:, None] * f[None, :] ** 0.05
    from fricxr import constructors, schema
    sw = constructors.dma_sweep_dataset(temps, f, S, 0.1 * S)
    with pytest.warns(FitWarning, match="no overlap"):
        sh = dma.shift_factors(sw, 10.0, quantities=("storage",))
    assert np.all(sh.shift_flag.values & dma.shifting.SHIFT_FLAGS.bit("no_overlap"))


def test_reference_outside_raises():
    sweeps, _ = synthetic_sweeps(TEMPS[:5], noise=0.0)
    with pytest.raises(ModelError, match="outside the measured temperatures"):
        dma.shift_factors(sweeps, 80.0)


def test_negative_loss_point_is_reported_and_left_out():
    sweeps, truth = synthetic_sweeps(TEMPS, noise=0.01, seed=7)
    bad = sweeps.copy(deep=True)
    bad["loss_modulus"][0, -1] = -abs(float(bad["loss_modulus"][0, -1]))
    with pytest.warns(DataQualityWarning, match="non-positive"):
        sh = dma.shift_factors(bad, 20.0)
    assert rms(sh.log_aT, truth) < 0.02
    assert sweeps["loss_modulus"].values[0, -1] > 0  # input not modified


def test_extra_dim_filler_and_dask():
    s1, truth = synthetic_sweeps(TEMPS, noise=0.01, seed=8)
    s2, _ = synthetic_sweeps(TEMPS, noise=0.01, seed=9)
    both = xr.concat([s1, s2], dim=xr.DataArray([0.0, 40.0], dims="filler", attrs={"units": "phr"}))
    sh = dma.shift_factors(both, 20.0)
    assert sh.log_aT.dims == ("filler", "temperature")
    for k in range(2):
        assert rms(sh.log_aT.isel(filler=k), truth) < 0.02
    pytest.importorskip("dask")
    shc = dma.shift_factors(s1.chunk({"temperature": 5}), 20.0)
    np.testing.assert_allclose(shc.log_aT, dma.shift_factors(s1, 20.0).log_aT)


def test_tensile_data_and_conversion():
    sweeps, truth = synthetic_sweeps(TEMPS, noise=0.01, seed=1)
    tens = dma.to_tensile(sweeps)
    assert tens.attrs["deformation"] == "tensile"
    np.testing.assert_allclose(tens.storage_modulus, 3 * sweeps.storage_modulus)
    sh = dma.shift_factors(tens, 20.0)
    assert sh.attrs["deformation"] == "tensile"
    np.testing.assert_allclose(sh.log_aT, dma.shift_factors(sweeps, 20.0).log_aT, atol=1e-6)
    np.testing.assert_allclose(dma.to_shear(tens).storage_modulus, sweeps.storage_modulus)
    with pytest.raises(Exception, match="already"):
        dma.to_shear(sweeps)


def test_shift_table_roundtrips_netcdf(tmp_path):
    sweeps, _ = synthetic_sweeps(TEMPS[::2], noise=0.01, seed=2, arrhenius=(200, 400))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        sh = dma.shift_factors(sweeps, 15.0, vertical=True)
    path = tmp_path / "shifts.nc"
    sh.to_netcdf(path)
    back = xr.open_dataset(path)
    xr.testing.assert_allclose(back.log_aT, sh.log_aT)
    assert back.attrs["reference_temperature"] == 15.0


def test_density_temperature_vertical_law():
    from fricxr.dma.laws import density_log_bT

    sweeps, truth = synthetic_sweeps(TEMPS, noise=0.01, seed=11)
    bt = density_log_bT(TEMPS, 20.0, expansion_coefficient=6e-4)
    scaled = sweeps.copy(deep=True)
    for v in ("storage_modulus", "loss_modulus"):
        scaled[v] = sweeps[v] * 10.0 ** xr.DataArray(bt, dims="temperature")
        scaled[v].attrs = sweeps[v].attrs
    sh = dma.shift_factors(scaled, 20.0, vertical="density", density={"expansion_coefficient": 6e-4})
    assert rms(sh.log_aT, truth) < 0.02
    np.testing.assert_allclose(sh.log_bT_storage, bt)
    m = dma.master_curve(scaled, sh)
    ref = dma.master_curve(sweeps, dma.shift_factors(sweeps, 20.0))
    assert float(np.abs(np.log10(m.storage_modulus.median() / ref.storage_modulus.median()))) < 0.01


def test_fixed_horizontal_with_fitted_vertical_law():
    sweeps, truth = synthetic_sweeps(TEMPS, arrhenius=(300.0, 500.0), noise=0.01, seed=12)
    sh = dma.shift_factors(sweeps, 20.0, vertical=True, fixed_wlf=(3.85, 91.2))
    np.testing.assert_allclose(sh.log_aT, truth, atol=1e-12)
    assert sh.attrs["arrhenius_slope_storage"] == pytest.approx(300.0, rel=0.05)
    assert sh.attrs["arrhenius_slope_loss"] == pytest.approx(500.0, rel=0.05)


def test_batched_mismatch_equals_the_one_pair_reference():
    """pairs.batch_mismatch (all pairs at once, padded) gives pairs.pair_mismatch pair by pair, ragged grids too."""
    from fricxr.dma.pairs import batch_mismatch, curve_set, curves, pair_mismatch

    rng = np.random.default_rng(5)
    logs, quantities = [], []
    for k in range(4):                                   # four isotherms, each on its own frequency grid
        lf = np.sort(rng.uniform(-1.0, 2.0, 9 + 2 * k))
        logs.append(lf)
        quantities.append(np.vstack([0.3 * (lf + 0.7 * k) + 0.05 * np.sin(3 * lf), 0.2 * (lf + 0.7 * k)]))
    cs_list = [curves(lf, q[:, None, :])[0] for lf, q in zip(logs, quantities)]
    cs = curve_set(cs_list)
    I, J = np.array([0, 1, 2, 0]), np.array([1, 2, 3, 3])
    D = np.linspace(-4.0, 4.0, 9)[None, :].repeat(I.size, axis=0)   # the outer shifts leave no overlap
    F, count = batch_mismatch(cs, I, J, D)
    for p, (i, j) in enumerate(zip(I, J)):
        Fr, cr = pair_mismatch(cs_list[i], cs_list[j], D[p])
        np.testing.assert_array_equal(count[p], cr)
        np.testing.assert_allclose(F[p], Fr, rtol=1e-12)
    assert np.isfinite(F).any() and np.isinf(F).any()    # overlapping and non-overlapping trial shifts
