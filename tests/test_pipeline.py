"""The end-to-end chain on the bundled data (what `fricxr demo` runs)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import pipeline


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    result = pipeline.run_demo(out, progress=False)
    return out, result


def test_demo_writes_every_stage(demo):
    out, result = demo
    names = {p.name for p in (out / "netcdf").glob("*.nc")}
    for stage in ("dma_shifts", "dma_master", "dma_prony", "dma_spectrum", "surface_hdc", "surface_descriptors",
                  "friction_simulation", "fit_end_to_end", "fit_generating_inputs"):
        assert f"{stage}.nc" in names
    assert (out / "fricxr-demo.nc").is_file() and (out / "summary.md").is_file()
    figures = {p.name for p in result["figures"]}
    assert {"dma_master_curves.png", "surface_granite.png", "friction_mu.png", "fit_overview.png"} <= figures
    for p in result["figures"]:
        assert p.stat().st_size > 10_000, p


def test_demo_archive_round_trips_by_group(demo):
    out, result = demo
    tree = xr.open_datatree(out / "fricxr-demo.nc")
    assert {"dma", "surface", "friction", "fit"} <= set(tree.children)
    back = fricxr.open_dataset(out / "netcdf" / "fit_end_to_end.nc")
    xr.testing.assert_identical(back, result["products"]["fit/end_to_end"])


def test_demo_recovers_the_generating_parameters(demo):
    """One fixed-seed run of the bundled data (3 lines x 65 mm per surface, one noise draw per curve).

    The issues' recovery targets over many seeds and longer profiles are tested in tests/dma,
    tests/surface and tests/friction; here the bounds sit just above what this run measures
    (log aT rms 0.008, |D - Table 1| <= 0.032, b within 1.8 %, tau0 within 10.1 %).
    """
    _, result = demo
    p = result["products"]
    sweeps = fricxr.datasets.load("virtual_lab_dma")
    err = p["dma/shifts"]["log_aT"] - sweeps["true_log_aT"]
    assert float(np.sqrt((err**2).mean())) < 0.012         # decades
    wlf = p["dma/wlf"]
    assert float(wlf.C1) == pytest.approx(3.85, rel=0.05) and float(wlf.C2) == pytest.approx(91.2, rel=0.05)
    d, t1 = p["surface/descriptors"], fricxr.datasets.load("busse2010_surfaces")
    assert np.all(np.abs(d.D1 - t1.D1) < 0.04) and np.all(np.abs(d.D2 - t1.D2) < 0.01)
    oracle, table4 = p["fit/generating_inputs"], fricxr.datasets.load("busse2010_friction_parameters")
    ok = table4.b.notnull()
    np.testing.assert_allclose(oracle.b.where(ok), table4.b.where(ok), rtol=0.03)
    np.testing.assert_allclose(oracle.tau0.where(ok), table4.tau0.where(ok), rtol=0.12)


def test_summary_table_names_its_sources(demo):
    out, _ = demo
    text = (out / "summary.md").read_text(encoding="utf-8")
    assert "SYNTHETIC" in text and "Table 4" in text and "WLF C1" in text and "granite" in text
