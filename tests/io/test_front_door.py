"""Issue 28: one front door for every reader and command, the layout vocabulary, fill values as dropouts.

The files are written by tests/io/data/_make_round3_files.py, each a case of the issue byte for byte
(encodings, quoting, blank cells, fill values).  The reference values are what the instrument's own
software reports, recomputed here from the numbers in the file with numpy: Rq of the defined points about
their least-squares line (and the moduli of the generating Maxwell solid for the DMA tables).
"""

from __future__ import annotations

import inspect
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import fricxr
import fricxr.io as fio
from fricxr import cli
from fricxr.errors import DataQualityWarning, FricxrError, ReadError, UnitError
from fricxr.io import _nodata, detect

DATA = Path(__file__).parent / "data" / "round3"
sys_path = str(Path(__file__).parent / "data")


def _maker():
    import importlib.util

    spec = importlib.util.spec_from_file_location("_make_round3_files", Path(sys_path) / "_make_round3_files.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def rq(x, z):
    """Rq [units of z] of the defined points about their least-squares line (the instrument's Rq)."""
    ok = np.isfinite(z)
    a, b = np.polyfit(x[ok], z[ok], 1)
    return float(np.sqrt(np.mean((z[ok] - (a * x[ok] + b)) ** 2)))


def fricxr_rq(ds):
    """Rq [m] as instruments compute it (the mean of the squared levelled heights) from fricxr's levelling;
    fricxr.surface.rms_height (heights linear between points) agrees within 1 %."""
    lev = fricxr.surface.level(ds[["height"]])
    discrete = float(np.sqrt(np.nanmean(lev["height"].values ** 2)))
    assert float(fricxr.surface.rms_height(lev)) == pytest.approx(discrete, rel=0.01)
    return discrete


def _quiet(call, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        return call(*args, **kwargs)


# --------------------------------------------------------------------------
# fill values: the stylus profile with -25400 µm on 53 % of its points
# --------------------------------------------------------------------------

def test_inch_fill_value_becomes_counted_dropouts():
    raw = np.loadtxt(DATA / "stylus_nodata_inch.txt", skiprows=5)
    x, z = raw[:, 0], raw[:, 1]
    assert np.std(z) * 1e-3 == pytest.approx(12.7, abs=0.2)          # what was analysed before: mm, not µm
    defined = z != -25400.0
    assert (~defined).mean() == pytest.approx(0.53, abs=0.002)
    with pytest.warns(DataQualityWarning, match=r"2123 of 4000 points .*-25400 um \(±1 inch"):
        ds = fio.read_profile(DATA / "stylus_nodata_inch.txt")
    assert ds.attrs["nodata_count"] == 2123 and ds.attrs["flag_nodata"] == 1
    assert ds.attrs["dropout_fraction"] == pytest.approx(2123 / 4000)
    ref = rq(x, np.where(defined, z, np.nan))
    assert ref == pytest.approx(93.0, rel=0.05)
    assert fricxr_rq(ds) * 1e6 == pytest.approx(ref, rel=0.01)
    assert "2123 undefined point(s) (-25400 um)" in ds.attrs["read_as"]


@pytest.mark.slow   # SurfaceTopography's import, a CLI run or a plot: seconds
def test_fill_values_stay_dropouts_downstream():
    ds = _quiet(fio.read_profile, DATA / "stylus_nodata_inch.txt")
    lev = fricxr.surface.level(ds[["height"]])
    h = fricxr.surface.hdc(lev)
    assert np.all(np.isfinite(h["hdc"].values[:5])) and float(h["hdc"].max()) < (500e-6) ** 2
    p = fricxr.surface.psd(lev)
    assert np.isfinite(p["psd"].values).all()
    import matplotlib
    matplotlib.use("Agg")
    ax = fricxr.plot.surface.profile(ds)
    assert "53.1 % dropouts" in ax.get_title()


def test_nodata_keyword_off_and_explicit():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataQualityWarning)
        kept = fio.read_profile(DATA / "stylus_nodata_inch.txt", nodata=None)
    assert "nodata_count" not in kept.attrs and np.isfinite(kept["height"].values).all()
    given = _quiet(fio.read_profile, DATA / "stylus_nodata_inch.txt", nodata=-25400)
    assert given.attrs["nodata_count"] == 2123


@pytest.mark.parametrize("code, unit", [(1e38, "um"), (9.99e37, "nm"), (-999999.0, "nm"), (32767.0, "nm"),
                                        (-2147483648.0, "nm"), (-25.4, "mm"), (25400.0, "um"), (-0.0254, "m")])
def test_known_codes_are_found(code, unit):
    z = np.sin(np.arange(500) / 7.0) * 3.0 * {"um": 1.0, "nm": 1e3, "mm": 1e-3, "m": 1e-6}[unit]    # ±3 µm
    z[[10, 200]] = code                      # known codes need no run
    mask, found = _nodata.find(z, unit)
    assert mask.sum() == 2 and found == [code]


def test_runs_of_an_extreme_value_and_real_extremes():
    rng = np.random.default_rng(3)
    z = rng.normal(0, 1.0, 1000)
    z[100:160] = -77.125                      # an unknown fill value: a run, far outside the rest
    mask, found = _nodata.find(z, "um")
    assert mask.sum() == 60 and found == [-77.125]
    z = rng.normal(0, 1.0, 1000)
    z[z < -2.0] = -2.0                        # a clipped sensor: repeated minimum, but no gap
    assert _nodata.find(z, "um")[0].sum() == 0
    z = rng.normal(0, 1.0, 1000)
    z[5] = -40.0                              # one spike, not a code: kept
    assert _nodata.find(z, "um")[0].sum() == 0


def test_fill_values_in_an_xyz_map(tmp_path):
    n = 24
    z = np.sin(np.arange(n * n) / 5.0)
    z[:40] = 1e38
    rows = [f"{i * 0.5} {j * 0.5} {z[j * n + i]:.6g}" for j in range(n) for i in range(n)]
    (tmp_path / "m.txt").write_text("x (um) y (um) z (um)\n" + "\n".join(rows) + "\n")
    with pytest.warns(DataQualityWarning, match="40 of 576"):
        ds = fio.read_profile(tmp_path / "m.txt")
    assert ds.attrs["undefined_count"] == 40 and ds.attrs["nodata_count"] == 40


# --------------------------------------------------------------------------
# layouts the file states
# --------------------------------------------------------------------------

def test_length_n_values_export():
    lines = (DATA / "stylus_length_n.txt").read_text().split()
    assert lines[:2] == ["4.000", "8000"]
    with pytest.raises(UnitError, match="height_unit='um'"):
        fio.read_profile(DATA / "stylus_length_n.txt")
    ds = fio.read_profile(DATA / "stylus_length_n.txt", height_unit="um")
    assert ds.attrs["detected_format"] == "length-n" and ds.sizes["x"] == 8000
    assert ds.attrs["dx"] == pytest.approx(0.5e-6, rel=1e-12)
    z = np.array(lines[2:], float)
    assert fricxr_rq(ds) * 1e6 == pytest.approx(rq(np.arange(z.size) * 0.5, z), rel=1e-6)
    forced = fio.read_profile(DATA / "stylus_length_n.txt", height_unit="um", dx="1 um")
    assert forced.attrs["dx"] == pytest.approx(1e-6)


def test_two_numbers_heading_heights_are_no_length_n_header_unless_the_count_fits(tmp_path):
    p = tmp_path / "h.txt"
    p.write_text("0.5\n2\n" + "".join(f"{math.sin(i):.4f}\n" for i in range(40)))      # heights, the 2nd an integer
    with pytest.raises(ReadError, match=r"2 \(points\).*42|format='text' and dx="):
        fio.read_profile(p, height_unit="um")
    ds = fio.read_profile(p, format="text", dx="1 um", height_unit="um")
    assert ds.sizes["x"] == 42


def test_xml_profile_units_spacing_points():
    ds = fio.read_profile(DATA / "profile_units_spacing.xml")
    assert ds.attrs["detected_container"] == "xml" and ds.sizes["x"] == 2000
    assert ds.attrs["dx"] == pytest.approx(0.25e-6) and ds.attrs["meta_name"] == "bead 7, track 2"
    import re
    z = np.array(re.findall(r"<P>([^<]+)</P>", (DATA / "profile_units_spacing.xml").read_text()), float)
    assert fricxr_rq(ds) * 1e6 == pytest.approx(rq(np.arange(z.size) * 0.25, z), rel=1e-6)


def test_xml_with_entities_is_refused(tmp_path):
    p = tmp_path / "bomb.xml"
    p.write_text('<?xml version="1.0"?><!DOCTYPE l [<!ENTITY a "aaaa">]><PROFILE><DATA>&a;</DATA></PROFILE>')
    with pytest.raises(ReadError, match="DOCTYPE or entities"):
        fio.read_profile(p)


@pytest.mark.parametrize("name", ["units_line_count.txt", "header_units_count.txt"])
def test_units_line_above_a_point_count(name):
    raw = (DATA / name).read_bytes()
    assert b"\xb5m \xb5m" in raw                                    # U+00B5 in Latin-1
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataQualityWarning)          # the count matches: no warning
        ds = fio.read_profile(DATA / name)
    assert ds.sizes["x"] == 1500 and ds.attrs["dx"] == pytest.approx(0.5e-6)
    assert ds.attrs["meta_n"] == "1500" and "number of points" in ds.attrs["reader_notes"]
    data = np.loadtxt(DATA / name, skiprows=3 if name.startswith("header") else 2, encoding="latin-1")
    assert fricxr_rq(ds) * 1e6 == pytest.approx(rq(data[:, 0], data[:, 1]), rel=1e-6)


