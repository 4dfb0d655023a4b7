"""Bad input: each case gives a clear FricxrError (naming file/variable, problem, fix) or a warning; nothing lost."""

import json
import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import DataQualityWarning, FricxrError, ReadError, SchemaError, UnitError
from fricxr.io import open_dataset, read_dma, read_friction, read_profile, read_shift_table, to_netcdf

HEAD = "temperature,frequency,storage_modulus,loss_modulus\ndegC,Hz,MPa,MPa\n"


def _rows(temps=(0, 20), freqs=(0.1, 1.0, 10.0)):
    return "".join(f"{t},{f},{1 + i + t / 10},{0.1 + i / 10}\n" for t in temps for i, f in enumerate(freqs))


def _w(tmp_path, text, name="in.csv", encoding="utf-8"):
    p = tmp_path / name
    p.write_bytes(text.encode(encoding))
    return p


READERS = [read_dma, read_profile, read_friction, read_shift_table, open_dataset]


@pytest.mark.parametrize("reader", READERS)
def test_empty_file(tmp_path, reader):
    p = _w(tmp_path, "", "empty.dat")
    with pytest.raises(ReadError, match=r"empty\.dat: the file is empty.*re-export"):
        reader(p)


@pytest.mark.parametrize("reader", READERS)
def test_missing_file(tmp_path, reader):
    with pytest.raises(ReadError, match=r"nothere\.csv: no such file; check the path"):
        reader(tmp_path / "nothere.csv")


@pytest.mark.parametrize("reader", READERS)
def test_directory_instead_of_file(tmp_path, reader):
    with pytest.raises(ReadError, match="is a directory, not a file"):
        reader(tmp_path)


def test_whitespace_only(tmp_path):
    with pytest.raises(ReadError, match="only white space"):
        read_dma(_w(tmp_path, "\n\n  \n"), format="csv")


def test_wrong_delimiter(tmp_path):
    p = _w(tmp_path, HEAD.replace(",", "|") + _rows().replace(",", "|"), "pipes.csv")
    with pytest.raises(ReadError, match=r"pipes\.csv: cannot find the column delimiter"):
        read_dma(p, deformation="shear")
    with pytest.raises(ReadError, match=r"one column for the delimiter"):
        read_friction(_w(tmp_path, "velocity;mu\n0.1;0.5\n"), delimiter=",")


def test_decimal_comma_files_read_as_their_decimal_point_twins(tmp_path):
    """European exports: ';' or tab columns with decimal commas give the values of the '.' file."""
    plain = read_dma(_w(tmp_path, HEAD + _rows(), "plain.csv"), deformation="shear")
    for name, sep in (("semicolon.csv", ";"), ("tabs.txt", "\t")):
        text = HEAD.replace(",", sep) + _rows().replace(",", sep).replace(".", ",")
        comma = read_dma(_w(tmp_path, text, name), deformation="shear")
        xr.testing.assert_equal(comma, plain)
        assert "decimal commas" in comma.attrs["reader_notes"]
    friction = read_friction(_w(tmp_path, "velocity;mu\nm/s;1\n0,001;0,55\n0,01;0,61\n0,1;0,72\n", "mu.csv"))
    np.testing.assert_array_equal(friction["mu"].values, [0.55, 0.61, 0.72])
    profile = read_profile(_w(tmp_path, "x  height\nmm  um\n" + "".join(f"{i * 0.01:.2f}  {np.sin(i):.4f}\n"
                                                                           .replace(".", ",") for i in range(64)),
                              "profile.txt"))
    np.testing.assert_allclose(profile["height"].values, np.round(np.sin(np.arange(64)), 4) * 1e-6, rtol=1e-12)
    np.testing.assert_allclose(profile["x"].values, np.arange(64) * 1e-5, rtol=1e-12)


def test_decimal_comma_with_thousands_marks_is_a_clear_error(tmp_path):
    text = HEAD.replace(",", ";") + "0;0,1;1.234,5;0,1\n0;1;1.300,5;0,2\n20;0,1;1.100,0;0,3\n"
    with pytest.raises(ReadError, match=r"is not a number"):
        read_dma(_w(tmp_path, text), deformation="shear")


