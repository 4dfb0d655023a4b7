"""Loaders for the real profiles (through fricxr.io.read_profile, the product's own reader)."""

import warnings

import pytest

from fricxr.io import read_profile

CAPTIF = ["20211011_aylesbury_dec_station_0.dat", "20211011_aylesbury_dec_station_1.dat",
          "20211011_aylesbury_dec_station_10.dat"]


def captif(external, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_profile(external / "captif-slp-road-profiles" / name)


def dektak(external):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_profile(external / "surfacetopography-dektak-profile" / "dektak-1.csv")


@pytest.fixture(scope="session")
def dektak_profile(external):
    return dektak(external)


@pytest.fixture(scope="session")
def captif_profiles(external):
    return {name.split("_")[-1].split(".")[0]: captif(external, name) for name in CAPTIF}
