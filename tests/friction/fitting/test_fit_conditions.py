"""fit over the conditions labs measure (issue 11): pressures, temperatures, DMA constants from the material."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr

from fricxr import constructors, schema
from fricxr.errors import DataQualityWarning
from fricxr.friction import fitting as F

V = np.logspace(-6, 0, 20)
B, TAU0, VC, R, N = 7.0, 15e3, 2e-3, 400.0, 0.3


def basis_at(pressure, v=V):
    """Stand-in basis: mu_hys(b=1) and A_c/A0 depend on the pressure (A_c ~ p^0.8)."""
    p = np.atleast_1d(np.asarray(pressure, dtype=float))[:, None]
    mu1 = 0.1 * (v / 1e-3) ** 0.15 * (p / 12.3e3) ** 0.1
    ac = 2e-3 * (v / 1e-3) ** -0.1 * (p / 12.3e3) ** 0.8
    return mu1, ac


def test_wet_at_one_pressure_dry_at_another():
    pw, pd = 5e3, 30e3
    (m1w, acw), (m1d, acd) = basis_at(pw), basis_at(pd)
    wet = B * m1w[0]
    dry = F.friction_model(V, m1d[0], acd[0], B, TAU0, VC, R, N, pd)[0]
    cond = {"condition": ["wet", "dry"]}
    meas = constructors.friction_dataset(V, np.stack([wet, dry]), dims=("condition", "velocity"), coords=cond)
    basis = xr.Dataset({"mu_hys": (("condition", "velocity"), np.stack([m1w[0], m1d[0]])),
                        "contact_area_ratio": (("condition", "velocity"), np.stack([acw[0], acd[0]]))},
                       coords={"velocity": V, **cond})
    pressure = xr.DataArray([pw, pd], dims="condition", coords=cond)
    for joint in (False, True):
        out = F.fit(meas, pressure=pressure, basis=basis, modulus_ratio=R, n=N, joint=joint)
        assert int(out["fit_flag"].max()) == 0, out["fit_message"].values
        assert float(out["b"]) == pytest.approx(B, rel=1e-9)
        assert float(out["tau0"]) == pytest.approx(TAU0, rel=1e-9)
        assert float(out["vc"]) == pytest.approx(VC, rel=1e-9)
        np.testing.assert_allclose(out["pressure"].values, [pw, pd])
        np.testing.assert_allclose(out["mu_simulated"].sel(condition="dry"), dry, rtol=1e-9)
    # one pressure for both would be wrong: the dry fit then misses the truth
    wrong = F.fit(meas, pressure=pw, basis=basis, modulus_ratio=R, n=N)
    assert float(wrong["tau0"]) == pytest.approx(TAU0 * pw / pd, rel=1e-9)


def test_several_pressures_fitted_together():
    ps = np.array([5e3, 12.3e3, 30e3])
    mu1, ac = basis_at(ps)
    wet = B * mu1
    dry = np.stack([F.friction_model(V, mu1[i], ac[i], B, TAU0, VC, R, N, p)[0] for i, p in enumerate(ps)])
    rng = np.random.default_rng(2)
    mu = np.stack([wet, dry]) * (1 + 0.03 * rng.standard_normal((2,) + wet.shape))
    meas = constructors.friction_dataset(V, mu, dims=("condition", "pressure", "velocity"),
                           coords={"condition": ["wet", "dry"], "pressure": ps})
    basis = xr.Dataset({"mu_hys": (("pressure", "velocity"), mu1), "contact_area_ratio": (("pressure", "velocity"), ac)},
                       coords={"velocity": V, "pressure": ps})
    out = F.fit(meas, basis=basis, modulus_ratio=R, n=N, band=0.95)  # pressure from the coordinate
    assert out["b"].dims == () and out["mu_simulated"].dims == ("condition", "pressure", "velocity")
    assert int(out["ndata"].sel(condition="dry")) == 3 * V.size
    assert float(out["b"]) == pytest.approx(B, rel=0.02)
    assert float(out["tau0"]) == pytest.approx(TAU0, rel=0.05)
    assert 1 / 1.2 < float(out["vc"]) / VC < 1.2
    assert out["pressure"].attrs["units"] == "Pa"
    assert np.all(out["mu_lower"] < out["mu_upper"])
    # three pressures pin the parameters better than one
    one = F.fit(meas.isel(pressure=[1]), basis=basis.isel(pressure=[1]), modulus_ratio=R, n=N)
    assert float(out["tau0_stderr"]) < float(one["tau0_stderr"])


def test_temperature_dim_is_a_case_dim():
    temps = [0.0, 20.0, 40.0]
    vcs = np.array([2e-4, 2e-3, 2e-2])  # v_c moves with a_T
    mu1, ac = basis_at(12.3e3)
    mu1, ac = mu1[0], ac[0]
    dry = np.stack([F.friction_model(V, mu1, ac, B, TAU0, vc, R, N, 12.3e3)[0] for vc in vcs])
    meas = constructors.friction_dataset(V, np.stack([np.broadcast_to(B * mu1, dry.shape), dry]),
                           dims=("condition", "temperature", "velocity"),
                           coords={"condition": ["wet", "dry"], "temperature": temps})
    basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)}, coords={"velocity": V})
    out = F.fit(meas, pressure=12.3e3, basis=basis, modulus_ratio=R, n=N)
    assert out["vc"].dims == ("temperature",)
    np.testing.assert_allclose(out["vc"], vcs, rtol=1e-9)
    assert out["temperature"].attrs["units"] == "degC"


def test_dma_constants_from_the_material_with_their_source():
    mu1, ac = basis_at(12.3e3)
    mu1, ac = mu1[0], ac[0]
    filler = [40.0, 80.0]
    Rs, ns = np.array([475.2, 291.7]), np.array([0.283, 0.39])
    dry = np.stack([F.friction_model(V, mu1, ac, B, TAU0, VC, r, nn, 12.3e3)[0] for r, nn in zip(Rs, ns)])
    meas = constructors.friction_dataset(V, dry[None], dims=("condition", "filler", "velocity"),
                           coords={"condition": ["dry"], "filler": filler})
    basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)}, coords={"velocity": V})
    material = xr.Dataset({"modulus_ratio": ("filler", Rs, {"units": "1", "source": "modulus_ratio(master curve)"}),
                           "n": ("filler", ns, {"units": "1", "source": "Eq. 17 of spectrum_slope"})},
                          coords={"filler": filler})
    with pytest.warns(DataQualityWarning, match="same mu_hys"):  # one stand-in basis for both fillers
        out = F.fit(meas, material, pressure=12.3e3, basis=basis, b=B)
    assert out.attrs["basis_shared_over"] == "filler"
    np.testing.assert_allclose(out["tau0"], TAU0, rtol=1e-9)
    assert out.attrs["modulus_ratio_source"] == "material" and out.attrs["n_source"] == "material"
    assert out.attrs["modulus_ratio_source_detail"] == "modulus_ratio(master curve)"
    assert out.attrs["n_source_detail"] == "Eq. 17 of spectrum_slope"
    # a material variable over sample is taken along the measurement's sample coordinate
    by_sample = material.rename(filler="sample").assign_coords(sample=["S4K", "S8K"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        s = F.fit(meas.assign_coords(sample=("filler", ["S8K", "S4K"])), by_sample, pressure=12.3e3, basis=basis, b=B)
    np.testing.assert_allclose(s["modulus_ratio"], Rs[::-1])
    # an explicit keyword wins, and says so
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        kw = F.fit(meas, material, pressure=12.3e3, basis=basis, b=B, modulus_ratio=300.0)
    assert kw.attrs["modulus_ratio_source"] == "argument" and kw.attrs["n_source"] == "material"
    np.testing.assert_allclose(kw["modulus_ratio"], 300.0)


def test_units_attrs_are_converted():
    """velocity in mm/s, pressure in kPa: the same fit as in SI."""
    mu1, ac = basis_at(12.3e3)
    mu1, ac = mu1[0], ac[0]
    mu = np.stack([B * mu1, F.friction_model(V, mu1, ac, B, TAU0, VC, R, N, 12.3e3)[0]])
    ref = constructors.friction_dataset(V, mu, dims=("condition", "velocity"), coords={"condition": ["wet", "dry"]})
    basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)}, coords={"velocity": V})
    mm = ref.assign_coords(velocity=("velocity", V * 1e3, {"units": "mm/s"}))
    kpa = xr.DataArray(12.3, attrs={"units": "kPa"})
    out = F.fit(mm, pressure=kpa, basis=basis, modulus_ratio=R, n=N)
    assert float(out["vc"]) == pytest.approx(VC, rel=1e-9) and float(out["tau0"]) == pytest.approx(TAU0, rel=1e-9)
    np.testing.assert_allclose(out["velocity"], V)
    assert out["velocity"].attrs["units"] == "m/s"


def test_condition_keyword_labels_or_selects():
    mu1, ac = basis_at(12.3e3)
    mu1, ac = mu1[0], ac[0]
    dry = F.friction_model(V, mu1, ac, B, TAU0, VC, R, N, 12.3e3)[0]
    basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)}, coords={"velocity": V})
    plain = constructors.friction_dataset(V, dry)  # no condition coordinate
    out = F.fit(plain, pressure=12.3e3, basis=basis, modulus_ratio=R, n=N, condition="dry", b=B)
    assert list(out["condition"].values) == ["dry"] and float(out["tau0"]) == pytest.approx(TAU0, rel=1e-9)
    both = constructors.friction_dataset(V, np.stack([B * mu1, dry]), dims=("condition", "velocity"),
                           coords={"condition": ["wet", "dry"]})
    only_wet = F.fit(both, pressure=12.3e3, basis=basis, condition="wet")
    assert list(only_wet["condition"].values) == ["wet"] and float(only_wet["b"]) == pytest.approx(B)
    from fricxr.errors import FitError

    with pytest.raises(FitError, match="condition"):
        F.fit(both, pressure=12.3e3, basis=basis, condition="icy")


def test_unphysical_dma_constant_of_the_material_names_its_source():
    from fricxr.errors import ModelError

    mu1, ac = basis_at(12.3e3)
    mu1, ac = mu1[0], ac[0]
    dry = F.friction_model(V, mu1, ac, B, TAU0, VC, R, N, 12.3e3)[0]
    meas = constructors.friction_dataset(V, dry[None], dims=("condition", "velocity"), coords={"condition": ["dry"]})
    basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)}, coords={"velocity": V})
    material = xr.Dataset({"modulus_ratio": ((), R), "n": ((), -0.27, {"source": "spectrum_slope"})})
    with pytest.raises(ModelError, match="source: material.*pass n="):
        F.fit(meas, material, pressure=12.3e3, basis=basis, b=B)
    out = F.fit(meas, material, pressure=12.3e3, basis=basis, b=B, n=N)  # the keyword overrides
    assert float(out["tau0"]) == pytest.approx(TAU0, rel=1e-9)
