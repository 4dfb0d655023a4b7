"""Plots of the DIK friction simulation."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

from fricxr.datasets import load  # noqa: E402
from fricxr.dma.synthetic import busse2010_series  # noqa: E402
from fricxr.errors import FricxrTypeError, SchemaError  # noqa: E402
from fricxr.friction import simulate  # noqa: E402
from fricxr.plot.friction import contact_curves, friction_curves  # noqa: E402



@pytest.fixture(scope="module")
def sim():
    surf = load("busse2010_surfaces")
    mat = busse2010_series()
    v = np.logspace(-5, np.log10(3e-2), 40)
    b = xr.DataArray([70, 27, 7, 6.8, 7.5], dims="filler", coords={"filler": mat.filler})
    return simulate(mat, surf, v, 12.3e3, b=b, tau0=2e4, vc=1e-3, n=mat.n)


def test_friction_curves(sim, tmp_path):
    fig = friction_curves(sim)
    axes = np.array(fig.axes).reshape(3, 2)
    assert axes[0, 0].get_title() == "granite" and axes[0, 1].get_title() == "asphalt"
    assert axes[-1, 0].get_xlabel() == "velocity [m/s]"             # the CLI's unit
    assert axes[0, 0].get_xscale() == "log"
    assert "Hys" in axes[0, 0].get_ylabel()
    assert len(axes[2, 1].get_lines()) >= 5
    x, y = axes[2, 0].get_lines()[0].get_data()
    np.testing.assert_allclose(x, sim.velocity.values)
    np.testing.assert_allclose(y, sim.mu.sel(substrate="granite").isel(filler=0).values)
    labels = [t.get_text() for t in axes[0, 1].get_legend().get_texts()]
    assert labels[0] == "S0K (0 phr)"
    assert "σ0 = 12.3 kPa" in fig._suptitle.get_text() and "T = 20 °C (reference)" in fig._suptitle.get_text()
    fig.savefig(tmp_path / "friction_curves.png", dpi=90)
    assert (tmp_path / "friction_curves.png").stat().st_size > 1000


def test_a_wet_run_draws_mu_hys_alone_and_says_so(tmp_path):
    surf = load("busse2010_surfaces")
    mat = busse2010_series()
    v = np.logspace(-5, np.log10(3e-2), 12)
    wet = simulate(mat, surf, v, 12.3e3, b=7.0, temperature=20.0)
    fig = friction_curves(wet, conditions="σ0 = 12.3 kPa, T = 20 °C, b = 7")
    assert len(fig.axes) == 2 and all("Hys" in ax.get_ylabel() for ax in fig.axes)    # no empty mu_Adh row
    text = fig._suptitle.get_text()
    assert "b = 7" in text and "wet" in text and "μ = μ_Hys" in text
    dry = simulate(mat, surf, v, 12.3e3, b=7.0, tau0=2e4, vc=1e-3, n=mat.n, temperature=20.0)
    assert len(friction_curves(dry).axes) == 6


def test_contact_curves(sim, tmp_path):
    fig = contact_curves(sim)
    axes = np.array(fig.axes).reshape(2, 2)
    assert axes[0, 0].get_yscale() == "log"
    assert "%" in axes[0, 0].get_ylabel() and "µm" in axes[1, 0].get_ylabel()
    x, y = axes[1, 1].get_lines()[0].get_data()
    np.testing.assert_allclose(y, sim.gap_distance.sel(substrate="asphalt").isel(filler=0).values * 1e6)
    fig.savefig(tmp_path / "contact_curves.png", dpi=90)
    assert (tmp_path / "contact_curves.png").stat().st_size > 1000


def test_single_case_and_errors(sim):
    fig = friction_curves(sim.isel(filler=2, substrate=0), variables=("mu",))
    assert len(fig.axes) == 1
    with pytest.raises(SchemaError, match="missing"):
        friction_curves(sim, variables=("nope",))
    with pytest.raises(FricxrTypeError):
        contact_curves(sim.mu)


def test_friction_plots_draw_on_the_axes_given(sim):
    import matplotlib.pyplot as plt

    fig, axs = plt.subplots(2, 2)
    out = friction_curves(sim.isel(filler=2, substrate=0), variables=("mu",), ax=axs[0, 0])
    assert out is fig and len(axs[0, 0].lines) == 1
    np.testing.assert_allclose(axs[0, 0].lines[0].get_ydata(), sim.mu.isel(filler=2, substrate=0).values)
    assert contact_curves(sim.isel(filler=0, substrate=1), ax=axs[:, 1:]) is fig
    assert axs[0, 1].get_yscale() == "log" and "µm" in axs[1, 1].get_ylabel()
    assert len(fig.axes) == 4
    with pytest.raises(FricxrTypeError, match="2 × 2 Axes"):
        contact_curves(sim.isel(filler=0), ax=axs[:, 1:])
    plt.close(fig)
