"""Hypothesis fuzzing of header and unit parsing: random unit spellings from the unit table, written in the
name patterns people use, must give the conversion of the unit that was written."""

import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fricxr
from fricxr import units
from fricxr.io._columns import describe_column
from fricxr.io._encoding import decode_bytes

#: spellings of each dimension: the table's own and the ones files use for them
SPELLINGS = {
    "length": [u for u, (d, _, _) in units.TABLE.items() if d == "length"] + ["µm", "μm", "㎛", "micron", "Å"],
    "pressure": [u for u, (d, _, _) in units.TABLE.items() if d == "pressure"] + ["kpa", "MPA", "N/mm²"],
    "velocity": [u for u, (d, _, _) in units.TABLE.items() if d == "velocity"] + ["mm/sec", "km/hr", "µm/s"],
    "frequency": [u for u, (d, _, _) in units.TABLE.items() if d == "frequency"] + ["rad/s", "hz", "kHz"],
    "temperature": ["degC", "°C", "℃", "K", "degF", "°F", "deg C", "celsius"],
}
CANONICAL = {"length": "m", "pressure": "Pa", "velocity": "m/s", "frequency": "Hz", "temperature": "degC"}
NAMES = ["x", "Height", "Distance", "E'", "E''", "velocity", "v", "Profile", "temp", "f", "sigma"]
#: units a '_unit' suffix cannot carry (they would read names such as 'mu_s' or 'tan_h' as units)
NOT_SUFFIX = {"s", "h", "c", "C", "k", "K", "min", "in", "1", "-"}


def _patterns(unit):
    out = ["{n} ({u})", "{n} [{u}]", "{n}({u})", "{n} / {u}", "{n} in {u}", "log10({n}/{u})", "log10({n} ({u}))"]
    if " " not in unit and "_" not in unit and unit not in NOT_SUFFIX and units.normalise(unit) not in NOT_SUFFIX:
        out += ["{n}_{u}", "log10({n}_{u})"]
    return out


def _factor(unit, dim):
    a, b = units.convert(np.array([1.0, 2.0]), unit, CANONICAL[dim])
    return a, b


@st.composite
def named_units(draw):
    dim = draw(st.sampled_from(sorted(SPELLINGS)))
    unit = draw(st.sampled_from(SPELLINGS[dim]))
    pattern = draw(st.sampled_from(_patterns(unit)))
    name = draw(st.sampled_from(NAMES))
    return dim, unit, name, pattern.format(n=name, u=unit)


@settings(max_examples=300, deadline=None)
@given(named_units())
def test_unit_in_a_name_gives_the_conversion_of_the_written_unit(case):
    dim, unit, name, header = case
    d = describe_column(header)
    assert d.unit is not None, header
    np.testing.assert_allclose(_factor(d.unit, dim), _factor(unit, dim), rtol=1e-12)
    assert d.log == ("log10" if header.startswith("log10") else None)
    assert d.bare.strip().lower() == name.lower()


@st.composite
def profile_files(draw):
    xu = draw(st.sampled_from(SPELLINGS["length"]))
    hu = draw(st.sampled_from([u for u in SPELLINGS["length"] if u not in ("km", "in", "inch")]))
    style = draw(st.sampled_from(["name", "units_row", "bracket_row"]))
    sep = draw(st.sampled_from([",", "\t", ";"]))
    if style == "name":
        px, ph = draw(st.sampled_from(_patterns(xu)[:5])), draw(st.sampled_from(_patterns(hu)[:5]))
        head = f"{px.format(n='x', u=xu)}{sep}{ph.format(n='height', u=hu)}\n"
    elif style == "units_row":
        head = f"x{sep}height\n{xu}{sep}{hu}\n"
    else:
        head = f"x{sep}height\n[{xu}]{sep}[{hu}]\n"
    n = draw(st.integers(16, 24))
    x = np.arange(n) * draw(st.floats(0.1, 10.0))
    h = np.array(draw(st.lists(st.floats(-50, 50, allow_nan=False).map(lambda v: round(v, 4)), min_size=n,
                               max_size=n)))
    enc = draw(st.sampled_from(["utf-8", "utf-16-le", "latin-1", "cp949"]))
    return xu, hu, head, x, h, sep, enc


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(profile_files())
def test_profile_file_headers_give_si_values(case):
    xu, hu, head, x, h, sep, enc = case
    text = head + "".join(f"{a:.17g}{sep}{b:.17g}\n" for a, b in zip(x, h))
    try:
        raw = text.encode(enc)
    except UnicodeEncodeError:
        return                      # this spelling has no code in this encoding (e.g. ㎛ in Latin-1)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "p.txt"
        path.write_bytes(raw)
        ds = fricxr.io.read_profile(path)
    np.testing.assert_allclose(ds.x, units.convert(x, xu, "m"), rtol=1e-12)
    np.testing.assert_allclose(ds.height, units.convert(h, hu, "m"), rtol=1e-12, atol=1e-300)


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(["x (µm)", "T [°C]", "A (mm²)", "z (μm)", "E' (MPa)", "v [µm/s]", "T [℃]"]),
       st.sampled_from(["latin-1", "cp1252", "cp949", "euc_kr", "cp932", "utf-16-le", "utf-16-be", "utf-8"]),
       st.lists(st.sampled_from(["sample A", "Probe Nr. 3", "2024-05-01", "road R1", "±0.1"]), max_size=3))
