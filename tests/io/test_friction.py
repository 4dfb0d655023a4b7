"""read_friction: velocity/mu CSV with optional case columns."""

import numpy as np
import pytest

import fricxr
from fricxr import ReadError, SchemaError, UnitError
from fricxr.io import read_friction


def _csv(tmp_path, text, name="mu.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_velocity_mu_units_row(tmp_path):
    p = _csv(tmp_path, "velocity,mu\nmm/s,1\n0.01,0.9\n0.1,1.0\n1,1.2\n10,1.1\n")
    ds = read_friction(p)
    fricxr.validate(ds, "friction")
    np.testing.assert_allclose(ds.velocity, [1e-5, 1e-4, 1e-3, 1e-2])
    np.testing.assert_allclose(ds.mu, [0.9, 1.0, 1.2, 1.1])
    assert ds.velocity.attrs["units"] == "m/s" and ds.mu.dims == ("velocity",)


def test_units_argument_and_missing(tmp_path):
    p = _csv(tmp_path, "velocity,mu\n0.01,0.9\n0.1,1.0\n")
    with pytest.raises(UnitError, match=r"mu.csv.*velocity.*units="):
        read_friction(p)
    ds = read_friction(p, units={"velocity": "mm/s"})
    assert float(ds.velocity[0]) == pytest.approx(1e-5)
    assert float(read_friction(_csv(tmp_path, "velocity (mm/s),mu\n1,0.5\n", "b.csv")).velocity[0]) == 1e-3


def test_case_columns(tmp_path):
    rows = ["velocity,mu,filler,sample,substrate,condition", "mm/s,,phr,,,"]
    for f, s in ((0, "S0K"), (40, "S4K")):
        for sub in ("granite", "asphalt"):
            for c in ("wet", "Dry"):
                for v in (0.01, 1.0, 30.0):
                    rows.append(f"{v},{0.5 + f / 100 + (c == 'Dry') * 0.5 + v / 100},{f},{s},{sub},{c}")
    ds = read_friction(_csv(tmp_path, "\n".join(rows)))
    assert ds.mu.dims == ("filler", "substrate", "condition", "velocity")
    assert ds.sizes == {"filler": 2, "substrate": 2, "condition": 2, "velocity": 3}
    assert list(ds.sample.values) == ["S0K", "S4K"] and ds.sample.dims == ("filler",)
    assert list(ds.condition.values) == ["dry", "wet"]
    assert float(ds.mu.sel(filler=40, substrate="granite", condition="dry", velocity=0.03)) == pytest.approx(1.7)
    assert ds.filler.attrs["units"] == "phr"


def test_missing_case_is_nan(tmp_path):
    text = "velocity,mu,substrate\nm/s,1,\n0.001,0.8,granite\n0.01,0.9,granite\n0.001,0.7,asphalt\n"
    ds = read_friction(_csv(tmp_path, text))
    assert np.isnan(ds.mu.sel(substrate="asphalt", velocity=0.01))


def test_repeats(tmp_path):
    p = _csv(tmp_path, "velocity,mu\nm/s,1\n0.001,0.8\n0.001,1.0\n0.01,0.9\n")
    with pytest.raises(SchemaError, match=r"appears 2 times.*aggregate='mean'"):
        read_friction(p)
    ds = read_friction(p, aggregate="mean")
    assert float(ds.mu[0]) == pytest.approx(0.9) and int(ds.n_repeats[0]) == 2


def test_bad_velocity_and_missing_column(tmp_path):
    with pytest.raises(ReadError, match=r"row\(s\) \[2\].*positive"):
        read_friction(_csv(tmp_path, "velocity,mu\nm/s,1\n0.001,0.8\n-0.01,0.9\n"))
    with pytest.raises(ReadError, match="no 'mu' column"):
        read_friction(_csv(tmp_path, "velocity,force\nm/s,N\n0.001,0.8\n"))
