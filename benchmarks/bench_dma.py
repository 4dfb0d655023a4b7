"""Benchmark: automatic TTS shifting with fricxr vs the PyPI packages mastercurves and pyvisco.

Run in a venv with the peers:  python3 -m venv /tmp/venv-bench-dma &&
/tmp/venv-bench-dma/bin/pip install -e . mastercurves pyvisco && /tmp/venv-bench-dma/bin/python benchmarks/bench_dma.py

Data (../shared/datasets/external, or $FRICXR_EXTERNAL_DATA):
* Eplexor master specimen: the isotherms rebuilt from the Eplexor master file (every point is a_T f
  with f on the 0.1-100 Hz grid); reference = the Eplexor software's shift list (Tref 25 degC).
* Eplexor verification raw sweep; reference = pyvisco's verification shift table (Tref -5 degC).
* TA ARES-G2 (3M 468MP); no published reference: rms differences between the methods are shown.
* Ragged polyisoprene-like export (tests/dma/data/polyisoprene_ragged.csv): 11 isotherms, one frequency grid
  each (8-14 points), known WLF truth, vertical (Arrhenius) shifts in the data; fricxr with vertical shifts on,
  mastercurves with a vertical Multiply transform, pyvisco horizontal only (it has no vertical shifts).

All methods shift the storage modulus (what the references did); fricxr also with its default
(storage, loss, tan delta) on ARES.  mastercurves gets wide bounds (1e-6..1e2 per neighbour step
instead of its default 1e-2..1, which caps each step at 2 decades).
"""

from __future__ import annotations

import io as _io
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

import fricxr.dma as dma
from fricxr import schema
from fricxr.io import read_dma, read_master_curve, read_shift_table

ROOT = Path(os.environ.get("FRICXR_EXTERNAL_DATA", Path(__file__).resolve().parents[2] / "shared" / "datasets" / "external"))
RAGGED = Path(__file__).resolve().parents[1] / "tests" / "dma" / "data" / "polyisoprene_ragged.csv"


def datasets():
    ep = ROOT / "pyvisco-eplexor-tts"
    m_path = ep / "examples" / "freq_Eplexor_master.xls"
    ref = read_shift_table(m_path)
    yield "Eplexor master specimen", dma.unshift(read_master_curve(m_path), ref, np.logspace(-1, 2, 10)), 25.0, ref
    ver = read_dma(ep / "verification" / "freq_raw" / "freq_Eplexor_raw.xls")
    vref = read_shift_table(ep / "verification" / "freq_raw" / "freq_Eplexor_raw__shift_factors.csv")
    yield "Eplexor verification raw", ver, -5.0, vref
    yield "ARES-G2 468MP", read_dma(ROOT / "hermes-3m468mp-ares-tts" / "test_frequency_sweep_tts_ARES.txt"), 20.0, None
    ragged = read_dma(RAGGED)
    truth = dma.wlf_log_aT(ragged.temperature.values, 6.0, 120.0, 0.0)
    yield "ragged polyisoprene", ragged, 0.0, xr.Dataset({"log_aT": ("temperature", truth)},
                                                         coords={"temperature": ragged.temperature.values})


def _isotherms(sweeps):
    T = sweeps.temperature.values
    f = sweeps.frequency.values
    S = sweeps.storage_modulus.transpose("temperature", "frequency").values
    L = sweeps.loss_modulus.transpose("temperature", "frequency").values
    for k in range(T.size):
        ok = np.isfinite(S[k]) & (S[k] > 0) & np.isfinite(L[k]) & (L[k] > 0)
        yield T[k], f[ok], S[k, ok], L[k, ok]


def run_fricxr(sweeps, tref, quantities=("storage",), vertical=False):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sh = dma.shift_factors(sweeps, tref, quantities=quantities, vertical=vertical)
    return sh.log_aT.values


