"""Adversarial probe of every door (issue 26): public functions, options fields, attrs, coordinate order, readers.

Each trial is classified as one of

* ``correct``   — the value the rule gives (checked), or a return the trial cannot fault;
* ``flagged``   — a FricxrWarning, the value still checked;
* ``error``     — a FricxrError (a clear refusal naming the input);
* ``silent``    — accepted but wrong (a bool taken as a number, a string split, a unit dropped, ...);
* ``raw``       — an exception that is not a FricxrError (a bug);
* ``unsafe``    — a file changed or created by a reader.

The suite fails on any ``silent``, ``raw`` or ``unsafe`` trial.  ``PROBE_REPORT=1`` only prints the table (to
measure another checkout: ``PYTHONPATH=/path/to/checkout PROBE_REPORT=1 pytest tests/probe/test_probe_doors.py -s``).
The default run is a few seconds; the full sweep of public functions is ``slow``.
"""

from __future__ import annotations

import collections
import dataclasses
import importlib
import inspect
import math
import os
import warnings

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr.errors import FricxrError, FricxrWarning

REPORT_ONLY = bool(os.environ.get("PROBE_REPORT"))
COUNTS: collections.Counter = collections.Counter()
SILENT: list = []


@pytest.fixture(scope="module", autouse=True)
def _table():
    yield
    if COUNTS:
        print("\ndoor probe (area, class): count")
        for key, n in sorted(COUNTS.items()):
            print(f"  {key[0]:<18} {key[1]:<8} {n}")
        for item in SILENT[:40]:
            print("   ", item)


def classify(area, label, call, check=None):
    """Run ``call``; record and return its class (see the module docstring)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = call()
        except FricxrError:
            COUNTS[area, "error"] += 1
            return "error"
        except Exception as exc:  # noqa: BLE001 - the probe's purpose is to catch these
            COUNTS[area, "raw"] += 1
            SILENT.append((area, label, "raw", f"{type(exc).__name__}: {str(exc)[:80]}"))
            return "raw"
    if check is not None and not check(result):
        COUNTS[area, "silent"] += 1
        SILENT.append((area, label, "silent", repr(result)[:80]))
        return "silent"
    kind = "flagged" if any(issubclass(w.category, FricxrWarning) for w in caught) else "correct"
    COUNTS[area, kind] += 1
    return kind


def _verdict(area):
    bad = {k: n for k, n in COUNTS.items() if k[0] == area and k[1] in ("silent", "raw", "unsafe")}
    if not REPORT_ONLY:
        assert not bad, [s for s in SILENT if s[0] == area][:10]


# ------------------------------------------------------------------------------------------ options fields

HOSTILE = [True, False, "False", "abc", "1,5", "15", float("nan"), float("inf"), -1.0, 0, None, (1.0, 2.0, 3.0),
           {"x": 1}, [], "1 furlong", "2 um", object()]


def _options_classes():
    from fricxr.friction import PerssonOptions, SimulateOptions
    from fricxr.friction.fitting import FitOptions

    return [SimulateOptions, PerssonOptions, FitOptions]


def _accepted_is_sane(field, default, given):
    """The rule's contract for an accepted value: bools stay bools, numbers never come from bools or split text."""
    def check(obj):
        value = getattr(obj, field.name)
        if isinstance(default, bool):
            return isinstance(value, bool) and value is bool(given) and isinstance(given, (bool, np.bool_))
        if isinstance(given, (bool, np.bool_)) and not isinstance(default, bool):
            return False                        # a bool taken as a number, a choice or a pair
        if isinstance(given, str) and isinstance(value, tuple):
            return False                        # a string split into a tuple
        if isinstance(default, float) and isinstance(value, float) and isinstance(given, str):
            return given.strip().startswith(("2", "1"))   # a quantity string converted, not a silent default
        if isinstance(value, float) and not math.isfinite(value):
            return False
        return True
    return check


