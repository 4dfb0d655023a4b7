"""``--draws N --seed S`` on simulate, fit and persson: the quantiles go into the archive."""

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import cli
from fricxr.datasets import virtual_lab
from fricxr.uncertainty import propagate


@pytest.fixture(autouse=True)
def no_figures(monkeypatch):
    """The archive is what these tests check; the runners' PNG figures are tested with the CLI."""
    from fricxr.pipeline import runners

    monkeypatch.setattr(runners.figs, "render", lambda specs, out, overwrite=False: [])


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("uq_cli")
    material = virtual_lab.materials().isel(filler=0, drop=True).assign(modulus_level_stderr=xr.DataArray(0.02))
    surface = virtual_lab.surfaces().sel(substrate="granite", drop=True)
    surface = surface.assign(D2_stderr=xr.DataArray(0.01), xi_par_stderr=0.02 * surface["xi_par"])
    paths = {"material": folder / "material.nc", "surface": folder / "surface.nc"}
    fricxr.io.to_netcdf(material, paths["material"])
    fricxr.io.to_netcdf(surface, paths["surface"])
    return paths, material, surface


def test_simulate_writes_the_quantiles_of_propagate(files, tmp_path):
    paths, material, surface = files
    assert cli.main(["simulate", "--material", str(paths["material"]), "--surface", str(paths["surface"]),
                     "--b", "5", "--temperature", "20", "--draws", "16", "--seed", "3", "--out", str(tmp_path)]) == 0
    sim = fricxr.open_dataset(tmp_path / "simulation.nc")
    assert sim["mu_quantile"].dims == ("quantile", "velocity") and sim.attrs["uncertainty_seed"] == 3
    direct = propagate(material, surface, sim["velocity"].values, 12.3e3, {"b": 5.0}, draws=16, seed=3,
                       temperature=20.0)
    np.testing.assert_allclose(sim["mu_quantile"].values, direct["mu_quantile"].values, rtol=1e-12)
    assert sim.attrs["uncertainty_sources"] == ["dma", "surface", "parameters"]


@pytest.mark.parametrize("extra, text", [(["--seed", "2"], "--draws"), (["--draws", "1"], "below 2"),
                                         (["--draws", "x"], "not an integer")])
def test_draw_options_are_checked(files, tmp_path, capsys, extra, text):
    paths, _, _ = files
    args = ["simulate", "--material", str(paths["material"]), "--surface", str(paths["surface"]),
            "--temperature", "20", "--out", str(tmp_path), *extra]
    try:
        rc = cli.main(args)
    except SystemExit as stop:          # a parse-time type error ends argparse's way: exit code 2
        rc = stop.code
    err = capsys.readouterr().err
    assert rc == 2 and text in err and err.startswith("fricxr: error:")


def test_fit_writes_its_band(files, tmp_path):
    paths, material, surface = files
    v = np.logspace(-5, np.log10(3e-2), 6)
    mu = fricxr.friction.simulate(material, surface, v, 12.3e3, b=5.0, temperature=20.0)["mu_hys"].values
    mu = mu * (1 + 0.03 * np.random.default_rng(0).standard_normal(v.size))
    csv = tmp_path / "wet.csv"
    csv.write_text("velocity,mu,condition\nm/s,1,\n" + "".join(f"{a:.17g},{b:.17g},wet\n" for a, b in zip(v, mu)))
    assert cli.main(["fit", str(csv), "--material", str(paths["material"]), "--surface", str(paths["surface"]),
                     "--pressure", "12.3e3", "--temperature", "20", "--draws", "12",
                     "--out", str(tmp_path / "fit")]) == 0
    fitted = fricxr.open_dataset(tmp_path / "fit" / "fit.nc")
    q = fitted["mu_simulated_quantile"]
    assert q.dims[:2] == ("quantile", "condition")
    assert bool((q.sel(quantile=0.025) < q.sel(quantile=0.975)).all())


def test_persson_writes_its_band(files, tmp_path):
    paths, _, _ = files
    psd = tmp_path / "psd.txt"
    k = np.logspace(2, 6, 40)
    np.savetxt(psd, np.c_[k, 1e-12 * (k / 1e2) ** -3.6], header="q (1/m)  C (m^4)")
    assert cli.main(["persson", str(paths["material"]), str(psd), "--pressure", "3e5", "--temperature", "20",
                     "--psd-dimension", "2", "--draws", "6", "--out", str(tmp_path / "p")]) == 0
    res = fricxr.open_dataset(tmp_path / "p" / "persson.nc")
    assert res.attrs["uncertainty_sources_without_uncertainty"] == "surface"
    assert bool((res["mu_visc_quantile"].sel(quantile=0.975) > res["mu_visc_quantile"].sel(quantile=0.025)).all())