def run_mastercurves(sweeps, tref, vertical=False):
    from mastercurves import MasterCurve
    from mastercurves.transforms import Multiply

    xs, ys, states = [], [], []
    for T, f, S, _ in _isotherms(sweeps):
        xs.append(np.log(f)), ys.append(np.log(S)), states.append(float(T))
    mc = MasterCurve()
    mc.add_data(xs, ys, states)
    mc.add_htransform(Multiply(bounds=(1e-6, 1e2), scale="log"))
    if vertical:
        mc.add_vtransform(Multiply(scale="log"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mc.superpose()
        mc.change_ref(float(tref))
    return np.log10(np.asarray(mc.hparams[0], dtype=float))


def run_pyvisco(sweeps, tref):
    from pyvisco import load, master

    modul = "E" if sweeps.attrs.get("deformation") == "tensile" else "G"
    rows = [f"f,{modul}_stor,{modul}_loss,T,Set", "Hz,MPa,MPa,C,-"]
    for k, (T, f, S, L) in enumerate(_isotherms(sweeps)):
        rows += [f"{a:.10g},{b / 1e6:.10g},{c / 1e6:.10g},{T:.6g},{k}" for a, b, c in zip(f, S, L)]
    data = ("\n".join(rows) + "\n").encode()
    with warnings.catch_warnings(), _quiet():
        warnings.simplefilter("ignore")
        df_raw, _, _ = load.user_raw(data, "freq", modul)
        df_aT, _ = master.get_aT(df_raw, round(tref))
    return df_aT["log_aT"].values.astype(float)


class _quiet:
    def __enter__(self):
        self._out = sys.stdout
        sys.stdout = _io.StringIO()

    def __exit__(self, *exc):
        sys.stdout = self._out


def timed(fn, *args, repeat=1):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - t)
    return out, best


def rms(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.sqrt(np.mean((a[ok] - b[ok]) ** 2))) if ok.any() else np.nan


def main():
    print(f"{'data set':26s} {'method':24s} {'time [s]':>9s} {'rms vs ref [dec]':>17s} {'rms vs fricxr':>14s}")
    summary = []
    for name, sweeps, tref, ref in datasets():
        ref_vals = None if ref is None else ref.log_aT.interp(temperature=sweeps.temperature).values
        ragged = name.startswith("ragged")
        fx, t_fx = timed(run_fricxr, sweeps, tref, repeat=3)
        results = [("fricxr (storage)", fx, t_fx)]
        if ref is None or ragged:
            run_fricxr(sweeps, tref, ("storage", "loss", "tan_delta"), ragged)      # warm
            fx_all, t_all = timed(run_fricxr, sweeps, tref, ("storage", "loss", "tan_delta"), ragged, repeat=5)
            results.append(("fricxr (G', G'', tan d" + (", vertical)" if ragged else ")"), fx_all, t_all))
        peers = (("mastercurves (wide" + (", vertical)" if ragged else ")"), lambda *a: run_mastercurves(*a, ragged)),
                 ("pyvisco", run_pyvisco))
        for label, fn in peers:
            try:
                vals, t = timed(fn, sweeps, tref)
            except Exception as exc:  # a peer failing is a result too
                print(f"{name:26s} {label:24s} failed: {type(exc).__name__}: {exc}")
                continue
            results.append((label, vals, t))
        for label, vals, t in results:
            r_ref = rms(vals, ref_vals) if ref_vals is not None else np.nan
            print(f"{name:26s} {label:24s} {t:9.3f} {r_ref:17.3f} {rms(vals, fx):14.3f}")
        times = {label: t for label, _, t in results}
        refs = {label: (rms(v, ref_vals) if ref_vals is not None else np.nan) for label, v, _ in results}
        summary.append((name, times, refs))
    print("\nratios (peer time / fricxr time; rms vs reference: fricxr / peer, < 1 means fricxr is closer)")
    for name, times, refs in summary:
        main = [k for k in times if k.startswith("fricxr (G'")]
        fx_label = main[0] if main and name.startswith("ragged") else "fricxr (storage)"
        base = times[fx_label]
        for label in [k for k in times if not k.startswith("fricxr")]:
            if label in times:
                q = refs[fx_label] / refs[label] if np.isfinite(refs[label]) else np.nan
                print(f"  {name:26s} {label:20s} speed-up x{times[label] / base:8.1f}   rms ratio {q:6.2f}")


if __name__ == "__main__":
    main()
