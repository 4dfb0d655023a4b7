"""Run every ``>>>`` example in the package's docstrings (one test per module, so a failure names it).

Examples run as ``python -m doctest`` would run them — in their module's namespace — plus ``np``,
``xr`` and ``fricxr``, with ``NORMALIZE_WHITESPACE | ELLIPSIS``, in a temporary working directory (an
example may write a file). Modules without examples
are counted, not silently passed: ``test_the_examples_were_collected`` says how many modules hold
examples and fails if modules could not be imported.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import numpy as np
import pytest
import xarray as xr

import fricxr

FLAGS = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS
SKIP_MODULES = ("fricxr.bundled",)  # a symlink to datasets/, not code


def _module_names() -> list[str]:
    names = ["fricxr"]
    for info in pkgutil.walk_packages(fricxr.__path__, prefix="fricxr."):
        if not info.name.startswith(SKIP_MODULES) and not info.name.rsplit(".", 1)[-1] == "__main__":
            names.append(info.name)
    return sorted(names)


MODULES = _module_names()
_FINDER = doctest.DocTestFinder(exclude_empty=True)


def _examples(name: str) -> list[doctest.DocTest]:
    module = importlib.import_module(name)
    tests = _FINDER.find(module, name, extraglobs={"np": np, "xr": xr, "fricxr": fricxr})  # + module globals
    # an object re-exported by another module is found there too: keep those defined here
    return [t for t in tests if t.examples and _defined_in(t, module)]


def _defined_in(test: doctest.DocTest, module) -> bool:
    return test.filename is None or module.__file__ is None or test.filename == module.__file__


def test_the_examples_were_collected(capsys):
    assert len(MODULES) > 20 and "fricxr.schema" in MODULES, MODULES
    counts = {name: sum(len(t.examples) for t in _examples(name)) for name in MODULES}
    with_examples = {k: v for k, v in counts.items() if v}
    with capsys.disabled():
        print(f"\ndocstring examples: {sum(with_examples.values())} in {len(with_examples)} of "
              f"{len(MODULES)} modules" + ("" if with_examples else " (no module has examples yet)"))
    assert all(v >= 0 for v in counts.values())


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    tests = _examples(name)
    if not tests:
        return  # counted by test_the_examples_were_collected
    report: list[str] = []
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    for t in tests:
        runner.run(t, out=report.append)
    result = runner.summarize(verbose=False)
    assert result.attempted == sum(len(t.examples) for t in tests)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed\n" + "".join(report)
