"""Units and meanings from the column names people write, encodings, friction preambles, PSD headers.

The files under tests/io/data/names were written by tests/io/data/_make_reader_files.py from
closed forms; the expected numbers here come from the same closed forms, not from the reader.
"""

import importlib.util
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import fricxr
from fricxr.errors import DataQualityWarning, ReadError
from fricxr.io._columns import describe_column

DATA = Path(__file__).parent / "data"
NAMES = DATA / "names"
_spec = importlib.util.spec_from_file_location("_make_reader_files", DATA / "_make_reader_files.py")
truth = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(truth)


@pytest.mark.parametrize("name, key, unit, log, condition", [
    ("Distance_m", "distance", "m", None, None),
    ("Profile_mm", "profile", "mm", None, None),
    ("x in µm", "x", "µm", None, None),
    ("z / nm", "z", "nm", None, None),
    ("v/(m/s)", "v", "m/s", None, None),
    ("E' Storage Modulus (MPa)", "e'_storage_modulus", "MPa", None, None),
    ("X(μm)", "x", "μm", None, None),
    ("E' (Pa)", "e'", "Pa", None, None),
    ("E'' [MPa]", "e''", "MPa", None, None),
    ('E"', 'e"', None, None, None),
    ("log10(v_m/s)", "v", "m/s", "log10", None),
    ("log10(v/(m/s))", "v", "m/s", "log10", None),
    ("log v", "v", None, "log10", None),
    ("lg f", "f", None, "log10", None),
    ("log10(f/Hz)", "f", "Hz", "log10", None),
    ("log10(C/m^4)", "c", "m^4", "log10", None),
    ("ln f", "f", None, "ln", None),
    ("velocity_m_s", "velocity", "m/s", None, None),
    ("v_mm/s", "v", "mm/s", None, None),
    ("mu_dry", "mu", None, None, "dry"),
    ("μ wet", "μ", None, None, "wet"),
    ("mu (wet)", "mu", None, None, "wet"),
    ("X (µm) dry", "x", "µm", None, "dry"),
    ("tan_delta", "tan_delta", None, None, None),     # 'delta' is no unit
    ("mu_s", "mu_s", None, None, None),               # static friction, not mu in seconds
    ("e_stor", "e_stor", None, None, None),
    ("m/s", "m/s", None, None, None),                 # a unit alone is not split into a name and a unit
])
def test_describe_column(name, key, unit, log, condition):
    d = describe_column(name)
    assert (d.key, d.unit, d.log, d.condition) == (key, unit, log, condition)


X_M = {"um": np.array(truth.X) * 1e-6, "m": np.array(truth.X)}
Z_M = {"um": np.array(truth.Z) * 1e-6, "mm": np.array(truth.Z) * 1e-3}


@pytest.mark.parametrize("name, xu, zu", [
    ("distance_m_profile_mm.csv", "m", "mm"),
    ("x_in_um.txt", "um", "um"),
    ("units_line.txt", "um", "um"),
    ("xz_cp949.csv", "um", "um"),
])
def test_profile_units_from_names_and_units_line(name, xu, zu):
    ds = fricxr.io.read_profile(NAMES / name)
    np.testing.assert_allclose(ds.x, X_M[xu], rtol=1e-12)
    np.testing.assert_allclose(ds.height, Z_M[zu], rtol=1e-12, atol=1e-20)


def test_columns_keeps_the_units_the_header_states():
    ds = fricxr.io.read_profile(NAMES / "distance_m_profile_mm.csv", columns=["x", "height"])
    np.testing.assert_allclose(ds.x, X_M["m"], rtol=1e-12)
    np.testing.assert_allclose(ds.height, Z_M["mm"], rtol=1e-12, atol=1e-20)
    assert "units of the header kept" in ds.attrs["reader_notes"]
    # a unit in the new name wins over the header's
    ds = fricxr.io.read_profile(NAMES / "distance_m_profile_mm.csv", columns=["x (mm)", "height"])
    np.testing.assert_allclose(ds.x, X_M["m"] * 1e-3, rtol=1e-12)


