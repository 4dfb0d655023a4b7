"""The bundled SYNTHETIC lab example (datasets/lab_example, issue 11): raw lab exports load through the
readers without keywords, and the short chain of the README recovers the generating truth of SOURCE.md."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import fricxr
from fricxr.datasets import load, path
from fricxr.io import read_friction, read_master_curve, read_profile, read_shift_table

TRUTH = {"b": 6.0, "tau0": 2.5e4, "vc": 0.1}  # datasets/lab_example/SOURCE.md
C1, C2, TREF = 8.86, 101.6, 40.0


def test_master_curve_cp1252_comment_header_tref_from_the_shift_table():
    mc = read_master_curve(path("lab_master_curve"))
    assert mc.attrs["encoding"] == "cp1252" and mc.attrs["deformation"] == "tensile"
    assert mc.attrs["reference_temperature"] == TREF
    assert "tread_shifts.txt" in mc.attrs["reference_temperature_source"]
    assert mc.sizes["frequency"] == 121 and mc.storage_modulus.attrs["units"] == "Pa"
    assert mc.frequency.attrs["units"] == "Hz"
    np.testing.assert_allclose(mc.frequency.values[[0, -1]], [1e-3, 1e12], rtol=1e-6)
    assert 2e6 < float(mc.storage_modulus[0]) < 4e6  # rubbery plateau E_e = 3 MPa (1 % noise)


def test_shift_table_linear_aT_follows_the_wlf_truth():
    sh = read_shift_table(path("lab_shifts"))
    t = sh.temperature.values
    np.testing.assert_allclose(sh.log_aT.values, -C1 * (t - TREF) / (C2 + t - TREF), atol=1e-5)
    assert sh.attrs["reference_temperature"] == TREF and "aT = 1" in sh.attrs["reference_temperature_source"]
    assert "linear" in sh.attrs["shift_column"] and sh.temperature.attrs["units"] == "degC"


def test_profile_preamble_units_and_dropouts():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pr = read_profile(path("lab_profile"))
    assert pr.sizes["x"] == 5000 and pr.attrs["dx"] == pytest.approx(8e-6, rel=1e-9)
    assert pr.attrs["meta_n"] == "5000" and pr.attrs["meta_dx"] == "8 µm" and pr.attrs["meta_name"].startswith("replica")
    assert int(np.isnan(pr.height).sum()) == 25 and pr.attrs["dropout_fraction"] == pytest.approx(0.005)
    assert pr.height.attrs["units"] == "m" and 1e-5 < float(pr.height.std()) < 1e-3  # um read as um


def test_dry_friction_log10_velocity():
    fr = read_friction(path("lab_dry_friction"))
    np.testing.assert_allclose(fr.velocity.values[[0, -1]], [0.01, 25.0], rtol=1e-4)
    assert fr.velocity.attrs["units"] == "m/s" and "log10" in fr.attrs["velocity_column"]
    assert fr.sizes["velocity"] == 25 and np.all((fr.mu > 0.5) & (fr.mu < 4))


def test_every_lab_file_loads_by_name():
    for name in ("lab_master_curve", "lab_shifts", "lab_profile", "lab_dry_friction"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = load(name)
        assert ds.attrs["dataset_license_file"] == "fricxr.bundled/lab_example/LICENSE"
        assert "SYNTHETIC" in ds.attrs["dataset_description"]


# The README's lab-files script, read from README.md so that the printed text is what runs.
README = Path(__file__).resolve().parents[1] / "README.md"
README_SCRIPT = re.search(r"## From raw lab files to a fitted result.*?```python\n(.*?)```",
                          README.read_text(encoding="utf-8"), re.S).group(1)


def test_the_readme_chain_recovers_the_truth(tmp_path, monkeypatch):
    """The fixed-seed files give b -2.2 %, tau0 +2.0 %, vc x1.14; tolerances about 3x that.  No warning."""
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        exec(compile(README_SCRIPT, "README.md", "exec"), ns)
    assert not [str(w.message) for w in rec if issubclass(w.category, fricxr.errors.FricxrWarning)]
    assert (tmp_path / "lab_fit.png").stat().st_size > 10e3
    material, out = ns["material"], ns["fitted"]
    assert int(material.parameter_flag) == 0 and 0 < float(material.n) <= 0.5
    assert out.attrs["b_method"] == "dry profile" and int(out.fit_flag.sel(condition="dry")) == 0
    assert out.attrs["n_source"] == "material" and out.attrs["modulus_ratio_source"] == "material"
    assert float(out.b) == pytest.approx(TRUTH["b"], rel=0.07)
    assert float(out.tau0) == pytest.approx(TRUTH["tau0"], rel=0.08)
    assert 1 / 1.5 < float(out.vc) / TRUTH["vc"] < 1.5
    assert float(out.b_profile_lower) <= TRUTH["b"] <= float(out.b_profile_upper)


def test_files_match_the_hashes_in_source_md():
    """The committed bytes are the generator's (datasets/make_lab_example.py writes the hashes)."""
    import re

    folder = path("lab_profile").parent
    text = (folder / "SOURCE.md").read_text(encoding="utf-8")
    assert "SYNTHETIC" in text and (folder / "LICENSE").read_text().startswith("MIT License")
    listed = dict(re.findall(r"`([\w.]+)`: SHA-256 ([0-9a-f]{64})", text))
    assert len(listed) == 4
    for name, sha in listed.items():
        assert fricxr.schema.file_sha256(folder / name) == sha, name
        assert (folder / name).stat().st_size < 100e3, name
