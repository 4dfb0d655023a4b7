"""Smoke and content tests of fricxr.plot.surface (Agg backend)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import fricxr.surface as S  # noqa: E402
from fricxr.errors import FricxrTypeError  # noqa: E402
from fricxr.plot import surface as P  # noqa: E402


@pytest.fixture(scope="module")
def data():
    p = S.level(S.synthetic_profile(2.37, 2.14, 310e-6, 2490e-6, 93e-6, 2**14, 4e-6, seed=0))
    z = p["height"].values.copy()
    z[np.random.default_rng(0).random(z.size) < 0.03] = np.nan
    p = p.copy(data={"height": z})
    h = S.hdc(p)
    return p, h, S.fit_bifractal(h), S.psd(p), S.fit_s_parameter(p)


def test_panels(data, tmp_path):
    p, h, fit, c, sfit = data
    ax = P.hdc(h, fit)
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert "[mm]" in ax.get_xlabel() and "[µm²]" in ax.get_ylabel()
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("micro: D2 = ") for t in legend) and any(t.startswith("meso: D1 = ") for t in legend)
    assert any(t.startswith("macro: ξ⊥ = ") for t in legend)
    assert not ax.texts                                            # no text inside the panel that could collide
    ax = P.psd(c)
    assert "[1/mm]" in ax.get_xlabel()
    ax = P.distributions(sfit)
    assert len(ax.get_legend().get_texts()) == 4
    ax = P.profile(p)
    assert "[µm]" in ax.get_ylabel()
    fig = P.overview(p, h, fit, c, sfit)
    fig.savefig(tmp_path / "surface.png", dpi=60)
    assert (tmp_path / "surface.png").stat().st_size > 10000
    mono = S.fit_monofractal(h)
    P.hdc(h, mono)


def test_heights_of_a_road_are_shown_in_mm_and_labels_stay_inside(data, tmp_path):
    """mm-high road texture: short tick labels (-6, not -6000) keep each y label inside the sheet."""
    p, *_ = data
    road = p.copy(data={"height": p["height"].values * 300.0})           # ~ +-6 mm
    h = S.hdc(road)
    fig = P.overview(road, h, S.fit_bifractal(h), S.psd(road), S.fit_s_parameter(road), title="road.dat")
    fig.canvas.draw()
    profile_ax, dist_ax, hdc_ax = fig.axes[0], fig.axes[1], fig.axes[2]
    assert profile_ax.get_ylabel() == "height [mm]" and "[mm²]" in hdc_ax.get_ylabel()
    assert dist_ax.get_ylabel() == "probability density [1/mm]"
    for ax in fig.axes:
        label = ax.yaxis.label.get_window_extent()
        assert label.x0 >= 0 and label.x1 <= fig.bbox.x1
    assert fig._suptitle.get_text() == "road.dat"
    plt.close(fig)
    assert P.height_unit([3e-9, -2e-7])[1] == "nm" and P.height_unit([5e-5])[1] == "µm"


def test_wrong_input(data):
    p, h, *_ = data
    with pytest.raises(FricxrTypeError, match="hdc"):
        P.hdc(p)


def test_psd_panel_draws_the_binned_psd_the_analysis_uses(data):
    """The 'log-bin mean' points are psd(bins=10) itself (decade-aligned bins in 1/m), in display units."""
    p, _, _, c, _ = data
    ax = P.psd(c, per_decade=10)
    line = next(ln for ln in ax.lines if "log-bin" in str(ln.get_label()))
    binned = S.psd(p, bins=10)
    np.testing.assert_allclose(line.get_xdata() * 1e3, binned.wavenumber.values, rtol=1e-14)
    np.testing.assert_allclose(line.get_ydata(), binned.psd.values * 1e12 * 1e3, rtol=1e-12)
    import matplotlib.pyplot as plt

    plt.close("all")
