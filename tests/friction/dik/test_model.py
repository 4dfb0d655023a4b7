"""The DIK contact solution and friction model (THEORY.md §4-7, §11.3)."""

import warnings

import numpy as np
import pytest
import xarray as xr
from scipy import optimize

import fricxr
from fricxr.friction.dik.options import FINE_NUMERICS
from fricxr.dma.prony import prony_moduli
from fricxr.dma.synthetic import synthetic_compound
from fricxr.errors import ExtrapolationWarning, ModelError
from fricxr.friction.dik import geometry as geo
from fricxr.friction import simulate
from fricxr.friction.dik.gw import gw_gaussian
from fricxr.friction.dik.reference import simulate_point

P0 = 12.3e3


@pytest.fixture(scope="module")
def base(dik_series, dik_surfaces, dik_velocity):
    return simulate(dik_series, dik_surfaces, dik_velocity, P0, b=1.0)


def _E(mat, fi, w):
    st, lo = prony_moduli(np.atleast_1d(w), mat.relaxation_time.values, mat.relaxation_strength.values[fi],
                          float(mat.equilibrium_modulus[fi]))
    return 3 * np.hypot(st, lo)


def test_outputs_units_and_dims(base):
    assert base.mu.dims == ("filler", "substrate", "velocity")
    units = {"lambda_min": "m", "gap_distance": "m", "penetration_depth": "m", "contact_area_ratio": "1",
             "shear_strength": "Pa", "mu_hys": "1", "eq13_residual": "1", "t": "1", "t_s": "1"}
    for k, u in units.items():
        assert base[k].attrs["units"] == u
    assert base.attrs["closure"] == "chapter" and base.attrs["penetration_depth_definition"] == "nominal"
    assert "E = 3G" in base.attrs["modulus_conversion"]
    assert "friction.simulate_parameters" in base.attrs
    for name in ("mu", "lambda_min", "gap_distance", "contact_area_ratio"):
        assert np.all(np.isfinite(base[name].values))
    np.testing.assert_array_equal(base.mu_adh.values, 0.0)
    np.testing.assert_array_equal(base.mu.values, base.mu_hys.values)


def test_eq13_residual(base):
    ok = base.flags == 0
    assert int(ok.sum()) > 0.8 * ok.size
    assert float(abs(base.eq13_residual.where(ok)).max()) <= 1e-10


