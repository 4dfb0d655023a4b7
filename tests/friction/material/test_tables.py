"""The shared material layer: modulus tables against closed forms, the lookup rule against exact polynomials,
and the tabulated route against the Prony route on the same material (THEORY.md §4.6, §16.6)."""

import numpy as np
import pytest
import xarray as xr

import fricxr
from fricxr.friction.material.lookup import interp_uniform
from fricxr.friction.material.tables import modulus_table
from fricxr.friction.material.tabulated import representation_deviation, tabulated_table


def _prony(tau, g, ge, deformation="shear"):
    tau = np.asarray(tau, float)
    return xr.Dataset(
        {"relaxation_strength": (("relaxation_time",), np.asarray(g, float), {"units": "Pa"}),
         "equilibrium_modulus": ((), float(ge), {"units": "Pa"})},
        coords={"relaxation_time": ("relaxation_time", tau, {"units": "s"})},
        attrs={"representation": "prony", "deformation": deformation})


def _grid(table):
    return table.attrs["ln_omega0"] + table.attrs["ln_omega_step"] * np.arange(table.sizes["omega_node"])


@pytest.mark.parametrize("deformation, factor", [("shear", 3.0), ("tensile", 1.0)])
def test_single_maxwell_element_equals_its_closed_form(deformation, factor):
    tau, g, ge = 2e-3, 4e6, 1.5e6
    table = modulus_table(_prony([tau], [g], ge, deformation), log10_range=(-2.0, 8.0), per_decade=16)
    w = np.exp(_grid(table))
    wt2 = (w * tau) ** 2
    storage = factor * (ge + g * wt2 / (1 + wt2))
    loss = factor * g * w * tau / (1 + wt2)
    np.testing.assert_allclose(table.ln_loss_modulus.values, np.log(loss), rtol=0, atol=1e-12)
    np.testing.assert_allclose(table.ln_abs_modulus.values, 0.5 * np.log(storage**2 + loss**2), rtol=0, atol=1e-12)
    assert table.attrs["deformation_factor"] == factor


def test_lookup_is_exact_for_a_cubic_inside_and_beyond_the_table():
    # 4-point Lagrange reproduces any cubic; beyond the ends it continues the last cubic, so still exact
    x0, h, k = -1.0, 0.05, 81
    x_nodes = x0 + h * np.arange(k)

    def cubic(x, c):
        return c[0] + c[1] * x + c[2] * x**2 + c[3] * x**3

    coef = np.array([[1.0, -2.0, 0.5, -0.1], [0.3, 0.0, -1.5, 2.0]])
    table = np.stack([cubic(x_nodes, c) for c in coef])
    rng = np.random.default_rng(7)
    x = rng.uniform(x0 - 0.2, x_nodes[-1] + 0.2, 200)
    rows = rng.integers(0, 2, x.size)
    expected = np.array([cubic(xi, coef[r]) for xi, r in zip(x, rows)])
    np.testing.assert_allclose(interp_uniform(table, rows, x, x0, h), expected, rtol=0, atol=1e-11)


def test_lookup_and_its_compiled_twin_agree():
    from fricxr.friction._numba import interp_table

    x0, h = 0.0, 0.1
    table = np.sin(x0 + h * np.arange(50))[None, :] * np.array([[1.0], [2.0]])
    for x in (0.05, 1.234, 3.3, 4.85):
        for row in (0, 1):
            assert interp_table(table, row, x, x0, h) == pytest.approx(
                float(interp_uniform(table, np.array([row]), np.array([x]), x0, h)[0]), rel=1e-14, abs=1e-15)


def test_tabulated_route_follows_the_prony_route_on_the_same_material():
    # a master curve sampled from a 12-term Prony series, tabulated as given, agrees with the table of the
    # Prony series itself inside the data range (monotone log-log interpolation between 10 points a decade)
    tau = np.logspace(-6, 4, 12)
    g = 2e6 * (tau / tau[0]) ** -0.35
    prony = _prony(tau, g, 1e6)
    f = np.logspace(-3, 7, 101)
    storage, loss = fricxr.dma.prony.prony_moduli(2 * np.pi * f, tau, g, 1e6)
    master = fricxr.constructors.master_curve_dataset(f, storage, loss, reference_temperature=20.0)
    rng = (-3.0, 9.0)                    # the table covers the data (2 pi f from 6e-3 to 6e7 rad/s)
    tab = tabulated_table(master, log10_range=rng, per_decade=32)
    ref = modulus_table(prony, log10_range=rng, per_decade=32)
    w = np.exp(_grid(ref))
    inside = (w > 2 * np.pi * f[1]) & (w < 2 * np.pi * f[-2])
    for name in ("ln_abs_modulus", "ln_loss_modulus"):
        err = np.abs(tab[name].values[inside] - ref[name].values[inside])
        # measured: max 3.6e-4 (ln|E*|), 3.8e-3 (ln E'', between data points at a wiggle); median < 1e-4
        assert err.max() < 5e-3 and np.median(err) < 2e-4, name
    # at the data themselves the table returns the data (measured 2.3e-4: the lookup between table nodes)
    assert float(representation_deviation(tab, master, (2 * np.pi * f[1], 2 * np.pi * f[-2]))) < 1e-3
    # and the same deviation check sees a wrong material: the Prony table of half the moduli deviates by 50 %
    half = modulus_table(_prony(tau, g / 2, 0.5e6), log10_range=rng, per_decade=32)
    assert float(representation_deviation(half, master, (1.0, 1e6))) == pytest.approx(0.5, abs=1e-5)
