"""The command line: help, clear errors for bad files, single-stage runs."""

from __future__ import annotations

import subprocess
import sys

import pytest

from fricxr import cli


def test_help_lists_the_subcommands(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for command in ("demo", "mastercurve", "roughness", "simulate", "fit"):
        assert command in text


@pytest.mark.parametrize("command", ["demo", "mastercurve", "roughness", "simulate", "fit"])
def test_every_subcommand_has_help(command, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main([command, "--help"])
    assert exc.value.code == 0
    assert "usage: fricxr " + command in capsys.readouterr().out


def test_missing_file_is_a_one_line_error(tmp_path, capsys):
    code = cli.main(["roughness", str(tmp_path / "nope.dat"), "--out", str(tmp_path / "o")])
    assert code == 2
    err = capsys.readouterr().err
    assert "nope.dat" in err and "Traceback" not in err


def test_directory_instead_of_file(tmp_path, capsys):
    code = cli.main(["mastercurve", str(tmp_path), "--out", str(tmp_path / "o")])
    assert code == 2
    assert str(tmp_path) in capsys.readouterr().err


def test_console_script_module_entry_point():
    out = subprocess.run([sys.executable, "-m", "fricxr.cli", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("fricxr ")


@pytest.fixture(scope="module")
def stage_outputs(tmp_path_factory):
    """mastercurve on the real ARES export and roughness on the real CAPTIF profile, via the CLI."""
    import warnings

    from fricxr import datasets

    out = tmp_path_factory.mktemp("cli")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert cli.main(["mastercurve", str(datasets.path("ares_3m468mp")), "--out", str(out / "dma")]) == 0
        assert cli.main(["roughness", str(datasets.path("captif_station0")), "--out", str(out / "surf")]) == 0
    return out


def test_mastercurve_and_roughness_write_netcdf_and_png(stage_outputs):
    import fricxr

    prony = fricxr.open_dataset(stage_outputs / "dma" / "test_frequency_sweep_tts_ARES_prony.nc")
    assert prony.attrs["representation"] == "prony" and prony.attrs["deformation"] == "shear"
    assert (stage_outputs / "dma" / "test_frequency_sweep_tts_ARES_master_curves.png").stat().st_size > 10_000
    d = fricxr.open_dataset(stage_outputs / "surf" / "20211011_aylesbury_dec_station_0_descriptors.nc")
    assert 2.0 < float(d.D2) < 3.0 and d.xi_perp.attrs["units"] == "m"


def test_simulate_and_fit_from_the_stage_files(stage_outputs, tmp_path, capsys):
    import warnings

    import numpy as np

    import fricxr

    material = stage_outputs / "dma" / "test_frequency_sweep_tts_ARES_prony.nc"
    surface = stage_outputs / "surf" / "20211011_aylesbury_dec_station_0_descriptors.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert cli.main(["simulate", "--material", str(material), "--surface", str(surface), "--b", "5",
                         "--out", str(tmp_path / "sim")]) == 0
        sim = fricxr.open_dataset(tmp_path / "sim" / "simulation.nc")
        assert sim.mu_hys.dims == ("velocity",) and bool(np.all(np.isfinite(sim.mu_hys)))
        # measured wet curve = that simulation with b = 5 (x 1.0): the fit must return b = 5
        v, mu = sim.velocity.values, sim.mu_hys.values
        csv = tmp_path / "wet.csv"
        csv.write_text("velocity,mu,condition\nm/s,1,\n" + "".join(f"{a},{b},wet\n" for a, b in zip(v, mu)))
        assert cli.main(["fit", str(csv), "--material", str(material), "--surface", str(surface),
                         "--out", str(tmp_path / "fit")]) == 0
    fitted = fricxr.open_dataset(tmp_path / "fit" / "fit.nc")
    assert float(fitted.b.squeeze()) == pytest.approx(5.0, rel=1e-6)


def test_real_demo_path(tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert cli.main(["demo", "--real", "--quiet", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fricxr-demo-real.nc").is_file()
    assert {"ares_master_curves.png", "captif_surface.png"} <= {p.name for p in (tmp_path / "figures").iterdir()}
