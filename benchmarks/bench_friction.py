"""Benchmark of fricxr.friction.simulate on the full grid 5 compounds x 2 substrates x 200 velocities.

Target (issue 5): < 0.3 s.  Baseline: the straightforward per-point scalar implementation
(fricxr.friction.dik.reference.simulate_point: exact Prony moduli, scipy brentq for the load
balance and Eq. 11, scipy quad for Eq. 9), one velocity point at a time.

Also times the first call in fresh processes (issue 14: within 0.3 s of the warm call once the
numba cache is warm; ``--first-call N`` processes).

Run:  /tmp/venv/bin/python benchmarks/bench_friction.py [--baseline-points N] [--first-call N]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from fricxr.dma.synthetic import busse2010_series
from fricxr.friction import simulate
from fricxr.friction.dik.reference import simulate_point

P0 = 12.3e3
SURFACES = {"D1": [2.37, 2.39], "D2": [2.14, 2.09], "xi_perp": [310e-6, 430e-6], "xi_par": [2490e-6, 1440e-6],
            "lambda2": [93e-6, 332e-6], "s": [1.251, 1.250]}


def _inputs():
    import xarray as xr

    from fricxr import schema
    try:
        from fricxr.datasets import load
        surf, par = load("busse2010_surfaces"), load("busse2010_friction_parameters")
    except Exception:
        surf = schema.annotate(xr.Dataset({k: ("substrate", v) for k, v in SURFACES.items()},
                                          coords={"substrate": ["granite", "asphalt"]}))
        par = None
    mat = busse2010_series()
    v = np.logspace(-5, np.log10(3e-2), 200)
    b, tau0, vc = (7.0, 2e4, 1e-3) if par is None else (par.b.fillna(10.0), par.tau0.fillna(2e4), par.vc.fillna(1e-3))
    return mat, surf, v, b, tau0, vc


def run_vectorised(mat, surf, v, b, tau0, vc, repeat=7):
    simulate(mat, surf, v, P0, b=b, tau0=tau0, vc=vc, n=mat.n)  # warm-up (numba cache, GW table)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        ds = simulate(mat, surf, v, P0, b=b, tau0=tau0, vc=vc, n=mat.n)
        times.append(time.perf_counter() - t0)
    return ds, times


def run_baseline(mat, surf, v, b, tau0, vc, points):
    tau = mat.relaxation_time.values
    idx = np.linspace(0, v.size - 1, points).round().astype(int) if points < v.size else np.arange(v.size)
    out = {}
    t0 = time.perf_counter()
    for fi in range(mat.sizes["filler"]):
        for si in range(surf.sizes["substrate"]):
            sub = {k: float(surf[k][si]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
            pick = lambda x: float(x[fi, si]) if np.ndim(x) else float(x)  # noqa: E731
            bb, tt, cc = (pick(getattr(x, "values", x)) for x in (b, tau0, vc))
            for vi in idx:
                out[(fi, si, vi)] = simulate_point(v[vi], P0, sub, tau, mat.relaxation_strength.values[fi],
                                                   float(mat.equilibrium_modulus[fi]), b=bb, tau0=tt, vc=cc,
                                                   modulus_ratio=float(mat.modulus_ratio[fi]), n=float(mat.n[fi]))
    elapsed = time.perf_counter() - t0
    return out, elapsed, idx


_FIRST_CALL = """
import time, warnings, sys
sys.path.insert(0, {here!r})
warnings.simplefilter("ignore")
import bench_friction as B
mat, surf, v, b, tau0, vc = B._inputs()
t0 = time.perf_counter(); B.simulate(mat, surf, v, B.P0, b=b, tau0=tau0, vc=vc, n=mat.n)
t1 = time.perf_counter(); B.simulate(mat, surf, v, B.P0, b=b, tau0=tau0, vc=vc, n=mat.n)
print(t1 - t0, time.perf_counter() - t1)
"""


def first_call(processes):
    """(first, warm) seconds of simulate in each of ``processes`` fresh interpreters."""
    import os
    import subprocess
    import sys

    code = _FIRST_CALL.format(here=os.path.dirname(os.path.abspath(__file__)))
    out = []
    for _ in range(processes):
        res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
        out.append(tuple(float(x) for x in res.stdout.split()))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline-points", type=int, default=200,
                    help="velocity points per compound x substrate for the scalar baseline (200 = full grid)")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--first-call", type=int, default=0, help="fresh processes timing the first simulate call")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    mat, surf, v, b, tau0, vc = _inputs()
    ds, times = run_vectorised(mat, surf, v, b, tau0, vc, args.repeat)
    n_pts = ds.mu.size
    best = min(times)
    print(f"vectorised simulate: grid {dict(ds.sizes)} = {n_pts} points")
    print(f"  best {best:.4f} s, median {np.median(times):.4f} s over {len(times)} runs "
          f"(target < 0.3 s: {'met' if best < 0.3 else 'NOT met'})")
    ref, elapsed, idx = run_baseline(mat, surf, v, b, tau0, vc, args.baseline_points)
    per_point = elapsed / len(ref)
    full = per_point * n_pts
    print(f"scalar baseline (brentq + quad per point): {len(ref)} points in {elapsed:.2f} s "
          f"({per_point * 1e3:.2f} ms/point; full grid {'measured' if len(ref) == n_pts else 'extrapolated'} "
          f"{full:.2f} s)")
    print(f"speed-up (baseline full grid / vectorised best): {full / best:.0f}x")
    for k in ("lambda_min", "gap_distance", "contact_area_ratio", "penetration_depth", "mu_hys", "mu_adh", "mu"):
        vec = np.array([float(ds[k].values[key]) for key in ref])
        base = np.array([r[k] for r in ref.values()])
        ok = np.isfinite(base) & (np.abs(base) > 0)
        rel = np.max(np.abs(vec[ok] / base[ok] - 1)) if ok.any() else 0.0
        print(f"  max relative difference {k:20s} {rel:.2e}")
    if args.first_call:
        runs = first_call(args.first_call)
        gaps = [f - w for f, w in runs]
        print(f"first call in a fresh process: " + ", ".join(f"{f:.3f} s (warm {w:.3f} s)" for f, w in runs))
        print(f"  first - warm: median {np.median(gaps):.3f} s (target <= 0.3 s: "
              f"{'met' if np.median(gaps) <= 0.3 else 'NOT met'})")


if __name__ == "__main__":
    main()
