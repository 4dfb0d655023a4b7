"""master_curve, polynomial and Prony representations, evaluate policies, modulus ratio."""

import numpy as np
import pytest
import xarray as xr

import fricxr.dma as dma
from fricxr.errors import DataQualityWarning, ExtrapolationWarning, ModelError

from ._data import material, synthetic_sweeps

TEMPS = np.linspace(-40, 55, 20)


@pytest.fixture(scope="module")
def master():
    sweeps, _ = synthetic_sweeps(TEMPS, noise=0.01, seed=1, arrhenius=(300, 500))
    sh = dma.shift_factors(sweeps, 20.0, vertical=True)
    return dma.master_curve(sweeps, sh)


def test_master_curve_lies_on_the_truth(master):
    truth = material()
    ev = dma.evaluate(truth, master.frequency.values, extrapolation="model")
    for name in ("storage_modulus", "loss_modulus"):
        err = np.log10(master[name] / ev[name])
        assert float(np.sqrt((err ** 2).mean())) < 0.015   # achieved 0.004-0.005 (1 % noise)
    np.testing.assert_allclose(master.tan_delta, master.loss_modulus / master.storage_modulus)
    assert master.attrs["reference_temperature"] == 20.0
    assert master.source_temperature.attrs["units"] == "degC"
    assert np.all(np.diff(master.frequency.values) > 0)


def test_prony_fit_is_kk_consistent_and_close(master, tmp_path):
    rep = dma.fit_prony(master)
    assert rep.attrs["representation"] == "prony"
    assert np.all(rep.relaxation_strength.values >= 0) and float(rep.equilibrium_modulus) >= 0
    assert rep.attrs["fit_rms_log"] < 0.012   # achieved 0.004
    truth = material()
    f = np.logspace(np.log10(master.frequency.values[0]), np.log10(master.frequency.values[-1]), 200)
    a, b = dma.evaluate(rep, f), dma.evaluate(truth, f)
    for name in ("storage_modulus", "loss_modulus"):
        assert float(np.abs(np.log10(a[name] / b[name])).max()) < 0.015   # achieved 0.0035-0.005
    path = tmp_path / "prony.nc"
    rep.to_netcdf(path)
    back = xr.open_dataset(path)
    xr.testing.assert_allclose(dma.evaluate(back, f).storage_modulus, a.storage_modulus)


def test_polynomial_representation(master):
    rep = dma.fit_polynomial(master, degree=10)
    assert rep.attrs["representation"] == "loglog_polynomial"
    ev = dma.evaluate(rep, master.frequency.values)
    err = np.log10(ev.storage_modulus / master.storage_modulus)
    assert float(np.sqrt((err ** 2).mean())) < 0.02   # achieved 0.0064


def test_extrapolation_policies(master):
    rep = dma.fit_prony(master)
    fmin, fmax = rep.attrs["frequency_min"], rep.attrs["frequency_max"]
    f = np.array([fmin / 100, fmin, np.sqrt(fmin * fmax), fmax, fmax * 100])
    with pytest.raises(ModelError, match="outside the fitted range"):
        dma.evaluate(rep, f)
    with pytest.warns(ExtrapolationWarning):
        clamp = dma.evaluate(rep, f, extrapolation="clamp")
    assert clamp.extrapolated.values.tolist() == [True, False, False, False, True]
    assert float(clamp.storage_modulus[0]) == pytest.approx(float(clamp.storage_modulus[1]))
    with pytest.warns(ExtrapolationWarning):
        slope = dma.evaluate(rep, f, extrapolation="slope")
    s = np.log10(slope.storage_modulus.values)
    h = 1e-3
    edge = dma.evaluate(rep, [fmax * 10 ** -h, fmax]).storage_modulus.values
    expected = s[3] + 2 * (np.log10(edge[1]) - np.log10(edge[0])) / h
    assert s[4] == pytest.approx(expected, abs=1e-3)
    with pytest.warns(ExtrapolationWarning):
        model = dma.evaluate(rep, f, extrapolation="model")
    assert np.all(np.isfinite(model.storage_modulus))


