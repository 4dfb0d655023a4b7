"""The end-to-end chain (what `fricxr demo` runs), on the quick subset: two compounds, one scan per substrate.

The recovery targets over many seeds and longer profiles are tested in tests/dma, tests/surface and
tests/friction; here: every stage runs on the products of the one before, the products, archive,
summary and figures are written, the stage list can be extended, and nothing is overwritten silently.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr import pipeline
from fricxr.pipeline import demo as demo_module
from fricxr.pipeline.output import OutputExistsError

FILLERS = list(demo_module.QUICK_FILLERS)


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    return out, pipeline.run_demo(out, progress=False, quick=True)


def test_quick_demo_writes_every_product_archive_summary_and_figure(demo):
    out, result = demo
    assert set(result["products"]) >= {"dma/shifts", "dma/master", "dma/prony", "dma/spectrum", "surface/hdc",
                                       "surface/descriptors", "friction/simulation", "fit/end_to_end",
                                       "fit/generating_inputs"}
    names = {p.name for p in (out / "netcdf").glob("*.nc")}
    assert names == {k.replace("/", "_") + ".nc" for k in result["products"]}
    figures = {p.name for p in result["figures"]}
    assert figures == {"dma_isotherms_80f.png", "dma_shift_factors.png", "dma_vertical_shifts.png",
                       "dma_master_curves.png", "dma_relaxation_spectrum.png", "surface_granite.png",
                       "surface_asphalt.png", "friction_mu.png", "friction_contact.png", "fit_overview.png",
                       "persson_vs_dik.png", "persson_options.png", "uncertainty_bands.png", "uncertainty_shares.png"}
    for p in result["figures"]:
        assert p.stat().st_size > 10_000, p
    assert not list(out.rglob("*.part*"))          # no temporary files left behind
    text = (out / "summary.md").read_text(encoding="utf-8")
    for needle in ("SYNTHETIC", "Table 4", "WLF C1", "granite", "S8K", "Simulation flags"):
        assert needle in text
    assert "S4K" not in text                        # the quick subset only


def test_demo_archive_opens_as_a_tree_of_stages(demo):
    out, result = demo
    tree = xr.open_datatree(out / "fricxr-demo.nc")
    assert set(tree.children) == {"dma", "surface", "friction", "fit", "persson", "closures", "uncertainty"}
    band = tree["uncertainty"]["band"].to_dataset()
    assert band["mu_quantile"].dims[0] == "quantile" and band.attrs["uncertainty_seed"] == 0
    lo, hi = band["mu_quantile"].sel(quantile=0.025), band["mu_quantile"].sel(quantile=0.975)
    assert bool(((lo <= band["mu"]) & (band["mu"] <= hi)).all())
    assert set(tree["fit"].children) == {"end_to_end", "generating_inputs"}
    back = fricxr.open_dataset(out / "netcdf" / "fit_end_to_end.nc")
    xr.testing.assert_identical(back, result["products"]["fit/end_to_end"])


def test_quick_demo_recovers_the_generating_parameters(demo):
    """Bounds a little above what this fixed-seed run measures (rms 0.0082 dec, |ΔD1| ≤ 0.030, b 0.7 %, τ0 2.3 %)."""
    p = demo[1]["products"]
    sweeps = fricxr.datasets.load("virtual_lab_dma").sel(filler=FILLERS)
    err = p["dma/shifts"]["log_aT"] - sweeps["true_log_aT"]
    assert float(np.sqrt((err**2).mean())) < 0.010
    wlf = p["dma/wlf"]
    assert float(wlf.C1) == pytest.approx(fricxr.datasets.virtual_lab.WLF_C1, rel=0.005)
    assert float(wlf.C2) == pytest.approx(fricxr.datasets.virtual_lab.WLF_C2, rel=0.005)
    d, t1 = p["surface/descriptors"], fricxr.datasets.load("busse2010_surfaces")
    assert np.all(np.abs(d.D1 - t1.D1) < 0.04) and np.all(np.abs(d.D2 - t1.D2) < 0.004)
    oracle = p["fit/generating_inputs"]
    gen = fricxr.datasets.virtual_lab.generating_parameters().sel(filler=FILLERS)   # asphalt b: the lab's anchors
    ok = gen.b.notnull()
    assert int(ok.sum()) == 3                       # asphalt S0K has no Table 4 values
    np.testing.assert_allclose(oracle.b.where(ok), gen.b.where(ok), rtol=0.015)
    np.testing.assert_allclose(oracle.tau0.where(ok), gen.tau0.where(ok), rtol=0.05)
    # end to end (recovered master curves and descriptors from the lab's own files): the lab's friction was made
    # on its profiles' descriptors, so b comes back (measured 1.024 / 1.005 / 0.964 with one scan per substrate;
    # 1.07-1.65 and 1.8-3.2 when the lab's friction was made with Table 1's s = 1.25)
    end = p["fit/end_to_end"]
    np.testing.assert_allclose(end.b.where(ok), gen.b.where(ok), rtol=0.06)


@pytest.mark.figures
def test_a_further_stage_is_one_function_and_one_line(tmp_path):
    """A stage added to the list sees the products before it; its product, figure and section are written."""
    def extra(run):
        measured = run.inputs["measured"]
        peak = measured["mu"].max("velocity").rename("mu_peak")
        run.add("extra", peak=peak.to_dataset())
        run.figure([("extra.png", lambda: fricxr.plot.friction.friction_curves(
            measured.sel(condition="dry").rename(mu="mu_dry"), variables=("mu_dry",)))])
        run.section("## Extra\n\npeak mu computed\n")

    stages = [demo_module.DEMO_STAGES[0], ("extra stage", extra)]
    result = pipeline.run_demo(tmp_path, progress=False, quick=True, stages=stages)
    peak = fricxr.open_dataset(tmp_path / "netcdf" / "extra_peak.nc")["mu_peak"]
    measured = fricxr.datasets.load("virtual_lab_friction").sel(filler=FILLERS)
    np.testing.assert_array_equal(peak.values, measured["mu"].max("velocity").values)
    assert [p.name for p in result["figures"]] == ["extra.png"]
    assert "peak mu computed" in (tmp_path / "summary.md").read_text(encoding="utf-8")


def test_demo_refuses_to_overwrite_before_computing(demo, monkeypatch):
    out, _ = demo
    before = (out / "summary.md").read_bytes()
    monkeypatch.setattr(demo_module, "load_stage", lambda run: pytest.fail("computed before checking outputs"))
    with pytest.raises(OutputExistsError, match="--overwrite"):
        pipeline.run_demo(out, progress=False, quick=True)
    assert (out / "summary.md").read_bytes() == before


def test_a_failed_write_keeps_the_old_file_and_leaves_no_stub(tmp_path):
    import matplotlib.pyplot as plt

    path = tmp_path / "a.png"
    pipeline.save_figure(plt.figure(), path)
    original = path.read_bytes()
    with pytest.raises(OutputExistsError, match="--overwrite"):
        pipeline.save_figure(plt.figure(), path)

    fig = plt.figure()

    def half_written(target, **kwargs):
        open(target, "wb").write(b"PNG truncated")
        raise OSError("disk full")

    fig.savefig = half_written
    with pytest.raises(OSError, match="disk full"):
        pipeline.save_figure(fig, path, overwrite=True)
    assert path.read_bytes() == original
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"]
    assert not plt.fignum_exists(fig.number)                   # closed even when the write failed


def test_nearest_isotherm_is_the_default_reference_temperature():
    sweeps = xr.Dataset(coords={"temperature": [-10.0, 5.0, 18.0, 23.0, 40.0]})
    assert pipeline.nearest_isotherm(sweeps) == 18.0
    assert pipeline.nearest_isotherm(sweeps, 30.0) == 23.0


@pytest.mark.slow
def test_full_demo_recovers_the_generating_parameters(tmp_path):
    """The full demo (five compounds, three scans per substrate): bounds just above the fixed-seed run."""
    p = pipeline.run_demo(tmp_path, progress=False)["products"]
    sweeps = fricxr.datasets.load("virtual_lab_dma")
    err = p["dma/shifts"]["log_aT"] - sweeps["true_log_aT"]
    assert float(np.sqrt((err**2).mean())) < 0.012
    d, t1 = p["surface/descriptors"], fricxr.datasets.load("busse2010_surfaces")
    assert np.all(np.abs(d.D1 - t1.D1) < 0.04) and np.all(np.abs(d.D2 - t1.D2) < 0.01)
    oracle, gen = p["fit/generating_inputs"], fricxr.datasets.virtual_lab.generating_parameters()
    ok = gen.b.notnull()
    np.testing.assert_allclose(oracle.b.where(ok), gen.b.where(ok), rtol=0.03)
    np.testing.assert_allclose(oracle.tau0.where(ok), gen.tau0.where(ok), rtol=0.12)
    # end to end, all nine cases: measured 0.987-1.014 (three scans per substrate)
    np.testing.assert_allclose(p["fit/end_to_end"].b.where(ok), gen.b.where(ok), rtol=0.04)


def test_demo_puts_persson_beside_the_dik_model(demo):
    out, result = demo
    comp = result["products"]["persson/comparison"]
    assert set(comp["spectrum"].values) == {"descriptors", "profiles"}
    np.testing.assert_allclose(comp.velocity.values, [1e-5, 1e-3, 3e-2])
    assert np.all((comp.contact_area_persson > 0) & (comp.contact_area_persson < 1))
    # the model and the measured areal spectrum of one surface give Persson μ within 30 % of each other
    mp = comp.mu_persson
    rel = np.abs(mp.sel(spectrum="profiles") - mp.sel(spectrum="descriptors")) / mp.sel(spectrum="descriptors")
    assert float(rel.max()) < 0.3
    # Persson's μ_visc stays in the range of measured rubber friction while the DIK μ_hys with the fitted b
    # exceeds it several times (THEORY.md §16): the ratio is > 1 wherever the fit had data
    assert float(mp.max()) < 2.0 and float(comp.mu_ratio.min()) > 1.0
    text = (out / "summary.md").read_text(encoding="utf-8")
    assert "## DIK beside Persson" in text and "ratio 30 mm/s" in text


def test_demo_shows_persson_options_side_by_side(demo):
    _, result = demo
    opts = result["products"]["persson/options"]
    assert list(opts["variant"].values)[:2] == ["basic", "flash temperature"]
    assert float(opts.velocity.min()) == pytest.approx(1e-5) and float(opts.velocity.max()) == pytest.approx(30.0)
    basic, hot = opts.mu_visc.sel(variant="basic"), opts.mu_visc.sel(variant="flash temperature")
    assert abs(float(hot[0] / basic[0]) - 1) < 0.01 and float(hot[-1]) < float(basic[-1])
