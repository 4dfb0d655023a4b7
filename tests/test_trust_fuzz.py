"""Fuzz suite of issue 21 (labelled-input disagreement, units on every argument, output bounds).

Each example must end in one of three honest outcomes: the correct result (checked against an independent
conversion or the SI call), a warning with a flag, or a FricxrError.  A silent wrong result or a raw exception
fails the test.  ``OUTCOMES`` counts them per category (printed by ``python tests/test_trust_fuzz.py``).
"""

from __future__ import annotations

import collections
import warnings

import numpy as np
import pytest

import fricxr
import xarray as xr
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from fricxr import schema
from fricxr import units as U
from fricxr.errors import FricxrError, FricxrWarning, SchemaError
from fricxr.friction.material.inputs import as_parameter

OUTCOMES: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)

#: quantity -> (canonical unit, other units of the same dimension)
UNITS = {
    "velocity": ("m/s", ["mm/s", "um/s", "km/h", "m/min", "mph"]),
    "pressure": ("Pa", ["kPa", "MPa", "bar", "psi", "hPa"]),
    "temperature": ("degC", ["K", "degF"]),
}
WRONG = {"velocity": "kPa", "pressure": "mm/s", "temperature": "m"}
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def outcome(category, kind):
    OUTCOMES[category][kind] += 1


# ------------------------------------------------------------------------------------ labelled inputs

unit_choice = st.sampled_from([None, "canonical", "other", "wrong"])


@st.composite
def own_coordinate_arrays(draw):
    name = draw(st.sampled_from(sorted(UNITS)))
    canon, others = UNITS[name]
    n = draw(st.integers(1, 5))
    base = draw(st.lists(st.floats(1.0, 500.0), min_size=n, max_size=n, unique=True))
    values = np.sort(np.asarray(base))
    other = draw(st.sampled_from(others))

    def unit(choice):
        return {None: None, "canonical": canon, "other": other, "wrong": WRONG[name]}[choice]

    du, cu = unit(draw(unit_choice)), unit(draw(unit_choice))
    shift = draw(st.sampled_from([0.0, 0.0, 1e-3, 1.0]))   # the coordinate differs from the data by this
    coord = values + shift
    da = xr.DataArray(values, dims=name, name=name, attrs={} if du is None else {"units": du},
                      coords={name: (name, coord, {} if cu is None else {"units": cu})})
    return name, canon, da, du, cu, values, coord


@FAST
@given(own_coordinate_arrays())
def test_fuzz_labelled_input_disagreement(case):
    name, canon, da, du, cu, values, coord = case
    before = da.copy(deep=True)
    try:
        out = as_parameter(name, da, dim=name, check=False)
    except FricxrError as exc:
        units_clash = du is not None and cu is not None and not U.same_unit(du, cu)
        wrong = WRONG[name] in (du, cu)
        differ = not np.allclose(values, coord, rtol=1e-9, atol=0)
        assert units_clash or wrong or differ, f"refused a consistent input: {exc}"
        if isinstance(exc, SchemaError) and differ and not units_clash:
            assert "differ from its own coordinate" in str(exc) and name in str(exc)
        outcome("labelled-input disagreement", "FricxrError")
        return
    finally:
        xr.testing.assert_identical(da, before)   # the input is never modified
    unit = du if du is not None else cu
    expected = values if unit is None else U.convert(values, unit, canon)
    assert np.allclose(values, coord, rtol=1e-9, atol=0), "data and coordinate differ but were accepted"
    np.testing.assert_allclose(out.values, expected, rtol=1e-12)
    np.testing.assert_allclose(out[name].values, out.values, rtol=0)   # labelled with what is computed
    assert out.attrs["units"] == canon and out[name].attrs["units"] == canon
    outcome("labelled-input disagreement", "correct result")


