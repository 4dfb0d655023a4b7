"""The timed cases of :mod:`benchmarks.run`, one per fresh interpreter.

``python benchmarks/_cases.py CASE`` runs one case on whichever fricxr the
interpreter imports (the runner sets ``PYTHONPATH`` to the checkout being timed,
so the same case code times today's and the previous code) and prints one JSON
object of named wall times [s] (and counts).  Every case uses only the public
API both versions share.  Times inside one process are the fastest of a few
calls; the runner takes medians over processes.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from _timing import best_time  # the script's folder is on sys.path

warnings.simplefilter("ignore")
P0 = 12.3e3


def _best(fn, repeat=3):
    return best_time(fn, repeat)


def _data():
    import fricxr

    return Path(fricxr.__file__).resolve().parents[1] / "datasets"


def _series():
    import fricxr
    from fricxr.dma.synthetic import busse2010_series

    return busse2010_series(), fricxr.datasets.load("busse2010_surfaces")


def first_call():
    """First against warm call of simulate and persson (5 compounds x 2 substrates x 200 velocities)."""
    import fricxr
    import fricxr.friction as F

    mat, surf = _series()
    road = fricxr.surface.bifractal_psd(surf, np.logspace(2, 7, 101))
    v = np.logspace(-5, -1.5, 200)
    out = {}
    for name, call in (("simulate", lambda: F.simulate(mat, surf, v, P0, b=10.0, temperature=20.0)),
                       ("persson", lambda: F.persson(mat, road, v, P0, temperature=20.0))):
        t = time.perf_counter()
        call()
        out[f"{name}_first"] = time.perf_counter() - t
        out[f"{name}_warm"] = _best(call, 2)
    return out


def _first(name):
    """First against warm call of one function in a fresh process (5 compounds x 2 substrates x 200 velocities)."""
    import fricxr
    import fricxr.friction as F

    mat, surf = _series()
    v = np.logspace(-5, -1.5, 200)
    if name == "simulate":
        call = lambda: F.simulate(mat, surf, v, P0, b=10.0, temperature=20.0)  # noqa: E731
    else:
        road = fricxr.surface.bifractal_psd(surf, np.logspace(2, 7, 101))
        call = lambda: F.persson(mat, road, v, P0, temperature=20.0)  # noqa: E731
    t = time.perf_counter()
    call()
    return {"first": time.perf_counter() - t, "warm": _best(call, 2)}


def first_simulate():
    return _first("simulate")


def first_persson():
    return _first("persson")


def flash():
    """Persson with and without the flash temperature, 5 x 2 x 200 velocities over 1e-5 ... 30 m/s."""
    import fricxr
    from fricxr.friction import persson

    mat, surf = _series()
    road = fricxr.surface.bifractal_psd(surf, np.logspace(2, 6, 81))
    v = np.logspace(-5, np.log10(30.0), 200)
    p0 = 0.3e6
    persson(mat, road, v, p0, temperature=20.0, flash_temperature=True)
    return {"isothermal": _best(lambda: persson(mat, road, v, p0, temperature=20.0)),
            "flash": _best(lambda: persson(mat, road, v, p0, temperature=20.0, flash_temperature=True))}


def dik_engine():
    """DIK simulate on 5 compounds x 2 substrates x 20 000 velocities (2e5 points): points per second."""
    from fricxr.friction import simulate

    mat, surf = _series()
    v = np.logspace(-6, 1, 20000)
    call = lambda: simulate(mat, surf, v, P0, b=10.0, tau0=2e4, vc=1e-3, temperature=20.0)  # noqa: E731
    ds = call()
    t = _best(call, 2)
    return {"seconds": t, "points": int(ds.mu.size), "points_per_s": ds.mu.size / t}


def figures():
    """The demo's stages: archives and figures (wall time of each step as the demo reports it)."""
    import contextlib
    import io
    import re

    from fricxr import pipeline

    err = io.StringIO()
    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        t = time.perf_counter()
        pipeline.run_demo(Path(tmp) / "out", quick="--quick" in sys.argv)
        total = time.perf_counter() - t
    steps = dict(re.findall(r"\] (.+?): done in ([0-9.]+) s", err.getvalue()))
    pick = lambda word: sum(float(s) for k, s in steps.items() if k.startswith(word))  # noqa: E731
    return {"demo": total, "figures": pick("figures"), "archives": pick("write netCDF")}


def tts():
    """Automatic TTS shifting of the real ARES-G2 export (20 isotherms, ragged) against mastercurves."""
    import fricxr.dma as dma
    from fricxr.io import read_dma

    sweeps = read_dma(_data() / "ares_3m468mp" / "test_frequency_sweep_tts_ARES.txt")
    dma.shift_factors(sweeps, 20.0)
    out = {"fricxr": _best(lambda: dma.shift_factors(sweeps, 20.0), 5)}
    try:
        from mastercurves import MasterCurve
        from mastercurves.transforms import Multiply
    except ImportError:
        return out
    xs, ys, states = [], [], []
    S = sweeps.storage_modulus.transpose("temperature", "frequency").values
    for k, T in enumerate(sweeps.temperature.values):
        ok = np.isfinite(S[k]) & (S[k] > 0)
        xs.append(np.log(sweeps.frequency.values[ok])), ys.append(np.log(S[k, ok])), states.append(float(T))

    def peer():
        mc = MasterCurve()
        mc.add_data(xs, ys, states)
        mc.add_htransform(Multiply(bounds=(1e-6, 1e2), scale="log"))
        mc.superpose()

    out["mastercurves"] = _best(peer, 1)
    return out


def surface_peers():
    """HDC of a 2^18-point profile and the areal PSD of a 512^2 map, fricxr against SurfaceTopography."""
    import fricxr.surface as S
    from fricxr import constructors

    z = S.level(S.synthetic_profile(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93e-6, n=2**18,
                                    dx=1e-6, seed=1))["height"].values
    prof = constructors.profile_dataset(z, dx=1e-6)
    m = S.synthetic_map(512, 1e-6, hurst=0.8, seed=512)
    S.hdc(prof), S.areal_psd(m)
    out = {"hdc": _best(lambda: S.hdc(prof)), "areal_psd": _best(lambda: S.areal_psd(m))}
    try:
        import SurfaceTopography as st
    except ImportError:
        return out
    line = st.UniformLineScan(z, z.size * 1e-6, periodic=False)
    out["hdc_st"] = _best(lambda: line.autocorrelation_from_profile(resampling_method=None, reliable=False), 2)
    topo = st.Topography(m["height"].values.T, (512e-6, 512e-6), periodic=False, unit="m")
    out["areal_psd_st"] = _best(lambda: topo.power_spectrum_from_area(window="hann", nb_points_per_decade=10))
    return out


def uncertainty():
    """Throughput along ``draw`` of fricxr.uncertainty.propagate against the engine on the same number of
    points (DIK with each source, Persson with surface draws): ratio of points per second (issue 30).
    Today's code only: the previous code has no uncertainty layer."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import bench_uncertainty

    return {case: ratio for case, _n, _engine, _propagated, ratio in bench_uncertainty.run(draws=1000, repeat=3)}


CASES = {f.__name__: f for f in (first_call, first_simulate, first_persson, flash, dik_engine, figures, tts, surface_peers,
                                 uncertainty)}

#: cases that time only today's code (the previous code lacks the capability)
TODAY_ONLY = {"uncertainty"}

if __name__ == "__main__":
    print(json.dumps(CASES[sys.argv[1]]()))