def test_missing_units_row(tmp_path):
    p = _w(tmp_path, HEAD.split("\n")[0] + "\n" + _rows(), "nounits.csv")
    with pytest.raises(UnitError, match=r"nounits\.csv: column 'frequency' \(frequency\) has no unit.*units="):
        read_dma(p, deformation="shear")
    ds = read_dma(p, deformation="shear", units={"temperature": "degC", "frequency": "Hz", "modulus": "Pa"})
    assert ds.sizes == {"temperature": 2, "frequency": 3}


def test_unknown_unit(tmp_path):
    p = _w(tmp_path, HEAD.replace("MPa,MPa", "megapascal-ish,MPa") + _rows(), "badunit.csv")
    with pytest.raises(UnitError, match=r"badunit\.csv.*storage_modulus.*unknown unit 'megapascal-ish'"):
        read_dma(p, deformation="shear")
    q = _w(tmp_path, HEAD.replace("degC,Hz", "degC,m") + _rows(), "wrongdim.csv")
    with pytest.raises(UnitError, match=r"wrongdim\.csv.*'m' is not convertible to the canonical unit 'Hz'"):
        read_dma(q, deformation="shear")


def test_duplicated_temperatures(tmp_path):
    # two blocks with the same nominal temperature (Set column)
    text = "T,f,E_stor,E_loss,Set\nC,Hz,MPa,MPa,-\n" + "".join(
        f"{t},{f},{10 - b},{1},{b}\n" for b, t in enumerate((20.1, 19.9)) for f in (0.1, 1, 10))
    with pytest.raises(SchemaError, match=r"duplicated isotherm temperature\(s\) \[20.0\].*temperature_resolution"):
        read_dma(_w(tmp_path, text, "dup.csv"))
    ds = read_dma(_w(tmp_path, text, "dup.csv"), temperature_resolution=0.1)
    np.testing.assert_allclose(ds.temperature, [19.9, 20.1])
    # the same (T, f) twice in a long CSV
    with pytest.raises(SchemaError, match=r"has the frequency 1 Hz more than once"):
        read_dma(_w(tmp_path, HEAD + _rows() + "20,1.0,5,0.5\n"), deformation="shear")


def test_non_monotonic_frequency(tmp_path):
    rows = _rows().splitlines()
    shuffled = "\n".join([rows[1], rows[0], rows[2]] + rows[3:]) + "\n"
    with pytest.warns(DataQualityWarning, match=r"not monotonic within the isotherm\(s\) \[0.0\].*none dropped"):
        ds = read_dma(_w(tmp_path, HEAD + shuffled), deformation="shear")
    assert ds.sizes == {"temperature": 2, "frequency": 3} and not ds.storage_modulus.isnull().any()
    np.testing.assert_allclose(ds.storage_modulus.sel(temperature=0), [1e6, 2e6, 3e6])
    bad = ds.isel(frequency=[1, 0, 2])
    with pytest.raises(SchemaError, match="'frequency' is not monotonic; sort it"):
        fricxr.validate(bad, "dma_sweep")


def test_nan_and_inf_moduli(tmp_path):
    text = HEAD + _rows().replace("0,1.0,2.0,0.2", "0,1.0,NaN,0.2").replace("20,10.0,5.0,0.30000000000000004",
                                                                           "20,10.0,inf,0.3")
    assert "inf" in text and "NaN" in text
    with pytest.warns(DataQualityWarning, match=r"storage_modulus = inf at T = 20 degC, f = 10 Hz"):
        ds = read_dma(_w(tmp_path, text), deformation="shear")
    assert np.isnan(ds.storage_modulus.sel(temperature=0, frequency=1.0))  # NaN kept as mask
    assert np.isnan(ds.storage_modulus.sel(temperature=20, frequency=10.0))  # inf masked
    assert json.loads(ds.attrs["masked_points"])[0]["value"] == "inf"
    assert float(ds.loss_modulus.sel(temperature=20, frequency=10.0)) == pytest.approx(0.3e6)