def test_cp949_greek_mu_with_empty_first_cells():
    raw = (DATA / "profile_cp949_greek_mu.csv").read_bytes()
    assert raw.startswith('"X(\u03bcm)","Z(\u03bcm)"'.encode("cp949")) and b"\xa5\xec" in raw[:12]
    assert b"\r\n0.00,\r\n" in raw                                  # empty Z cells in the first rows
    ds = fio.read_profile(DATA / "profile_cp949_greek_mu.csv")
    assert ds.attrs["detected_encoding"] == "cp949" and ds.sizes["x"] == 1200
    assert int(np.isnan(ds["height"].values).sum()) == 6 and ds.attrs["dx"] == pytest.approx(0.05e-6)
    data = np.genfromtxt(DATA / "profile_cp949_greek_mu.csv", delimiter=",", skip_header=1, encoding="cp949")
    assert fricxr_rq(ds) * 1e6 == pytest.approx(rq(data[:, 0], data[:, 1]), rel=1e-6)


def test_micro_sign_and_greek_mu_read_alike(tmp_path):
    for mu in ("\u00b5", "\u03bc"):
        p = tmp_path / f"p{ord(mu)}.txt"
        p.write_text(f"x ({mu}m)\tz ({mu}m)\n" + "".join(f"{i}\t{math.sin(i)}\n" for i in range(40)), "utf-8")
        assert fio.read_profile(p).attrs["dx"] == pytest.approx(1e-6)


