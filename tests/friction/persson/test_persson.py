"""Persson's friction (THEORY.md §16.2-16.4): closed forms, reference, broadcasting, flags, errors."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr.errors import DataQualityWarning, ExtrapolationWarning, FricxrTypeError, ModelError, SchemaError
from fricxr.friction import persson
from fricxr.friction.persson.reference import persson_point

H = 0.8
K = 1e-19           # C(q) = K (q/1e3)^(-2(1+H)) [m^4]
Q = np.logspace(3, 6, 61)


def power_psd(q=Q, dims=()):
    c = K * (q / 1e3) ** (-2 * (1 + H))
    return xr.Dataset({"psd": ("wavenumber", c, {"units": "m^4"})},
                      coords={"wavenumber": ("wavenumber", q, {"units": "1/m"})}, attrs={"psd_dimension": 2})


def slope2(q0=Q[0], q1=Q[-1]):
    """<|grad h|^2> = 2 pi int q^3 C dq of the power-law PSD."""
    e = 2 - 2 * H
    return 2 * math.pi * K * 1e3 ** (2 + 2 * H) * (q1**e - q0**e) / e


def prony(tau, g, ge, deformation="tensile"):
    return xr.Dataset({"relaxation_strength": ("relaxation_time", np.asarray(g, float), {"units": "Pa"}),
                       "equilibrium_modulus": ((), float(ge), {"units": "Pa"})},
                      coords={"relaxation_time": ("relaxation_time", np.asarray(tau, float), {"units": "s"})},
                      attrs={"representation": "prony", "deformation": deformation, "reference_temperature": 20.0})


def constant_loss(e2=1e6, deformation="tensile"):
    """Dense log-uniform Prony series: E'' = (pi/2) g / dln(tau) exactly constant (ripple ~1e-19)."""
    tau = np.logspace(-22, 22, 441)
    dl = math.log(10) / 10
    return prony(tau, np.full(tau.size, e2 * dl / (math.pi / 2)), 1e6, deformation)


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*a, **k)


def test_constant_loss_full_contact_closed_form():
    # P = 1 (G << 1 at an enormous pressure): mu = E'' <|grad h|^2> / (pi (1 - nu^2) sigma0)
    e2, nu, p = 1e6, 0.3, 1e14
    res = quiet(persson, constant_loss(e2), power_psd(), [1e-3, 1.0], p, temperature=20.0, poisson=nu)
    expected = e2 * slope2() / (math.pi * (1 - nu**2) * p)
    assert float(res.contact_area_ratio.min()) > 1 - 1e-9
    np.testing.assert_allclose(res.mu_visc.values, expected, rtol=3e-9)     # measured 5.7e-10


def test_real_constant_modulus_closed_forms():
    E, nu, p = 5e7, 0.5, 1e3
    # one negligible mode far above all frequencies (a Prony series needs one): E = E_e to 1e-12
    res = quiet(persson, prony([1e-30], [1e-12 * E], E), power_psd(), [1e-2], p, temperature=20.0, poisson=nu,
                detail=True)
    hrms2 = slope2()
    G_exact = (E / ((1 - nu**2) * p)) ** 2 * hrms2 / 8
    G = float(res.persson_G.isel(wavenumber=-1, velocity=0))
    assert G == pytest.approx(G_exact, rel=2e-9)    # measured 4.1e-10 (quadrature)
    assert float(res.rms_slope) == pytest.approx(math.sqrt(hrms2), rel=1e-10)
    area = float(res.contact_area_ratio.squeeze())
    assert area == pytest.approx(math.erf(1 / (2 * math.sqrt(G_exact))), rel=1e-9)   # measured 2e-10
    # large G: A/A0 -> sqrt(8/pi) (1 - nu^2) sigma0 / (E h'_rms), up to 1/(12 G)
    asym = math.sqrt(8 / math.pi) * (1 - nu**2) * p / (E * math.sqrt(hrms2))
    assert G_exact > 1e4 and area / asym - 1 == pytest.approx(-1 / (12 * G_exact), rel=1e-3)
    assert float(res.mu_visc.squeeze()) < 1e-15          # no loss, no friction


def test_shear_material_is_converted_with_poisson():
    nu = 0.4
    tensile = constant_loss(1e6)
    shear = tensile.copy()
    shear["relaxation_strength"] = tensile["relaxation_strength"] / (2 * (1 + nu))
    shear["equilibrium_modulus"] = tensile["equilibrium_modulus"] / (2 * (1 + nu))
    shear.attrs["deformation"] = "shear"
    a = quiet(persson, tensile, power_psd(), [1e-3], 1e5, temperature=20.0, poisson=nu)
    b = quiet(persson, shear, power_psd(), [1e-3], 1e5, temperature=20.0, poisson=nu)
    np.testing.assert_allclose(b.mu_visc, a.mu_visc, rtol=1e-12)
    assert "2.8 G" in b.attrs["modulus_conversion"]


@pytest.fixture(scope="module")
def compound():
    return fricxr.dma.synthetic_compound(300.0, 0.45, 1e6, per_decade=10)


@pytest.fixture(scope="module")
def road():
    return fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces"), np.logspace(2, 6, 81))


def test_convergence_under_refinement(compound, road):
    v = np.logspace(-5, -1, 9)
    base = quiet(persson, compound, road, v, 0.3e6, temperature=20.0)
    fine = quiet(persson, compound, road, v, 0.3e6, temperature=20.0, q_per_decade=48, angle_nodes=48,
                 angle_per_decade=16, table_per_decade=128, modulus_per_decade=256)
    assert float(abs(fine.mu_visc / base.mu_visc - 1).max()) < 1e-8   # measured 2.4e-9
    assert float(abs(fine.contact_area_ratio / base.contact_area_ratio - 1).max()) < 1e-8
    # a PSD without corners converges far better
    a = quiet(persson, compound, power_psd(), v, 0.3e6, temperature=20.0)
    b = quiet(persson, compound, power_psd(), v, 0.3e6, temperature=20.0, q_per_decade=48, angle_nodes=48,
              angle_per_decade=16, table_per_decade=128)
    assert float(abs(b.mu_visc / a.mu_visc - 1).max()) < 5e-8   # measured 1.2e-8


def test_agrees_with_scalar_quad_reference():
    mat = fricxr.dma.synthetic_compound(30.0, 0.5, 1e6, per_decade=6, tau_range=(1e-9, 1e3))
    q = np.logspace(3, 4, 11)
    psd = power_psd(q)
    psd["psd"] = psd["psd"] * 3e4      # rms slope about 0.3
    res = quiet(persson, mat, psd, [1e-2], 0.3e6, temperature=20.0).squeeze()
    mu, area = persson_point(q, psd.psd.values, 1e-2, 0.3e6, mat.relaxation_time.values,
                             mat.relaxation_strength.values, float(mat.equilibrium_modulus), factor=3.0, rtol=1e-8)
    assert float(res.mu_visc) == pytest.approx(mu, rel=1e-6)
    assert float(res.contact_area_ratio) == pytest.approx(area, rel=1e-9)


def test_broadcasting_units_and_temperature(compound, road):
    mats = fricxr.dma.synthetic_compound(xr.DataArray([100.0, 300.0], dims="filler", coords={"filler": [0.0, 40.0]}),
                                         0.45, 1e6, per_decade=10)
    v = xr.DataArray([1.0, 10.0], dims="velocity", attrs={"units": "mm/s"})
    p = xr.DataArray([0.1, 0.3], dims="pressure", attrs={"units": "MPa"})
    T = xr.DataArray([20.0, 40.0], dims="temperature", coords={"temperature": [20.0, 40.0]})
    res = quiet(persson, mats, road, v, p, temperature=T)
    assert set(res.mu_visc.dims) == {"filler", "substrate", "temperature", "pressure", "velocity"}
    one = quiet(persson, mats.isel(filler=1), road.isel(substrate=0), 1e-2, 0.3e6, temperature=40.0)
    got = res.mu_visc.sel(filler=40.0, substrate="granite", temperature=40.0, pressure=0.3e6).isel(velocity=1)
    assert float(got) == pytest.approx(float(one.mu_visc), rel=1e-12)
    # time-temperature superposition: mu(v, T) = mu(v a_T, T_ref)
    log_aT = fricxr.dma.laws.wlf_log_aT(40.0, 3.85, 91.2, 20.0)
    ref = quiet(persson, mats.isel(filler=1), road.isel(substrate=0), 1e-2 * 10**log_aT, 0.3e6, temperature=20.0)
    assert float(got) == pytest.approx(float(ref.mu_visc), rel=1e-9)


def test_flags_instead_of_nan(compound, road):
    with pytest.warns(DataQualityWarning, match="reference temperature"):
        res = persson(compound, road, [1e-3], 0.3e6)
    assert bool(res.flag_temperature_assumed.all())
    with pytest.warns(ExtrapolationWarning, match="beyond the PSD"):
        res = persson(compound, road, [1e-3], 0.3e6, temperature=20.0, q1=1e7)
    assert bool(res.flag_psd_extrapolated.all()) and np.isfinite(res.mu_visc).all()
    res = quiet(persson, compound, road, [1e-3], 1.0, temperature=20.0)
    assert bool(res.flag_contact_area_tiny.all()) and np.isfinite(res.mu_visc).all()
    assert fricxr.friction.PERSSON_FLAGS.names_of(int(res.persson_flags.max())) == ["contact_area_tiny"]


@pytest.mark.parametrize("kwargs, match", [
    ({"pressure": -1.0}, "pressure"),
    ({"velocity": [0.0, 1e-3]}, "velocity"),
    ({"poisson": 0.6}, "poisson"),
    ({"q0": 1e5, "q1": 1e4}, "q1"),
    ({"temperature": -300.0}, "temperature"),
    ({"temperature": 40.0, "shifts": "table"}, "shift table range"),
])
def test_bad_input_raises_model_error(compound, road, kwargs, match):
    args = {"velocity": [1e-3], "pressure": 0.3e6, "temperature": 20.0} | kwargs
    if args.get("shifts") == "table":
        args["shifts"] = xr.Dataset({"log_aT": ("temperature", [1.0, 0.0], {"units": "1"})},
                                    coords={"temperature": ("temperature", [0.0, 20.0], {"units": "degC"})},
                                    attrs={"reference_temperature": 20.0})
    with pytest.raises(ModelError, match=match):
        quiet(persson, compound, road, args.pop("velocity"), args.pop("pressure"), **args)


def test_bad_types_and_psd(compound, road):
    with pytest.raises(FricxrTypeError):
        persson(compound, road, xr.Dataset(), 0.3e6, temperature=20.0)
    bad = road.copy()
    bad.attrs = {}
    bad["psd"].attrs.pop("psd_dimension", None)
    with pytest.raises(SchemaError, match="psd_dimension"):
        persson(compound, bad, [1e-3], 0.3e6, temperature=20.0)


def test_profile_psd_is_converted(compound):
    surf = fricxr.datasets.load("busse2010_surfaces").isel(substrate=0)
    q = np.logspace(2, 6, 81)
    one = fricxr.surface.bifractal_psd(surf, q, psd_dimension=1)
    two = fricxr.surface.psd_2d(one)
    a = quiet(persson, compound, one, [1e-3], 0.3e6, temperature=20.0)
    b = quiet(persson, compound, two, [1e-3], 0.3e6, temperature=20.0)
    assert "abel" in a.attrs["psd"]
    np.testing.assert_allclose(a.mu_visc, b.mu_visc, rtol=1e-12)


def test_compare_theories_table(compound, road):
    v = np.logspace(-5, np.log10(3e-2), 7)
    surf = fricxr.datasets.load("busse2010_surfaces")
    dik = quiet(fricxr.friction.simulate, compound, surf, v, 12.3e3, b=10.0)
    per = quiet(persson, compound, road, v, 12.3e3, temperature=20.0)
    cmp = fricxr.friction.compare_theories(dik, per, velocities=(1e-5, 1e-3, 3e-2))
    assert set(cmp.mu_ratio.dims) == {"substrate", "velocity"}
    np.testing.assert_allclose(cmp.velocity, [1e-5, 1e-3, 3e-2])
    # at a grid velocity the table is the results themselves
    g = cmp.sel(substrate="granite", velocity=3e-2)
    assert float(g.mu_dik) == pytest.approx(float(dik.mu_hys.sel(substrate="granite").isel(velocity=-1)), rel=1e-9)
    # the ratio against the two theories' own results: at a grid velocity their quotient, off the grid
    # their interpolation linear in log v (np.interp), not the table's own columns
    mu_d, mu_p = (r.sel(substrate="granite") for r in (dik.mu_hys, per.mu_visc))
    assert float(g.mu_ratio) == pytest.approx(float(mu_d.isel(velocity=-1) / mu_p.isel(velocity=-1)), rel=1e-9)
    lv = np.log(v)
    off = np.interp(np.log(1e-3), lv, mu_d.values) / np.interp(np.log(1e-3), lv, mu_p.values)
    assert float(cmp.mu_ratio.sel(substrate="granite", velocity=1e-3)) == pytest.approx(off, rel=1e-9)
    assert float(g.contact_area_persson) == pytest.approx(
        float(per.contact_area_ratio.sel(substrate="granite").isel(velocity=-1)), rel=1e-9)
    with pytest.raises(ModelError, match="range"):
        fricxr.friction.compare_theories(dik, per, velocities=(1.0,))
    with pytest.raises(SchemaError, match="mu_visc"):
        fricxr.friction.compare_theories(dik, dik)


def test_area_correction_factor(compound, road):
    v = [1e-4, 1e-2]
    base = quiet(persson, compound, road, v, 0.3e6, temperature=20.0)
    one = quiet(persson, compound, road, v, 0.3e6, temperature=20.0, gamma=1.0)
    half = quiet(persson, compound, road, v, 0.3e6, temperature=20.0, gamma=0.5)
    np.testing.assert_allclose(one.mu_visc, base.mu_visc, rtol=1e-13)
    # S = 0.5 + 0.5 P^2 lies in [0.5, 1]: mu drops, but by at most a half; the contact is unchanged
    assert bool((half.mu_visc < base.mu_visc).all() and (half.mu_visc > 0.5 * base.mu_visc).all())
    np.testing.assert_allclose(half.contact_area_ratio, base.contact_area_ratio, rtol=1e-13)
    with pytest.raises(ModelError, match="gamma"):
        persson(compound, road, v, 0.3e6, temperature=20.0, gamma=1.5)


def test_dask_chunked_psd_gives_the_same_result(compound, road):
    a = quiet(persson, compound, road.chunk({"substrate": 1}), [1e-3], 0.3e6, temperature=20.0)
    b = quiet(persson, compound, road, [1e-3], 0.3e6, temperature=20.0)
    np.testing.assert_array_equal(a.mu_visc.values, b.mu_visc.values)


def test_profile_input_goes_through_the_binned_abel_psd(compound):
    prof = fricxr.datasets.load("virtual_lab_profiles").sel(substrate="granite")[["height"]]
    a = quiet(persson, compound, prof, [1e-3], 12.3e3, temperature=20.0)
    two = quiet(fricxr.surface.psd_2d, fricxr.surface.psd(fricxr.surface.level(prof), bins=10))
    b = quiet(persson, compound, two, [1e-3], 12.3e3, temperature=20.0)
    np.testing.assert_allclose(a.mu_visc, b.mu_visc, rtol=1e-12)
    assert "binned" in a.attrs["psd"]


def test_psd_units_are_converted(compound, road):
    g = road.isel(substrate=0)[["psd"]]
    other = g.assign_coords(wavenumber=("wavenumber", g.wavenumber.values * 1e-6, {"units": "1/um"}))
    other["psd"] = other["psd"] * 1e24
    other["psd"].attrs.update(units="um^4")
    a = quiet(persson, compound, g, [1e-3], 0.3e6, temperature=20.0)
    b = quiet(persson, compound, other, [1e-3], 0.3e6, temperature=20.0)
    np.testing.assert_allclose(b.mu_visc, a.mu_visc, rtol=1e-10)
