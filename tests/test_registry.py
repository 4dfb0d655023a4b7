"""One property-based test per registry entry (issue 26, item 7): every input quantity of fricxr.registry.ENTRIES
checked by the one rule (fricxr.rules.check) for each unit spelling, each wrong type, each bound and each order.

The default run draws a few examples per entry; ``-m slow`` runs the deeper sweep.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fricxr import registry, rules
from fricxr.errors import FricxrError, SchemaError

FAST = settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
DEEP = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

#: canonical unit -> spellings of other units of the same kind and the factor to the canonical unit
SPELLINGS = {
    "m": [("mm", 1e-3), ("um", 1e-6), ("µm", 1e-6), ("μm", 1e-6), ("nm", 1e-9), ("cm", 1e-2)],
    "Pa": [("kPa", 1e3), ("MPa", 1e6), ("bar", 1e5), ("GPa", 1e9)],
    "m/s": [("mm/s", 1e-3), ("km/h", 1 / 3.6), ("um/s", 1e-6)],
    "1/m": [("1/mm", 1e3), ("1/um", 1e6)],
    "s": [("ms", 1e-3), ("min", 60.0), ("us", 1e-6)],
    "kg/m^3": [("g/cm^3", 1e3), ("g/cm³", 1e3), ("kg/m³", 1.0)],
    "J/(kg K)": [("kJ/(kg K)", 1e3), ("J/(g K)", 1e3)],
    "W/(m K)": [("mW/(m K)", 1e-3), ("W/(m*K)", 1.0)],
    "K": [("K", 1.0), ("kelvin", 1.0)],
}
WRONG_TYPES = [True, False, np.bool_(True), "abc", "1,5", [1.0, 2.0], {"a": 1}, object()]

NUMBERS = sorted(n for n, e in registry.ENTRIES.items() if "number" in e.types)
INTEGERS = sorted(n for n, e in registry.ENTRIES.items() if "integer" in e.types)
BOOLS = sorted(n for n, e in registry.ENTRIES.items() if "bool" in e.types)
CHOICES = sorted(n for n, e in registry.ENTRIES.items() if "choice" in e.types)
PAIRS = sorted(n for n, e in registry.ENTRIES.items() if "pair" in e.types)
MAPPINGS = sorted(n for n, e in registry.ENTRIES.items() if "mapping" in e.types)


def _inside(e, u):
    """A value strictly inside the entry's range, from u in (0, 1)."""
    lo = e.low if math.isfinite(e.low) else -1e6
    hi = e.high if math.isfinite(e.high) else (lo + 1e6 if math.isfinite(e.low) else 1e6)
    if e.low == 0.0 and not math.isfinite(e.high):
        return 10 ** (-6 + 12 * u)      # positive quantities over many decades
    return lo + (hi - lo) * (0.05 + 0.9 * u)


def test_every_entry_is_typed_and_every_number_has_a_unit():
    assert set(registry.ENTRIES) >= set(registry.PHYSICAL_RANGES)
    for name, e in registry.ENTRIES.items():
        assert e.types and set(e.types) <= set(registry.TYPES), name
        assert e.low <= e.high, name
        if "pair" in e.types:
            assert len(e.items) == 2 and all(i in registry.ENTRIES for i in e.items), name
        if "mapping" in e.types:
            assert e.keys in ("PHYSICAL_RANGES", "VARIABLES"), name


@pytest.mark.parametrize("name", NUMBERS)
@FAST
@given(u=st.floats(0.0, 1.0))
def test_number_entries_take_numbers_and_unit_spellings(name, u):
    e = registry.ENTRIES[name]
    value = _inside(e, u)
    assert rules.check(name, value, what="t") == pytest.approx(value, rel=1e-12, abs=1e-300)
    assert rules.check(name, np.float32(value) if abs(value) < 1e30 else value, what="t") == pytest.approx(value,
                                                                                                          rel=1e-6)
    assert rules.check(name, xr.DataArray(value, attrs={"units": e.unit}), what="t") == pytest.approx(value, rel=1e-12)
    for spelling, factor in SPELLINGS.get(e.unit, []):
        given_value = value / factor
        assert rules.check(name, f"{given_value!r} {spelling}", what="t") == pytest.approx(value, rel=1e-9), spelling
        labelled = xr.DataArray(given_value, attrs={"units": spelling})
        assert rules.check(name, labelled, what="t") == pytest.approx(value, rel=1e-9), spelling


