"""Fit results as netCDF-safe Datasets, stored as plain data.

Convention (used by every fit in fricxr): one variable per parameter holding
its value, ``<name>_stderr`` with its standard error (NaN when the fit could
not estimate it), a ``correlation`` matrix over ``(parameter, parameter_2)``,
and in attrs the goodness of fit (``chisqr``, ``redchi``, ``aic``, ``bic``,
``ndata``, ``nvarys``), the success flag as an integer and, in
``attrs['lmfit_params']``, the full parameter state as plain JSON (value,
bounds, vary flag, constraint expression, stderr, initial value, correlations).
Extra dims (for example ``filler`` or ``substrate``) are added by stacking
per-case results with :func:`xarray.concat`.

Safety
------
Nothing here deserialises code.  lmfit's own ``Parameters.dumps``/``loads``
pickle callables with dill; a file shared by someone else could then run code
on the reader's machine.  :func:`parameters` and :func:`parameters_from_json`
rebuild ``lmfit.Parameters`` from numbers and strings only; constraint
expressions are accepted only when they are plain arithmetic of parameter names
and a short list of math functions (checked on the syntax tree, never evaluated
before that check).  Old archives holding lmfit's own ``dumps`` text in
``attrs['lmfit_params']`` are read the same way: their pickled symbol table
is ignored with a :class:`~fricxr.FitWarning`.
"""

from __future__ import annotations

import json
import keyword
import math
import re
import warnings

import numpy as np
import xarray as xr

from . import _expressions, _json, schema
from .errors import FitWarning, FricxrTypeError, ReadError, SchemaError

#: attrs key of the plain-JSON parameter state (older archives hold lmfit's ``dumps`` text
#: under the same key; it is read safely, see :func:`parameters_from_json`)
PARAMS_ATTR = "lmfit_params"

#: functions allowed inside a constraint expression
SAFE_FUNCTIONS = frozenset(_expressions.FUNCTIONS)
#: parameter names: ASCII identifiers that are no Python keyword, no dunder, and not the name of an
#: allowed function or constant (which a constraint could not tell apart from the parameter)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,127}\Z")
_RESERVED_NAMES = frozenset(_expressions.FUNCTIONS) | frozenset(_expressions.CONSTANTS) | {
    "exec", "eval", "execfile", "print", "nonlocal"}


def _param_units(name, units):
    if units and name in units:
        return units[name]
    return schema.VARIABLES.get(name, ("1",))[0]


# --------------------------------------------------------------------------
# plain-data parameter state
# --------------------------------------------------------------------------

def _num(x, default=np.nan):
    """A float from a JSON number (or None -> default); anything else is rejected."""
    if x is None:
        return default
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ValueError(f"expected a number, got {type(x).__name__}")
    try:
        return float(x)
    except OverflowError:
        raise ValueError(f"the number {str(x)[:20]}... ({len(str(x))} digits) is beyond floating point") from None


def parameters_to_json(params) -> str:
    """Plain-JSON text of an ``lmfit.Parameters`` (no code, no pickles).

    Each parameter is a dict of ``name``, ``value``, ``vary``, ``expr``, ``min``,
    ``max``, ``brute_step``, ``stderr``, ``init_value`` and ``correl`` ({name: float}).
    """
    if not hasattr(params, "values") or not callable(params.values) or not all(
            hasattr(p, "name") and hasattr(p, "value") for p in params.values()):
        raise FricxrTypeError(f"parameters_to_json: expected lmfit Parameters, got {type(params).__name__}.")
    out = []
    for p in params.values():
        out.append({
            "name": str(p.name), "value": float(p.value), "vary": bool(p.vary),
            "expr": None if p.expr is None else str(p.expr),
            "min": float(p.min), "max": float(p.max),
            "brute_step": None if p.brute_step is None else float(p.brute_step),
            "stderr": None if p.stderr is None else float(p.stderr),
            "init_value": None if p.init_value is None else float(p.init_value),
            "correl": {str(k): float(v) for k, v in (p.correl or {}).items()},
        })
    return json.dumps({"format": "fricxr-parameters-1", "params": out})


