"""HDC and PSD: fricxr against SurfaceTopography, side by side in one process.

Run from the checkout with SurfaceTopography installed (the ``bench`` extra):

    PYTHONPATH=$PWD python benchmarks/bench_surface.py [--sizes 16 20 22] [--repeat 7]

Profiles: fricxr.surface.synthetic_profile with the granite descriptors of
THEORY.md §0.1, Table 1 at 1 µm sampling (2^16, 2^20, 2^22 points).  fricxr computes
the HDC by exact direct summation at its default lags (15 per decade from dx
to L/4); SurfaceTopography's ``autocorrelation_from_profile`` (non-periodic,
no resampling) computes A(r) = C_z/2 at every lag by FFT.  Errors are relative
to exactly rounded sums (math.fsum) on a subset of lags that includes the
smallest ones.  Timings are the minimum and the median of ``--repeat`` runs
after a warm-up (numba compiled and cached); on a shared machine the minimum
is the cost of the code and the median shows the load.  The CAPTIF station-0 profile (dropouts masked)
is compared at every lag up to L/4.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
import warnings
from pathlib import Path

import numpy as np

import fricxr.surface as S
from fricxr import constructors, schema
from fricxr.surface.hdc import default_lags, hdc_sums, hdc_sums_fft
from fricxr.surface.psd import psd_kernel

GRANITE = dict(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93.0e-6)


def best(f, repeat):
    """(minimum, median) wall time [s] of ``repeat`` calls and the last result."""
    times = []
    out = None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return (min(times), float(np.median(times))), out


def exact(z, k):
    d = z[k:] - z[:-k]
    d = d[np.isfinite(d)]
    return math.fsum((d * d).tolist()) / d.size


def bench_size(p2, repeat, st, dropouts=0.0, every_lag=False, st_repeat=2):
    n = 2**p2
    dx = 1e-6
    z = S.level(S.synthetic_profile(**GRANITE, n=n, dx=dx, seed=p2))["height"].values
    if dropouts:
        z = z.copy()
        z[np.random.default_rng(p2).random(n) < dropouts] = np.nan
    lags = default_lags(n)
    hdc_sums(z[:50000], lags[lags < 50000])                      # warm-up (compiled, cached)
    profile = constructors.profile_dataset(z, dx=dx)
    S.hdc(profile)                                               # warm-up of the labelled path
    t_fx, (s, c) = best(lambda: hdc_sums(z, lags), repeat)
    t_pub, h = best(lambda: S.hdc(profile), repeat)             # the call users make: validation + kernel + labels
    assert np.allclose(h["hdc"].values, s / c, rtol=1e-12, equal_nan=True)
    c_fx = s / c
    t_fft, (s2, c2) = best(lambda: hdc_sums_fft(z, lags), repeat)
    c_fft = s2 / c2
    # every lag against math.fsum when asked (about 0.3 s per lag at 2^22 points), else a subset
    sub = (np.arange(lags.size) if every_lag else
           np.unique(np.r_[np.arange(0, 6), np.linspace(0, lags.size - 1, 6).astype(int)]))
    ref = np.array([exact(z, int(lags[j])) for j in sub])
    err_fx = np.max(np.abs(c_fx[sub] / ref - 1))
    err_fft = np.max(np.abs(c_fft[sub] / ref - 1))
    row = dict(n=n, nlags=lags.size, t_fx=t_fx[0], t_fx_med=t_fx[1], err_fx=err_fx, t_fft=t_fft[0],
               err_fft=err_fft, t_pub=t_pub[0], t_pub_med=t_pub[1], pub_over_kernel=t_pub[0] / t_fx[0])
    t_psd, _ = best(lambda: psd_kernel(z, dx), repeat)
    row["t_psd_fx"] = t_psd[0]
    if st is not None:
        topo = st.UniformLineScan(np.ma.masked_invalid(z) if dropouts else z, n * dx, periodic=False)
        t_st, (r, acf) = best(lambda: topo.autocorrelation_from_profile(resampling_method=None, reliable=False),
                              st_repeat)
        acf = np.asarray(acf)
        err_st = np.max(np.abs(2 * acf[lags[sub]] / ref - 1))
        row.update(t_st=t_st[0], t_st_med=t_st[1], err_st=err_st, ratio=t_st[0] / t_fx[0],
                   pub_ratio=t_st[0] / t_pub[0],
                   fx_vs_st=np.max(np.abs(c_fx / (2 * acf[lags]) - 1)))
        if dropouts:  # SurfaceTopography refuses a PSD with missing points
            return row
        t_pst, (q, C) = best(lambda: topo.power_spectrum_from_profile(resampling_method=None, reliable=False,
                                                                      window="hann"), st_repeat)
        qf, Cf = psd_kernel(z, dx)
        m = min(len(qf), len(q) - 1)
        row.update(t_psd_st=t_pst[0], psd_ratio=t_pst[0] / t_psd[0],
                   psd_vs_st=np.max(np.abs(np.pi * Cf[:m] / np.asarray(C)[1:m + 1] - 1)),
                   psd_q_match=np.max(np.abs(qf[:m] / np.asarray(q)[1:m + 1] - 1)))
    return row


def captif_check(st):
    name = "20211011_aylesbury_dec_station_0.dat"
    root = Path(os.environ.get("FRICXR_EXTERNAL_DATA", Path(__file__).resolve().parents[2] / "shared/datasets/external"))
    path = root / "captif-slp-road-profiles" / name
    if not path.is_file():  # the bundled copy
        path = Path(__file__).resolve().parents[1] / "datasets" / "captif_station0" / name
    if not path.is_file() or st is None:
        return None
    from fricxr.io import read_profile

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = S.level(read_profile(path))
    h = S.hdc(p, lags="all")
    z = p["height"].values
    dx = h.attrs["sampling_step"]
    topo = st.UniformLineScan(np.ma.masked_invalid(z), z.size * dx, periodic=False)
    r, acf = topo.autocorrelation_from_profile(resampling_method=None, reliable=False)
    k = np.rint(h["lag"].values / dx).astype(int)
    rel = np.abs(h["hdc"].values / (2 * np.asarray(acf)[k]) - 1)
    ref = np.array([exact(z, int(kk)) for kk in (1, 2, 3, 10, 100, 1000, 10000, k[-1])])
    ours = h["hdc"].values[np.searchsorted(k, [1, 2, 3, 10, 100, 1000, 10000, k[-1]])]
    st_vals = 2 * np.asarray(acf)[[1, 2, 3, 10, 100, 1000, 10000, k[-1]]]
    return dict(n=z.size, nlags=k.size, max_rel_fx_vs_2acf=float(rel.max()), median_rel=float(np.median(rel)),
                err_fx=float(np.max(np.abs(ours / ref - 1))), err_st=float(np.max(np.abs(st_vals / ref - 1))))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[16, 20, 22])
    ap.add_argument("--repeat", type=int, default=7, help="runs of each fricxr timing")
    ap.add_argument("--st-repeat", type=int, default=2, help="runs of each SurfaceTopography timing (slow)")
    ap.add_argument("--dropouts", type=float, default=0.05, help="dropout fraction of the extra masked run")
    ap.add_argument("--every-lag", action="store_true", help="check every lag of the largest size against fsum")
    args = ap.parse_args()
    try:
        import SurfaceTopography as st
        st_version = st.__version__
    except ImportError as exc:
        st, st_version = None, f"not installed ({exc})"
    import numba
    print(f"# fricxr HDC/PSD benchmark  {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"numba {numba.__version__} ({numba.config.NUMBA_NUM_THREADS} threads), numpy {np.__version__}, "
          f"SurfaceTopography {st_version}")
    print("| n | lags | fricxr HDC min / median [s] | max rel err | ST ACF all lags min / median [s] |"
          " ST max rel err | ST/fricxr (min) |"
          " fricxr FFT [s] | FFT err | fricxr vs 2 ST | PSD fricxr [s] | PSD ST [s] | π C_fx / C_ST - 1 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    rows = []
    for p2 in args.sizes:
        r = bench_size(p2, args.repeat, st, every_lag=args.every_lag and p2 == max(args.sizes),
                       st_repeat=args.st_repeat)
        rows.append(r)
        dense_min = r["t_fx"]
        print(f"| 2^{p2} | {r['nlags']} | {r['t_fx']:.4f} / {r['t_fx_med']:.4f} | {r['err_fx']:.1e} | "
              f"{r.get('t_st', float('nan')):.4f} / {r.get('t_st_med', float('nan')):.4f} | "
              f"{r.get('err_st', float('nan')):.1e} | {r.get('ratio', float('nan')):.1f} | {r['t_fft']:.4f} | "
              f"{r['err_fft']:.1e} | {r.get('fx_vs_st', float('nan')):.1e} | {r['t_psd_fx']:.4f} | "
              f"{r.get('t_psd_st', float('nan')):.4f} | {r.get('psd_vs_st', float('nan')):.1e} |", flush=True)
    if args.dropouts:
        p2 = max(args.sizes)
        r = bench_size(p2, args.repeat, st, dropouts=args.dropouts, every_lag=args.every_lag,
                       st_repeat=args.st_repeat)
        print(f"| 2^{p2}, {100 * args.dropouts:g} % NaN | {r['nlags']} | {r['t_fx']:.4f} / {r['t_fx_med']:.4f} | "
              f"{r['err_fx']:.1e} | {r.get('t_st', float('nan')):.4f} / {r.get('t_st_med', float('nan')):.4f} | "
              f"{r.get('err_st', float('nan')):.1e} | "
              f"{r.get('ratio', float('nan')):.1f} | {r['t_fft']:.4f} | {r['err_fft']:.1e} | "
              f"{r.get('fx_vs_st', float('nan')):.1e} | {r['t_psd_fx']:.4f} | (refused) | – |", flush=True)
        print(f"\nmasked / dense fricxr HDC at 2^{p2} (minimum times): {r['t_fx'] / dense_min:.2f}")
    print("\nPublic labelled call surface.hdc(profile) (schema validation, uniform-grid check, kernel, labels) "
          "beside its kernel hdc_sums and SurfaceTopography, minimum times [s]:")
    print("| n | public hdc | kernel | public / kernel | ST ACF | ST / public | ST / kernel |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['n']} | {r['t_pub']:.4f} | {r['t_fx']:.4f} | {r['pub_over_kernel']:.2f} | "
              f"{r.get('t_st', float('nan')):.4f} | {r.get('pub_ratio', float('nan')):.1f} | "
              f"{r.get('ratio', float('nan')):.1f} |", flush=True)
    c = captif_check(st)
    if c:
        print(f"\nCAPTIF station 0 ({c['n']} points, dropouts masked, all {c['nlags']} lags to L/4): "
              f"max |C_fx / (2 A_ST) - 1| = {c['max_rel_fx_vs_2acf']:.2e} (median {c['median_rel']:.1e}); "
              f"vs fsum: fricxr {c['err_fx']:.1e}, ST {c['err_st']:.1e}")


if __name__ == "__main__":
    main()
