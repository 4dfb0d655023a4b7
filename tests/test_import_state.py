"""Importing fricxr changes nothing in other libraries (issue 22): xarray's module state before and after.

Each check runs in a fresh interpreter: xarray is imported, every attribute of
every loaded ``xarray`` module is fingerprinted (identity, and for dicts, lists
and sets the keys and the identities of their items), then fricxr and a stage
package are imported and the modules are fingerprinted again.  A patched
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

before = state()
import importlib
for name in sys.argv[1:]:
    importlib.import_module(name)
after = state()
changed = []
for module, attrs in before.items():
    now = after.get(module, {})
    for key in sorted(set(attrs) | set(now)):
        if attrs.get(key) != now.get(key):
            changed.append(f"{module}.{key}")
print(json.dumps(changed))
"""


def _changed(*modules):
    out = subprocess.run([sys.executable, "-c", SCRIPT, *modules], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("modules", [("fricxr",), ("fricxr.io",), ("fricxr.dma",), ("fricxr.surface",),
                                     ("fricxr.friction", "fricxr.friction.fitting"), ("fricxr.pipeline", "fricxr.cli"),
                                     ("fricxr.plot",)])
def test_importing_fricxr_leaves_xarray_unchanged(modules):
    assert _changed(*modules) == []


def test_the_fingerprint_sees_a_patch():
    """The check can fail: a module that replaces an xarray function is reported."""
    out = subprocess.run([sys.executable, "-c", SCRIPT.replace(
        "for name in sys.argv[1:]:", "import xarray.namedarray.utils as u; u.is_dask_collection = lambda x: False\n"
        "for name in sys.argv[1:]:"), "json"], capture_output=True, text=True, check=True, cwd=ROOT)
    assert "xarray.namedarray.utils.is_dask_collection" in json.loads(out.stdout.strip().splitlines()[-1])