bad_arrays = st.sampled_from([
    np.array(["2020-01-01", "2020-01-02"], dtype="datetime64[ns]"), np.array([1, 2], dtype="timedelta64[ms]"),
    np.array(["1", "2"]), np.array([1 + 2j, 3j]), np.array([1.0, None], dtype=object), np.array([b"a", b"b"]),
])


@FAST
@given(bad_arrays, st.sampled_from(sorted(UNITS)), st.booleans())
def test_fuzz_non_numeric_inputs_are_refused(values, name, labelled):
    value = xr.DataArray(values, dims=name) if labelled else values
    with pytest.raises(FricxrError):
        as_parameter(name, value, dim=name)
    ds = xr.Dataset({"mu": ("velocity", np.ones(values.size))},
                    coords={"velocity": ("velocity", values, {"units": "m/s"})})
    with pytest.raises(FricxrError):
        schema.conform(ds, "friction")
    outcome("non-numeric arrays", "FricxrError")


# ------------------------------------------------------------------------------------ units on arguments

PARAMETERS = {  # check_parameter name -> (canonical, units of that dimension)
    "reference_temperature": ("degC", ["K", "degF", "degC"]),
    "pressure": ("Pa", ["kPa", "MPa", "bar", "psi"]),
    "velocity": ("m/s", ["mm/s", "km/h", "um/s"]),
    "wavenumber": ("1/m", ["1/mm", "1/um", "1/nm"]),
    "lag": ("m", ["mm", "um", "nm", "in"]),
    "xi_par": ("m", ["mm", "um", "cm"]),
    "tau0": ("Pa", ["kPa", "MPa", "GPa"]),
    "relaxation_time": ("s", ["ms", "us", "min", "h"]),
}


@FAST
@given(st.sampled_from(sorted(PARAMETERS)), st.floats(1e-3, 1e4), st.data(),
       st.sampled_from(["string", "dataarray", "wrong", "junk"]))
def test_fuzz_units_on_every_argument(name, number, data, form):
    canon, units = PARAMETERS[name]
    unit = data.draw(st.sampled_from(units))
    value = {"string": f"{number!r} {unit}", "dataarray": xr.DataArray(number, attrs={"units": unit}),
             "wrong": f"{number!r} {'kg' if canon != 'kg' else 'm'}", "junk": f"{unit} {number!r}"}[form]
    try:
        got = schema.check_parameter(name, value, scalar=True)
    except FricxrError:
        expected_si = float(U.convert(number, unit, canon))
        low = schema.PHYSICAL_RANGES[name][0]
        assert form in ("wrong", "junk") or expected_si <= low, f"{name}={value!r} refused"
        outcome("units on arguments", "FricxrError")
        return
    assert form in ("string", "dataarray"), f"{name}={value!r} accepted"
    assert got == pytest.approx(float(U.convert(number, unit, canon)), rel=1e-12)
    outcome("units on arguments", "correct result")


# ------------------------------------------------------------------------------------ output bounds

@pytest.fixture(scope="module")
def persson_inputs():
    from fricxr.datasets import load
    from fricxr.dma.synthetic import synthetic_compound
    from fricxr.surface import bifractal_psd

    return synthetic_compound(300.0, 0.45), bifractal_psd(load("busse2010_surfaces").sel(substrate="granite"),
                                                          np.logspace(2, 6, 41))


@SLOW
@given(st.integers(0, 12))
def test_fuzz_persson_mu_bound(persson_inputs, decades):
    """A PSD too large by 10^k (a unit slip, a log column read as linear): mu flagged and warned beyond the bound."""
    from fricxr.friction import persson, PERSSON_FLAGS

    material, psd = persson_inputs
    big = psd.assign(psd=psd["psd"] * 10.0 ** decades)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = persson(material, big, [1e-3, 1e-1], 0.3e6, temperature=20.0)
    mu = res["mu_visc"].values
    flagged = PERSSON_FLAGS.any(res["persson_flags"].values, "mu_above_bound")
    np.testing.assert_array_equal(flagged, ~(mu <= 10.0))
    if flagged.any():
        assert any("mu_above_bound" in str(w.message) for w in caught)
        outcome("output bounds (persson)", "warning + flag")
    else:
        outcome("output bounds (persson)", "correct result")


