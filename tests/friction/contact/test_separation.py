"""Persson's mean interfacial separation (fricxr.friction.contact.separation, THEORY.md §16.6) and the 'persson' closure."""

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.special
import xarray as xr

import fricxr
from fricxr.datasets import load
from fricxr.errors import ModelError
from fricxr.friction import mean_separation, simulate
from fricxr.friction.contact.separation import mean_separation_arrays, separation_integral_J

H, Q0, Q1, C0 = 0.8, 1e3, 1e5, 1e-16      # self-affine test surface: C = C0 (q/q0)^-2(1+H), h' ~ 0.9


def _self_affine(n=41):
    q = np.geomspace(Q0, Q1, n)
    return q, C0 * (q / Q0) ** (-2 * (1 + H))


def _m(x):
    beta = 2 - 2 * H
    return C0 * Q0 ** (2 + 2 * H) * (x**beta - Q0**beta) / beta


def test_u0_closed_form_self_affine():
    # u0 = gamma sqrt(C0 beta) q0 (1/beta) B(1/beta - 1/2, 1/2) [1 - I_t(a, 1/2)], t = (q0/q1)^beta
    q, c = _self_affine()
    beta = 2 - 2 * H
    a = 1 / beta - 0.5
    t1 = (Q0 / Q1) ** beta
    exact = math.sqrt(C0 * beta) * Q0 / beta * scipy.special.beta(a, 0.5) * (1 - scipy.special.betainc(a, 0.5, t1))
    for gamma in (1.0, 0.45):
        u0 = mean_separation_arrays(q, c, 1e7, 1e4, gamma=gamma)[3]
        assert u0 == pytest.approx(gamma * exact, rel=1e-6)


@pytest.mark.parametrize("limit", ["nominal", "magnification"])
def test_brute_force_double_integral(limit):
    q, c = _self_affine()
    es, p0 = 1e7, 2e5
    w = lambda x: (math.pi * _m(x)) ** -0.5  # noqa: E731
    erf = scipy.special.erf
    p1 = erf(w(Q1) * p0 / es)

    def outer(lx):
        x = math.exp(lx)
        lo = p0 if limit == "nominal" else p0 * p1 / erf(w(x) * p0 / es)
        inner = 0.5 * scipy.special.exp1((w(x) * lo / es) ** 2)
        return math.sqrt(math.pi) * x**3 * C0 * (x / Q0) ** (-2 * (1 + H)) * w(x) * inner

    ref = scipy.integrate.quad(outer, math.log(Q0), math.log(Q1), limit=400, epsabs=0, epsrel=1e-10)[0]
    got = mean_separation_arrays(q, c, es, p0, limit=limit)[0]
    assert got == pytest.approx(ref, rel=1e-6)


def test_inner_integral_with_gamma_against_quadrature():
    for x in (1e-4, 0.1, 1.0, 2.5):
        ref = scipy.integrate.quad(lambda t: (0.45 + 1.65 * scipy.special.erf(t) ** 2) * math.exp(-t * t) / t,
                                   x, 30, limit=200)[0]
        assert separation_integral_J(x, 0.45) == pytest.approx(ref, rel=1e-6, abs=1e-12)


def test_small_load_logarithm_and_stiffness():
    # sigma0 ∝ exp(-u/u0) at small load: du/dln p -> -u0 and K -> p/u0
    q, c = _self_affine()
    for gamma in (1.0, 0.45):
        p = np.array([1e-2, 1e-1])       # p/E* = 1e-9, 1e-8
        u, k, area, u0 = mean_separation_arrays(q, c, 1e7, p, gamma=gamma)
        slope = (u[0] - u[1]) / math.log(10.0)
        assert slope == pytest.approx(u0[0] if np.ndim(u0) else u0, rel=2e-3)
        assert k[0] * u0 / p[0] == pytest.approx(1.0, rel=2e-3)
        assert np.all(area < 1e-6)


def test_high_load_full_contact():
    q, c = _self_affine()
    hrms = math.sqrt(2 * math.pi * C0 * Q0**2 / (2 * H) * (1 - (Q1 / Q0) ** (-2 * H)))
    p = np.geomspace(1e3, 1e9, 13)
    u, k, area, _ = mean_separation_arrays(q, c, 1e7, p, gamma=0.45)
    assert np.all(np.diff(u) <= 0) and np.all(np.diff(u[:8]) < 0) and np.all(k[:8] > 0)
    assert u[-1] / hrms < 1e-6 and area[-1] == pytest.approx(1.0, abs=1e-9)
    assert np.all(np.diff(area) >= 0) and np.all(np.diff(area[:7]) > 0)


def test_labelled_inputs_broadcast_and_units():
    surf = load("busse2010_surfaces")
    c = fricxr.surface.bifractal_psd(surf, np.logspace(2, 6, 81))
    E = xr.DataArray([3.0, 10.0], dims="compound", attrs={"units": "MPa"})
    p = xr.DataArray([3.0, 50.0], dims="pressure", attrs={"units": "kPa"})
    out = mean_separation(c, E, p, gamma=0.45)
    assert out.mean_separation.dims == ("substrate", "compound", "pressure")
    assert out.mean_separation.attrs["units"] == "m" and out.contact_stiffness.attrs["units"] == "Pa/m"
    ref = mean_separation_arrays(c.wavenumber.values, c.psd.sel(substrate="granite").values, 10e6 / 0.75, 50e3,
                                 gamma=0.45)[0]
    assert float(out.mean_separation.sel(substrate="granite").isel(compound=1, pressure=1)) == pytest.approx(ref, rel=1e-12)
    assert out.attrs["gamma"] == 0.45


