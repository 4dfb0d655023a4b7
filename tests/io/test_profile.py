"""read_profile on the real CAPTIF and Dektak files, plain text, and read_topography."""

import importlib.util
import logging

import numpy as np
import pytest

import fricxr
from fricxr import DataQualityWarning, ReadError, UnitError
from fricxr.io import find_plates, read_profile, read_topography


def _captif(captif, station, **kw):
    import warnings

    with warnings.catch_warnings():
        # positions are rounded to 1 um (37/38 um steps, <= 2 % of dx off a uniform grid): uniform
        warnings.simplefilter("error", DataQualityWarning)
        return read_profile(captif / f"20211011_aylesbury_dec_station_{station}.dat", **kw)


def test_captif_rounded_positions_count_as_uniform(station0):
    assert station0.attrs["uniform_grid"] == 1
    assert 0 < station0.attrs["max_grid_deviation"] < 0.05 * station0.attrs["dx"]
    assert station0.attrs["dx_min"] < station0.attrs["dx_max"]  # the rounding is still visible


@pytest.fixture(scope="module")
def station0(captif):
    return _captif(captif, 0)


def test_captif_plates_station0(station0, caplog):
    # captif-slp's own test (SOURCE.md): start 62.32 mm, end 1870.388 mm for station 0
    ds = station0
    assert ds.attrs["trim_start"] == pytest.approx(62.32e-3, abs=1e-12)
    assert ds.attrs["trim_end"] == pytest.approx(1870.388e-3, abs=1e-12)
    assert float(ds.x[0]) >= 62.32e-3 and float(ds.x[-1]) < 1870.388e-3
    assert "62.32" in ds.attrs["trim_message"] and "1870.388" in ds.attrs["trim_message"]
    assert ds.attrs["trim_points_removed"] == 51067 - ds.sizes["x"]


def test_captif_values(station0):
    ds = station0
    fricxr.validate(ds, "profile")
    assert ds.height.attrs["units"] == "m" and ds.x.attrs["units"] == "m"
    assert ds.sizes["x"] == 48229  # SOURCE.md: about 48 230 samples between the plates
    assert ds.attrs["dropout_fraction"] == pytest.approx(0.048, abs=5e-4)  # 4.8 % dropouts kept as NaN
    assert int(ds.height.isnull().sum()) == round(ds.attrs["dropout_fraction"] * ds.sizes["x"])
    assert float(ds.height.std()) == pytest.approx(2.64e-3, abs=5e-6)  # raw std 2.64 mm
    assert float(ds.height.min()) > -7e-3 and float(ds.height.max()) < 7.5e-3  # plates gone
    assert ds.attrs["dx"] == pytest.approx(37.5e-6, rel=0.01)
    assert ds.attrs["captif_date"] == "11/10/2021"


@pytest.mark.parametrize("station, start, end, dropouts", [(1, 70.38, 1878.711, 0.061), (10, 61.907, 1870.651, 0.070)])
def test_captif_other_stations_lf(captif, station, start, end, dropouts):
    ds = _captif(captif, station)  # LF line ends (station 0 is CRLF)
    assert ds.attrs["trim_start"] == pytest.approx(start * 1e-3, abs=1e-12)
    assert ds.attrs["trim_end"] == pytest.approx(end * 1e-3, abs=1e-12)
    assert ds.attrs["dropout_fraction"] == pytest.approx(dropouts, abs=1e-3)


def test_captif_untrimmed_keeps_everything(captif):
    ds = _captif(captif, 0, trim_plates=False)
    assert ds.sizes["x"] == 51067 and float(ds.x[-1]) == pytest.approx(1.914413)
    assert float(ds.height.max()) > 30e-3  # the plates
    assert ds.attrs["dropout_fraction"] == pytest.approx(4373 / 51067)


def test_find_plates_kernel():
    x = np.arange(200.0)
    h = np.zeros(200)
    h[:20] = 45.0
    h[180:] = 46.0
    h[10] = np.nan  # dropout on the plate: forward-filled
    assert find_plates(x, h) == (22.0, 178.0)
    assert find_plates(x, np.zeros(200)) == (None, None)


