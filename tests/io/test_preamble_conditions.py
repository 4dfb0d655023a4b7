"""Test temperature and nominal pressure from a friction file's preamble (fricxr.io._conditions)."""

import pytest

import fricxr
from fricxr.io._conditions import preamble_conditions


@pytest.mark.parametrize("meta, temperature, pressure", [
    ({"dry_friction": "20 °C, replica road R1, 12.3 kPa"}, 20.0, 12.3e3),
    ({"temperature": "-10 degC", "p": "0.25 MPa"}, -10.0, 0.25e6),
    ({"preamble": "measured at 293.15 K (20 °C), 2 bar"}, 20.0, 2e5),
    ({"test": "68 °F", "load": "1 N/mm²"}, 20.0, 1e6),
    ({"conditions": "25℃; 30 psi"}, 25.0, 30 * 6894.757293168),
])
def test_stated_once_is_taken_in_canonical_units(meta, temperature, pressure):
    found = preamble_conditions(meta)
    assert found["temperature"] == pytest.approx(temperature, abs=1e-9)
    assert found["pressure"] == pytest.approx(pressure, rel=1e-9)


def test_compound_names_loads_and_other_units_are_not_conditions():
    found = preamble_conditions({"compound": "S4K (40 phr silica)", "load": "50 N", "thickness": "2 mm",
                                 "header": "E' (MPa)", "run": "T1", "range": "20-40 °C, 10–20 kPa"})
    assert found == {}


def test_different_values_are_ambiguous_and_taken_for_neither():
    found = preamble_conditions({"preamble": "run 1 at 20 °C and 10 kPa, run 2 at 40 °C and 10 kPa"})
    assert "temperature" not in found and found["temperature_ambiguous"] == [20.0, 40.0]
    assert found["pressure"] == 10e3


def test_read_friction_gives_scalar_coordinates_fit_can_use(tmp_path):
    path = tmp_path / "mu.txt"
    path.write_text("# dry, 40 °C, 50 kPa\nvelocity mu\nmm/s 1\n0.1 0.8\n1 0.9\n10 1.0\n")
    ds = fricxr.io.read_friction(path)
    assert float(ds["temperature"]) == 40.0 and ds["temperature"].attrs["units"] == "degC"
    assert float(ds["pressure"]) == 50e3 and ds["pressure"].attrs["units"] == "Pa"
    assert "from the preamble" in ds.attrs["reader_notes"]
    plain = tmp_path / "plain.txt"
    plain.write_text("velocity mu\nmm/s 1\n0.1 0.8\n1 0.9\n10 1.0\n")
    assert {"temperature", "pressure"}.isdisjoint(fricxr.io.read_friction(plain).coords)


@pytest.mark.parametrize("minus", ["\u2212", "\u2010", "\uff0d"])
def test_a_typographic_minus_is_a_minus(minus):
    # '−20 °C' (U+2212, as word processors write it) was read as +20 °C
    found = preamble_conditions({"preamble": f"dry, {minus}20 °C, 12.3 kPa"})
    assert found["temperature"] == -20.0 and found["pressure"] == 12.3e3


@pytest.mark.parametrize("text, pressure", [("1.23 N/cm²", 12.3e3), ("1.23 N/cm2", 12.3e3), ("12300 N/m²", 12.3e3),
                                            ("123 hPa", 12.3e3), ("0.0123 N/mm^2", 12.3e3)])
def test_force_per_area_spellings_are_pressures(text, pressure):
    assert preamble_conditions({"pressure": text})["pressure"] == pytest.approx(pressure, rel=1e-12)


def test_a_bare_c_after_a_number_is_reported_not_ignored():
    found = preamble_conditions({"preamble": "dry, 20 C"})
    assert "temperature" not in found and found["not_understood"]
