"""Plots of the friction fit (fricxr.plot.fit): structure, labels, scales and data on the axes."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from fricxr.errors import FricxrTypeError  # noqa: E402
from fricxr.friction import fitting as F  # noqa: E402
from fricxr.plot import fit as PF  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "friction"))
import test_fitting as T  # noqa: E402


@pytest.fixture(scope="module")
def fitted():
    basis = T.standin_basis()
    meas = T.measured_from(basis)
    return F.fit(meas, pressure=T.P0, basis=basis, modulus_ratio=T.R_DA, n=T.N_DA, band=0.95,
                 velocity_range={"wet": (None, 1e-2), "dry": None})


def test_fit_overview_layout(fitted, tmp_path):
    fig = PF.fit_overview(fitted)
    assert len(fig.axes) == 2 * 2 * 2  # (friction + residual) x conditions x substrates
    main = [ax for ax in fig.axes if hasattr(ax, "residual_axis")]
    assert [ax.get_title() for ax in main] == ["granite, wet", "asphalt, wet", "granite, dry", "asphalt, dry"]
    for ax in main:
        assert ax.get_xscale() == "log" and "[1]" in ax.get_ylabel()
        assert ax.residual_axis.get_ylabel() and ax.residual_axis.get_xscale() == "log"
        assert ax.residual_axis.get_ylabel() == "residual [%]"  # log-residual fit: relative residuals
    assert all("[m/s]" in a.residual_axis.get_xlabel() for a in main[2:])    # the bottom row only, the CLI's unit
    assert fig._suptitle.get_window_extent().y1 <= fig.bbox.y1                   # the title is not clipped
    # measured points of S4K on granite, dry, are on the axis in m/s
    ax = main[2]
    x, y = ax.lines[0].get_data()
    case = fitted.sel(condition="dry", filler=40.0, substrate="granite")
    np.testing.assert_allclose(x, fitted["velocity"].values)
    np.testing.assert_allclose(y, case["mu"].values)
    # out-of-range wet points drawn open
    wet = main[0]
    assert wet.lines[1].get_markerfacecolor() == "none" and len(wet.lines[1].get_xdata()) == int(np.sum(T.V > 1e-2))
    assert len(ax.collections) == 2  # bands
    _, r = ax.residual_axis.lines[0].get_data()
    np.testing.assert_allclose(r, 100 * (case["residual"] / case["mu_simulated"]).values)
    absolute = PF.fit_overview(fitted, residual="absolute", conditions=["dry"], substrates=["granite"])
    assert len(absolute.axes) == 2 and absolute.axes[1].get_ylabel() == "residual [1]"
    np.testing.assert_allclose(absolute.axes[1].lines[0].get_ydata(), case["residual"].values)
    plt.close(absolute)
    fig.savefig(tmp_path / "overview.png")
    plt.close(fig)


def test_fit_overview_title_fits_one_column_and_states_the_conditions(fitted, tmp_path):
    """A one-column sheet (the CLI's usual case) wraps its title inside the figure, left and right and top."""
    fig = PF.fit_overview(fitted, substrates=["granite"], fillers=[40.0], state="σ0 = 12.3 kPa, T = 40 °C")
    fig.canvas.draw()
    box, page = fig._suptitle.get_window_extent(), fig.bbox
    assert page.x0 <= box.x0 and box.x1 <= page.x1 and box.y1 <= page.y1
    text = fig._suptitle.get_text()
    assert "σ0 = 12.3 kPa, T = 40 °C" in text and "b = " in text
    top_panel = max(ax.get_window_extent().y1 for ax in fig.axes)
    assert box.y0 > top_panel                                                   # above the panels, not on them
    plt.close(fig)


def test_fit_overview_draws_the_model_between_the_measured_velocities(fitted):
    """The simulated line is the fitted model on 200 log-spaced velocities; at the measured ones it is mu_simulated."""
    fig = PF.fit_overview(fitted, conditions=["dry"], substrates=["granite"], fillers=[40.0])
    ax = fig.axes[0]
    x, y = ax.lines[2].get_data()
    v = fitted["velocity"].values
    assert len(x) == 200 and x[0] == pytest.approx(v[0]) and x[-1] == pytest.approx(v[-1])
    case = fitted.sel(condition="dry", filler=40.0, substrate="granite")
    at_measured = np.exp(np.interp(np.log(v), np.log(x), np.log(y)))
    np.testing.assert_allclose(at_measured, case["mu_simulated"].values, rtol=2e-3)
    plt.close(fig)
    sparse = PF.fit_overview(fitted, conditions=["dry"], substrates=["granite"], fillers=[40.0], dense=0)
    np.testing.assert_allclose(sparse.axes[0].lines[2].get_ydata(), case["mu_simulated"].values)
    plt.close(sparse)


def test_fit_case_and_errors(fitted):
    fig = PF.fit_case(fitted, filler=80.0, substrate="asphalt")
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.lines]
    assert {"wet measured", "dry simulated", "$\\mu_{hys}$"} <= set(labels)
    assert "S8K" in ax.get_title() and "asphalt" in ax.get_title()
    plt.close(fig)
    with pytest.raises(FricxrTypeError):
        PF.fit_overview(fitted["mu"])


def test_fit_case_refuses_what_is_not_a_fit_result():
    # a master curve gave a raw KeyError ('No variable named velocity')
    import xarray as xr

    master = xr.Dataset({"storage_modulus": ("frequency", [1e6, 2e6])}, coords={"frequency": [1.0, 10.0]})
    with pytest.raises(FricxrTypeError, match="fit_case: give the Dataset returned by"):
        PF.fit_case(master)
