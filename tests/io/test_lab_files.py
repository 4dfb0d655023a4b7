"""Readers take the files labs export (issue 11): preambles, '#' headers, encodings, log10 columns,
linear aT, headerless columns, cut files.  Test files: tests/io/data (made by hand, see each test)."""

import warnings
from pathlib import Path

import numpy as np
import pytest

from fricxr.errors import DataQualityWarning, ReadError, SchemaError, UnitError
from fricxr.io import read_dma, read_friction, read_master_curve, read_profile, read_shift_table
from fricxr.io import _encoding

DATA = Path(__file__).parent / "data"
X = np.arange(200) * 0.05  # mm, the grid of both profile files


def _quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        return fn(*a, **k)


def _heights():
    """Heights [um] of the profile files, read back from the plain preamble file with numpy."""
    return np.loadtxt(DATA / "profile_preamble.txt", skiprows=6)[:, 1]


def test_profile_with_metadata_preamble():
    ds = read_profile(DATA / "profile_preamble.txt")
    np.testing.assert_allclose(ds.x.values, X * 1e-3, rtol=1e-12)
    np.testing.assert_allclose(ds.height.values, _heights() * 1e-6, rtol=1e-12)
    assert ds.x.attrs["units"] == "m" and ds.height.attrs["units"] == "m"
    assert ds.attrs["meta_name"] == "replica road R2" and ds.attrs["meta_n"] == "200"
    assert ds.attrs["meta_dx"] == "0.05 mm" and ds.attrs["dx"] == pytest.approx(5e-5, rel=1e-9)


def test_profile_cp949_korean_header():
    ds = read_profile(DATA / "profile_cp949.csv")
    assert ds.attrs["encoding"] == "cp949" and ds.attrs["meta_측정"] == "도로 A"
    np.testing.assert_allclose(ds.height.values, _heights() * 1e-6, rtol=1e-12)
    # decoded as Latin-1 the unit is garbled: the message names encoding=
    with pytest.raises(UnitError, match=r"unknown unit '¥ìm'.*encoding='cp949'"):
        read_profile(DATA / "profile_cp949.csv", encoding="latin-1")


def test_profile_utf16_and_headerless_columns(tmp_path):
    rows = "".join(f"{a:.2f} {b:.4f}\n" for a, b in zip(X, _heights()))
    for enc in ("utf-16", "utf-16-be", "utf-8-sig"):
        p = tmp_path / f"p_{enc}.txt"
        p.write_bytes(("# x (mm)  z (um)\n" + rows).encode(enc))
        ds = read_profile(p)
        np.testing.assert_allclose(ds.height.values, _heights() * 1e-6, rtol=1e-12)
    p = tmp_path / "bare.txt"
    p.write_text(rows)
    with pytest.raises(UnitError, match="x_unit="):
        read_profile(p)
    ds = read_profile(p, columns=["x", "height"], x_unit="mm", height_unit="µm")
    np.testing.assert_allclose(ds.x.values, X * 1e-3, rtol=1e-12)
    p3 = tmp_path / "three.txt"
    p3.write_text("".join(f"{k} {a:.2f} {b:.4f}\n" for a, b in zip(X, _heights()) for k in (7,)))
    ds = read_profile(p3, columns=["ignored", "x", "height"], x_unit="mm", height_unit="um")
    np.testing.assert_allclose(ds.height.values, _heights() * 1e-6, rtol=1e-12)


def test_master_curve_utf16_comment_header_and_tref():
    mc = read_master_curve(DATA / "master_utf16.txt")
    assert mc.attrs["reference_temperature"] == 40.0
    assert "preamble" in mc.attrs["reference_temperature_source"] and mc.attrs["encoding"] == "utf-16"
    f = np.logspace(-2, 6, 25)
    np.testing.assert_allclose(mc.frequency.values, f, rtol=1e-6)
    e1 = 1e6 + 1e9 * (f / 1e4) ** 0.6 / (1 + (f / 1e4) ** 0.6)
    np.testing.assert_allclose(mc.storage_modulus.values, e1, rtol=1e-6)
    assert mc.attrs["deformation"] == "tensile"


