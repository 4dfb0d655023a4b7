"""The >>> examples in the docstrings of the archive and profile functions run and give what they show."""

import doctest

import pytest

from fricxr.io import netcdf, profile


@pytest.mark.parametrize("func", [netcdf.to_netcdf, netcdf.open_dataset, netcdf.open_datatree, profile.read_profile],
                         ids=lambda f: f.__name__)
def test_docstring_examples(func, tmp_path):
    tests = doctest.DocTestFinder(recurse=False).find(func, globs={"tmp": tmp_path})
    assert tests and tests[0].examples, f"{func.__name__} has no examples"
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    assert runner.failures == 0 and runner.tries >= 2