def safe_expression(expr: str, names) -> bool:
    """True if ``expr`` is plain arithmetic of ``names``, numbers and :data:`SAFE_FUNCTIONS`.

    Checked on the syntax tree (:mod:`fricxr._expressions`), never evaluated by Python.
    """
    try:
        _expressions.parse(expr, names)
    except _expressions.ExpressionError:
        return False
    return True


def _states_from_text(text: str, what: str) -> list[dict]:
    """Parameter states (dicts) from fricxr's JSON or lmfit's ``dumps`` text; never unpickles."""
    try:
        doc = _json.loads(text)
    except _json.JSONDepthError as exc:
        raise ReadError(f"{what}: the stored fit parameters are damaged: {exc}.") from None
    except (TypeError, ValueError) as exc:
        raise ReadError(f"{what}: the stored fit parameters are not valid JSON ({exc}); the archive is damaged. "
                        "Refit, or read the values from the per-parameter variables.") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("params"), list):
        raise ReadError(f"{what}: the stored fit parameters have no 'params' list; the archive is damaged.")
    if "unique_symbols" in doc:  # lmfit's dumps(): the symbol table may hold dill pickles: never decoded
        symbols = doc["unique_symbols"]
        encoded = not isinstance(symbols, dict) or any(isinstance(v, dict) for v in symbols.values())
        if encoded:
            warnings.warn(f"{what}: the stored lmfit state holds pickled objects (dill-encoded functions); they "
                          "were ignored, only plain values, bounds, stderr and correlations were read.",
                          FitWarning, stacklevel=4)
    states = []
    for k, item in enumerate(doc["params"]):
        try:
            if isinstance(item, list) and len(item) >= 6:  # lmfit Parameter.__getstate__ order
                item = dict(zip(("name", "value", "vary", "expr", "min", "max", "brute_step", "stderr", "correl",
                                 "init_value"), item))
            states.append(_state(item))
        except (ValueError, TypeError, OverflowError) as exc:
            raise ReadError(f"{what}: fit parameter record {k} is malformed ({exc}); the archive is damaged. Refit, "
                            "or read the values from the per-parameter variables.") from None
    seen: set = set()
    repeated = sorted({s["name"] for s in states if s["name"] in seen or seen.add(s["name"])})
    if repeated:      # two records of one parameter: which of them is the fit's is unknowable
        raise ReadError(f"{what}: the stored fit parameters name {repeated[:5]} more than once; the archive is "
                        "damaged. Refit, or read the values from the per-parameter variables.")
    return states


def _state(st) -> dict:
    """One parameter record checked to plain data: an identifier name, numbers, a bool, a string expression.

    Raises ValueError or TypeError for anything else (the callers name the record).
    """
    if not isinstance(st, dict):
        raise ValueError("not a parameter record")
    name = st.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(f"name {str(name)[:40]!r} is not a parameter name (ASCII letters, digits and _, "
                         "at most 128 characters)")
    if keyword.iskeyword(name) or name in _RESERVED_NAMES or name.startswith("__"):
        raise ValueError(f"name {name!r} is reserved (a Python keyword or a function/constant of the "
                         "constraint expressions)")
    correl = st.get("correl") or {}
    if not isinstance(correl, dict):
        raise ValueError("correl is not a mapping")
    vary = st.get("vary", True)
    value = _num(st.get("value"))
    if math.isinf(value):
        raise ValueError(f"the value of {name!r} is infinite (or beyond floating point)")
    lo, hi = _num(st.get("min"), -np.inf), _num(st.get("max"), np.inf)
    if not lo < hi or math.isclose(lo, hi, rel_tol=1e-13, abs_tol=1e-13):  # lmfit's own test of equal bounds
        raise ValueError(f"the bounds [{lo}, {hi}] of {name!r} are empty or not numbers")
    if value < lo or value > hi:      # lmfit keeps every value within its bounds: this one was not written by a fit
        raise ValueError(f"the value {value!r} of {name!r} lies outside its bounds [{lo}, {hi}]")
    stderr = None if st.get("stderr") is None else _num(st.get("stderr"))
    if stderr is not None and (stderr < 0 or math.isinf(stderr)):
        raise ValueError(f"the standard error {stderr!r} of {name!r} is negative or infinite")
    correl = {str(a): _num(b) for a, b in correl.items()}
    bad = {a: c for a, c in correl.items() if not abs(c) <= 1.0 + 1e-12 and not math.isnan(c)}
    if bad:
        raise ValueError(f"the correlations {bad} of {name!r} exceed 1 in magnitude")
    return {
        "name": name, "value": value,
        "vary": bool(vary) if isinstance(vary, (bool, int, np.integer)) else True,
        "expr": st.get("expr") if isinstance(st.get("expr"), str) else None,
        "min": lo, "max": hi,
        "brute_step": None if st.get("brute_step") is None else _num(st.get("brute_step")),
        "stderr": stderr,
        "init_value": None if st.get("init_value") is None else _num(st.get("init_value")),
        "correl": correl,
    }