def test_bad_inputs():
    c = fricxr.surface.bifractal_psd(load("busse2010_surfaces"), np.logspace(2, 6, 81))
    with pytest.raises(ModelError, match="modulus"):
        mean_separation(c, -1.0, 1e4)
    with pytest.raises(ModelError, match="q0"):
        mean_separation(c, 1e7, 1e4, q0=10.0)
    with pytest.raises(ModelError, match="gamma"):
        mean_separation(c, 1e7, 1e4, gamma=2.0)
    with pytest.raises(ModelError, match="pressure_limit"):
        mean_separation(c, 1e7, 1e4, pressure_limit="x")


def test_persson_closure_in_simulate():
    from fricxr.dma.synthetic import synthetic_compound
    from fricxr.friction.contact.separation import closure_gap

    material = synthetic_compound(450.0, 0.6, 1.2e6)
    surf = load("busse2010_surfaces")
    v = np.array([1e-4, 1e-2])
    chap = simulate(material, surf, v, 12.3e3, b=7.0, temperature=20.0)
    pers = simulate(material, surf, v, 12.3e3, b=7.0, temperature=20.0, closure="persson")
    assert chap.attrs["closure"] == "chapter" and pers.attrs["closure"] == "persson"
    assert "Persson" in pers.attrs["gap_distance_note"]
    # d is u_bar of the bifractal PSD at |E*(2 pi v / xi_par)|
    g = surf.sel(substrate="granite")
    table = fricxr.friction.material.tables.modulus_table(fricxr.friction.resolve_material(material, 20.0).drop_vars("log_aT"),
                                                   log10_range=(-6, 6), per_decade=128)
    w = 2 * np.pi * v[0] / float(g.xi_par)
    E_xi = float(np.exp(np.interp(np.log(w), table.attrs["ln_omega0"] + table.attrs["ln_omega_step"]
                                  * np.arange(table.sizes["omega_node"]), table["ln_abs_modulus"].values)))
    d = closure_gap(*(float(g[k]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2")), E_xi, 12.3e3,
                    q_max=2 * np.pi / 1e-6)
    assert float(pers.gap_distance.sel(substrate="granite", velocity=v[0])) == pytest.approx(float(d), rel=1e-4)
    assert np.all(pers.gap_distance > chap.gap_distance)     # the chapter's closure is too soft (§15)
    assert np.all(np.abs(pers.eq13_residual) > 1.0)          # Eq. (13) no longer holds by construction
    assert np.all(np.abs(chap.eq13_residual) < 1e-9)
    assert not bool(pers.flag_gap_below_summits.any())


def test_gap_below_summits_flag():
    from fricxr.dma.synthetic import synthetic_compound

    material = synthetic_compound(450.0, 0.6, 1.2e6)
    surf = load("busse2010_surfaces").sel(substrate="granite")
    ds = simulate(material, surf, [1e-4], 12.3e3, temperature=20.0, closure=lambda p, e, s: -3.0 * s["sigma_hd"])
    assert bool(ds.flag_gap_below_summits.all())
    assert "gap_below_summits" in fricxr.friction.flag_names(int(ds.flags.max()))


def test_unknown_closure_is_refused():
    from fricxr.friction.dik.options import SimulateOptions

    with pytest.raises(ModelError, match="persson"):
        SimulateOptions(closure="elastic")


def test_persson_closure_on_a_measured_psd():
    from fricxr.dma.synthetic import synthetic_compound
    from fricxr.surface.psd_convert import bifractal_psd_arrays

    material = synthetic_compound(450.0, 0.6, 1.2e6)
    g = load("busse2010_surfaces").sel(substrate="granite")
    v = np.array([1e-4, 1e-2])
    builtin = simulate(material, g, v, 12.3e3, b=7.0, temperature=20.0, closure="persson")
    # the same spectrum given as data: the descriptors' PSD from a quarter of the roll-off to 2 pi/resolution
    q_roll = float(bifractal_psd_arrays(np.array([1.0]), *(float(g[k]) for k in ("D1", "D2", "xi_perp", "xi_par",
                                                                                   "lambda2")))[1])
    q = np.unique(np.concatenate([np.geomspace(q_roll / 4, 2 * np.pi / 1e-6, 400), [q_roll]]))
    given = simulate(material, g, v, 12.3e3, b=7.0, temperature=20.0, closure="persson",
                     psd=fricxr.surface.bifractal_psd(g, q))
    np.testing.assert_allclose(given.gap_distance, builtin.gap_distance, rtol=2e-3)
    assert "measured areal PSD" in given.attrs["closure_psd"]
    with pytest.raises(ModelError, match="closure='persson'"):
        simulate(material, g, v, 12.3e3, temperature=20.0, psd=fricxr.surface.bifractal_psd(g, q))
