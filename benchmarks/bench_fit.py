"""Benchmark of the friction fit (issue 6): all 10 compound x substrate pairs, wet then dry.

Synthetic S0K-S8K master curves (THEORY.md §11.2, Table 3), Table 1 surfaces,
20 log-spaced velocities 0.01-30 mm/s at 12.3 kPa, Table 4 truth with 3 %
multiplicative noise. S0K on asphalt has no Table 4 entry; it borrows the
S2K asphalt values so that all 10 pairs are fitted. Target: < 5 s in total,
including the simulate call.

Baseline ("naive"): the same wet + dry fit of one pair with lmfit calling
``simulate`` inside the objective (no use of the linearity in b, A18, and of
the fixed contact solution, A17); its time per pair is scaled to 10 pairs.

Dry-only fits (issue 11): S4K on granite simulated at 25 velocities from
1 um/s to 1 m/s with the Table 4 values, 3 % noise, 20 seeds, fitted
without wet data (b profiled); recovery, interval coverage and time per fit.

Run: ``PYTHONPATH=$PWD /work/venv/bin/python benchmarks/bench_fit.py``
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import xarray as xr

from fricxr import constructors, schema
from fricxr.datasets import load
from fricxr.dma.synthetic import synthetic_compound
from fricxr.friction import fitting as F

P0 = 12.3e3
V = np.logspace(-5, np.log10(3e-2), 20)
T3 = load("busse2010_materials")                 # the chapter's tables, one bundled source
T4 = load("busse2010_friction_parameters")
SAMPLES = [str(x) for x in T3["sample"].values]
FILLER = T3["filler"].values
R, M, N = (T3[k].values for k in ("modulus_ratio_tsweep", "m", "n"))
#: (sample, substrate) -> b, tau0 [kPa], vc [mm/s]; S0K asphalt borrows S2K asphalt (no Table 4 value)
TABLE4 = {(smp, str(sub)): tuple(float(T4[k].sel(filler=f, substrate=sub).fillna(T4[k].sel(filler=20.0, substrate=sub)))
                                 * scale for k, scale in (("b", 1), ("tau0", 1e-3), ("vc", 1e3)))
          for f, smp in zip(FILLER, SAMPLES) for sub in T4["substrate"].values}


def da(values):
    return xr.DataArray(values, dims="filler", coords={"filler": ("filler", FILLER, {"units": "phr"}),
                                                       "sample": ("filler", SAMPLES)})


def surfaces():
    return load("busse2010_surfaces")


def measurement(basis, rng):
    subs = [str(s) for s in basis["substrate"].values]
    mu = np.zeros((2, 5, 2, V.size))
    for i, smp in enumerate(SAMPLES):
        for j, sub in enumerate(subs):
            b, t0, vc = TABLE4[(smp, sub)]
            m1 = basis["mu_hys"].isel(filler=i, substrate=j).values
            ac = basis["contact_area_ratio"].isel(filler=i, substrate=j).values
            mu[0, i, j] = b * m1
            mu[1, i, j] = F.friction_model(V, m1, ac, b, t0 * 1e3, vc * 1e-3, R[i], N[i], P0)[0]
    mu *= 1 + 0.03 * rng.standard_normal(mu.shape)
    ds = constructors.friction_dataset(V, mu, dims=("condition", "filler", "substrate", "velocity"),
                         coords={"condition": ["wet", "dry"], "filler": FILLER, "substrate": subs})
    return ds.assign_coords(sample=("filler", SAMPLES))


def naive_one_pair(material, surface, meas, i, j):
    """lmfit with simulate() inside the objective: b on wet, then tau0, vc on dry (one pair)."""
    import lmfit
    from fricxr.friction.dik.model import simulate

    mat, surf = material.isel(filler=[i]), surface.isel(substrate=[j])
    wet = meas["mu"].isel(condition=0, filler=i, substrate=j).values
    dry = meas["mu"].isel(condition=1, filler=i, substrate=j).values
    calls = [0]

    def run(**kw):
        calls[0] += 1
        return simulate(mat, surf, V, P0, modulus_ratio=R[i], n=N[i], **kw).isel(filler=0, substrate=0)

    def r_wet(p):
        return np.log(wet) - np.log(run(b=p["b"].value)["mu"].values)

    pw = lmfit.Parameters()
    pw.add("b", value=10.0, min=0.0)
    b = lmfit.minimize(r_wet, pw).params["b"].value

    def r_dry(p):
        return np.log(dry) - np.log(run(b=b, tau0=p["tau0"].value, vc=10 ** p["lvc"].value)["mu"].values)

    pd = lmfit.Parameters()
    pd.add("tau0", value=3e4, min=0.0)
    pd.add("lvc", value=-3.0, min=-9.0, max=0.0)
    res = lmfit.minimize(r_dry, pd)
    return b, res.params["tau0"].value, 10 ** res.params["lvc"].value, calls[0]


def main():
    rng = np.random.default_rng(0)
    t0 = time.perf_counter()
    material = synthetic_compound(da(R), da(M))
    surface = surfaces()
    t_mat = time.perf_counter() - t0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        basis = F.simulate_basis(material, surface, V, P0)
    meas = measurement(basis, rng)

    # the timed run: simulate + fit, everything from the labelled API (best and median of 5)
    F.fit(meas, pressure=P0, basis=basis, modulus_ratio=da(R), n=da(N))  # warm-up (imports, lmfit)

    def timed(fn, repeat=5):
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = fn()
            times.append(time.perf_counter() - t0)
        return result, min(times), float(np.median(times))

    out, t_total, t_total_med = timed(lambda: F.fit(meas, material, surface, P0, modulus_ratio=da(R), n=da(N)))
    _, t_sim, _ = timed(lambda: F.simulate_basis(material, surface, V, P0))
    _, t_fit, _ = timed(lambda: F.fit(meas, pressure=P0, basis=basis, modulus_ratio=da(R), n=da(N)))
    out_b, t_band, _ = timed(lambda: F.fit(meas, pressure=P0, basis=basis, modulus_ratio=da(R), n=da(N), band=0.95))

    print(f"material (5 synthetic compounds): {t_mat:.3f} s")
    print(f"fit(): simulate 5 x 2 x {V.size} + 20 fits (10 pairs wet then dry): best {t_total:.3f} s, "
          f"median {t_total_med:.3f} s (target < 5 s)")
    print(f"  simulate alone {t_sim:.3f} s; fits alone {t_fit:.3f} s; fits with the 95 % band {t_band:.3f} s")
    print(f"{'pair':<14}{'b':>8}{'tau0/kPa':>10}{'vc/(mm/s)':>11}   truth b, tau0, vc   flags(wet,dry)")
    for i, smp in enumerate(SAMPLES):
        for j, sub in enumerate(["granite", "asphalt"]):
            c = out.isel(filler=i, substrate=j)
            b, t, vc = TABLE4[(smp, sub)]
            print(f"{smp + ' ' + sub:<14}{float(c['b']):8.3g}{float(c['tau0']) / 1e3:10.4g}{float(c['vc']) * 1e3:11.3g}"
                  f"   {b:g}, {t:g}, {vc:g}   {tuple(int(x) for x in c['fit_flag'].values)}")

    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nb, nt, nv, calls = naive_one_pair(material, surface, meas, 2, 0)
    t_naive = time.perf_counter() - t0
    c = out.isel(filler=2, substrate=0)
    print(f"naive baseline (simulate inside the lmfit objective), S4K granite: {t_naive:.3f} s, {calls} simulate calls; "
          f"b {nb:.4g} vs {float(c['b']):.4g}, tau0 {nt:.4g} vs {float(c['tau0']):.4g} Pa, vc {nv:.4g} vs {float(c['vc']):.4g} m/s")
    print(f"naive scaled to 10 pairs: {10 * t_naive:.2f} s; ratio naive/fricxr (median) = {10 * t_naive / t_total_med:.0f}x")
    assert out_b["mu_lower"].notnull().any()
    dry_only(material, surface)
    return t_total


def dry_only(material, surface, seeds=20):
    """Dry-only fit of S4K on granite: b, tau0, vc recovered without wet data (b profiled)."""
    from fricxr.friction.dik.model import simulate

    v = np.logspace(-6, 0, 25)
    i = SAMPLES.index("S4K")
    b, t0, vc = TABLE4[("S4K", "granite")]
    t0, vc = t0 * 1e3, vc * 1e-3
    mat, surf = material.isel(filler=i), surface.sel(substrate="granite")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mu = simulate(mat, surf, v, P0, b=b, tau0=t0, vc=vc, modulus_ratio=R[i], n=N[i])["mu"].values
        basis = F.simulate_basis(mat, surf, v, P0)
    rng = np.random.default_rng(11)
    rel, hits, times = [], np.zeros(4), []
    for _ in range(seeds):
        meas = constructors.friction_dataset(v, (mu * (1 + 0.03 * rng.standard_normal(v.size)))[None], dims=("condition", "velocity"),
                               coords={"condition": ["dry"]})
        t = time.perf_counter()
        out = F.fit(meas, pressure=P0, basis=basis, modulus_ratio=R[i], n=N[i])
        times.append(time.perf_counter() - t)
        ci = F.confidence_intervals(out)
        rel.append((float(out["b"]) / b - 1, float(out["tau0"]) / t0 - 1, float(out["vc"]) / vc))
        hits += [float(ci["b_lower"]) <= b <= float(ci["b_upper"]), float(ci["tau0_lower"]) <= t0 <= float(ci["tau0_upper"]),
                 float(ci["vc_lower"]) <= vc <= float(ci["vc_upper"]),
                 float(out["b_profile_lower"]) <= b <= float(out["b_profile_upper"])]
    rel = np.array(rel)
    ratio = np.maximum(rel[:, 2], 1 / rel[:, 2])
    print(f"dry-only S4K granite ({seeds} seeds, 3 % noise, 25 points 1e-6..1 m/s): "
          f"|b err| max {np.abs(rel[:, 0]).max():.1%} (median {np.median(np.abs(rel[:, 0])):.1%}), "
          f"|tau0 err| max {np.abs(rel[:, 1]).max():.1%}, vc factor max {ratio.max():.2f}; "
          f"95 % coverage b/tau0/vc/b-profile {tuple(int(h) for h in hits)} of {seeds}; "
          f"median {np.median(times) * 1e3:.0f} ms per fit")


if __name__ == "__main__":
    main()