def parameters_from_json(text: str, *, what: str = "fit result"):
    """Rebuild ``lmfit.Parameters`` from :func:`parameters_to_json` text or lmfit ``dumps`` text.

    Only numbers and strings are read; lmfit's pickled symbol table is ignored (with a
    :class:`~fricxr.FitWarning`); an expression that is not plain arithmetic of the
    parameters is dropped (the parameter keeps its stored value, fixed) with a warning.
    """
    return _build(_states_from_text(text, what), what)


def _build(states, what):
    import lmfit

    params = lmfit.Parameters()
    names = [s["name"] for s in states]
    exprs = {}
    for s in states:
        # the value as stored: within its bounds (checked by _state), a NaN (not estimated) stays NaN, flagged
        params.add(s["name"], value=s["value"], vary=s["vary"], min=s["min"], max=s["max"], brute_step=s["brute_step"])
        if math.isnan(s["value"]):
            params[s["name"]].user_data = {"flag": "stored_value_nan"}
            warnings.warn(f"{what}: the stored value of {s['name']!r} is NaN (the fit did not estimate it); it stays "
                          f"NaN (Parameter.user_data['flag'] = 'stored_value_nan').", FitWarning, stacklevel=3)
        if s["expr"]:
            exprs[s["name"]] = s["expr"]
    usable = _checked_constraints(exprs, names, {s["name"]: s["value"] for s in states}, what)
    for name in set(exprs) - set(usable):
        params[name].vary = False
    for name in usable:
        try:
            params[name].expr = exprs[name]
        except Exception:  # noqa: BLE001 - lmfit/asteval raise several classes for bad expressions
            params[name].set(expr="")
            params[name].vary = False
            warnings.warn(f"{what}: the constraint {name} = {exprs[name]!r} could not be set up; kept as a fixed "
                          "value.", FitWarning, stacklevel=3)
    if usable:
        params.update_constraints()  # lmfit evaluates each constraint with the others' current values
    for s in states:
        p = params[s["name"]]
        p.stderr = s["stderr"]
        p.init_value = s["init_value"]
        p.correl = dict(s["correl"]) or None
    return params


def _checked_constraints(exprs, names, values, what) -> list:
    """The constraints to set, in dependency order, each evaluated once here under limits.

    One that is not plain arithmetic of the parameters is dropped (its parameter fixed
    at the stored value) with a :class:`~fricxr.FitWarning`; a constraint that uses
    itself, directly or in a loop, or that does not give a finite number for the stored
    values is a :class:`~fricxr.errors.ReadError` (:mod:`fricxr._expressions`).
    """
    trees = {}
    for name, expr in exprs.items():
        try:
            trees[name] = _expressions.parse(expr, names)
        except _expressions.ExpressionError as exc:
            warnings.warn(f"{what}: the constraint {name} = {str(expr)[:80]!r} is not plain arithmetic of the "
                          f"parameters ({exc}); it was ignored (the parameter keeps its stored value, fixed).",
                          FitWarning, stacklevel=4)
    try:
        ordered = _expressions.order(exprs, trees)
    except _expressions.ExpressionError as exc:
        raise ReadError(f"{what}: the stored constraints cannot be used ({exc}); the archive is damaged. Refit, or "
                        "read the values from the per-parameter variables.") from None
    values = dict(values)
    for name in ordered:
        try:
            values[name] = _expressions.evaluate(trees[name], values)
        except _expressions.ExpressionError as exc:
            raise ReadError(f"{what}: the stored constraint {name} = {exprs[name]!r} does not give a finite number "
                            f"({exc}); the archive is damaged. Refit, or read the values from the per-parameter "
                            "variables.") from None
    return ordered


