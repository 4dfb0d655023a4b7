"""Property and fuzz tests of simulate (issue 12): random physical parameter sets end without exception and
with every NaN, A_c/A0 > 1 or mu > 10 flagged; junk inputs end in a FricxrError, never a raw exception."""

import collections
import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fricxr import schema
from fricxr.dma.synthetic import synthetic_compound
from fricxr.errors import FricxrError
from fricxr.friction import simulate
from fricxr.friction.dik.model import FLAGS

#: category -> Counter(outcome); filled by the tests (read by the report script)
TALLY = collections.defaultdict(collections.Counter)

MATERIALS = {}


def _material(kind):
    if kind not in MATERIALS:
        MATERIALS[kind] = {"soft": lambda: synthetic_compound(30.0, 0.3, 2e5),
                           "medium": lambda: synthetic_compound(450.0, 0.6, 1.2e6),
                           "stiff": lambda: synthetic_compound(3000.0, 0.9, 2e7)}[kind]()
    return MATERIALS[kind]


def _log(lo, hi):
    return st.floats(lo, hi).map(lambda x: 10.0 ** x)


PHYSICAL = st.fixed_dictionaries({
    "material": st.sampled_from(["soft", "medium", "stiff"]),
    "D1": st.floats(2.0, 2.99), "D2": st.floats(2.01, 2.99),
    "xi_par": _log(-6, -1), "l2_frac": _log(-3, -0.01), "perp_frac": _log(-4, 0.5), "s": st.floats(1.0, 2.0),
    "velocity": st.lists(_log(-9, 2), min_size=1, max_size=4, unique=True),
    "pressure": _log(0, 7), "b": st.floats(0.1, 100.0),
    "adhesion": st.booleans(), "tau0": _log(2, 7), "vc": _log(-8, 1), "n": st.floats(0.01, 0.5),
    "temperature": st.one_of(st.none(), st.floats(-50.0, 100.0)),
    "penetration": st.sampled_from(["nominal", "conditional", "summit"]),
    "s_exponents": st.sampled_from([(1.5, 1.5), (-1.5, 1.5)]),
    "z_max": st.one_of(st.just("mode"), st.floats(-3.0, 3.0)),
    "heights": st.one_of(st.none(), st.sampled_from(["gaussian", "skewed"])),
})


def _heights(kind, sigma):
    rng = np.random.default_rng(11)
    if kind == "gaussian":
        return rng.standard_normal(600) * sigma
    return (rng.exponential(1.0, 600) - 1.0) * sigma


def _surface(p):
    xi_par = p["xi_par"]
    return schema.annotate(xr.Dataset({"D1": p["D1"], "D2": p["D2"], "xi_par": xi_par,
                                       "lambda2": xi_par * p["l2_frac"], "xi_perp": xi_par * p["perp_frac"],
                                       "s": p["s"]}))


