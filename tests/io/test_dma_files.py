"""Dynamic-analyser exports one file per isotherm (GABO/Eplexor-style ASCII), RheoCompass- and RepTate-style
text, against the closed-form moduli the files were written from (tests/io/data/_make_reader_files.py)."""

import importlib.util
import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import fricxr
from fricxr.errors import DataQualityWarning, ReadError, SchemaError

DATA = Path(__file__).parent / "data"
GABO = DATA / "gabo"
_spec = importlib.util.spec_from_file_location("_make_reader_files", DATA / "_make_reader_files.py")
truth = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(truth)
TEMPS = [-20.0, -10.0, 0.0, 10.0, 20.0]


def _quiet(*args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataQualityWarning)   # the study's files are clean
        return fricxr.io.read_dma(*args, **kw)


def test_one_isotherm_file_footer_units_row_and_set_temperature():
    ds = _quiet(GABO / "T+10.txt")
    assert ds.temperature.values.tolist() == [10.0]             # Ts, the set temperature, not t (time)
    np.testing.assert_allclose(ds.frequency, truth.FREQS[:-1], rtol=1e-5)
    ref = np.array([truth.moduli(f, 10.0) for f in ds.frequency.values]) * 1e6
    np.testing.assert_allclose(ds.storage_modulus[0], ref[:, 0], rtol=1e-5)
    np.testing.assert_allclose(ds.loss_modulus[0], ref[:, 1], rtol=1e-5)   # E" is the loss modulus
    # Tr, the measured temperature, is kept
    np.testing.assert_allclose(ds.measured_temperature[0], [10.1 if i % 2 == 0 else 9.9 for i in range(9)])
    assert "footer" in ds.attrs["reader_notes"] and "]5[JAL03-01" in ds.attrs["reader_notes"]
    assert ds.attrs["flag_temperature_mismatch"] == 0 and ds.attrs["meta_sample"] == "JAL03-01"
    assert ds.attrs["encoding"] == "latin-1"


@pytest.mark.parametrize("how", ["list", "glob"])
def test_files_of_one_study_combine_on_temperature(how):
    files = sorted(GABO.glob("T*.txt"))
    ds = _quiet(files if how == "list" else str(GABO / "T*.txt"))
    assert ds.temperature.values.tolist() == TEMPS
    np.testing.assert_allclose(ds.frequency, truth.FREQS, rtol=1e-5)
    for i, t in enumerate(TEMPS):
        ref = np.array([truth.moduli(f, t) for f in truth.FREQS]) * 1e6
        got = ds.storage_modulus[i].values
        if t == 10.0:                                     # its file stops at 46 Hz: ragged grid, NaN at 100 Hz
            assert np.isnan(got[-1])
            got, ref = got[:-1], ref[:-1]
        np.testing.assert_allclose(got, ref[:, 0], rtol=1e-5)
    assert len(json.loads(ds.attrs["source_files"])) == 5 and len(json.loads(ds.attrs["source_sha256"])) == 5
    assert ds.attrs["reader_notes"].startswith("5 files combined on temperature")


def test_same_isotherm_twice_and_empty_inputs_are_errors(tmp_path):
    with pytest.raises(SchemaError, match="duplicated isotherm"):
        fricxr.io.read_dma([GABO / "T+10.txt", GABO / "T+10.txt"])
    with pytest.raises(ReadError, match="no file matches"):
        fricxr.io.read_dma(str(tmp_path / "T*.txt"))
    with pytest.raises(ReadError, match="empty"):
        fricxr.io.read_dma([])


def test_measured_far_from_set_temperature_warns_and_flags():
    with pytest.warns(DataQualityWarning, match="more than 2 K"):
        ds = fricxr.io.read_dma(DATA / "gabo_offset_T40.txt")
    assert ds.temperature.values.tolist() == [40.0]
    assert ds.attrs["flag_temperature_mismatch"] == 1
    assert list(json.loads(ds.attrs["temperature_mismatch"]).values()) == [pytest.approx(19.1)]
    np.testing.assert_allclose(ds.measured_temperature.mean(), 59.0, atol=0.1)


def test_swapped_set_and_measured_columns_are_recognised():
    ds = _quiet(DATA / "names" / "gabo_swapped.txt")
    assert ds.temperature.values.tolist() == [0.0]
    assert "taken as the set temperature" in ds.attrs["reader_notes"]


def test_time_column_t_is_never_the_temperature(tmp_path):
    p = tmp_path / "t_only.txt"
    p.write_text("t\tf\tE'\tE''\n[s]\t[Hz]\t[MPa]\t[MPa]\n0\t1\t5\t1\n60\t2\t6\t1.2\n120\t5\t7\t1.4\n")
    with pytest.raises(ReadError, match="no temperature column"):
        fricxr.io.read_dma(p)


def test_rheocompass_like_utf16_decimal_comma_rad_per_s():
    ds = fricxr.io.read_dma(DATA / "rheocompass_T0.txt", deformation="shear")
    assert ds.attrs["encoding"] == "utf-16-le"
    np.testing.assert_allclose(ds.frequency, truth.FREQS[:6], rtol=1e-7)      # rad/s -> Hz
    ref = np.array([truth.moduli(f, 0.0) for f in truth.FREQS[:6]]) * 1e6
    np.testing.assert_allclose(ds.storage_modulus[0], ref[:, 0], rtol=1e-7)
    np.testing.assert_allclose(ds.temperature, [0.02])


