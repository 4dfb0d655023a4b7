"""Shared plot machinery: decimation keeps what a figure shows, large inputs stay fast, fixed layouts."""


import io

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fricxr import constructors, schema  # noqa: E402
from fricxr.plot import _common, surface as psurf  # noqa: E402


def test_decimate_keeps_extremes_order_and_gaps():
    x = np.arange(200_000.0)
    y = np.sin(x / 5000.0)
    y[70_000:70_500] = np.nan
    y[123_456] = 5.0                                     # a one-sample spike
    xd, yd = _common.decimate(x, y, 1000)
    assert xd.size <= 1000 + 2
    assert np.nanmax(yd) == 5.0 and xd[np.nanargmax(yd)] == 123_456.0
    assert np.nanmin(yd) == np.nanmin(y)
    assert np.all(np.diff(xd) >= 0)
    gap = xd[np.isnan(yd)]
    assert gap.size >= 1 and np.all((gap >= 69_000) & (gap <= 71_000))
    small = np.arange(10.0)
    assert _common.decimate(small, small)[0] is not None and _common.decimate(small, small)[0].size == 10


def test_decimate_in_log_x_keeps_every_low_wavenumber():
    q = np.arange(1, 100_001, dtype=float)
    c = q ** -3.0
    qd, cd = _common.decimate(q, c, 1000, log_x=True)
    assert np.all(np.isin(q[:20], qd))                  # the first decade is kept point by point
    assert qd.size < 1100 and cd[0] == 1.0 and cd[-1] == c[-1]


def test_a_million_point_profile_plots_decimated():
    z = np.random.default_rng(0).standard_normal(1_000_000) * 1e-5
    prof = constructors.profile_dataset(z, dx=1e-6)
    ax = psurf.profile(prof)
    ax.figure.savefig(io.BytesIO(), format="png", dpi=100)
    assert ax.lines[0].get_xdata().size <= _common.MAX_POINTS + 2
    assert np.nanmax(ax.lines[0].get_ydata()) == np.max(z) * 1e6
    plt.close(ax.figure)


def test_fixed_layout_sizes_follow_the_panels():
    fig, axs = _common.subplots(2, 3, panel=(4.0, 3.0), colorbar=True)
    m = _common.MARGINS
    assert fig.get_figwidth() == np.float64(m["left"] + m["right"] + _common.COLORBAR_WIDTH + 3 * 4.0 + 2 * m["wgap"])
    assert axs.shape == (2, 3) and fig.get_layout_engine() is None
    box = axs[0, 0].get_position()
    assert box.width * fig.get_figwidth() == np.float64(4.0) or abs(box.width * fig.get_figwidth() - 4.0) < 1e-9
    plt.close(fig)


def test_many_lines_draw_as_mean_and_band():
    import xarray as xr

    q = np.linspace(1e3, 1e6, 5000)
    scale = np.linspace(0.5, 1.5, 40)[:, None]
    c = xr.DataArray(scale * q**-3.0, dims=("line", "wavenumber"))
    spec = xr.Dataset({"psd": c.T}, coords={"wavenumber": q})                    # line not the last dim
    ax = psurf.psd(spec, per_decade=None)
    assert len(ax.lines) == 1 and len(ax.collections) == 1                         # the mean and one band
    x, y = ax.lines[0].get_data()
    np.testing.assert_allclose(y, np.interp(x, q / 1e3, q**-3.0 * 1e12 * 1e3), rtol=1e-9)   # mean of the scales = 1
    plt.close(ax.figure)
    rows, band = _common.curves(c.isel(line=slice(0, 5)), "wavenumber")
    assert rows.shape == (5, q.size) and band is None