def test_nan_coordinate(tmp_path):
    with pytest.raises(ReadError, match=r"frequency is missing \(NaN/inf\) in data row\(s\) \[2\]"):
        read_dma(_w(tmp_path, HEAD + "0,0.1,1,0.1\n0,NaN,2,0.2\n"), deformation="shear")
    with pytest.raises(ReadError, match=r"velocity missing, infinite or <= 0 in data row\(s\) \[1\]"):
        read_friction(_w(tmp_path, "velocity,mu\nm/s,1\ninf,0.5\n0.1,0.6\n"))


def test_negative_moduli(tmp_path):
    text = HEAD + _rows().replace("20,0.1,3.0,0.1", "20,0.1,-3.0,0.1")
    with pytest.warns(DataQualityWarning, match=r"storage_modulus = -3000000.0 at T = 20 degC, f = 0.1 Hz"):
        ds = read_dma(_w(tmp_path, text), deformation="shear")
    assert np.isnan(ds.storage_modulus.sel(temperature=20, frequency=0.1))
    assert json.loads(ds.attrs["masked_points"]) == [
        {"variable": "storage_modulus", "value": -3e6, "reason": "negative", "temperature": 20.0, "frequency": 0.1}]


def test_negative_mu_rejected(tmp_path):
    with pytest.raises(SchemaError, match=r"neg\.csv.*'mu' has negative values"):
        read_friction(_w(tmp_path, "velocity,mu\nm/s,1\n0.1,-0.5\n", "neg.csv"))


def test_short_profile(tmp_path):
    p = _w(tmp_path, "x,z\num,um\n" + "".join(f"{i},{i % 3}\n" for i in range(15)), "short.txt")
    with pytest.raises(SchemaError, match=r"short\.txt: only 15 profile points; at least 16"):
        read_profile(p)
    q = _w(tmp_path, "x,z\num,um\n" + "".join(f"{i},{i % 3}\n" for i in range(16)), "ok.txt")
    assert read_profile(q).sizes["x"] == 16


def test_all_nan_profile(tmp_path):
    p = _w(tmp_path, "x,z\nmm,mm\n" + "".join(f"{i},NaN\n" for i in range(40)), "allnan.txt")
    with pytest.raises(SchemaError, match=r"allnan\.txt: every height value is NaN"):
        read_profile(p)


def test_inf_height_masked(tmp_path):
    p = _w(tmp_path, "x,z\nmm,um\n" + "".join(f"{i},{'inf' if i == 5 else i % 3}\n" for i in range(20)))
    with pytest.warns(DataQualityWarning, match=r"height has 1 infinite value.*x = 0.005 m"):
        ds = read_profile(p)
    assert np.isnan(ds.height[5]) and int(ds.height.isnull().sum()) == 1


def test_truncated_netcdf(tmp_path):
    ds = fricxr.constructors.profile_dataset(np.arange(40.0), dx=1e-6)
    p = tmp_path / "p.nc"
    to_netcdf(ds, p)
    raw = p.read_bytes()
    (tmp_path / "cut.nc").write_bytes(raw[: len(raw) - 600])
    with pytest.raises(ReadError, match=r"cut\.nc: cannot be read as netCDF.*truncated"):
        open_dataset(tmp_path / "cut.nc")


def test_truncated_trios(ares, tmp_path):
    lines = ares.read_text(encoding="utf-8").split("\n")
    cut = "\n".join(lines[:-4]) + "\n" + lines[-4][:300]
    with pytest.warns(DataQualityWarning, match=r"Frequency sweep \(-40.0 °C\).*looks truncated"):
        ds = read_dma(_w(tmp_path, cut, "cut.txt"))
    assert ds.sizes["temperature"] == 20
    assert int(ds.storage_modulus.sel(temperature=-40).notnull().sum()) == 14  # 3 rows cut, one cut mid-row


def test_truncated_xls(pyvisco, tmp_path):
    raw = (pyvisco / "examples/freq_Eplexor_raw.xls").read_bytes()
    p = _w(tmp_path, "", "cut.xls")
    p.write_bytes(raw[:30000])
    with pytest.raises(ReadError, match=r"cut\.xls: cannot be read as an Excel \.xls workbook.*truncated"):
        read_dma(p)