# --------------------------------------------------------------------------
# maps: units per axis, grids within tolerance, resample, routing
# --------------------------------------------------------------------------

def test_xyz_map_mm_mm_um_through_both_readers():
    data = np.loadtxt(DATA / "map_xyz_mm_mm_um.xyz")
    for read in (fio.read_profile, fio.read_topography):
        ds = _quiet(read, DATA / "map_xyz_mm_mm_um.xyz", x_unit="mm", y_unit="mm", height_unit="um")
        assert ds.sizes == {"y": 40, "x": 48} and ds.attrs["dx"] == pytest.approx(1e-5)
        assert float(ds["height"].std()) == pytest.approx(data[:, 2].std() * 1e-6, rel=1e-9)


def test_positions_rounded_to_hundredths_stay_on_the_grid():
    ds = fio.read_profile(DATA / "map_rounded_positions.txt")
    assert ds.sizes == {"y": 64, "x": 64}
    assert ds.attrs["dx"] == pytest.approx(15.625e-6, rel=1e-5) and ds.attrs["undefined_count"] == 0


@pytest.mark.slow   # SurfaceTopography's import, a CLI run or a plot: seconds
def test_irregular_map_is_refused_then_resampled():
    with pytest.raises(fricxr.errors.SchemaError, match="resample=True"):
        fio.read_profile(DATA / "map_scattered.csv")
    ds = fio.read_profile(DATA / "map_scattered.csv", resample=True)
    assert ds.attrs["resampled"] == 1
    gx, gy = np.meshgrid(ds["x"].values * 1e6, ds["y"].values * 1e6)
    truth = 0.3 * np.sin(gx / 3) + 0.2 * np.cos(gy / 2.5)
    ok = np.isfinite(ds["height"].values)
    assert ok.mean() > 0.9
    assert np.max(np.abs(ds["height"].values[ok] * 1e6 - truth[ok])) < 0.02    # linear interpolation error


