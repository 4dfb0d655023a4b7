"""Throughput along the ``draw`` dim of fricxr.uncertainty.propagate against the engine's own points/s.

Side by side, on the same number of points N = draws x velocities: the engine (``simulate`` or
``persson``) on one grid of N velocities, and ``propagate`` with N/velocities draws of each source
(the whole call: draws, one engine call over ``draw``, quantiles).  Target (issue 30): ratio >= 0.8.
The ``dma`` source changes the moduli per draw, so the engine builds one modulus table per draw;
that cost is what its ratio measures.

The resampling sources (``bootstrap_isotherms``, ``bootstrap_profiles``) are timed
against ONE build of what they resample (shift factors -> master curve -> Prony fit;
level -> HDC -> bifractal fit -> s): their cost is that ratio for N draws.

Run:  python benchmarks/bench_uncertainty.py [--draws 1000] [--repeat 7] [--bootstrap-draws 50]
Runner:  ``bench_uncertainty.run(draws=1000, repeat=7)`` returns a list of rows
(case, points, engine points/s, propagate points/s, ratio): medians over
back-to-back pairs, the ratio the median of the per-pair ratios;
``bench_uncertainty.run_bootstrap(draws=50, repeat=3)`` returns rows
(case, draws, cost as multiples of one build).
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
import xarray as xr

PRESSURE = 12.3e3


def _inputs():
    from fricxr.datasets import virtual_lab

    mat = virtual_lab.materials().sel(filler=40.0).assign(modulus_level_stderr=xr.DataArray(0.01))
    surf = virtual_lab.surfaces().sel(substrate="granite")
    for k in ("xi_perp", "xi_par", "lambda2"):
        surf[f"{k}_stderr"] = 0.01 * surf[k]
    surf["D1_stderr"] = surf["D2_stderr"] = surf["s_stderr"] = xr.DataArray(0.005)
    gen = virtual_lab.generating_parameters().sel(filler=40.0, substrate="granite")
    params = xr.Dataset({"b": gen.b, "b_stderr": 0.1, "tau0": gen.tau0, "tau0_stderr": 500.0,
                         "log10_vc": np.log10(gen.vc), "log10_vc_stderr": 0.05,
                         "modulus_ratio": gen.modulus_ratio_tsweep, "n": gen.n})
    return mat, surf, params, virtual_lab.VELOCITIES


def _pair(engine, propagated, repeat):
    """Median engine and propagate times and the median of their ratios over ``repeat`` back-to-back pairs.

    On a shared machine the load drifts; a pair timed back to back sees about the same load, so the
    median of the per-pair ratios is steadier than a ratio of best times.
    """
    engine(), propagated()                   # warm: numba, tables, imports
    times = np.empty((repeat, 2))
    for r in range(repeat):
        for i, fn in enumerate((engine, propagated)):
            t = time.perf_counter()
            fn()
            times[r, i] = time.perf_counter() - t
    return float(np.median(times[:, 0])), float(np.median(times[:, 1])), float(np.median(times[:, 0] / times[:, 1]))


def run(draws=1000, repeat=7):
    """Rows (case, points, engine points/s, propagate points/s, ratio) for DIK and Persson."""
    from fricxr.friction import persson, simulate
    from fricxr.surface import bifractal_psd
    from fricxr.uncertainty import propagate
    from fricxr.uncertainty.propagate import _default_wavenumber

    mat, surf, params, v = _inputs()
    n = (draws + 1) * v.size                  # propagate evaluates the central value beside the draws
    grid = np.logspace(np.log10(v.min()), np.log10(v.max()), n)
    kw = dict(b=params.b, tau0=params.tau0, vc=10.0 ** params.log10_vc, modulus_ratio=params.modulus_ratio,
              n=params.n, temperature=20.0)
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for sources in (["parameters"], ["surface"], ["dma"], "all"):
            engine, t, ratio = _pair(lambda: simulate(mat, surf, grid, PRESSURE, **kw),
                                     lambda: propagate(mat, surf, v, PRESSURE, params, sources=sources, draws=draws,
                                                       seed=1, temperature=20.0), repeat)
            rows.append((f"DIK, {sources if isinstance(sources, str) else sources[0]}", n, n / engine, n / t, ratio))
        vp = v[::3]
        n_p = (draws + 1) * vp.size
        grid_p = np.logspace(np.log10(vp.min()), np.log10(vp.max()), n_p)
        psd = bifractal_psd(surf, _default_wavenumber(surf))
        engine_p, t, ratio = _pair(lambda: persson(mat, psd, grid_p, PRESSURE, temperature=20.0),
                                   lambda: propagate(mat, surf, vp, PRESSURE, theory="persson", sources=["surface"],
                                                     draws=draws, seed=1, temperature=20.0), repeat)
        rows.append(("Persson, surface", n_p, n_p / engine_p, n_p / t, ratio))
    return rows


def _one_dma_build(sweeps):
    from fricxr import dma

    return dma.fit_prony(dma.master_curve(sweeps, dma.shift_factors(sweeps, 20.0, refine=False)))


def _one_surface_build(profiles):
    from fricxr import surface

    levelled = surface.level(profiles)
    return surface.fit_bifractal(surface.hdc(levelled)), surface.fit_s_parameter(levelled)


def run_bootstrap(draws=50, repeat=3):
    """Rows (case, draws, cost in builds): the bootstraps against one build of their source, best of ``repeat``."""
    from fricxr.datasets import virtual_lab
    from fricxr.surface import synthetic_profile
    from fricxr.uncertainty import bootstrap_isotherms, bootstrap_profiles, bootstrap_psd

    sweeps = virtual_lab.make_dma_sweeps().sel(filler=40.0, drop=True)[["storage_modulus", "loss_modulus"]]
    profiles = synthetic_profile(2.37, 2.14, 310e-6, 2490e-6, 93e-6, 2 ** 14, 5e-6, seed=1, lines=8)

    def best(fn):
        fn()
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t)
        return min(times)

    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        one = best(lambda: _one_dma_build(sweeps))
        rows.append(("bootstrap_isotherms (23 isotherms)", draws,
                     best(lambda: bootstrap_isotherms(sweeps, 20.0, draws=draws)) / one))
        one = best(lambda: _one_surface_build(profiles))
        rows.append(("bootstrap_profiles (8 lines x 2^14)", draws, best(lambda: bootstrap_profiles(profiles, draws=draws))
                     / one))
        rows.append(("bootstrap_psd (8 lines x 2^14)", draws, best(lambda: bootstrap_psd(profiles, draws=draws)) / one))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--bootstrap-draws", type=int, default=50)
    args = ap.parse_args(argv)
    rows = run(args.draws, args.repeat)
    print("| case (sources drawn) | points | engine points/s | propagate points/s | ratio (median of pairs) |")
    print("|---|---|---|---|---|")
    for case, n, e, p, r in rows:
        print(f"| {case} | {n} | {e:.3g} | {p:.3g} | {r:.2f} |")
    print()
    print("| resampling source | draws | cost [one build of the source] |")
    print("|---|---|---|")
    for case, n, r in run_bootstrap(args.bootstrap_draws):
        print(f"| {case} | {n} | {r:.1f} |")


if __name__ == "__main__":
    main()
