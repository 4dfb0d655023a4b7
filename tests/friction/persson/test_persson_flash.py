"""Flash temperature (THEORY.md §16.7), strain softening (§16.8) and q1 from an rms slope in Persson's friction."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad

import fricxr
from fricxr.errors import ModelError
from fricxr.friction import persson
from fricxr.friction.persson.flash import FAST_LIMIT, spreading, thermal_response
from fricxr.friction.persson.strain_softening import kraus_softening, scale_strain


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*a, **k)


V = np.logspace(-5, math.log10(30.0), 22)


@pytest.fixture(scope="module")
def compound():
    # a filled SBR-like compound (synthetic, glass transition a few decades above 1 Hz at 20 degC)
    return fricxr.dma.synthetic_compound(300.0, 0.45, deformation="shear")


@pytest.fixture(scope="module")
def road():
    psd = fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces"), np.logspace(2, 6, 41))
    return psd.isel(substrate=1)


@pytest.fixture(scope="module")
def pair(compound, road):
    cold = quiet(persson, compound, road, V, 0.3e6, temperature=20.0)
    hot = quiet(persson, compound, road, V, 0.3e6, temperature=20.0, flash_temperature=True, detail=True)
    return cold, hot


def test_spreading_closed_forms():
    for pe in (1e-3, 0.7, 30.0, 1e4):
        exact = 2 / math.pi * quad(lambda p: (1 + (pe * math.cos(p)) ** 2) ** -0.25, 0, math.pi / 2,
                                   points=[math.pi / 2 - 1 / pe] if pe > 1 else None, limit=400)[0]
        assert float(spreading(pe)) == pytest.approx(exact, rel=2e-4)
    assert float(spreading(1e-12)) == pytest.approx(1.0, rel=1e-12)          # slow sliding: R = 1/(kappa q)
    assert float(spreading(1e13) * math.sqrt(1e13)) == pytest.approx(FAST_LIMIT, rel=1e-9)
    # R in the slow limit is the static response 1/(kappa q)
    assert float(thermal_response(1e4, 1e-12, 0.25, 1.4e-7)) == pytest.approx(1 / (0.25 * 1e4), rel=1e-9)


def test_no_heating_as_velocity_vanishes(pair):
    cold, hot = pair
    slow = hot.sel(velocity=V[0])
    assert float(abs(slow.mu_visc / cold.sel(velocity=V[0]).mu_visc - 1)) < 0.01      # measured 1e-6
    assert float(slow.flash_temperature - 20.0) < 0.01
    assert float(hot.flash_temperature.sel(velocity=V[-1])) > 60.0


def test_energy_balance_and_the_rise_of_the_theory(pair):
    cold, hot = pair
    np.testing.assert_allclose(hot.frictional_power, 0.3e6 * hot.velocity * hot.mu_visc, rtol=1e-12)
    # T(q1) - T0 = int sigma0 v dmu (1/P - 1) R d ln q, recomputed from the detailed outputs (trapezoid on edges)
    for v in V[[10, 16, 21]]:
        one = hot.sel(velocity=v)
        q = one.wavenumber.values
        dmu = np.gradient(one.mu_visc_q.values, np.log(q))
        P = one.contact_area_ratio_q.values
        resp = thermal_response(q, v, 0.25, 0.25 / (1150 * 1600))
        rise = np.trapezoid(0.3e6 * v * dmu * (1 / P - 1) * resp, np.log(q))
        assert float(one.flash_temperature - 20.0) == pytest.approx(rise, rel=0.03)
        # the temperature of each scale sums the heat of the coarser ones: it rises with q
        assert np.all(np.diff(one.flash_temperature_q.values) >= -1e-9)


def test_persson_qualitative_results(pair):
    cold, hot = pair
    mu0, mu1 = cold.mu_visc.values, hot.mu_visc.values
    t = hot.flash_temperature.values
    assert np.all(np.diff(t) > 0)                               # the temperature rise grows with v
    assert np.all(mu1 <= mu0 * (1 + 1e-6))                      # heating softens: never more friction
    k0, k1 = int(np.argmax(mu0)), int(np.argmax(mu1))
    # Persson (2006): heating lowers the friction maximum and moves it to lower velocity; beyond it mu falls
    assert k1 < k0 and mu1.max() < 0.85 * mu0.max()          # measured 0.879 at 0.86 m/s vs 1.076 at 1.75 m/s
    assert np.all(np.diff(mu1[k1:]) < 0)
    assert mu1[k0] < 0.85 * mu0[k0]                            # measured 0.82
    assert abs(mu1[8] / mu0[8] - 1) < 0.01                     # below 3 mm/s heating hardly matters
    assert bool((~hot.flag_flash_not_converged).all())


def test_better_conductor_runs_cooler(compound, road):
    a = quiet(persson, compound, road, [1.0], 0.3e6, temperature=20.0, flash_temperature=True)
    b = quiet(persson, compound, road, [1.0], 0.3e6, temperature=20.0, flash_temperature=True,
              thermal_conductivity=1.0)
    assert float(b.flash_temperature.squeeze()) < float(a.flash_temperature.squeeze())
    with pytest.raises(ModelError, match="thermal_conductivity"):
        persson(compound, road, [1.0], 0.3e6, temperature=20.0, flash_temperature=True, thermal_conductivity=-1)


def test_strain_of_the_scales_is_half_the_rms_slope():
    q = np.logspace(3, 6, 3 * 24 * 3)
    from fricxr.friction.persson.kernel import q_grid
    edges, lq, half = q_grid(np.log(q), math.log(1e3), math.log(1e6), 24)
    H, K = 0.8, 1e-19
    qc4 = K * (np.exp(lq) / 1e3) ** (-2 * (1 + H)) * np.exp(4 * lq)
    eps = scale_strain(qc4[None, :], half)[0]
    e = 2 - 2 * H
    exact = 0.5 * np.sqrt(2 * math.pi * K * 1e3 ** (2 + 2 * H) * (np.exp(lq) ** e - 1e3 ** e) / e)
    np.testing.assert_allclose(eps[3:], exact[3:], rtol=1e-6)


def test_strain_softening_neutral_constant_and_kraus(compound, road):
    base = quiet(persson, compound, road, [1e-3, 1e-1], 0.3e6, temperature=20.0)
    neutral = quiet(persson, compound, road, [1e-3, 1e-1], 0.3e6, temperature=20.0,
                    strain_softening=kraus_softening(storage_ratio=1.0, loss_peak=1.0))
    np.testing.assert_allclose(neutral.mu_visc, base.mu_visc, rtol=1e-9)
    # constant factors f, g: the same as a compound with E' f and E'' g (here a tabulated curve of both)
    f = np.logspace(-8, 14, 221)
    from fricxr.dma.prony import prony_moduli
    st, lo = prony_moduli(2 * np.pi * f, compound.relaxation_time.values, compound.relaxation_strength.values,
                          float(compound.equilibrium_modulus))
    const = xr.Dataset({"storage_factor": ("strain", [0.6, 0.6]), "loss_factor": ("strain", [0.8, 0.8])},
                       coords={"strain": ("strain", [1e-6, 10.0], {"units": "1"})})
    soft = quiet(persson, compound, road, [1e-3, 1e-1], 0.3e6, temperature=20.0, strain_softening=const)
    scaled = fricxr.constructors.master_curve_dataset(f, 0.6 * st, 0.8 * lo, reference_temperature=20.0)
    want = quiet(persson, scaled, road, [1e-3, 1e-1], 0.3e6, temperature=20.0)
    np.testing.assert_allclose(soft.mu_visc, want.mu_visc, rtol=2e-3)
    np.testing.assert_allclose(soft.contact_area_ratio, want.contact_area_ratio, rtol=2e-3)
    # a Payne compound: softer at the strains of the small scales -> more contact area
    kraus = quiet(persson, compound, road, [1e-3, 1e-1], 0.3e6, temperature=20.0,
                  strain_softening=kraus_softening(storage_ratio=0.4, critical_strain=0.05))
    assert bool((kraus.contact_area_ratio > base.contact_area_ratio).all())
    assert "h'_rms(q)/2" in kraus.attrs["strain_softening"]


def test_measured_amplitude_sweep_in_percent(compound, road):
    eps = np.logspace(-2, 2, 9)                                   # percent
    law = kraus_softening(eps / 100)
    sweep = xr.Dataset({"storage_modulus": ("strain", 2e6 * law.storage_factor.values, {"units": "Pa"}),
                        "loss_modulus": ("strain", 5e5 * law.loss_factor.values, {"units": "Pa"})},
                       coords={"strain": ("strain", eps, {"units": "%"})})
    a = quiet(persson, compound, road, [1e-2], 0.3e6, temperature=20.0, strain_softening=sweep)
    b = quiet(persson, compound, road, [1e-2], 0.3e6, temperature=20.0,
              strain_softening=law / law.isel(strain=0))
    np.testing.assert_allclose(a.mu_visc, b.mu_visc, rtol=1e-12)


def test_q1_from_slope(compound):
    road = fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces"), np.logspace(2, 6, 41))
    res = quiet(persson, compound, road, [1e-2], 0.3e6, temperature=20.0, q1_from_slope=0.8)
    np.testing.assert_allclose(res.rms_slope, 0.8, rtol=1e-6)
    assert res.q1.dims == ("substrate",) and float(res.q1[0]) != float(res.q1[1])
    for k in range(2):
        one = quiet(persson, compound, road.isel(substrate=k), [1e-2], 0.3e6, temperature=20.0,
                    q1=float(res.q1[k]))
        assert float(one.mu_visc.squeeze()) == pytest.approx(float(res.mu_visc.isel(substrate=k).squeeze()), rel=1e-9)
    with pytest.raises(ModelError, match="not reached"):
        persson(compound, road, [1e-2], 0.3e6, temperature=20.0, q1_from_slope=1e6)
    with pytest.raises(ModelError, match="not both"):
        persson(compound, road, [1e-2], 0.3e6, temperature=20.0, q1_from_slope=0.8, q1=1e5)


def test_warm_start_along_velocity_keeps_the_tolerance(compound, road, pair, monkeypatch):
    """Rows started from their velocity neighbours' rise converge as far from a tight solution (tol 1e-4 K) as
    rows started from T0: both within the 0.02 K tolerance in T and 1e-3 in mu (measured 0.017 K, 9e-4 on the
    study's 5 x 2 x 200 grid), with the same flags."""
    import importlib

    model = importlib.import_module("fricxr.friction.persson.model")
    hot = pair[1]
    tight = quiet(persson, compound, road, V, 0.3e6, temperature=20.0, flash_temperature=True,
                  options={"flash_tolerance": 1e-4})
    monkeypatch.setattr(model, "_velocity_groups", lambda cases: None)
    cold_start = quiet(persson, compound, road, V, 0.3e6, temperature=20.0, flash_temperature=True)
    for got in (hot, cold_start):
        assert float(abs(got.flash_temperature - tight.flash_temperature).max()) < 0.02
        assert float(abs(got.mu_visc / tight.mu_visc - 1).max()) < 1e-3
        np.testing.assert_array_equal(got.persson_flags.values, tight.persson_flags.values)
