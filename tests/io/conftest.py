"""Fixtures of tests/io: paths of the real instrument files."""

import pytest


@pytest.fixture(scope="session")
def ares(external):
    return external / "hermes-3m468mp-ares-tts" / "test_frequency_sweep_tts_ARES.txt"


@pytest.fixture(scope="session")
def pyvisco(external):
    return external / "pyvisco-eplexor-tts"


@pytest.fixture(scope="session")
def captif(external):
    return external / "captif-slp-road-profiles"


@pytest.fixture(scope="session")
def dektak(external):
    return external / "surfacetopography-dektak-profile" / "dektak-1.csv"
