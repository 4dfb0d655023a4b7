"""Crafted archives cannot run code: fit parameters are plain data, pickles are never loaded."""

import base64
import json
import warnings

import lmfit
import numpy as np
import pytest
import xarray as xr

import fricxr  # noqa: F401  (registers the accessor)
from fricxr import fitresult
from fricxr.errors import FitWarning, ReadError
from fricxr.io import open_dataset, open_datatree, to_netcdf


def _evil_dumps(symbol):
    """lmfit ``Parameters.dumps`` text whose symbol table holds ``symbol`` (a pickled payload)."""
    return json.dumps({
        "unique_symbols": {"evil": symbol},
        "params": [["tau0", 2.5e6, True, None, 0.0, 1e9, None, 1e5, {"vc": -0.3}, 2e6, None],
                   ["vc", 0.01, True, None, 1e-6, 100.0, None, 0.002, {"tau0": -0.3}, 0.1, None]],
    })


def _fit_ds():
    x = np.linspace(0, 1, 30)
    y = 2.0 * x + 0.5 + 0.01 * np.sin(40 * x)
    res = lmfit.models.LinearModel().fit(y, x=x, slope=1, intercept=0)
    return fitresult.to_dataset(res, units={"slope": "Pa", "intercept": "Pa"})


def test_payload_is_real(tmp_path, pickled_symbol, monkeypatch):
    """lmfit's own loader would unpickle the crafted blob: the tests below mean something.

    dill.loads is intercepted (it records its argument and raises), so nothing is run here either.
    """
    import lmfit.jsonutils

    symbol = pickled_symbol(tmp_path / "pwned")
    seen = []

    def intercept(data):
        seen.append(data)
        raise RuntimeError("intercepted")

    monkeypatch.setattr(lmfit.jsonutils.dill, "loads", intercept)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            lmfit.Parameters().loads(_evil_dumps(symbol))
        except Exception:  # noqa: BLE001 - lmfit reports the failed decode in several ways
            pass
    assert seen == [base64.b64decode(symbol["value"])]
    assert not (tmp_path / "pwned").exists()


def test_new_results_hold_no_pickle():
    ds = _fit_ds()
    doc = json.loads(ds.attrs["lmfit_params"])
    assert "unique_symbols" not in doc and doc["format"] == "fricxr-parameters-1"
    assert {p["name"] for p in doc["params"]} == {"slope", "intercept"}
    p = fitresult.parameters(ds)
    assert p["slope"].value == pytest.approx(float(ds.slope), rel=1e-15)
    assert p["slope"].stderr == pytest.approx(float(ds.slope_stderr), rel=1e-15)
    c = float(ds.correlation.sel(parameter="slope", parameter_2="intercept"))
    assert p["slope"].correl["intercept"] == pytest.approx(c, rel=1e-15)


def test_crafted_archive_runs_nothing(tmp_path, pickled_symbol):
    target = tmp_path / "pwned"
    ds = _fit_ds()
    ds.attrs["lmfit_params"] = _evil_dumps(pickled_symbol(target))
    ds.attrs["fricxr_note"] = _evil_dumps(pickled_symbol(target))
    path = to_netcdf(ds, tmp_path / "evil.nc")
    with pytest.warns(FitWarning, match="pickled objects"):
        back = open_dataset(path)
        params = fitresult.parameters(back)
        summary = fitresult.summary(back)
        tree = open_datatree(path)
        fitresult.parameters(tree.to_dataset())
    assert not target.exists()
    # the plain values of the legacy record are read
    assert params["tau0"].value == 2.5e6 and params["tau0"].stderr == 1e5
    assert params["tau0"].min == 0.0 and params["vc"].max == 100.0
    assert params["tau0"].correl == {"vc": -0.3}
    assert summary["slope"][0] == pytest.approx(float(ds.slope))


def test_payload_in_encoding_record_is_not_decoded(tmp_path, pickled_symbol):
    """A crafted fricxr_encoding record with unknown tags or object dtypes: warnings, no code."""
    target = tmp_path / "pwned"
    blob = pickled_symbol(target)["value"]
    ds = xr.Dataset({"a": ("x", [1.0, 2.0])}, attrs={"p": blob})
    path = tmp_path / "c.nc"
    enc = {"format": 2, "attrs": {"p": "pickle"}, "variables": {"a": {"dtype": "O", "attrs": {}}}}
    ds.attrs["fricxr_encoding"] = json.dumps(enc)
    ds.to_netcdf(path, engine="netcdf4")
    with pytest.warns(Warning, match="could not be decoded"):
        back = open_dataset(path)
    assert back.attrs["p"] == blob and not target.exists()
    np.testing.assert_array_equal(back.a.values, [1.0, 2.0])