def _run(p):
    kw = dict(b=p["b"], temperature=p["temperature"], penetration=p["penetration"], s_exponents=p["s_exponents"],
              z_max=p["z_max"])
    if p["heights"] is not None:
        kw["heights"] = _heights(p["heights"], p["xi_par"] * p["perp_frac"] / np.sqrt(2.0))
    if p["adhesion"]:
        kw.update(tau0=p["tau0"], vc=p["vc"], n=p["n"], modulus_ratio=100.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return simulate(_material(p["material"]), _surface(p), np.sort(p["velocity"]), p["pressure"], **kw)


def check_physical(p):
    """The properties of one physical parameter set; returns the outcome recorded in TALLY."""
    ds = _run(p)  # no exception
    flags = ds.flags.values
    for name, var in ds.data_vars.items():
        if var.dtype.kind == "f":
            bad = ~np.isfinite(var.values)
            assert not np.any(bad & ~FLAGS.any(flags, "non_finite_output", "parameter_missing")), name
    area, mu = ds.contact_area_ratio.values, ds.mu.values
    assert np.all(area >= 0)
    assert np.all((area <= 1) | FLAGS.any(flags, "contact_area_above_one"))
    assert np.all((mu <= 10) | FLAGS.any(flags, "mu_above_bound"))
    assert np.all(mu >= 0)
    names = sorted({n for f in np.unique(flags) for n in FLAGS.names_of(f)} - {"lambda_min_below_resolution"})
    return "clean" if not names else "flagged: " + ", ".join(names)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(PHYSICAL)
def test_random_physical_parameter_sets_never_fail_and_flag_every_unphysical_output(p):
    TALLY["physical parameter sets"][check_physical(p)] += 1


@pytest.mark.slow
@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(PHYSICAL)
def test_random_physical_parameter_sets_slow(p):
    TALLY["physical parameter sets (slow)"][check_physical(p)] += 1


# --------------------------------------------------------------------------
# junk
# --------------------------------------------------------------------------

JUNK_VALUES = [np.nan, np.inf, -np.inf, -1.0, 0.0, 1e300, -1e-300, "x", None, [], [np.nan], {"a": 1}, 1 + 2j,
               np.array([[1.0, 2.0]]), xr.Dataset(), xr.DataArray(["a"], dims="q"),
               xr.DataArray(1.0, attrs={"units": "furlong"}), xr.DataArray([1.0, np.nan], dims="q")]
SCALAR_ARGS = ["velocity", "pressure", "b", "tau0", "vc", "modulus_ratio", "n", "temperature"]
OPTION_ARGS = {"scan_per_decade": 20, "hysteresis_per_decade": 64, "table_per_decade": 128, "lambda_floor": 1e-9,
               "resolution": 1e-6, "z_max": "mode", "s_exponents": (1.5, 1.5), "penetration": "nominal",
               "engine": "numba", "closure": "chapter", "wlf": (3.85, 91.2), "modulus_ratio_source": "tsweep"}
DESCRIPTOR_KEYS = ["D1", "D2", "xi_perp", "xi_par", "lambda2", "s"]
MATERIAL_KEYS = ["relaxation_strength", "equilibrium_modulus"]


def _base_call():
    surf = schema.annotate(xr.Dataset(dict(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93e-6,
                                           s=1.25)))
    kw = dict(velocity=np.array([1e-4, 1e-2]), pressure=12.3e3, b=7.0, tau0=2e4, vc=1e-3, modulus_ratio=100.0,
              n=0.3, temperature=20.0)
    return _material("medium"), surf, kw


def _junk_case(draw_kind, key, value):
    mat, surf, kw = _base_call()
    if draw_kind == "argument":
        kw[key] = value
    elif draw_kind == "option":
        kw[key] = value
    elif draw_kind == "descriptor":
        if value is None:
            surf = surf.drop_vars(key)
        else:
            try:
                surf = surf.assign({key: value if isinstance(value, xr.DataArray) else xr.DataArray(value)})
            except Exception:  # the junk cannot even be put into a Dataset: not a simulate input
                return None
    elif draw_kind == "material":
        mat = mat.copy()
        try:
            if value is None:
                mat = mat.drop_vars(key)
            elif isinstance(value, (float, int)):
                mat[key] = mat[key].copy(data=np.full(mat[key].shape, value))
            else:
                mat = mat.assign({key: value if isinstance(value, xr.DataArray) else xr.DataArray(value)})
        except Exception:
            return None
    elif draw_kind == "object":
        if key == "material":
            mat = value
        elif key == "surface":
            surf = value
        elif key == "heights":
            kw["heights"] = value
        else:
            kw["shifts"] = value
    return mat, surf, kw


def check_junk(kind, key, value):
    case = _junk_case(kind, key, value)
    if case is None:
        return "not constructible"
    mat, surf, kw = case
    velocity, pressure = kw.pop("velocity"), kw.pop("pressure")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = simulate(mat, surf, velocity, pressure, **kw)
    except FricxrError as exc:
        assert str(exc)  # a message
        return type(exc).__name__
    # accepted: then the output obeys the same properties as for physical inputs
    flags = ds.flags.values
    for name, var in ds.data_vars.items():
        if var.dtype.kind == "f":
            assert not np.any(~np.isfinite(var.values) & ~FLAGS.any(flags, "non_finite_output",
                                                                     "parameter_missing")), name
    return "accepted (valid value)"


JUNK = st.one_of(
    st.tuples(st.just("argument"), st.sampled_from(SCALAR_ARGS), st.sampled_from(JUNK_VALUES)),
    st.tuples(st.just("option"), st.sampled_from(list(OPTION_ARGS)),
              st.sampled_from(JUNK_VALUES + [0, -5, 2.5, "elastic", (1.0,), (np.nan, 1.0)])),
    st.tuples(st.just("descriptor"), st.sampled_from(DESCRIPTOR_KEYS),
              st.sampled_from([np.nan, np.inf, -1.0, 0.0, 2.0, 3.0, 3.5, None, "x", 1e300])),
    st.tuples(st.just("material"), st.sampled_from(MATERIAL_KEYS),
              st.sampled_from([np.nan, np.inf, -1.0, 0.0, None, "x"])),
    st.tuples(st.just("object"), st.sampled_from(["material", "surface", "heights", "shifts"]),
              st.sampled_from([None, 1.0, "x", [1, 2, 3], xr.Dataset(), xr.DataArray([1.0, 2.0], dims="x"),
                               np.full(20, np.nan), {"a": 1}, xr.Dataset({"height": ("x", np.zeros(20))})])),
)


def _category(kind, key):
    return {"argument": f"junk argument ({key})", "option": "junk option", "descriptor": "junk descriptor",
            "material": "junk material variable", "object": f"junk object ({key})"}[kind]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(JUNK)
def test_junk_inputs_raise_fricxr_errors(case):
    kind, key, value = case
    if kind == "object" and key in ("heights", "shifts") and value is None:
        value = "x"  # None is the valid default
    TALLY[_category(kind, key)][check_junk(kind, key, value)] += 1


@pytest.mark.slow
@settings(max_examples=800, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(JUNK)
def test_junk_inputs_slow(case):
    kind, key, value = case
    if kind == "object" and key in ("heights", "shifts") and value is None:
        value = "x"
    TALLY[_category(kind, key)][check_junk(kind, key, value)] += 1
