"""Write the tutorial notebooks of notebooks/ (outputs stripped).

    python notebooks/build_notebooks.py

The notebooks are plain code and markdown cells kept here, so that a change of
API is one edit; tests/test_notebooks.py executes them. Each notebook collects its
key numbers in a dict ``results`` and its last cell prints them as one line
``RESULTS {json}``, which the test reads back and checks against the truth
(Table 1, Table 4, the generating laws of the virtual laboratory).
"""

from __future__ import annotations

import copy
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent


def md(text):
    return new_markdown_cell(text.strip())


def code(text):
    return new_code_cell(text.strip())


SETUP = code("""
import json
import warnings
import numpy as np
import xarray as xr
import matplotlib
import matplotlib.pyplot as plt
import fricxr
results = {}   # key numbers, printed by the last cell and checked by tests/test_notebooks.py
""")

RESULTS = code("""
print("RESULTS " + json.dumps(results))
""")

DMA = [
    md("""
# 1 · DMA sweeps to a master curve

From temperature/frequency sweeps to shift factors, WLF and Arrhenius laws, a
master curve, its Prony representation, the Williams–Ferry relaxation spectrum,
its flank slope *m* and the adhesion exponent *n* (THEORY.md §3). Two data sets:
a real TA ARES-G2 export (shear, an acrylic adhesive, through its glass
transition) and the **synthetic** virtual-laboratory S4K compound.
"""),
    SETUP,
    md("## A real instrument file\nThe reader masks the one negative loss-modulus point with a warning instead of dropping it."),
    code("""
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    ares = fricxr.datasets.load("ares_3m468mp")
print([str(w.message)[:120] for w in caught if issubclass(w.category, fricxr.DataQualityWarning)][:1])
ares
"""),
    code("""
shifts = fricxr.dma.shift_factors(ares, reference_temperature=20.0)
wlf = fricxr.dma.fit_wlf(shifts, temperature_range=(0, 150))
print(f"WLF at 20 degC: C1 = {float(wlf.C1):.2f} ± {float(wlf.C1_stderr):.2f}, C2 = {float(wlf.C2):.1f} ± {float(wlf.C2_stderr):.1f} K")
results.update(ares_C1=float(wlf.C1), ares_C2=float(wlf.C2), ares_flags=int(shifts.shift_flag.sum()),
               ares_log_aT=shifts.log_aT.values.tolist(), ares_temperature=shifts.temperature.values.tolist())
shifts[["log_aT", "log_aT_stderr", "overlap_residual"]].to_dataframe().head()
"""),
    code("""
master = fricxr.dma.master_curve(ares, shifts)
prony = fricxr.dma.fit_prony(master)
results.update(ares_decades=float(np.log10(master.frequency.max() / master.frequency.min())),
               ares_prony_rms_log=float(prony.attrs["fit_rms_log"]))
fricxr.plot.dma.master_curves(master, representation=prony);
"""),
    md("## The synthetic S4K compound: vertical shifts and the spectrum slope"),
    code("""
lab = fricxr.datasets.load("virtual_lab_dma")
s4k = lab.sel(filler=40.0)[["storage_modulus", "loss_modulus"]]
# the chapter's route: the unfilled compound's horizontal factors for all, vertical factors on top
# (a filled compound's flat loss curve makes a free horizontal + vertical shift of it alone ill-posed)
base = lab.sel(filler=0.0)[["storage_modulus", "loss_modulus"]].fricxr.shift_factors(20.0)
shifts4 = fricxr.dma.shift_factors(s4k, 20.0, vertical=True, fixed=base["log_aT"].values)
print("generating A_b' = 60 K, A_b'' = 120 K; recovered:",
      round(shifts4.attrs["arrhenius_slope_storage"], 1), round(shifts4.attrs["arrhenius_slope_loss"], 1))
rms = float(np.sqrt(((shifts4.log_aT - lab.true_log_aT) ** 2).mean()))
print(f"log aT rms error against the generating law: {rms:.4f} decades")
results.update(s4k_A_storage=shifts4.attrs["arrhenius_slope_storage"], s4k_A_loss=shifts4.attrs["arrhenius_slope_loss"],
               s4k_log_aT_rms=rms)
"""),
    code("""
master4 = fricxr.dma.master_curve(s4k, shifts4)
spectrum = fricxr.dma.relaxation_spectrum(master4)
m = fricxr.dma.spectrum_slope(spectrum)
n = fricxr.dma.adhesion_exponent(m)
print(f"m = {float(m):.3f}, n = {float(n):.3f}; E_inf/E_0 (T-sweep) = {float(fricxr.dma.modulus_ratio(s4k)):.0f}")
results.update(s4k_m=float(m), s4k_n=float(n), s4k_modulus_ratio=float(fricxr.dma.modulus_ratio(s4k)))
fricxr.plot.dma.relaxation_spectrum(spectrum, slope=m);
"""),
    md("Everything is a labelled Dataset with units, so it archives to netCDF and comes back unchanged:"),
    code("""
fricxr.io.to_netcdf(shifts4, "shifts_s4k.nc")
back = fricxr.open_dataset("shifts_s4k.nc")
xr.testing.assert_identical(back, shifts4)
results["roundtrip_identical"] = True
back.log_aT.attrs
"""),
    RESULTS,
]