@pytest.mark.slow   # SurfaceTopography's import, a CLI run or a plot: seconds
def test_agilent_mi_routed_to_the_map_reader_by_content():
    pytest.importorskip("SurfaceTopography")
    import SurfaceTopography as st

    assert b"\x00" not in (DATA / "agilent_topography.mi").read_bytes()[:4096]   # a long text header
    det = detect.sniff(DATA / "agilent_topography.mi", "profile")
    assert det.container == "map" and det.reader == "read_topography"
    ds = fio.read_profile(DATA / "agilent_topography.mi")          # forwarded, not parsed as text
    ref = st.open_topography(str(DATA / "agilent_topography.mi")).topography()
    assert np.allclose(ds["height"].values, ref.heights().T * 1e-6, rtol=1e-12, atol=0)


@pytest.mark.slow   # SurfaceTopography's import, a CLI run or a plot: seconds
def test_x3p_inside_a_folder_of_the_archive():
    pytest.importorskip("SurfaceTopography")
    import zipfile

    ds = fio.read_topography(DATA / "zipped_folder.x3p")
    with zipfile.ZipFile(DATA / "zipped_folder.x3p") as zf:
        z = np.frombuffer(zf.read("scan_0412/bindata/data.bin"), "<f8").reshape(64, 96)
    assert ds.sizes == {"y": 64, "x": 96} and float(ds["x"][1] - ds["x"][0]) == pytest.approx(5e-7)
    assert float(ds["height"].std()) == pytest.approx(z.std(), rel=1e-12)


@pytest.mark.slow   # SurfaceTopography's import, a CLI run or a plot: seconds
def test_one_reason_when_surface_topography_fails(tmp_path):
    pytest.importorskip("SurfaceTopography")
    bad = tmp_path / "broken.mi"
    bad.write_bytes(b"fileType      Image\nxPixels       64\n" + b"\x00\x01" * 100)
    with pytest.raises(ReadError) as err:
        fio.read_topography(bad)
    text = str(err.value)
    assert "MIReader" in text and "tried" not in text and len(text) < 600


# --------------------------------------------------------------------------
# DMA tables: wide layout, workbooks
# --------------------------------------------------------------------------

def test_wide_rheometer_table():
    m = _maker()
    sweep = fio.read_dma(DATA / "rheometer_wide.csv")
    assert sweep.attrs["detected_layout"] == "wide" and sweep.attrs["deformation"] == "shear"
    assert sweep["temperature"].values.tolist() == list(m.WIDE_T)
    for t in m.WIDE_T:
        for f in m.FREQS[::3]:
            e1, e2 = m.moduli(f, t)
            got = sweep.sel(temperature=t).sel(frequency=f, method="nearest")
            assert float(got["storage_modulus"]) == pytest.approx(e1 / 3 * 1e6, rel=1e-5)
            assert float(got["loss_modulus"]) == pytest.approx(e2 / 3 * 1e6, rel=1e-5)
    with pytest.raises(fricxr.errors.SchemaError, match="layout='wide'"):
        fio.read_dma(DATA / "rheometer_wide.csv", layout="sideways")


def test_workbooks_sweep_master_curve_friction():
    pytest.importorskip("openpyxl")
    m = _maker()
    sweep = fio.read_dma(DATA / "dma_sweep.xlsx")
    assert sweep.attrs["detected_container"] == "xlsx" and sweep.attrs["detected_sheet"] == "Sweep"
    e1, _ = m.moduli(m.FREQS[4], 20.0)
    assert float(sweep["storage_modulus"].sel(temperature=20.0).isel(frequency=4)) == pytest.approx(e1 * 1e6, rel=1e-12)
    master = fio.read_master_curve(DATA / "master_curve.xlsx")
    assert master.attrs["reference_temperature"] == 0.0 and master.sizes["frequency"] == 41
    f = float(master["frequency"][10])
    assert float(master["loss_modulus"][10]) == pytest.approx(m.moduli(f, 0.0)[1] * 1e6, rel=1e-12)
    mu = fio.read_friction(DATA / "friction.xlsx", sheet="mu(v)")
    assert mu.sizes["velocity"] == 12 and mu.attrs["detected_sheet"] == "mu(v)"
    with pytest.raises(ReadError, match="no sheet 'nope'"):
        fio.read_friction(DATA / "friction.xlsx", sheet="nope")


