"""Fixtures of the friction-model tests (names prefixed dik_ to stay out of other tests' way)."""

import numpy as np
import pytest
import xarray as xr

from fricxr.datasets import load
from fricxr.dma.synthetic import busse2010_series


def table1_surfaces():
    """Table 1 (granite, asphalt) from the bundled tables, SI."""
    return load("busse2010_surfaces")


def table4():
    """Table 4 (b, tau0 [Pa], vc [m/s]) over filler x substrate; NaN for S0K on asphalt."""
    return load("busse2010_friction_parameters")


@pytest.fixture(scope="session")
def dik_surfaces():
    return table1_surfaces()


@pytest.fixture(scope="session")
def dik_table4():
    return table4()


@pytest.fixture(scope="session")
def dik_series():
    return busse2010_series()


@pytest.fixture(scope="session")
def dik_velocity():
    v = np.logspace(-5, np.log10(3e-2), 25)
    return xr.DataArray(v, dims="velocity", coords={"velocity": ("velocity", v, {"units": "m/s"})})
