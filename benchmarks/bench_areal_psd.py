"""Areal PSD of a map: fricxr.surface.areal_psd against SurfaceTopography's
``power_spectrum_from_area`` and the line PSD + Abel route, side by side in one process.

Run from the checkout with SurfaceTopography installed (the ``bench`` extra):

    PYTHONPATH=$PWD python benchmarks/bench_areal_psd.py [--sizes 256 512 1024] [--repeat 5]

Maps: fricxr.surface.synthetic_map (isotropic, self-affine, H = 0.8, roll-off at
4·2π/L, no power beyond the Nyquist circle), step 1 µm.  Both FFT routes use a
radial Hann window and 10 logarithmic bins per decade; SurfaceTopography's PSD is
divided by (2π)² (its normalisation, ⟨h²⟩ = ∫ C d²q/(2π)²) and interpolated
log-log onto fricxr's bin centres.  "band" = 3 q0 … 0.75 q_Nyquist.  Printed:
median and largest |ratio − 1| over the band, against SurfaceTopography, against
the Abel route and against the generating spectrum, and the timings (minimum of
``--repeat`` runs; the ratio of the two FFT routes is the comparison that counts
on a shared machine).
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import fricxr.surface as S


def best(f, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), out


def on(q, qs, cs):
    ok = np.isfinite(cs) & (cs > 0)
    return np.exp(np.interp(np.log(q), np.log(qs[ok]), np.log(cs[ok])))


def run(n, repeat, st):
    dx = 1e-6
    m = S.synthetic_map(n, dx, hurst=0.8, seed=n)
    t_fx, c = best(lambda: S.areal_psd(m), repeat)
    q, mine = c["wavenumber"].values, c["psd"].values
    band = (q > 3 * m.attrs["true_q0"]) & (q < 0.75 * np.pi / dx)
    exact = m.attrs["true_psd_amplitude"] * np.minimum(1.0, (q / m.attrs["true_q0"]) ** -3.6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t_abel, abel = best(lambda: S.psd_2d(S.psd(m, bins=10)), repeat)
    rows = {"exact": mine / exact, "abel": mine / on(q, abel["wavenumber"].values, abel["psd"].values)}
    t_st = None
    if st is not None:
        topo = st.Topography(m["height"].values.T, (n * dx, n * dx), periodic=False, unit="m")
        t_st, (qs, cs) = best(lambda: topo.power_spectrum_from_area(window="hann", nb_points_per_decade=10), repeat)
        rows["SurfaceTopography"] = mine / (on(q, np.ma.filled(qs, np.nan), np.ma.filled(cs, np.nan)) / (2 * np.pi) ** 2)
    print(f"\n{n} x {n} map ({band.sum()} bins in the band)")
    for name, r in rows.items():
        dev = np.abs(r[band] - 1)
        print(f"  fricxr / {name:18s} median ratio {np.median(r[band]):.4f}   max |ratio - 1| {dev.max():.3f}")
    line = f"  time: fricxr areal_psd {t_fx * 1e3:8.1f} ms   line PSD + Abel {t_abel * 1e3:8.1f} ms"
    if t_st is not None:
        line += f"   SurfaceTopography {t_st * 1e3:8.1f} ms   (fricxr / ST = {t_fx / t_st:.2f})"
    print(line)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[256, 512, 1024])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    try:
        import SurfaceTopography as st
    except ImportError:
        st = None
        print("SurfaceTopography is not installed: only the Abel route and the exact spectrum are compared.")
    for n in args.sizes:
        run(n, args.repeat, st)


if __name__ == "__main__":
    main()