def test_missing_openpyxl_names_the_extra(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "openpyxl", None)
    with pytest.raises(ReadError, match=r"pip install 'fricxr\[xlsx\]'"):
        fio.read_master_curve(DATA / "master_curve.xlsx")


# --------------------------------------------------------------------------
# the front door itself
# --------------------------------------------------------------------------

READERS = sorted(n for n in fio.__all__ if n.startswith("read_"))
#: a small file each reader reads
FILES = {"read_profile": "units_line_count.txt", "read_topography": "units_line_count.txt",
         "read_dma": "rheometer_wide.csv", "read_master_curve": "master_curve.xlsx",
         "read_friction": "friction.xlsx", "read_shift_table": None, "read_psd": None}


def test_the_archive_readers_go_through_the_front_door(monkeypatch, tmp_path):
    fio.to_netcdf(_small(), tmp_path / "a.nc")
    calls = []
    real = detect.sniff
    monkeypatch.setattr(detect, "sniff", lambda path, kind, format=None: calls.append(kind) or real(path, kind, format))
    for name in ("open_dataset", "open_datatree"):
        calls.clear()
        getattr(fio, name)(tmp_path / "a.nc")
        assert calls == ["archive"], name
    with pytest.raises(ReadError, match=r"is not netCDF .*text table.*read_profile"):
        fio.open_dataset(DATA / "units_line_count.txt")
    with pytest.raises(ReadError, match=r"is not netCDF .*workbook"):
        fio.open_dataset(DATA / "master_curve.xlsx")


def _small():
    import xarray as xr

    return xr.Dataset({"a": ("x", [1.0, 2.0])})


def test_every_reader_goes_through_the_front_door(monkeypatch, tmp_path):
    assert set(READERS) == set(FILES)
    (tmp_path / "shifts.csv").write_text("T (degC),log_aT\n0,1.2\n20,0\n40,-0.7\n")
    (tmp_path / "psd.csv").write_text("q (1/m),C (m^3)\n" + "".join(f"{10 ** (3 + k / 5)},{1e-20 * 10 ** (-k / 4)}\n"
                                                                      for k in range(20)))
    calls = []
    real = detect.sniff

    def spy(path, kind, format=None):
        calls.append(Path(path).name)
        return real(path, kind, format)
    monkeypatch.setattr(detect, "sniff", spy)
    for name in READERS:
        path = DATA / FILES[name] if FILES[name] else tmp_path / ("shifts.csv" if "shift" in name else "psd.csv")
        calls.clear()
        ds = _quiet(getattr(fio, name), path)
        assert calls and calls[0] == path.name, name
        assert ds.attrs["read_as"].startswith(ds.attrs["detected_reader"]), name
        assert ds.attrs["history"].splitlines()[-1].endswith(f"(read as: {ds.attrs['read_as']})"), name


class _Sniffed(Exception):
    pass


#: the inputs each command is given (the first file a command reads must go through detect.sniff)
COMMAND_ARGS = {
    "mastercurve": [str(DATA / "rheometer_wide.csv")],
    "roughness": [str(DATA / "units_line_count.txt")],
    "simulate": ["--material", str(DATA / "master_curve.xlsx"), "--surface", str(DATA / "units_line_count.txt")],
    "fit": [str(DATA / "friction.xlsx"), "--material", str(DATA / "master_curve.xlsx"), "--surface",
            str(DATA / "units_line_count.txt")],
    "persson": [str(DATA / "master_curve.xlsx"), str(DATA / "units_line_count.txt"), "--pressure", "1e5"],
    "demo": ["--real", "--quick"],  # (the synthetic demo reads archives: open_dataset sniffs, tested above; slower)
}
#: commands that read no file
NO_FILES = {"datasets"}


