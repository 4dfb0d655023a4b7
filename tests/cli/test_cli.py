"""The command line: help, one-line errors, no silent overwrite, distinct outputs, options passed through."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import cli
from fricxr.datasets import virtual_lab
from fricxr.pipeline import runners


@pytest.fixture(autouse=True)
def _no_fricxr_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fricxr.FricxrWarning)
        yield


def test_help_lists_the_subcommands(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for command in ("demo", "mastercurve", "roughness", "simulate", "fit", "datasets"):
        assert command in text


@pytest.mark.parametrize("command, options", [
    ("demo", ["--quick", "--overwrite"]),
    ("mastercurve", ["--encoding", "--columns", "--units", "--overwrite"]),
    ("roughness", ["--x-unit", "--height-unit", "--encoding", "--columns", "--resample", "--overwrite"]),
    ("simulate", ["--temperature", "--shifts", "--overwrite"]),
    ("fit", ["--b", "--b-range", "--condition", "--log-columns", "--velocity-unit", "--overwrite"]),
])
def test_every_subcommand_documents_its_options(command, options, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main([command, "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    assert "usage: fricxr " + command in text
    for option in options:
        assert option in text


def _one_line_error(capsys, needle):
    err = capsys.readouterr().err.strip()
    assert err.startswith("fricxr: error: ") and "\n" not in err and "Traceback" not in err, err
    assert needle in err, err
    return err


def test_missing_file_and_folder_instead_of_file(tmp_path, capsys):
    assert cli.main(["roughness", str(tmp_path / "nope.dat"), "--out", str(tmp_path / "o")]) == 2
    _one_line_error(capsys, "nope.dat")
    assert cli.main(["mastercurve", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    _one_line_error(capsys, "folder")


def test_wrong_format_is_a_one_line_error(tmp_path, capsys):
    junk = tmp_path / "junk.csv"
    junk.write_bytes(b"\x00\x01 not a profile \xff\xfe\n")
    assert cli.main(["roughness", str(junk), "--out", str(tmp_path / "o")]) == 2
    _one_line_error(capsys, "junk.csv")


def test_out_that_is_a_file_is_a_one_line_error(tmp_path, profile_file, capsys):
    blocker = tmp_path / "blocker"
    blocker.write_text("x")
    assert cli.main(["roughness", str(profile_file), "--x-unit", "mm", "--height-unit", "um",
                     "--out", str(blocker / "sub")]) == 2
    _one_line_error(capsys, "blocker")


def test_unexpected_errors_are_one_line_unless_debug(tmp_path, monkeypatch, capsys):
    def broken(*args, **kwargs):
        raise RuntimeError("boom")

    monkeypatch.setattr(runners, "surface_stage", broken)
    monkeypatch.setattr(runners, "read_surface_file", lambda *a, **k: xr.Dataset({"height": ("x", [0.0])}))
    assert cli.main(["roughness", "any.txt", "--out", str(tmp_path / "o")]) == 2
    _one_line_error(capsys, "RuntimeError: boom")
    with pytest.raises(RuntimeError, match="boom"):
        cli.main(["roughness", "any.txt", "--out", str(tmp_path / "o"), "--debug"])


def test_console_script_module_entry_point():
    out = subprocess.run([sys.executable, "-m", "fricxr.cli", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("fricxr ")


# --------------------------------------------------------------------------
# roughness on a small headerless profile: units on the command line, no overwrite, distinct names
# --------------------------------------------------------------------------

DX_MM, RMS_UM = 0.004, 12.0


@pytest.fixture(scope="module")
def profile_file(tmp_path_factory):
    """A headerless 2-column profile: x in mm, heights in µm (the reader cannot know the units)."""
    p = fricxr.surface.synthetic_profile(2.37, 2.14, 310e-6, 0.9e-3, 93e-6, 2**12, DX_MM * 1e-3, seed=3)
    z = p["height"].values
    z = (z - z.mean()) / z.std() * RMS_UM
    path = tmp_path_factory.mktemp("profiles") / "road.txt"
    np.savetxt(path, np.column_stack([np.arange(z.size) * DX_MM, z]), fmt="%.6f")
    return path


@pytest.mark.figures
def test_roughness_takes_the_units_from_the_command_line(tmp_path, profile_file, capsys):
    assert cli.main(["roughness", str(profile_file), "--out", str(tmp_path)]) == 2
    _one_line_error(capsys, "unit")
    assert cli.main(["roughness", str(profile_file), "--x-unit", "mm", "--height-unit", "um",
                     "--out", str(tmp_path)]) == 0
    levelled = fricxr.open_dataset(tmp_path / "road_roughness.nc", group="levelled")
    assert float(levelled["x"].diff("x").mean()) == pytest.approx(DX_MM * 1e-3, rel=1e-9)
    x_mm, z_um = np.loadtxt(profile_file).T
    expected = fricxr.surface.level(fricxr.constructors.profile_dataset(z_um * 1e-6, x=x_mm * 1e-3))
    np.testing.assert_allclose(levelled["height"].values, expected["height"].values, rtol=1e-9, atol=1e-15)
    assert (tmp_path / "road_surface.png").stat().st_size > 10_000


def test_outputs_are_never_replaced_silently_and_never_collide(tmp_path, profile_file, capsys):
    a, b = tmp_path / "A", tmp_path / "B"
    a.mkdir(), b.mkdir()
    (a / "road.txt").write_bytes(profile_file.read_bytes())
    heights = np.loadtxt(profile_file)
    heights[:, 1] *= 2.0
    np.savetxt(b / "road.txt", heights, fmt="%.6f")
    args = ["roughness", str(a / "road.txt"), str(b / "road.txt"), "--x-unit", "mm", "--height-unit", "um",
            "--out", str(tmp_path / "out")]
    assert cli.main(args) == 0
    rms = {k: float(fricxr.open_dataset(tmp_path / "out" / f"{k}_road_descriptors.nc")["sigma_hd"])
           for k in ("A", "B")}
    assert rms["B"] == pytest.approx(2 * rms["A"], rel=1e-6)
    before = (tmp_path / "out" / "A_road_descriptors.nc").read_bytes()
    capsys.readouterr()
    assert cli.main(args) == 2
    _one_line_error(capsys, "--overwrite")
    assert (tmp_path / "out" / "A_road_descriptors.nc").read_bytes() == before
    for suffix in runners.ROUGHNESS_OUTPUTS:                                   # A alone is named road_*
        (tmp_path / "out" / f"road{suffix}").write_bytes(b"stale")
    alone = args[:2] + args[3:]
    assert cli.main(alone) == 2
    assert cli.main(alone + ["--overwrite"]) == 0
    assert float(fricxr.open_dataset(tmp_path / "out" / "road_descriptors.nc")["sigma_hd"]) == rms["A"]


def test_output_stems_are_distinct(tmp_path):
    assert runners.output_stems(["x/a.csv", "y/b.csv"]) == ["a", "b"]
    assert runners.output_stems(["A/road.csv", "B/road.csv"]) == ["A_road", "B_road"]
    assert runners.output_stems(["p/A/road.csv", "q/A/road.csv"]) == ["p_A_road", "q_A_road"]


def test_reader_options_are_passed_only_when_given(monkeypatch):
    seen = []

    def read_profile(path, *, x_unit=None, height_unit=None, encoding=None):
        seen.append((x_unit, height_unit, encoding))
        return "read"

    assert runners.call_reader(read_profile, __file__) == "read"
    assert runners.call_reader(read_profile, __file__, x_unit="mm", encoding=None) == "read"
    assert seen == [(None, None, None), ("mm", None, None)]
    with pytest.raises(fricxr.FricxrError, match="--columns: not supported by fricxr.io.read_profile"):
        runners.call_reader(read_profile, __file__, columns=["x", "height"])


# --------------------------------------------------------------------------
# simulate and fit on small stage files
# --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def stage_files(tmp_path_factory):
    """A Prony material (S0K), descriptors (granite) and a shift table, as 'fricxr mastercurve/roughness' write them."""
    folder = tmp_path_factory.mktemp("stage")
    material = virtual_lab.materials().isel(filler=0, drop=True)
    surface = virtual_lab.surfaces().sel(substrate="granite", drop=True)
    temps = np.arange(-10.0, 41.0, 5.0)
    shifts = xr.Dataset({"log_aT": ("temperature", virtual_lab.horizontal_log_aT(temps), {"units": "1"})},
                        coords={"temperature": ("temperature", temps, {"units": "degC"})},
                        attrs={"reference_temperature": 20.0})
    paths = {"material": folder / "material.nc", "surface": folder / "surface.nc", "shifts": folder / "shifts.nc"}
    for name, ds in (("material", material), ("surface", surface), ("shifts", shifts)):
        fricxr.io.to_netcdf(ds, paths[name])
    return paths, material, surface, shifts


def test_simulate_at_a_test_temperature_through_a_shift_table(stage_files, tmp_path):
    paths, material, surface, shifts = stage_files
    assert cli.main(["simulate", "--material", str(paths["material"]), "--surface", str(paths["surface"]),
                     "--b", "5", "--temperature", "0", "--shifts", str(paths["shifts"]),
                     "--out", str(tmp_path)]) == 0
    sim = fricxr.open_dataset(tmp_path / "simulation.nc")
    expected = fricxr.friction.simulate(material, surface, sim["velocity"].values, 12.3e3, b=5.0, temperature=0.0,
                                        shifts=shifts)
    np.testing.assert_allclose(sim["mu_hys"].values, expected["mu_hys"].values, rtol=1e-12)
    at_reference = fricxr.friction.simulate(material, surface, sim["velocity"].values, 12.3e3, b=5.0)
    assert not np.allclose(sim["mu_hys"].values, at_reference["mu_hys"].values, rtol=0.05)  # 0 °C is not 20 °C
    assert {"friction_mu.png", "friction_contact.png"} <= {p.name for p in tmp_path.iterdir()}


def test_simulate_runner_takes_model_options(stage_files, tmp_path):
    paths, material, surface, _ = stage_files
    runners.run_simulate(paths["material"], paths["surface"], tmp_path,
                         conditions={"pressure": 12.3e3, "velocity": np.logspace(-4, -2, 5), "temperature": 20.0},
                         parameters={"b": 5.0}, options=fricxr.friction.SimulateOptions(penetration="summit"))
    sim = fricxr.open_dataset(tmp_path / "simulation.nc")
    assert sim.attrs["penetration_depth_definition"] == "summit"
    expected = fricxr.friction.simulate(material, surface, sim["velocity"].values, 12.3e3, b=5.0, temperature=20.0,
                                        penetration="summit")
    np.testing.assert_allclose(sim["mu_hys"].values, expected["mu_hys"].values, rtol=1e-12)


@pytest.mark.figures
def test_fit_recovers_b_from_a_simulated_wet_curve(stage_files, tmp_path):
    paths, material, surface, _ = stage_files
    v = np.logspace(-5, np.log10(3e-2), 12)
    mu = fricxr.friction.simulate(material, surface, v, 12.3e3, b=5.0)["mu_hys"].values
    csv = tmp_path / "wet.csv"
    csv.write_text("velocity,mu,condition\nm/s,1,\n" + "".join(f"{a:.17g},{b:.17g},wet\n" for a, b in zip(v, mu)))
    assert cli.main(["fit", str(csv), "--material", str(paths["material"]), "--surface", str(paths["surface"]),
                     "--out", str(tmp_path / "fit")]) == 0
    fitted = fricxr.open_dataset(tmp_path / "fit" / "fit.nc")
    assert float(fitted.b.squeeze()) == pytest.approx(5.0, rel=1e-9)
    assert (tmp_path / "fit" / "fit_overview.png").stat().st_size > 10_000


def test_fit_takes_temperature_and_pressure_from_the_file_preamble(stage_files, tmp_path):
    """A wet run at 40 °C and 50 kPa, said only in the file's comment line: b comes back exact only if both are used."""
    paths, material, surface, _ = stage_files
    v = np.logspace(-5, np.log10(3e-2), 12)
    mu = fricxr.friction.simulate(material, surface, v, 50e3, b=5.0, temperature=40.0)["mu_hys"].values
    csv = tmp_path / "wet_40C.txt"
    csv.write_text("# wet run, rubber block on granite, 40 °C, 50 kPa\nvelocity;mu;condition\nm/s;1;\n"
                   + "".join(f"{a:.17g};{b:.17g};wet\n" for a, b in zip(v, mu)))
    assert cli.main(["fit", str(csv), "--material", str(paths["material"]), "--surface", str(paths["surface"]),
                     "--out", str(tmp_path / "fit")]) == 0
    fitted = fricxr.open_dataset(tmp_path / "fit" / "fit.nc")
    assert float(fitted.b.squeeze()) == pytest.approx(5.0, rel=1e-9)
    measured = fricxr.io.read_friction(csv)
    assert float(measured["temperature"]) == 40.0 and float(measured["pressure"]) == 50e3
    assert "preamble" in measured["pressure"].attrs["source"]
    # an explicit --pressure wins over the preamble (and then b no longer fits exactly)
    assert cli.main(["fit", str(csv), "--material", str(paths["material"]), "--surface", str(paths["surface"]),
                     "--pressure", "12.3e3", "--out", str(tmp_path / "fit2")]) == 0
    assert float(fricxr.open_dataset(tmp_path / "fit2" / "fit.nc").b.squeeze()) != pytest.approx(5.0, rel=1e-3)


