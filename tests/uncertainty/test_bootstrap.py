"""The jackknife over isotherms (THEORY.md §17.2b): removable isotherms, scaled refits, a known spread."""

import warnings

import numpy as np
import pytest

from fricxr.errors import ModelError
from fricxr.uncertainty import bootstrap_isotherms, propagate
from fricxr.uncertainty.bootstrap import removable_isotherms

from .conftest import PRESSURE

FEW = np.arange(-20.0, 60.1, 10.0)       # 9 isotherms 10 K apart: cheap, still overlapping above -20 degC


def _sweeps(seed=5, noise=0.01, temperatures=FEW):
    from fricxr.datasets import virtual_lab

    sw = virtual_lab.make_dma_sweeps(seed=seed, noise=noise, temperatures=temperatures)
    return sw.sel(filler=40.0, drop=True)[["storage_modulus", "loss_modulus"]]


def _central(sweeps, tau_range=None):
    from fricxr import dma

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return dma.fit_prony(dma.master_curve(sweeps, dma.shift_factors(sweeps, 20.0, refine=False)),
                             tau_range=tau_range)


def _log_moduli(prony, f):
    from fricxr.dma.prony import prony_moduli

    g = np.atleast_2d(prony["relaxation_strength"].values)
    S, L = prony_moduli(2 * np.pi * f[None, :], prony["relaxation_time"].values, g,
                        np.atleast_1d(prony["equilibrium_modulus"].values))
    return np.log10(np.c_[S, L])


# --------------------------------------------------------------------------
# isotherms
# --------------------------------------------------------------------------

def test_removable_isotherms_keep_the_ends_the_reference_and_the_overlap():
    """-45 degC cannot go (its neighbours -50 and -40 are 3.8 decades apart, windows of 3), nor the ends or
    20 degC (the reference); in the rubbery range (0.2 decades per 5 K) every interior isotherm can."""
    from fricxr.datasets import virtual_lab

    sw = virtual_lab.make_dma_sweeps(noise=0.0).sel(filler=40.0, drop=True)
    shifts = sw[["true_log_aT"]].rename(true_log_aT="log_aT")     # the generating shifts
    temps = sw["temperature"].values
    gone = temps[removable_isotherms(sw, shifts, 20.0)]
    assert -45.0 not in gone and -50.0 not in gone and 60.0 not in gone and 20.0 not in gone
    assert set(temps[(temps > 0) & (temps < 60) & (temps != 20)]) <= set(gone)


@pytest.fixture(scope="module")
def jackknifed():
    sw = _sweeps()
    return sw, bootstrap_isotherms(sw, 20.0, draws=3, seed=4, leave_out=1)


def test_each_draw_is_the_scaled_fit_without_its_isotherms(jackknifed):
    """Entry 0 is the fit on all isotherms; entry d is central + sqrt((n - k)/k) (fit without the left-out
    isotherms - central), recomputed here by hand from the temperatures that draw kept."""
    sw, b = jackknifed
    central = _central(sw)
    assert np.array_equal(b["relaxation_strength"].isel(draw=0).values, central["relaxation_strength"].values)
    n, k = b.attrs["bootstrap_removable"], b.attrs["bootstrap_leave_out"]
    assert b.attrs["bootstrap_scale"] == pytest.approx(np.sqrt((n - k) / k))
    # the left-out isotherm of draw 1 is where its shift is NaN before scaling: find it from log_aT_draws
    la = b["log_aT_draws"].isel(draw=1)
    dropped = float(sw["temperature"][np.isnan(la.values)].item())
    tau = central["relaxation_time"].values
    alone = _central(sw.drop_sel(temperature=dropped), (tau[0], tau[-1]))
    expected = central["relaxation_strength"] + b.attrs["bootstrap_scale"] * (
        alone["relaxation_strength"] - central["relaxation_strength"])
    np.testing.assert_allclose(b["relaxation_strength"].isel(draw=1), expected.clip(min=0), rtol=1e-12,
                               atol=1e-12 * float(central["relaxation_strength"].max()))
    assert b.attrs["uncertainty_method"].startswith("bootstrap over isotherms")


def test_isotherm_draws_enter_propagate_as_drawn(jackknifed):
    from fricxr.datasets import virtual_lab

    _, b = jackknifed
    surf = virtual_lab.surfaces().sel(substrate="granite")
    v = [1e-4, 1e-2]
    kw = dict(temperature=20.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = propagate(b, surf, v, PRESSURE, {"b": 7.0}, sources=["dma"], draws=3, **kw)
        off = propagate(b, surf, v, PRESSURE, {"b": 7.0}, sources=["surface"], draws=3, **kw)
    assert res.attrs["uncertainty_dma_route"] == "bootstrap" and np.all(res["mu_std"] > 0)
    assert "dma" not in res.attrs["uncertainty_sources_without_uncertainty"]
    assert np.all(off["mu_std"].values == 0.0)            # not drawn: the material's entry 0
    np.testing.assert_allclose(off["mu"], res["mu"], rtol=1e-12)
    with pytest.raises(ModelError, match="draws=3"):
        propagate(b, surf, v, PRESSURE, {"b": 7.0}, sources=["dma"], draws=5, **kw)


def test_isotherm_bootstrap_refuses_bad_arguments():
    from fricxr.errors import SchemaError

    with pytest.raises(ModelError, match="leave_out"):
        bootstrap_isotherms(_sweeps(), 20.0, draws=2, leave_out=50)
    with pytest.raises(ModelError, match="seed=-1"):
        bootstrap_isotherms(_sweeps(), 20.0, draws=2, seed=-1)
    with pytest.raises(SchemaError, match="temperature"):
        bootstrap_isotherms(_sweeps().rename(temperature="T"), 20.0, draws=2)


@pytest.mark.slow
def test_isotherm_bootstrap_recovers_the_noise_spread():
    """Known truth: the virtual lab's sweeps with 1 % noise redrawn 20 times give the real spread of the
    master curve; the jackknife of ONE noisy set gives about the same spread where friction probes the
    curve (the transition, 10 Hz ... 1 MHz), within a factor 2.  (On the rubbery plateau below 10 Hz, where
    the true spread is 0.03 %, the jackknife gives up to 5x more: conservative; THEORY.md §17.2b.)"""
    temps = np.arange(-50.0, 60.1, 5.0)
    f = np.logspace(1, 6, 6)
    mc = np.std([_log_moduli(_central(_sweeps(seed=s, temperatures=temps)), f)[0] for s in range(20)], axis=0,
                ddof=1)
    ratios = []
    for seed in range(2):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            b = bootstrap_isotherms(_sweeps(seed=100 + seed, temperatures=temps), 20.0, draws=40, seed=seed)
        x = _log_moduli(b, f)
        ratios.append(np.sqrt(np.mean((x[1:] - x[0]) ** 2, axis=0)) / mc)
    g = np.exp(np.mean(np.log(ratios)))
    assert 0.5 < g < 2.0, np.round(ratios, 2)
