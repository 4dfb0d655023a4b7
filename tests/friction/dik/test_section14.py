"""Qualitative findings of the reference study (THEORY.md §14) on the synthetic S0K-S8K series.

Synthetic master curves (THEORY.md §11.2 with Table 3 values, Guth-Gold plateau), Table 1
surfaces, Table 4 parameters, sigma_0 = 12.3 kPa, 0.01-30 mm/s.  Shape and direction only.
"""

import numpy as np
import pytest

from fricxr.dma.prony import prony_moduli
from fricxr.friction import simulate

P0 = 12.3e3


@pytest.fixture(scope="module")
def dry(dik_series, dik_surfaces, dik_velocity, dik_table4):
    return simulate(dik_series, dik_surfaces, dik_velocity, P0, b=dik_table4.b, tau0=dik_table4.tau0,
                    vc=dik_table4.vc, n=dik_series.n)


@pytest.fixture(scope="module")
def unit_b(dik_series, dik_surfaces, dik_velocity):
    return simulate(dik_series, dik_surfaces, dik_velocity, P0, b=1.0)


def test_viscoelastic_trends(dik_series):
    w = np.logspace(-4, 12, 801)
    g_st, g_lo = prony_moduli(w, dik_series.relaxation_time.values, dik_series.relaxation_strength.values,
                              dik_series.equilibrium_modulus.values)
    lo, hi = np.argmin(abs(w - 1e-2)), np.argmin(abs(w - 1e10))
    # filler raises G' and G'' at low frequency, most there
    assert np.all(np.diff(g_st[:, lo]) > 0) and np.all(np.diff(g_lo[:, lo]) > 0)
    assert g_st[-1, lo] / g_st[0, lo] > g_st[-1, hi] / g_st[0, hi]
    # G'' peak at nearly the same frequency; tan delta peak lower for the highly filled compound
    wpk = w[np.argmax(g_lo, axis=1)]
    assert wpk.max() / wpk.min() < 3
    tan = g_lo / g_st
    assert tan.max(axis=1)[-1] < tan.max(axis=1)[0]
    # spectrum flank flattens with filler: m falls, n rises (Table 3)
    assert np.all(np.diff(dik_series.m.values) <= 0) and np.all(np.diff(dik_series.n.values) >= 0)


def test_wet_friction_rises_with_velocity(dry):
    inc = dry.mu_hys.diff("velocity").values
    ok = np.isfinite(inc)
    assert ok.sum() == inc.size - inc.shape[-1]  # only asphalt S0K (no b in Table 4) is NaN
    assert np.all(inc[ok] > 0)


def test_hysteresis_per_unit_b_rises_with_filler(unit_b):
    assert np.all(unit_b.mu_hys.diff("filler") > 0)


def test_wet_granite_rises_with_filler_from_40_phr(dry):
    g = dry.mu_hys.sel(substrate="granite", filler=[40.0, 60.0, 80.0])
    assert np.all(g.diff("filler") > 0)


def test_adhesion_has_a_maximum_and_raises_friction(dry):
    for f in dry.filler.values:
        for s in dry.substrate.values:
            a = dry.mu_adh.sel(filler=f, substrate=s).values
            if not np.all(np.isfinite(a)):
                continue  # no Table 4 fit (asphalt S0K)
            k = int(np.argmax(a))
            assert 0 < k < a.size - 1, (f, s)
    ok = np.isfinite(dry.mu.values)
    assert np.all(dry.mu.values[ok] > dry.mu_hys.values[ok])


def test_contact_trends(unit_b):
    d, a = unit_b.gap_distance, unit_b.contact_area_ratio
    assert np.all(d.diff("velocity") > 0) and np.all(d.diff("filler") > 0)
    assert np.all(a.diff("velocity") < 0) and np.all(a.diff("filler") < 0)
    assert np.all(a.sel(substrate="granite") > a.sel(substrate="asphalt"))