@pytest.mark.parametrize("name, encoding", [
    ("enc_cp949.csv", "cp949"), ("enc_euckr.csv", "cp949"), ("enc_shiftjis.csv", "cp932"),
    ("enc_cp1252_dash.csv", "cp1252"), ("enc_latin1.csv", "latin-1"), ("enc_cp1252.csv", "latin-1"),
    ("enc_utf16le_nobom.csv", "utf-16-le"), ("enc_utf16be_nobom.csv", "utf-16-be"),
])
def test_micro_degree_and_superscript_decode_in_every_encoding(name, encoding):
    ds = fricxr.io.read_profile(NAMES / name)
    assert ds.attrs["encoding"] == encoding     # cp1252 without bytes 0x80-0x9F is the same text as latin-1
    np.testing.assert_allclose(ds.x, X_M["um"], rtol=1e-12)
    np.testing.assert_allclose(ds.height, Z_M["um"], rtol=1e-12, atol=1e-20)
    pre = " ".join(f"{k} {v}" for k, v in ds.attrs.items() if k.startswith("meta_"))
    assert "20 °C" in pre
    assert ("mm²" in pre) != (name == "enc_shiftjis.csv")
    if name == "enc_shiftjis.csv":
        assert "試料" in pre and "測定" in pre


def test_dma_units_in_long_names_quoted_names_and_log_frequency():
    for name in ("dma_long_names.csv", "dma_quoted.csv"):
        ds = fricxr.io.read_dma(NAMES / name)
        assert ds.attrs["deformation"] == "tensile"
        np.testing.assert_allclose(ds.temperature, [-10.0, 0.0, 10.0])
        np.testing.assert_allclose(ds.frequency, truth.FREQS[:4], rtol=1e-9)
        for i, t in enumerate((-10.0, 0.0, 10.0)):
            ref = np.array([truth.moduli(f, t) for f in truth.FREQS[:4]]) * 1e6     # MPa -> Pa
            np.testing.assert_allclose(ds.storage_modulus[i], ref[:, 0], rtol=1e-8)
            np.testing.assert_allclose(ds.loss_modulus[i], ref[:, 1], rtol=1e-8)


def _friction(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataQualityWarning)
        return fricxr.io.read_friction(NAMES / name)


@pytest.mark.parametrize("name", ["friction_dry_log10.csv", "friction_pressure_first.csv"])
def test_lab_dry_friction_table_loads_with_its_conditions(name):
    ds = _friction(name)
    np.testing.assert_allclose(ds.velocity, [1e-4, 1e-3, 1e-2, 1e-1], rtol=1e-12)
    assert ds.condition.values.tolist() == ["dry"]
    np.testing.assert_allclose(ds.mu.sel(condition="dry"), [1.10, 1.35, 1.52, 1.41])
    assert float(ds.temperature) == 20.0 and float(ds.pressure) == pytest.approx(12.3e3, rel=1e-12)


def test_decimal_comma_pressure_and_conditions_in_column_names():
    ds = _friction("friction_decimal_comma.txt")
    assert float(ds.pressure) == pytest.approx(12.3e3, rel=1e-12) and float(ds.temperature) == 20.0
    assert sorted(ds.condition.values.tolist()) == ["dry", "wet"]
    np.testing.assert_allclose(ds.mu.sel(condition="wet"), np.array([1.10, 1.35, 1.52, 1.41]) * 0.5)
    np.testing.assert_allclose(ds.velocity, [1e-4, 1e-3, 1e-2, 1e-1], rtol=1e-12)   # mm/s -> m/s


def test_condition_written_but_not_understood_warns_and_flags():
    with pytest.warns(DataQualityWarning, match="not understood"):
        ds = fricxr.io.read_friction(NAMES / "friction_not_understood.csv")
    assert ds.attrs["flag_condition_not_understood"] == 1
    assert {"temperature", "pressure"}.isdisjoint(ds.coords)


