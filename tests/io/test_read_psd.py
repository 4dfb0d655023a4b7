"""fricxr.io.read_psd: linear and log10 columns, units, dimension detection, errors."""

from __future__ import annotations

import numpy as np
import pytest

import fricxr
from fricxr.errors import DataQualityWarning, ReadError, UnitError

Q = np.array([1e3, 1e4, 1e5, 1e6])
C2 = 1e-18 * (Q / 1e3) ** -3.6


def write(tmp_path, text, name="psd.txt"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_linear_csv_with_units_in_header(tmp_path):
    rows = "\n".join(f"{q / 1e6:.6g}, {c * 1e24:.6g}" for q, c in zip(Q, C2))
    ds = fricxr.io.read_psd(write(tmp_path, f"# road\nq [1/um], C [um^4]\n{rows}\n"))
    assert ds.attrs["psd_dimension"] == 2 and ds.attrs["psd_dimension_source"] == "PSD unit"
    np.testing.assert_allclose(ds.wavenumber, Q, rtol=1e-5)
    np.testing.assert_allclose(ds.psd, C2, rtol=1e-5)
    assert ds.psd.attrs["units"] == "m^4" and ds.attrs["source_sha256"]


def test_log10_columns_detected_and_one_dimensional(tmp_path):
    c1 = 2e-12 * (Q / 1e3) ** -2.2
    rows = "\n".join(f"{np.log10(q):.8f}\t{np.log10(c):.8f}" for q, c in zip(Q[::-1], c1[::-1]))
    ds = fricxr.io.read_psd(write(tmp_path, f"log10(q/(1/m))\tlog10(C/m^3)\n{rows}\n"))
    assert ds.attrs["psd_dimension"] == 1 and ds.attrs["log10_columns"] == 1
    np.testing.assert_allclose(ds.wavenumber, Q, rtol=1e-7)          # sorted
    np.testing.assert_allclose(ds.psd, c1, rtol=1e-7)


def test_keywords_comments_and_words(tmp_path):
    rows = "\n".join(f"{q} {c}" for q, c in zip(Q / 1e3, C2 * 1e12))
    p = write(tmp_path, f"# psd_dimension: 2\n{rows}\n")
    ds = fricxr.io.read_psd(p, wavenumber_unit="1/mm", psd_unit="mm^4")
    np.testing.assert_allclose(ds.psd, C2, rtol=1e-12)
    p2 = write(tmp_path, f"# isotropic areal spectrum, SI\n{rows}\n", "b.txt")
    assert fricxr.io.read_psd(p2).attrs["units_assumed"] == "wavenumber in 1/m, psd in m^4"


def test_undecidable_dimension_and_bad_units(tmp_path):
    rows = "\n".join(f"{q}, {c}" for q, c in zip(Q, C2))
    p = write(tmp_path, f"q, C\n{rows}\n")
    with pytest.raises(ReadError, match="psd_dimension"):
        fricxr.io.read_psd(p)
    assert fricxr.io.read_psd(p, psd_dimension=1).psd.attrs["units"] == "m^3"
    with pytest.raises(UnitError, match="psd_dimension=1"):
        fricxr.io.read_psd(p, psd_dimension=1, psd_unit="m^4")
    with pytest.raises(ReadError, match="two numbers"):
        fricxr.io.read_psd(write(tmp_path, "1, 2\n3, x\n4, 5\n", "bad.txt"), psd_dimension=2)


def test_masks_bad_values(tmp_path):
    p = write(tmp_path, "q [1/m], C [m^4]\n1e3, 1e-18\n1e4, -1\n1e5, 1e-24\n1e6, 1e-27\n")
    with pytest.warns(DataQualityWarning, match="masked"):
        ds = fricxr.io.read_psd(p)
    assert np.isnan(ds.psd.values[1]) and np.isfinite(ds.psd.values[[0, 2, 3]]).all()


@pytest.mark.parametrize("text", ["# q (1/um)  C (um^4)\n1e-3  1e6\n1e-2  1e2\n1e-1  1e-2\n",
                                  "q;C\n1/um;um^4\n1e-3;1e6\n1e-2;1e2\n1e-1;1e-2\n"])
def test_units_in_a_comment_header_or_a_units_row(tmp_path, text):
    """Units written above the data as a '#' name line or as a units row are used (were taken as 1/m, m^4)."""
    ds = fricxr.io.read_psd(write(tmp_path, text, "um.txt"))
    np.testing.assert_allclose(ds.wavenumber.values, [1e3, 1e4, 1e5], rtol=1e-12)
    np.testing.assert_allclose(ds.psd.values, [1e-18, 1e-22, 1e-26], rtol=1e-12)
    assert ds.attrs["psd_dimension"] == 2 and ds.attrs["units_assumed"] == "none"


@pytest.mark.parametrize("header, dim, scale", [("q (1/m),log10 C (m^3)", 1, 1.0), ("q (1/m),lg C [m^4]", 2, 1.0),
                                                ("q (1/m),C (µm³)", 1, 1e-18), ("q (1/m),C (m⁴)", 2, 1.0)])
def test_psd_unit_after_a_log_name_or_with_superscripts_gives_the_dimension(tmp_path, header, dim, scale):
    # 'log10 C (m^3)' and 'C (µm³)' gave "cannot tell whether this is a profile or an areal PSD"
    log = "log" in header.split(",")[1] or "lg" in header.split(",")[1]
    rows = "".join(f"{q:g},{(-20 - i) if log else 10.0 ** (-20 - i)}\n" for i, q in enumerate((1e3, 1e4, 1e5)))
    ds = fricxr.io.read_psd(write(tmp_path, header + "\n" + rows))
    assert ds.attrs["psd_dimension"] == dim
    assert np.allclose(ds["psd"].values, np.array([1e-20, 1e-21, 1e-22]) * (1.0 if log else scale), rtol=1e-12)


@pytest.mark.parametrize("kwargs", [{"psd_dimension": 3}, {"psd_dimension": "1"}, {"psd_dimension": True},
                                    {"log": "yes"}])
def test_read_psd_arguments_are_checked(tmp_path, kwargs):
    from fricxr.errors import SchemaError

    with pytest.raises(SchemaError, match=f"{next(iter(kwargs))}="):
        fricxr.io.read_psd(write(tmp_path, "q (1/m),C (m^3)\n1,1\n2,0.5\n3,0.3\n"), **kwargs)
