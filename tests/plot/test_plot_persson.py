"""fricxr.plot.persson: each function draws on the given axes and returns them."""

from __future__ import annotations

import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import fricxr  # noqa: E402
from fricxr.errors import SchemaError  # noqa: E402


@pytest.fixture(scope="module")
def results():
    mat = fricxr.dma.synthetic_compound(300.0, 0.45, 1e6, per_decade=10)
    surf = fricxr.datasets.load("busse2010_surfaces")
    road = fricxr.surface.bifractal_psd(surf, np.logspace(2, 6, 41))
    v = np.logspace(-5, -2, 5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        per = fricxr.friction.persson(mat, road, v, 12.3e3, temperature=20.0, detail=True)
        dik = fricxr.friction.simulate(mat, surf, v, 12.3e3, b=10.0)
    return per, dik, road


def test_theories_and_contact(results):
    per, dik, road = results
    fig, axes = plt.subplots(1, 2)
    out = fricxr.plot.persson.theories(per, dik, axes=axes)
    assert out[0] is axes[0] and len(axes[0].lines) == 2 and len(axes[1].lines) == 2
    np.testing.assert_allclose(axes[0].lines[0].get_ydata(), per.mu_visc.isel(substrate=0))
    out = fricxr.plot.persson.contact(per)
    assert len(out) == 2 and len(out[1].lines) == 10            # 2 substrates x 5 velocities
    ax = fricxr.plot.persson.power_spectrum(road)
    assert "m^4" in ax.get_ylabel() and len(ax.lines) == 2
    with pytest.raises(SchemaError, match="detail"):
        fricxr.plot.persson.contact(per[["mu_visc"]])
    plt.close("all")


def test_contact_colours_by_velocity(results):
    """One substrate: the curves are coloured in velocity order (viridis) and a colour bar names them."""
    per, _, _ = results
    one = per.isel(substrate=0)
    axes = fricxr.plot.persson.contact(one)
    colours = [line.get_color() for line in axes[1].lines]
    cmap = matplotlib.colormaps["viridis"]
    np.testing.assert_allclose(colours[0], cmap(0.0))
    np.testing.assert_allclose(colours[-1], cmap(1.0))
    np.testing.assert_allclose(axes[1].lines[2].get_ydata(), one.persson_G.isel(velocity=2))
    labels = [a.get_ylabel() for a in axes[0].figure.axes]
    assert "log10 velocity [m/s]" in labels
    plt.close("all")


def test_contact_thins_velocities_beyond_sixty_curves(results):
    """2 substrates x 80 velocities: 30 velocities per substrate are drawn, the slowest and the fastest among them."""
    _, _, road = results
    mat = fricxr.dma.synthetic_compound(300.0, 0.45, 1e6, per_decade=10)
    v = np.logspace(-5, -2, 80)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        per = fricxr.friction.persson(mat, road, v, 12.3e3, temperature=20.0, detail=True)
    axes = fricxr.plot.persson.contact(per)
    assert len(axes[1].lines) == 60 and "30 of 80 velocities" in axes[0].get_title()
    first = per.persson_G.isel(substrate=0, velocity=0).values
    last = per.persson_G.isel(substrate=0, velocity=-1).values
    drawn = [line.get_ydata() for line in axes[1].lines]
    assert any(np.array_equal(d, first) for d in drawn) and any(np.array_equal(d, last) for d in drawn)
    plt.close("all")
