"""First call against warm call of the public functions, each in a fresh interpreter.

Run from the checkout:

    PYTHONPATH=$PWD python benchmarks/bench_first_call.py [--repeat 2]

For every case a new Python process imports the package the function lives in
and builds its inputs (not timed), then times the first call and two more; the
table gives first, warm (the faster of the two) and their difference, the cost a
person pays once per session (the target is at most 0.3 s).  The compiled
kernels come from numba's on-disk cache (a warm-up run fills it).  ``--repeat``
runs every case in that many processes and keeps the smallest difference.
``--warm-up`` calls :func:`fricxr.warm_up` in the set-up (untimed): importing
fricxr starts neither numba nor lmfit nor the array libraries xarray imports at
the first Dataset (dask.array, pint), so without it a first call that needs
them pays their start (~0.3, ~0.5 and ~0.5 s), as a session without ``warm_up`` does.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "datasets"

PRELUDE = """
import sys, time, warnings
warnings.simplefilter("ignore")
import numpy as np
import fricxr
"""

#: name -> (set-up code, the call); the set-up defines what the call uses
CASES = {
    "io.read_profile (CAPTIF, 48 k points)": (
        "import fricxr.io as fio; path = sys.argv[1] + '/captif_station0/20211011_aylesbury_dec_station_0.dat'",
        "fio.read_profile(path)"),
    "io.read_dma (ARES-G2)": (
        "import fricxr.io as fio; path = sys.argv[1] + '/ares_3m468mp/test_frequency_sweep_tts_ARES.txt'",
        "fio.read_dma(path)"),
    "surface.level (2^20 points)": (
        "import fricxr.surface as S; z = S.synthetic_profile(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, "
        "lambda2=93e-6, n=2**20, dx=1e-6, seed=1)",
        "S.level(z)"),
    "surface.hdc (2^20 points)": (
        "import fricxr.surface as S; z = S.level(S.synthetic_profile(D1=2.37, D2=2.14, xi_perp=310e-6, "
        "xi_par=2490e-6, lambda2=93e-6, n=2**20, dx=1e-6, seed=1))",
        "S.hdc(z)"),
    "surface.psd (2^20 points)": (
        "import fricxr.surface as S; z = S.level(S.synthetic_profile(D1=2.37, D2=2.14, xi_perp=310e-6, "
        "xi_par=2490e-6, lambda2=93e-6, n=2**20, dx=1e-6, seed=1))",
        "S.psd(z)"),
    "surface.fit_bifractal": (
        "import fricxr.surface as S; h = S.hdc(S.level(S.synthetic_profile(D1=2.37, D2=2.14, xi_perp=310e-6, "
        "xi_par=2490e-6, lambda2=93e-6, n=2**18, dx=1e-6, seed=1)))",
        "S.fit_bifractal(h)"),
    "surface.synthetic_profile (2^18)": (
        "import fricxr.surface as S",
        "S.synthetic_profile(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93e-6, n=2**18, dx=1e-6, "
        "seed=1)"),
    "dma.shift_factors (ARES-G2)": (
        "import fricxr.dma as D, fricxr.io as fio; "
        "sw = fio.read_dma(sys.argv[1] + '/ares_3m468mp/test_frequency_sweep_tts_ARES.txt')",
        "D.shift_factors(sw[['storage_modulus', 'loss_modulus']], reference_temperature=20.0)"),
    "dma.fit_prony (virtual-lab master curve)": (
        "import fricxr.dma as D; mc = D.synthetic_compound(450.0, 0.6, 1.2e6); "
        "mc = D.evaluate(mc, np.logspace(-4, 8, 97))",
        "D.fit_prony(mc)"),
    "friction.simulate (5 x 2 x 200)": (
        "import fricxr.friction as F, fricxr.dma as D; mat = D.busse2010_series(); "
        "surf = fricxr.datasets.load('busse2010_surfaces'); v = np.logspace(-5, -1.5, 200)",
        "F.simulate(mat, surf, v, 12.3e3, b=10.0, temperature=20.0)"),
    "friction.persson (5 x 2 x 200)": (
        "import fricxr.friction as F, fricxr.dma as D, fricxr.surface as S; mat = D.busse2010_series(); "
        "road = S.bifractal_psd(fricxr.datasets.load('busse2010_surfaces'), np.logspace(2, 7, 101)); "
        "v = np.logspace(-5, -1.5, 200)",
        "F.persson(mat, road, v, 12.3e3, temperature=20.0)"),
    "friction.fit (10 pairs, wet and dry)": (
        "import fricxr.friction as F; from fricxr.datasets import virtual_lab as vl; "
        "lab = vl.load_virtual_lab() if hasattr(vl, 'load_virtual_lab') else None; "
        "import fricxr.dma as D; mat = D.busse2010_series(); surf = fricxr.datasets.load('busse2010_surfaces'); "
        "truth = fricxr.datasets.load('busse2010_friction_parameters'); v = np.logspace(-5, -1.5, 20); "
        "wet = F.simulate(mat, surf, v, 12.3e3, b=truth.b.fillna(6.0), temperature=20.0).mu_hys; "
        "dry = F.simulate(mat, surf, v, 12.3e3, b=truth.b.fillna(6.0), tau0=truth.tau0.fillna(2e4), "
        "vc=truth.vc.fillna(1e-3), temperature=20.0).mu; "
        "import xarray as xr; meas = xr.concat([wet, dry], dim=xr.DataArray(['wet', 'dry'], dims='condition'))",
        "F.fit(meas.rename('mu'), mat, surf, 12.3e3)"),
}


def run_case(setup, call, data, warm_up=False):
    code = (PRELUDE + ("fricxr.warm_up()\n" if warm_up else "") + setup + "\n"
            f"t = time.perf_counter(); {call}; t1 = time.perf_counter(); {call}; t2 = time.perf_counter(); "
            f"{call}; t3 = time.perf_counter()\n"
            "print(t1 - t, min(t2 - t1, t3 - t2))\n")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    out = subprocess.run([sys.executable, "-c", code, str(data)], env=env, capture_output=True, text=True)
    if out.returncode:
        return None, out.stderr.strip().splitlines()[-1]
    first, warm = map(float, out.stdout.split()[-2:])
    return (first, warm), None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--warm-up", action="store_true", help="call fricxr.warm_up() before each case (untimed)")
    args = ap.parse_args()
    print(f"{'function':42s} {'first [s]':>9s} {'warm [s]':>9s} {'first - warm [s]':>17s}")
    for name, (setup, call) in CASES.items():
        run_case(setup, call, DATA)                     # fills numba's cache where it is still empty
        runs = [run_case(setup, call, DATA, args.warm_up) for _ in range(args.repeat)]
        ok = [r for r, _ in runs if r is not None]
        if not ok:
            print(f"{name:42s} failed: {runs[0][1]}")
            continue
        first, warm = min(ok, key=lambda r: r[0] - r[1])
        print(f"{name:42s} {first:9.3f} {warm:9.3f} {first - warm:17.3f}")


if __name__ == "__main__":
    main()