def test_evaluate_is_fast_and_vectorised_over_filler():
    rep = dma.synthetic_compound(xr.DataArray([300.0, 50.0], dims="filler", coords={"filler": [0.0, 80.0]}),
                                 xr.DataArray([0.7, 0.4], dims="filler"))
    f = xr.DataArray(np.logspace(-2, 6, 2000), dims="frequency")
    ev = dma.evaluate(rep, f)
    assert ev.storage_modulus.dims == ("filler", "frequency")
    np.testing.assert_allclose(ev.complex_modulus, np.hypot(ev.storage_modulus, ev.loss_modulus), rtol=1e-12)
    g = rep.relaxation_strength.sel(filler=80.0).values
    s, l = dma.prony_moduli(2 * np.pi * f.values, rep.relaxation_time.values, g,
                            float(rep.equilibrium_modulus.sel(filler=80.0)))
    np.testing.assert_allclose(ev.storage_modulus.sel(filler=80.0), s, rtol=1e-12)
    np.testing.assert_allclose(ev.loss_modulus.sel(filler=80.0), l, rtol=1e-12)


def test_master_curve_with_extra_dim_vertical_shifts():
    s1, _ = synthetic_sweeps(TEMPS[1::2], noise=0.0)
    both = xr.concat([s1, s1 * 2.0], dim="filler").assign_coords(filler=("filler", [0.0, 40.0], {"units": "phr"}))
    both.attrs = s1.attrs
    for v in ("storage_modulus", "loss_modulus"):
        both[v].attrs = s1[v].attrs
    sh = dma.shift_factors(s1, 15.0)
    m = dma.master_curve(both, sh)
    assert m.storage_modulus.dims == ("filler", "frequency")
    np.testing.assert_allclose(m.storage_modulus.isel(filler=1), 2 * m.storage_modulus.isel(filler=0))
    rep = dma.fit_prony(m)
    assert rep.relaxation_strength.dims == ("filler", "relaxation_time")


def test_negative_loss_in_master_curve_is_masked_with_warning():
    s1, _ = synthetic_sweeps(TEMPS[1::2], noise=0.0)
    sh = dma.shift_factors(s1, 15.0)
    bad = s1.copy(deep=True)
    bad["loss_modulus"][0, -1] = -1.0
    with pytest.warns(DataQualityWarning, match="non-positive"):
        m = dma.master_curve(bad, sh)
    assert int(m.loss_modulus.isnull().sum()) == 1


def test_modulus_ratio_from_tsweep_master_and_representation(master):
    sweeps, _ = synthetic_sweeps(TEMPS, noise=0.0)
    r_t = dma.modulus_ratio(sweeps)
    r_m = dma.modulus_ratio(master)
    truth = material()
    assert float(dma.modulus_ratio(truth)) == pytest.approx(300.0, rel=1e-6)   # exact: 299.999997
    s = sweeps.storage_modulus.sel(frequency=1.0, method="nearest")
    assert float(r_t) == pytest.approx(float(s.isel(temperature=0) / s.isel(temperature=-1)))
    # the 1 Hz T-sweep stops on the transition (no glassy plateau: a lower bound, flagged); the master curve
    # reaches the glassy plateau but not the end of the rubbery tail
    assert float(r_m) == pytest.approx(219.65, rel=0.02) and float(r_t) == pytest.approx(194.45, rel=1e-3)
    assert bool(r_t.no_glassy_plateau) and not bool(r_m.no_glassy_plateau)
    assert not bool(dma.modulus_ratio(truth).no_glassy_plateau)
    assert r_t.attrs["units"] == "1" and "T-sweep" in r_t.attrs["method"]


def test_dask_chunked_input_gives_equal_results(master):
    pytest.importorskip("dask")
    sweeps, _ = synthetic_sweeps(TEMPS, noise=0.01, seed=2)
    sh = dma.shift_factors(sweeps, 20.0)
    a = dma.master_curve(sweeps, sh)
    b = dma.master_curve(sweeps.chunk({"temperature": 4}), sh)
    xr.testing.assert_allclose(a.storage_modulus, b.storage_modulus.compute())
    ra, rb = dma.fit_prony(a), dma.fit_prony(b.chunk({"frequency": 100}))
    xr.testing.assert_allclose(ra.relaxation_strength, rb.relaxation_strength)


