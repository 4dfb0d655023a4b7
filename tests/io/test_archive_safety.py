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
                                  '{"params": [["a", {"__class__": "Callable"}, true, null, 0, 1]]}',
                                  # one parameter twice: the second record silently replaced the first
                                  '{"params": [["b", 1, true, null, 0, 10], ["b", 7, true, null, 0, 10]]}'])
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


# --------------------------------------------------------------------------
# stored constraints: loops, limits, finite results (issue 21 item 5)
# --------------------------------------------------------------------------

def _three(**exprs):
    """A fit result of a=2, b=3, c=5 whose records carry the given constraint expressions."""
    params = lmfit.Parameters()
    for name, value in (("a", 2.0), ("b", 3.0), ("c", 5.0)):
        params.add(name, value=value)

    class Fit:
        pass
    Fit.params = params
    ds = fitresult.to_dataset(Fit())
    doc = json.loads(ds.attrs["lmfit_params"])
    for st in doc["params"]:
        st["expr"] = exprs.get(st["name"])
    ds.attrs["lmfit_params"] = json.dumps(doc)
    return ds


@pytest.mark.parametrize("exprs, loop", [({"b": "b+b+b"}, "b = 'b+b+b' -> b: the constraint uses itself"),
                                         ({"b": "c*2", "c": "b+1"}, "the constraints form a loop"),
                                         ({"a": "b", "b": "c", "c": "a/2"}, "the constraints form a loop"),
                                         ({"a": "sqrt(a**2)"}, "uses itself")])
def test_constraints_that_use_themselves_are_refused(exprs, loop):
    with pytest.raises(ReadError, match="damaged") as err:
        fitresult.parameters(_three(**exprs))
    assert loop in str(err.value)


@pytest.mark.parametrize("expr, why", [("9**9**9**9", "exponent"), ("1/0", "division by zero"),
                                       ("2.0**2000", "exponent"), ("10.0**300*10.0**300", "not a finite"),
                                       ("log(-1)", "math error"), ("sqrt(-b)", "math error"),
                                       ("(-8)**(1/3)", "not a real number"), ("inf - inf", "not a finite"),
                                       ("1" + "0" * 400, "too large"), ("b % 0", "division by zero")])
def test_constraints_that_give_no_finite_number_are_read_errors(expr, why):
    with pytest.raises(ReadError, match="does not give a finite number") as err:
        fitresult.parameters(_three(a=expr))
    assert why in str(err.value)


@pytest.mark.parametrize("exprs, expected", [({"c": "a*b - 1"}, {"c": 5.0}),
                                             ({"a": "c - b", "c": "2*b"}, {"a": 3.0, "c": 6.0}),
                                             ({"a": "max(b, c, 1) + min(b, 0.5)"}, {"a": 5.5}),
                                             ({"a": "pow(b, 2) - hypot(3, 4) + arctan2(0, 1)"}, {"a": 4.0}),
                                             ({"a": "b**-2 + 7//2 + 7 % 4"}, {"a": 1 / 9 + 6})])
def test_chained_constraints_are_evaluated_in_order(exprs, expected):
    """Values against hand arithmetic; lmfit's own evaluator agrees with ours."""
    p = fitresult.parameters(_three(**exprs))
    for name, value in expected.items():
        assert p[name].value == pytest.approx(value, rel=1e-12) and p[name].expr == exprs[name]
    assert p["b"].value == 3.0


def test_too_deep_or_too_long_expressions_are_ignored_with_a_warning():
    for expr in ["(" * 40 + "b" + ")" * 40 + "+" + "-" * 40 + "b", "b+" * 300 + "b"]:
        with pytest.warns(FitWarning, match="not plain arithmetic"):
            p = fitresult.parameters(_three(a=expr))
        assert p["a"].expr is None and p["a"].value == 2.0 and not p["a"].vary


# --------------------------------------------------------------------------
# damaged records: every path a ReadError (issue 21 item 8)
# --------------------------------------------------------------------------

def _renamed(name):
    ds = _fit_ds()
    doc = json.loads(ds.attrs["lmfit_params"])
    doc["params"][0]["name"] = name
    ds.attrs["lmfit_params"] = json.dumps(doc)
    return ds