@pytest.mark.parametrize("cls_index", [0, 1, 2])
def test_options_fields(cls_index):
    from fricxr.friction.options import resolve_options

    cls = _options_classes()[cls_index]
    for field in dataclasses.fields(cls):
        default = getattr(cls(), field.name)
        if dataclasses.is_dataclass(default):
            continue
        for value in HOSTILE:
            label = f"{cls.__name__}.{field.name}={value!r}"
            classify("options fields", label, lambda: cls(**{field.name: value}),
                     _accepted_is_sane(field, default, value))
            classify("options overrides", label,
                     lambda: resolve_options(cls, None, {field.name: value}, what="probe"),
                     _accepted_is_sane(field, default, value))
        classify("options fields", f"{cls.__name__}.{field.name} default", lambda: cls(**{field.name: default}))
    classify("options overrides", f"{cls.__name__} unknown key",
             lambda: resolve_options(cls, None, {"no_such_field": 1}, what="probe"), lambda _: False)
    _verdict("options fields")
    _verdict("options overrides")


# ------------------------------------------------------------------------------------------ attrs and order

def _master(**attrs):
    f = np.logspace(-2, 6, 9)
    mc = fricxr.constructors.master_curve_dataset(f, 1e6 * (1 + f**0.3), 3e5 * f**0.3, reference_temperature=20.0)
    mc.attrs.update(attrs)
    return mc


@pytest.mark.parametrize("value, expected", [(20.0, 20.0), ("20 degC", 20.0), ("293.15 K", 20.0), ("68 degF", 20.0),
                                             ("abc", None), (True, None), ("20 m", None), ([20.0, 30.0], None),
                                             (np.float32(20.0), 20.0), ("nan", None)])
def test_attrs_quantities(value, expected):
    def check(out):
        return expected is not None and out.attrs["reference_temperature"] == pytest.approx(expected)

    classify("attrs", f"reference_temperature={value!r}",
             lambda: fricxr.schema.conform(_master(reference_temperature=value), "master_curve"), check)
    classify("attrs", f"sampling_step={value!r} on a PSD",
             lambda: fricxr.friction.persson(fricxr.dma.synthetic_compound(300.0, 0.45, per_decade=4),
                                             fricxr.surface.bifractal_psd(
                                                 fricxr.datasets.load("busse2010_surfaces").isel(substrate=0),
                                                 np.logspace(3, 6, 21)).assign_attrs(reference_temperature=value),
                                             [1e-3], 1e5, temperature=20.0) if expected is None else None)
    _verdict("attrs")


@pytest.mark.parametrize("order", ["ascending", "descending", "shuffled", "duplicated"])
def test_coordinate_order(order):
    f = np.logspace(-2, 6, 9)
    idx = {"ascending": np.arange(9), "descending": np.arange(9)[::-1],
           "shuffled": np.array([3, 0, 8, 1, 5, 2, 7, 4, 6]), "duplicated": np.array([0, 1, 1, 2, 3, 4, 5, 6, 7])}[order]
    e1 = 1e6 * (1 + f**0.3)
    mc = xr.Dataset({"storage_modulus": ("frequency", e1[idx], {"units": "Pa"}),
                     "loss_modulus": ("frequency", 0.3 * e1[idx], {"units": "Pa"})},
                    coords={"frequency": ("frequency", f[idx], {"units": "Hz"})},
                    attrs={"reference_temperature": 20.0, "deformation": "shear"})

    def check(out):   # sorted, and each modulus still with its own frequency
        return bool(np.all(np.diff(out.frequency.values) > 0)) and np.allclose(
            out.storage_modulus.values, 1e6 * (1 + out.frequency.values**0.3))

    classify("order", f"master curve {order}", lambda: fricxr.schema.conform(mc, "master_curve"), check)
    q = np.logspace(3, 6, 9)
    psd = xr.Dataset({"psd": ("wavenumber", (1e-20 * (q / 1e3) ** -3.6)[idx], {"units": "m^4"})},
                     coords={"wavenumber": ("wavenumber", q[idx], {"units": "1/m"})}, attrs={"psd_dimension": 2})

    def check_psd(out):
        return bool(np.all(np.diff(out.wavenumber.values) > 0)) and np.allclose(
            out.psd.values, 1e-20 * (out.wavenumber.values / 1e3) ** -3.6)

    classify("order", f"psd {order}", lambda: fricxr.schema.conform(psd, "psd"), check_psd)
    _verdict("order")