def test_fit_options_are_passed_through(stage_files, tmp_path, monkeypatch):
    paths, *_ = stage_files
    seen = {}

    def fake_fit(measured, material, surface, pressure=None, *, b=None, options=None, **parameters):
        seen.clear()
        seen.update(b=b, options=options, **parameters)
        raise fricxr.FitError("stop here")

    monkeypatch.setattr("fricxr.friction.fitting.fit", fake_fit)
    monkeypatch.setattr(runners, "call_reader", lambda *a, **k: xr.Dataset())
    base = ["fit", "dry.csv", "--material", str(paths["material"]), "--surface", str(paths["surface"]),
            "--out", str(tmp_path)]
    assert cli.main(base + ["--b", "8", "--condition", "dry"]) == 2
    # the options object as the flags resolved it, taken as given; b a parameter of fit
    assert seen == {"b": 8.0, "options": fricxr.friction.FitOptions(condition=("dry",))}
    assert cli.main(base + ["--b-range", "2", "40", "--closure", "persson"]) == 2
    assert seen == {"b": None, "options": fricxr.friction.FitOptions(
        b_range=(2.0, 40.0), model=fricxr.friction.SimulateOptions(closure="persson"))}


# --------------------------------------------------------------------------
# real files (slower)
# --------------------------------------------------------------------------

