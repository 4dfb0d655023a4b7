"""Excitation depth, the mean-field limit of the physical gap, modulus='shear' and the closure b was fitted under
(THEORY.md §5, §10 A26, §15)."""

import warnings

import numpy as np
import pytest
import xarray as xr
from scipy.special import erfc

from fricxr.datasets import load, virtual_lab
from fricxr.errors import DataQualityWarning
from fricxr.friction import simulate
from fricxr.friction.dik import levels

GRANITE_XI_PAR = 2.49e-3
VELOCITY = np.array([1e-5, 1e-3, 3e-2])


@pytest.fixture(scope="module")
def lab():
    """The virtual lab's generating S0K and S8K with Table 1 granite and Table 4 b (busse2010_*.csv)."""
    material = virtual_lab.materials().isel(filler=[0, 4])
    granite = load("busse2010_surfaces").sel(substrate="granite")
    b = load("busse2010_friction_parameters")["b"].sel(substrate="granite").isel(filler=[0, 4])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        out = simulate(material, granite, VELOCITY, 12.3e3, b=b, temperature=20.0)
    return material, granite, b, out


def test_excitation_depth_flag_fires_for_s0k_not_for_s8k(lab):
    material, granite, b, out = lab
    depth = out["excitation_depth"]
    assert depth.attrs["units"] == "m"
    np.testing.assert_allclose(depth, b * out["penetration_depth"], rtol=1e-12)
    s0k, s8k = depth.sel(filler=0.0), depth.sel(filler=80.0)
    assert np.all(s0k > 2e-3) and np.all(s0k > GRANITE_XI_PAR)        # 3.1-3.2 mm: thicker than the sample
    assert np.all(s8k < 1e-4)                                          # 0.04-0.07 mm
    assert out["flag_excitation_depth"].sel(filler=0.0).all() and not out["flag_excitation_depth"].sel(filler=80.0).any()
    assert out.attrs["sample_thickness"] == 2e-3
    with pytest.warns(DataQualityWarning, match="excitation depth"):
        simulate(material.isel(filler=[0]), granite, VELOCITY, 12.3e3, b=b.isel(filler=[0]), temperature=20.0)


