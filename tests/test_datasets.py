"""fricxr.datasets: reference tables (THEORY.md §0.1) and bundled real files."""

import fnmatch
from pathlib import Path

import numpy as np
import pytest

import fricxr
from fricxr import DataQualityWarning, ReadError
from fricxr import datasets

REPO = Path(__file__).resolve().parents[1]


def test_available():
    names = datasets.available()
    for n in ("busse2010_surfaces", "busse2010_materials", "busse2010_friction_parameters",
              "ares_3m468mp", "eplexor_raw", "captif_station0", "dektak"):
        assert n in names
    assert set(datasets.describe()) == set(names)
    with pytest.raises(ReadError, match="unknown dataset 'nope'.*available"):
        datasets.load("nope")


def test_surfaces_table1():
    ds = datasets.load("busse2010_surfaces")
    fricxr.validate(ds, "descriptors")
    assert list(ds.substrate.values) == ["granite", "asphalt"]
    g = ds.sel(substrate="granite")
    assert (float(g.D1), float(g.D2), float(g.s)) == (2.37, 2.14, 1.251)
    assert float(g.xi_perp) == pytest.approx(310e-6) and float(g.xi_par) == pytest.approx(2490e-6)
    assert float(ds.lambda2.sel(substrate="asphalt")) == pytest.approx(332e-6)
    assert ds.xi_par.attrs["units"] == "m" and ds.D1.attrs["units"] == "1"
    assert float(g.xi_par / g.xi_perp) == pytest.approx(8.03, abs=0.005)  # A19: not the printed 7.96
    assert "Busse" in ds.attrs["citation"] and "LNACM" not in ds.attrs["citation"]
    assert "Lecture Notes in Applied and Computational Mechanics 51" in ds.attrs["citation"]


def test_materials_table3():
    ds = datasets.load("busse2010_materials")
    np.testing.assert_array_equal(ds.filler, [0, 20, 40, 60, 80])
    assert ds.filler.attrs["units"] == "phr"
    assert list(ds.sample.values) == ["S0K", "S2K", "S4K", "S6K", "S8K"]
    s4 = ds.sel(filler=40)
    assert (float(s4.modulus_ratio_tsweep), float(s4.modulus_ratio_fsweep), float(s4.m), float(s4.n)) == \
        (475.2, 541.1, 0.594, 0.283)
    # printed n vs Eq. (17) n = (1 - m)/(2 - m): differ by at most 0.013 (THEORY.md §10, A13)
    n17 = (1 - ds.m) / (2 - ds.m)
    assert float(abs(n17 - ds.n).max()) <= 0.0135


def test_friction_parameters_table4():
    ds = datasets.load("busse2010_friction_parameters")
    assert ds.b.dims == ("filler", "substrate") and list(ds.substrate.values) == ["granite", "asphalt"]
    assert ds.tau0.attrs["units"] == "Pa" and ds.vc.attrs["units"] == "m/s"
    s4g = ds.sel(filler=40, substrate="granite")
    assert float(s4g.b) == 7 and float(s4g.tau0) == pytest.approx(15.4e3) and float(s4g.vc) == pytest.approx(1.9e-3)
    s8a = ds.sel(filler=80, substrate="asphalt")
    assert float(s8a.tau0) == pytest.approx(420e3) and float(s8a.vc) == pytest.approx(1e-3)
    s0a = ds.sel(filler=0, substrate="asphalt")
    assert np.isnan(s0a.b) and np.isnan(s0a.tau0) and np.isnan(s0a.vc)
    assert int(ds.b.isnull().sum()) == 1
    assert str(ds.sample.sel(filler=0).values) == "S0K"


def test_real_files():
    with pytest.warns(DataQualityWarning, match="-40 degC"):
        ares = datasets.load("ares_3m468mp")
    assert ares.sizes == {"temperature": 20, "frequency": 17} and ares.attrs["dataset_name"] == "ares_3m468mp"
    assert ares.attrs["source_sha256"].startswith("4a2d1d4a")
    ep = datasets.load("eplexor_raw")
    assert ep.sizes == {"temperature": 21, "frequency": 10} and ep.attrs["deformation"] == "tensile"
    cap = datasets.load("captif_station0")
    assert cap.attrs["uniform_grid"] == 1
    assert cap.attrs["trim_start"] == pytest.approx(62.32e-3) and cap.attrs["trim_end"] == pytest.approx(1.870388)
    with pytest.warns(DataQualityWarning):
        dk = datasets.load("dektak")
    assert dk.sizes["x"] == 9600
    shifts = datasets.load("eplexor_master_shifts")
    assert shifts.attrs["wlf_C1"] == 13.5 and shifts.attrs["reference_temperature"] == 25.0
    assert datasets.load("eplexor_master").attrs["reference_temperature"] == 25.0


