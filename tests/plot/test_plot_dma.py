"""Plots of the DMA stage render with labelled axes (Agg backend)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import fricxr.dma as dma  # noqa: E402
from fricxr.errors import FricxrTypeError  # noqa: E402
from fricxr.plot import dma as pdma  # noqa: E402

from fricxr import constructors, schema  # noqa: E402
from fricxr.dma.laws import arrhenius_log  # noqa: E402


def synthetic_sweeps(temps, noise, seed, arrhenius):
    """Generalized-Maxwell isotherms shifted by the chapter's WLF law and an Arrhenius vertical law."""
    rep = dma.synthetic_compound(300.0, 0.6, 1e6, per_decade=10)
    f = np.logspace(-1, 2, 16)
    red = f[None, :] * 10.0 ** dma.wlf_log_aT(temps, 3.85, 91.2, 20.0)[:, None]
    s, l = dma.prony_moduli(2 * np.pi * red, rep.relaxation_time.values, rep.relaxation_strength.values,
                            float(rep.equilibrium_modulus))
    rng = np.random.default_rng(seed)
    s = s * 10.0 ** arrhenius_log(temps, arrhenius[0], 20.0)[:, None] * (1 + noise * rng.standard_normal(s.shape))
    l = l * 10.0 ** arrhenius_log(temps, arrhenius[1], 20.0)[:, None] * (1 + noise * rng.standard_normal(l.shape))
    return constructors.dma_sweep_dataset(temps, f, s, l), None


@pytest.fixture(scope="module")
def chain():
    temps = np.linspace(-40, 55, 20)
    sweeps, _ = synthetic_sweeps(temps, noise=0.01, seed=1, arrhenius=(300, 500))
    sh = dma.shift_factors(sweeps, 20.0, vertical=True)
    master = dma.master_curve(sweeps, sh)
    rep = dma.fit_prony(master)
    sp = dma.relaxation_spectrum(rep)
    m = dma.spectrum_slope(sp, window=(1e-7, 1e-4))
    return sweeps, sh, master, rep, sp, m


def test_all_plots(chain, tmp_path):
    sweeps, sh, master, rep, sp, m = chain
    axs = pdma.isotherms(sweeps, sh)
    assert "reduced frequency" in axs[1].get_xlabel() and axs[0].get_xscale() == "log"
    assert "[MPa]" in axs[0].get_ylabel()
    ax = pdma.shift_factors(sh, wlf=dma.fit_wlf(sh), arrhenius=dma.fit_arrhenius(sh, temperature_range=(None, -20)))
    assert len(ax.get_lines()) >= 2 and "°C" in ax.get_xlabel()
    ax = pdma.vertical_shifts(sh)
    assert "1/K" in ax.get_xlabel()
    axs = pdma.master_curve(master, rep)
    assert axs[0].get_yscale() == "log"
    ax = pdma.relaxation_spectrum(sp, m)
    assert ax.get_xscale() == "log" and "[s]" in ax.get_xlabel()
    ax.figure.savefig(tmp_path / "spectrum.png")
    plt.close("all")


def test_plot_rejects_wrong_input(chain):
    sweeps, sh, *_ = chain
    with pytest.raises(FricxrTypeError, match="vertical=True"):
        pdma.vertical_shifts(sh.drop_vars(["log_bT_storage", "log_bT_loss"]))


def test_every_dma_plot_draws_on_the_axes_given(chain):
    sweeps, sh, master, rep, sp, m = chain
    fig, axs = plt.subplots(2, 3)
    assert pdma.master_curves(master, rep, ax=axs[0, 0]) is axs[0, 0]           # one Axes: the moduli only
    assert len(axs[0, 0].collections) == 2 and len(axs[0, 0].lines) == 2
    out = pdma.master_curve(master, rep, ax=axs[1, :2])
    assert list(out) == list(axs[1, :2]) and out[1].get_ylabel() == r"tan $\delta$"
    assert pdma.isotherms(sweeps, sh, ax=axs[0, 1]) is axs[0, 1]                 # one Axes: the shifted panel
    assert "reduced" in axs[0, 1].get_xlabel() and len(axs[0, 1].collections) == 1     # one scatter of all points
    xy = axs[0, 1].collections[0].get_offsets()
    assert len(xy) == sweeps.storage_modulus.size
    a = 10.0 ** sh["log_aT"].values[:, None] * sweeps.frequency.values[None, :]
    b = 10.0 ** sh["log_bT_storage"].values[:, None]
    np.testing.assert_allclose(xy[:, 0], a.ravel())
    np.testing.assert_allclose(xy[:, 1], (sweeps.storage_modulus.transpose("temperature", "frequency").values / b
                                          * 1e-6).ravel())
    assert pdma.shift_factors(sh, ax=axs[0, 2]) is axs[0, 2]
    assert pdma.vertical_shifts(sh, ax=axs[1, 2]) is axs[1, 2]
    assert pdma.relaxation_spectrum(sp, m, ax=axs[1, 2]) is axs[1, 2]
    assert len(fig.axes) == 6 + 3                         # + a colour bar beside each coloured plot (user figure)
    plt.close(fig)


def test_tabulated_master_curve_has_no_isotherm_colour_bar_and_tensile_data_say_E(chain):
    _, _, master, rep, *_ = chain
    table = master.drop_vars("source_temperature").assign_attrs(deformation="tensile")
    axs = pdma.master_curve(table)
    fig = axs[0].figure
    assert len(fig.axes) == 2                                                     # no colour bar
    assert axs[0].get_ylabel() == "E', E'' [MPa]"
    assert [t.get_text() for t in axs[0].get_legend().get_texts()] == ["E'", "E''"]
    plt.close(fig)
    axs = pdma.master_curve(master)
    assert axs[0].get_ylabel() == "G', G'' [MPa]" and len(axs[0].figure.axes) == 3
    assert axs[0].figure.axes[2].get_ylabel() == "isotherm [°C]"
    plt.close(axs[0].figure)


def test_wrong_shapes_and_quantities_are_refused_by_name():
    # a master curve given to isotherms raised AttributeError, sweeps given to master_curve a matplotlib ValueError,
    # an empty master curve numpy's "zero-size array", quantity='zz' a KeyError
    sweeps, _ = synthetic_sweeps(np.array([0.0, 20.0, 40.0]), 0.0, 0, (0.0, 0.0))
    shifts = dma.shift_factors(sweeps, 20.0)
    master = dma.master_curve(sweeps, shifts)
    with pytest.raises(FricxrTypeError, match=r"dimensions \('frequency',\).*\('temperature', 'frequency'\)"):
        pdma.isotherms(master)
    with pytest.raises(FricxrTypeError, match="quantity='zz'"):
        pdma.isotherms(sweeps, quantity="zz")
    with pytest.raises(FricxrTypeError, match=r"draws data over \('frequency',\)"):
        pdma.master_curve(sweeps)
    with pytest.raises(FricxrTypeError, match="holds no points"):
        pdma.master_curve(master.isel(frequency=slice(0, 0)))
    plt.close("all")