@pytest.mark.parametrize("name", ["lambda", "class", "None", "sqrt", "pi", "__class__", "τ0", "a" * 200, "", 3])
def test_parameter_names_that_lmfit_or_expressions_cannot_hold_are_read_errors(name):
    with pytest.raises(ReadError, match="malformed"):
        fitresult.parameters(_renamed(name))


@pytest.mark.parametrize("number", ["1" + "0" * 400, "1e400", "-1e400"])
def test_values_beyond_floating_point_are_read_errors(number):
    ds = _fit_ds()
    text = ds.attrs["lmfit_params"]
    doc = json.loads(text)
    doc["params"][0]["value"] = "@"
    ds.attrs["lmfit_params"] = json.dumps(doc).replace('"@"', number)
    with pytest.raises(ReadError, match="malformed.*(floating point|infinite)"):
        fitresult.parameters(ds)


@pytest.mark.parametrize("where", ["attribute", "record", "parameters"])
def test_deeply_nested_json_is_a_read_error(tmp_path, where):
    deep = "[" * 50_000 + "]" * 50_000
    ds = xr.Dataset({"a": ("x", [1.0])}, attrs={"p": deep if where == "attribute" else "x"})
    if where == "parameters":
        fit = _fit_ds()
        fit.attrs["lmfit_params"] = deep
        with pytest.raises(ReadError, match="nested deeper than 100"):
            fitresult.parameters(fit)
        return
    ds.attrs["fricxr_encoding"] = (json.dumps({"format": 2, "attrs": {"p": "tjson"}, "variables": {}})
                                   if where == "attribute" else deep)
    path = tmp_path / "deep.nc"
    ds.to_netcdf(path, engine="netcdf4")
    with pytest.raises(ReadError, match="nested deeper than 100"):
        open_dataset(path)
    with pytest.raises(ReadError, match="nested deeper than 100"):
        open_datatree(path)


def test_nesting_fricxr_writes_is_read_back_and_deeper_is_refused_on_writing(tmp_path):
    from fricxr._json import MAX_VALUE_DEPTH
    from fricxr.errors import FricxrTypeError

    def nested(levels):
        value = 1
        for k in range(levels):
            value = {1: value} if k % 2 else [value]
        return value

    ds = xr.Dataset({"a": ("x", [1.0])}, attrs={"deep": nested(MAX_VALUE_DEPTH)})
    assert open_dataset(to_netcdf(ds, tmp_path / "ok.nc")).attrs["deep"] == ds.attrs["deep"]
    ds.attrs["deep"] = nested(MAX_VALUE_DEPTH + 2)
    with pytest.raises(FricxrTypeError, match="nested deeper"):
        to_netcdf(ds, tmp_path / "deep.nc")
    ds.attrs["deep"] = nested(5000)          # would have been a RecursionError
    with pytest.raises(FricxrTypeError, match="nested deeper"):
        to_netcdf(ds, tmp_path / "deep.nc")


@pytest.mark.parametrize("group", [5, 1.5, b"dma", ["dma"], "a\x00b"])
def test_group_of_the_wrong_type_is_a_read_error(tmp_path, group):
    path = to_netcdf({"dma": xr.Dataset({"a": ("x", [1.0])})}, tmp_path / "g.nc")
    with pytest.raises(ReadError, match="is not a group path.*'/dma'"):
        open_dataset(path, group=group)
    assert open_dataset(path, group="dma").a.values.tolist() == [1.0]


@pytest.mark.parametrize("damage", ["text value", "missing", "array value", "array stderr", "complex", "name"])
def test_summary_of_a_damaged_record_is_a_read_error(damage):
    ds = _fit_ds()
    assert fitresult.summary(ds) == {n: (float(ds[n]), float(ds[f"{n}_stderr"])) for n in ("slope", "intercept")}
    if damage == "text value":
        ds["slope"] = xr.DataArray("2.0")
    elif damage == "missing":
        ds = ds.drop_vars("slope")
    elif damage == "array value":
        ds["slope"] = xr.DataArray([1.0, 2.0])
    elif damage == "array stderr":
        ds["slope_stderr"] = xr.DataArray([1.0, 2.0])
    elif damage == "complex":
        ds["slope"] = xr.DataArray(1 + 2j)
    else:
        ds = ds.assign_coords(parameter=["lambda", "intercept"])
    with pytest.raises(ReadError, match="malformed"):
        fitresult.summary(ds)
