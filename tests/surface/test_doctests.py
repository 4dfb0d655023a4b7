"""The ``>>>`` examples of the surface docstrings run and give what they print."""

import doctest
import importlib

import pytest

MODULES = ["fricxr.surface.hdc", "fricxr.surface.level", "fricxr.surface.fit", "fricxr.surface.summits"]


@pytest.mark.parametrize("name", MODULES)
def test_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