def test_latin1_degree_sign(tmp_path):
    text = "T,f,G',G''\n°C,Hz,kPa,kPa\n" + _rows()
    p = _w(tmp_path, text, "latin.csv", encoding="latin-1")
    assert b"\xb0C" in p.read_bytes()
    ds = read_dma(p)
    assert ds.attrs["encoding"] == "latin-1" and ds.attrs["deformation"] == "shear"
    assert float(ds.storage_modulus[0, 0]) == 1e3
    q = _w(tmp_path, "x (µm),z (µm)\n" + "".join(f"{i},{i % 4}\n" for i in range(20)), "lat.txt", "latin-1")
    assert float(read_profile(q).height[1]) == pytest.approx(1e-6)


def test_binary_file_as_text(tmp_path):
    p = tmp_path / "blob.dat"
    p.write_bytes(bytes(range(256)) * 10)
    with pytest.raises(ReadError, match=r"blob\.dat: looks like a binary file"):
        read_profile(p)


def test_wrong_reader_for_file(ares, pyvisco):
    with pytest.raises(ReadError, match="cannot find the column delimiter"):
        read_profile(ares, format="text")
    with pytest.raises(ReadError, match=r"no 'Shiftlist' sheet"):
        read_shift_table(pyvisco / "examples/freq_Eplexor_raw.xls")
    with pytest.raises(ReadError, match="cannot find the column"):
        read_dma(pyvisco / "examples/freq_user_master__shift_factors.csv")


def test_all_errors_are_fricxr_errors():
    for cls in (ReadError, SchemaError, UnitError):
        assert issubclass(cls, FricxrError) and issubclass(cls, ValueError)


def test_not_a_dataset_to_netcdf(tmp_path):
    with pytest.raises(fricxr.FricxrTypeError, match="expected a Dataset"):
        to_netcdf(xr.DataArray([1.0]), tmp_path / "a.nc")


def test_garbage_cell_in_captif(captif, tmp_path):
    lines = (captif / "20211011_aylesbury_dec_station_1.dat").read_text().split("\n")
    lines[500] = lines[500].rsplit("\t", 1)[0] + "\tx.y"
    p = _w(tmp_path, "\n".join(lines), "garbage.dat")
    with pytest.raises(ReadError, match=r"garbage\.dat: line 501, column 'Depth \(mm\)': 'x.y' is not a number"):
        read_profile(p)


@pytest.mark.parametrize("value, match", [("40 degC", "not one number"), (float("nan"), "NaN or inf"),
                                          (-300.0, "outside"), ([20.0, 40.0], "not one number"), (True, "not one")])
def test_reference_temperature_argument_is_checked(tmp_path, value, match):
    # '40 degC' raised a raw ValueError from float(); NaN and -300 °C were stored as the master curve's T_ref
    curve = _w(tmp_path, "f (Hz),E' (MPa),E'' (MPa)\n0.1,1,0.1\n1,2,0.2\n10,3,0.3\n")
    shifts = _w(tmp_path, "T (°C),log_aT\n0,2\n20,0\n40,-2\n", name="s.csv")
    dma = _w(tmp_path, HEAD + _rows(), name="d.csv")
    for call in (lambda: fricxr.io.read_master_curve(curve, reference_temperature=value),
                 lambda: read_shift_table(shifts, reference_temperature=value),
                 lambda: read_dma(dma, reference_temperature=value)):
        with pytest.raises(FricxrError, match=match):
            call()


def test_reference_temperature_dataarray_with_units_is_converted(tmp_path):
    curve = _w(tmp_path, "f (Hz),E' (MPa),E'' (MPa)\n0.1,1,0.1\n1,2,0.2\n10,3,0.3\n")
    tref = xr.DataArray(104.0, attrs={"units": "degF"})
    ds = fricxr.io.read_master_curve(curve, reference_temperature=tref)
    assert ds.attrs["reference_temperature"] == pytest.approx(40.0)


