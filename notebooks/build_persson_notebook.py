"""Write notebooks/05_dik_and_persson.ipynb (outputs stripped).

    python notebooks/build_persson_notebook.py

The same road and the same compound through the DIK model and Persson's
theory; tests/test_notebooks.py executes it.
"""

from __future__ import annotations

from build_notebooks import code, md, write_notebook


CELLS = [
    md("""
# 5 · One road, one compound, two theories: DIK and Persson

The DIK (Klüppel) model and Persson's theory both predict the hysteresis
friction of rubber on a rough road from the compound's viscoelasticity and the
road's roughness, but they describe the road differently and treat the contact
differently (THEORY.md §16). Here the **synthetic** virtual-laboratory asphalt
and the S4K compound go through both.

| | DIK model (THEORY.md §4–7) | Persson (THEORY.md §16) |
|---|---|---|
| road | bifractal descriptors D1, D2, ξ⊥, ξ∥, λ2 from the HDC, summit parameter s | isotropic 2-D power spectrum C(q) and a cut-off q1 |
| compound | master curve (Prony) | the same master curve, E = 3G |
| contact | Greenwood–Williamson summits, load balance, cut-off λ_min | P(q) = erf(1/(2√G(q))), no free parameter |
| friction | μ_Hys with a fitted excitation depth b | μ_visc, no fitted factor |
"""),
    code("""
import warnings
import numpy as np
import xarray as xr
import matplotlib.pyplot as plt
import fricxr
from fricxr.datasets import virtual_lab

warnings.simplefilter("ignore", fricxr.FricxrWarning if hasattr(fricxr, "FricxrWarning") else Warning)
compound = virtual_lab.materials().sel(filler=40.0)          # S4K, shear Prony series at 20 degC
profiles = fricxr.datasets.load("virtual_lab_profiles").sel(substrate="asphalt")[["height"]]
velocity = virtual_lab.VELOCITIES                            # 0.01 ... 30 mm/s
pressure = virtual_lab.PRESSURE                              # 12.3 kPa
float(profiles.height.std()) * 1e6, profiles.sizes
"""),
    md("""
## What each theory needs from the profiles

The DIK model needs the HDC and its bifractal fit; Persson's theory needs the
power spectrum. A profilometer gives a **profile** PSD (1-D); for an isotropic
road the areal PSD follows exactly by the inverse Abel transform
(`fricxr.surface.psd_2d`).
"""),
    code("""
hdc = fricxr.surface.hdc(profiles)
descriptors = fricxr.surface.fit_bifractal(hdc)
descriptors["s"] = 1.25                                      # Table 1
profile_psd = fricxr.surface.psd(profiles, bins=10)
areal_psd = fricxr.surface.psd_2d(profile_psd)               # exact for an isotropic surface
model_psd = fricxr.surface.bifractal_psd(descriptors, areal_psd.wavenumber.values)
ax = fricxr.plot.persson.power_spectrum(areal_psd, label="from the profiles (Abel)")
ax.plot(model_psd.wavenumber, model_psd.psd, "--", label="from the descriptors (bifractal_psd)")
ax.legend()
{k: round(float(descriptors[k]), 6) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2")}
"""),
    md("""
## Predictions

DIK with the virtual laboratory's generating b of S4K on asphalt (Table 4's 4.5, which
on the profiles' own descriptors keeps its wet μ in the measured order,
datasets/virtual_lab/SOURCE.md); Persson with the
measured spectrum up to its last wavenumber (q1 ≈ 1.4·10⁶ 1/m, near the
profiler's resolution π/Δx = 1.6·10⁶ 1/m), where the rms slope reaches about
1.2. (The Abel inversion finds no areal power at the few lowest wavenumbers,
where the profile PSD still rises: `psd_2d` warns and sets them to 0.)
"""),
    code("""
b = float(virtual_lab.generating_parameters()["b"].sel(filler=40.0, substrate="asphalt"))
dik = fricxr.friction.simulate(compound, descriptors, velocity, pressure, b=b)
per = fricxr.friction.persson(compound, areal_psd, velocity, pressure, temperature=20.0, detail=True)
per_model = fricxr.friction.persson(compound, model_psd, velocity, pressure, temperature=20.0)
wet = fricxr.datasets.load("virtual_lab_friction")["mu"].sel(condition="wet", filler=40.0, substrate="asphalt")
axes = fricxr.plot.persson.theories(per, dik, measured=wet)
axes[0].plot(velocity * 1e3, per_model.mu_visc, "--", label="PSD from the descriptors")
axes[0].legend(fontsize=7)
print(f"rms slope up to q1: {float(per.rms_slope):.2f}; flags: "
      f"{fricxr.friction.PERSSON_FLAGS.names_of(int(per.persson_flags.max()))}")
"""),
    code("""
table = fricxr.friction.compare_theories(dik, per, velocities=(1e-5, 1e-3, 3e-2))
table.to_dataframe()[["mu_dik", "mu_persson", "mu_ratio", "contact_area_dik", "contact_area_persson"]]
"""),
    md("""
## Where the contact forms

Persson's P(q) says how much of the nominal area is still in contact when the
roughness up to wavenumber q is included; G(q) grows with the mean-square
stress fluctuation. The friction comes mostly from the large q, so the cut-off
q1 matters (here the last wavenumber of the measured spectrum).
"""),
    code("""
fricxr.plot.persson.contact(per.isel(velocity=[0, 9, 18]))
for q1 in (1e5, 3e5, 1e6):
    r = fricxr.friction.persson(compound, areal_psd, [1e-3], pressure, temperature=20.0, q1=q1)
    print(f"q1 = {q1:.0e} 1/m: mu_visc(1 mm/s) = {float(r.mu_visc.squeeze()):.3f}, "
          f"P(q1) = {float(r.contact_area_ratio.squeeze()):.4f}")
"""),
    md("""
## Persson's options at road speeds: measured curve as given, flash heating, q1 from a slope, Payne softening

A tyre lab's Persson program evaluates the *measured* master curve directly
(no Prony refit), heats the contact spots (flash temperature, Persson 2006),
chooses q1 from a target rms slope and softens the filled compound with the
strain of each scale (THEORY.md §16.6–16.8). Here the S4K master curve is used
as a table (its sampled points, monotone log-log interpolation), at a
tyre-like 0.3 MPa from 1e-5 to 30 m/s; `material_deviation` says how far the
representation departs from the data at the frequencies sampled.
"""),
    code("""
from fricxr.friction.persson.strain_softening import kraus_softening

f = np.logspace(-4, 9, 105)
ev = fricxr.dma.evaluate(compound, f)                          # stands in for a measured table
master = fricxr.constructors.master_curve_dataset(f, ev.storage_modulus.values, ev.loss_modulus.values,
                                    reference_temperature=20.0)
fast = np.logspace(-5, np.log10(30.0), 30)
variants = {
    "basic": {},
    "flash temperature": {"flash_temperature": True},
    "q1 at h'_rms = 0.5": {"q1_from_slope": 0.5},
    "Kraus softening": {"strain_softening": kraus_softening()},
    "all three": {"flash_temperature": True, "q1_from_slope": 0.5, "strain_softening": kraus_softening()},
}
fig, (ax_mu, ax_t) = plt.subplots(1, 2, figsize=(11, 4))
results = {}
for label, kw in variants.items():
    r = fricxr.friction.persson(master, areal_psd, fast, 0.3e6, temperature=20.0, **kw)
    results[label] = r
    ax_mu.semilogx(fast, r.mu_visc.squeeze(), label=label)
    if "flash_temperature" in r:
        ax_t.semilogx(fast, r.flash_temperature.squeeze(), label=label)
ax_mu.set(xlabel="v [m/s]", ylabel="mu_visc"); ax_mu.legend(fontsize=8)
ax_t.set(xlabel="v [m/s]", ylabel="flash temperature T(q1) [degC]"); ax_t.legend(fontsize=8)
{k: round(float(r.mu_visc.squeeze()[-1]), 3) for k, r in results.items()}, \
    float(results["basic"].material_deviation)
"""),
    md("""
Heating changes nothing at 1e-5 m/s and lowers μ where the spots get hot
(the maximum moves to lower velocity and μ falls beyond it); softening lowers
|E|, so P(q) and μ change with the strain ½ h′_rms(q) of each scale; a
smaller q1 drops the contribution of the finest roughness.
"""),
    md("""
## Where they differ

* **Magnitude.** With the chapter's parameters the DIK μ_Hys is about ten times
  Persson's μ_visc on this road (μ_visc ≈ 0.07–0.5, the order of measured wet
  rubber friction): the excitation depth b is a free factor fitted to measured
  friction, while Persson's theory has none.
* **Velocity dependence.** Both rise with velocity as the excitation
  frequencies q v climb the glass-transition flank of the compound; Persson's
  integrates every wavenumber up to q1 with the weight q³C(q)P(q), DIK only the
  band between λ_min and ξ∥ of its velocity-frame spectrum.
* **Contact area.** DIK's A_c/A_0 comes from summit statistics at the cut-off
  λ_min, Persson's P(q1) from the elastic stress distribution; both are a
  fraction of a percent at 12.3 kPa, and both fall as the compound stiffens
  with velocity.
* **Roughness description.** The bifractal descriptors and the measured PSD
  agree on the slopes that dominate friction, so the two Persson curves
  (measured PSD, PSD from the descriptors) lie close together.
"""),
    md("""
## The gap: the chapter's load balance or Persson's mean separation

The DIK gap d comes from a load balance implied by the chapter's equations
(`closure="chapter"`, THEORY.md §4.5), which behaves as if the rubber were far
too soft. `closure="persson"` takes d from Persson's mean interfacial
separation ū(σ0) (`fricxr.friction.mean_separation`, Yang & Persson's γ = 0.45)
on the descriptors' PSD, which gives 0.93–1.24 times the exact mean separation
of boundary-element contact on synthetic Table 1 surfaces (up to 1.5 at the lightest
contact on other realisations, THEORY.md §15). Steps 5–8 of the model are unchanged.
"""),
    code("""
sigma = float(descriptors.xi_perp) / np.sqrt(2)
load = xr.DataArray([3e3, 12.3e3, 50e3], dims="pressure", attrs={"units": "Pa"})
sep = fricxr.friction.mean_separation(model_psd, 10e6, load, gamma=0.45)
print("u_bar/sigma at E = 10 MPa:", (sep.mean_separation / sigma).round(2).values,
      " stiffness [MPa/mm]:", (sep.contact_stiffness * 1e-9).round(3).values)
for closure in ("chapter", "persson"):
    ds = fricxr.friction.simulate(compound, descriptors, velocity, pressure, b=b, temperature=20.0, closure=closure)
    fast = ds.isel(velocity=-1)
    print(f"closure={closure}: d/sigma = {float(fast.t):.2f}, mu_hys(30 mm/s) = {float(fast.mu_hys):.3f}, "
          f"A_c/A0 = {float(fast.contact_area_ratio):.2e}, eq13_residual = {float(fast.eq13_residual):.3g}")
"""),
    md("""
With the physical gap the profile reaches far less deeply into the rubber, and
μ_Hys with the same b falls by one to two orders of magnitude: the chapter's b
was fitted on top of the too-soft closure. THEORY.md §15 lists what this leaves
unexplained.
"""),
]


def main() -> None:
    write_notebook("05_dik_and_persson.ipynb", CELLS)


if __name__ == "__main__":
    main()
