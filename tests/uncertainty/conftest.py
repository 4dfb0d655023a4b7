"""The virtual laboratory's generating S4K on granite: truth, noisy replicates and their fits."""

import numpy as np
import pytest
import xarray as xr

PRESSURE = 12.3e3


@pytest.fixture(scope="module")
def truth():
    from fricxr.datasets import virtual_lab

    mat = virtual_lab.materials().sel(filler=40.0)
    surf = virtual_lab.surfaces().sel(substrate="granite")
    gen = virtual_lab.generating_parameters().sel(filler=40.0, substrate="granite")
    return mat, surf, gen


def replicate_fits(truth, replicates, seed, noise=0.03):
    """Noise redrawn ``replicates`` times on the generating wet and dry curves, each fitted (one call)."""
    from fricxr.datasets import virtual_lab
    from fricxr.friction import simulate
    from fricxr.friction import fit

    mat, surf, gen = truth
    v = virtual_lab.VELOCITIES
    sim = simulate(mat, surf, v, PRESSURE, b=gen.b, tau0=gen.tau0, vc=gen.vc, modulus_ratio=gen.modulus_ratio_tsweep,
                   n=gen.n, temperature=20.0)
    mu = xr.concat([sim.mu_hys, sim.mu], dim=xr.DataArray(["wet", "dry"], dims="condition", name="condition"))
    noisy = mu.expand_dims(replicate=np.arange(replicates)).copy()
    rng = np.random.default_rng(seed)
    noisy.values = noisy.values * (1.0 + noise * rng.standard_normal(noisy.shape))
    measured = xr.Dataset({"mu": noisy.assign_attrs(units="1")},
                          coords={"temperature": xr.DataArray(20.0, attrs={"units": "degC"})})   # the test temperature
    fitted = fit(measured, mat, surf, PRESSURE, modulus_ratio=gen.modulus_ratio_tsweep, n=gen.n)
    return sim, fitted


def coverage(truth, replicates, draws, seed):
    """Fraction of (replicate, velocity) points where the 68 % and 95 % bands contain the generating mu."""
    from fricxr.datasets import virtual_lab
    from fricxr.uncertainty import band, propagate

    mat, surf, _ = truth
    sim, fitted = replicate_fits(truth, replicates, seed)
    res = propagate(mat, surf, virtual_lab.VELOCITIES, PRESSURE, fitted, sources=["parameters"], draws=draws,
                    seed=seed, temperature=20.0)
    out = {}
    for level in (0.68, 0.95):
        lo, hi = band(res, level)
        out[level] = float(((lo <= sim.mu) & (sim.mu <= hi)).mean())
    return out
