"""Reproducers of the examples of issue 26 (trust round three): each recreates the case as the issue states it and
asserts the honest outcome — the right value, a flag with a warning, or a FricxrError naming the input.

Fast cases run by default; the CLI cases and the big file are ``slow``.
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr.errors import FricxrError, ModelError, ReadError, SchemaError
from fricxr.friction import PerssonOptions, SimulateOptions, mean_separation, persson, simulate
from fricxr.friction.fitting import FitOptions


def quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


@pytest.fixture(scope="module")
def compound():
    return fricxr.dma.synthetic_compound(300.0, 0.45, deformation="shear")


@pytest.fixture(scope="module")
def surfaces():
    return fricxr.datasets.load("busse2010_surfaces")


@pytest.fixture(scope="module")
def granite(surfaces):
    return surfaces.sel(substrate="granite")


@pytest.fixture(scope="module")
def psd2(surfaces):
    return fricxr.surface.bifractal_psd(surfaces, np.geomspace(1e3, 2 * np.pi / 1e-6, 120))


# ----------------------------------------------------------------------------------------- options fields

def test_density_heat_capacity_conductivity_take_their_units():
    o = PerssonOptions(density="1.15 g/cm^3", heat_capacity="1.6 kJ/(kg K)", thermal_conductivity="250 mW/(m K)")
    assert o.density == pytest.approx(1150.0) and o.heat_capacity == pytest.approx(1600.0)
    assert o.thermal_conductivity == pytest.approx(0.25)
    labelled = PerssonOptions(density=xr.DataArray(1.15, attrs={"units": "g/cm^3"}))
    assert labelled.density == pytest.approx(1150.0)
    with pytest.raises(FricxrError):
        PerssonOptions(density="1.15 m/s")


def test_wlf_with_the_signed_c1_is_refused_explaining_the_convention():
    for cls in (SimulateOptions, PerssonOptions):
        with pytest.raises(ModelError, match="sign convention") as info:
            cls(wlf=(-3.85, 91.2))
        assert "give -C1" in str(info.value)
    assert SimulateOptions(wlf=(3.85, 91.2)).wlf == (3.85, 91.2)


@pytest.mark.parametrize("text", ["False", "True", "0", "no"])
def test_booleans_are_booleans(text):
    with pytest.raises(FricxrError, match="True or False"):
        FitOptions(joint=text)
    with pytest.raises(FricxrError, match="True or False"):
        PerssonOptions(flash_temperature=text)
    assert FitOptions(joint=False).joint is False


def test_unknown_allow_keys_are_errors_listing_the_known():
    with pytest.raises(ModelError, match="known keys") as info:
        SimulateOptions(allow={"nn": (0, 1)})
    assert "'n'" in str(info.value)
    assert SimulateOptions(allow={"n": (0, 1)}).allow == {"n": (0.0, 1.0)}


def test_strings_are_never_split_into_tuples():
    with pytest.raises(ModelError, match="two numbers"):
        SimulateOptions(s_exponents="15")


@pytest.mark.parametrize("field", ["gamma", "q1_from_slope"])
def test_true_is_not_a_number_in_options(field):
    with pytest.raises(ModelError, match="bool"):
        PerssonOptions(**{field: True})


def test_true_is_not_b(compound, granite):
    with pytest.raises(FricxrError):
        quiet(simulate, compound, granite, [1e-3], 12.3e3, b=True, temperature=20.0)


# ----------------------------------------------------------------------------------------- order, alignment, units

def test_descending_psd_gives_the_persson_closure_the_same_gap(compound, granite, psd2):
    psd = psd2.sel(substrate="granite")
    up = quiet(simulate, compound, granite, [1e-3], 12.3e3, b=7.0, temperature=20.0, closure="persson", psd=psd)
    down = quiet(simulate, compound, granite, [1e-3], 12.3e3, b=7.0, temperature=20.0, closure="persson",
                 psd=psd.isel(wavenumber=slice(None, None, -1)))
    np.testing.assert_allclose(down.gap_distance, up.gap_distance, rtol=1e-12)
    assert np.all(up.mu.values > 0)


def test_unsorted_amplitude_sweep_pairs_factors_with_their_strains():
    from fricxr.friction.persson.strain_softening import softening_table

    strain = np.array([0.1, 0.01, 1.0, 0.001])
    sweep = xr.Dataset({"storage_modulus": ("strain", 2e6 * (1 - 0.3 * np.log10(strain / 1e-3) / 3)),
                        "loss_modulus": ("strain", 4e5 * (1 + 0.1 * np.log10(strain / 1e-3)))},
                       coords={"strain": ("strain", strain, {"units": "1"})})
    t = softening_table(sweep)
    order = np.argsort(strain)
    np.testing.assert_allclose(t.strain.values, strain[order])
    e1 = sweep.storage_modulus.values[order]
    np.testing.assert_allclose(t.storage_factor.values, e1 / e1[0], rtol=1e-12)


def test_q0_q1_dataarrays_in_inverse_mm_are_converted(psd2):
    c = psd2.sel(substrate="granite")
    si = mean_separation(c, 1e7, 1e4, q0=2e3, q1=1e6)
    mm = mean_separation(c, 1e7, 1e4, q0=xr.DataArray(2.0, attrs={"units": "1/mm"}),
                         q1=xr.DataArray(1000.0, attrs={"units": "1/mm"}))
    text = mean_separation(c, 1e7, 1e4, q0="2 1/mm", q1=1e6)
    np.testing.assert_allclose(mm.mean_separation, si.mean_separation, rtol=1e-12)
    np.testing.assert_allclose(text.mean_separation, si.mean_separation, rtol=1e-12)


def test_heights_with_x_in_mm_give_the_resolution_in_metres():
    from fricxr.friction.dik.descriptors import sampling_step_of

    h = np.random.default_rng(0).standard_normal(64) * 1e-6
    in_m = xr.DataArray(h, dims="x", coords={"x": ("x", np.arange(64) * 2e-6, {"units": "m"})})
    in_mm = xr.DataArray(h, dims="x", coords={"x": ("x", np.arange(64) * 2e-3, {"units": "mm"})})
    assert sampling_step_of(None, in_mm)[0] == pytest.approx(sampling_step_of(None, in_m)[0]) == pytest.approx(2e-6)


def test_one_substrate_surface_with_a_two_substrate_psd(compound, surfaces, psd2):
    one = surfaces.isel(substrate=[0])       # granite only, over substrate
    with pytest.raises(SchemaError, match="psd"):
        quiet(simulate, compound, one, [1e-3], 12.3e3, b=7.0, temperature=20.0, closure="persson", psd=psd2)
    scalar = surfaces.sel(substrate="granite")      # granite as a scalar label: its row of the PSD is used
    a = quiet(simulate, compound, scalar, [1e-3], 12.3e3, b=7.0, temperature=20.0, closure="persson", psd=psd2)
    b = quiet(simulate, compound, scalar, [1e-3], 12.3e3, b=7.0, temperature=20.0, closure="persson",
              psd=psd2.sel(substrate="granite"))
    np.testing.assert_allclose(a.gap_distance, b.gap_distance, rtol=1e-12)


def test_psd_over_substrates_in_another_order(compound, surfaces, psd2):
    same = quiet(simulate, compound, surfaces, [1e-3], 12.3e3, b=7.0, temperature=20.0, closure="persson", psd=psd2)
    other = quiet(simulate, compound, surfaces, [1e-3], 12.3e3, b=7.0, temperature=20.0, closure="persson",
                  psd=psd2.isel(substrate=[1, 0]))
    xr.testing.assert_allclose(other.gap_distance, same.gap_distance, rtol=1e-12)


def test_strain_percent_header_is_read(tmp_path):
    from fricxr.friction.persson.strain_softening import softening_table
    from fricxr.pipeline.runners import open_softening

    path = tmp_path / "soft.csv"
    path.write_bytes(b"# strain [%], f, g\n0.1, 1.0, 1.0\n1, 0.9, 1.1\n10, 0.6, 1.3\n100, 0.4, 1.0\n")
    table = softening_table(open_softening(path))
    np.testing.assert_allclose(table.strain.values, [0.001, 0.01, 0.1, 1.0])
    plain = tmp_path / "plain.txt"
    plain.write_bytes(b"0.001 1.0 1.0\n0.01 0.9 1.1\n0.1 0.6 1.3\n")
    np.testing.assert_allclose(softening_table(open_softening(plain)).strain.values, [0.001, 0.01, 0.1])


# ----------------------------------------------------------------------------------------- numerics

def _prony_curve(per_decade, lo=-4.0, hi=8.0):
    from fricxr.dma.prony import prony_moduli

    m = fricxr.dma.synthetic_compound(300.0, 0.45, deformation="shear")
    f = np.logspace(lo, hi, int((hi - lo) * per_decade) + 1)
    e1, e2 = prony_moduli(2 * np.pi * f, m.relaxation_time.values, m.relaxation_strength.values,
                          float(m.equilibrium_modulus))
    return fricxr.constructors.master_curve_dataset(f, e1, e2, reference_temperature=20.0)


def test_merge_does_not_chain_and_dense_curves_are_accepted():
    from fricxr.friction.material.tabulated import _clean, tabulated_table

    dense = _prony_curve(200)
    lw, _ = _clean(dense.frequency.values, dense.storage_modulus.values)
    assert lw.size > 1000                     # pairs merged, not one point for the whole curve
    coarse = _prony_curve(20)
    a = tabulated_table(dense, log10_range=(-3.0, 7.0), per_decade=32)
    b = tabulated_table(coarse, log10_range=(-3.0, 7.0), per_decade=32)
    np.testing.assert_allclose(a.ln_loss_modulus, b.ln_loss_modulus, atol=0.01)


@pytest.mark.parametrize("width", [0.1, 0.25, 0.5, 1.0, 2.0])
def test_smoothing_a_clean_curve_keeps_it(width):
    from fricxr.friction.material.tabulated import smooth_loglog

    mc = _prony_curve(10)
    x = np.log10(mc.frequency.values)
    for name in ("storage_modulus", "loss_modulus"):
        y = np.log(mc[name].values)
        assert np.max(np.abs(np.expm1(smooth_loglog(x, y, width) - y))) < 0.05


def test_smoothing_advice_never_names_what_is_in_use():
    from fricxr.friction.persson.flags import _WARNINGS, TABULATED_ADVICE

    assert "material_representation='tabulated'" in _WARNINGS["material_deviates"][0]
    assert "tabulated" in TABULATED_ADVICE and "material_representation=" not in TABULATED_ADVICE


def _shift_table(temps):
    t = np.asarray(temps, float)
    return xr.Dataset({"log_aT": ("temperature", -8.86 * (t - 20) / (101.6 + t - 20))},
                      coords={"temperature": ("temperature", t, {"units": "degC"})},
                      attrs={"reference_temperature": 20.0})


@pytest.mark.slow
def test_flash_beyond_the_shift_table_is_flagged_like_the_isothermal_refusal(compound):
    psd = fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces"), np.logspace(2, 6, 41)).isel(
        substrate=1)
    sh = _shift_table([0.0, 20.0, 40.0, 60.0])
    with pytest.raises(ModelError, match="shift table range"):
        quiet(persson, compound, psd, [1e-2], 0.3e6, temperature=80.0, shifts=sh)
    with pytest.warns(fricxr.errors.ExtrapolationWarning, match="flash_beyond_shift_table"):
        out = persson(compound, psd, [1e-2, 10.0], 0.3e6, temperature=20.0, shifts=sh, flash_temperature=True)
    hot = out.flag_flash_beyond_shift_table.values
    assert hot.tolist() == [False, True] and float(out.flash_temperature[1]) > 60.0


@pytest.mark.slow
def test_non_square_maps_match_surfacetopography():
    st = pytest.importorskip("SurfaceTopography")
    m = fricxr.surface.synthetic_map(256, 1e-6, hurst=0.8, rms_height=1e-6, seed=1).isel(x=slice(0, 64))
    z = m["height"].values
    topo = st.Topography(z.T, (64 * 1e-6, 256 * 1e-6), periodic=False, unit="m")
    qs, cs = topo.power_spectrum_from_area(window="hann", nb_points_per_decade=10)
    qs, cs = np.ma.filled(qs, np.nan), np.ma.filled(cs, np.nan)
    ok = np.isfinite(cs) & (cs > 0)
    c = fricxr.surface.areal_psd(m)
    q = c.wavenumber.values
    assert q.min() >= 2 * np.pi / (64e-6) * (1 - 1e-9)   # no bin below the window's longest wavelength
    theirs = np.exp(np.interp(np.log(q), np.log(qs[ok]), np.log(cs[ok]))) / (2 * np.pi) ** 2
    ratio = c.psd.values / theirs
    assert np.all((ratio > 0.7) & (ratio < 1.4)), ratio     # measured 0.83-1.18


# ----------------------------------------------------------------------------------------- stored fit results

@pytest.fixture(scope="module")
def stored():
    import lmfit

    p = lmfit.Parameters()
    p.add("b", value=5.0, min=0.1, max=100.0)
    p.add("tau0", value=1e4, min=0.0, max=1e6)
    p["b"].stderr, p["b"].correl, p["tau0"].correl = 0.3, {"tau0": 0.5}, {"b": 0.5}

    class Fit:
        params = p

    return fricxr.fitresult.to_dataset(Fit())


def _edited(ds, edit):
    doc = json.loads(ds.attrs["lmfit_params"])
    edit(doc["params"][0])
    return json.dumps(doc)


def test_stored_nan_stays_nan_with_a_flag(stored):
    text = _edited(stored, lambda r: r.__setitem__("value", float("nan")))
    with pytest.warns(fricxr.FitWarning, match="NaN"):
        params = fricxr.fitresult.parameters_from_json(text)
    assert math.isnan(params["b"].value) and params["b"].user_data == {"flag": "stored_value_nan"}


@pytest.mark.parametrize("edit", [lambda r: r.__setitem__("value", 1000.0),
                                  lambda r: r.__setitem__("stderr", -1.0),
                                  lambda r: r.__setitem__("stderr", float("inf")),
                                  lambda r: r["correl"].__setitem__("tau0", 1.5)])
def test_impossible_stored_statistics_are_archive_damage(stored, edit):
    with pytest.raises(ReadError, match="damaged"):
        fricxr.fitresult.parameters_from_json(_edited(stored, edit))


def test_correlation_matrix_beyond_one_is_archive_damage(stored):
    ds = stored.copy(deep=True)
    ds["correlation"][0, 1] = 1.5
    with pytest.raises(ReadError, match="damaged"):
        fricxr.fitresult.summary(ds)


# ----------------------------------------------------------------------------------------- odd sizes and dask

@pytest.mark.parametrize("n", [2, 3])
def test_two_and_three_temperature_shift_tables(compound, granite, n):
    sh = _shift_table([0.0, 20.0, 40.0][:n])
    mu = quiet(simulate, compound, granite, [1e-3], 12.3e3, b=7.0, temperature=10.0, shifts=sh).mu
    la = float(sh.log_aT.interp(temperature=10.0))                  # linear between two temperatures
    direct = quiet(simulate, compound, granite, [1e-3 * 10 ** la], 12.3e3, b=7.0, temperature=20.0,
                   shifts=_shift_table([0.0, 20.0, 40.0, 60.0])).mu
    np.testing.assert_allclose(mu.values, direct.values, rtol=1e-6)


def test_three_point_master_curve(granite):
    f = np.logspace(-2, 6, 3)
    mc = fricxr.constructors.master_curve_dataset(f, 1e6 * (1 + f**0.3), 3e5 * f**0.3, reference_temperature=20.0)
    mu = quiet(simulate, mc, granite, [1e-3], 12.3e3, b=7.0, temperature=20.0).mu
    assert np.all(np.isfinite(mu.values)) and np.all(mu.values > 0)


def test_dask_surfaces_and_psds_equal_in_memory(compound, surfaces, psd2):
    pytest.importorskip("dask")
    a = quiet(simulate, compound, surfaces, [1e-3], 12.3e3, b=7.0, temperature=20.0)
    b = quiet(simulate, compound, surfaces.chunk(), [1e-3], 12.3e3, b=7.0, temperature=20.0)
    xr.testing.assert_allclose(a.mu, b.mu.compute(), rtol=1e-12)
    c = psd2.sel(substrate="granite")
    np.testing.assert_allclose(mean_separation(c.chunk(), 1e7, 1e4).mean_separation,
                               mean_separation(c, 1e7, 1e4).mean_separation, rtol=1e-12)


def test_nan_heavy_maps(tmp_path):
    m = fricxr.surface.synthetic_map(64, 1e-6, seed=1)
    h = m.height.values.copy()
    h[16:48, 16:48] = np.nan
    h[:, :] = np.nan
    h[0, 0] = 1e-6
    with pytest.raises(SchemaError, match="window"):
        quiet(fricxr.surface.areal_psd, m.assign(height=(m.height.dims, h, m.height.attrs)))


def test_over_long_file_names_are_fricxr_errors(tmp_path):
    long = tmp_path / ("a" * 300 + ".nc")
    with pytest.raises(FricxrError):
        fricxr.io.to_netcdf(xr.Dataset({"a": ("x", [1.0])}), long)
    with pytest.raises(FricxrError):
        fricxr.io.read_dma(tmp_path / ("b" * 300 + ".csv"))


@pytest.mark.parametrize("attr, value, unit, expected", [("sampling_step", "2 um", "m", 2e-6),
                                                          ("reference_temperature", "20 degC", "degC", 20.0),
                                                          ("reference_temperature", "293.15 K", "degC", 20.0)])
def test_quantity_strings_in_attrs(attr, value, unit, expected):
    f = np.logspace(-2, 6, 9)
    mc = fricxr.constructors.master_curve_dataset(f, 1e6 * (1 + f**0.3), 3e5 * f**0.3, reference_temperature=20.0)
    mc.attrs[attr] = value
    out = fricxr.schema.conform(mc, "master_curve")
    assert out.attrs[attr] == pytest.approx(expected)
    with pytest.raises(SchemaError, match=attr):
        fricxr.schema.validate(mc, "master_curve")      # validate does not guess: it names the attribute


def test_sampling_step_string_on_descriptors(granite):
    from fricxr.friction.dik.descriptors import sampling_step_of

    assert sampling_step_of(granite.assign_attrs(sampling_step="2 um"))[0] == pytest.approx(2e-6)
    with pytest.raises(SchemaError, match="sampling_step"):
        sampling_step_of(granite.assign_attrs(sampling_step="two"))


# ----------------------------------------------------------------------------------------- CLI and files

def test_cli_hints_are_flags():
    from fricxr.pipeline.hints import as_flags

    text = ("persson: temperature: outside the shift table range [0, 60] degC; extend the table or use WLF "
            "(shifts=None, wlf=(C1, C2)).")
    out = as_flags(text, available={"--shifts", "--temperature"})
    assert "--shiftsNone" not in out and "omit --shifts" in out


def test_reference_temperature_contradicting_the_file(tmp_path):
    path = tmp_path / "master.csv"
    path.write_bytes("# Reference temperature: 40 °C\nf (Hz),E' (MPa),E'' (MPa)\n0.01,1.0,0.1\n1,2.0,0.5\n"
                     "100,5.0,1.0\n10000,20.0,4.0\n".encode("utf-8"))
    stated = fricxr.io.read_master_curve(path)
    assert stated.attrs["reference_temperature"] == 40.0
    with pytest.raises(ReadError, match="contradicts"):
        fricxr.io.read_master_curve(path, reference_temperature=20.0)
    assert fricxr.io.read_master_curve(path, reference_temperature=40.0).attrs["reference_temperature"] == 40.0


def test_text_psd_options_with_a_netcdf_psd(tmp_path, psd2):
    from fricxr.pipeline.inputs import open_psd

    path = tmp_path / "psd.nc"
    fricxr.io.to_netcdf(psd2.sel(substrate="granite"), path)
    with pytest.raises(ReadError, match="--psd-dimension"):
        open_psd(path, psd_dimension=1)
    with pytest.raises(ReadError, match="--x-unit"):
        open_psd(path, x_unit="mm")
    assert "psd" in open_psd(path)
    from fricxr.pipeline.inputs import open_shifts, open_spectrum

    with pytest.raises(ReadError, match="--height-unit"):
        open_spectrum(path, height_unit="um")
    table = tmp_path / "shifts.nc"
    fricxr.io.to_netcdf(_shift_table([0.0, 20.0, 40.0]), table)
    with pytest.raises(ReadError, match="--reference-temperature"):
        open_shifts(table, reference_temperature=40.0)


def test_binary_files_are_sniffed_from_a_prefix(tmp_path, monkeypatch):
    from fricxr.io import _files

    path = tmp_path / "big.csv"
    with open(path, "wb") as handle:
        handle.truncate(64 * 1024 * 1024)          # sparse: 64 MB of zeros
    sizes = []
    real = _files.read_bytes

    def spy(p, limit=None):
        sizes.append(limit)
        return real(p, limit)

    monkeypatch.setattr(_files, "read_bytes", spy)
    import fricxr.io._encoding as enc

    monkeypatch.setattr(enc, "read_bytes", spy)
    for reader in (fricxr.io.read_master_curve, fricxr.io.read_dma):
        with pytest.raises(ReadError, match="binary"):
            reader(path)
    assert all(s is not None and s <= 65536 for s in sizes)   # never the whole file (io.detect sniffs its own prefix)


@pytest.mark.slow
def test_cli_mastercurve_with_three_isotherm_files(tmp_path, monkeypatch):
    from fricxr import cli
    from fricxr.dma.prony import prony_moduli

    m = fricxr.dma.synthetic_compound(300.0, 0.45, deformation="shear")
    f = np.logspace(-1, 1.5, 12)
    names = []
    for T in (0.0, 20.0, 40.0):
        aT = 10 ** (-8.86 * (T - 20) / (101.6 + T - 20))
        e1, e2 = prony_moduli(2 * np.pi * f * aT, m.relaxation_time.values, m.relaxation_strength.values,
                              float(m.equilibrium_modulus))
        lines = ["Temperature (°C),Frequency (Hz),G' (MPa),G'' (MPa)"]
        lines += [f"{T},{a:.6g},{b / 1e6:.6g},{c / 1e6:.6g}" for a, b, c in zip(f, e1, e2)]
        path = tmp_path / f"T{int(T)}.csv"
        path.write_bytes(("\n".join(lines) + "\n").encode("utf-8"))
        names.append(str(path))
    monkeypatch.chdir(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = cli.main(["mastercurve", *names, "--reference-temperature", "25", "--out", str(tmp_path / "out")])
    assert code in (0, None)
    assert (tmp_path / "out").is_dir() and any((tmp_path / "out").iterdir())


def test_unknown_units_keys_are_errors_listing_the_known(tmp_path):
    path = tmp_path / "mc.csv"
    path.write_bytes(b"f,E',E''\n0.01,1.0,0.1\n1,2.0,0.5\n100,5.0,1.0\n10000,20.0,4.0\n")
    mc = fricxr.io.read_master_curve(path, units={"frequency": "Hz", "modulus": "MPa"}, reference_temperature=20)
    np.testing.assert_allclose(mc.storage_modulus.values, [1e6, 2e6, 5e6, 2e7])
    with pytest.raises(SchemaError, match="known keys") as info:
        fricxr.io.read_master_curve(path, units={"modulus": "MPa", "frequncy": "Hz"}, reference_temperature=20)
    assert "'frequency'" in str(info.value)
    friction = tmp_path / "fr.csv"
    friction.write_bytes(b"velocity,mu\n0.001,0.5\n0.01,0.6\n0.1,0.7\n")
    with pytest.raises(SchemaError, match="known keys"):
        fricxr.io.read_friction(friction, units={"speed": "mm/s"})


def test_psd_row_with_a_stray_delimiter_is_refused(tmp_path):
    path = tmp_path / "psd.csv"
    path.write_bytes(b"q (1/m),C (m^4)\n1000,1e-20\n1,5,1e-23\n100000,1e-26\n1000000,1e-29\n")
    with pytest.raises(ReadError, match="3 cells"):
        fricxr.io.read_psd(path, psd_dimension=2)