SURFACE = [
    md("""
# 2 · A profile to roughness descriptors

Levelling, the exact height-difference correlation (HDC) with laser dropouts,
the PSD, the bifractal fit (D1, D2, ξ⊥, ξ∥, λ2) and the summit parameter *s*
(THEORY.md §2), on a real CAPTIF road profile and on a **synthetic** granite-like
profile with known descriptors.
"""),
    SETUP,
    code("""
road = fricxr.datasets.load("captif_station0")
print(road.attrs["trim_message"])
print(f"dropouts kept as NaN: {100 * float(road.height.isnull().mean()):.1f} %")
levelled = fricxr.surface.level(road)
results.update(captif_dropout_fraction=float(road.height.isnull().mean()), captif_points=int(road.sizes["x"]),
               captif_mean=float(levelled.height.mean()))
fricxr.plot.surface.profile(levelled);
"""),
    code("""
h = fricxr.surface.hdc(levelled)          # exact sums over valid pairs only
fit = fricxr.surface.fit_bifractal(h)
for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2"):
    print(f"{k:8s} = {float(fit[k]):.4g} ± {float(fit[k + '_stderr']):.2g}")
results.update({f"captif_{k}": float(fit[k]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2")})
results["captif_rms_height"] = float(levelled.height.std())
fricxr.plot.surface.hdc(h, fit);
"""),
    code("""
spec = fricxr.surface.psd(levelled)
results["psd_units"] = spec.psd.attrs["units"]   # one-sided 1-D PSD [m^3] (THEORY.md §16.1)
fricxr.plot.surface.psd(spec);
"""),
    md("## Recovering known descriptors\nA synthetic profile with the chapter's granite descriptors (Table 1):"),
    code("""
table1 = fricxr.datasets.load("busse2010_surfaces").sel(substrate="granite")
synthetic = fricxr.surface.synthetic_profile(float(table1.D1), float(table1.D2), float(table1.xi_perp),
                                             float(table1.xi_par), float(table1.lambda2), n=2**14, dx=4e-6, seed=1, lines=2)
got = synthetic.fricxr.level().fricxr.hdc().fricxr.fit_bifractal()
results.update({f"synthetic_{k}": float(got[k]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2")})
print(xr.Dataset({"recovered": got[["D1", "D2", "xi_perp", "xi_par", "lambda2"]].to_array(),
                  "Table 1": table1[["D1", "D2", "xi_perp", "xi_par", "lambda2"]].to_array()}).to_dataframe())
"""),
    code("""
sfit = fricxr.surface.fit_s_parameter(fricxr.surface.level(synthetic))
print(f"s = {float(sfit.s):.3f} (Gaussian synthetic heights; the chapter's real surfaces give 1.25)")
results["synthetic_s"] = float(sfit.s)
fricxr.plot.surface.distributions(sfit);
"""),
    RESULTS,
]

