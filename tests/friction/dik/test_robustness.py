"""10 000 random physical parameter sets end without exception or NaN, only flags (issue 5)."""

import warnings

import numpy as np
import xarray as xr

from fricxr import schema
from fricxr.dma.synthetic import synthetic_compound
from fricxr.friction import simulate
from fricxr.friction.dik.model import FLAGS

N = 10_000


def _random_inputs(rng):
    D1 = rng.uniform(2.01, 2.99, N)
    D2 = rng.uniform(2.01, 2.99, N)
    xi_par = 10 ** rng.uniform(-4.5, -1.5, N)
    lambda2 = xi_par * 10 ** rng.uniform(-3, -0.02, N)
    xi_perp = xi_par * 10 ** rng.uniform(-2.5, 0.3, N)
    s = rng.uniform(1.0, 1.6, N)
    surf = schema.annotate(xr.Dataset({k: ("case", v) for k, v in dict(
        D1=D1, D2=D2, xi_perp=xi_perp, xi_par=xi_par, lambda2=lambda2, s=s).items()}))
    case = lambda x: xr.DataArray(x, dims="case")  # noqa: E731
    return surf, dict(velocity=case(10 ** rng.uniform(-8, 1, N)), pressure=case(10 ** rng.uniform(3, 6, N)),
                      b=case(rng.uniform(0.5, 80, N)), tau0=case(10 ** rng.uniform(3, 6, N)),
                      vc=case(10 ** rng.uniform(-7, -1, N)))


def test_random_parameter_sets_no_nan_only_flags():
    rng = np.random.default_rng(2024)
    surf, kw = _random_inputs(rng)
    # soft (low glassy step), medium and stiff master curves; each takes a third of the cases
    curves = [synthetic_compound(30.0, 0.3, 2e5), synthetic_compound(500.0, 0.6, 1e6),
              synthetic_compound(3000.0, 0.9, 2e7)]
    parts = []
    for i, mat in enumerate(curves):
        sel = dict(case=slice(i, None, 3))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            parts.append(simulate(mat, surf.isel(sel), kw["velocity"].isel(sel), kw["pressure"].isel(sel),
                                  b=kw["b"].isel(sel), tau0=kw["tau0"].isel(sel), vc=kw["vc"].isel(sel)))
    ds = xr.concat(parts, dim="case")
    assert ds.sizes["case"] == N
    for name, var in ds.data_vars.items():
        if var.dtype.kind == "f":
            assert np.all(np.isfinite(var.values)), name
    xi_par = np.concatenate([surf.xi_par.values[i::3] for i in range(3)])
    assert np.all(ds.lambda_min.values <= xi_par * (1 + 1e-12))
    assert np.all(ds.lambda_min >= 1e-9 * (1 - 1e-12))
    assert np.all(ds.mu >= 0) and np.all(ds.contact_area_ratio > 0)
    flags = ds.flags.values
    # where no solver flag is raised the chapter's equations hold together (Eq. 13 built-in check); the
    # resolution, extrapolation and physical-bound flags (A_c/A0 > 1, mu > 10) do not concern the solution
    clean = ~FLAGS.any(flags, "lambda_min_at_xi_par", "lambda_min_at_floor", "no_contact_solution",
                       "multiple_roots", "non_finite_output", "parameter_missing")
    assert clean.mean() > 0.7
    assert np.max(np.abs(ds.eq13_residual.values[clean])) <= 1e-10
    # the flags that the sweep must exercise
    for name in ("lambda_min_at_xi_par", "lambda_min_at_floor", "lambda_min_below_resolution", "no_contact_solution"):
        assert int(ds[f"flag_{name}"].sum()) > 0, name