@SLOW
@given(st.sampled_from([0.5, 3.0, 7.0, 70.0, 299.0, 400.0, 758.0, 3e7]), st.sampled_from([None, 5.0, 2e4, 2e8]))
@example(7.0, None)
@example(7.0, 2e4)
def test_fuzz_simulate_parameter_plausibility(b, tau0):
    from fricxr.datasets import load
    from fricxr.dma.synthetic import synthetic_compound
    from fricxr.friction import simulate
    from fricxr.friction.dik.model import FLAGS

    kw = {} if tau0 is None else dict(tau0=tau0, vc=1e-3, n=0.3)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = simulate(synthetic_compound(450.0, 0.6, 1.2e6), load("busse2010_surfaces").sel(substrate="granite"),
                      [1e-3], 12.3e3, b=b, temperature=20.0, **kw)
    implausible = not (1 <= b <= 300) or (tau0 is not None and not (10 <= tau0 <= 1e8))
    flagged = bool(FLAGS.any(ds["flags"].values, "parameter_implausible").any())
    assert flagged == implausible
    above = bool(FLAGS.any(ds["flags"].values, "mu_above_bound").any())
    assert above == bool((~(ds["mu"] <= 10)).any())
    if flagged or above:
        assert any(isinstance(w.message, FricxrWarning) for w in caught)
        outcome("output bounds (simulate)", "warning + flag")
    else:
        outcome("output bounds (simulate)", "correct result")


@SLOW
@given(st.sampled_from([1.0, 1.0, 100.0, 1e-3]), st.booleans())
def test_fuzz_fit_bounds(scale, dry_only):
    """mu in percent (x100) or per mille: the fit is flagged (implausible b or mu beyond the bound), never clean."""
    from fricxr.friction import fitting as F

    v = np.logspace(-6, 0, 25)
    mu1, ac = 0.1 * (v / 1e-3) ** 0.15, 2e-3 * (v / 1e-3) ** -0.1
    dry = F.friction_model(v, mu1, ac, 7.0, 15e3, 2e-3, 400.0, 0.3, 12.3e3)[0]
    mu = np.stack([7.0 * mu1, dry]) * scale
    meas = fricxr.constructors.friction_dataset(v, mu, dims=("condition", "velocity"), coords={"condition": ["wet", "dry"]})
    if dry_only:
        meas = meas.sel(condition=["dry"])
    basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)}, coords={"velocity": v})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = F.fit(meas, pressure=12.3e3, basis=basis, modulus_ratio=400.0, n=0.3)
    flags = out["fit_flag"].values
    if scale == 1.0:
        assert np.all(flags == 0) and float(out["b"]) == pytest.approx(7.0, rel=1e-6)
        outcome("output bounds (fit)", "correct result")
        return
    assert np.all(flags != 0), f"fit of mu x {scale} reported clean: {out['fit_message'].values}"
    assert any(isinstance(w.message, FricxrWarning) for w in caught)
    outcome("output bounds (fit)", "warning + flag")


if __name__ == "__main__":  # run the suite and print the outcome table
    import sys

    code = pytest.main([__file__, "-q", "-p", "no:cacheprovider"])
    OUTCOMES = next(m.OUTCOMES for m in list(sys.modules.values())
                    if getattr(m, "__file__", None) == __file__ and m.__name__ != "__main__")
    print("| category | correct result | warning + flag | FricxrError |\n|---|---|---|---|")
    for cat, c in OUTCOMES.items():
        print(f"| {cat} | {c['correct result']} | {c['warning + flag']} | {c['FricxrError']} |")
    sys.exit(code)
