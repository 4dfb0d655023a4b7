"""Importing fricxr changes nothing in other libraries (issue 22): xarray's module state before and after.

All checks run in ONE fresh interpreter (a fresh interpreter costs about a second; issue 29): xarray is
imported, every attribute of every loaded ``xarray`` module is fingerprinted (identity, and for dicts,
lists and sets the keys and the identities of their items), then each group of fricxr modules is
imported in turn and the modules are fingerprinted again after each group; a group's changes are those
between the fingerprint before and after its import, so a change made by any module shows at the group
that first loads it.  A patched
function, a replaced or filled cache, a changed option shows as a difference;
xarray submodules that the import loads (new modules, and the attributes naming
them on their parents) do not count.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]

#: one worker runs them all, so the one interpreter of the `changed` fixture serves every check
pytestmark = pytest.mark.xdist_group("import_state")

SCRIPT = r"""
import json, sys, types
import xarray

def fingerprint(value):
    if isinstance(value, dict):
        return ["dict", sorted((repr(k), id(v)) for k, v in value.items())]
    if isinstance(value, (list, set, frozenset)):
        return [type(value).__name__, sorted(id(v) for v in value)]
    return ["id", id(value)]

def state():
    return {name: {k: fingerprint(v) for k, v in vars(mod).items() if not isinstance(v, types.ModuleType)}
            for name, mod in list(sys.modules.items())
            if mod is not None and (name == "xarray" or name.startswith("xarray."))}

def changes(before, after):
    changed = []
    for module, attrs in before.items():
        now = after.get(module, {})
        for key in sorted(set(attrs) | set(now)):
            if attrs.get(key) != now.get(key):
                changed.append(f"{module}.{key}")
    return changed

before = state()
import importlib
results = {}
for group in sys.argv[1:]:
    for name in group.split(","):
        importlib.import_module(name)
    after = state()
    results[group] = changes(before, after)
    before = after
print(json.dumps(results))
"""

GROUPS = [("fricxr",), ("fricxr.io",), ("fricxr.dma",), ("fricxr.surface",), ("fricxr.friction", "fricxr.friction.fitting"),
          ("fricxr.pipeline", "fricxr.cli"), ("fricxr.plot",)]


def _changed(*groups):
    """{group: changed attributes} of importing each group in turn in one fresh interpreter."""
    out = subprocess.run([sys.executable, "-c", SCRIPT, *(",".join(g) for g in groups)], capture_output=True,
                         text=True, check=True, env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def changed():
    return _changed(*GROUPS)


@pytest.mark.parametrize("modules", GROUPS)
def test_importing_fricxr_leaves_xarray_unchanged(modules, changed):
    assert changed[",".join(modules)] == []


def test_the_fingerprint_sees_a_patch():
    """The check can fail: a module that replaces an xarray function is reported."""
    out = subprocess.run([sys.executable, "-c", SCRIPT.replace(
        "for group in sys.argv[1:]:", "import xarray.namedarray.utils as u; u.is_dask_collection = lambda x: False\n"
        "for group in sys.argv[1:]:"), "json"], capture_output=True, text=True, check=True, cwd=ROOT)
    assert "xarray.namedarray.utils.is_dask_collection" in json.loads(out.stdout.strip().splitlines()[-1])["json"]