def test_a_typographic_minus_in_cells_and_preambles_is_a_minus(tmp_path):
    # '−20' (U+2212) made whole tables unreadable ("looks like a decimal comma") and '# Tref: −10 °C' was not found
    ds = read_dma(_w(tmp_path, "T (°C),f (Hz),E' (MPa),E'' (MPa)\n\u221220,1,10,2\n\u221220,10,12,3\n"
                               "20,1,5,1\n20,10,6,1.5\n"))
    assert ds["temperature"].values.tolist() == [-20.0, 20.0]
    mu = read_friction(_w(tmp_path, "log10 v (m/s),mu\n\u22123,1\n\u22122,1.1\n\u22121,1.2\n", name="mu.csv"))
    assert np.allclose(mu["velocity"].values, [1e-3, 1e-2, 1e-1])
    curve = fricxr.io.read_master_curve(_w(tmp_path, "# T_ref: \u221210 °C\nf (Hz),E' (MPa),E'' (MPa)\n"
                                                      "0.1,1,0.1\n1,2,0.2\n10,3,0.3\n", name="m.csv"))
    assert curve.attrs["reference_temperature"] == -10.0


@pytest.mark.parametrize("sep", ["\t", ",", ";"])
def test_an_empty_last_cell_is_a_missing_value_not_a_shorter_table(tmp_path, sep):
    # '0,10,12,' (no loss modulus measured) looked like a 3-column row: the table start moved below it and the
    # reader answered "the table has no header row"
    rows = [["T (°C)", "f (Hz)", "E' (MPa)", "E'' (MPa)"], ["0", "1", "10", ""], ["0", "10", "12", ""],
            ["0", "100", "14", "4"], ["20", "1", "5", "1"], ["20", "10", "6", "1.5"], ["20", "100", "7", "2"]]
    ds = read_dma(_w(tmp_path, "\n".join(sep.join(r) for r in rows) + "\n"))
    assert np.array_equal(ds["loss_modulus"].values, [[np.nan, np.nan, 4e6], [1e6, 1.5e6, 2e6]], equal_nan=True)
    assert ds["storage_modulus"].values.tolist() == [[10e6, 12e6, 14e6], [5e6, 6e6, 7e6]]
    mu = read_friction(_w(tmp_path, sep.join(["v (m/s)", "mu"]) + "\n0.001" + sep + "1\n0.01" + sep + "\n0.1" + sep
                          + "1.2\n", name="mu.csv"))
    assert np.array_equal(mu["mu"].values.ravel(), [1.0, np.nan, 1.2], equal_nan=True)
    trailing = "".join(sep.join(r) + sep + "\n" for r in rows[:1] + [["0", "1", "10", "2"], ["0", "10", "12", "3"]])
    assert read_dma(_w(tmp_path, trailing, name="t.csv"))["loss_modulus"].values.tolist() == [[2e6, 3e6]]


@pytest.mark.parametrize("marker", ["null", "NULL", "#N/A", "#NA", "None", "---", "N/A", "-nan"])
@pytest.mark.parametrize("row", [0, 1, 4])
def test_missing_value_markers_read_as_nan_in_any_row(tmp_path, marker, row):
    # pandas' markers were NaN in the fast parser but "not a number" to the row search: in the first rows they
    # moved the table start ("cannot find the column(s)"), and a row opening with '#N/A' was dropped as a comment
    rows = [["0", "1", "10", "2"], ["0", "10", "12", "3"], ["0", "100", "14", "4"], ["20", "1", "5", "1"],
            ["20", "10", "6", "1.5"], ["20", "100", "7", "2"]]
    rows[row][3] = marker
    ds = read_dma(_w(tmp_path, "T (°C),f (Hz),E' (MPa),E'' (MPa)\n" + "\n".join(",".join(r) for r in rows) + "\n"))
    loss = ds["loss_modulus"].values.ravel()
    assert np.isnan(loss[row]) and np.isfinite(np.delete(loss, row)).all()
    rows[row][3] = "2"
    rows[row][0] = marker                      # a missing temperature: named, not a comment line skipped
    with pytest.raises(ReadError, match="temperature is missing"):
        read_dma(_w(tmp_path, "T (°C),f (Hz),E' (MPa),E'' (MPa)\n" + "\n".join(",".join(r) for r in rows) + "\n",
                    name="t.csv"))


