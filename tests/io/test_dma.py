"""read_dma / read_shift_table / read_master_curve on the real TRIOS and Eplexor exports."""

import json
import warnings

import numpy as np
import pytest

import fricxr
from fricxr import DataQualityWarning, ReadError, SchemaError, UnitError
from fricxr.io import read_dma, read_master_curve, read_shift_table


@pytest.fixture(scope="module")
def ares_ds(ares):
    with pytest.warns(DataQualityWarning, match=r"T = -40 degC, f = 20 Hz"):
        return read_dma(ares)


def test_trios_grid(ares_ds):
    ds = ares_ds
    fricxr.validate(ds, "dma_sweep")
    assert ds.sizes == {"temperature": 20, "frequency": 17}
    np.testing.assert_allclose(ds.temperature, np.arange(-40.0, 151.0, 10.0))
    assert ds.frequency[0] == pytest.approx(0.1, rel=1e-6)
    assert ds.frequency[-1] == pytest.approx(20.0, rel=1e-6)
    # 7 points per decade: log-spacing 1/7
    np.testing.assert_allclose(np.diff(np.log10(ds.frequency))[:7], 1 / 7, rtol=1e-4)
    assert ds.attrs["deformation"] == "shear"
    assert ds.storage_modulus.attrs["units"] == "Pa" and ds.frequency.attrs["units"] == "Hz"


def test_trios_values(ares_ds):
    g1 = ares_ds.storage_modulus
    # first data row of the file (150 degC, 0.1 Hz) and last (-40 degC, 20 Hz), Pa
    assert g1.sel(temperature=150).values[0] == pytest.approx(10044.287109375)
    assert g1.sel(temperature=150).values[-1] == pytest.approx(33547.12109375)
    assert g1.sel(temperature=-40).values[0] == pytest.approx(2.60040528e8)
    assert g1.sel(temperature=-40).values[-1] == pytest.approx(5.46905280e8)
    assert float(ares_ds.loss_modulus.sel(temperature=150).values[0]) == pytest.approx(3285.56372070313)
    mt = ares_ds.measured_temperature
    assert mt.attrs["units"] == "degC" and float(mt.min()) == pytest.approx(-40.011, abs=1e-3)


def test_trios_negative_loss_masked(ares_ds):
    g2 = ares_ds.loss_modulus
    assert np.isnan(g2.sel(temperature=-40, frequency=20, method="nearest"))
    assert int(g2.isnull().sum()) == 1 and int(ares_ds.storage_modulus.isnull().sum()) == 0
    rec = json.loads(ares_ds.attrs["masked_points"])
    assert rec == [{"variable": "loss_modulus", "value": -29868376.0, "reason": "negative",
                    "temperature": -40.0, "frequency": pytest.approx(20.0, rel=1e-6)}]


def test_trios_provenance(ares_ds, ares):
    a = ares_ds.attrs
    assert a["source_file"] == ares.name
    assert a["source_sha256"] == "4a2d1d4ac4a91a94ef787a448818e82ee4d2d5a2449b6908e880e42e9e966aa1"
    assert "io.read_dma" in a["history"] and a["fricxr_version"] == fricxr.__version__
    assert a["trios_instrument_type"] == "AresG2"


@pytest.mark.parametrize("rel", ["examples/freq_Eplexor_raw.xls", "examples/freq_user_raw.csv"])
def test_eplexor_examples(pyvisco, rel):
    ds = read_dma(pyvisco / rel)
    fricxr.validate(ds, "dma_sweep")
    assert ds.sizes == {"temperature": 21, "frequency": 10}
    assert ds.attrs["deformation"] == "tensile"
    np.testing.assert_allclose(ds.temperature, np.arange(-50, 100.1, 7.5))
    np.testing.assert_allclose(ds.frequency[[0, -1]], [0.1, 100.0])
    # E' 8097.18 MPa at (-49.96 degC, 0.1 Hz), 585.84 MPa at (100 degC, 100 Hz); SOURCE.md
    assert float(ds.storage_modulus[0, 0]) == pytest.approx(8097.1755e6, rel=1e-6)
    assert float(ds.storage_modulus[-1, -1]) == pytest.approx(585.8391e6, rel=1e-6)
    assert float(ds.measured_temperature[0, 0]) == pytest.approx(-49.9612)
    assert not ds.storage_modulus.isnull().any()


def test_eplexor_xls_equals_csv(pyvisco):
    a = read_dma(pyvisco / "examples/freq_Eplexor_raw.xls")
    b = read_dma(pyvisco / "examples/freq_user_raw.csv")
    np.testing.assert_allclose(a.storage_modulus, b.storage_modulus, rtol=1e-8)
    np.testing.assert_allclose(a.loss_modulus, b.loss_modulus, rtol=1e-8)


def test_eplexor_verification_and_header(pyvisco):
    ds = read_dma(pyvisco / "verification/freq_raw/freq_Eplexor_raw.xls")
    assert ds.sizes["temperature"] == 21
    assert ds.attrs["material"] == "EMS-CA" and ds.attrs["measurement_date"] == "2019-06-09 10:21"
    # SOURCE.md: E' from about 5.6 GPa (-50 degC) to 16 MPa (100 degC)
    assert float(ds.storage_modulus.max()) == pytest.approx(5.6e9, rel=0.05)
    assert float(ds.storage_modulus.min()) == pytest.approx(16e6, rel=0.1)


def test_master_xls_refused_by_read_dma(pyvisco):
    with pytest.raises(ReadError, match="read_master_curve"):
        read_dma(pyvisco / "examples/freq_Eplexor_master.xls")


