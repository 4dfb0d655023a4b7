"""``fricxr persson``: Persson's theory on the user's material and PSD or profile files."""

import numpy as np
import pytest

import fricxr
from fricxr.cli import main


@pytest.fixture(scope="module")
def material_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("mat") / "prony.nc"
    fricxr.io.to_netcdf(fricxr.dma.synthetic_compound(300.0, 0.45, deformation="shear"), path)
    return path


def _areal_psd_file(folder):
    q = np.logspace(2, 6, 50)
    c = 1e-12 * (q / 1e2) ** -3.6                      # H = 0.8 self-affine areal PSD [m^4]
    path = folder / "road_psd.txt"
    np.savetxt(path, np.c_[q, c], header="q (1/m)  C (m^4)")
    return path, q, c


@pytest.mark.figures
def test_cli_persson_on_a_psd_file_matches_the_python_api(material_file, tmp_path):
    path, q, c = _areal_psd_file(tmp_path)
    out = tmp_path / "out"
    rc = main(["persson", str(material_file), str(path), "--pressure", "3e5", "--temperature", "20",
               "--psd-dimension", "2", "--vmin", "1e-4", "--vmax", "1e-2", "--out", str(out)])
    assert rc == 0
    res = fricxr.open_dataset(out / "persson.nc")
    assert res.mu_visc.attrs["units"] == "1" and res.sizes["velocity"] == 60
    psd = fricxr.io.read_psd(path, psd_dimension=2)
    direct = fricxr.friction.persson(fricxr.open_dataset(material_file), psd, res.velocity.values, 3e5, temperature=20.0)
    np.testing.assert_allclose(res.mu_visc.values, direct.mu_visc.values, rtol=1e-12)
    assert np.all(np.diff(res.mu_visc.values) > 0)        # below the loss peak μ_visc rises with velocity
    assert (out / "persson_mu.png").stat().st_size > 5000 and (out / "persson_contact.png").exists()
    # an existing output is never replaced silently
    assert main(["persson", str(material_file), str(path), "--pressure", "3e5", "--psd-dimension", "2",
                 "--out", str(out)]) == 2


def test_cli_persson_on_a_profile_uses_its_areal_psd(material_file, tmp_path, capsys):
    profile = fricxr.datasets.path("captif_station0")
    rc = main(["persson", str(material_file), str(profile), "--pressure", "3e5", "--temperature", "20",
               "--out", str(tmp_path / "p")])
    assert rc == 0
    res = fricxr.open_dataset(tmp_path / "p" / "persson.nc")
    assert np.all(np.isfinite(res.mu_visc)) and np.all((res.contact_area_ratio > 0) & (res.contact_area_ratio < 1))


def test_cli_persson_needs_a_pressure(material_file, tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["persson", str(material_file), str(tmp_path / "none.txt")])
    assert exc.value.code == 2


def test_cli_chain_roughness_archive_into_persson_and_simulate(material_file, tmp_path):
    """The archive 'fricxr roughness' writes (groups, empty root) feeds 'persson' (its /psd group) and
    'simulate' (its /descriptors group), as its error message promised."""
    rough = tmp_path / "rough"
    assert main(["roughness", str(fricxr.datasets.path("dektak")), "--resample", "--out", str(rough)]) == 0
    archive = rough / "dektak-1_roughness.nc"
    assert main(["persson", str(material_file), str(archive), "--pressure", "12.3e3", "--temperature", "20",
                 "--out", str(tmp_path / "p")]) == 0
    res = fricxr.open_dataset(tmp_path / "p" / "persson.nc")
    from fricxr.surface.psd import bin_psd

    areal = fricxr.surface.psd_2d(bin_psd(fricxr.open_dataset(archive, group="psd"), 10))
    direct = fricxr.friction.persson(fricxr.open_dataset(material_file), areal, res.velocity.values, 12.3e3,
                                     temperature=20.0)
    np.testing.assert_allclose(res.mu_visc.values, direct.mu_visc.values, rtol=1e-12)
    assert main(["simulate", "--material", str(material_file), "--surface", str(archive), "--temperature", "20",
                 "--out", str(tmp_path / "s")]) == 0
    sim = fricxr.open_dataset(tmp_path / "s" / "simulation.nc")
    descriptors = fricxr.open_dataset(rough / "dektak-1_descriptors.nc")
    direct = fricxr.friction.simulate(fricxr.open_dataset(material_file), descriptors, sim.velocity.values, 12.3e3,
                                      b=10.0, temperature=20.0)         # the CLI's default b
    np.testing.assert_allclose(sim.mu_hys.values, direct.mu_hys.values, rtol=1e-12)


def test_cli_persson_flash_q1_slope_and_strain_softening(material_file, tmp_path):
    path, q, c = _areal_psd_file(tmp_path)
    soft = tmp_path / "payne.csv"
    from fricxr.friction.persson.strain_softening import kraus_softening

    law = kraus_softening(np.logspace(-4, 1, 11))
    np.savetxt(soft, np.c_[law.strain, law.storage_factor, law.loss_factor], delimiter=",",
               header="strain,f,g")
    out = tmp_path / "out2"
    rc = main(["persson", str(material_file), str(path), "--pressure", "3e5", "--temperature", "20",
               "--psd-dimension", "2", "--vmin", "1e-5", "--vmax", "30", "--flash-temperature", "--q1-slope", "0.3",
               "--strain-softening", str(soft), "--out", str(out)])
    assert rc == 0
    res = fricxr.open_dataset(out / "persson.nc")
    psd = fricxr.io.read_psd(path, psd_dimension=2)
    direct = fricxr.friction.persson(fricxr.open_dataset(material_file), psd, res.velocity.values, 3e5,
                                     temperature=20.0, flash_temperature=True, q1_from_slope=0.3,
                                     strain_softening=law)
    np.testing.assert_allclose(res.mu_visc.values, direct.mu_visc.values, rtol=1e-12)
    np.testing.assert_allclose(res.rms_slope.values, 0.3, rtol=1e-6)
    assert float(res.flash_temperature.max()) > 25.0 and "flash_temperature_q" in res
