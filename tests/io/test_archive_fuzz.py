"""Fuzzing the archive (issue 21 item 9): damaged records, stored expressions, many-group trees, signals.

Each test records the outcome of every example under a category; ``pytest -s`` prints the table of
categories and outcomes at the end of the module.  The one rule checked everywhere: a damaged
record gives a result, a fricxr warning or a :class:`~fricxr.errors.ReadError`, never another
exception and never a hang.
"""

from __future__ import annotations

import collections
import json
import math
import signal
import string
import warnings

import lmfit
import netCDF4
import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fricxr import _expressions, fitresult
from fricxr.errors import FricxrWarning, ReadError
from fricxr.io import open_datatree, to_netcdf
from fricxr.io._encode import ENCODING_ATTR, decode, encode

OUTCOMES = collections.defaultdict(collections.Counter)
FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module", autouse=True)
def table():
    yield
    print("\n\ncategory                         outcome                      examples")
    for category, counts in OUTCOMES.items():
        for outcome, n in sorted(counts.items()):
            print(f"{category:32s} {outcome:28s} {n:8d}")


def outcome_of(category, fn):
    """Run ``fn``; record 'ok', 'ok + <warning>' or '<fricxr error>'; anything else fails the test."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = fn()
        except ReadError:
            OUTCOMES[category]["ReadError"] += 1
            return None
    kinds = sorted({w.category.__name__ for w in caught})
    assert all(issubclass(w.category, FricxrWarning) for w in caught), [str(w.message) for w in caught]
    OUTCOMES[category]["ok" + (" + " + "/".join(kinds) if kinds else "")] += 1
    return result


# --------------------------------------------------------------------------
# damaged fit records
# --------------------------------------------------------------------------

def _fit():
    params = lmfit.Parameters()
    params.add("b", value=2.0, min=0, max=10)
    params.add("tau0", value=3.0e4, min=0)
    params.add("log10_vc", value=-2.0, expr="log10(b) - 2.30103")
    params["b"].stderr, params["tau0"].stderr = 0.1, 1e3
    params["b"].correl, params["tau0"].correl = {"tau0": 0.5}, {"b": 0.5}

    class Fit:
        pass
    Fit.params = params
    return fitresult.to_dataset(Fit())


FIT = _fit()
json_scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**500, 10**500),
                         st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
                         st.sampled_from(["lambda", "b+b", "1/0", "9**9**9**9", "__import__('os')", "τ0", "sqrt"]))
json_values = st.recursive(json_scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                                  st.dictionaries(st.text(max_size=6), inner,
                                                                                  max_size=3)), max_leaves=8)
FIELDS = ["name", "value", "vary", "expr", "min", "max", "brute_step", "stderr", "init_value", "correl"]


def _dump(doc):
    return json.dumps(doc, allow_nan=True)


@FUZZ
@given(st.lists(st.tuples(st.integers(0, 2), st.sampled_from(FIELDS), json_values), min_size=1, max_size=4))
def test_mutated_parameter_records(mutations):
    doc = json.loads(FIT.attrs["lmfit_params"])
    for index, field, value in mutations:
        doc["params"][index][field] = value
    ds = FIT.copy()
    ds.attrs["lmfit_params"] = _dump(doc)
    params = outcome_of("fit record: field values", lambda: fitresult.parameters(ds))
    if params is not None:
        for p in params.values():
            assert isinstance(p.value, float) and not math.isinf(p.value)


@FUZZ
@given(st.integers(0, 10**6), st.integers(1, 40), st.text(string.printable, max_size=20))
def test_corrupted_parameter_text(at, cut, insert):
    text = FIT.attrs["lmfit_params"]
    at %= len(text)
    ds = FIT.copy()
    ds.attrs["lmfit_params"] = text[:at] + insert + text[at + cut:]
    outcome_of("fit record: corrupted text", lambda: fitresult.parameters(ds))


@FUZZ
@given(st.sampled_from(["b", "b_stderr", "tau0", "parameter"]),
       st.one_of(st.text(max_size=5), st.lists(st.floats(), min_size=2, max_size=3), st.complex_numbers(),
                 st.sampled_from([np.datetime64("2020-01-01"), True, None])))
def test_damaged_fit_variables_summary(name, value):
    ds = FIT.copy()
    if name == "parameter":
        names = [str(value)[:8] or "x", "tau0", "log10_vc"]
        ds = ds.assign_coords(parameter=names)
    else:
        ds[name] = xr.DataArray(np.asarray(value, dtype=object if value is None else None))
    outcome_of("fit result: summary()", lambda: fitresult.summary(ds))
    bare = ds.copy()
    del bare.attrs["lmfit_params"]
    outcome_of("fit result: variables only", lambda: fitresult.parameters(bare))


# --------------------------------------------------------------------------
# stored constraint expressions
# --------------------------------------------------------------------------

atoms = st.one_of(st.sampled_from(["b", "tau0", "pi", "e", "inf", "nan", "x"]),
                  st.integers(-10**6, 10**6).map(str), st.floats(-1e6, 1e6, allow_nan=False).map(repr))
binary = st.sampled_from(["+", "-", "*", "/", "//", "%", "**"])
calls = st.sampled_from(["sqrt", "exp", "log", "log10", "sin", "arctan", "abs", "tanh"])


def _expressions_of(inner):
    return st.one_of(st.tuples(inner, binary, inner).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
                     st.tuples(calls, inner).map(lambda t: f"{t[0]}({t[1]})"),
                     inner.map(lambda a: f"-{a}"),
                     st.tuples(st.sampled_from(["max", "min", "hypot", "pow", "arctan2"]), inner, inner)
                     .map(lambda t: f"{t[0]}({t[1]}, {t[2]})"))


expressions = st.recursive(atoms, _expressions_of, max_leaves=12)


@FUZZ
@given(expressions, st.sampled_from(["b", "tau0", "log10_vc"]))
def test_random_constraints(expr, target):
    """Accepted constraints give the value lmfit's own evaluator (asteval) gives: two independent walkers."""
    doc = json.loads(FIT.attrs["lmfit_params"])
    for p in doc["params"]:
        p["expr"] = expr if p["name"] == target else None
    ds = FIT.copy()
    ds.attrs["lmfit_params"] = _dump(doc)
    params = outcome_of("constraint expressions", lambda: fitresult.parameters(ds))
    if params is not None and params[target].expr == expr:
        values = {p["name"]: p["value"] for p in doc["params"]}
        ours = _expressions.evaluate(_expressions.parse(expr, values), values)
        bounds = next((p["min"], p["max"]) for p in doc["params"] if p["name"] == target)
        assert math.isfinite(params[target].value)  # lmfit holds a constraint within the parameter's bounds
        assert params[target].value == pytest.approx(min(max(ours, bounds[0]), bounds[1]), rel=1e-9, abs=1e-300)