def test_excitation_depth_flag_follows_the_thickness_and_xi_par(lab):
    material, granite, b, _ = lab
    one = virtual_lab.materials().isel(filler=[1])                    # S2K, Table 4 b = 27: about 0.9 mm
    b2 = load("busse2010_friction_parameters")["b"].sel(substrate="granite").isel(filler=[1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        thick = simulate(one, granite, VELOCITY, 12.3e3, b=b2, temperature=20.0)
        thin = simulate(one, granite, VELOCITY, 12.3e3, b=b2, temperature=20.0, sample_thickness="0.5 mm")
        narrow = simulate(one, granite.assign(xi_par=granite.xi_par * 0 + 0.5e-3), VELOCITY, 12.3e3, b=b2,
                          temperature=20.0)
    assert float(thick.excitation_depth.min()) > 0.5e-3 and float(thick.excitation_depth.max()) < 2e-3
    assert not thick.flag_excitation_depth.any() and thin.flag_excitation_depth.all()
    assert narrow.flag_excitation_depth.all() or float(narrow.excitation_depth.min()) < 0.5e-3


def test_modulus_shear_is_the_material_divided_by_three(lab):
    """G in place of E: the same as a (shear) material with a third of its moduli under E = 3G."""
    material, granite, b, out = lab
    third = material.copy()
    third["relaxation_strength"] = material["relaxation_strength"] / 3.0
    third["equilibrium_modulus"] = material["equilibrium_modulus"] / 3.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        shear = simulate(material, granite, VELOCITY, 12.3e3, b=b, temperature=20.0, modulus="shear")
        scaled = simulate(third, granite, VELOCITY, 12.3e3, b=b, temperature=20.0)
    np.testing.assert_allclose(shear.mu_hys, scaled.mu_hys, rtol=1e-9)
    np.testing.assert_allclose(shear.gap_distance, scaled.gap_distance, rtol=1e-9)
    assert np.all(shear.mu_hys < out.mu_hys)                           # softer rubber, deeper gap: 0.73-0.82 x
    assert "G in place of E" in shear.attrs["modulus_conversion"]


def test_asperity_count_is_the_gaussian_tail_over_the_nominal_area():
    t = xr.DataArray([0.0, 2.0, 3.5], dims="case")
    n = levels.asperities_above_gap(t, 2.49e-3, 2.5e-3)
    np.testing.assert_allclose(n, 2.5e-3 / 2.49e-3**2 * 0.5 * erfc(t.values / np.sqrt(2)), rtol=1e-12)
    assert levels.MEAN_FIELD_MIN_ASPERITIES == pytest.approx((2 / 0.3) ** 2)


def test_the_persson_closure_sets_the_mean_field_flag_at_light_load_only(lab):
    material, granite, b, _ = lab
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        out = simulate(material, granite, VELOCITY[[0, -1]], xr.DataArray([3e3, 12.3e3, 200e3], dims="pressure"),
                       b=7.0, temperature=20.0, closure="persson")
        chapter = simulate(material, granite, VELOCITY[[0]], 12.3e3, b=7.0, temperature=20.0)
    count = out["asperities_above_gap"]
    expected = 2.5e-3 / GRANITE_XI_PAR**2 * 0.5 * erfc(out["t"] / np.sqrt(2))
    np.testing.assert_allclose(count, expected, rtol=1e-12)
    np.testing.assert_array_equal(out["flag_gap_mean_field_limit"], count < (2 / 0.3) ** 2)
    assert out["flag_gap_mean_field_limit"].sel(pressure=[3e3, 12.3e3]).all()      # light load: 0.1-13 asperities
    flagged_200 = out["flag_gap_mean_field_limit"].sel(pressure=200e3)
    assert not flagged_200.sel(filler=0.0).any() and flagged_200.sel(filler=80.0).all()   # 140 against 9-24
    assert "asperities_above_gap" not in chapter and not chapter.flag_gap_mean_field_limit.any()


def test_persson_closure_warns_about_a_b_fitted_under_the_chapter_closure(lab):
    material, granite, _, _ = lab
    b = xr.DataArray(7.5, attrs={"units": "1", "fitted_closure": "chapter"})
    with pytest.warns(DataQualityWarning, match="fitted under closure='chapter'"):
        simulate(material.isel(filler=[1]), granite, VELOCITY, 12.3e3, b=b, temperature=20.0, closure="persson")
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataQualityWarning)
        simulate(material.isel(filler=[1]), granite, VELOCITY, 12.3e3, b=b, temperature=20.0)   # same closure


def test_the_fit_reports_the_excitation_depth_and_its_closure(lab):
    from fricxr.friction import fit

    material, granite, b, _ = lab
    # every third of the 19 velocities (0.01, 0.05, ... 30 mm/s): 7 points keep b within 3 % at a third of the cost
    measured = load("virtual_lab_friction").sel(condition=["wet"], substrate="granite").isel(
        filler=[0, 4], velocity=slice(None, None, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        at_20 = measured.assign_coords(temperature=xr.DataArray(20.0, attrs={"units": "degC"}))   # test temperature
        made_on = virtual_lab.friction_surfaces().sel(substrate="granite")   # the lab's curves were made on these
        out = fit(at_20, material, made_on, 12.3e3)
    np.testing.assert_allclose(out.b, b, rtol=0.03)                     # the generating b (3 % noise)
    assert out["b"].attrs["fitted_closure"] == "chapter"
    depth = out["excitation_depth"]
    assert depth.attrs["units"] == "m" and "velocity" in depth.dims
    assert float(depth.sel(filler=0.0).min()) > 2e-3 and float(depth.sel(filler=80.0).max()) < 1e-4


def test_the_mean_field_flag_marks_every_boundary_element_case_outside_30_percent():
    """tests/data/bem_gap_limit.csv (benchmarks/bench_gap_limit.py): 102 exact solutions on six realisations
    (seeds 0-3 in a box of 4 roll-off wavelengths at 512², seed 4 in a quarter of that area at 256², seed 11 the
    soft heavily loaded corner up to full contact).  The nominal area of each case is its box."""
    import csv
    from pathlib import Path

    rows = list(csv.DictReader((Path(__file__).parents[2] / "data" / "bem_gap_limit.csv").open(encoding="utf-8")))
    assert len(rows) == 102 and len({r["seed"] for r in rows}) == 6
    xi = load("busse2010_surfaces")["xi_par"]
    gap = np.array([float(r["persson_d"]) for r in rows])                  # d/sigma_HD of the persson closure
    ratio = gap / np.array([float(r["exact_ubar"]) for r in rows])
    count = np.array([float(levels.asperities_above_gap(xr.DataArray(float(r["persson_d"])),
                                                        float(xi.sel(substrate=r["substrate"])), float(r["length"]) ** 2))
                      for r in rows])
    outside = np.abs(ratio - 1) > 0.3
    flagged = (count < levels.MEAN_FIELD_MIN_ASPERITIES) | (gap < levels.FULL_CONTACT_GAP)
    assert outside.sum() == 31 and np.all(flagged[outside])             # every miss is flagged
    assert np.abs(ratio[~flagged] - 1).max() < 0.16                     # unflagged: 0.93-1.16
    assert (~flagged).sum() == 8                                        # 3 MPa at 50 kPa in the large boxes