def test_evaluate_on_100k_frequencies_is_the_prony_sum():
    """100 000 frequencies (its timing is in benchmarks/bench_dma.py) against the Prony sums written out:
    G' = G_e + sum g_i (w tau_i)^2 / (1 + (w tau_i)^2), G'' = sum g_i w tau_i / (1 + (w tau_i)^2)."""
    rep = dma.synthetic_compound(300.0, 0.6, per_decade=2)
    f = np.logspace(-3, 8, 100_000)
    out = dma.evaluate(rep, f)
    wt = 2 * np.pi * f[:, None] * rep.relaxation_time.values[None, :]
    g = rep.relaxation_strength.values[None, :]
    storage = float(rep.equilibrium_modulus) + (g * wt**2 / (1 + wt**2)).sum(axis=1)
    loss = (g * wt / (1 + wt**2)).sum(axis=1)
    np.testing.assert_allclose(out.storage_modulus.values, storage, rtol=1e-10)
    np.testing.assert_allclose(out.loss_modulus.values, loss, rtol=1e-10)


def test_master_curve_over_a_filler_dim_equals_the_per_case_curves():
    import fricxr

    sweeps = fricxr.datasets.load("virtual_lab_dma")[["storage_modulus", "loss_modulus"]].isel(filler=[0, 4])
    base = fricxr.dma.shift_factors(sweeps.isel(filler=0), 20.0, refine=False)
    shifts = fricxr.dma.shift_factors(sweeps, 20.0, vertical=True, fixed=base["log_aT"].values)
    both = fricxr.dma.master_curve(sweeps, shifts)
    assert both["storage_modulus"].dims == ("filler", "frequency")
    for i in range(2):
        one = fricxr.dma.master_curve(sweeps.isel(filler=i), shifts.isel(filler=i))
        np.testing.assert_array_equal(both["storage_modulus"].isel(filler=i).values, one["storage_modulus"].values)
        np.testing.assert_array_equal(both["frequency"].values, one["frequency"].values)
    prony = fricxr.dma.fit_prony(both)          # and the representation broadcasts over the same dim
    assert prony["relaxation_strength"].dims[0] == "filler"


def test_unshift_inverts_master_curve():
    sweeps, _ = synthetic_sweeps(np.arange(-20.0, 61.0, 10.0), seed=3)
    shifts = dma.shift_factors(sweeps, float(sweeps.temperature[len(sweeps.temperature) // 2]), refine=False)
    back = dma.unshift(dma.master_curve(sweeps, shifts), shifts, sweeps.frequency.values)
    np.testing.assert_allclose(back.storage_modulus, sweeps.storage_modulus, rtol=1e-12)
    np.testing.assert_allclose(back.loss_modulus, sweeps.loss_modulus, rtol=1e-12)


def test_modulus_ratio_of_a_curve_without_glassy_plateau_warns_and_flags():
    from fricxr import constructors, schema

    truth = material()
    f = np.logspace(-2, 4, 40)                     # stops on the transition, G' still rising
    ev = dma.evaluate(truth, f)
    cut = constructors.master_curve_dataset(f, ev.storage_modulus.values, ev.loss_modulus.values, reference_temperature=20.0)
    with pytest.warns(DataQualityWarning, match="no glassy plateau"):
        r = dma.modulus_ratio(cut)
    with pytest.warns(DataQualityWarning, match="E' still rises"):
        r_e = dma.modulus_ratio(dma.to_tensile(cut))
    assert bool(r.no_glassy_plateau)
    assert float(r) == pytest.approx(float(ev.storage_modulus[-1] / ev.storage_modulus[0]), rel=1e-12)
    assert float(r) < 0.5 * float(dma.modulus_ratio(truth))       # a lower bound only
    assert r.attrs["long_name"] == "modulus step G_inf/G_0"
    assert r_e.attrs["long_name"] == "modulus step E_inf/E_0"