def test_virtual_lab_is_labelled_synthetic():
    for name in ("virtual_lab_dma", "virtual_lab_profiles", "virtual_lab_friction"):
        ds = datasets.load(name)
        assert ds.attrs["synthetic"] == 1 and "SYNTHETIC" in ds.attrs["data_origin"], name
    dma = datasets.load("virtual_lab_dma")
    assert dma.sizes == {"filler": 5, "temperature": 23, "frequency": 13}
    assert float(dma.true_log_aT.sel(temperature=40.0)) == pytest.approx(-0.6924, abs=1e-4)  # THEORY.md §3.2
    fr = datasets.load("virtual_lab_friction")
    assert bool(fr.mu.sel(filler=0.0, substrate="asphalt").isnull().all())  # no Table 4 value
    assert float(fr.true_b.sel(filler=40.0, substrate="granite")) == 7.0


def test_bundled_files_have_license_and_are_packaged():
    """Every bundled file ships (pyproject package-data patterns) with LICENSE and SOURCE.md beside it."""
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    cfg = tomllib.loads((REPO / "pyproject.toml").read_text())
    package_data = cfg["tool"]["setuptools"]["package-data"]
    packages = cfg["tool"]["setuptools"]["packages"]
    root = REPO / "datasets"
    rels = [spec[0] for spec in datasets._FILES.values()] + [spec[0] for spec in datasets._TABLES.values()]
    rels += ["SOURCE.md"]
    for spec in datasets._FILES.values():
        folder = spec[0].split("/")[0]
        lic = [f for f in ("LICENSE", "LICENSE.md") if (root / folder / f).is_file()]
        assert lic, folder
        rels += [f"{folder}/{lic[0]}", f"{folder}/SOURCE.md"]
    for rel in rels:
        assert (root / rel).is_file(), rel
        folder, _, name = rel.rpartition("/")
        package = "fricxr.bundled" + (f".{folder}" if folder else "")
        assert package in packages, package
        assert any(fnmatch.fnmatch(name, pat) for pat in package_data[package]), rel


def test_bundled_bytes_exact():
    """Each bundled file is byte-identical to its SOURCE.md hash, and tests/conftest.py maps it to its
    external place by that hash (so the fresh-clone fallback serves the same bytes)."""
    import re

    BUNDLED, EXTERNAL = _conftest().BUNDLED, _conftest().EXTERNAL

    assert fricxr.schema.file_sha256(datasets.path("captif_station0")).startswith("ea097ad4")  # CRLF kept
    assert fricxr.schema.file_sha256(datasets.path("dektak")).startswith("8f621601")
    synthetic = ("virtual_lab/", "lab_example/")  # made by datasets/make_*.py, no external original
    files = {spec[0] for spec in datasets._FILES.values() if not spec[0].startswith(synthetic)}
    assert {src for src, _ in BUNDLED.values()} == files  # every bundled file has its external place
    for ext_rel, (src, sha) in BUNDLED.items():
        path = REPO / "datasets" / src
        assert fricxr.schema.file_sha256(path) == sha, src
        source_md = (path.parent / "SOURCE.md").read_text(encoding="utf-8")
        assert re.search(rf"SHA-256 {sha}\b", source_md), f"{src}: hash not in its SOURCE.md"
        assert ext_rel.endswith(path.name), (ext_rel, src)
        if EXTERNAL.is_dir():
            assert fricxr.schema.file_sha256(EXTERNAL / ext_rel) == sha, ext_rel


def _conftest():
    """tests/conftest.py as a module (``import conftest`` may find tests/<area>/conftest.py first)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("fricxr_tests_conftest", REPO / "tests" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_fresh_clone_tree_serves_the_bundled_copies(tmp_path):
    BUNDLED, bundled_tree = _conftest().BUNDLED, _conftest().bundled_tree

    root = bundled_tree(tmp_path)
    for ext_rel, (_src, sha) in BUNDLED.items():
        assert fricxr.schema.file_sha256(root / ext_rel) == sha
    with pytest.warns(DataQualityWarning, match="-40 degC"):  # the one negative G'' point of the file
        ares = fricxr.io.read_dma(root / "hermes-3m468mp-ares-tts" / "test_frequency_sweep_tts_ARES.txt")
    assert ares.sizes == {"temperature": 20, "frequency": 17}


def test_test_only_copies_bytes_exact_with_licence_and_source():
    """tests/data/external: byte-identical to the external files (SHA-256), each source folder with its
    LICENSE and SOURCE.md, and served by the fresh-clone tree."""
    conftest = _conftest()
    for rel, sha in conftest.TEST_BUNDLED.items():
        path = conftest.TEST_DATA / rel
        assert fricxr.schema.file_sha256(path) == sha, rel
        source = conftest.TEST_DATA / rel.split("/")[0]
        assert (source / "LICENSE").is_file() and sha in (source / "SOURCE.md").read_text(encoding="utf-8"), rel
        if conftest.EXTERNAL.is_dir():
            assert fricxr.schema.file_sha256(conftest.EXTERNAL / rel) == sha, rel
    files = {str(p.relative_to(conftest.TEST_DATA)) for p in conftest.TEST_DATA.rglob("*") if p.is_file()}
    assert files - set(conftest.TEST_BUNDLED) == {f"{d}/{n}" for d in ("captif-slp-road-profiles", "pyvisco-eplexor-tts")
                                                 for n in ("LICENSE", "SOURCE.md")} | {"README.md"}