@pytest.mark.parametrize("lines, temperature, pressure", [
    (["20 °C, 12.3 kPa"], 20.0, 12.3e3),
    (["12.3 kPa, 20 °C"], 20.0, 12.3e3),
    (["20 °C,12.3 kPa"], 20.0, 12.3e3),
    (["dry, 20℃; 12,3 kPa"], 20.0, 12.3e3),
    (["p = 0,2 MPa", "T: -5,5 °C"], -5.5, 0.2e6),
    (["68 °F", "1 bar"], 20.0, 1e5),
])
def test_preamble_conditions_any_order_and_spelling(lines, temperature, pressure):
    from fricxr.io._conditions import preamble_conditions

    found = preamble_conditions({}, lines)
    assert found["temperature"] == pytest.approx(temperature, abs=1e-12)
    assert found["pressure"] == pytest.approx(pressure, rel=1e-12)
    assert "not_understood" not in found


Q = np.array([10 ** (3 + 0.5 * k) for k in range(7)])
C2 = 1e-18 * (Q / 1e3) ** -3.6
C1 = 2e-12 * (Q / 1e3) ** -2.6


def test_psd_log_marker_applies_to_its_column_only():
    ds = fricxr.io.read_psd(NAMES / "psd_log_q_only.csv")
    np.testing.assert_allclose(ds.wavenumber, Q, rtol=1e-5)
    np.testing.assert_allclose(ds.psd, C2, rtol=1e-9)
    assert ds.attrs["log10_of"] == "wavenumber"


@pytest.mark.parametrize("name, dim, ref", [("psd_spatial_frequency_1d.csv", 1, C1),
                                            ("psd_spatial_frequency_2d.csv", 2, C2)])
def test_psd_over_spatial_frequency_is_converted_keeping_the_variance(name, dim, ref):
    ds = fricxr.io.read_psd(NAMES / name)
    assert ds.attrs["psd_dimension"] == dim and ds.attrs["abscissa"].startswith("read as f")
    np.testing.assert_allclose(ds.wavenumber, Q, rtol=1e-9)
    np.testing.assert_allclose(ds.psd, ref, rtol=1e-9)
    # the variance over the band is the one of the file's own density: ∫C_f df (1-D), 2π∫f C_f df (2-D)
    f = Q / (2 * np.pi)
    cf = ref * (2 * np.pi) ** dim
    weight_f, weight_q = (1.0, 1.0) if dim == 1 else (2 * np.pi * f, 2 * np.pi * Q)
    assert np.trapezoid(weight_q * ds.psd.values, Q) == pytest.approx(np.trapezoid(weight_f * cf, f), rel=1e-9)


def test_psd_dimension_comment_words_and_refusals(tmp_path):
    ds = fricxr.io.read_psd(NAMES / "psd_dimension_2d.txt")
    assert ds.attrs["psd_dimension"] == 2 and ds.attrs["psd_dimension_source"] == "file comment"
    np.testing.assert_allclose(ds.psd, C2, rtol=1e-9)
    bad = tmp_path / "bad.txt"
    bad.write_text("# psd_dimension: three\n" + "".join(f"{a} {b}\n" for a, b in zip(Q, C2)))
    with pytest.raises(ReadError, match="psd_dimension: 1"):
        fricxr.io.read_psd(bad)
    lam = tmp_path / "lam.txt"
    lam.write_text("wavelength [m], C [m^3]\n" + "".join(f"{2 * math.pi / a}, {b}\n" for a, b in zip(Q, C1)))
    with pytest.raises(ReadError, match="wavelength"):
        fricxr.io.read_psd(lam)


def test_psd_header_c_of_q_states_no_unit(tmp_path):
    p = tmp_path / "cq.txt"
    p.write_text("q (1/m)\tC(q)\n" + "".join(f"{a:.10g}\t{b:.10g}\n" for a, b in zip(Q, C2)))
    ds = fricxr.io.read_psd(p, psd_dimension=2)
    np.testing.assert_allclose(ds.psd, C2, rtol=1e-9)
    assert ds.attrs["units_assumed"] == "psd in m^4"