def test_load_balance_and_cascade_identity(base, dik_series, dik_surfaces):
    s = dik_surfaces
    for fi in (0, 4):
        for si in (0, 1):
            r = base.isel(filler=fi, substrate=si)
            sub = {k: float(s[k][si]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
            v = r.velocity.values
            E_xi = _E(dik_series, fi, 2 * np.pi * v / sub["xi_par"])
            ratio = sub["xi_perp"] / sub["xi_par"]
            load = geo.K_L * sub["s"] ** 0.5 * ratio * E_xi * gw_gaussian(1.5, r.t_s.values)
            np.testing.assert_allclose(load, P0, rtol=1e-9)  # modulus table ~1e-10
            lam = r.lambda_min.values
            F0 = gw_gaussian(0, r.t.values)
            n_s = geo.summit_density(sub["D2"])
            fac = np.where(lam < sub["lambda2"],
                           (sub["xi_par"] / sub["lambda2"]) ** (sub["D1"] - 2) * (sub["lambda2"] / lam) ** (sub["D2"] - 2),
                           (sub["xi_par"] / lam) ** (sub["D1"] - 2))
            cascade = geo.K_L * geo.C11 / sub["s"] * n_s * F0 * fac
            np.testing.assert_allclose(r.contact_area_ratio.values, cascade, rtol=1e-10)


def test_joint_2d_solve_equals_decoupled(base, dik_series, dik_surfaces):
    s = dik_surfaces
    for fi, si, vi in [(0, 0, 3), (2, 1, 12), (4, 0, 24)]:
        r = base.isel(filler=fi, substrate=si, velocity=vi)
        sub = {k: float(s[k][si]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
        v = float(r.velocity)
        E_xi = _E(dik_series, fi, 2 * np.pi * v / sub["xi_par"])[0]
        rr, n_s, ss = sub["xi_perp"] / sub["xi_par"], geo.summit_density(sub["D2"]), sub["s"]
        sig = sub["xi_perp"] / np.sqrt(2)

        def equations(x):
            u, ts = x
            lam = np.exp(u)
            E_m = _E(dik_series, fi, 2 * np.pi * v / lam)[0]
            F0 = gw_gaussian(0, ts / ss)
            F32 = gw_gaussian(1.5, np.array([ts]))[0]
            eq11 = (geo.log_cascade(lam, sub["xi_par"], sub["lambda2"], sub["D1"], sub["D2"])
                    - np.log(geo.C11 * rr * n_s * F0 * E_m / (ss**1.5 * F32 * E_xi)))
            a14 = (n_s**2 * F0**2 * F32 * E_xi / (rr * geo.C14 * ss**1.5 * E_m)) ** (1 / 3)
            geom = {k: sub[k] for k in ("xi_perp", "xi_par", "lambda2", "D1", "D2")}
            a13 = P0 * lam**2 / (E_m * geo.hdc_model(lam, **geom))
            return [eq11, np.log(a13 / a14)]

        x0 = [np.log(float(r.lambda_min)) + 0.3, float(r.t_s) - 0.2]
        sol = optimize.root(equations, x0, method="hybr", tol=1e-13)
        assert np.max(np.abs(equations(sol.x))) < 1e-10
        assert np.exp(sol.x[0]) == pytest.approx(float(r.lambda_min), rel=1e-8)
        assert sol.x[1] * sig / ss == pytest.approx(float(r.gap_distance), rel=1e-8)


def test_against_scalar_reference(dik_series, dik_surfaces):
    """The model's equations at 1e-8 of the scalar reference, with 64 Simpson / 20 scan nodes per decade
    (the default 16 / 10 are within 1e-6 of converged numerics: test_node_densities_are_converged)."""
    v = np.array([1e-5, 1e-3, 3e-2])
    ds = simulate(dik_series, dik_surfaces, v, P0, b=7.0, tau0=2e4, vc=1e-3,
                  options=FINE_NUMERICS)
    s = dik_surfaces
    for fi in (1, 3):
        for si in (0, 1):
            sub = {k: float(s[k][si]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
            for vi, vv in enumerate(v):
                ref = simulate_point(vv, P0, sub, dik_series.relaxation_time.values,
                                     dik_series.relaxation_strength.values[fi],
                                     float(dik_series.equilibrium_modulus[fi]), b=7.0, tau0=2e4, vc=1e-3,
                                     modulus_ratio=float(dik_series.modulus_ratio[fi]), n=float(dik_series.n[fi]))
                for k, val in ref.items():
                    assert float(ds[k][fi, si, vi]) == pytest.approx(val, rel=1e-8), k


def test_trends_with_velocity(base):
    for k in ("lambda_min", "gap_distance"):
        assert np.all(base[k].diff("velocity") > 0), k
    assert np.all(base.contact_area_ratio.diff("velocity") < 0)


def test_stiffer_compound_larger_gap_smaller_area(dik_surfaces, dik_velocity):
    soft = synthetic_compound(400.0, 0.6, 1e6)
    stiff = synthetic_compound(400.0, 0.6, 3e6)
    a = simulate(soft, dik_surfaces, dik_velocity, P0)
    b = simulate(stiff, dik_surfaces, dik_velocity, P0)
    assert np.all(b.gap_distance > a.gap_distance)
    assert np.all(b.contact_area_ratio < a.contact_area_ratio)


def test_hysteresis_converged_under_doubling(dik_series, dik_surfaces, dik_velocity):
    a = simulate(dik_series, dik_surfaces, dik_velocity, P0, hysteresis_per_decade=64)
    b = simulate(dik_series, dik_surfaces, dik_velocity, P0, hysteresis_per_decade=128)
    assert float(abs(a.mu_hys / b.mu_hys - 1).max()) < 1e-6
    c = simulate(dik_series, dik_surfaces, dik_velocity, P0, table_per_decade=256)
    assert float(abs(a.mu_hys / c.mu_hys - 1).max()) < 1e-6
    assert float(abs(a.lambda_min / c.lambda_min - 1).max()) < 1e-7


def test_numba_equals_numpy(base, dik_series, dik_surfaces, dik_velocity):
    """The compiled loops and the numpy arrays use the same nodes per point: same values to rounding."""
    compiled = simulate(dik_series, dik_surfaces, dik_velocity, P0, engine="numba")
    arrays = simulate(dik_series, dik_surfaces, dik_velocity, P0, engine="numpy")
    for k in ("lambda_min", "gap_distance", "contact_area_ratio", "mu_hys"):
        np.testing.assert_allclose(arrays[k].values, compiled[k].values, rtol=1e-12)
    np.testing.assert_array_equal(arrays.flags.values, compiled.flags.values)
    # engine="auto" runs this small grid (250 points) by numpy
    xr.testing.assert_equal(base, arrays)


def test_auto_engine_by_size(monkeypatch):
    """'auto': numba from NUMBA_MIN_POINTS once numba runs in the process, from NUMBA_COLD_POINTS before."""
    from fricxr.friction import options as opts
    from fricxr.friction.options import NUMBA_COLD_POINTS, NUMBA_MIN_POINTS, resolved_engine

    monkeypatch.setattr(opts, "numba_started", lambda: True)
    assert resolved_engine("auto", NUMBA_MIN_POINTS - 1) == "numpy"
    assert resolved_engine("auto", NUMBA_MIN_POINTS) == "numba"
    monkeypatch.setattr(opts, "numba_started", lambda: False)
    assert NUMBA_COLD_POINTS > NUMBA_MIN_POINTS
    assert resolved_engine("auto", NUMBA_COLD_POINTS - 1) == "numpy"
    assert resolved_engine("auto", NUMBA_COLD_POINTS) == "numba"
    assert resolved_engine("numpy", 10**6) == "numpy" and resolved_engine("numba", 1) == "numba"


def test_auto_engine_counts_every_case_dim(monkeypatch):
    """5 compounds x 2 substrates x 200 velocities are 2000 points, though only 200 velocities are given."""
    import json

    from fricxr.friction import options as opts

    monkeypatch.setattr(opts, "numba_started", lambda: True)
    mat, surf = fricxr.dma.busse2010_series(), fricxr.datasets.load("busse2010_surfaces")
    out = simulate(mat, surf, np.logspace(-5, -1.5, 200), P0, b=10.0)
    assert out.sizes["filler"] * out.sizes["substrate"] * out.sizes["velocity"] == 2000
    assert json.loads(out.attrs["friction.simulate_parameters"])["engine"] == "numba"


def test_node_densities_are_converged():
    """The default Simpson (16) and scan (10) nodes per decade: |dmu/mu| <= 1e-6 of a converged run (512, 160).

    Measured 2.8e-7 on the study's compounds and substrates over 1e-6 ... 10 m/s (dry, with adhesion); the
    flags are the same."""
    mat, surf = fricxr.dma.busse2010_series(), fricxr.datasets.load("busse2010_surfaces")
    v = np.logspace(-6, 1, 60)
    run = dict(b=10.0, tau0=2e4, vc=1e-3, temperature=20.0)
    default = simulate(mat, surf, v, P0, **run)
    fine = simulate(mat, surf, v, P0, **run, options={"hysteresis_per_decade": 512, "scan_per_decade": 160})
    for k in ("mu", "mu_hys", "mu_adh", "lambda_min"):
        assert float(abs(default[k] / fine[k] - 1).max()) <= 1e-6, k
    xr.testing.assert_equal(default.flags, fine.flags)


def test_b_linear_and_adhesion(dik_series, dik_surfaces, dik_velocity, dik_table4, base):
    ds = simulate(dik_series, dik_surfaces, dik_velocity, P0, b=dik_table4.b, tau0=dik_table4.tau0,
                  vc=dik_table4.vc)
    ok = np.isfinite(dik_table4.b)
    np.testing.assert_allclose(ds.mu_hys.where(ok).values, (base.mu_hys * dik_table4.b).where(ok).values, rtol=1e-12)
    expected = ds.shear_strength * ds.contact_area_ratio / P0
    np.testing.assert_allclose(ds.mu_adh.values, expected.values, rtol=1e-12)
    np.testing.assert_allclose(ds.mu.values, (ds.mu_hys + ds.mu_adh).values, rtol=1e-14)
    # NaN parameters (no asphalt S0K fit in Table 4) give NaN friction, not an error
    assert np.all(np.isnan(ds.mu.sel(filler=0, substrate="asphalt")))
    assert np.all(np.isfinite(ds.contact_area_ratio))


def test_penetration_options(dik_series, dik_surfaces, dik_velocity, base):
    cond = simulate(dik_series, dik_surfaces, dik_velocity, P0, penetration="conditional")
    summ = simulate(dik_series, dik_surfaces, dik_velocity, P0, penetration="summit")
    F0 = gw_gaussian(0, base.t.values)
    np.testing.assert_allclose(cond.penetration_depth.values, base.penetration_depth.values / F0, rtol=1e-12)
    sig_s = (dik_surfaces.xi_perp / np.sqrt(2) / dik_surfaces.s).values[None, :, None]
    np.testing.assert_allclose(summ.penetration_depth.values, sig_s * gw_gaussian(1, base.t_s.values), rtol=1e-11)
    np.testing.assert_allclose(cond.mu_hys.values / base.mu_hys.values, 1 / F0, rtol=1e-12)
    assert cond.attrs["penetration_depth_definition"] == "conditional"
    with pytest.raises(ModelError, match="penetration"):
        simulate(dik_series, dik_surfaces, dik_velocity, P0, penetration="deep")


def test_s_exponent_alternative_A10(dik_series, dik_surfaces, dik_velocity, base):
    alt = simulate(dik_series, dik_surfaces, dik_velocity, P0, s_exponents=(-1.5, 1.5))
    assert float(abs(alt.eq13_residual).where(alt.flags == 0).max()) <= 1e-10
    # load balance with s^(-3/2): F_3/2(t_s) scales by s^2 relative to the default
    s = dik_surfaces.s.values[None, :, None]
    np.testing.assert_allclose(gw_gaussian(1.5, alt.t_s.values), gw_gaussian(1.5, base.t_s.values) * s**2,
                               rtol=1e-10)
    # THEORY.md §4.5: lambda_min x 2.6-2.8, d x 0.55-0.85, A_c x 1.4 (holds at low speed on granite;
    # at higher speed e(lambda) changes too and the lambda_min ratio drops to ~1.3, asphalt reaches ~3.9)
    low = dict(substrate="granite", velocity=float(dik_velocity[0]))
    r_l = (alt.lambda_min / base.lambda_min).sel(low)
    r_d = (alt.gap_distance / base.gap_distance).sel(low)
    r_a = (alt.contact_area_ratio / base.contact_area_ratio).sel(low)
    assert float(r_l.min()) > 2.5 and float(r_l.max()) < 2.8
    assert float(r_d.min()) > 0.55 and float(r_d.max()) < 0.85
    assert float(abs(r_a - 1.4).max()) < 0.05
    assert np.all(alt.gap_distance < base.gap_distance)
    assert alt.attrs["s_exponent_eq11"] == -1.5


def test_dask_chunked_equals_in_memory(dik_series, dik_surfaces, dik_velocity, base):
    pytest.importorskip("dask")
    vd = dik_velocity.chunk({"velocity": 7})
    ds = simulate(dik_series, dik_surfaces, vd, P0, b=1.0)
    assert ds.mu.chunks is not None
    out = ds.compute()
    for k in ("mu", "lambda_min", "contact_area_ratio", "flags"):
        np.testing.assert_array_equal(out[k].values, base[k].values)
    ds2 = simulate(dik_series, dik_surfaces, dik_velocity, P0, b=xr.DataArray([1.0, 2.0], dims="b_case").chunk())
    np.testing.assert_allclose(ds2.mu_hys.isel(b_case=1).values, 2 * base.mu_hys.values, rtol=1e-13)


def test_temperature_shift_equals_shifted_relaxation_times(dik_surfaces, dik_velocity):
    mat = synthetic_compound(450.0, 0.6, 1.2e6)
    from fricxr.dma.laws import wlf_log_aT
    log_aT = float(wlf_log_aT(40.0, 3.85, 91.2, 20.0))
    assert log_aT == pytest.approx(-0.6924, abs=1e-4)
    shifted = mat.assign_coords(relaxation_time=mat.relaxation_time * 10**log_aT)
    a = simulate(mat, dik_surfaces, dik_velocity, P0, temperature=40.0)
    b = simulate(shifted, dik_surfaces, dik_velocity, P0)
    for k in ("lambda_min", "gap_distance", "contact_area_ratio", "mu_hys"):
        np.testing.assert_allclose(a[k].values, b[k].values, rtol=1e-7)
    # warmer = softer: smaller gap, larger area
    c = simulate(mat, dik_surfaces, dik_velocity, P0)
    assert np.all(a.gap_distance < c.gap_distance)
    # a shift table gives the same as WLF
    shifts = xr.Dataset({"log_aT": ("temperature", wlf_log_aT(np.array([0.0, 20.0, 40.0, 60.0]), 3.85, 91.2, 20.0),
                                    {"units": "1"})},
                        coords={"temperature": ("temperature", [0.0, 20.0, 40.0, 60.0], {"units": "degC"})},
                        attrs={"reference_temperature": 20.0})
    d = simulate(mat, dik_surfaces, dik_velocity, P0, temperature=40.0, shifts=shifts)
    np.testing.assert_allclose(d.mu_hys.values, a.mu_hys.values, rtol=1e-12)


def test_flags(dik_series, dik_surfaces, dik_velocity):
    ds = simulate(dik_series, dik_surfaces, dik_velocity, P0)
    assert bool(ds.flag_lambda_min_below_resolution.sel(substrate="asphalt").any())
    assert not bool(ds.flag_lambda_min_below_resolution.sel(substrate="granite").any())
    floor = simulate(dik_series, dik_surfaces, dik_velocity, P0, lambda_floor=1e-4, resolution=2e-4)
    assert bool(floor.flag_lambda_min_at_floor.sel(substrate="granite", filler=0).all())
    np.testing.assert_allclose(floor.lambda_min.values[floor.flag_lambda_min_at_floor.values], 1e-4, rtol=1e-12)
    narrow = dik_series.copy()
    narrow.attrs = dict(dik_series.attrs, frequency_max=0.1)
    with pytest.warns(ExtrapolationWarning):
        ext = simulate(narrow, dik_surfaces, dik_velocity, P0)
    assert bool(ext.flag_master_curve_extrapolated.all())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        hi = simulate(dik_series, dik_surfaces, dik_velocity, 1e8)
    assert bool(hi.flag_no_contact_solution.all())
    assert np.all(np.isfinite(hi.mu))
    from fricxr.friction import flag_names
    assert flag_names(int(hi.flags.max())) and "no_contact_solution" in flag_names(int(hi.flags.max()))
    assert ds.flags.attrs["flag_meanings"].split()[0] == "lambda_min_at_xi_par"


def test_lambda_at_xi_par_gives_zero_hysteresis(dik_velocity):
    surf = xr.Dataset({"D1": 2.9, "D2": 2.95, "xi_perp": 1e-3, "xi_par": 1.2e-3, "lambda2": 1e-3, "s": 1.25})
    for k in ("xi_perp", "xi_par", "lambda2"):
        surf[k].attrs["units"] = "m"
    mat = synthetic_compound(400.0, 0.6, 1e8)
    ds = simulate(mat, surf, dik_velocity, 1.0)
    assert bool(ds.flag_lambda_min_at_xi_par.all())
    np.testing.assert_allclose(ds.lambda_min, 1.2e-3)
    np.testing.assert_array_equal(ds.mu_hys, 0.0)


@pytest.mark.parametrize("change,match", [
    (dict(pressure=-1.0), "pressure"),
    (dict(velocity=np.array([0.0, 1e-3])), "velocity"),
    (dict(D1=3.2), "D1"),
    (dict(D2=2.0), "D2"),
    (dict(lambda2=3e-3), "lambda2"),
])
def test_out_of_range_inputs(dik_series, dik_surfaces, change, match):
    surf = dik_surfaces.copy()
    for k in ("D1", "D2", "lambda2"):
        if k in change:
            surf[k] = surf[k].copy(data=np.full(2, change[k]))
    v = change.get("velocity", np.array([1e-3]))
    with pytest.raises(ModelError, match=match):
        simulate(dik_series, surf, v, change.get("pressure", P0))


def test_empirical_heights_close_to_gaussian(dik_series, dik_surfaces, dik_velocity, base):
    rng = np.random.default_rng(7)
    gran = dik_surfaces.sel(substrate="granite")
    sigma = float(gran.xi_perp) / np.sqrt(2)
    heights = rng.standard_normal(300_000) * sigma
    emp = simulate(dik_series.isel(filler=[0, 4]), gran, dik_velocity, P0, heights=heights, z_max=0.0)
    ref = base.sel(substrate="granite").isel(filler=[0, 4])
    assert emp.attrs["height_distribution"] == "empirical"
    np.testing.assert_allclose(emp.gap_distance.values, ref.gap_distance.values, rtol=2e-2)
    np.testing.assert_allclose(emp.contact_area_ratio.values, ref.contact_area_ratio.values, rtol=2e-2)
    np.testing.assert_allclose(emp.mu_hys.values, ref.mu_hys.values, rtol=3e-2)
    assert float(abs(emp.eq13_residual).max()) < 1e-10


def test_user_closure(dik_series, dik_surfaces, dik_velocity, base):
    # a closure that returns the chapter's own gap reproduces the default exactly (Eq. 13 still holds)
    def chapter_gap(pressure, modulus, surface):
        from fricxr.friction.dik.kernel import GaussianGW
        from fricxr.friction.dik.solvers import solve_load_balance
        r = surface["xi_perp"] / surface["xi_par"]
        lt = np.log(pressure / (geo.K_L * surface["s"] ** 0.5 * r * modulus))
        t_s, _ = solve_load_balance(lt, GaussianGW())
        return t_s * surface["sigma_hd"] / surface["s"]

    a = simulate(dik_series, dik_surfaces, dik_velocity, P0, closure=chapter_gap)
    np.testing.assert_allclose(a.gap_distance.values, base.gap_distance.values, rtol=1e-10)
    np.testing.assert_allclose(a.mu_hys.values, base.mu_hys.values, rtol=1e-9)
    assert float(abs(a.eq13_residual).max()) < 1e-9
    assert a.attrs["closure"] == "user: chapter_gap"

    # a stiffer (larger) gap: Eq. 13 no longer holds and its residual is reported
    b = simulate(dik_series, dik_surfaces, dik_velocity, P0, closure=lambda p, e, s: 1.5 * s["sigma_hd"])
    np.testing.assert_allclose(b.t.values, 1.5)
    assert float(abs(b.eq13_residual).min()) > 1e-3
    assert np.all(np.isfinite(b.mu_hys))
    with pytest.raises(ModelError, match="closure"):
        simulate(dik_series, dik_surfaces, dik_velocity, P0, closure="elastic")


def test_tabulated_master_curve_goes_through_fit_prony(dik_surfaces, dik_velocity):
    from fricxr import constructors, schema
    mat = synthetic_compound(450.0, 0.6, 1.2e6)
    f = np.logspace(-4, 9, 131)
    st, lo = prony_moduli(2 * np.pi * f, mat.relaxation_time.values, mat.relaxation_strength.values,
                          float(mat.equilibrium_modulus))
    master = constructors.master_curve_dataset(f, st, lo, reference_temperature=20.0)
    a = simulate(master, dik_surfaces, dik_velocity, P0)
    b = simulate(mat, dik_surfaces, dik_velocity, P0)
    for k, tol in (("gap_distance", 1e-3), ("contact_area_ratio", 1e-3), ("lambda_min", 3e-3), ("mu_hys", 3e-3)):
        assert float(abs(a[k] / b[k] - 1).max()) < tol, k
    # the same master curve cut at 1 kHz: points needing higher frequencies are flagged as extrapolated
    cut = master.sel(frequency=slice(None, 1e3))
    with pytest.warns(ExtrapolationWarning):
        c = simulate(cut, dik_surfaces, dik_velocity, P0)
    f_max = 2 * np.pi * c.velocity / c.lambda_min / (2 * np.pi)
    expected = (f_max > float(cut.frequency.max()) * (1 + 1e-9)).transpose(*c.flag_master_curve_extrapolated.dims)
    assert bool(expected.any()) and not bool(expected.all())
    np.testing.assert_array_equal(c.flag_master_curve_extrapolated.values, expected.values)


def test_empirical_heights_per_substrate(dik_series, dik_surfaces, dik_velocity, base):
    rng = np.random.default_rng(11)
    sig = (dik_surfaces.xi_perp / np.sqrt(2)).values
    h = xr.DataArray(rng.standard_normal((2, 200_000)) * 1.1 * sig[:, None], dims=("substrate", "x"),
                     coords={"substrate": dik_surfaces.substrate})
    mat = dik_series.isel(filler=[0, 4])
    ds = simulate(mat, dik_surfaces, dik_velocity, P0, heights=h, z_max=0.0)
    ref = simulate(mat, dik_surfaces.assign(sigma_hd=dik_surfaces.xi_perp / np.sqrt(2) * 1.1), dik_velocity, P0)
    assert ds.mu_hys.dims == ("filler", "substrate", "velocity")
    np.testing.assert_allclose(ds.gap_distance.values, ref.gap_distance.values, rtol=2e-2)
    np.testing.assert_allclose(ds.mu_hys.values, ref.mu_hys.values, rtol=3e-2)
    # a right-skewed distribution (more high peaks) changes the contact solution
    skew = xr.DataArray(np.stack([rng.gamma(2.0, size=200_000)] * 2) * sig[:, None], dims=("substrate", "x"),
                        coords={"substrate": dik_surfaces.substrate})
    sk = simulate(mat, dik_surfaces, dik_velocity, P0, heights=skew)
    assert np.all(np.isfinite(sk.mu_hys)) and float(abs(sk.eq13_residual).max()) < 1e-10
    assert float(abs(sk.gap_distance / ref.gap_distance - 1).min()) > 1e-2


def test_materials_table_for_adhesion_A12(dik_series, dik_surfaces, dik_velocity, dik_table4):
    from fricxr.dma.synthetic import _table3
    table = _table3()
    kw = dict(b=1.0, tau0=dik_table4.tau0, vc=dik_table4.vc)
    a = simulate(dik_series, dik_surfaces, dik_velocity, P0, modulus_ratio=table, **kw)
    f = simulate(dik_series, dik_surfaces, dik_velocity, P0, modulus_ratio=table, modulus_ratio_source="fsweep", **kw)
    assert a.attrs["modulus_ratio_source"] == "table modulus_ratio_tsweep"
    assert f.attrs["modulus_ratio_source"] == "table modulus_ratio_fsweep"
    assert a.attrs["adhesion_exponent_source"] == "argument"
    from fricxr.friction import shear_strength
    exp = shear_strength(dik_velocity.values[None, None, :], dik_table4.tau0.values[..., None],
                         dik_table4.vc.values[..., None], table.modulus_ratio_fsweep.values[:, None, None],
                         table.n.values[:, None, None])
    np.testing.assert_allclose(f.shear_strength.values, exp, rtol=1e-13)
    assert not np.allclose(a.mu_adh.fillna(0).values, f.mu_adh.fillna(0).values)