# ------------------------------------------------------------------------------------------ readers

READERS = ("read_dma", "read_master_curve", "read_profile", "read_psd", "read_friction", "read_shift_table",
           "open_dataset")

HOSTILE_FILES = {
    "empty": b"",
    "binary": bytes(range(256)) * 16,
    "nul-prefix": b"\x00" * 4096 + b"T,f,E',E''\n",
    "one-line": b"temperature,frequency\n",
    "text": b"hello world\n",
    "bad-utf8": "x (µm),height (µm)\n".encode("utf-8")[:-3] + b"\xff\xfe\n1,2\n",
    "html": b"<html><body>not data</body></html>\n",
    "json": b'{"a": 1}\n',
}


@pytest.mark.parametrize("reader", READERS)
def test_readers_on_hostile_files(reader, tmp_path):
    read = getattr(fricxr.io, reader)
    for name, content in HOSTILE_FILES.items():
        path = tmp_path / f"{name}.csv"
        path.write_bytes(content)
        before = sorted(os.listdir(tmp_path))
        classify("readers", f"{reader}({name})", lambda: read(path), lambda _: name in ("text",) and False)
        if path.read_bytes() != content or sorted(os.listdir(tmp_path)) != before:
            COUNTS["readers", "unsafe"] += 1
            SILENT.append(("readers", f"{reader}({name})", "unsafe", "the input file or its folder changed"))
    classify("readers", f"{reader}(long name)", lambda: read(tmp_path / ("n" * 300 + ".csv")), lambda _: False)
    classify("readers", f"{reader}(folder)", lambda: read(tmp_path), lambda _: False)
    classify("readers", f"{reader}(None)", lambda: read(None), lambda _: False)
    _verdict("readers")


# ------------------------------------------------------------------------------------------ public functions

_MODULES = ("fricxr", "fricxr.friction", "fricxr.surface", "fricxr.dma", "fricxr.io", "fricxr.fitresult",
            "fricxr.constructors", "fricxr.datasets", "fricxr.uncertainty", "fricxr.plot")
_BAD = [None, "abc", True, float("nan"), xr.Dataset(), xr.DataArray([1.0, 2.0]), np.array([]), {"a": 1}]


def _public_functions():
    seen, out = set(), []
    for mname in _MODULES:
        module = importlib.import_module(mname)
        for name in getattr(module, "__all__", []):
            f = getattr(module, name, None)
            if inspect.isfunction(f) and f not in seen:
                seen.add(f)
                out.append((f"{mname}.{name}", f))
    return out


def _sweep(functions, bad_values):
    for label, f in functions:
        params = inspect.signature(f).parameters.values()
        positional = [p for p in params if p.default is p.empty and p.kind in (p.POSITIONAL_ONLY,
                                                                               p.POSITIONAL_OR_KEYWORD)]
        keyword = [p.name for p in params if p.default is p.empty and p.kind == p.KEYWORD_ONLY]
        if not positional:
            continue
        for bad in bad_values:
            classify("public functions", f"{label}({bad!r:.20})",
                     lambda: f(*([bad] * len(positional)), **{k: bad for k in keyword}))


def test_public_functions_hostile_first_values():
    """A quick part of the sweep: every public function with None and a string for every required argument."""
    _sweep(_public_functions(), [None, "abc"])
    _verdict("public functions")


@pytest.mark.slow
def test_public_functions_hostile_sweep():
    _sweep(_public_functions(), _BAD)
    _verdict("public functions")


# ------------------------------------------------------------------------------------------ dask-backed inputs

