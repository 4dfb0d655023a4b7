"""Smoke and content tests of fricxr.plot.surface (Agg backend)."""

import matplotlib

matplotlib.use("Agg")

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
    assert any("micro" in t.get_text() for t in ax.texts) and any("macro" in t.get_text() for t in ax.texts)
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
