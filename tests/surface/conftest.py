"""Loaders for the real profiles (fricxr.io.read_profile, with a tiny fallback)."""

import warnings

import numpy as np

from fricxr import schema

CAPTIF = ["20211011_aylesbury_dec_station_0.dat", "20211011_aylesbury_dec_station_1.dat",
          "20211011_aylesbury_dec_station_10.dat"]


def _local_captif(path):
    d = np.genfromtxt(path, skip_header=11, delimiter="\t", usecols=(1, 2))
    x, h = d[:, 0], d[:, 1]
    plate = np.flatnonzero(h > 30.0)
    first_end = x[plate[plate < len(x) // 2].max()] + 2.0
    last_start = x[plate[plate > len(x) // 2].min()] - 2.0
    keep = (x >= first_end) & (x <= last_start)
    return schema.profile(h[keep], x[keep], height_unit="mm", x_unit="mm")


def captif(external, name):
    path = external / "captif-slp-road-profiles" / name
    try:
        from fricxr.io import read_profile
    except ImportError:  # until the reader lands
        return _local_captif(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_profile(path)


def dektak(external):
    path = external / "surfacetopography-dektak-profile" / "dektak-1.csv"
    try:
        from fricxr.io import read_profile
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return read_profile(path)
    except ImportError:
        text = path.read_text(encoding="latin-1").split("Lateral um,Raw Micrometer,")[1]
        rows = np.array([r.split(",")[:2] for r in text.splitlines() if r.strip()], float)
        return schema.profile(rows[:, 1], rows[:, 0], height_unit="um", x_unit="um")


import pytest  # noqa: E402


@pytest.fixture(scope="session")
def dektak_profile(external):
    return dektak(external)


@pytest.fixture(scope="session")
def captif_profiles(external):
    return {name.split("_")[-1].split(".")[0]: captif(external, name) for name in CAPTIF}
