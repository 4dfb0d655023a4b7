"""An adversarial probe of the readers, the archive, the plots and the CLI with plausible user inputs.

Every trial writes a file whose true content is known (values, units, conditions), hands it to fricxr
as a user would and accepts only three outcomes: the right values (asserted against what was written),
a fricxr warning with the values still right, or a :class:`~fricxr.FricxrError` whose message names
the file or argument.  Any other exception fails the test (a raw exception is a bug), and so does a
wrong value.  Categories: encodings/BOMs/line ends, delimiters and trailing separators, unit
spellings, missing-value markers and bad cells, headers/footers/preambles, several files, paths,
reader arguments, archives, plots; the CLI trials are ``slow``.  ``pytest tests/probe -s`` prints
the table of categories and outcomes.
"""

from __future__ import annotations

import collections
import os
import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fricxr
from fricxr.errors import FricxrError, FricxrWarning
from fricxr.io import (open_dataset, read_dma, read_friction, read_master_curve, read_profile, read_psd,
                       read_shift_table, to_netcdf)

OUTCOMES: collections.Counter = collections.Counter()


@pytest.fixture(scope="module", autouse=True)
def _table():
    yield
    if OUTCOMES:
        print("\nprobe outcomes (category, outcome): count")
        for key, n in sorted(OUTCOMES.items()):
            print(f"  {key[0]:<22} {key[1]:<8} {n}")