# --------------------------------------------------------------------------
# Dataset layout
# --------------------------------------------------------------------------

def to_dataset(result, *, units: dict | None = None, names=None) -> xr.Dataset:
    """Turn an lmfit ``MinimizerResult`` or ``ModelResult`` into a Dataset.

    Parameters
    ----------
    result : lmfit.minimizer.MinimizerResult or lmfit.model.ModelResult
    units : dict, optional
        Unit string per parameter name (default: canonical unit or '1').
    names : sequence of str, optional
        Parameters to include (default: all, including fixed ones).
    """
    params = getattr(result, "params", None)
    if params is None or not hasattr(params, "keys"):
        raise FricxrTypeError(f"to_dataset: expected an lmfit MinimizerResult or ModelResult, got {type(result).__name__}.")
    names = list(names or params.keys())
    unknown = sorted(str(k) for k in (units or {}) if k not in params)
    if unknown:   # a misspelt key would leave its parameter labelled '1'
        raise SchemaError(f"to_dataset: units= has unknown key{'s' if len(unknown) > 1 else ''} {unknown}; the "
                          f"known keys are the parameters {list(params.keys())}.")
    data = {}
    for name in names:
        p = params[name]
        unit = _param_units(name, units)
        stderr = np.nan if p.stderr is None else float(p.stderr)
        attrs = {"units": unit, "vary": int(bool(p.vary)), "min": float(p.min), "max": float(p.max)}
        if p.expr:
            attrs["expr"] = str(p.expr)
        data[name] = xr.DataArray(float(p.value), attrs=attrs)
        data[f"{name}_stderr"] = xr.DataArray(stderr, attrs={"units": unit, "long_name": f"standard error of {name}"})
    corr = np.full((len(names), len(names)), np.nan)
    for i, a in enumerate(names):
        corr[i, i] = 1.0 if params[a].vary else np.nan
        for j, b in enumerate(names):
            c = (params[a].correl or {}).get(b)
            if c is not None:
                corr[i, j] = corr[j, i] = float(c)
    data["correlation"] = xr.DataArray(
        corr, dims=("parameter", "parameter_2"),
        coords={"parameter": names, "parameter_2": names},
        attrs={"units": "1", "long_name": "parameter correlation"},
    )
    attrs = {
        "fit_success": int(bool(getattr(result, "success", False))),
        "fit_message": str(getattr(result, "message", "")),
        "chisqr": float(getattr(result, "chisqr", np.nan)),
        "redchi": float(getattr(result, "redchi", np.nan)),
        "aic": float(getattr(result, "aic", np.nan)),
        "bic": float(getattr(result, "bic", np.nan)),
        "ndata": int(getattr(result, "ndata", 0)),
        "nvarys": int(getattr(result, "nvarys", 0)),
        "fit_method": str(getattr(result, "method", "")),
        PARAMS_ATTR: parameters_to_json(params),
    }
    return xr.Dataset(data, attrs=attrs)


def parameters(ds: xr.Dataset):
    """Rebuild lmfit ``Parameters`` (values, bounds, vary, expressions, stderr, correlations).

    Reads ``attrs['lmfit_params']`` (plain JSON; lmfit ``dumps`` text of older
    archives with its pickled parts ignored and a :class:`~fricxr.FitWarning`), else
    the per-parameter variables.  Never unpickles
    or evaluates anything from the file.
    """
    _names(ds)    # a fit-result Dataset
    _check_correlation(ds)
    if PARAMS_ATTR in ds.attrs:
        return parameters_from_json(ds.attrs[PARAMS_ATTR])
    states = []
    for name in _names(ds):
        try:       # the same checks as the JSON records: identifiers, numbers, a string expression
            attrs = ds[name].attrs if name in ds else {}
            states.append(_state({"name": name, "value": _scalar(ds, name), "vary": attrs.get("vary", 1),
                                  "expr": attrs.get("expr"), "min": _scalar_attr(attrs, "min", -np.inf),
                                  "max": _scalar_attr(attrs, "max", np.inf),
                                  "stderr": _scalar(ds, f"{name}_stderr") if f"{name}_stderr" in ds else None}))
        except (ValueError, TypeError, KeyError, OverflowError) as exc:
            raise ReadError(f"fit result: parameter {name!r} is malformed ({exc}); the archive is damaged.") from None
    return _build(states, "fit result")


