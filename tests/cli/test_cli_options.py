"""A CLI that refuses nonsense and reaches as far as the API (issues 18 and 21).

Every numeric option is range-checked with the API's table (``fricxr.ranges.PHYSICAL_RANGES``),
found by walking the parser, so a new option without a range fails here; contradictory options
are refused; hints name the flags; ``~`` is expanded; text master curves, shift tables and
instrument maps are read by content.
"""

from __future__ import annotations

import argparse
import math
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import cli
from fricxr.datasets import virtual_lab
from fricxr.pipeline import hints, runners
from fricxr.pipeline.stages import surface_stage
from fricxr.ranges import PHYSICAL_RANGES

DATA = Path(__file__).resolve().parents[1] / "io" / "data"


@pytest.fixture(autouse=True)
def _no_fricxr_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fricxr.FricxrWarning)
        yield


def _code(argv) -> int:
    """Exit code of ``fricxr argv``: usage errors raise SystemExit, the others return."""
    try:
        return cli.main(argv)
    except SystemExit as exc:
        return exc.code


def _err(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("fricxr: error: ") and "\n" not in err and "Traceback" not in err, err
    return err


# --------------------------------------------------------------------------
# every numeric option, range-checked from the API's table
# --------------------------------------------------------------------------

#: the smallest command line each subcommand parses (files are not opened before the options are checked)
BASE = {
    "demo": ["demo"],
    "mastercurve": ["mastercurve", "sweep.txt"],
    "roughness": ["roughness", "road.txt"],
    "simulate": ["simulate", "--material", "m.nc", "--surface", "s.nc"],
    "fit": ["fit", "mu.csv", "--material", "m.nc", "--surface", "s.nc"],
    "persson": ["persson", "m.nc", "psd.txt", "--pressure", "1e4"],
    "datasets": ["datasets"],
}


def _subparsers():
    parser = cli._parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def _numeric_options():
    """(command, flag, table key, nargs) of every option whose value is a number."""
    out = []
    for command, sub in _subparsers().items():
        for action in sub._actions:
            if action.option_strings and isinstance(action.type, cli.Ranged):
                out.append((command, max(action.option_strings, key=len), action.type.key, action.nargs))
    return out


def test_every_numeric_option_has_a_range_from_the_api_table():
    """No option takes a bare float or int: each is a Ranged type of a PHYSICAL_RANGES key (or a fixed choice)."""
    for command, sub in _subparsers().items():
        for action in sub._actions:
            if action.type in (float, int) and not action.choices:
                pytest.fail(f"fricxr {command} {action.option_strings}: a number without a range check")
    found = _numeric_options()
    assert {key for *_, key, _ in found} <= set(PHYSICAL_RANGES)
    flags = {(c, f) for c, f, *_ in found}
    for expected in [("simulate", "--tau0"), ("simulate", "--b"), ("simulate", "--vmin"), ("simulate", "--n"),
                     ("fit", "--b-range"), ("persson", "--poisson"), ("fit", "--pressure"),
                     ("persson", "--q1"), ("persson", "--gamma"), ("roughness", "--lag-max"),
                     ("mastercurve", "--reference-temperature"), ("persson", "--shifts-reference-temperature")]:
        assert expected in flags


def _bad_values(key):
    low, high, low_inc, high_inc, _ = PHYSICAL_RANGES[key]
    values = ["nan", "inf" if math.isinf(high) else f"{high + 1:g}"]
    if math.isfinite(low):
        values.append(f"{low - 1:g}")
        if not low_inc:
            values.append(f"{low:g}")                      # the excluded bound itself
    if math.isfinite(high) and not high_inc:
        values.append(f"{high:g}")
    return values


CASES = [(command, flag, key, nargs, value) for command, flag, key, nargs in _numeric_options()
         for value in _bad_values(key)]


@pytest.mark.parametrize("command, flag, key, nargs, value", CASES,
                         ids=[f"{c}{f}={v}" for c, f, _, _, v in CASES])
def test_an_out_of_range_value_is_a_usage_error_naming_the_flag_and_range(command, flag, key, nargs, value, capsys):
    values = [value] + (["10"] * (nargs - 1) if isinstance(nargs, int) else [])
    assert _code(BASE[command] + [flag, *values]) == 2
    err = _err(capsys)
    assert f"argument {flag}" in err and "is outside" in err and PHYSICAL_RANGES[key][4] in err


@pytest.mark.parametrize("command, flag, key, nargs", _numeric_options(),
                         ids=[f"{c}{f}" for c, f, _, _ in _numeric_options()])
def test_an_in_range_value_parses_to_that_number(command, flag, key, nargs):
    low, high, *_ = PHYSICAL_RANGES[key]
    good = 0.25 if (low, high) == (0.0, 0.5) else (0.5 if high <= 1 else (20.0 if low < -100 else 3.0))
    values = [f"{good:g}"] * (nargs if isinstance(nargs, int) else 1)
    args = cli._parser().parse_args(BASE[command] + [flag, *values])
    dest = next(a.dest for a in _subparsers()[command]._actions if flag in a.option_strings)
    got = getattr(args, dest)
    assert (got if isinstance(got, list) else [got]) == [good] * len(values)


def test_tau0_minus_one_fails_instead_of_running_wet(capsys):
    """Issue 21: 'fricxr simulate --tau0 -1' used to exit 0 with tau0 = 0."""
    assert _code(BASE["simulate"] + ["--tau0", "-1"]) == 2
    assert "--tau0: -1 is outside (0, inf) (interfacial shear strength [Pa])" in _err(capsys)
    assert _code(BASE["simulate"] + ["--tau0", "abc"]) == 2
    assert "'abc' is not a number" in _err(capsys)


# --------------------------------------------------------------------------
# contradictory or ineffective options
# --------------------------------------------------------------------------

@pytest.mark.parametrize("argv, needle", [
    (BASE["fit"] + ["--b", "5", "--b-range", "1", "10"], "--b 5 fixes b, --b-range bounds it"),
    (BASE["fit"] + ["--b-range", "10", "1"], "--b-range 10.0 1.0: give finite 0 < lo < hi for b"),
    (BASE["simulate"] + ["--shifts", "t.csv"], "--shifts takes the material to a test temperature: give --temperature"),
    (BASE["persson"] + ["--shifts", "t.csv"], "give --temperature"),
    (BASE["simulate"] + ["--shifts-reference-temperature", "20"], "give --shifts or leave it out"),
    (BASE["simulate"] + ["--temperature", "0", "--log-columns", "aT"], "--log-columns aT describes the --shifts table"),
    (BASE["simulate"] + ["--log-columns", "velocity"], "--log-columns velocity: not a column of this command's files"),
    (BASE["simulate"] + ["--vc", "1e-3"], "--vc: adhesion parameters, used only for dry friction; give --tau0"),
    (BASE["simulate"] + ["--n", "0.3", "--modulus-ratio", "5"], "--modulus-ratio, --n: adhesion parameters"),
    (BASE["simulate"] + ["--vmin", "1e-2", "--vmax", "1e-3"], "give --vmin < --vmax"),
    (BASE["persson"] + ["--vmin", "1", "--vmax", "1"], "give --vmin < --vmax"),
    (BASE["roughness"] + ["--lag-min", "1e-3", "--lag-max", "1e-4"], "give --lag-min < --lag-max"),
])
def test_contradictory_options_are_refused_before_any_file_is_read(argv, needle, tmp_path, capsys):
    assert _code(argv + ["--out", str(tmp_path / "o")]) == 2
    assert needle in _err(capsys)
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------
# hints in CLI terms
# --------------------------------------------------------------------------

@pytest.mark.parametrize("python, flags", [
    ("pass x_unit='um' and height_unit='nm'.", "pass --x-unit um and --height-unit nm."),
    ("pass x_unit= and height_unit=.", "pass --x-unit and --height-unit."),
    ("or pass columns=['velocity', 'mu'].", "or pass --columns velocity,mu."),
    ("pass units={'frequency': 'rad/s', 'modulus': 'MPa'}.", "pass --units frequency=rad/s,modulus=MPa."),
    ("(if the column holds log10 v, pass log_velocity=True)", "(if the column holds log10 v, pass --log-columns velocity)"),
    ("pass psd_dimension=1 or 2", "pass --psd-dimension 1 or 2"),
    ("Pass resample=True to interpolate", "Pass --resample to interpolate"),
    ("first, e.g. ds.interp(x=np.linspace(x0, x1, n)).", "first, e.g. with --resample."),
    ("add one with ds.expand_dims(condition=['wet']) (or 'dry').", "add one with --condition wet (or --condition dry)."),
    ("pass --overwrite (overwrite=True) to replace it", "pass --overwrite to replace it"),
    ("pass reference_temperature=<degC> or shifts=<its shift table>.",
     "pass --reference-temperature <degC> or --shifts <its shift table>."),
    ("shifts = fricxr.dma.rereference(shifts, reference_temperature=20).",      # a Python call stays one
     "shifts = fricxr.dma.rereference(shifts, reference_temperature=20)."),
    ("give psd_unit='m^4'", "give psd_unit='m^4'"),                                # no flag: unchanged
])
def test_python_hints_become_flags(python, flags):
    assert hints.as_flags(python) == flags


def test_a_friction_unit_hint_names_velocity_unit(tmp_path, capsys):
    # `fricxr fit --velocity-unit kg` answered "pass units={'velocity': '<unit>'}", a Python keyword fit has no flag for
    assert hints.as_flags("pass units={'velocity': '<unit>'}.", {"--velocity-unit"}) == "pass --velocity-unit <unit>."
    mu = tmp_path / "mu.csv"
    mu.write_text("v (m/s),mu\n0.001,0.5\n0.01,0.6\n0.1,0.7\n")
    assert cli.main(["fit", str(mu), "--velocity-unit", "kg", "--material", str(mu), "--surface", str(mu),
                     "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--velocity-unit <unit>" in err and "units={" not in err


def test_only_the_commands_own_flags_are_named():
    assert hints.as_flags("pass x_unit='um' or temperature=20.", {"--x-unit"}) == "pass --x-unit um or temperature=20."
    shift = hints.as_flags("pass reference_temperature=<degC>.", extra=hints.SHIFT_TABLE_CLI_FLAGS)
    assert shift == "pass --shifts-reference-temperature <degC>."


def test_a_headerless_profile_without_units_names_the_flags(tmp_path, capsys):
    path = tmp_path / "road.txt"
    np.savetxt(path, np.column_stack([np.arange(64) * 0.01, np.sin(np.arange(64))]))
    assert cli.main(["roughness", str(path), "--out", str(tmp_path / "o")]) == 2
    err = _err(capsys)
    assert "--x-unit" in err and "x_unit=" not in err and "height_unit=" not in err


def test_a_friction_file_without_condition_names_the_flag(tmp_path, stage, capsys):
    csv = tmp_path / "mu.csv"
    csv.write_text("velocity,mu\nm/s,1\n" + "".join(f"{v:g},0.5\n" for v in np.logspace(-5, -2, 6)))
    assert cli.main(["fit", str(csv), "--material", str(stage["material"]), "--surface", str(stage["surface"]),
                     "--out", str(tmp_path / "o")]) == 2
    err = _err(capsys)
    assert "--condition wet" in err and "expand_dims" not in err


def test_warnings_name_the_flags(tmp_path, stage, capsys):
    import sys

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        # as outside pytest (which records warnings instead of showing them): shown through formatwarning
        warnings.showwarning = lambda m, c, f, n, file=None, line=None: sys.stderr.write(
            warnings.formatwarning(m, c, f, n, line))
        assert cli.main(["simulate", "--material", str(stage["material"]), "--surface", str(stage["surface"]),
                         "--vmin", "1e-4", "--vmax", "1e-3", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err
    assert "no test temperature given" in err and "--temperature" in err and "temperature=..." not in err


# --------------------------------------------------------------------------
# paths, text master curves, shift tables, instrument maps, the new numeric options
# --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def stage(tmp_path_factory):
    folder = tmp_path_factory.mktemp("stage")
    material = virtual_lab.materials().isel(filler=0, drop=True)
    surface = virtual_lab.surfaces().sel(substrate="granite", drop=True)
    fricxr.io.to_netcdf(material, folder / "material.nc")
    fricxr.io.to_netcdf(surface, folder / "surface.nc")
    master = folder / "lonely" / "master.csv"              # a text master curve without its shift table
    master.parent.mkdir()
    shutil.copy(DATA / "compound_B_master.csv", master)
    shifts = folder / "shifts.csv"
    shutil.copy(DATA / "compound_B_shifts.csv", shifts)
    return {"material": folder / "material.nc", "surface": folder / "surface.nc", "master": master,
            "shifts": shifts, "surface_ds": surface}


def test_tilde_in_paths_is_the_home_folder(tmp_path, stage, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path))
    assert cli.main(["simulate", "--material", str(stage["material"]), "--surface", str(stage["surface"]),
                     "--vmin", "1e-4", "--vmax", "1e-3", "--out", "~/results"]) == 0
    assert (tmp_path / "results" / "simulation.nc").is_file()
    assert not Path("~").exists()


def _simulate(argv, out):
    assert cli.main(["simulate", *argv, "--vmin", "1e-4", "--vmax", "1e-2", "--out", str(out)]) == 0
    return fricxr.open_dataset(out / "simulation.nc")


def test_a_text_master_curve_is_read_by_content(tmp_path, stage, capsys):
    """Issue 18: a text master curve was 'truncated, corrupt or not netCDF'; now it is read_master_curve's."""
    base = ["--material", str(stage["master"]), "--surface", str(stage["surface"]), "--b", "5"]
    assert cli.main(["simulate", *base, "--out", str(tmp_path / "no")]) == 2
    err = _err(capsys)
    assert "--reference-temperature <degC>" in err and "reference_temperature=" not in err
    sim = _simulate(base + ["--reference-temperature", "40"], tmp_path / "a")
    master = fricxr.io.read_master_curve(stage["master"], reference_temperature=40.0)
    expected = fricxr.friction.simulate(master, stage["surface_ds"], sim["velocity"].values,
                                        12.3e3, b=5.0)                   # the curve as given (THEORY.md §16.6)
    np.testing.assert_allclose(sim["mu_hys"].values, expected["mu_hys"].values, rtol=1e-10)
    assert sim.attrs["reference_temperature"] == 40.0
    # the same curve referenced by its shift table (aT = 1 at 39.96 degC), taken to 20 degC
    at_20 = _simulate(base + ["--shifts", str(stage["shifts"]), "--temperature", "20"], tmp_path / "b")
    table = fricxr.io.read_shift_table(stage["shifts"])
    referenced = fricxr.io.read_master_curve(stage["master"], shifts=table)
    expected = fricxr.friction.simulate(referenced, stage["surface_ds"],
                                        at_20["velocity"].values, 12.3e3, b=5.0, temperature=20.0, shifts=table)
    np.testing.assert_allclose(at_20["mu_hys"].values, expected["mu_hys"].values, rtol=1e-10)
    assert not np.allclose(at_20["mu_hys"].values, sim["mu_hys"].values, rtol=0.05)


def test_text_options_are_refused_for_a_netcdf_material(tmp_path, stage, capsys):
    base = ["simulate", "--material", str(stage["material"]), "--surface", str(stage["surface"]),
            "--out", str(tmp_path)]
    assert cli.main(base + ["--reference-temperature", "30"]) == 2
    assert "referenced at 20 degC" in _err(capsys)
    assert cli.main(base + ["--material-units", "modulus=MPa"]) == 2
    assert "--material-units" in _err(capsys)
    assert cli.main(base + ["--reference-temperature", "20", "--vmin", "1e-4", "--vmax", "1e-3"]) == 0  # its own


def test_persson_and_fit_take_a_text_master_curve(tmp_path, stage):
    master, surface = str(stage["master"]), str(stage["surface"])
    psd = tmp_path / "psd.nc"
    spectrum = fricxr.surface.bifractal_psd(stage["surface_ds"], np.logspace(3, 6, 40))
    fricxr.io.to_netcdf(spectrum, psd)
    assert cli.main(["persson", master, str(psd), "--pressure", "1e5", "--reference-temperature", "40",
                     "--gamma", "0.4", "--vmin", "1e-4", "--vmax", "1e-2", "--out", str(tmp_path / "p")]) == 0
    res = fricxr.open_dataset(tmp_path / "p" / "persson.nc")
    assert float(res.attrs["reference_temperature"]) == 40.0 and "0.4" in str(res.attrs["friction.persson_parameters"])
    curve = fricxr.io.read_master_curve(master, reference_temperature=40.0)      # used as given
    v = np.logspace(-5, -2, 8)
    mu = fricxr.friction.simulate(curve, stage["surface_ds"], v, 12.3e3, b=4.0)["mu_hys"].values
    csv = tmp_path / "wet.csv"
    csv.write_text("velocity,mu,condition\nm/s,1,\n" + "".join(f"{a:.17g},{b:.17g},wet\n" for a, b in zip(v, mu)))
    assert cli.main(["fit", str(csv), "--material", master, "--surface", surface, "--reference-temperature", "40",
                     "--pressure", "12.3e3", "--resolution", "2e-6", "--out", str(tmp_path / "f")]) == 0
    fitted = fricxr.open_dataset(tmp_path / "f" / "fit.nc")
    assert float(fitted["b"].squeeze()) == pytest.approx(4.0, rel=1e-6)
    assert float(fitted.attrs["simulate_resolution"]) == 2e-6


def test_resolution_goes_to_simulate(tmp_path, stage):
    sim = _simulate(["--material", str(stage["material"]), "--surface", str(stage["surface"]),
                     "--resolution", "5e-6"], tmp_path)
    assert sim.attrs["resolution"] == 5e-6


def _x3p(path, heights_um, dx_um):
    st = pytest.importorskip("SurfaceTopography")
    ny, nx = heights_um.shape
    st.Topography(heights_um.T, (nx * dx_um, ny * dx_um), unit="um").to_x3p(str(path))


def test_roughness_reads_an_instrument_map_through_read_topography(tmp_path, capsys):
    """Issue 18: an x3p was 'looks like a binary file'; now read_topography reads it (and --lag-max bounds the fit)."""
    line = fricxr.surface.synthetic_profile(2.37, 2.14, 30e-6, 0.06e-3, 20e-6, 2**10, 1e-6, seed=3)["height"].values
    heights = np.array([np.roll(line, 37 * i) for i in range(16)]) * 1e6
    path = tmp_path / "map.x3p"
    _x3p(path, heights, 1.0)
    assert cli.main(["roughness", str(path), "--lag-max", "1.5e-4", "--out", str(tmp_path / "o")]) == 0
    descriptors = fricxr.open_dataset(tmp_path / "o" / "map_descriptors.nc")
    expected = surface_stage(fricxr.io.read_topography(path)[["height"]], fit_options={"lag_max": 1.5e-4})
    for name in ("D1", "D2", "xi_perp", "xi_par", "s"):
        assert float(descriptors[name]) == pytest.approx(float(expected["descriptors"][name]), rel=1e-12)
    bifractal = fricxr.open_dataset(tmp_path / "o" / "map_roughness.nc", group="bifractal")
    assert float(bifractal.attrs["fit_lag_max"]) <= 1.5e-4
    assert cli.main(["roughness", str(path), "--columns", "x,height", "--out", str(tmp_path / "o2")]) == 2
    assert "--columns" in _err(capsys) and "read_topography" in capsys.readouterr().err + "read_topography"
    assert cli.main(["roughness", str(path), "--x-unit", "mm", "--height-unit", "um",
                     "--out", str(tmp_path / "o3")]) == 2
    assert "states its length unit (m)" in _err(capsys)       # per-axis units are for files that state none


def test_a_binary_file_without_surfacetopography_points_to_the_extra(tmp_path, monkeypatch, capsys):
    import builtins

    real_import = builtins.__import__

    def no_surfacetopography(name, *args, **kwargs):
        if name.startswith("SurfaceTopography"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    path = tmp_path / "scan.x3p"
    path.write_bytes(b"PK\x03\x04" + bytes(64))
    monkeypatch.setattr(builtins, "__import__", no_surfacetopography)
    assert cli.main(["roughness", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "fricxr[topography]" in _err(capsys)


def test_lag_options_reach_the_bifractal_fit(monkeypatch, tmp_path):
    seen = {}

    def fake_stage(profile, **kwargs):
        seen.update(kwargs)
        raise fricxr.FitError("stop here")

    monkeypatch.setattr(runners, "surface_stage", fake_stage)
    monkeypatch.setattr(runners, "read_surface_file", lambda *a, **k: xr.Dataset({"height": ("x", [0.0])}))
    assert cli.main(["roughness", "a.txt", "--lag-min", "1e-5", "--lag-max", "2e-3", "--out", str(tmp_path)]) == 2
    assert seen == {"fit_options": {"lag_min": 1e-5, "lag_max": 2e-3}}


@pytest.mark.parametrize("command, example", [("mastercurve", "temperature,frequency,E',E''"),
                                              ("roughness", "x,height"), ("fit", "velocity,mu")])
def test_each_command_shows_its_own_columns_example(command, example, capsys):
    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"(e.g. {example})" in text
    if command == "mastercurve":
        assert "x,height" not in text


def test_fit_takes_the_test_temperature_for_shifts_from_the_file_or_refuses(tmp_path, stage, capsys):
    """--shifts without --temperature: fine when the friction file states its temperature, refused when not."""
    temps = np.arange(-10.0, 41.0, 5.0)
    table = xr.Dataset({"log_aT": ("temperature", virtual_lab.horizontal_log_aT(temps), {"units": "1"})},
                       coords={"temperature": ("temperature", temps, {"units": "degC"})},
                       attrs={"reference_temperature": 20.0})
    fricxr.io.to_netcdf(table, tmp_path / "shifts.nc")
    material = fricxr.open_dataset(stage["material"])
    v = np.logspace(-5, -2, 8)
    mu = fricxr.friction.simulate(material, stage["surface_ds"], v, 12.3e3, b=5.0, temperature=0.0,
                                  shifts=table)["mu_hys"].values
    rows = "velocity,mu,condition\nm/s,1,\n" + "".join(f"{a:.17g},{b:.17g},wet\n" for a, b in zip(v, mu))
    (tmp_path / "plain.csv").write_text(rows)
    (tmp_path / "at0.csv").write_text("# wet run, 0 °C, 12.3 kPa\n" + rows)
    base = ["--material", str(stage["material"]), "--surface", str(stage["surface"]), "--shifts",
            str(tmp_path / "shifts.nc")]
    assert cli.main(["fit", str(tmp_path / "plain.csv"), *base, "--out", str(tmp_path / "a")]) == 2
    assert "states none; give --temperature too" in _err(capsys)
    assert cli.main(["fit", str(tmp_path / "at0.csv"), *base, "--out", str(tmp_path / "b")]) == 0
    assert float(fricxr.open_dataset(tmp_path / "b" / "fit.nc")["b"].squeeze()) == pytest.approx(5.0, rel=1e-6)


def test_binary_detection_keeps_utf16_text_as_text(tmp_path):
    from fricxr.pipeline.inputs import is_binary, is_netcdf

    text = "x,height\n0,1\n1,2\n" * 20
    for name, data in (("le.txt", text.encode("utf-16-le")), ("be.txt", text.encode("utf-16-be")),
                       ("bom.txt", text.encode("utf-16")), ("utf8.txt", text.encode())):
        (tmp_path / name).write_bytes(data)
        assert not is_binary(tmp_path / name), name
    (tmp_path / "scan.x3p").write_bytes(b"PK\x03\x04" + bytes(100))
    (tmp_path / "scan.sur").write_bytes(b"DIGITAL SURF" + bytes([0, 7, 0, 0, 1, 2, 3]) * 40)
    assert is_binary(tmp_path / "scan.x3p") and is_binary(tmp_path / "scan.sur")
    fricxr.io.to_netcdf(xr.Dataset({"a": ("x", [1.0])}), tmp_path / "a.nc")
    assert is_netcdf(tmp_path / "a.nc") and not is_netcdf(tmp_path / "utf8.txt") and not is_netcdf(tmp_path / "nope")