# --------------------------------------------------------------------------
# damaged encoding records (in memory: decode() of what the file would hold)
# --------------------------------------------------------------------------

SOURCE = xr.Dataset({"mu": ("v", np.array([0.5, np.nan]), {"units": "1", "_FillValue": 1.0}),
                     "name": ("v", np.array(["a", None], dtype=object)), "z": ("v", np.array([1 + 2j, 3j]))},
                    coords={"v": [0.1, 1.0]}, attrs={"wet": True, "meta": {1: (2, None)}, "f": np.float16(1.5)})
STORED = encode(SOURCE)


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(["attrs", "variables", "format", "mu", "name", "z", "wet", "meta"]),
                          json_values), min_size=1, max_size=4), st.booleans())
def test_mutated_encoding_records(mutations, raw_text):
    record = json.loads(STORED.attrs[ENCODING_ATTR])
    for key, value in mutations:
        if key in ("attrs", "variables", "format"):
            record[key] = value
        elif isinstance(record.get("variables"), dict) and key in ("mu", "name", "z"):
            record["variables"][key] = value
        elif isinstance(record.get("attrs"), dict):
            record["attrs"][key] = value
    ds = STORED.copy()
    ds.attrs[ENCODING_ATTR] = _dump(record) if not raw_text else _dump(record)[: len(_dump(record)) // 2]
    back = outcome_of("encoding record", lambda: decode(ds, where="fuzz"))
    if back is not None:
        assert set(back.variables) == set(SOURCE.variables)


# --------------------------------------------------------------------------
# many-group archives
# --------------------------------------------------------------------------

class CountingDataset(netCDF4.Dataset):
    opened = 0

    def __init__(self, *args, **kwargs):
        type(self).opened += 1
        super().__init__(*args, **kwargs)


group_names = st.text(string.ascii_letters + string.digits + "_", min_size=1, max_size=6)
group_paths = st.lists(st.lists(group_names, min_size=1, max_size=3).map("/".join), min_size=1, max_size=25,
                       unique=True)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(group_paths)
def test_many_group_trees_round_trip_with_one_open_each(tmp_path_factory, monkeypatch, paths):
    """Writing and reading open the file a bounded number of times, whatever the number of groups
    (they reopened it once per group, which made both quadratic)."""
    if any(a != b and b.startswith(a + "/") for a in paths for b in paths):
        paths = [p for p in paths if not any(q != p and q.startswith(p + "/") for q in paths)]
    groups = {p: xr.Dataset({"mu": ("velocity", [float(i), 1.0])}, coords={"velocity": [0.1, 1.0]},
                            attrs={"index": i, "ok": i % 2 == 0}) for i, p in enumerate(paths)}
    path = tmp_path_factory.mktemp("tree") / "t.nc"
    with monkeypatch.context() as m:
        m.setattr(netCDF4, "Dataset", CountingDataset)
        CountingDataset.opened = 0
        to_netcdf(groups, path)
        writes = CountingDataset.opened
        CountingDataset.opened = 0
        tree = open_datatree(path)
        reads = CountingDataset.opened
    OUTCOMES["many-group archives"][f"opens: write {writes}, read {reads}"] += 1
    assert writes == 1 and reads <= 2
    for p, ds in groups.items():
        assert tree[p].to_dataset(inherit=False).identical(ds), p


# --------------------------------------------------------------------------
# signals during writes (subprocesses; few, bounded in time)
# --------------------------------------------------------------------------

@pytest.mark.slow
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from([signal.SIGINT, signal.SIGTERM]), st.floats(0.05, 2.0))
def test_signals_at_random_moments(tmp_path_factory, signum, delay):
    from tests.io.test_write_safety import run_interrupted

    folder = tmp_path_factory.mktemp("sig")
    code, left = run_interrupted(folder, signum, delay)
    OUTCOMES["signals during writes"][f"{signal.Signals(signum).name}: exit {code}"
                                      + (", .part left" if any(n.endswith('.part') for n in left) else "")] += 1
    assert code == -signum and not [n for n in left if n.endswith(".part")]
