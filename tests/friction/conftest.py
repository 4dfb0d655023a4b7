"""Fixtures of the friction-model tests (names prefixed dik_ to stay out of other tests' way)."""

import numpy as np
import pytest
import xarray as xr

from fricxr import schema
from fricxr.dma.synthetic import busse2010_series

TABLE1 = {"D1": [2.37, 2.39], "D2": [2.14, 2.09], "xi_perp": [310e-6, 430e-6], "xi_par": [2490e-6, 1440e-6],
          "lambda2": [93.0e-6, 332e-6], "s": [1.251, 1.250]}
TABLE4 = {  # filler x substrate (granite, asphalt); b, tau0 [Pa], vc [m/s]
    "b": [[70, np.nan], [27, 10], [7, 4.5], [6.8, 5.5], [7.5, 7]],
    "tau0": [[5.91e3, np.nan], [6.56e3, 64e3], [15.4e3, 150e3], [18.8e3, 110e3], [48.8e3, 420e3]],
    "vc": [[0.020e-3, np.nan], [0.045e-3, 0.62e-3], [1.90e-3, 9.00e-3], [0.90e-3, 0.60e-3], [0.33e-3, 1.00e-3]],
}
FILLER = [0.0, 20.0, 40.0, 60.0, 80.0]


def table1_surfaces():
    ds = xr.Dataset({k: ("substrate", v) for k, v in TABLE1.items()},
                    coords={"substrate": ["granite", "asphalt"]})
    return schema.annotate(ds)


def table4():
    coords = {"filler": ("filler", FILLER, {"units": "phr"}), "substrate": ["granite", "asphalt"]}
    return schema.annotate(xr.Dataset({k: (("filler", "substrate"), np.asarray(v, float)) for k, v in TABLE4.items()},
                                      coords=coords))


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
