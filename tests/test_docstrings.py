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
import re
from pathlib import Path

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
    # 145 examples in 20 modules when this was written: a collection that silently finds none fails
    assert sum(with_examples.values()) >= 100 and len(with_examples) >= 15, with_examples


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


# ------------------------------------------------------------------ citations of docs/THEORY.md

REPO = Path(__file__).resolve().parents[1]
THEORY = REPO / "docs" / "THEORY.md"
CITATION = re.compile(r"THEORY(?:\.md)?(?:'s register)?,? \(?((?:§\s?[\d.]+(?:\s?[-–]\s?[\d.]+)?(?:,\s?(?=§))?)+)"
                      r"(?:,\s?(A\d{1,2}))?")


def _theory_sections() -> tuple[set[str], set[str]]:
    text = THEORY.read_text(encoding="utf-8")
    sections = set(re.findall(r"^#{2,3} (\d+(?:\.\d+)?)\.? ", text, flags=re.M))
    register = text.split("## 10.", 1)[1].split("\n## 11.", 1)[0]
    items = set(re.findall(r"^\| (A\d+) \|", register, flags=re.M))
    return sections, items


def _citing_files():
    for sub in ("fricxr", "tests", "docs", "notebooks", "benchmarks", "datasets"):
        for path in (REPO / sub).rglob("*"):
            if path.suffix in (".py", ".md", ".ipynb") and path.is_file() and "bundled" not in path.parts:
                yield path
    yield REPO / "README.md"


def test_theory_keeps_the_reference_numbering():
    sections, items = _theory_sections()
    expected = {str(i) for i in range(17)} | {f"2.{i}" for i in range(1, 10)} | {f"3.{i}" for i in range(1, 5)} \
        | {f"4.{i}" for i in range(1, 8)} | {f"8.{i}" for i in range(1, 5)} | {"0.1"} | {f"11.{i}" for i in range(1, 5)} | {f"16.{i}" for i in range(1, 5)}
    assert expected <= sections, sorted(expected - sections)
    assert items == {f"A{i}" for i in range(1, 31)}, sorted(items)   # A29, A30: issue 27


def test_every_theory_citation_resolves():
    """Each "THEORY.md §x.y" (and "§10, Ak") in code, tests, docs and notebooks names a section that exists."""
    sections, items = _theory_sections()
    bad, n = [], 0
    for path in _citing_files():
        text = path.read_text(encoding="utf-8", errors="replace")
        for m in CITATION.finditer(text):
            n += 1
            for ref in re.findall(r"§\s?([\d.]+(?:\s?[-–]\s?[\d.]+)?)", m.group(1)):
                for end in re.split(r"\s?[-–]\s?", ref):
                    end = end.rstrip(".")
                    if end not in sections:
                        bad.append(f"{path.relative_to(REPO)}: §{end} in {m.group(0)!r}")
            if m.group(2) and m.group(2) not in items:
                bad.append(f"{path.relative_to(REPO)}: {m.group(2)} in {m.group(0)!r}")
    assert n > 10, f"only {n} citations of THEORY.md found"
    assert not bad, "\n".join(bad)


def test_theory_names_only_existing_code():
    """Every `fricxr.<module>.<name>` that docs/THEORY.md names can be imported."""
    names = sorted({n.rstrip(".") for n in re.findall(r"`(fricxr(?:\.\w+)+)", THEORY.read_text(encoding="utf-8"))})
    missing = []
    for name in names:
        parts = name.split(".")
        for i in range(len(parts), 0, -1):  # the longest importable prefix, then attributes
            try:
                obj = importlib.import_module(".".join(parts[:i]))
            except ImportError:
                continue
            try:
                for attr in parts[i:]:
                    obj = getattr(obj, attr)
            except AttributeError:
                missing.append(name)
            break
    assert len(names) > 40 and not missing, missing