def _check_correlation(ds) -> None:
    """A stored ``correlation`` matrix holds NaN or numbers in [-1, 1] (ReadError 'archive damaged' otherwise)."""
    if "correlation" not in ds:
        return
    values = np.asarray(ds["correlation"].values)
    if not np.issubdtype(values.dtype, np.number) or np.iscomplexobj(values):
        raise ReadError(f"fit result: 'correlation' holds {values.dtype} values; the archive is damaged.")
    finite = values[~np.isnan(values)]
    if np.any(np.abs(finite) > 1.0 + 1e-12):
        raise ReadError(f"fit result: 'correlation' has values beyond [-1, 1] ({finite[np.abs(finite) > 1][:3]}); "
                        "the archive is damaged. Refit, or ignore the correlations.")


def _scalar(ds, name) -> float:
    """A scalar variable as a float (ValueError when it is not one number)."""
    values = np.asarray(ds[name].values)
    if values.size != 1 or not np.issubdtype(values.dtype, np.number) or np.iscomplexobj(values):
        raise ValueError(f"{name!r} is not one real number (dims {ds[name].dims}, dtype {values.dtype})")
    return float(values.reshape(()))


def _scalar_attr(attrs, key, default) -> float:
    value = attrs.get(key, default)
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.reshape(())[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"attribute {key!r} = {value!r} is not a number")
    return float(value)


def _names(ds):
    if not isinstance(ds, xr.Dataset):
        raise FricxrTypeError(f"fit result: expected a fit-result Dataset (fricxr.fitresult.to_dataset), got "
                              f"{type(ds).__name__}.")
    if "correlation" not in ds or "parameter" not in ds["correlation"].coords:
        raise ReadError("fit result: no 'correlation' variable over 'parameter'; this is not a fricxr fit result.")
    return [str(n) for n in ds["correlation"]["parameter"].values]


def summary(ds: xr.Dataset) -> dict:
    """Plain dict {name: (value, stderr)} of a fit-result Dataset of one fit (no extra dims).

    Raises
    ------
    ReadError
        Not a fit result, or a damaged one (a parameter missing, not one number, a
        name that is not a parameter name), as :func:`parameters` does.

    Examples
    --------
    >>> import lmfit
    >>> p = lmfit.Parameters(); p.add("b", value=2.5); p["b"].stderr = 0.1
    >>> class Fit: params = p
    >>> summary(to_dataset(Fit()))
    {'b': (2.5, 0.1)}
    """
    out = {}
    names = _names(ds)
    _check_correlation(ds)
    for name in names:
        try:
            if name not in ds:
                raise ValueError("its variable is missing")
            attrs = ds[name].attrs
            stderr = _scalar(ds, f"{name}_stderr") if f"{name}_stderr" in ds else float("nan")
            value = _scalar(ds, name)
            _state({"name": name, "value": value, "stderr": None if math.isnan(stderr) else stderr,   # the same rules
                    "min": _scalar_attr(attrs, "min", -np.inf), "max": _scalar_attr(attrs, "max", np.inf)})
            out[name] = (value, stderr)
        except (ValueError, TypeError) as exc:
            raise ReadError(f"fit result: parameter {name!r} is malformed ({exc}); the archive is damaged, or holds "
                            "several fits (select one first, e.g. ds.sel(condition='dry')).") from None
    return out


def dumps_report(report: dict) -> str:
    """A JSON string for attrs (netCDF attrs cannot hold dicts)."""
    return json.dumps(report, sort_keys=True, default=str)


__all__ = ["to_dataset", "parameters", "summary", "dumps_report", "parameters_to_json", "parameters_from_json",
           "safe_expression", "PARAMS_ATTR"]