def test_master_curve_reference_temperature_from_shift_table_beside_it():
    mc = read_master_curve(DATA / "compound_B_master.csv")
    assert mc.attrs["reference_temperature"] == pytest.approx(39.96, abs=1e-12)
    assert "compound_B_shifts.csv" in mc.attrs["reference_temperature_source"]
    assert float(mc.storage_modulus[0]) == pytest.approx(1e6 + 1e9 * 10 ** -3.6 / (1 + 10 ** -3.6), rel=1e-5)
    again = read_master_curve(DATA / "compound_B_master.csv", shifts=DATA / "compound_B_shifts.csv")
    assert again.attrs["reference_temperature"] == pytest.approx(39.96, abs=1e-12)


def test_shift_table_linear_aT_and_tref_where_aT_is_one():
    sh = read_shift_table(DATA / "compound_B_shifts.csv")
    T = np.array([-20.0, 0.0, 20.0, 39.96, 60.0, 80.0])
    expected = -8.86 * (T - 39.96) / (101.6 + T - 39.96)
    np.testing.assert_allclose(sh.log_aT.values, expected, rtol=1e-5, atol=1e-6)
    assert sh.attrs["reference_temperature"] == pytest.approx(39.96, abs=1e-12)
    assert "aT = 1" in sh.attrs["reference_temperature_source"]
    # the same numbers stated as log10 with log=True are taken as they are
    raw = read_shift_table(DATA / "compound_B_shifts.csv", log=True, reference_temperature=39.96)
    np.testing.assert_allclose(raw.log_aT.values, np.genfromtxt(DATA / "compound_B_shifts.csv", delimiter=",",
                                                                  skip_header=1)[:, 1], rtol=1e-12)


def test_shift_table_interpolated_reference_and_log_names(tmp_path):
    p = tmp_path / "s.txt"
    p.write_text("# WLF C1: 8.86\n# C2 = 101.6 K\n# T [K]  log(aT)\n263.15 3.0\n283.15 1.0\n303.15 -1.0\n")
    with pytest.warns(DataQualityWarning, match="interpolated"):
        sh = read_shift_table(p)
    assert sh.attrs["reference_temperature"] == pytest.approx(20.0, abs=1e-9)
    np.testing.assert_allclose(sh.temperature.values, [-10.0, 10.0, 30.0], atol=1e-9)
    assert sh.attrs["wlf_C1"] == 8.86 and sh.attrs["wlf_C2"] == 101.6
    q = tmp_path / "lin.csv"
    q.write_text("T,aT\n10,-1\n20,1\n")
    with pytest.raises(ReadError, match="log=True"):
        read_shift_table(q)


def test_friction_log10_velocity_comment_header_latin1():
    fr = read_friction(DATA / "friction_log10v.txt")
    v = np.logspace(np.log10(0.05), np.log10(25), 12)
    np.testing.assert_allclose(fr.velocity.values, v, rtol=2e-5)
    np.testing.assert_allclose(fr.mu.values, 0.9 + 0.4 * np.exp(-np.log10(v) ** 2), atol=1e-5)
    assert "log10" in fr.attrs["velocity_column"] and fr.attrs["encoding"] == "latin-1"


def test_friction_headerless_with_keywords(tmp_path):
    p = tmp_path / "f.txt"
    p.write_text("".join(f"{lv:.3f} {0.5 + lv / 10:.3f}\n" for lv in (-2.0, -1.0, 0.0, 1.0)))
    with pytest.raises(ReadError, match="columns="):
        read_friction(p)
    fr = read_friction(p, columns=["velocity", "mu"], log_velocity=True)
    np.testing.assert_allclose(fr.velocity.values, [0.01, 0.1, 1.0, 10.0], rtol=1e-12)
    fr = read_friction(p, columns=["log10 v", "mu"], velocity_unit="mm/s")
    np.testing.assert_allclose(fr.velocity.values, [1e-5, 1e-4, 1e-3, 1e-2], rtol=1e-12)
    with pytest.raises(ReadError, match="log_velocity=True"):
        read_friction(p, columns=["velocity", "mu"], velocity_unit="m/s")