def test_reptate_like_osc_g_double_quote():
    ds = fricxr.io.read_dma(DATA / "reptate_T10.osc")
    assert ds.attrs["deformation"] == "shear"
    ref = np.array([truth.moduli(f, 10.0) for f in truth.FREQS[:5]]) * 1e6 / 3
    np.testing.assert_allclose(ds.loss_modulus[0], ref[:, 1], rtol=1e-7)
    np.testing.assert_allclose(ds.frequency, truth.FREQS[:5], rtol=1e-7)


@pytest.mark.slow
def test_cli_mastercurve_combines_one_file_per_isotherm(tmp_path, capsys):
    import xarray as xr

    from fricxr import cli

    files = [str(p) for p in sorted(GABO.glob("T*.txt"))]
    assert cli.main(["mastercurve", *files, "--out", str(tmp_path), "-T", "0"]) in (0, None)
    assert "5 isotherms" in capsys.readouterr().out
    # one study, named after the files' folder (their common prefix 'T' is too short to name it)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gabo_master_curves.png", "gabo_mastercurve.nc",
                                                          "gabo_prony.nc", "gabo_shift_factors.png"]
    shifts = xr.open_dataset(tmp_path / "gabo_mastercurve.nc", group="shifts")
    ref = [truth.log_at(t) for t in shifts.temperature.values]
    np.testing.assert_allclose(shifts.log_aT, ref, atol=0.03)   # WLF truth, Tref = 0 degC


@pytest.mark.parametrize("name, fmt", [("ta_universal_analysis.txt", "ta-universal-analysis"),
                                       ("netzsch_proteus_dma.txt", "csv")])
def test_temperature_step_exports_with_a_measured_temperature_per_row(name, fmt):
    ds = _quiet(DATA / "names" / name)
    assert ds.attrs["source_format"] == fmt and ds.attrs["deformation"] == "tensile"
    assert ds.temperature.values.tolist() == [-10.0, 0.0, 10.0]      # one isotherm per sweep, not per row
    assert "one isotherm per frequency sweep (3 in all)" in ds.attrs["reader_notes"]
    np.testing.assert_allclose(ds.frequency, truth.FREQS[:5], rtol=1e-5)
    for i, t in enumerate((-10.0, 0.0, 10.0)):
        ref = np.array([truth.moduli(f, t) for f in truth.FREQS[:5]]) * 1e6
        np.testing.assert_allclose(ds.storage_modulus[i], ref[:, 0], rtol=1e-6)
        np.testing.assert_allclose(ds.loss_modulus[i], ref[:, 1], rtol=1e-6)
        np.testing.assert_allclose(ds.measured_temperature[i], t + 0.15 * (-1.0) ** np.arange(5))


def test_master_curve_over_log_omega_with_re_and_im_e():
    ds = fricxr.io.read_master_curve(DATA / "names" / "master_log_omega_re_im.txt")
    assert ds.attrs["reference_temperature"] == 0.0 and ds.attrs["deformation"] == "tensile"
    f = 10 ** (-4 + 0.5 * np.arange(25))
    np.testing.assert_allclose(ds.frequency, f, rtol=1e-8)                      # log10 ω [rad/s] -> Hz
    ref = np.array([truth.moduli(x, 0.0) for x in f]) * 1e6
    np.testing.assert_allclose(ds.storage_modulus, ref[:, 0], rtol=1e-8)
    np.testing.assert_allclose(ds.loss_modulus, ref[:, 1], rtol=1e-8)


def test_mastercurve_runner_expands_patterns_and_needs_three_isotherms(tmp_path):
    from fricxr.errors import FricxrError
    from fricxr.pipeline.runners import _expand_patterns, run_mastercurve

    assert _expand_patterns([str(GABO / "T*.txt")]) == sorted(GABO.glob("T*.txt"))
    with pytest.raises(ReadError, match="no file matches"):
        _expand_patterns([str(tmp_path / "X*.txt")])
    with pytest.raises(FricxrError, match="at least 3"):
        run_mastercurve([GABO / "T+10.txt", GABO / "T+20.txt"], tmp_path / "out")
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_only_a_measured_temperature_gives_one_isotherm_per_sweep():
    ds = _quiet(DATA / "gabo_tr_only_T-10.txt")
    assert ds.temperature.values.tolist() == [-10.0] and ds.sizes["frequency"] == 10
    np.testing.assert_allclose(ds.measured_temperature[0], [-9.9 if i % 2 == 0 else -10.1 for i in range(10)])
    ref = np.array([truth.moduli(f, -10.0) for f in truth.FREQS]) * 1e6
    np.testing.assert_allclose(ds.storage_modulus[0], ref[:, 0], rtol=1e-5)


def test_malvern_like_long_names_semicolons_and_decimal_commas():
    ds = fricxr.io.read_dma(DATA / "names" / "malvern_rspace.csv")
    assert ds.attrs["deformation"] == "shear" and ds.temperature.values.tolist() == [20.0, 40.0]
    for i, t in enumerate((20.0, 40.0)):
        ref = np.array([truth.moduli(f, t) for f in truth.FREQS[:4]]) * 1e6 / 3
        np.testing.assert_allclose(ds.storage_modulus[i], ref[:, 0], rtol=1e-7)
        np.testing.assert_allclose(ds.loss_modulus[i], ref[:, 1], rtol=1e-7)
