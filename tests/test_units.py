"""The conversion table of fricxr.units against hand-computed factors (property tests)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fricxr import units
from fricxr.errors import UnitError

PI = math.pi

#: (unit, canonical, value of 1 unit in canonical), computed by hand
HAND = [
    # rotation rates: a frequency counts cycles per second
    ("cycles/min", "Hz", 1 / 60), ("cycle/min", "Hz", 1 / 60), ("turn/s", "Hz", 1.0), ("turns/s", "Hz", 1.0),
    ("rev/min", "Hz", 1 / 60), ("rpm", "Hz", 1 / 60), ("r/min", "Hz", 1 / 60), ("U/min", "Hz", 1 / 60),
    ("rev/s", "Hz", 1.0), ("rps", "Hz", 1.0), ("rad/s", "Hz", 1 / (2 * PI)),
    ("rad/min", "Hz", 1 / (120 * PI)), ("deg/s", "Hz", 1 / 360), ("°/s", "Hz", 1 / 360),
    ("deg/min", "Hz", 1 / 21600), ("rad s^-1", "Hz", 1 / (2 * PI)), ("rad·s⁻¹", "Hz", 1 / (2 * PI)),
    ("cycles/s", "Hz", 1.0), ("Hz", "Hz", 1.0), ("kHz", "Hz", 1000.0), ("mHz", "Hz", 0.001),
    ("MHz", "Hz", 1e6), ("1/s", "Hz", 1.0), ("1/min", "Hz", 1 / 60),
    # pressure and moduli
    ("kPa", "Pa", 1e3), ("MPa", "Pa", 1e6), ("GPa", "Pa", 1e9), ("mPa", "Pa", 1e-3), ("bar", "Pa", 1e5),
    ("psi", "Pa", 0.45359237 * 9.80665 / 0.0254 ** 2), ("N/mm^2", "Pa", 1e6), ("N/mm²", "Pa", 1e6),
    # lengths
    ("mm", "m", 1e-3), ("µm", "m", 1e-6), ("μm", "m", 1e-6), ("um", "m", 1e-6), ("micron", "m", 1e-6),
    ("nm", "m", 1e-9), ("cm", "m", 1e-2), ("Å", "m", 1e-10), ("in", "m", 0.0254),
    # times
    ("ms", "s", 1e-3), ("µs", "s", 1e-6), ("us", "s", 1e-6), ("min", "s", 60.0), ("h", "s", 3600.0),
    # velocities
    ("mm/s", "m/s", 1e-3), ("µm/s", "m/s", 1e-6), ("km/h", "m/s", 1000 / 3600), ("mm/min", "m/s", 1e-3 / 60),
    ("m/min", "m/s", 1 / 60), ("mph", "m/s", 1609.344 / 3600),
    # wavenumbers, fractions
    ("1/mm", "1/m", 1e3), ("1/um", "1/m", 1e6), ("%", "1", 0.01), ("-", "1", 1.0),
]

#: (unit, a, b): T[degC] = a * value + b
TEMPERATURES = [("degC", 1.0, 0.0), ("°C", 1.0, 0.0), ("C", 1.0, 0.0), ("K", 1.0, -273.15),
                ("degF", 5 / 9, -160 / 9), ("°F", 5 / 9, -160 / 9)]

finite = st.floats(min_value=-1e12, max_value=1e12, allow_nan=False, allow_infinity=False)


@pytest.mark.parametrize("unit, canon, factor", HAND)
def test_table_factor(unit, canon, factor):
    assert float(units.convert(1.0, unit, canon)) == pytest.approx(factor, rel=1e-14)


@settings(max_examples=30, deadline=None)
@given(value=finite, case=st.sampled_from(HAND))
def test_linear_units_scale_and_invert(value, case):
    unit, canon, factor = case
    got = float(units.to_canonical(value, unit, canon))
    assert got == pytest.approx(value * factor, rel=1e-13, abs=1e-300)
    back = float(units.convert(got, canon, unit))
    assert back == pytest.approx(value, rel=1e-12, abs=1e-300)


@settings(max_examples=30, deadline=None)
@given(value=st.floats(min_value=-400, max_value=5000, allow_nan=False), case=st.sampled_from(TEMPERATURES),
       other=st.sampled_from(TEMPERATURES))
def test_temperatures_affine(value, case, other):
    unit, a, b = case
    celsius = a * value + b
    assert float(units.convert(value, unit, "degC")) == pytest.approx(celsius, rel=1e-13, abs=1e-10)
    o_unit, oa, ob = other
    assert float(units.convert(value, unit, o_unit)) == pytest.approx((celsius - ob) / oa, rel=1e-12, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(a=st.sampled_from([h for h in HAND if h[1] == "Hz"]), b=st.sampled_from([h for h in HAND if h[1] == "Hz"]),
       value=finite)
def test_rotation_units_convert_between_each_other(a, b, value):
    got = float(units.convert(value, a[0], b[0]))
    assert got == pytest.approx(value * a[2] / b[2], rel=1e-12, abs=1e-300)


def test_no_spurious_two_pi():
    """The bug of issue 12: cycles/min, turn/s and deg/s were off by 2π."""
    assert units.convert(60.0, "cycles/min", "Hz") == pytest.approx(1.0, rel=1e-15)
    assert units.convert(1.0, "turn/s", "Hz") == pytest.approx(1.0, rel=1e-15)
    assert units.convert(360.0, "deg/s", "Hz") == pytest.approx(1.0, rel=1e-15)
    assert units.convert(2 * PI, "rad/s", "rpm") == pytest.approx(60.0, rel=1e-15)
    assert units.convert(1.0, "Hz", "rad/s") == pytest.approx(2 * PI, rel=1e-15)


def test_pint_fallback_and_mixed():
    assert units.convert(1.0, "ft", "m") == pytest.approx(0.3048, rel=1e-14)
    assert units.convert(1.0, "rpm", "1/h") == pytest.approx(60.0, rel=1e-12)
    assert units.convert(1.0, "lbf/in^2", "kPa") == pytest.approx(6.894757293168361, rel=1e-12)


@pytest.mark.parametrize("src, dst", [("m", "Pa"), ("rad/s", "m"), ("degC", "Hz"), ("mm/s", "mm")])
def test_dimension_mismatch(src, dst):
    with pytest.raises(UnitError, match="cannot convert|not convertible"):
        units.convert(1.0, src, dst)
    with pytest.raises(UnitError, match="not convertible"):
        units.check_convertible(src, dst)


@pytest.mark.parametrize("bad", ["¥ìm", "Â°C", "furlongs per fortnight^x", "blorp/s"])
def test_unknown_units(bad):
    with pytest.raises(UnitError, match="unknown unit"):
        units.to_canonical(1.0, bad, "m")


def test_arrays_not_modified():
    a = np.array([1.0, 2.0])
    out = units.convert(a, "cycles/min", "Hz")
    np.testing.assert_allclose(out, [1 / 60, 2 / 60], rtol=1e-15)
    assert a.tolist() == [1.0, 2.0]


@pytest.mark.parametrize("typed, plain, factor", [("µm³", "um^3", 1e-18), ("m⁴", "m^4", 1.0), ("mm⁻¹", "mm^-1", 1e3),
                                                  ("m⁻²", "m^-2", 1.0), ("N/mm²", "N/mm^2", 1e6)])
def test_superscript_exponents(typed, plain, factor):
    # only ² and ⁻¹ were translated: 'µm³' or 'm⁴' in a PSD header was an unknown unit
    assert units.normalise(typed) == plain
    canonical = {"um^3": "m^3", "m^4": "m^4", "mm^-1": "1/m", "m^-2": "1/m^2", "N/mm^2": "Pa"}[plain]
    assert float(units.to_canonical(1.0, typed, canonical)) == pytest.approx(factor, rel=1e-12)