def test_dma_headerless_with_columns_and_log_frequency(tmp_path):
    ds = read_dma(DATA / "dma_headerless.txt", columns=["temperature", "frequency", "E'", "E''"],
                  units={"temperature": "degC", "frequency": "Hz", "modulus": "Pa"}, reference_temperature=20.0)
    assert ds.sizes == {"temperature": 3, "frequency": 3} and ds.attrs["reference_temperature"] == 20.0
    assert float(ds.storage_modulus.sel(temperature=20.0, frequency=10.0)) == pytest.approx(1e6 * 11 / 2, rel=1e-6)
    p = tmp_path / "log.csv"
    p.write_text("# T (°C), log10 f (Hz), G' (MPa), G'' (MPa)\n" + "".join(
        f"{t},{lf},{1 + lf},{0.1}\n" for t in (0, 20) for lf in (-1, 0, 1)))
    ds = read_dma(p)
    np.testing.assert_allclose(ds.frequency.values, [0.1, 1.0, 10.0], rtol=1e-12)
    np.testing.assert_allclose(ds.storage_modulus.sel(temperature=0.0).values, [0.0, 1e6, 2e6], atol=1e-6)
    assert ds.attrs["deformation"] == "shear"


def test_cut_last_number_warns_and_is_dropped():
    with pytest.warns(DataQualityWarning, match="cut off"):
        sh = read_shift_table(DATA / "shifts_cut.csv", reference_temperature=40.0)
    assert sh.temperature.values.tolist() == [0, 10, 20, 30, 40, 50, 60, 70]
    assert "dropped" in sh.attrs["reader_notes"]


def test_trios_with_trailing_non_utf8_bytes(tmp_path):
    src = Path(__file__).parents[2] / "datasets" / "ares_3m468mp" / "test_frequency_sweep_tts_ARES.txt"
    p = tmp_path / "ares.txt"
    p.write_bytes(src.read_bytes() + b"\xff\xfe\x93")
    with pytest.warns(DataQualityWarning, match="not valid utf-8"):
        ds = _quiet_not(read_dma, p)
    ref = _quiet(read_dma, src)
    np.testing.assert_array_equal(ds.storage_modulus.values, ref.storage_modulus.values)


def _quiet_not(fn, *a):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*masked to NaN")
        return fn(*a)


@pytest.mark.parametrize("text, enc", [("x (µm),z (µm)\n", "latin-1"), ("x (µm),z (µm)\n", "cp1252"),
                                       ("위치 (μm),높이 (μm)\n", "euc-kr"), ("x (°C),– €\n", "cp1252")])
def test_encoding_detection(text, enc):
    body = text + "1,2\n" * 30
    got, used = _encoding.decode_bytes(body.encode(enc), "f")
    # latin-1 and cp1252 agree on bytes 0xA0-0xFF; cp1252 is chosen only for bytes 0x80-0x9F
    allowed = {"latin-1", "cp1252"} if enc in ("latin-1", "cp1252") and "€" not in text else {enc.replace("euc-kr", "cp949")}
    assert got == body and used in allowed


def test_messages_for_profiles(tmp_path):
    p = tmp_path / "dup.csv"
    p.write_text("x,z\nmm,mm\n" + "".join(f"{i % 15},{i}\n" for i in range(20)))
    with pytest.raises(SchemaError, match=r"5 x position\(s\) appear more than once \(first: 0, 0.001, 0.002"):
        read_profile(p)
    q = tmp_path / "zigzag.csv"
    q.write_text("x,z\nmm,mm\n" + "".join(f"{x},{i}\n" for i, x in enumerate([0, 1, 2, 3, 2.5] + list(range(4, 20)))))
    with pytest.raises(SchemaError, match=r"row 5 has x = 0.0025 m after 0.003 m"):
        read_profile(q)
    r = tmp_path / "backwards.csv"
    r.write_text("x,z\nmm,mm\n" + "".join(f"{19 - i},{i}\n" for i in range(20)))
    ds = read_profile(r)
    assert ds.attrs["reversed"] == 1 and float(ds.height[0]) == pytest.approx(19e-3)