def test_dektak(dektak):
    with pytest.warns(DataQualityWarning, match="not uniform.*resample=True"):
        ds = read_profile(dektak)
    fricxr.validate(ds, "profile")
    assert ds.sizes["x"] == 9600 and ds.attrs["uniform_grid"] == 0
    assert ds.attrs["dx_min"] == pytest.approx(0.1e-6) and ds.attrs["dx_max"] == pytest.approx(0.2e-6)
    assert float(ds.x[-1]) == pytest.approx(1499.8e-6)
    assert ds.attrs["encoding"] == "latin-1" and ds.attrs["dektak_stylus"] == "Radius: 2.5 µm"
    assert ds.attrs["instrument_Ra"] == "0.00525 um"
    # rms of the untilted profile as a piecewise-linear function of the non-uniform x:
    # SurfaceTopography rms_height_from_profile = 4.763596 um (SOURCE.md)
    x, h = ds.x.values, ds.height.values
    dx, L = np.diff(x), x[-1] - x[0]
    mean = np.sum(dx * (h[1:] + h[:-1]) / 2) / L
    mean_sq = np.sum(dx * (h[1:] ** 2 + h[1:] * h[:-1] + h[:-1] ** 2) / 3) / L
    assert np.sqrt(mean_sq - mean**2) == pytest.approx(4.763596e-6, rel=1e-6)
    # tilt of about 16.6 um over the scan
    assert float(ds.height[-1] - ds.height[0]) == pytest.approx(16.59e-6, abs=0.01e-6)


def test_dektak_resample(dektak):
    ds = read_profile(dektak, resample=True)
    assert ds.attrs["uniform_grid"] == 1 and ds.attrs["resampled"] == 1
    np.testing.assert_allclose(np.diff(ds.x), 1499.8e-6 / 9599, rtol=1e-9)
    assert ds.sizes["x"] == 9600 and not ds.height.isnull().any()
    assert float(ds.height.std()) == pytest.approx(4.7636e-6, rel=1e-3)


def test_plain_two_columns(tmp_path):
    p = tmp_path / "line.txt"
    x = np.arange(32) * 0.5
    np.savetxt(p, np.c_[x, np.sin(x)])
    with pytest.raises(UnitError, match=r"line.txt.*x_unit="):
        read_profile(p)
    ds = read_profile(p, x_unit="mm", height_unit="um")
    assert float(ds.x[1]) == pytest.approx(0.5e-3) and float(ds.height[1]) == pytest.approx(np.sin(0.5) * 1e-6)
    assert ds.attrs["uniform_grid"] == 1 and ds.attrs["source_format"] == "text"


def test_plain_three_columns_with_units_row(tmp_path):
    rows = ["x,z,line", "mm,um,1"] + [f"{i * 0.1:.1f},{(i % 5) - 2},{k}" for k in (0, 1) for i in range(20)]
    p = tmp_path / "lines.csv"
    p.write_text("\n".join(rows))
    ds = read_profile(p)
    assert ds.height.dims == ("line", "x") and ds.sizes == {"line": 2, "x": 20}
    assert float(ds.height.sel(line=1)[3]) == pytest.approx(1e-6)


def test_read_topography_missing_dependency_or_reads(dektak):
    if importlib.util.find_spec("SurfaceTopography") is None:
        with pytest.raises(ReadError, match="SurfaceTopography.*pip install"):
            read_topography(dektak)
        return
    ds = read_topography(dektak)
    assert ds.sizes["x"] == 9600
    assert float(ds.height.std()) == pytest.approx(4.76e-6, rel=0.01)


def test_plate_trim_is_logged(captif, caplog):
    with caplog.at_level(logging.INFO, logger="fricxr.io"):
        _captif(captif, 10)
    assert any("between the reference plates" in r.message for r in caplog.records)