FRICTION = [
    md("""
# 3 · Simulating and fitting friction

The DIK model (THEORY.md §4–7) over a grid of compounds × substrates ×
velocities, then the parameter identification of §8: *b* from wet, τ0 and
v_c from dry friction. Material: the virtual laboratory's synthetic master curves for
S0K…S8K, built from Table 3 (THEORY.md §11.2; their choices are stated in
datasets/virtual_lab/SOURCE.md); surfaces: Table 1.
"""),
    SETUP,
    code("""
table3 = fricxr.datasets.load("busse2010_materials")
table4 = fricxr.datasets.load("busse2010_friction_parameters")
surfaces = fricxr.datasets.load("busse2010_surfaces")
# THEORY.md §11.2 spectra with Table 3's E_inf/E_0 and m, plateau loss and modulus rising with filler
from fricxr.datasets import virtual_lab
compounds = virtual_lab.materials()
velocity = np.logspace(-5, np.log10(3e-2), 16)            # 0.01-30 mm/s
sim = fricxr.friction.simulate(compounds, surfaces, velocity, 12.3e3, b=table4.b, tau0=table4.tau0,
                               vc=table4.vc, modulus_ratio=table3.modulus_ratio_tsweep, n=table3.n)
results.update(sim_total_minus_parts=float(abs(sim.mu - sim.mu_hys - sim.mu_adh).max()),
               sim_eq13_residual=float(abs(sim.eq13_residual).where(sim.flags == 0).max()),
               sim_area_falls_with_v=bool((sim.contact_area_ratio.diff("velocity") < 0).all()),
               sim_gap_rises_with_v=bool((sim.gap_distance.diff("velocity") > 0).all()),
               sim_wet_mu_max_30mm=float(sim.mu_hys.isel(velocity=-1).max()),
               sim_wet_mu_max_granite=float(sim.mu_hys.sel(substrate="granite").max()),
               sim_excitation_depth_s0k_mm=float(sim.excitation_depth.sel(filler=0.0, substrate="granite").min() * 1e3))
sim[["mu_hys", "mu_adh", "mu", "contact_area_ratio", "gap_distance"]]
"""),
    code("""
fricxr.plot.friction.friction_curves(sim);
"""),
    code("""
fricxr.plot.friction.contact_curves(sim);
"""),
    md("## Fitting measured curves\nThe bundled virtual-laboratory friction curves (SYNTHETIC, 3 % noise) were made with Table 4's τ0, v_c and its b, except on asphalt S6K and S8K, where smaller b keep the wet levels of the measured order (`true_b`, datasets/virtual_lab/SOURCE.md). The lab made them on the surface descriptors its own profiles give (`virtual_lab.friction_surfaces()`: the Gaussian profiles have s ≈ 1.0, not Table 1's 1.25), so the fit uses those. It should find the generating values again."),
    code("""
measured = fricxr.datasets.load("virtual_lab_friction")
with warnings.catch_warnings():
    warnings.simplefilter("ignore", fricxr.FitWarning)
    fitted = fricxr.friction.fit(measured[["mu"]], compounds, virtual_lab.friction_surfaces(), 12.3e3,
                                 modulus_ratio=table3.modulus_ratio_tsweep, n=table3.n)
ratio = fitted.b / measured.true_b                       # Table 4's b except asphalt S6K/S8K (the lab's anchors)
results.update(b_ratio=ratio.values.tolist(), tau0_ratio=(fitted.tau0 / table4.tau0).values.tolist())
ratio.round(3).to_pandas()
"""),
    code("""
fricxr.plot.fit.fit_overview(fitted);
"""),
    RESULTS,
]