def test_every_command_goes_through_the_front_door(monkeypatch, tmp_path, capsys):
    names = {add.__name__.removeprefix("_add_") for add in cli.COMMANDS}
    assert names == set(COMMAND_ARGS) | NO_FILES
    seen = []

    def stop(path, kind, format=None):
        seen.append(Path(path))
        raise _Sniffed(str(path))
    monkeypatch.setattr(detect, "sniff", stop)
    for command, args in COMMAND_ARGS.items():
        seen.clear()
        rc = cli.main([command, *args, "--out", str(tmp_path / command)])
        assert rc == 2 and seen, command
        assert "_Sniffed" in capsys.readouterr().err


def test_cli_prints_what_it_decided_in_one_line(tmp_path, capsys, monkeypatch):
    from fricxr import pipeline
    from fricxr.pipeline.inputs import read_surface_file

    def read_only(files, out, **options):       # the command's reading, without the fits and figures
        keep = {k: v for k, v in options.items() if k not in ("lag_min", "lag_max", "overwrite")}
        return [read_surface_file(f, **keep) for f in files]
    monkeypatch.setattr(pipeline, "run_roughness", read_only)
    assert cli.main(["roughness", str(DATA / "stylus_nodata_inch.txt"), "--out", str(tmp_path)]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("fricxr: read ")]
    assert lines == ["fricxr: read stylus_nodata_inch.txt: read_profile, format text, layout x-z, units x mm, z um, "
                     "encoding utf-8, 2123 undefined point(s) (-25400 um)"]