@pytest.mark.figures
def test_mastercurve_on_the_real_ares_export(tmp_path):
    from fricxr import datasets

    assert cli.main(["mastercurve", str(datasets.path("ares_3m468mp")), "--out", str(tmp_path)]) == 0
    stem = datasets.path("ares_3m468mp").stem
    prony = fricxr.open_dataset(tmp_path / f"{stem}_prony.nc")
    assert prony.attrs["representation"] == "prony" and prony.attrs["deformation"] == "shear"
    assert float(prony.attrs["reference_temperature"]) in fricxr.io.read_dma(datasets.path("ares_3m468mp"))[
        "temperature"].values
    assert (tmp_path / f"{stem}_master_curves.png").stat().st_size > 10_000


@pytest.mark.slow
def test_real_demo_path(tmp_path):
    assert cli.main(["demo", "--real", "--quiet", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fricxr-demo-real.nc").is_file()
    assert {"ares_master_curves.png", "captif_surface.png"} <= {p.name for p in (tmp_path / "figures").iterdir()}


def test_a_spectrum_comes_from_a_profile_file_or_a_psd_archive(profile_file, tmp_path):
    psd = runners.open_spectrum(profile_file, x_unit="mm", height_unit="um")
    x_mm, z_um = np.loadtxt(profile_file).T
    expected = fricxr.surface.psd(fricxr.surface.level(fricxr.constructors.profile_dataset(z_um * 1e-6, x=x_mm * 1e-3)))
    np.testing.assert_allclose(psd["psd"].values, expected["psd"].values, rtol=1e-9)
    fricxr.io.to_netcdf(expected, tmp_path / "psd.nc")
    np.testing.assert_array_equal(runners.open_spectrum(tmp_path / "psd.nc")["psd"].values, expected["psd"].values)
    fricxr.io.to_netcdf(xr.Dataset({"mu": ("v", [1.0])}), tmp_path / "other.nc")
    with pytest.raises(fricxr.ReadError, match="neither a PSD"):
        runners.open_spectrum(tmp_path / "other.nc")


def test_usage_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["fit", "mu.csv", "--residual", "squared", "--material", "m.nc", "--surface", "s.nc"])
    assert exc.value.code == 2
    _one_line_error(capsys, "argument --residual: 'squared': use log, linear")


def test_mastercurve_passes_a_unit_map_to_the_reader(tmp_path, monkeypatch):
    seen = {}

    def fake_reader(reader, path, **options):
        seen.update(options)
        raise fricxr.ReadError("stop here")

    monkeypatch.setattr(runners, "call_reader", fake_reader)
    assert cli.main(["mastercurve", "sweep.csv", "--units", "frequency=rad/s, modulus=MPa", "--columns",
                     "temperature,frequency,E',E''", "--out", str(tmp_path)]) == 2
    assert seen == {"units": {"frequency": "rad/s", "modulus": "MPa"},
                    "columns": ["temperature", "frequency", "E'", "E''"]}