def _dask_cases(heavy):
    S, F = fricxr.surface, fricxr.friction
    prof = fricxr.constructors.profile_dataset(np.random.default_rng(0).standard_normal((3, 256)) * 1e-6, dx=1e-6)
    surf = fricxr.datasets.load("busse2010_surfaces")
    psd = S.bifractal_psd(surf, np.logspace(3, 6, 31))
    cases = {"level": (S.level, [prof], {}, 0), "hdc": (S.hdc, [prof], {}, 0), "psd": (S.psd, [prof], {}, 0),
             "areal_psd": (S.areal_psd, [S.synthetic_map(64, 1e-6, seed=1)], {}, 0),
             "bifractal_psd": (S.bifractal_psd, [surf, np.logspace(3, 6, 31)], {}, 0),
             "mean_separation": (F.mean_separation, [psd, 1e7, 1e4], {}, 0)}
    if heavy:
        comp = fricxr.dma.synthetic_compound(300.0, 0.45, per_decade=4)
        sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
        cases.update({"simulate(surface)": (F.simulate, [comp, surf, [1e-3], 12.3e3], {"temperature": 20.0}, 1),
                      "persson(psd)": (F.persson, [comp, psd.isel(substrate=0), [1e-3], 1e5], {"temperature": 20.0}, 1),
                      "shift_factors": (fricxr.dma.shift_factors, [sweeps, 20.0], {}, 0)})
    return cases


def _first_float(obj):
    if isinstance(obj, xr.Dataset):
        obj = obj[[k for k in obj.data_vars if obj[k].dtype.kind == "f"][0]]
    return np.asarray(obj.values, dtype=float)


@pytest.mark.parametrize("heavy", [False, pytest.param(True, marks=pytest.mark.slow)])
def test_dask_backed_inputs_equal_in_memory(heavy):
    pytest.importorskip("dask")
    for label, (f, args, kwargs, which) in _dask_cases(heavy).items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = _first_float(f(*args, **kwargs))
        lazy = list(args)
        lazy[which] = lazy[which].chunk()
        classify("dask", label, lambda: f(*lazy, **kwargs),
                 lambda out: np.allclose(_first_float(out.compute()), ref, rtol=1e-9, equal_nan=True))
    _verdict("dask")


# ------------------------------------------------------------------------------------------ reader columns

COLUMN_FILES = {
    "read_master_curve": ("f (Hz),E' (MPa),E'' (MPa)\n", ["0.01,1.0,0.1", "1,2.0,0.5", "100,5.0,1.0", "10000,20.0,4.0"],
                          {"reference_temperature": 20.0}),
    "read_friction": ("velocity (m/s),mu\n", ["0.001,0.5", "0.01,0.6", "0.1,0.7", "1,0.8"], {}),
    "read_psd": ("q (1/m),C (m^4)\n", ["1000,1e-20", "10000,1e-23", "100000,1e-26", "1000000,1e-29"],
                 {"psd_dimension": 2}),
    "read_shift_table": ("T (°C),log aT\n", ["0,2.0", "20,0.0", "40,-1.5", "60,-2.5"], {"reference_temperature": 20.0}),
    "read_profile": ("x (um),height (um)\n", [f"{i},{(i % 7) * 0.1:.1f}" for i in range(40)], {}),
}
BAD_CELLS = ["True", "abc", "nan", "inf", "1e400", "", "1,5", "0x10", "--1", "1.2.3"]


@pytest.mark.parametrize("reader", sorted(COLUMN_FILES))
def test_reader_columns_with_bad_cells(reader, tmp_path):
    """A bad cell is refused, masked (NaN) or its row dropped; no value of the output comes from another cell."""
    head, rows, kwargs = COLUMN_FILES[reader]
    written = {float(c) for r in rows for c in r.split(",")}
    for bad in BAD_CELLS:
        for col in (0, 1):
            cells = [r.split(",") for r in rows]
            cells[1][col] = bad
            path = tmp_path / f"{reader}.csv"
            path.write_bytes((head + "\n".join(",".join(c) for c in cells) + "\n").encode("utf-8"))

            def check(out):
                values = np.concatenate([np.asarray(out[k].values, float).ravel() for k in out.variables
                                         if out[k].dtype.kind == "f" and out[k].size < 1000])
                finite = values[np.isfinite(values)]
                allowed = {w * f for w in written for f in (1.0, 1e-6, 1e6, 1e3, 1e-3)} | {0.0, 1.0, 2.0, 20.0}
                return all(any(math.isclose(v, a, rel_tol=1e-9, abs_tol=1e-300) for a in allowed) for v in finite)

            classify("reader columns", f"{reader}[{col}]={bad!r}", lambda: getattr(fricxr.io, reader)(path, **kwargs),
                     check)
    _verdict("reader columns")
