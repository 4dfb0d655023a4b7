"""simulate's inputs: units honoured, parameters checked at the door, outputs flagged, temperatures explicit
(issues 11, 12, 14)."""

import warnings

import numpy as np
import pytest
import xarray as xr

from fricxr.friction.dik.options import FINE_NUMERICS
from fricxr import schema
from fricxr.dma import rereference, stack_materials
from fricxr.dma.laws import wlf_log_aT
from fricxr.dma.synthetic import synthetic_compound
from fricxr.errors import DataQualityWarning, ExtrapolationWarning, FricxrError, ModelError, UnitError
from fricxr.friction import resolve_material, simulate
from fricxr.friction.dik.model import FLAGS, flag_names

P0 = 12.3e3
V = np.logspace(-4, -2, 5)
DRY = dict(b=7.0, tau0=2e4, vc=1e-3, n=0.3)


@pytest.fixture(scope="module")
def mat():
    return synthetic_compound(450.0, 0.6, 1.2e6)


@pytest.fixture(scope="module")
def granite(dik_surfaces):
    return dik_surfaces.sel(substrate="granite")


@pytest.fixture(scope="module")
def ref(mat, granite):
    return simulate(mat, granite, V, P0, temperature=30.0, **DRY)


def _quiet(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate(*args, **kwargs)


def _scaled(ds, name, factor, unit):
    out = ds.copy()
    out[name] = out[name] * factor
    out[name].attrs = dict(ds[name].attrs, units=unit)
    return out


# --------------------------------------------------------------------------
# units
# --------------------------------------------------------------------------

def test_labelled_inputs_in_other_units_give_the_si_result(mat, granite, ref):
    v_mm = xr.DataArray(V * 1e3, dims="velocity", attrs={"units": "mm/s"},
                        coords={"velocity": ("velocity", V * 1e3, {"units": "mm/s"})})
    p_kpa = xr.DataArray(12.3, attrs={"units": "kPa"})
    T_K = xr.DataArray(303.15, attrs={"units": "K"})
    tau_kpa = xr.DataArray(20.0, attrs={"units": "kPa"})
    vc_mm = xr.DataArray(1.0, attrs={"units": "mm/s"})
    m_mpa = _scaled(_scaled(mat, "relaxation_strength", 1e-6, "MPa"), "equilibrium_modulus", 1e-6, "MPa")
    m_mpa = m_mpa.assign_coords(relaxation_time=("relaxation_time", mat.relaxation_time.values * 1e3, {"units": "ms"}))
    s_mm = granite
    for name in ("xi_perp", "xi_par"):
        s_mm = _scaled(s_mm, name, 1e3, "mm")
    s_mm = _scaled(s_mm, "lambda2", 1e6, "µm")
    out = simulate(m_mpa, s_mm, v_mm, p_kpa, b=7.0, tau0=tau_kpa, vc=vc_mm, n=0.3, temperature=T_K)
    # the converted inputs (ms, MPa, mm, kPa) round differently from the SI ones: ~1e-12 of mu at most
    for name in ("mu", "mu_hys", "contact_area_ratio", "lambda_min", "gap_distance"):
        np.testing.assert_allclose(out[name].values, ref[name].values, rtol=2e-12, err_msg=name)
    np.testing.assert_allclose(out.velocity.values, V, rtol=1e-14)
    assert out.velocity.attrs["units"] == "m/s" and out.lambda_min.attrs["units"] == "m"
    # the caller's objects are untouched
    assert m_mpa.relaxation_strength.attrs["units"] == "MPa" and v_mm.attrs["units"] == "mm/s"


def test_heights_in_mm_equal_heights_in_m(mat, granite):
    rng = np.random.default_rng(3)
    h = rng.standard_normal(4000) * 1e-4
    a = simulate(mat, granite, V, P0, heights=h, temperature=20.0)
    b = simulate(mat, granite, V, P0, heights=xr.DataArray(h * 1e3, dims="x", attrs={"units": "mm"}),
                 temperature=20.0)
    np.testing.assert_allclose(b.mu.values, a.mu.values, rtol=1e-12)


def test_wrong_unit_is_a_unit_error(mat, granite):
    with pytest.raises(UnitError, match="velocity"):
        simulate(mat, granite, xr.DataArray(V, dims="velocity", attrs={"units": "Pa"}), P0, temperature=20.0)


# --------------------------------------------------------------------------
# validation at the door
# --------------------------------------------------------------------------

def _with(ds, **values):
    out = ds.copy()
    for k, v in values.items():
        out[k] = out[k].copy(data=np.full(out[k].shape, v))
    return out


BAD = {
    "b NaN": (dict(b=np.nan), "b"),
    "b inf": (dict(b=np.inf), "b"),
    "b negative": (dict(b=-1.0), "b"),
    "b zero": (dict(b=0.0), "b"),
    "tau0 NaN": (dict(tau0=np.nan), "tau0"),
    "tau0 zero": (dict(tau0=0.0), "tau0"),
    "vc inf": (dict(vc=np.inf), "vc"),
    "vc zero": (dict(vc=0.0), "vc"),
    "modulus ratio negative": (dict(modulus_ratio=-3.0), "modulus_ratio"),
    "modulus ratio NaN": (dict(modulus_ratio=np.nan), "modulus_ratio"),
    "n negative": (dict(n=-0.1), "n"),
    "n above 0.5": (dict(n=0.7), "n"),
    "n inf": (dict(n=np.inf), "n"),
    "below absolute zero": (dict(temperature=-300.0), "temperature"),
    "temperature NaN": (dict(temperature=np.nan), "temperature"),
    "pressure NaN": (dict(pressure=np.nan), "pressure"),
    "pressure zero": (dict(pressure=0.0), "pressure"),
    "velocity empty": (dict(velocity=[]), "velocity"),
    "velocity negative": (dict(velocity=[-1e-3, 1e-3]), "velocity"),
    "velocity inf": (dict(velocity=[np.inf]), "velocity"),
    "velocity text": (dict(velocity=["fast"]), "velocity"),
    "scan_per_decade 0": (dict(scan_per_decade=0), "scan_per_decade"),
    "hysteresis_per_decade 2.5": (dict(hysteresis_per_decade=2.5), "hysteresis_per_decade"),
    "table_per_decade -1": (dict(table_per_decade=-1), "table_per_decade"),
    "lambda_floor NaN": (dict(lambda_floor=np.nan), "lambda_floor"),
    "resolution 0": (dict(resolution=0.0), "resolution"),
    "s_exponents text": (dict(s_exponents="ab"), "s_exponents"),
    "z_max NaN": (dict(z_max=np.nan), "z_max"),
    "wlf C2 negative": (dict(wlf=(3.85, -91.2)), "wlf"),
    "closure elastic": (dict(closure="elastic"), "closure"),
    "allow not a dict": (dict(allow=(0, 1)), "allow"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_parameters_raise_model_error_naming_them(mat, granite, case):
    change, match = BAD[case]
    kw = dict(DRY, temperature=20.0) | change
    velocity = kw.pop("velocity", V)
    pressure = kw.pop("pressure", P0)
    with pytest.raises(ModelError, match=match):
        _quiet(mat, granite, velocity, pressure, **kw)


@pytest.mark.parametrize("change,match", [
    (dict(D1=3.0), "D1"), (dict(D1=1.9), "D1"), (dict(D2=np.nan), "D2"), (dict(D2=2.0), "D2"),
    (dict(xi_perp=-1e-4), "xi_perp"), (dict(xi_par=0.0), "xi_par"), (dict(lambda2=np.nan), "lambda2"),
    (dict(s=0.0), "s"), (dict(lambda2=1.0), "lambda2"),
])
def test_bad_descriptors_raise(mat, granite, change, match):
    with pytest.raises(FricxrError, match=match):
        _quiet(mat, _with(granite, **change), V, P0)


@pytest.mark.parametrize("change,match", [
    (dict(equilibrium_modulus=-1e6), "equilibrium_modulus"),
    (dict(equilibrium_modulus=np.nan), "equilibrium_modulus"),
    (dict(relaxation_strength=-1.0), "relaxation_strength"),
    (dict(relaxation_strength=0.0), "relaxation mode"),
])
def test_bad_materials_raise(mat, granite, change, match):
    with pytest.raises(FricxrError, match=match):
        _quiet(_with(mat, **change), granite, V, P0)


def test_n_outside_the_model_range_is_accepted_when_allowed(mat, granite):
    a = _quiet(mat, granite, V, P0, **(DRY | dict(n=0.7)), allow={"n": (0.0, 1.0)})
    base = _quiet(mat, granite, V, P0, **DRY)
    # n enters only Eq. (16): the contact and the hysteresis are those of n = 0.3, and mu_adh is Eq. (15)-(16)
    # written out here, tau0 [1 + (E_inf/E_0) (v/(v + v_c))^0.7] A_c/A_0 / sigma_0
    np.testing.assert_array_equal(a.contact_area_ratio.values, base.contact_area_ratio.values)
    np.testing.assert_array_equal(a.mu_hys.values, base.mu_hys.values)
    tau_s = 2e4 * (1 + float(mat.modulus_ratio) * (V / (V + 1e-3)) ** 0.7)
    np.testing.assert_allclose(a.mu_adh.values, tau_s * a.contact_area_ratio.values / P0, rtol=1e-12)
    assert np.all(a.mu_adh.values < base.mu_adh.values)      # (v/(v+v_c)) < 1: a larger n, a smaller tau_s


def test_nan_entries_of_a_parameter_array_are_masked_with_a_flag_and_a_warning(mat, dik_surfaces):
    b = xr.DataArray([7.0, np.nan], dims="substrate", coords={"substrate": dik_surfaces.substrate})
    with pytest.warns(DataQualityWarning, match="masked"):
        ds = simulate(mat, dik_surfaces, V, P0, b=b, temperature=20.0)
    assert bool(ds.flag_parameter_missing.sel(substrate="asphalt").all())
    assert not bool(ds.flag_parameter_missing.sel(substrate="granite").any())
    assert np.all(np.isnan(ds.mu.sel(substrate="asphalt")))
    assert not bool(ds.flag_non_finite_output.any())  # the NaN comes from the input, not the numerics


# --------------------------------------------------------------------------
# outputs outside the model's validity are flagged and warned about
# --------------------------------------------------------------------------

def test_contact_area_above_one_is_flagged_and_warned():
    """A very smooth surface (xi_perp/xi_par = 3e-4) on a soft compound: full contact at 10 Pa."""
    soft = synthetic_compound(5.0, 0.5, 1e4)
    surf = schema.annotate(xr.Dataset(dict(D1=2.64, D2=2.95, xi_perp=1.5e-7, xi_par=4.5e-4, lambda2=1e-4, s=1.0)))
    p = xr.DataArray([1.0, 10.0], dims="pressure", coords={"pressure": [1.0, 10.0]})
    with pytest.warns(ExtrapolationWarning, match="A_c/A0 > 1"):
        ds = simulate(soft, surf, [1e-8, 1e-7], p, temperature=20.0)
    area = ds.contact_area_ratio
    assert float(area.sel(pressure=1.0).max()) < 0.4
    assert float(area.sel(pressure=10.0).min()) > 1.0
    assert int(ds.flags.sel(pressure=10.0).max()) == FLAGS.bit("contact_area_above_one")  # no solver flag
    np.testing.assert_array_equal(ds.flag_contact_area_above_one.values, (area > 1).values)
    assert float(abs(ds.eq13_residual).max()) < 1e-12  # the equations hold: it is the model's regime, not the solver
    assert "contact_area_above_one" in flag_names(int(ds.flags.max()))


def test_mu_above_the_bound_is_flagged_and_warned(mat, granite):
    with pytest.warns(ExtrapolationWarning, match="mu > 10"):
        ds = simulate(mat, granite, V, 1e3, b=7.0, tau0=1e6, vc=1e-3, n=0.3, temperature=20.0)
    np.testing.assert_array_equal(ds.flag_mu_above_bound.values, (ds.mu > 10).values)
    assert bool(ds.flag_mu_above_bound.any())


def test_flag_table_keeps_the_bit_values_of_issue_5(ref):
    assert list(FLAGS.bits.items())[:6] == [("lambda_min_at_xi_par", 1), ("lambda_min_at_floor", 2),
                                             ("lambda_min_below_resolution", 4), ("master_curve_extrapolated", 8),
                                             ("no_contact_solution", 16), ("multiple_roots", 32)]
    assert ref.flags.attrs["flag_masks"].tolist() == list(FLAGS.bits.values())
    assert flag_names(1 | 64) == ["lambda_min_at_xi_par", "contact_area_above_one"]


# --------------------------------------------------------------------------
# materials: dask, ragged stacks, resolution for other theories
# --------------------------------------------------------------------------

def test_dask_chunked_material_equals_in_memory(dik_series, dik_surfaces, dik_velocity):
    a = _quiet(dik_series, dik_surfaces, dik_velocity, P0)
    chunked = dik_series.chunk({"filler": 2})
    b = _quiet(chunked, dik_surfaces, dik_velocity, P0)
    np.testing.assert_array_equal(b.mu.values, a.mu.values)
    assert chunked.relaxation_strength.chunks is not None  # the input stays lazy


def _ragged_pair():
    """Two compounds on different Prony grids, stacked on the union grid with zero strengths elsewhere."""
    a = synthetic_compound(450.0, 0.6, 1.2e6)
    b = synthetic_compound(900.0, 0.4, 2.0e6)
    b = b.assign_coords(relaxation_time=b.relaxation_time * 10 ** 0.37)
    b.relaxation_time.attrs = dict(a.relaxation_time.attrs)
    grid = np.union1d(a.relaxation_time.values, b.relaxation_time.values)
    parts = [m.reindex(relaxation_time=grid, fill_value=0.0) for m in (a, b)]
    stacked = xr.concat(parts, dim=xr.DataArray(["A", "B"], dims="sample", name="sample"))
    stacked.relaxation_time.attrs = dict(a.relaxation_time.attrs)
    return a, b, stacked


def test_ragged_stack_with_zero_modes_equals_each_compound(granite):
    a, b, stacked = _ragged_pair()
    assert float((stacked.relaxation_strength == 0).mean()) > 0.4
    s = simulate(stacked, granite, V, P0, temperature=20.0, **DRY)
    for label, single in (("A", a), ("B", b)):
        one = simulate(single, granite, V, P0, temperature=20.0, **DRY)
        for name in ("mu", "mu_hys", "lambda_min", "contact_area_ratio"):
            np.testing.assert_allclose(s[name].sel(sample=label).values, one[name].values, rtol=1e-12)


def test_materials_stacked_by_the_dma_stage_simulate_like_each_compound(granite):
    a, b, _ = _ragged_pair()
    stacked = stack_materials({"A": a, "B": b})
    assert float((stacked.relaxation_strength == 0).mean()) > 0.4  # zero modes on the union grid
    s = simulate(stacked, granite, V, P0, temperature=20.0, **DRY)
    for label, single in (("A", a), ("B", b)):
        one = simulate(single, granite, V, P0, temperature=20.0, **DRY)
        np.testing.assert_allclose(s.mu.sel(sample=label).values, one.mu.values, rtol=1e-9)


def test_resolve_material_gives_the_shift_to_the_test_temperature(mat):
    # the default law (the chapter's constants, another compound's) is stated: a warning, attrs and a flag (issue 28)
    with pytest.warns(DataQualityWarning, match=r"default WLF law .* C1 = 3.85, C2 = 91.2 K"):
        r = resolve_material(mat, 40.0)
    assert float(r.log_aT) == pytest.approx(float(wlf_log_aT(40.0, 3.85, 91.2, 20.0)), rel=1e-12)
    assert r.attrs["shift_source"] == "WLF" and r.attrs["test_temperature_source"] == "argument"
    assert r.attrs["flag_default_shift_law"] == 1 and "C1 = 3.85" in r.attrs["shift_law"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        chosen = resolve_material(mat, 40.0, wlf=(8.86, 101.6))      # a law the user chose: no warning
        at_reference = resolve_material(mat, 20.0)
    assert "flag_default_shift_law" not in chosen.attrs and "flag_default_shift_law" not in at_reference.attrs
    T = xr.DataArray([10.0, 30.0], dims="temperature", coords={"temperature": [10.0, 30.0]})
    r2 = resolve_material(mat, T)
    assert r2.log_aT.dims == ("temperature",) and float(r2.log_aT[0]) > 0 > float(r2.log_aT[1])


def test_shift_table_between_its_temperatures_is_interpolated_as_the_dma_stage_does(mat):
    """simulate/persson and friction_master_curve read a coarse table the same way (the DMA's cubic spline):
    at 30 degC on a 20 K grid of a WLF law it lies within 0.004 decades of the law (a straight line: 0.065)."""
    from fricxr.friction.fitting.mastercurve import _shift_at

    T = np.arange(0.0, 81.0, 20.0)
    table = xr.Dataset({"log_aT": ("temperature", wlf_log_aT(T, 8.86, 101.6, 20.0), {"units": "1"})},
                       coords={"temperature": ("temperature", T, {"units": "degC"})},
                       attrs={"reference_temperature": 20.0})
    at30 = float(resolve_material(mat, 30.0, table).log_aT)
    assert at30 == pytest.approx(float(_shift_at(table, 30.0, "temperature")[0]), abs=1e-15)
    assert abs(at30 - float(wlf_log_aT(30.0, 8.86, 101.6, 20.0))) < 0.004
    assert float(resolve_material(mat, 40.0, table).log_aT) == pytest.approx(float(table.log_aT.sel(temperature=40.0)),
                                                                           abs=1e-15)


# --------------------------------------------------------------------------
# temperatures are explicit (issue 11)
# --------------------------------------------------------------------------

def test_missing_temperature_warns_and_is_recorded(mat, granite):
    with pytest.warns(DataQualityWarning, match="reference temperature"):
        ds = simulate(mat, granite, V, P0)
    assert ds.attrs["test_temperature_source"] == "reference temperature (no temperature given)"
    assert "20 degC" in ds.attrs["temperature_note"]


def _shifts(reference):
    T = np.arange(0.0, 61.0, 5.0)
    return xr.Dataset({"log_aT": ("temperature", wlf_log_aT(T, 3.85, 91.2, reference), {"units": "1"})},
                      coords={"temperature": ("temperature", T, {"units": "degC"})},
                      attrs={"reference_temperature": reference})


def test_shift_table_referenced_within_0p1_K_is_accepted_with_a_warning(mat, granite):
    exact = simulate(mat, granite, V, P0, temperature=40.0, shifts=_shifts(20.0), **DRY)
    with pytest.warns(DataQualityWarning, match="re-referenced"):
        near = simulate(mat, granite, V, P0, temperature=40.0, shifts=_shifts(19.96), **DRY)
    assert "19.96" in near.attrs["temperature_note"] and "rereference" in near.attrs["temperature_note"]
    # re-referenced to the material by fricxr.dma.rereference: within the interpolation of a 5 K table
    np.testing.assert_allclose(near.mu.values, exact.mu.values, rtol=2e-4)
    assert not np.allclose(near.mu.values, exact.mu.values, rtol=1e-9)  # it was a different table


def test_shift_table_referenced_elsewhere_names_rereference(mat, granite):
    with pytest.raises(ModelError, match=r"fricxr\.dma\.rereference\(shifts, reference_temperature=20\)"):
        _quiet(mat, granite, V, P0, temperature=40.0, shifts=_shifts(25.0))
    # the fix named in the message works
    fixed = simulate(mat, granite, V, P0, temperature=40.0, shifts=rereference(_shifts(25.0), 20.0), **DRY)
    moved = _shifts(25.0)
    moved["log_aT"] = moved.log_aT - float(wlf_log_aT(20.0, 3.85, 91.2, 25.0))  # exact: T_r' = 20 is a node
    moved.attrs["reference_temperature"] = 20.0
    exact = simulate(mat, granite, V, P0, temperature=40.0, shifts=moved, **DRY)
    np.testing.assert_allclose(fixed.mu.values, exact.mu.values, rtol=1e-12)
    with pytest.raises(ModelError, match="outside the shift table"):
        _quiet(mat, granite, V, P0, temperature=80.0, shifts=_shifts(20.0))


# --------------------------------------------------------------------------
# options held once (the docstring example runs in tests/test_docstrings.py)
# --------------------------------------------------------------------------

def test_a_keyword_override_changes_the_result_as_the_option_does(dik_series, dik_surfaces):
    """Overriding s_exponents and lambda_floor moves simulate's results exactly to those of the independent
    scalar reference (friction.reference.simulate_point) run with the same settings."""
    from fricxr.friction.dik.reference import simulate_point

    v = np.array([1e-4, 1e-2])
    override = dict(s_exponents=(1.0, 2.0), lambda_floor=5e-8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # no temperature given; mu above its bound at the fastest point
        # 64 Simpson / 20 scan nodes per decade: the reference comparison at 1e-8 (the defaults are within
        # 1e-6 of converged numerics, test_model.test_node_densities_are_converged)
        fine = FINE_NUMERICS
        default = simulate(dik_series, dik_surfaces, v, P0, **DRY, options=fine)
        moved = simulate(dik_series, dik_surfaces, v, P0, **DRY, **override, options=fine)
    fi, si = 1, 0
    sub = {k: float(dik_surfaces[k][si]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
    series = (dik_series.relaxation_time.values, dik_series.relaxation_strength.values[fi],
              float(dik_series.equilibrium_modulus[fi]))
    material = dict(modulus_ratio=float(dik_series.modulus_ratio[fi]), b=DRY["b"], tau0=DRY["tau0"], vc=DRY["vc"],
                    n=DRY["n"])
    for vi, vv in enumerate(v):
        ref = simulate_point(vv, P0, sub, *series, **material, **override)
        ref_default = simulate_point(vv, P0, sub, *series, **material)
        for k in ("mu_hys", "lambda_min", "contact_area_ratio"):
            assert float(moved[k][fi, si, vi]) == pytest.approx(ref[k], rel=1e-8), k
            assert float(default[k][fi, si, vi]) == pytest.approx(ref_default[k], rel=1e-8), k
        assert abs(ref["mu_hys"] / ref_default["mu_hys"] - 1) > 1e-3  # the override matters


def test_labelled_options_are_converted_or_refused():
    """Options given as labelled scalars: lengths converted to m, counts must be dimensionless."""
    from fricxr.friction.dik.options import SimulateOptions

    assert SimulateOptions(lambda_floor=xr.DataArray(2.0, attrs={"units": "nm"})).lambda_floor == pytest.approx(2e-9,
                                                                                                              rel=1e-15)
    assert SimulateOptions(scan_per_decade=xr.DataArray(40, attrs={"units": "1"})).scan_per_decade == 40
    with pytest.raises(ModelError, match="scan_per_decade.*'furlong'"):
        SimulateOptions(scan_per_decade=xr.DataArray(1.0, attrs={"units": "furlong"}))
    with pytest.raises(ModelError, match="resolution.*'s'"):
        SimulateOptions(resolution=xr.DataArray(2.5, attrs={"units": "s"}))