def test_unknown_encoding_names_the_keyword(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text("x,z\nmm,mm\n1,2\n2,3\n")
    with pytest.raises(ReadError, match="unknown encoding 'klingon'.*encoding="):
        read_profile(p, encoding="klingon")
    p.write_bytes("x,z\nµm,µm\n1,2\n2,3\n".encode("latin-1"))
    with pytest.raises(ReadError, match="cannot be decoded as 'utf-8'.*encoding="):
        read_profile(p, encoding="utf-8")


def test_single_column_of_heights_with_spacing_in_preamble(tmp_path):
    p = tmp_path / "h.txt"
    p.write_text("Profile: tread replica\nN: 40\ndx: 0.5 mm\nunit: um\n" + "".join(f"{k}\n" for k in range(1, 41)))
    ds = read_profile(p)
    np.testing.assert_allclose(ds.x.values, np.arange(40) * 5e-4, rtol=1e-12)
    np.testing.assert_allclose(ds.height.values, np.arange(1, 41) * 1e-6, rtol=1e-12)
    assert ds.attrs["meta_profile"] == "tread replica" and "dx = 0.5 mm" in ds.attrs["reader_notes"]
    q = tmp_path / "short.txt"
    q.write_text("N: 50\ndx: 0.5 mm\nunit: um\n" + "".join(f"{k}\n" for k in range(1, 41)))
    with pytest.warns(DataQualityWarning, match="announces n = 50 points but the file holds 40"):
        read_profile(q)
    r = tmp_path / "nodx.txt"
    r.write_text("unit: um\n" + "".join(f"{k}\n" for k in range(1, 41)))
    with pytest.raises(ReadError, match="dx: 0.01 mm"):
        read_profile(r)


@pytest.mark.parametrize("reader, name", [(read_profile, "p.csv"), (read_dma, "d.csv"), (read_friction, "f.csv"),
                                          (read_shift_table, "s.csv"), (read_master_curve, "m.csv"),
                                          (read_dma, "d.xls")])
def test_unreadable_file_is_a_read_error(reader, name, tmp_path, monkeypatch):
    p = tmp_path / name
    p.write_text("x,z\n1,2\n")

    def deny(self):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(type(p), "read_bytes", deny)
    with pytest.raises(ReadError, match="permission denied"):
        reader(p)
    with pytest.raises(ReadError, match="no such directory"):
        reader(tmp_path / "missing_dir" / name)


def test_master_curve_headerless_three_columns(tmp_path):
    f = np.logspace(-1, 3, 9)
    p = tmp_path / "mc.dat"
    p.write_text("".join(f"{a:.6e}\t{2 + np.log10(a):.6f}\t{0.5:.6f}\n" for a in f))
    with pytest.raises(ReadError, match="columns="):
        read_master_curve(p, reference_temperature=20.0)
    mc = read_master_curve(p, columns=["frequency", "G'", "G''"], units={"frequency": "rad/s", "modulus": "MPa"},
                           reference_temperature=20.0)
    np.testing.assert_allclose(mc.frequency.values, f / (2 * np.pi), rtol=1e-6)
    np.testing.assert_allclose(mc.storage_modulus.values, (2 + np.log10(f)) * 1e6, rtol=1e-6)
    assert mc.attrs["deformation"] == "shear" and mc.storage_modulus.attrs["units"] == "Pa"


def test_cut_inside_a_nan_cell(tmp_path):
    p = tmp_path / "cut.csv"
    p.write_text("x,z\nmm,um\n" + "".join(f"{i},NaN\n" for i in range(30)) + "30,1.5\n31,Na")
    with pytest.warns(DataQualityWarning, match="looks cut off"):
        ds = read_profile(p)
    assert ds.sizes["x"] == 31 and float(ds.height[-1]) == pytest.approx(1.5e-6)