@pytest.mark.parametrize("name", NUMBERS)
def test_number_entries_refuse_wrong_types_bounds_and_units(name):
    e = registry.ENTRIES[name]
    for bad in WRONG_TYPES + [float("nan"), float("inf"), -float("inf"), np.array([1.0, 2.0])]:
        with pytest.raises(FricxrError):
            rules.check(name, bad, what="t")
    if "none" not in e.types:
        with pytest.raises(FricxrError, match="None is not allowed"):
            rules.check(name, None, what="t")
    else:
        assert rules.check(name, None, what="t") is None
    for edge, inclusive, outside in ((e.low, e.low_inclusive, -1.0), (e.high, e.high_inclusive, 1.0)):
        if not math.isfinite(edge):
            continue
        if inclusive:
            assert rules.check(name, edge, what="t") == edge
        else:
            with pytest.raises(FricxrError, match="outside"):
                rules.check(name, edge, what="t")
        beyond = edge + outside * max(1.0, abs(edge)) * 1e-3
        with pytest.raises(FricxrError, match="outside"):
            rules.check(name, beyond, what="t")
    wrong_unit = "s" if e.unit != "s" else "m"
    with pytest.raises(FricxrError):
        rules.check(name, f"1 {wrong_unit}", what="t")


@pytest.mark.parametrize("name", INTEGERS)
@FAST
@given(u=st.floats(0.0, 1.0))
def test_integer_entries(name, u):
    e = registry.ENTRIES[name]
    n = int(round(e.low + (e.high - e.low) * u))
    assert rules.check(name, n, what="t") == n and isinstance(rules.check(name, np.int64(n), what="t"), int)
    for bad in (n + 0.5, True, False, str(n), None, float("nan")):
        with pytest.raises(FricxrError):
            rules.check(name, bad, what="t")
    for beyond in (e.low - 1, e.high + 1):
        with pytest.raises(FricxrError, match="whole number|outside"):
            rules.check(name, int(beyond), what="t")


@pytest.mark.parametrize("name", BOOLS)
def test_bool_entries_take_real_bools_only(name):
    assert rules.check(name, True, what="t") is True and rules.check(name, np.bool_(False), what="t") is False
    for bad in ("False", "True", "no", 0, 1, 0.0, None, [True]):
        with pytest.raises(FricxrError, match="True or False"):
            rules.check(name, bad, what="t")


@pytest.mark.parametrize("name", CHOICES)
@FAST
@given(word=st.text(min_size=0, max_size=8))
def test_choice_entries(name, word):
    e = registry.ENTRIES[name]
    for choice in e.choices:
        assert rules.check(name, choice, what="t") == choice
    if word in e.choices:
        return
    try:
        number = float(word)
    except ValueError:
        number = None
    if "number" in e.types and number is not None and math.isfinite(number) and e.low <= number <= e.high:
        assert rules.check(name, word, what="t") == pytest.approx(number)   # '.0', '1e3': numbers as text
        return
    with pytest.raises(FricxrError) as info:   # neither: the message lists every choice ('.' found by hypothesis)
        rules.check(name, word, what="t")
    assert all(repr(c) in str(info.value) for c in e.choices)


@pytest.mark.parametrize("name", PAIRS)
@FAST
@given(u=st.floats(0.0, 1.0), v=st.floats(0.0, 1.0))
def test_pair_entries(name, u, v):
    e = registry.ENTRIES[name]
    a, b = (_inside(registry.ENTRIES[i], x) for i, x in zip(e.items, (u, v)))
    assert rules.check(name, (a, b), what="t") == pytest.approx((a, b))
    assert rules.check(name, [a, b], what="t") == pytest.approx((a, b))
    assert rules.check(name, np.array([a, b]), what="t") == pytest.approx((a, b))
    # 0-d arrays and DataArrays have __len__ but raise TypeError from it; ragged and nested sequences
    # have no shape (the slow simulate fuzz found the 0-d DataArray as a raw TypeError)
    zero_d = (np.array(a), xr.DataArray(a, attrs={"units": "furlong"}), [a, [b, a]], [[a, b], [b, a]])
    for bad in ("15", "1,5", (a,), (a, b, a), a, {"a": a, "b": b}, (True, b), *zero_d):
        with pytest.raises(FricxrError):
            rules.check(name, bad, what="t")
    first = registry.ENTRIES[e.items[0]]
    if math.isfinite(first.low) and not first.low_inclusive:
        with pytest.raises(FricxrError, match="outside"):
            rules.check(name, (first.low - 1.0, b), what="t")


