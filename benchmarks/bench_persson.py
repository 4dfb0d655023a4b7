"""Benchmark of fricxr.friction.persson on 5 compounds x 2 substrates x 200 velocities at 0.3 MPa.

Target (issue 10): <= 0.3 s.  Baseline: the per-point scalar reference
(fricxr.friction.persson.reference.persson_point: exact Prony moduli, adaptive
scipy quad_vec over the angle, G and mu integrated as an ODE in ln q), run on a
few points and extrapolated to the grid.  Prints both times, their ratio and the
largest relative difference of mu and P(q1) on the reference points.

Issue 19: the same grid with the flash temperature (THEORY.md §16.7) within 3x the isothermal time,
timed on the benchmark's velocities (1e-5 ... 3e-2 m/s) and on road speeds (1e-5 ... 30 m/s), in the
same process; and the tabulated master curve (a fit_prony-free route) against the Prony series.

Run:  PYTHONPATH=. python benchmarks/bench_persson.py [--baseline-points N] [--repeat R]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from _timing import best_time


def _inputs():
    import fricxr
    from fricxr.dma.synthetic import busse2010_series

    mat = busse2010_series()
    road = fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces"), np.logspace(2, 6, 81))
    v = np.logspace(-5, np.log10(3e-2), 200)
    return mat, road, v, 0.3e6


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline-points", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    from fricxr.friction import persson
    from fricxr.friction.persson.reference import persson_point

    mat, road, v, p0 = _inputs()
    warnings.simplefilter("ignore")
    res = persson(mat, road, v, p0, temperature=20.0)          # warm-up (numba cache, imports)
    times = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        res = persson(mat, road, v, p0, temperature=20.0)
        times.append(time.perf_counter() - t)
    t_vec = min(times)
    n_points = res.mu_visc.size
    print(f"fricxr.friction.persson: {n_points} points ({dict(res.mu_visc.sizes)}) in {t_vec:.3f} s "
          f"(best of {args.repeat}; median {np.median(times):.3f} s)")

    _flash_and_tabulated(mat, road, v, p0, args.repeat)
    if args.baseline_points < 1:
        return
    rng = np.random.default_rng(0)
    picks = [(int(rng.integers(5)), int(rng.integers(2)), int(rng.integers(200))) for _ in range(args.baseline_points)]
    q = road.wavenumber.values
    diffs_mu, diffs_a, t_ref = [], [], 0.0
    for f, s, k in picks:
        m = mat.isel(filler=f)
        t = time.perf_counter()
        mu, area = persson_point(q, road.psd.isel(substrate=s).values, v[k], p0, m.relaxation_time.values,
                                 m.relaxation_strength.values, float(m.equilibrium_modulus), factor=3.0, rtol=1e-8)
        t_ref += time.perf_counter() - t
        got = res.isel(filler=f, substrate=s, velocity=k)
        diffs_mu.append(abs(float(got.mu_visc) / mu - 1))
        diffs_a.append(abs(float(got.contact_area_ratio) / area - 1))
    per_point = t_ref / len(picks)
    t_base = per_point * n_points
    print(f"scalar reference (scipy quad_vec + solve_ivp): {per_point:.2f} s per point -> {t_base:.0f} s for the grid "
          f"(extrapolated from {len(picks)} points)")
    print(f"speed-up: {t_base / t_vec:.0f}x;  max relative difference on the reference points: "
          f"mu {max(diffs_mu):.1e}, P(q1) {max(diffs_a):.1e}")
    print(f"target <= 0.3 s: {'met' if t_vec <= 0.3 else 'NOT met'}")


_best = best_time


def _flash_and_tabulated(mat, road, v, p0, repeat):
    import fricxr
    from fricxr.friction import persson

    for label, vel in (("1e-5..3e-2 m/s", v), ("1e-5..30 m/s", np.logspace(-5, np.log10(30.0), v.size))):
        persson(mat, road, vel, p0, temperature=20.0, flash_temperature=True)      # warm-up
        t_plain = _best(lambda: persson(mat, road, vel, p0, temperature=20.0), repeat)
        t_flash = _best(lambda: persson(mat, road, vel, p0, temperature=20.0, flash_temperature=True), repeat)
        print(f"flash temperature, {label}: {t_flash:.3f} s vs isothermal {t_plain:.3f} s -> ratio "
              f"{t_flash / t_plain:.2f} (target <= 3: {'met' if t_flash <= 3 * t_plain else 'NOT met'})")
    f = np.logspace(-4, 9, 131)
    ev = fricxr.dma.evaluate(mat, f)
    master = ev[["storage_modulus", "loss_modulus"]].drop_attrs().assign_attrs(reference_temperature=20.0,
                                                                  deformation=mat.attrs["deformation"])
    t_tab = _best(lambda: persson(master, road, v, p0, temperature=20.0), repeat)
    t_pr = _best(lambda: persson(mat, road, v, p0, temperature=20.0), repeat)
    print(f"tabulated master curve (131 points): {t_tab:.3f} s vs the Prony series {t_pr:.3f} s "
          f"(ratio {t_tab / t_pr:.2f})")


if __name__ == "__main__":
    main()
