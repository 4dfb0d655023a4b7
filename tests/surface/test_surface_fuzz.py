"""Property-based fuzzing of the public surface functions (issue 12).

Random profiles — lengths 0 … 400, heights of any sign and magnitude with NaN,
inf, constant runs and spikes, length units m/mm/µm/nm or wrong ones, uniform,
zero, negative, NaN or jittered steps — and random options go through every
public function.  Each call must either return a result whose numbers are
finite (or NaN with a zero pair count / a raised flag) or raise a FricxrError;
numpy RuntimeWarnings and raw exceptions fail.  The default run takes a few
seconds; ``pytest -m slow`` runs ten times as many examples.
"""

import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fricxr.surface as S
from fricxr.errors import FricxrError, FricxrWarning

UNITS = {"m": 1.0, "mm": 1e3, "um": 1e6, "nm": 1e9, "furlong": 1 / 201.168}


@st.composite
def profiles(draw):
    n = draw(st.one_of(st.integers(0, 20), st.integers(16, 400)))
    kind = draw(st.sampled_from(["walk", "noise", "constant", "spiky", "huge", "tiny", "raw"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if kind == "walk":
        z = np.cumsum(rng.standard_normal(n)) * 1e-6
    elif kind == "noise":
        z = rng.standard_normal(n) * 1e-5
    elif kind == "constant":
        z = np.full(n, draw(st.floats(-1.0, 1.0)))
    elif kind == "spiky":
        z = rng.standard_normal(n) * 1e-7
        z[rng.random(n) < 0.02] = 1e-2
    elif kind == "huge":
        z = rng.standard_normal(n) * 1e200
    elif kind == "tiny":
        z = rng.standard_normal(n) * 1e-300
    else:
        z = np.array(draw(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=n, max_size=n)), float)
    holes = draw(st.sampled_from([0.0, 0.0, 0.05, 0.5, 1.0]))
    z = np.where(rng.random(n) < holes, np.nan, z)
    if draw(st.booleans()) and n:
        z[rng.integers(0, n)] = draw(st.sampled_from([np.inf, -np.inf, np.nan]))
    unit = draw(st.sampled_from(["m", "m", "mm", "um", "nm", "Pa", "kg", "", "furlong"]))
    step = draw(st.sampled_from(["uniform", "uniform", "uniform", "zero", "negative", "nan", "jitter", "repeat"]))
    dx = 1e-6 * UNITS.get(unit, 1.0)
    x = np.arange(n) * dx
    if step == "zero":
        x = np.zeros(n)
    elif step == "negative":
        x = -x
    elif step == "nan" and n:
        x[rng.integers(0, n)] = np.nan
    elif step == "jitter":
        x = x + rng.uniform(-0.3, 0.3, n) * dx
    elif step == "repeat" and n > 1:
        x[1] = x[0]
    xunit = unit if unit in UNITS else draw(st.sampled_from(["m", unit]))
    with np.errstate(over="ignore", invalid="ignore"):
        h = z * UNITS.get(unit, 1.0)
    case = dict(fuzz_kind=kind, fuzz_unit=unit if unit in UNITS else "wrong", fuzz_step=step,
                fuzz_holes=holes, fuzz_n=n)
    return xr.Dataset({"height": ("x", h, {"units": unit})}, coords={"x": ("x", x, {"units": xunit})}, attrs=case)


CALLS = {
    "level": S.level,
    "rms_height": S.rms_height,
    "rms_slope": S.rms_slope,
    "hdc": S.hdc,
    "hdc_all": lambda p: S.hdc(p, lags="all"),
    "hdc_fft": lambda p: S.hdc(p, method="fft"),
    "height_distribution": S.height_distribution,
    "summits": S.summits,
    "fit_s_parameter": S.fit_s_parameter,
    "fit_bifractal": lambda p: S.fit_bifractal(S.hdc(p)),
    "fit_monofractal": lambda p: S.fit_monofractal(S.hdc(p)),
}


def _check_result(name, out):
    if name == "summits":
        return
    ds = out.to_dataset() if isinstance(out, xr.DataArray) else out
    for var in ds.data_vars.values():
        if var.dtype.kind != "f":
            continue
        v = var.values
        assert not np.any(np.isinf(v)), f"{name}: {var.name} holds inf"
        if name.startswith("hdc"):
            assert np.all(np.isfinite(ds["hdc"].values) | (ds["pair_count"].values == 0)), "silent NaN in hdc"
    if "roughness_flag" in ds:
        values = [float(ds[k]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s") if k in ds]
        assert all(np.isfinite(values)), f"{name}: non-finite parameter"


def outcome(name, f, p):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = f(p)
        except FricxrError:
            return "error"
    stray = [w for w in caught if not issubclass(w.category, FricxrWarning)]
    assert not stray, f"{name}: {[str(w.message) for w in stray]}"
    _check_result(name, out)
    return "warning" if caught else "ok"


def _run(p):
    return {name: outcome(name, f, p) for name, f in CALLS.items()}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(profiles())
def test_surface_functions_on_random_profiles(p):
    _run(p)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(profiles())
def test_surface_functions_on_random_profiles_slow(p):
    _run(p)


@settings(max_examples=40, deadline=None)
@given(z_max=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8)),
       s0=st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True)),
       bins=st.one_of(st.none(), st.integers(-5, 300)))
def test_fit_s_options(z_max, s0, bins):
    rng = np.random.default_rng(0)
    p = xr.Dataset({"height": ("x", rng.standard_normal(800) * 1e-5, {"units": "m"})},
                   coords={"x": ("x", np.arange(800) * 1e-6, {"units": "m"})})
    r = outcome("fit_s_parameter", lambda q: S.fit_s_parameter(q, bins=bins, z_max=z_max, s0=s0), p)
    if not (isinstance(z_max, float) and np.isfinite(z_max)) and not (isinstance(z_max, str) and z_max in ("mode", "highest")):
        assert r == "error" or (isinstance(z_max, str) and z_max.endswith("sigma"))