def test_unit_marks_decode_as_written(header, encoding, preamble):
    text = "".join(f"# {p}\n" for p in preamble) + f"{header},y\n1,2\n3,4\n"
    try:
        raw = text.encode(encoding)
    except UnicodeEncodeError:
        return
    decoded, used = decode_bytes(raw, "f")
    assert decoded == text, (encoding, used)


@pytest.mark.parametrize("spelling", SPELLINGS["temperature"])
def test_dma_temperature_spellings_in_a_units_row(tmp_path, spelling):
    p = tmp_path / "d.csv"
    p.write_text(f"T,f,E',E''\n{spelling},Hz,MPa,MPa\n20,1,5,1\n20,2,6,1.1\n40,1,4,0.9\n40,2,4.5,1\n",
                 encoding="utf-8")
    ds = fricxr.io.read_dma(p)
    np.testing.assert_allclose(ds.temperature, np.sort(units.convert(np.array([20.0, 40.0]), spelling, "degC")))


@st.composite
def dma_files(draw):
    tu = draw(st.sampled_from(SPELLINGS["temperature"]))
    fu = draw(st.sampled_from(["Hz", "hz", "kHz", "rad/s", "1/s", "rpm"]))
    mu = draw(st.sampled_from(["Pa", "kPa", "MPa", "GPa", "psi", "N/mm²", "mpa"]))
    style = draw(st.sampled_from(["name", "units_row"]))
    sep = draw(st.sampled_from([",", "\t", ";"]))
    names = [draw(st.sampled_from(["T", "Temperature", "Temp"])), draw(st.sampled_from(["f", "Freq", "frequency"])),
             draw(st.sampled_from(["E'", "E' Storage Modulus", "storage"])),
             draw(st.sampled_from(["E''", 'E"', "E'' Loss Modulus", "loss"]))]
    log_f = draw(st.booleans())
    if log_f:
        names[1] = "log10 " + names[1]
    if style == "name":
        pats = [draw(st.sampled_from(_patterns(u)[:5])) for u in (tu, fu, mu, mu)]
        header = sep.join(p.format(n=n, u=u) for p, n, u in zip(pats, names, (tu, fu, mu, mu)))
    else:
        header = sep.join(names) + "\n" + sep.join((tu, fu, mu, mu))
    if sep == "," and draw(st.booleans()):            # CSV's way: the cell quoted, a quote inside doubled
        lines = header.split("\n")
        lines[0] = sep.join('"' + c.replace('"', '""') + '"' for c in lines[0].split(sep))
        header = "\n".join(lines)
    return tu, fu, mu, header, sep, log_f


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dma_files())
def test_dma_headers_give_si_values(case):
    tu, fu, mu, header, sep, log_f = case
    temps, freqs = (20.0, 40.0), (1.0, 2.0, 5.0)
    rows = [(t, f, 10.0 + t / 10 + f, 1.0 + f / 10) for t in temps for f in freqs]
    text = header + "\n" + "".join(sep.join(f"{v:.12g}" for v in (t, np.log10(f) if log_f else f, e1, e2)) + "\n"
                                   for t, f, e1, e2 in rows)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "d.txt"
        path.write_text(text, encoding="utf-8")
        ds = fricxr.io.read_dma(path, deformation="tensile")
    np.testing.assert_allclose(ds.temperature, np.sort(units.convert(np.array(temps), tu, "degC")), rtol=1e-12)
    np.testing.assert_allclose(ds.frequency, np.sort(units.convert(np.array(freqs), fu, "Hz")), rtol=1e-9)
    e1 = np.array([r[2] for r in rows]).reshape(2, 3)
    order = np.argsort(units.convert(np.array(temps), tu, "degC"))
    np.testing.assert_allclose(ds.storage_modulus, units.convert(e1, mu, "Pa")[order], rtol=1e-9)


@st.composite
def preambles(draw):
    t = draw(st.sampled_from([-10.0, 0.0, 20.0, 23.5, 40.0]))
    p_kpa = draw(st.sampled_from([5.0, 12.3, 50.0, 200.0]))
    t_text = draw(st.sampled_from(["{t:g} °C", "{t:g}°C", "{t:g} ℃", "{t:g} degC", "{k:g} K", "{f:g} °F"])).format(
        t=t, k=t + 273.15, f=t * 9 / 5 + 32)
    p_text = draw(st.sampled_from(["{p:g} kPa", "{m:g} MPa", "{pa:g} Pa", "{b:g} bar"])).format(
        p=p_kpa, m=p_kpa / 1e3, pa=p_kpa * 1e3, b=p_kpa / 100)
    comma = draw(st.booleans())
    if comma:
        t_text, p_text = (x.replace(".", ",") for x in (t_text, p_text))
    parts = [draw(st.sampled_from(["T: ", "temperature = ", "", "at "])) + t_text,
             draw(st.sampled_from(["p = ", "pressure: ", "", "nominal pressure "])) + p_text]
    if draw(st.booleans()):
        parts.reverse()
    sep = draw(st.sampled_from([", ", "; ", " | ", "\n"]))
    extra = draw(st.sampled_from(["", "dry friction, replica R1, ", "compound S4K, "]))
    return t, p_kpa * 1e3, (extra + sep.join(parts)).split("\n")


@settings(max_examples=200, deadline=None)
@given(preambles())
def test_preamble_conditions_any_order_unit_and_decimal_mark(case):
    from fricxr.io._conditions import preamble_conditions

    t, p, lines = case
    found = preamble_conditions({}, lines)
    assert found["temperature"] == pytest.approx(t, abs=1e-6), lines
    assert found["pressure"] == pytest.approx(p, rel=1e-9), lines