@pytest.mark.parametrize("sep", ["\t", ",", ";"])
def test_an_empty_first_cell_is_named_as_a_missing_value(tmp_path, sep):
    # ',10,12,3' in the first data row was no data row: "the table has no header row (first data line 3 ...)"
    rows = [["", "1", "10", "2"], ["0", "10", "12", "3"], ["0", "100", "14", "4"], ["20", "1", "5", "1"]]
    path = _w(tmp_path, sep.join(["T (°C)", "f (Hz)", "E' (MPa)", "E'' (MPa)"]) + "\n"
              + "\n".join(sep.join(r) for r in rows) + "\n")
    with pytest.raises(ReadError, match=r"temperature is missing \(NaN/inf\) in data row\(s\) \[1\]"):
        read_dma(path)


@pytest.mark.parametrize("call, match", [
    (lambda p: read_dma(p, encoding=5), "encoding=5 is not an encoding name"),               # raw TypeError
    (lambda p: read_dma(p, units="MPa"), "units='MPa' is not a dict"),                       # raw ValueError
    (lambda p: read_dma(p, units={"modulus": 5}), "values unit strings"),
    (lambda p: fricxr.io.read_master_curve(p, units=["MPa"]), "is not a dict"),
    (lambda p: read_dma(p, temperature_resolution="2"), "temperature_resolution='2'"),       # raw TypeError
    (lambda p: read_dma(p, temperature_resolution=-1.0), "temperature_resolution=-1.0"),     # was accepted
    (lambda p: read_shift_table(p, temperature_resolution=float("nan")), "temperature_resolution=nan"),
    (lambda p: read_friction(p, aggregate="median"), "aggregate='median'"),                  # was ignored
    (lambda p: read_friction(p, units="mm/s"), "is not a dict"),
])
def test_reader_arguments_are_checked(tmp_path, call, match):
    path = _w(tmp_path, HEAD + _rows())
    with pytest.raises(FricxrError, match=match):
        call(path)


@pytest.mark.parametrize("columns", ["temperature,frequency,E',E''", [1, 2, 3, 4]])
def test_columns_must_be_a_list_of_names(tmp_path, columns):
    # a string was taken character by character ("columns=['T', ',', 'f', ...] names 10 columns")
    with pytest.raises(ReadError, match="must be a list of column names"):
        read_dma(_w(tmp_path, _rows()), columns=columns)
    with pytest.raises(ReadError, match="must be a list of column names"):
        read_profile(_w(tmp_path, "".join(f"{i},{i % 3}\n" for i in range(20)), name="p.csv"), columns=columns,
                     x_unit="mm", height_unit="um")


def test_a_row_with_more_cells_than_the_header_is_refused_not_cut(tmp_path):
    # a decimal comma in a comma-separated file ('1,2') made a row of 5 cells: the fast parser kept the first 4
    # and read E'' = 1 MPa instead of refusing the row
    rows = "0,1,10,2\n0,10,12,2\n0,100,12,2\n20,1,5,1\n20,10,5,1,2\n20,100,5,1\n"
    with pytest.raises(ReadError, match=r"line 6: 5 cells for 4 columns"):
        read_dma(_w(tmp_path, "T (°C),f (Hz),E' (MPa),E'' (MPa)\n" + rows))
    text = "x (mm) z (um)\n" + "".join(f"{i * 0.01:.2f} {'1 5' if i == 7 else 1}\n" for i in range(30))
    with pytest.raises(ReadError, match=r"line 9: 3 cells for 2 columns"):
        read_profile(_w(tmp_path, text, name="p.txt"))


@pytest.mark.parametrize("marker", ["NA", "#N/A", "null", ""])
def test_a_missing_mu_in_the_first_rows_of_a_friction_table(tmp_path, marker):
    # the friction reader's row search (text labels allowed) counted only float()-able cells: '0.001,NA' was no
    # data row and the table "had no header row"
    path = _w(tmp_path, f"v (m/s),mu\n0.001,{marker}\n0.01,1.1\n0.1,1.2\n", name="mu.csv")
    mu = read_friction(path)
    assert np.array_equal(mu["mu"].values.ravel(), [np.nan, 1.1, 1.2], equal_nan=True)