def outcome(category, call, check=None, names=()):
    """Run ``call``; 'correct'/'warning' after ``check`` passes, 'error' for a FricxrError naming one of ``names``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = call()
        except FricxrError as exc:
            if names:
                assert any(str(n) in str(exc) for n in names), f"the message names none of {names}: {exc}"
            OUTCOMES[category, "error"] += 1
            return "error", exc
    if check is not None:
        check(result)
    kind = "warning" if any(issubclass(w.category, FricxrWarning) for w in caught) else "correct"
    OUTCOMES[category, kind] += 1
    return kind, result


def _write(tmp_path, text, name="in.csv", encoding="utf-8"):
    path = tmp_path / name
    path.write_bytes(text.encode(encoding) if isinstance(text, str) else text)
    return path


# --------------------------------------------------------------------------------------------------------------
# DMA sweeps: two isotherms x three frequencies, E' and E'' in MPa
# --------------------------------------------------------------------------------------------------------------
T, F = (0, 20), (1, 10, 100)
E1 = {(0, 1): 10, (0, 10): 12, (0, 100): 14, (20, 1): 5, (20, 10): 6, (20, 100): 7}


def dma_text(t_name="T (°C)", f_name="f (Hz)", e1="E' (MPa)", e2="E'' (MPa)", sep=",", t_of=lambda t: t,
             f_of=lambda f: f, scale=1.0, newline="\n", trailing="", cell=None):
    lines = [sep.join([t_name, f_name, e1, e2]) + trailing]
    for t in T:
        for f in F:
            values = [f"{v:.10g}" for v in (t_of(t), f_of(f), E1[t, f] * scale, E1[t, f] * scale / 5)]
            if cell is not None and (t, f) == (20, 10):
                values[3] = cell
            lines.append(sep.join(values) + trailing)
    return newline.join(lines) + newline


def dma_correct(ds, missing_loss=False):
    e = np.array([[E1[t, f] for f in F] for t in T]) * 1e6
    assert np.allclose(ds["temperature"].values, T, atol=1e-9), ds["temperature"].values
    assert np.allclose(ds["frequency"].values, F, rtol=1e-9), ds["frequency"].values
    assert np.allclose(ds["storage_modulus"].values, e, rtol=1e-9)
    loss = ds["loss_modulus"].values
    if missing_loss:
        assert np.isnan(loss[1, 1]) and np.isfinite(np.delete(loss.ravel(), 4)).all(), loss
        loss = np.where(np.isnan(loss), e / 5, loss)
    assert np.allclose(loss, e / 5, rtol=1e-9)


ENCODINGS = ["utf-8", "utf-8-sig", "utf-16", "utf-16-le", "utf-16-be", "cp1252", "latin-1", "cp949", "shift_jis"]


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_dma_encodings_and_line_ends(tmp_path, encoding, newline):
    path = _write(tmp_path, dma_text(newline=newline), encoding=encoding)
    assert outcome("dma encoding", lambda: read_dma(path), dma_correct)[0] == "correct"


@pytest.mark.parametrize("sep, trailing", [(",", ""), (";", ""), ("\t", ""), (",", ","), ("\t", "\t"), (";", ";")])
def test_dma_delimiters_and_trailing_separators(tmp_path, sep, trailing):
    path = _write(tmp_path, dma_text(sep=sep, trailing=trailing))
    assert outcome("dma delimiter", lambda: read_dma(path), dma_correct)[0] == "correct"


@pytest.mark.parametrize("label, scale", [("(MPa)", 1), ("[MPa]", 1), ("(kPa)", 1e3), ("[Pa]", 1e6), ("(GPa)", 1e-3),
                                          ("in MPa", 1), ("(N/mm²)", 1), ("(N/mm^2)", 1), ("(psi)", 145.0377377302)])
def test_dma_modulus_unit_spellings(tmp_path, label, scale):
    path = _write(tmp_path, dma_text(e1=f"E' {label}", e2=f"E'' {label}", scale=scale))
    assert outcome("dma units", lambda: read_dma(path), dma_correct)[0] == "correct"


@pytest.mark.parametrize("label, t_of", [("(°C)", lambda t: t), ("(℃)", lambda t: t), ("[K]", lambda t: t + 273.15),
                                         ("(°F)", lambda t: 1.8 * t + 32), ("(degF)", lambda t: 1.8 * t + 32),
                                         ("(C)", lambda t: t)])
def test_dma_temperature_unit_spellings(tmp_path, label, t_of):
    path = _write(tmp_path, dma_text(t_name=f"T {label}", t_of=t_of))
    assert outcome("dma units", lambda: read_dma(path), dma_correct)[0] == "correct"


@pytest.mark.parametrize("name, f_of", [("f (rad/s)", lambda f: 2 * np.pi * f), ("log10 f (Hz)", np.log10),
                                        ("log(f/Hz)", np.log10), ("f (kHz)", lambda f: f / 1e3),
                                        ("omega (rad/s)", lambda f: 2 * np.pi * f), ("f (cycles/min)", lambda f: 60 * f)])
def test_dma_frequency_spellings_and_log_markers(tmp_path, name, f_of):
    path = _write(tmp_path, dma_text(f_name=name, f_of=f_of))
    assert outcome("dma units", lambda: read_dma(path), dma_correct)[0] == "correct"


@pytest.mark.parametrize("cell", ["", "nan", "NaN", "NA", "n/a", "#N/A", "null", "None", "--", "---"])
@pytest.mark.parametrize("sep", [",", "\t", ";"])
def test_dma_missing_value_markers(tmp_path, cell, sep):
    path = _write(tmp_path, dma_text(sep=sep, cell=cell))
    assert outcome("dma missing cell", lambda: read_dma(path), lambda ds: dma_correct(ds, missing_loss=True))[0] \
        in ("correct", "warning")


@pytest.mark.parametrize("cell, expected", [("inf", "warning"), ("-1.2", "warning"), ("1e999", "warning"),
                                            ("abc", "error"), ("1,2", "error")])
def test_dma_bad_cells(tmp_path, cell, expected):
    path = _write(tmp_path, dma_text(cell=cell))
    kind, _ = outcome("dma bad cell", lambda: read_dma(path),
                      lambda ds: dma_correct(ds, missing_loss=True), names=(path.name,))
    assert kind == expected


@pytest.mark.parametrize("text, names", [
    (dma_text().replace("\n20,10,", "\n20,-10,"), ("frequency",)),          # negative frequency
    (dma_text() + "20,10,6,1.2\n", ("more than once",)),                     # duplicated row
    ("T (°C),f (Hz),E' (MPa),E'' (MPa)\n", ("data row",)),                   # header only
    (dma_text(e1="E'", e2="E''"), ("unit",)),                                # no units
    (dma_text(e2="E' (MPa)"), ("loss_modulus",)),                            # duplicated header
    ("\u0000\u0001binary" * 50, ("binary",)),
    ("", ("empty",)),
])
def test_dma_refusals_name_the_problem(tmp_path, text, names):
    path = _write(tmp_path, text)
    assert outcome("dma refusal", lambda: read_dma(path), names=names)[0] == "error"


def test_dma_footer_preamble_units_row_and_typographic_minus(tmp_path):
    for text in (dma_text() + "End of data\n", "Sample: X\nOperator: me\n\n" + dma_text(),
                 dma_text(t_name="T", f_name="f", e1="E'", e2="E''").replace("E''\n", "E''\n°C,Hz,MPa,MPa\n", 1),
                 "# " + dma_text()):
        assert outcome("dma header/footer", lambda: read_dma(_write(tmp_path, text)), dma_correct)[0] == "correct"
    minus = dma_text(t_of=lambda t: t - 20).replace("\n-20,", "\n\u221220,")
    ds = outcome("dma header/footer", lambda: read_dma(_write(tmp_path, minus)))[1]
    assert ds["temperature"].values.tolist() == [-20.0, 0.0]


def test_dma_several_files(tmp_path):
    def iso(t, unit="MPa", scale=1.0, names=("T (°C)", "f (Hz)", "E' ({u})", "E'' ({u})")):
        rows = "".join(f"{t},{f},{E1[t, f] * scale},{E1[t, f] * scale / 5}\n" for f in F)
        return ",".join(n.format(u=unit) for n in names) + "\n" + rows
    a = _write(tmp_path, iso(0), "T0.csv")
    b = _write(tmp_path, iso(20, "kPa", 1e3, ("Temp (°C)", "freq (Hz)", "E' ({u})", "E'' ({u})")), "T20.csv")
    for given in ([a, b], (str(a), str(b)), str(tmp_path / "T*.csv")):
        assert outcome("dma several files", lambda: read_dma(given), dma_correct)[0] == "correct"
    for bad, names in (([], ("empty",)), (str(tmp_path / "zz*.csv"), ("pattern",)), ([a, a], ("duplicated",)),
                       ([a, tmp_path / "none.csv"], ("none.csv",)), ([a, tmp_path], (str(tmp_path),))):
        assert outcome("dma several files", lambda: read_dma(bad), names=names)[0] == "error"


# --------------------------------------------------------------------------------------------------------------
# profiles, areal x y z text
# --------------------------------------------------------------------------------------------------------------
X = np.arange(40) * 0.01                     # mm
H = np.round(np.sin(X * 20) * 3.0, 6)        # µm


def profile_text(x_name="x (mm)", h_name="height (µm)", x_scale=1.0, h_scale=1.0, sep=","):
    return sep.join([x_name, h_name]) + "\n" + "".join(
        f"{a * x_scale:.10g}{sep}{b * h_scale:.10g}\n" for a, b in zip(X, H))


def profile_correct(ds):
    assert np.allclose(ds["x"].values, X * 1e-3, rtol=1e-9, atol=1e-15)
    assert np.allclose(ds["height"].values, H * 1e-6, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("x_name, x_scale", [("x (mm)", 1), ("x [mm]", 1), ("x_mm", 1), ("x in mm", 1), ("x (µm)", 1e3),
                                             ("x (um)", 1e3), ("x (micron)", 1e3), ("x (μm)", 1e3), ("Distance_m", 1e-3),
                                             ("x (nm)", 1e6), ("x (in)", 1 / 25.4)])
@pytest.mark.parametrize("h_name, h_scale", [("z (µm)", 1), ("height (nm)", 1e3), ("Profile_mm", 1e-3), ("z/µm", 1)])
def test_profile_unit_spellings(tmp_path, x_name, x_scale, h_name, h_scale):
    path = _write(tmp_path, profile_text(x_name, h_name, x_scale, h_scale))
    assert outcome("profile units", lambda: read_profile(path), profile_correct)[0] == "correct"


@pytest.mark.parametrize("encoding", ["utf-8-sig", "utf-16", "utf-16-le", "cp949", "shift_jis", "cp1252", "euc-kr"])
def test_profile_encodings(tmp_path, encoding):
    text = profile_text().replace("\n", "\r\n")
    try:
        raw = text.encode(encoding)
    except UnicodeEncodeError:                       # no micro sign in CP949/Shift-JIS: the Greek mu
        raw = text.replace("µ", "μ").encode(encoding)
    path = _write(tmp_path, raw)
    assert outcome("profile encoding", lambda: read_profile(path), profile_correct)[0] == "correct"


def test_profile_cells_and_orders(tmp_path):
    lines = profile_text().splitlines()
    reverse = "\n".join([lines[0]] + lines[1:][::-1]) + "\n"
    assert outcome("profile cells", lambda: read_profile(_write(tmp_path, reverse)), profile_correct)[0] == "correct"
    for i, row, names in ((5, "0.04,nan", ()), (5, "0.04,", ()), (5, "0.04,null", ())):
        text = "\n".join(lines[:i] + [row] + lines[i + 1:]) + "\n"
        kind, ds = outcome("profile cells", lambda: read_profile(_write(tmp_path, text)))
        assert kind in ("correct", "warning") and np.isnan(ds["height"].values[4])
    for row, names in (("0.03,1", ("more than once",)), ("0.9,1", ("increasing",)), ("nan,1", ("NaN",)),
                       ("0.04,1e308", ("rough",))):
        text = "\n".join(lines[:5] + [row] + lines[6:]) + "\n"
        assert outcome("profile cells", lambda: read_profile(_write(tmp_path, text)), names=names)[0] == "error"


def test_areal_xyz_text_and_a_stray_position(tmp_path):
    xs, ys = np.arange(20) * 0.1, np.arange(17) * 0.2
    rows = [f"{x:.6g},{y:.6g},{x + 10 * y:.6g}" for y in ys for x in xs]
    good = "x (mm),y (mm),z (µm)\n" + "\n".join(rows) + "\n"

    def correct(ds):
        assert ds["height"].dims == ("y", "x") and np.allclose(ds["x"].values, xs * 1e-3)
        assert np.allclose(ds["height"].values, (xs[None, :] + 10 * ys[:, None]) * 1e-6)
    assert outcome("areal text", lambda: read_profile(_write(tmp_path, good)), correct)[0] == "correct"
    shuffled = "x (mm),y (mm),z (µm)\n" + "\n".join(sorted(rows)) + "\n"
    assert outcome("areal text", lambda: read_profile(_write(tmp_path, shuffled)), correct)[0] == "correct"
    for extra, names in (("0.55,0.2,99", ("regular grid",)), ("0.1,0.2,99", ("more than one row",))):
        path = _write(tmp_path, good + extra + "\n")
        assert outcome("areal text", lambda: read_profile(path), names=names)[0] == "error"


# --------------------------------------------------------------------------------------------------------------
# PSD, friction tables and their preambles, master curves, shift tables
# --------------------------------------------------------------------------------------------------------------
Q = np.logspace(3, 6, 12)
C = 1e-20 * (Q / 1e3) ** -3


@pytest.mark.parametrize("q_name, c_name, q_of, c_of", [
    ("q (1/m)", "C (m^3)", lambda q: q, lambda c: c), ("q (1/mm)", "C (m^3)", lambda q: q / 1e3, lambda c: c),
    ("q (mm⁻¹)", "C (m^3)", lambda q: q / 1e3, lambda c: c), ("q (1/m)", "C (µm³)", lambda q: q, lambda c: c * 1e18),
    ("log10 q (1/m)", "log10 C (m^3)", np.log10, np.log10), ("log10 q (1/m)", "C (m^3)", np.log10, lambda c: c),
    ("q (1/m)", "log10(C/m^3)", lambda q: q, np.log10),
    ("f (1/m)", "C (m^3)", lambda q: q / (2 * np.pi), lambda c: c * 2 * np.pi),
])
def test_psd_headers(tmp_path, q_name, c_name, q_of, c_of):
    text = f"{q_name},{c_name}\n" + "".join(f"{q_of(q):.12g},{c_of(c):.12g}\n" for q, c in zip(Q, C))

    def correct(ds):
        assert ds.attrs["psd_dimension"] == 1
        assert np.allclose(ds["wavenumber"].values, Q, rtol=1e-9) and np.allclose(ds["psd"].values, C, rtol=1e-9)
    assert outcome("psd header", lambda: read_psd(_write(tmp_path, text)), correct)[0] == "correct"


V = np.logspace(-4, 0, 9)
MU = np.round(1 + 0.1 * np.log10(V), 6)


@pytest.mark.parametrize("v_name, v_of", [("velocity (m/s)", lambda v: v), ("v (mm/s)", lambda v: v * 1e3),
                                          ("v_mm/s", lambda v: v * 1e3), ("v (km/h)", lambda v: v * 3.6),
                                          ("log10(v_m/s)", np.log10), ("lg v [mm/s]", lambda v: np.log10(v * 1e3)),
                                          ("v (µm/s)", lambda v: v * 1e6)])
@pytest.mark.parametrize("mu_name", ["mu", "µ", "μ", "mu_dry", "COF", "mu [-]"])
def test_friction_velocity_and_mu_spellings(tmp_path, v_name, v_of, mu_name):
    text = f"{v_name},{mu_name}\n" + "".join(f"{v_of(v):.12g},{m}\n" for v, m in zip(V, MU))

    def correct(ds):
        assert np.allclose(ds["velocity"].values, V, rtol=1e-9) and np.allclose(ds["mu"].values.ravel(), MU)
    assert outcome("friction units", lambda: read_friction(_write(tmp_path, text)), correct)[0] == "correct"


@pytest.mark.parametrize("preamble, temperature, pressure", [
    ("# dry, 20 °C, 12.3 kPa", 20.0, 12.3e3), ("# 12.3 kPa, 20 °C", 20.0, 12.3e3), ("# 20 ℃", 20.0, None),
    ("# 12,3 kPa; 20 °C", 20.0, 12.3e3), ("temperature: 293.15 K", 20.0, None), ("T = 68 °F", 20.0, None),
    ("# dry, \u221220 °C", -20.0, None), ("pressure: 1.23 N/cm²", None, 12.3e3), ("# 20 C", None, None),
])
def test_friction_preamble_conditions(tmp_path, preamble, temperature, pressure):
    text = preamble + "\nv (m/s),mu\n" + "".join(f"{v:.12g},{m}\n" for v, m in zip(V, MU))
    kind, ds = outcome("friction preamble", lambda: read_friction(_write(tmp_path, text)))
    got_t = float(ds["temperature"]) if "temperature" in ds.coords else None
    got_p = float(ds["pressure"]) if "pressure" in ds.coords else None
    assert got_t == (None if temperature is None else pytest.approx(temperature))
    assert got_p == (None if pressure is None else pytest.approx(pressure))
    if temperature is None and "C" in preamble:          # written but not understood: said, and flagged
        assert kind == "warning" and ds.attrs["flag_condition_not_understood"] == 1


@pytest.mark.parametrize("preamble, tref", [("Tref: 40 °C", 40.0), ("# Tref = 313.15 K", 40.0),
                                            ("Reference temperature: 104 °F", 40.0), ("# T_ref: \u221210 °C", -10.0)])
def test_master_curve_reference_temperature_from_the_file(tmp_path, preamble, tref):
    text = preamble + "\nf (Hz),E' (MPa),E'' (MPa)\n0.1,1,0.1\n1,2,0.2\n10,3,0.3\n"
    ds = outcome("master curve", lambda: read_master_curve(_write(tmp_path, text)))[1]
    assert ds.attrs["reference_temperature"] == pytest.approx(tref)
    assert np.allclose(ds["storage_modulus"].values, [1e6, 2e6, 3e6])


@pytest.mark.parametrize("value", ["40 degC", float("nan"), -300.0, [20.0, 40.0], True])
def test_reference_temperature_arguments(tmp_path, value):
    curve = _write(tmp_path, "f (Hz),E' (MPa),E'' (MPa)\n0.1,1,0.1\n1,2,0.2\n10,3,0.3\n")
    shifts = _write(tmp_path, "T (°C),log_aT\n0,2\n20,0\n40,-2\n", "s.csv")
    for call in (lambda: read_master_curve(curve, reference_temperature=value),
                 lambda: read_shift_table(shifts, reference_temperature=value)):
        assert outcome("reader arguments", call, names=("reference_temperature",))[0] == "error"


@pytest.mark.parametrize("header, a_of", [("log_aT", lambda a: a), ("aT", lambda a: 10 ** a), ("ln aT", lambda a: a * np.log(10)),
                                          ("log10 aT", lambda a: a)])
@pytest.mark.parametrize("t_name, t_of", [("T (°C)", lambda t: t), ("T (K)", lambda t: t + 273.15),
                                          ("T (°F)", lambda t: 1.8 * t + 32)])
def test_shift_table_spellings(tmp_path, header, a_of, t_name, t_of):
    temps, log_at = np.array([-20.0, 0.0, 20.0, 40.0]), np.array([5.0, 2.5, 0.0, -2.0])
    text = f"{t_name},{header}\n" + "".join(f"{t_of(t):.12g},{a_of(a):.12g}\n" for t, a in zip(temps, log_at))

    def correct(ds):
        assert np.allclose(ds["temperature"].values, temps) and np.allclose(ds["log_aT"].values, log_at, atol=1e-9)
        assert ds.attrs["reference_temperature"] == pytest.approx(20.0)
    assert outcome("shift table", lambda: read_shift_table(_write(tmp_path, text)), correct)[0] == "correct"


@pytest.mark.parametrize("call, names", [
    (lambda p: read_dma(p, encoding=5), ("encoding",)), (lambda p: read_dma(p, units="MPa"), ("units",)),
    (lambda p: read_dma(p, columns="T,f,E',E''"), ("columns",)), (lambda p: read_dma(p, temperature_resolution=-1),
                                                                   ("temperature_resolution",)),
    (lambda p: read_dma(p, deformation="torsion"), ("deformation",)), (lambda p: read_dma(p, format="zzz"), ("zzz",)),
    (lambda p: read_friction(p, aggregate="median"), ("aggregate",)), (lambda p: read_psd(p, psd_dimension=3),
                                                                       ("psd_dimension",)),
    (lambda p: read_profile(p, x_unit="parsec2"), ("parsec2",)), (lambda p: read_dma(p, encoding="klingon"),
                                                                  ("klingon",)),
])
def test_reader_arguments(tmp_path, call, names):
    path = _write(tmp_path, dma_text())
    assert outcome("reader arguments", lambda: call(path), names=names)[0] == "error"


def test_paths(tmp_path):
    good = _write(tmp_path, dma_text(), "good.csv")
    os.symlink(good, tmp_path / "link.csv")
    os.symlink(tmp_path / "gone.csv", tmp_path / "dangling.csv")
    assert outcome("paths", lambda: read_dma(tmp_path / "link.csv"), dma_correct)[0] == "correct"
    for path, names in ((tmp_path / "dangling.csv", ("dangling.csv",)), (tmp_path / "none.csv", ("none.csv",)),
                        (tmp_path, ("directory",)), (5, ("int",)), (None, ("NoneType",))):
        for reader in (read_dma, read_profile, read_friction, read_psd, read_master_curve, read_shift_table):
            assert outcome("paths", lambda: reader(path), names=names)[0] == "error"


# --------------------------------------------------------------------------------------------------------------
# the archive
# --------------------------------------------------------------------------------------------------------------
BASE = xr.Dataset({"storage_modulus": ("frequency", [1e6, 2e6, 3e6], {"units": "Pa"})},
                  coords={"frequency": ("frequency", [1.0, 10.0, 100.0], {"units": "Hz"})})


@pytest.mark.parametrize("value", [{"a": 1}, [1, "a"], None, True, {"a": {"b": [1, {"c": 2}]}}, np.int64(3),
                                   1 + 2j, (1, 2), 10 ** 30, [], "µ ünïcode \u2212"])
def test_archive_attribute_values_round_trip(tmp_path, value):
    ds = BASE.assign_attrs(extra=value)
    to_netcdf(ds, tmp_path / "a.nc")
    back = outcome("archive attrs", lambda: open_dataset(tmp_path / "a.nc"))[1]
    got = back.attrs["extra"]
    assert got == value or (isinstance(value, tuple) and list(got) == list(value)), (type(got), got)


@pytest.mark.parametrize("name", ["a/b", " lead", "trail ", "x" * 300, "-dash"])
def test_archive_names_netcdf_cannot_hold(tmp_path, name):
    ds = xr.Dataset({name: ("x", [1.0])})
    assert outcome("archive names", lambda: to_netcdf(ds, tmp_path / "n.nc"), names=("name",))[0] == "error"
    assert not (tmp_path / "n.nc").exists()


def test_archive_paths(tmp_path):
    to_netcdf(BASE, tmp_path / "a.nc")
    os.symlink(tmp_path / "a.nc", tmp_path / "link.nc")
    os.symlink(tmp_path / "gone.nc", tmp_path / "dangling.nc")
    (tmp_path / "text.nc").write_text("hello\n")
    for call, names in ((lambda: to_netcdf(BASE, tmp_path / "a.nc"), ("exists",)),
                        (lambda: to_netcdf(BASE, tmp_path / "link.nc"), ("link",)),
                        (lambda: to_netcdf(BASE, tmp_path / "dangling.nc"), ("dangling",)),
                        (lambda: to_netcdf(BASE, tmp_path), ("directory",)),
                        (lambda: to_netcdf(BASE, tmp_path / "no" / "x.nc"), ("no such directory",)),
                        (lambda: open_dataset(tmp_path / "text.nc"), ("not netCDF",)),
                        (lambda: open_dataset(tmp_path / "a.nc", group=5), ("group=5",)),
                        (lambda: to_netcdf({"a/../c": BASE}, tmp_path / "t.nc"), ("'..'",))):
        assert outcome("archive paths", call, names=names)[0] == "error"
    assert (tmp_path / "gone.nc").exists() is False
    back = outcome("archive paths", lambda: open_dataset(tmp_path / "link.nc"))[1]
    assert back["storage_modulus"].values.tolist() == [1e6, 2e6, 3e6]


# --------------------------------------------------------------------------------------------------------------
# hypothesis: DMA tables in random encodings, line ends, delimiters, unit spellings and missing cells
# --------------------------------------------------------------------------------------------------------------
MODULUS_UNITS = {"(MPa)": 1.0, "[kPa]": 1e3, "(Pa)": 1e6, "in MPa": 1.0, "(N/mm²)": 1.0}
TEMPERATURE_UNITS = {"(°C)": lambda t: t, "(℃)": lambda t: t, "[K]": lambda t: t + 273.15, "(°F)": lambda t: 1.8 * t + 32}


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(encoding=st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "cp949", "cp1252", "shift_jis"]),
       newline=st.sampled_from(["\n", "\r\n"]), sep=st.sampled_from([",", ";", "\t"]),
       trailing=st.booleans(), e_unit=st.sampled_from(sorted(MODULUS_UNITS)),
       t_unit=st.sampled_from(sorted(TEMPERATURE_UNITS)),
       cell=st.sampled_from([None, "", "nan", "NA", "#N/A", "null", "---"]))
def test_fuzz_dma_tables_give_the_written_values(tmp_path, encoding, newline, sep, trailing, e_unit, t_unit, cell):
    text = dma_text(t_name=f"T {t_unit}", e1=f"E' {e_unit}", e2=f"E'' {e_unit}", sep=sep,
                    t_of=TEMPERATURE_UNITS[t_unit], scale=MODULUS_UNITS[e_unit], newline=newline,
                    trailing=sep if trailing else "", cell=cell)
    try:
        raw = text.encode(encoding)
    except UnicodeEncodeError:         # ℃ has no cp1252 code
        return
    path = _write(tmp_path, raw, name="fuzz.csv")
    kind, _ = outcome("fuzz dma", lambda: read_dma(path), lambda ds: dma_correct(ds, missing_loss=cell is not None))
    assert kind in ("correct", "warning")


# --------------------------------------------------------------------------------------------------------------
# plots and the CLI (slow)
# --------------------------------------------------------------------------------------------------------------
def test_plots_refuse_the_wrong_data_by_name():
    import matplotlib

    matplotlib.use("Agg")
    from fricxr.plot import dma as pdma
    from fricxr.plot import fit as pfit
    from fricxr.plot import surface as psurf

    sweeps = fricxr.schema.dma_sweep(np.array([0.0, 20.0]), np.array([1.0, 10.0]), np.full((2, 2), 1e6),
                                     np.full((2, 2), 1e5))
    master = sweeps.isel(temperature=0, drop=True)
    for call, names in ((lambda: pdma.isotherms(master), ("isotherms",)),
                        (lambda: pdma.isotherms(sweeps, quantity="zz"), ("zz",)),
                        (lambda: pdma.master_curve(sweeps), ("master_curve",)),
                        (lambda: pdma.master_curve(master.isel(frequency=slice(0, 0))), ("no points",)),
                        (lambda: pdma.shift_factors(master), ("log_aT",)),
                        (lambda: pfit.fit_case(master), ("fit_case",)),
                        (lambda: psurf.hdc(master), ("hdc",))):
        assert outcome("plots", call, names=names)[0] == "error"
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.mark.slow
def test_cli_refusals_and_a_study_of_one_file_per_isotherm(tmp_path, capsys):
    from fricxr import cli

    temps = (-20, -10, 0, 10, 20, 40)
    f = np.logspace(-1, 1.5, 8)
    for t in temps:
        log_at = -8.86 * (t - 20) / (101.6 + t - 20)
        x = 1j * 2 * np.pi * f * 10 ** log_at * 1e-3
        e = 2.0 + 498.0 * x ** 0.5 / (1 + x ** 0.5)
        rows = "".join(f"{t}\t{a:.8g}\t{b.real:.8g}\t{b.imag:.8g}\n" for a, b in zip(f, e))
        _write(tmp_path, "T (°C)\tf (Hz)\tE' (MPa)\tE'' (MPa)\n" + rows, f"T{t}.txt")
    out = tmp_path / "mc"
    assert cli.main(["mastercurve", str(tmp_path / "T*.txt"), "--out", str(out)]) == 0
    archive, = out.glob("*_mastercurve.nc")
    shifts = fricxr.io.open_dataset(archive, group="wlf")
    assert float(shifts["C1"]) == pytest.approx(8.86, rel=1e-3) and float(shifts["C2"]) == pytest.approx(101.6, rel=1e-3)
    capsys.readouterr()
    for argv, names in ((["mastercurve", str(tmp_path / "T*.txt"), "--out", str(out)], ("--overwrite",)),
                        (["mastercurve", str(tmp_path / "T0.txt"), "--out", str(tmp_path / "o1")], ("at least 3",)),
                        (["mastercurve", str(tmp_path / "T*.txt"), "-T", "nan", "--out", str(tmp_path / "o2")],
                         ("--reference-temperature",)),
                        (["mastercurve", str(tmp_path / "zz*.txt"), "--out", str(tmp_path / "o3")], ("pattern",)),
                        (["mastercurve", str(tmp_path / "T*.txt"), "--units", "modulus", "--out", str(tmp_path / "o4")],
                         ("QUANTITY=UNIT",))):
        try:
            code = cli.main(argv)
        except SystemExit as exc:                # argparse's own refusals exit
            code = exc.code
        assert code == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err and any(n in err for n in names), err
        OUTCOMES["cli", "error"] += 1
    OUTCOMES["cli", "correct"] += 1