@pytest.mark.parametrize("name", MAPPINGS)
def test_mapping_entries_refuse_unknown_keys_listing_the_known(name):
    e = registry.ENTRIES[name]
    table = rules.known_keys(e.keys)
    key = sorted(table)[0]
    assert rules.check(name, {key: (0, 1)}, what="t") == {key: (0, 1)}
    with pytest.raises(FricxrError, match="known keys") as info:
        rules.check(name, {"not_a_key": 1}, what="t")
    assert key in str(info.value)
    with pytest.raises(FricxrError):
        rules.check(name, "n=0,1", what="t")


@pytest.mark.parametrize("dim", registry.ORDERED)
@FAST
@given(perm=st.permutations(list(range(6))))
def test_ordered_coordinates_are_sorted_with_their_data(dim, perm):
    values = np.array([1.0, 2.0, 4.0, 8.0, 16.0, 32.0])[list(perm)]
    da = xr.DataArray(values * 10.0, dims=dim, coords={dim: values}, name="y")
    out = rules.sorted_along(da, dim, name="y", what="t")
    assert np.all(np.diff(out[dim].values) > 0)
    np.testing.assert_array_equal(out.values, out[dim].values * 10.0)   # the data moved with their coordinate
    dup = xr.DataArray([1.0, 2.0, 3.0], dims=dim, coords={dim: [1.0, 2.0, 1.0]})
    with pytest.raises(SchemaError, match="duplicated"):
        rules.sorted_along(dup, dim, name="y", what="t")


def test_alignment_names_both_inputs_and_reorders_labels():
    a = xr.DataArray([1.0, 2.0], dims="substrate", coords={"substrate": ["granite", "asphalt"]})
    b = xr.DataArray([20.0, 10.0], dims="substrate", coords={"substrate": ["asphalt", "granite"]})
    out = rules.align_labels(a, b, "substrate", names=("surface", "psd"), what="t")
    assert out.substrate.values.tolist() == ["granite", "asphalt"] and out.values.tolist() == [10.0, 20.0]
    c = xr.DataArray([1.0], dims="substrate", coords={"substrate": ["granite"]})
    with pytest.raises(SchemaError, match="surface.*psd"):
        rules.align_labels(c, b, "substrate", names=("surface", "psd"), what="t")


@pytest.mark.parametrize("key", sorted(registry.QUANTITY_ATTRS))
def test_quantity_attrs_read_strings(key):
    unit, finite = registry.QUANTITY_ATTRS[key]
    assert rules.attr_quantity({key: 2.0}, key, unit, what="t") == 2.0
    assert rules.attr_quantity({key: f"2 {unit}" if unit != "1" else "2"}, key, unit, what="t") == pytest.approx(2.0)
    for bad in ("two", True, "2 furlong", [1.0, 2.0]):
        with pytest.raises(SchemaError, match=key):
            rules.attr_quantity({key: bad}, key, unit, what="t")


@pytest.mark.slow
@pytest.mark.parametrize("name", NUMBERS)
@DEEP
@given(u=st.floats(0.0, 1.0), spelling=st.integers(0, 5))
def test_number_entries_deep(name, u, spelling):
    e = registry.ENTRIES[name]
    value = _inside(e, u)
    options = SPELLINGS.get(e.unit, [])
    if options:
        unit, factor = options[spelling % len(options)]
        assert rules.check(name, f"{value / factor!r} {unit}", what="t") == pytest.approx(value, rel=1e-9)
    assert rules.check(name, value, what="t") == pytest.approx(value, rel=1e-12, abs=1e-300)