def test_shift_table_eplexor(pyvisco):
    s = read_shift_table(pyvisco / "examples/freq_Eplexor_master.xls")
    fricxr.validate(s, "shifts")
    assert s.attrs["reference_temperature"] == 25.0
    assert s.attrs["wlf_C1"] == 13.50 and s.attrs["wlf_C2"] == 141.19
    assert s.sizes["temperature"] == 21
    assert float(s.log_aT[0]) == pytest.approx(15.6) and float(s.log_aT[-1]) == pytest.approx(-4.08)
    assert float(s.measured_temperature[0]) == pytest.approx(-49.98103)
    sh = read_shift_table(pyvisco / "examples/freq_Eplexor_master_shear.xls")
    assert sh.attrs["reference_temperature"] == -30.0 and sh.attrs["wlf_C1"] == 727.24


def test_shift_table_pyvisco_csv(pyvisco):
    s = read_shift_table(pyvisco / "verification/freq_raw/freq_Eplexor_raw__shift_factors.csv")
    assert s.attrs["reference_temperature"] == -5.0
    assert float(s.log_aT.sel(temperature=-50)) == 11.1 and float(s.log_aT.sel(temperature=100)) == -19.02
    e = read_shift_table(pyvisco / "examples/freq_user_master__shift_factors.csv")
    assert float(e.log_aT.sel(temperature=-50)) == 12.75 and float(e.log_aT.sel(temperature=100)) == -11.7


def test_master_curves(pyvisco):
    m = read_master_curve(pyvisco / "examples/freq_Eplexor_master.xls")
    fricxr.validate(m, "master_curve")
    assert m.attrs["reference_temperature"] == 25.0 and m.attrs["deformation"] == "tensile"
    assert m.sizes["frequency"] == 210
    s = read_master_curve(pyvisco / "examples/freq_Eplexor_master_shear.xls")
    assert s.attrs["deformation"] == "shear" and s.sizes["frequency"] == 183
    u = read_master_curve(pyvisco / "examples/freq_user_master.csv")
    assert u.attrs["reference_temperature"] == -5.0 and u.sizes["frequency"] == 206
    assert float(u.frequency[0]) == pytest.approx(1e-12)
    assert float(u.storage_modulus[0]) == pytest.approx(88.79651575665739e6)


# ---------------------------------------------------------------- plain long CSV

def _write(tmp_path, text, name="sweep.csv", encoding="utf-8"):
    p = tmp_path / name
    p.write_bytes(text.encode(encoding))
    return p


LONG = ("temperature,frequency,storage_modulus,loss_modulus\n"
        "degC,rad/s,MPa,MPa\n"
        + "".join(f"{t},{w},{1 + i},{0.1 * (1 + i)}\n" for t in (20, 0) for i, w in enumerate((1.0, 10.0, 100.0))))


def test_long_csv_units_row(tmp_path):
    ds = read_dma(_write(tmp_path, LONG), deformation="shear")
    np.testing.assert_allclose(ds.frequency, np.array([1.0, 10.0, 100.0]) / (2 * np.pi))
    np.testing.assert_allclose(ds.temperature, [0, 20])
    assert float(ds.storage_modulus.sel(temperature=20)[0]) == 1e6
    assert ds.attrs["source_format"] == "csv"


def test_long_csv_units_argument(tmp_path):
    text = "\n".join(ln for i, ln in enumerate(LONG.splitlines()) if i != 1)
    p = _write(tmp_path, text)
    with pytest.raises(UnitError, match=r"sweep.csv.*no unit.*units="):
        read_dma(p, deformation="shear")
    # degF, not K: 0 K is absolute zero, which read_dma refuses as a test temperature
    ds = read_dma(p, units={"temperature": "degF", "frequency": "Hz", "modulus": "kPa"}, deformation="tensile")
    np.testing.assert_allclose(ds.temperature, [(0 - 32) / 1.8, (20 - 32) / 1.8])
    assert float(ds.storage_modulus[0, 0]) == 1e3 and ds.attrs["deformation"] == "tensile"


def test_long_csv_needs_deformation(tmp_path):
    with pytest.raises(SchemaError, match="deformation="):
        read_dma(_write(tmp_path, LONG))


def test_long_csv_e_prime_is_tensile(tmp_path):
    text = LONG.replace("storage_modulus,loss_modulus", "E',E''")
    assert read_dma(_write(tmp_path, text)).attrs["deformation"] == "tensile"
    text = LONG.replace("storage_modulus,loss_modulus", "G',G''")
    assert read_dma(_write(tmp_path, text)).attrs["deformation"] == "shear"


def test_read_dma_does_not_warn_on_clean_file(pyvisco):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_dma(pyvisco / "examples/freq_user_raw.csv")


def test_conflicting_deformation_warns_and_does_not_convert(pyvisco):
    ref = read_dma(pyvisco / "examples/freq_user_raw.csv")
    with pytest.warns(DataQualityWarning, match="tensile moduli but deformation='shear'.*NOT converted"):
        ds = read_dma(pyvisco / "examples/freq_user_raw.csv", deformation="shear")
    assert ds.attrs["deformation"] == "shear"
    np.testing.assert_array_equal(ds.storage_modulus, ref.storage_modulus)


def test_master_csv_to_read_dma_hints(pyvisco):
    with pytest.raises(ReadError, match="no temperature column.*read_master_curve"):
        read_dma(pyvisco / "examples/freq_user_master.csv")