def test_read_profile_of_an_instrument_map_points_to_read_topography(tmp_path):
    import zipfile

    with zipfile.ZipFile(tmp_path / "scan.x3p", "w") as z:
        z.writestr("main.xml", "<ISO5436_2/>")
    (tmp_path / "scan.sur").write_bytes(b"DIGITAL SURF\x00\x00" + bytes(range(256)) * 4)
    for name in ("scan.x3p", "scan.sur"):
        with pytest.raises(ReadError, match="read_topography"):
            read_profile(tmp_path / name)
    utf16 = _w(tmp_path, "x (mm),z (µm)\n" + "".join(f"{i * 0.01:.2f},{i % 3}\n" for i in range(20)),
               name="u16.csv", encoding="utf-16-le")                 # UTF-16 without BOM stays text
    assert read_profile(utf16)["height"].size == 20


@pytest.mark.parametrize("resample", [False, True])
def test_a_missing_x_position_is_named(tmp_path, resample):
    # with resample=True the row silently became a dropout; without it a "not uniform (dx from nan to nan)"
    # warning came before the error
    text = "x (mm),z (µm)\n" + "".join(f"{'nan' if i == 5 else f'{i * 0.01:.2f}'},{i % 3}\n" for i in range(30))
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataQualityWarning)
        with pytest.raises(SchemaError, match=r"x is missing \(NaN/inf\) in data row\(s\) \[6\]"):
            read_profile(_w(tmp_path, text), resample=resample)


def test_repeated_preamble_keys_and_many_samples(tmp_path):
    # the numbering of repeated preamble keys searched from 2 for every line (quadratic: 200k 'note:' lines
    # never finished), and the friction grid looked every sample label up in a fresh list (quadratic in samples)
    from fricxr.io._table import _meta

    assert _meta(["note: a", "note: b", "note_2: c", "note: d"]) == {"note": "a", "note_2": "b", "note_2_2": "c",
                                                                    "note_3": "d"}
    assert len(_meta(["note: x"] * 3000)) == 3000
    rows = "".join(f"0.{i % 9 + 1},{i % 5},s{i}\n" for i in range(3000))
    ds = read_friction(_w(tmp_path, "v (m/s),mu,sample\n" + rows, name="cases.csv"))
    assert ds.sizes["sample"] == 3000 and float(ds["mu"].sel(sample="s7", velocity=0.8)) == 2.0


@pytest.mark.parametrize("text", ["T (°C),f (Hz),E' (MPa),E'' (MPa)\n-1000,1,1,1\n-1000,10,1,1\n20,1,1,1\n20,10,1,1\n",
                                  "T (K),f (Hz),E' (MPa),E'' (MPa)\n-5,1,1,1\n-5,10,1,1\n300,1,1,1\n300,10,1,1\n"])
def test_dma_temperatures_below_absolute_zero_are_refused(tmp_path, text):
    # -1000 °C and -5 K were read as isotherms without a word
    with pytest.raises(ReadError, match="absolute zero"):
        read_dma(_w(tmp_path, text))


def test_shift_table_temperatures_below_absolute_zero_are_refused(tmp_path):
    with pytest.raises(ReadError, match="absolute zero"):
        read_shift_table(_w(tmp_path, "T (K),log_aT\n-10,2\n293.15,0\n313.15,-2\n"))


def test_a_wide_table_without_the_needed_columns_gives_a_bounded_message(tmp_path):
    path = _w(tmp_path, ",".join(f"c{i}" for i in range(1000)) + "\n" + ",".join("1" for _ in range(1000)) + "\n")
    with pytest.raises(ReadError, match=r"\.\.\. \(1000 columns\)") as caught:
        read_dma(path)
    assert len(str(caught.value)) < 1000


def test_an_implausible_friction_coefficient_is_flagged(tmp_path):
    # mu = 1e6 (another quantity, or percent without its unit) was read without a word
    with pytest.warns(DataQualityWarning, match="above 10"):
        ds = read_friction(_w(tmp_path, "v (m/s),mu\n0.1,150\n1,1\n2,1\n", name="mu.csv"))
    assert ds.attrs["flag_mu_implausible"] == 1 and float(ds["mu"].max()) == 150.0
    ok = read_friction(_w(tmp_path, "v (m/s),mu (%)\n0.1,100\n1,110\n2,120\n", name="pc.csv"))
    assert ok.attrs["flag_mu_implausible"] == 0 and np.allclose(ok["mu"].values.ravel(), [1.0, 1.1, 1.2])
