"""Write notebooks/07_uncertainty_bands.ipynb (outputs stripped).

    python notebooks/build_uncertainty_notebook.py

The virtual laboratory's S4K end to end, with the band its inputs allow beside
its measurement; tests/test_notebooks.py executes it.
"""

from __future__ import annotations

from build_notebooks import code, md, write_notebook

CELLS = [
    md("""
# 7 · How far can the prediction move? μ(v) bands from the inputs' uncertainties

Every input of a friction prediction is uncertain: the master curve (its Prony
fit), the road's bifractal descriptors (the HDC fit) and the fitted b, τ0, v_c
(standard errors and correlations). `fricxr.uncertainty.propagate` draws each
of them along a `draw` dimension, runs the DIK model once over it and returns
quantiles beside the central curve (THEORY.md §17). Here the **synthetic**
virtual laboratory's S4K goes end to end — DMA sweeps → master curve, profiles
→ descriptors, wet and dry friction → b, τ0, v_c — and the band is put beside
the measurement it was fitted to and beside the curve that generated it.
"""),
    code("""
import warnings
import numpy as np
import xarray as xr
import matplotlib.pyplot as plt
import fricxr
from fricxr.datasets import virtual_lab
from fricxr.pipeline.stages import dma_stage, surface_stage, fit_stage
from fricxr.uncertainty import propagate, variance_shares, band

warnings.simplefilter("ignore", fricxr.errors.FricxrWarning)
sweeps = fricxr.datasets.load("virtual_lab_dma").sel(filler=[0.0, 40.0])      # S0K gives the horizontal shifts
dma = dma_stage(sweeps[["storage_modulus", "loss_modulus"]], horizontal_from={"filler": 0.0},
                wlf_range=(virtual_lab.WLF_LOWER_LIMIT, 60.0))
surf = surface_stage(fricxr.datasets.load("virtual_lab_profiles")[["height"]])
measured = fricxr.datasets.load("virtual_lab_friction").sel(filler=[40.0])
material = dma["prony"].sel(filler=[40.0])
descriptors = surf["descriptors"].assign(correlation=surf["bifractal"]["correlation"])
matp = dma["material_parameters"].sel(filler=[40.0])
at_20 = measured[["mu"]].assign_coords(temperature=xr.DataArray(20.0, attrs={"units": "degC"}))   # test temperature
fitted = fit_stage(at_20, material, descriptors, virtual_lab.PRESSURE,
                   modulus_ratio=matp["modulus_ratio_tsweep"], n=matp["n"])["fit"]
fitted[["b", "b_stderr", "tau0", "tau0_stderr", "log10_vc", "log10_vc_stderr"]].squeeze().to_dataframe().round(4)
"""),
    md("""
## The three sources and what they store

* master curve: the Prony fit's relative residuals set the level uncertainty of the moduli;
* surface: standard errors and correlations of D1, D2, ξ⊥, ξ∥, λ2 from the HDC fit, and of s;
* fit: b (wet) and τ0, log10 v_c (dry) with their standard errors and correlations.
"""),
    code("""
from fricxr.uncertainty import modulus_level_stderr
print("master-curve level:", float(modulus_level_stderr(material).squeeze()))
descriptors[[k for k in descriptors.data_vars if k.endswith("_stderr")]].to_dataframe().round(7)
"""),
    md("""
## The band beside the measurement

200 draws of all three sources, one engine call. The measurement is drawn with
its scatter (the virtual lab's 3 % noise) as error bars; the dashed line is the
curve that generated it.
"""),
    code("""
v = virtual_lab.VELOCITIES
result = propagate(material, descriptors, v, virtual_lab.PRESSURE, fitted, draws=200, seed=1, temperature=20.0)
dry = measured["mu"].sel(condition="dry")
ax = fricxr.plot.uncertainty.bands(result, dry, scatter=0.03)
for sub in result["substrate"].values:
    ax.plot(v, measured["true_mu"].sel(condition="dry", substrate=sub).squeeze(), "k--", lw=0.8)
ax.set_yscale("log")
lo, hi = band(result, 0.95)
truth = measured["true_mu"].sel(condition="dry")
for sub in result["substrate"].values:
    inside_truth = ((lo <= truth) & (truth <= hi)).sel(substrate=sub)
    inside_meas = ((lo <= dry) & (dry <= hi)).sel(substrate=sub)
    print(f"{sub}: 95 % band holds the generating curve at {int(inside_truth.sum())} of {v.size} velocities, "
          f"the measurement at {int(inside_meas.sum())} of {v.size}")
"""),
    md("""
The band is the uncertainty of the **curve**: a single measured point also
scatters by its own noise (3 % here), so measured points fall outside the band
more often than the generating curve does. Compare the band with measured
means, or widen it by the measurement scatter, before calling a difference
significant.

## Which input matters

One run per source (the same draws as in the joint run) gives each source's
share of the variance at every velocity; their sum over the joint variance
(`additivity`) says whether the sources act independently.
"""),
    code("""
shares = variance_shares(material, descriptors, v, virtual_lab.PRESSURE, fitted, draws=200, seed=1, temperature=20.0)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
for ax, sub in zip(axes, shares["substrate"].values):
    fricxr.plot.uncertainty.shares(shares, case={"substrate": sub}, ax=ax)
    ax.set_title(str(sub))
at = shares.sel(velocity=1e-3, method="nearest").squeeze()
for sub in at["substrate"].values:
    s = at.sel(substrate=sub)
    print(f"{sub} at {float(s.velocity) * 1e3:.2f} mm/s: " +
          ", ".join(f"{src} {100 * float(s.share.sel(source=src)):.0f} %" for src in s.source.values) +
          f"; additivity {float(s.additivity):.2f}")
"""),
    md("""
## What the band does not include

The DIK model's own approximations (its difference from Persson's theory is
larger than this band, notebook 5), the shape of the master curve beyond its
level, the WLF law away from the reference temperature, and correlations
between the sources: b, τ0 and v_c were fitted *with* the central master curve
and descriptors, so drawing all three sources double-counts part of the
uncertainty. THEORY.md §17.4 lists the assumptions.
"""),
]


def main() -> None:
    write_notebook("07_uncertainty_bands.ipynb", CELLS)


if __name__ == "__main__":
    main()