COMPARE = [
    md("""
# 4 · Simulation beside measurement, compared by coordinate

A fit result holds the measurement (`mu`) and the simulation (`mu_simulated`,
`mu_hys`, `mu_adh`, `residual`) on the same coordinates, so comparisons are
ordinary xarray selections. Data: the **synthetic** virtual laboratory, two
compounds (40 and 80 phr) on both tracks.
"""),
    SETUP,
    code("""
from fricxr.datasets import virtual_lab
measured = fricxr.datasets.load("virtual_lab_friction").sel(filler=[40.0, 80.0])
materials = virtual_lab.materials().sel(filler=[40.0, 80.0])
with warnings.catch_warnings():
    warnings.simplefilter("ignore", fricxr.FitWarning)
    fitted = fricxr.friction.fit(measured[["mu"]], materials, virtual_lab.friction_surfaces(), 12.3e3)
fitted[["mu", "mu_simulated", "residual"]]
"""),
    md("One case, by label:"),
    code("""
case = fitted.sel(sample="S4K", substrate="granite", condition="dry") if "sample" in fitted.indexes else \\
       fitted.sel(filler=40.0, substrate="granite", condition="dry")
results["case_mu_minus_parts"] = float(abs(case.mu_simulated - case.mu_hys - case.mu_adh).max())
case[["mu", "mu_simulated", "mu_hys", "mu_adh"]].to_dataframe().head()
"""),
    md("The rms log-misfit of every case, and at one velocity across all compounds:"),
    code("""
rms = np.sqrt((np.log(fitted.mu / fitted.mu_simulated) ** 2).mean("velocity"))
print(rms.round(3).to_pandas() if rms.ndim == 2 else rms.round(3).to_dataframe(name="rms").unstack())
results["rms_log_misfit_max"] = float(rms.max())
results["b_ratio"] = (fitted.b / measured.true_b).values.tolist()
fitted.mu_simulated.sel(velocity=1e-3, method="nearest").sel(condition="wet").to_pandas()
"""),
    md("Parameters with uncertainties, and the archive round trip (values, standard errors, correlations, provenance):"),
    code("""
print(fitted[["b", "b_stderr", "tau0", "tau0_stderr", "vc", "vc_stderr"]].sel(substrate="asphalt").to_dataframe().round(4))
fricxr.io.to_netcdf(fitted, "fitted.nc")
back = fricxr.open_dataset("fitted.nc")
xr.testing.assert_identical(back, fitted)
results["roundtrip_identical"] = True
print(back.attrs["history"].splitlines()[-1])
"""),
    md("The same functions run on dask-chunked data (here the velocity axis) with the same result:"),
    code("""
import dask
table1 = fricxr.datasets.load("busse2010_surfaces")
v = xr.DataArray(np.logspace(-5, -1.5, 24), dims="velocity").chunk({"velocity": 8})
lazy = fricxr.friction.simulate(materials, table1, v, 12.3e3, b=10.0)
eager = fricxr.friction.simulate(materials, table1, v.compute(), 12.3e3, b=10.0)
results["dask_was_lazy"] = lazy.mu_hys.chunks is not None
results["dask_max_rel_diff"] = float((abs(lazy.mu_hys.compute() - eager.mu_hys) / eager.mu_hys).max())
print("dask == in-memory:", results["dask_max_rel_diff"])
"""),
    RESULTS,
]

NOTEBOOKS = {
    "01_dma_to_master_curve.ipynb": DMA,
    "02_profile_to_descriptors.ipynb": SURFACE,
    "03_simulate_and_fit_friction.ipynb": FRICTION,
    "04_compare_simulation_and_measurement.ipynb": COMPARE,
}


def write_notebook(name: str, cells) -> Path:
    """Write ``notebooks/<name>`` (outputs stripped, Python 3 kernel, cell ids by position so rebuilds are stable)."""
    cells = [copy.deepcopy(c) for c in cells]
    for i, cell in enumerate(cells):
        cell["id"] = f"cell-{i:02d}"
    nb = new_notebook(cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                            "language": "python"}})
    path = HERE / name
    nbformat.write(nb, path)
    print("wrote", path)
    return path


def main() -> None:
    """Write every notebook: the four tutorials here, 05 (Persson) and 06 (lab files) from their builders."""
    import build_lab_notebook
    import build_persson_notebook

    for name, cells in NOTEBOOKS.items():
        write_notebook(name, cells)
    build_persson_notebook.main()
    build_lab_notebook.main()


if __name__ == "__main__":
    main()