@pytest.mark.slow   # SurfaceTopography's import, a CLI run or a plot: seconds
def test_cli_flags_and_messages_in_the_callers_spelling(tmp_path, capsys):
    assert cli.main(["roughness", str(DATA / "stylus_length_n.txt"), "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err
    assert "--height-unit um" in err and "height_unit=" not in err
    assert cli.main(["roughness", str(DATA / "map_xyz_mm_mm_um.xyz"), "--x-unit", "mm", "--y-unit", "mm",
                     "--height-unit", "um", "--out", str(tmp_path / "b")]) == 0
    assert cli.main(["roughness", str(DATA / "stylus_nodata_inch.txt"), "--nodata", "off", "--format", "text",
                     "--out", str(tmp_path / "c")]) == 0
    assert "undefined" not in capsys.readouterr().out


def test_sniff_reads_a_prefix_only(tmp_path, monkeypatch):
    import tracemalloc

    big = tmp_path / "big.txt"
    with open(big, "wb") as fh:
        fh.write(b"x (um) z (um)\n" + b"".join(b"%d %f\n" % (i, math.sin(i)) for i in range(2000)))
        fh.truncate(200_000_000)                      # 200 MB (sparse): NULs after the text
    monkeypatch.setattr(fricxr.io._files, "read_bytes", lambda p: pytest.fail("read the whole file"))
    tracemalloc.start()
    det = detect.sniff(big, "profile")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert det.container == "map" and peak < 2 * detect.SNIFF_BYTES + 200_000


def test_format_forces_and_unknown_format_is_named(tmp_path):
    p = tmp_path / "p.txt"
    p.write_text("*****DATA*****\n")
    with pytest.raises(ReadError, match=r"format='nope' is not a format of fricxr.io.read_profile"):
        fio.read_profile(p, format="nope")
    det = detect.sniff(DATA / "units_line_count.txt", "profile", "topography")
    assert det.forced and det.reader == "read_topography"


def test_read_profile_takes_at_most_ten_parameters_and_the_options_object():
    for name in READERS:
        assert len(inspect.signature(getattr(fio, name)).parameters) <= 10, name
    o = fio.ReadOptions(height_unit="um", dx="0.5 um")
    ds = fio.read_profile(DATA / "stylus_length_n.txt", o)
    assert ds.attrs["dx"] == pytest.approx(0.5e-6)
    with pytest.raises(FricxrError, match="layout= does not describe"):
        fio.read_profile(DATA / "stylus_length_n.txt", o, layout="wide")


# --------------------------------------------------------------------------
# variants a held-out file may take
# --------------------------------------------------------------------------

def test_wide_table_with_a_units_row_and_temperatures_over_the_loss_columns(tmp_path):
    m = _maker()
    rows = ["\t" + "\t".join(f"\tT = {t:g}°C" for t in m.WIDE_T),               # right-aligned over merged cells
            "f\t" + "\t".join("G'\tG''" for _ in m.WIDE_T), "Hz\t" + "\t".join("MPa\tMPa" for _ in m.WIDE_T)]
    for f in m.FREQS:
        rows.append(f"{f:.6g}\t" + "\t".join(f"{e1 / 3:.7g}\t{e2 / 3:.7g}" for e1, e2 in (m.moduli(f, t)
                                                                                         for t in m.WIDE_T)))
    (tmp_path / "w.txt").write_text("\n".join(rows) + "\n", encoding="utf-8")
    sweep = fio.read_dma(tmp_path / "w.txt")
    assert sweep["temperature"].values.tolist() == list(m.WIDE_T)
    e1, _ = m.moduli(m.FREQS[2], 40.0)
    assert float(sweep["storage_modulus"].sel(temperature=40.0)[2]) == pytest.approx(e1 / 3 * 1e6, rel=1e-6)


def test_workbook_sheet_chosen_by_its_columns(tmp_path):
    openpyxl = pytest.importorskip("openpyxl")
    m = _maker()
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "Shift factors"
    ws.append(["T (°C)", "log aT"])
    for t in (-20, 0, 20, 40):
        ws.append([t, -8.86 * t / (101.6 + t)])
    ws = wb.create_sheet("Master")
    ws.append(["Tref: 0 °C"])
    ws.append(["f (Hz)", "E' (MPa)", "E'' (MPa)"])
    for k in range(20):
        f = 10 ** (-4 + 0.4 * k)
        ws.append([f, *m.moduli(f, 0.0)])
    wb.save(tmp_path / "book.xlsx")
    master = fio.read_master_curve(tmp_path / "book.xlsx")
    assert master.attrs["detected_sheet"] == "Master" and master.sizes["frequency"] == 20
    shifts = fio.read_shift_table(tmp_path / "book.xlsx")
    assert shifts.attrs["detected_sheet"] == "Shift factors" and shifts.attrs["reference_temperature"] == 0.0


def test_xml_variants_comma_list_attribute_points_and_spacing_unit(tmp_path):
    (tmp_path / "a.xml").write_text('<Profile><Header><Units>um</Units><Spacing unit="mm">0.001</Spacing></Header>'
                                    "<Data>" + ",".join(f"{math.sin(i):.5f}" for i in range(100)) + "</Data></Profile>")
    assert fio.read_profile(tmp_path / "a.xml").attrs["dx"] == pytest.approx(1e-6)
    (tmp_path / "b.xml").write_text("<Profile><Units>nm</Units><Data>" + "".join(
        f'<Point x="{i * 0.5}" z="{math.sin(i):.5f}"/>' for i in range(100)) + "</Data></Profile>")
    ds = fio.read_profile(tmp_path / "b.xml")
    assert ds.attrs["dx"] == pytest.approx(0.5e-9) and float(ds["height"].max()) == pytest.approx(1e-9, rel=1e-3)
    (tmp_path / "c.xml").write_text("<Export><Header><Unit>µm</Unit><Resolution>0.5</Resolution><Points>60</Points>"
                                    "</Header><Points>" + "".join(f"<Point>{math.sin(i):.4f}</Point>" for i in range(60))
                                    + "</Points></Export>", encoding="utf-8")       # data under an unlisted tag
    ds = fio.read_profile(tmp_path / "c.xml")
    assert ds.sizes["x"] == 60 and ds.attrs["dx"] == pytest.approx(0.5e-6)


@pytest.mark.slow   # SurfaceTopography's import
def test_x3p_file_inside_a_zipped_export_folder():
    pytest.importorskip("SurfaceTopography")
    a = fio.read_topography(DATA / "export_folder.zip")
    b = fio.read_topography(DATA / "zipped_folder.x3p")
    assert "scan_0412.x3p" in a.attrs["detected_notes"]
    np.testing.assert_array_equal(a["height"].values, b["height"].values)


@pytest.mark.parametrize("command, reader", [("roughness", "read_profile"), ("persson", "read_profile"),
                                             ("mastercurve", "read_dma"), ("fit", "read_friction")])
def test_read_option_flags_have_the_keywords_names(command, reader, capsys):
    from fricxr._cli_options import READ_OPTION_NAMES
    from fricxr.io.options import APPLIES

    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    text = capsys.readouterr().out
    for name in READ_OPTION_NAMES:
        flag = "--" + name.replace("_", "-")
        wanted = name in APPLIES[reader] and not (name == "format" and len(detect.KIND_FORMATS[
            {"read_profile": "profile", "read_dma": "dma", "read_friction": "friction"}[reader]]) < 2)
        assert (flag in text) == wanted, (command, flag)
    from fricxr.pipeline.hints import CLI_FLAGS
    assert all(CLI_FLAGS[n] == "--" + n.replace("_", "-") for n in READ_OPTION_NAMES)


def test_captif_plates_are_not_taken_for_fill_values(captif):
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataQualityWarning)
        for f in sorted(captif.glob("*.dat"))[:3]:
            ds = fio.read_profile(f)
            assert "nodata_count" not in ds.attrs


def test_a_profile_in_a_workbook(tmp_path):
    openpyxl = pytest.importorskip("openpyxl")
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "scan"
    ws.append(["x (mm)", "z (um)"])
    z = [math.sin(i / 3) for i in range(50)]
    for i, v in enumerate(z):
        ws.append([i * 0.01, v])
    wb.save(tmp_path / "p.xlsx")
    ds = fio.read_profile(tmp_path / "p.xlsx")
    assert ds.attrs["detected_sheet"] == "scan" and ds.attrs["detected_encoding"] == ""
    assert ds.attrs["dx"] == pytest.approx(1e-5) and float(ds["height"][7]) == pytest.approx(z[7] * 1e-6, rel=1e-12)


@pytest.mark.slow   # SurfaceTopography's import
def test_text_files_surface_topography_reads_agree_with_it():
    """Where SurfaceTopography reads the file too (its XYZ reader, one unit given for all axes), the heights are
    the same numbers: fricxr only adds the unit of each axis and the layout it detected."""
    st = pytest.importorskip("SurfaceTopography")
    ref = st.open_topography(str(DATA / "map_xyz_mm_mm_um.xyz")).topography(unit="mm")
    ds = fio.read_profile(DATA / "map_xyz_mm_mm_um.xyz", x_unit="mm", y_unit="mm", height_unit="um")
    np.testing.assert_allclose(ds["height"].values * 1e6, ref.heights().T, rtol=1e-12)
    assert float(ds["x"][1]) * 1e3 == pytest.approx(ref.physical_sizes[0] / ref.nb_grid_pts[0], rel=1e-9)
    ref = st.open_topography(str(DATA / "units_line_count.txt")).topography(unit="um")
    ds = fio.read_profile(DATA / "units_line_count.txt")
    np.testing.assert_allclose(ds["height"].values * 1e6, ref.heights(), rtol=1e-12)


@pytest.mark.slow   # SurfaceTopography's import
def test_fill_values_in_a_surface_topography_map(tmp_path):
    """A run of the int16 minimum in an .mi map (scaled by SurfaceTopography to -bufferRange) is undefined."""
    pytest.importorskip("SurfaceTopography")
    raw = (DATA / "agilent_topography.mi").read_bytes()
    start = raw.index(b"BINARY\n") + len(b"BINARY\n")
    counts = np.frombuffer(raw[start:], "<i2").copy()
    counts[:300] = -32768
    (tmp_path / "holes.mi").write_bytes(raw[:start] + counts.tobytes())
    with pytest.warns(DataQualityWarning, match="300 of 4096"):
        ds = fio.read_topography(tmp_path / "holes.mi")
    assert ds.attrs["undefined_count"] == 300 and ds.attrs["nodata_count"] == 300


def test_fill_values_in_a_dma_table_are_masked(tmp_path):
    rows = ["T (degC),f (Hz),E' (MPa),E'' (MPa)"] + [f"{t},{f},{10 + t * 0.01 + f},{1 + f * 0.1}"
                                                     for t in (0, 20, 40) for f in (0.1, 1, 10)]
    rows[3] = "0,10,1e38,9.99e37"
    (tmp_path / "fill.csv").write_text("\n".join(rows) + "\n")
    with pytest.warns(DataQualityWarning, match="not a fill value"):
        ds = fio.read_dma(tmp_path / "fill.csv")
    assert np.isnan(ds["storage_modulus"].sel(temperature=0.0, frequency=10.0))
    assert float(ds["storage_modulus"].sel(temperature=20.0, frequency=10.0)) == pytest.approx(20.2e6)