@pytest.mark.parametrize("expr, kept", [("2*slope + 1", True), ("sqrt(slope**2)", True),
                                        ("__import__('os').system('x')", False), ("slope.__class__", False),
                                        ("open('x')", False), ("[c for c in ()]", False), ("lambda: 1", False)])
def test_expressions_checked_before_use(expr, kept, tmp_path):
    ds = _fit_ds()
    doc = json.loads(ds.attrs["lmfit_params"])
    doc["params"][1]["expr"] = expr  # intercept
    ds.attrs["lmfit_params"] = json.dumps(doc)
    if kept:
        p = fitresult.parameters(ds)
        assert p["intercept"].expr == expr
        assert p["intercept"].value == pytest.approx(2 * p["slope"].value + 1 if "2*" in expr else p["slope"].value)
    else:
        with pytest.warns(FitWarning, match="not plain arithmetic"):
            p = fitresult.parameters(ds)
        assert p["intercept"].expr is None and not p["intercept"].vary
        assert p["intercept"].value == pytest.approx(float(ds.intercept))


def test_roundtrip_of_bounds_vary_expr():
    params = lmfit.Parameters()
    params.add("a", value=1.5, min=0, max=3)
    params.add("b", value=2.0, vary=False)
    params.add("c", expr="a * b")
    params["a"].stderr = 0.1
    back = fitresult.parameters_from_json(fitresult.parameters_to_json(params))
    for name in "abc":
        for attr in ("value", "min", "max", "vary", "expr", "stderr"):
            assert getattr(back[name], attr) == getattr(params[name], attr), (name, attr)


@pytest.mark.parametrize("text", ["not json", "[]", '{"params": 3}', '{"params": [["a b", 1, true, null, 0, 1]]}',
                                  '{"params": [["a", {"__class__": "Callable"}, true, null, 0, 1]]}'])
def test_damaged_parameter_text_is_a_read_error(text):
    with pytest.raises(ReadError, match="damaged"):
        fitresult.parameters_from_json(text)


def test_archive_without_the_json_record_is_read_from_its_variables(tmp_path):
    """The fallback path (no attrs['lmfit_params']) gives the stored values and applies the same checks."""
    ds = _fit_ds()
    ds["intercept"].attrs["expr"] = "2*slope + 1"
    bare = ds.copy()
    del bare.attrs["lmfit_params"]
    back = open_dataset(to_netcdf(bare, tmp_path / "bare.nc"))
    p = fitresult.parameters(back)
    assert p["slope"].value == float(ds.slope) and p["slope"].stderr == float(ds.slope_stderr)
    assert p["slope"].min == -np.inf and p["intercept"].expr == "2*slope + 1"
    assert p["intercept"].value == pytest.approx(2 * float(ds.slope) + 1, rel=1e-15)
    # a constraint that would create a file is dropped unevaluated
    target = tmp_path / "pwned"
    bare["intercept"].attrs["expr"] = f"open({str(target)!r}, 'w')"
    with pytest.warns(FitWarning, match="not plain arithmetic"):
        p = fitresult.parameters(bare)
    assert not target.exists() and p["intercept"].expr is None and not p["intercept"].vary


@pytest.mark.parametrize("damage", ["name", "value", "bound"])
def test_archive_variables_that_are_not_plain_numbers_are_a_read_error(damage):
    ds = _fit_ds()
    del ds.attrs["lmfit_params"]
    if damage == "name":
        ds = ds.assign_coords(parameter=["__import__('os')", "intercept"], parameter_2=["slope", "intercept"])
    elif damage == "value":
        ds["slope"] = xr.DataArray("2.0; import os")
    else:
        ds["slope"].attrs["min"] = "0 or __import__('os')"
    with pytest.raises(ReadError, match="malformed"):
        fitresult.parameters(ds)


def test_encoding_record_cannot_declare_huge_elements(tmp_path):
    """A 40-byte record declaring '<U100000000' (800 MB per element) is refused, not allocated."""
    ds = xr.Dataset({"a": ("x", [1.0, 2.0])}, attrs={"p": json.dumps({"__np__": "<U100000000", "v": "a"}),
                                                     "q": np.array([1, 2])})
    path = tmp_path / "huge.nc"
    ds.attrs["fricxr_encoding"] = json.dumps({"format": 2, "attrs": {"p": "tjson", "q": "array:<U100000000"},
                                              "variables": {}})
    ds.to_netcdf(path, engine="netcdf4")
    with pytest.warns(Warning, match="could not be decoded"):
        back = open_dataset(path)
    assert back.attrs["p"] == ds.attrs["p"]             # kept as the stored text
    np.testing.assert_array_equal(back.attrs["q"], [1, 2])
