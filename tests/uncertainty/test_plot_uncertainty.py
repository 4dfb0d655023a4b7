"""fricxr.plot.uncertainty: bands and measurement on the same axes; variance shares."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

import fricxr  # noqa: E402
from fricxr.errors import SchemaError  # noqa: E402
from fricxr.uncertainty import band, propagate, variance_shares  # noqa: E402

V = np.logspace(-5, -2, 5)


@pytest.fixture(scope="module")
def result(truth):
    mat, surf, _ = truth
    surf = surf.expand_dims(substrate=["granite"]).assign(D2_stderr=("substrate", [0.01]))
    return propagate(mat, surf, V, 12.3e3, {"b": 7.0, "b_stderr": 0.3}, draws=12, seed=1, temperature=20.0)


def test_bands_with_measurement_and_scatter(result):
    measured = (result["mu"] * 1.02).expand_dims(replicate=3).copy()
    measured.values = measured.values * np.array([0.97, 1.0, 1.03])[:, None, None]
    fig, ax = plt.subplots()
    out = fricxr.plot.uncertainty.bands(result, measured, ax=ax)
    assert out is ax
    np.testing.assert_allclose(ax.lines[0].get_ydata(), result["mu"].isel(substrate=0))
    assert len(ax.collections) >= 2                       # the 95 % and 68 % fills (+ error bars)
    lo, hi = band(result, 0.95)
    fill = ax.collections[0].get_paths()[0].vertices[:, 1]
    assert fill.min() == pytest.approx(float(lo.min())) and fill.max() == pytest.approx(float(hi.max()))
    plt.close("all")


def test_single_measurement_relative_scatter(result):
    ax = fricxr.plot.uncertainty.bands(result, result["mu"], scatter=0.03, levels=(0.68,))
    assert "68%" in ax.figure._suptitle.get_text()
    plt.close("all")


def test_shares_and_bad_input(truth, result):
    mat, surf, _ = truth
    sh = variance_shares(mat.assign(modulus_level_stderr=xr.DataArray(0.01)), surf.assign(D2_stderr=0.01), V,
                         12.3e3, {"b": 7.0, "b_stderr": 0.2}, draws=10, seed=1, temperature=20.0)
    ax = fricxr.plot.uncertainty.shares(sh)
    assert len(ax.collections) == 3
    with pytest.raises(SchemaError, match="mu_quantile"):
        fricxr.plot.uncertainty.bands(xr.Dataset({"mu": result["mu"]}))
    with pytest.raises(SchemaError, match="levels"):
        fricxr.plot.uncertainty.bands(result, levels=(0.5,))
    plt.close("all")
