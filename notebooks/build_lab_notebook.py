"""Write notebooks/06_lab_files_to_fitted_friction.ipynb (outputs stripped).

    python notebooks/build_lab_notebook.py

A lab's raw exports (the SYNTHETIC bundled lab example, datasets/lab_example/SOURCE.md)
through the readers, the DMA and surface stages to a dry-only friction fit;
tests/test_notebooks.py executes it and checks the RESULTS line against the truth.
"""

from __future__ import annotations

from build_notebooks import code, md, write_notebook


CELLS = [
    md("""
# 6 · From a lab's raw files to a fitted friction curve

Four text files as a tyre lab exports them (bundled, **synthetic**: see
`datasets/lab_example/SOURCE.md` for how they were made and the truth behind them):

* a tensile master curve of the tread compound (CP1252, a `#` comment header, no
  reference temperature written in it),
* its shift table with linear aT (the reference temperature is where aT = 1),
* a replica road profile in µm with a metadata preamble and a few dropouts,
* dry friction coefficients at 20 °C and 12.3 kPa, 0.01–25 m/s, as `log10 v [m/s]`, `mu`.

The readers need no keyword: encodings, headers, units and the reference temperature
are detected and recorded in `attrs`.
"""),
    code("""
import json
import numpy as np
import matplotlib.pyplot as plt
import fricxr
from fricxr.datasets import path

master = fricxr.io.read_master_curve(path("lab_master_curve"))
shifts = fricxr.io.read_shift_table(path("lab_shifts"))
profile = fricxr.io.read_profile(path("lab_profile"))
measured = fricxr.io.read_friction(path("lab_dry_friction"))
print(master.attrs["encoding"], master.attrs["deformation"], master.attrs["reference_temperature"], "degC:",
      master.attrs["reference_temperature_source"])
print(shifts.attrs["shift_column"], "|", shifts.attrs["reference_temperature_source"])
print(profile.attrs["meta_name"], "| dx =", profile.attrs["dx"], "m | dropouts:", profile.attrs["dropout_fraction"])
print(measured.attrs["velocity_column"])
"""),
    md("""
## The compound: Prony series with E∞/E0, m and n attached

`fit_prony` gives the Kramers–Kronig-consistent relaxation spectrum; `characterise`
attaches the modulus step E∞/E0, the flank slope m and the adhesion exponent n, which
the friction fit then takes from the material (THEORY.md §3.3, §3.4).
"""),
    code("""
material = fricxr.dma.characterise(fricxr.dma.fit_prony(master), master)
fricxr.plot.dma.master_curve(master, material)
{k: round(float(material[k]), 3) for k in ("modulus_ratio", "m", "n")}
"""),
    md("""
## The road: level, height-difference correlation, bifractal descriptors, s
"""),
    code("""
road = fricxr.surface.level(profile)
h = fricxr.surface.hdc(road)
surface = fricxr.surface.fit_bifractal(h)
surface["s"] = fricxr.surface.fit_s_parameter(road)["s"]
fricxr.plot.surface.hdc(h, surface)
{k: float(surface[k]) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
"""),
    md("""
## Dry friction alone: b, τ0 and v_c together

The test ran at 20 °C and 12.3 kPa (the file says so in its comment line, and
`read_friction` took both as the `temperature` and `pressure` coordinates); the master
curve is at 40 °C: the shift table carries the frequencies to the test temperature.
Without wet data the excitation-depth factor b is
found by profiling it (τ0 and v_c solved inside, THEORY.md §8); the profile is in the
result.
"""),
    code("""
print(float(measured.temperature), "degC,", float(measured.pressure), "Pa:", measured.pressure.attrs["source"])
fitted = fricxr.friction.fit(measured, material, surface, condition="dry", shifts=shifts)
print(fitted.attrs["b_method"], "| flags:", fricxr.friction.fitting.fit_flag_names(int(fitted.fit_flag.sel(condition="dry"))))
fig = fricxr.plot.fit.fit_overview(fitted)
fig, ax = plt.subplots(figsize=(5, 3.4))
ax.semilogx(fitted.b_grid, fitted.b_profile_chisqr, ".-")
ax.axvline(float(fitted.b), color="k", lw=0.8)
ax.axvspan(float(fitted.b_profile_lower), float(fitted.b_profile_upper), alpha=0.2)
ax.set(xlabel="b [1]", ylabel="χ² (τ0, v_c optimised)", title="profile of b")
ax.set_ylim(0, 10 * float(fitted.b_profile_chisqr.min()) + 1e-3);
"""),
    md("""
## Recovered vs. truth (`datasets/lab_example/SOURCE.md`)
"""),
    code("""
truth = {"b": 6.0, "tau0": 2.5e4, "vc": 0.1}
results = {k: float(fitted[k]) for k in ("b", "tau0", "vc")}
results.update({f"{k}_stderr": float(fitted[f"{k}_stderr"]) for k in ("b", "tau0")})
results.update({f"truth_{k}": v for k, v in truth.items()})
results["fit_flag"] = int(fitted.fit_flag.sel(condition="dry"))
print("RESULTS " + json.dumps(results))
"""),
]


def main() -> None:
    write_notebook("06_lab_files_to_fitted_friction.ipynb", CELLS)


if __name__ == "__main__":
    main()
