"""The demo's Markdown summary: recovered beside generating values and the chapter's Tables 1, 3, 4.

One function per section; :func:`summary_table` joins them.  Constants come
from :mod:`fricxr.datasets` (the chapter's tables and the virtual lab's
generating laws), never typed again here.
"""

from __future__ import annotations

import numpy as np

TITLE = "# fricxr demo: recovered vs generating parameters (SYNTHETIC virtual laboratory)"


def fmt(x, digits=3) -> str:
    """A number with ``digits`` significant digits, or an en dash when not finite."""
    x = float(x)
    return f"{x:.{digits}g}" if np.isfinite(x) else "–"


def _table(header, rows) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + ["| " + " | ".join(r) + " |" for r in rows]


def dma_section(sweeps, dma_out) -> str:
    """log a_T error, WLF and Arrhenius constants, and m, n, E∞/E0, A_b per compound."""
    from .. import datasets
    from ..datasets import virtual_lab as vl

    t3 = datasets.load("busse2010_materials")
    shifts, wlf = dma_out["shifts"], dma_out["wlf"]
    err = shifts["log_aT"] - sweeps["true_log_aT"]
    lines = ["## DMA", "", f"log a_T rms error vs generating law: {float(np.sqrt((err**2).mean())):.4f} decades "
             f"over {sweeps.sizes['temperature']} isotherms", ""]
    lines += _table(["quantity", "recovered", "generating / chapter"], [
        ["WLF C1 (Ferry sign)", f"{fmt(wlf['C1'])} ± {fmt(wlf['C1_stderr'])}", fmt(vl.WLF_C1)],
        ["WLF C2 [K]", f"{fmt(wlf['C2'])} ± {fmt(wlf['C2_stderr'])}", fmt(vl.WLF_C2)]]) + [""]
    if "arrhenius" in dma_out and "activation_energy" in dma_out["arrhenius"]:
        ea = float(dma_out["arrhenius"]["activation_energy"]) / 1e3
        lines += [f"Arrhenius below the WLF range: E_a = {fmt(ea)} kJ/mol", ""]
    p = dma_out["material_parameters"]
    nf = sweeps.sizes.get("filler", 1)
    slope = {q: np.atleast_1d(shifts.attrs.get(f"arrhenius_slope_{q}", np.full(nf, np.nan))) for q in ("storage", "loss")}
    rows = []
    for i, f in enumerate(sweeps["filler"].values):
        r3, pi = t3.sel(filler=f), p.sel(filler=f)
        rows.append([str(r3["sample"].values), fmt(pi["m"]), fmt(r3["m"]), fmt(pi["n"]), fmt(r3["n"]),
                     fmt(pi["modulus_ratio_tsweep"]), fmt(r3["modulus_ratio_tsweep"]),
                     fmt(pi["modulus_ratio_fsweep"]), fmt(r3["modulus_ratio_fsweep"]),
                     fmt(slope["storage"][i]), fmt(vl.VERTICAL_SLOPE_STORAGE_80 * f / 80),
                     fmt(slope["loss"][i]), fmt(vl.VERTICAL_SLOPE_LOSS_80 * f / 80)])
    lines += _table(["sample", "m", "m (Table 3)", "n", "n (Table 3)", "E∞/E0 T-sweep", "(Table 3)", "E∞/E0 f-sweep",
                     "(Table 3)", "A_b' [K]", "(gen.)", "A_b'' [K]", "(gen.)"], rows)
    return "\n".join(lines) + "\n"


def surface_section(surf_out) -> str:
    """Bifractal descriptors and s per substrate beside Table 1."""
    from .. import datasets

    t1 = datasets.load("busse2010_surfaces")
    d = surf_out["descriptors"]
    rows = []
    for sub in d["substrate"].values:
        r, g = d.sel(substrate=sub), t1.sel(substrate=sub)
        um = lambda ds, k: fmt(ds[k] * 1e6)  # noqa: E731
        rows.append([str(sub), fmt(r.D1), fmt(g.D1), fmt(r.D2), fmt(g.D2), um(r, "xi_perp"), um(g, "xi_perp"),
                     um(r, "xi_par"), um(g, "xi_par"), um(r, "lambda2"), um(g, "lambda2"), fmt(r.s), fmt(g.s)])
    lines = ["## Surfaces", ""] + _table(["substrate", "D1", "(Table 1)", "D2", "(T1)", "ξ⊥ [µm]", "(T1)", "ξ∥ [µm]",
                                          "(T1)", "λ2 [µm]", "(T1)", "s", "(T1)"], rows)
    lines += ["", "(The synthetic profiles have Gaussian heights; their summit parameter s is what it is, "
              "not Table 1's 1.25.)"]
    return "\n".join(lines) + "\n"


def fit_section(measured, end_to_end, oracle) -> str:
    """b, τ0, v_c: generating (Table 4; asphalt S6K/S8K b the lab's anchors), fitted with the generating inputs, fitted end to end."""
    rows = []
    for f in measured["filler"].values:
        for sub in measured["substrate"].values:
            g = measured.sel(filler=f, substrate=sub)
            o, e = oracle.sel(filler=f, substrate=sub), end_to_end.sel(filler=f, substrate=sub)
            sample = str(measured["sample"].sel(filler=f).values) if "sample" in measured.coords else f"{f:g} phr"
            rows.append([sample, str(sub), fmt(g.true_b), fmt(o.b), fmt(e.b), fmt(g.true_tau0 / 1e3),
                         fmt(o.tau0 / 1e3), fmt(e.tau0 / 1e3), fmt(g.true_vc * 1e3), fmt(o.vc * 1e3), fmt(e.vc * 1e3)])
    lines = ["## Friction fits", "",
             "b from wet, τ0 and v_c from dry friction. *generating inputs*: fitted with the generating master curves "
             "and the surface descriptors the lab's profiles give, which made the curves (tests the fit); *end to end*: with the master curves and descriptors recovered "
             "above.", ""]
    lines += _table(["sample", "substrate", "b gen.", "b (gen. inputs)", "b (end to end)", "τ0 gen. [kPa]",
                     "τ0 (gen. inputs)", "τ0 (end to end)", "v_c gen. [mm/s]", "v_c (gen. inputs)",
                     "v_c (end to end)"], rows)
    lines += ["", "Generating τ0, v_c and b are the chapter's Table 4 (Busse, Le Gal, Klüppel 2010) except the b of asphalt "
              "S6K/S8K, smaller, chosen so that the wet levels are of the measured order (datasets/virtual_lab/SOURCE.md); "
              "asphalt S0K has none."]
    return "\n".join(lines) + "\n"


def persson_section(comparison) -> str:
    """DIK μ_hys / Persson μ_visc and both contact areas at 0.01, 1 and 30 mm/s, per compound, surface and PSD."""
    vel = comparison["velocity"].values
    heads = [f"{v * 1e3:g} mm/s" for v in vel]
    rows = []
    for f in comparison["filler"].values:
        for sub in comparison["substrate"].values:
            for spec in comparison["spectrum"].values:
                c = comparison.sel(filler=f, substrate=sub, spectrum=spec)
                sample = str(c["sample"].values) if "sample" in c.coords else f"{f:g} phr"
                ratios = [fmt(c.mu_ratio.sel(velocity=v)) for v in vel]
                areas = [f"{fmt(c.contact_area_dik.sel(velocity=v), 2)} / {fmt(c.contact_area_persson.sel(velocity=v), 2)}"
                         for v in vel]
                mus = [f"{fmt(c.mu_dik.sel(velocity=v), 2)} / {fmt(c.mu_persson.sel(velocity=v), 2)}" for v in vel]
                rows.append([sample, str(sub), str(spec)] + ratios + mus + areas)
    lines = ["## DIK beside Persson (wet, hysteresis only)", "",
             "DIK μ_hys with the fitted b (end to end) against Persson's μ_visc on the areal PSD of the bifractal "
             "descriptors or of the levelled profiles (inverse Abel transform), same master curves, 12.3 kPa, 20 °C. "
             "Ratios μ_DIK/μ_Persson, then both μ and both real-contact-area ratios (DIK A_c/A_0 / Persson P(q1)).", ""]
    lines += _table(["sample", "substrate", "PSD from"] + [f"ratio {h}" for h in heads]
                    + [f"μ DIK / P {h}" for h in heads] + [f"A DIK / P {h}" for h in heads], rows)
    ratio = comparison["mu_ratio"].values
    finite = ratio[np.isfinite(ratio)]
    if finite.size:
        lines += ["", f"Over all cases the ratio spans {fmt(finite.min())}–{fmt(finite.max())} "
                      "(see docs/THEORY.md §16 for where the two theories differ)."]
    return "\n".join(lines) + "\n"


def closure_section(table, velocity) -> str:
    """Both DIK gap closures side by side at the fastest velocity (THEORY.md §15)."""
    rows = []
    for f in table["filler"].values:
        for sub in table["substrate"].values:
            c = table.sel(filler=f, substrate=sub)
            sample = str(c["sample"].values) if "sample" in c.coords else f"{f:g} phr"
            cells = []
            for name, digits in (("mu_hys_per_b", 3), ("b_refitted", 3), ("mu_table4_b", 3), ("contact_area_ratio", 2),
                                 ("penetration_depth", 2), ("excitation_depth_table4_b", 2),
                                 ("dik_over_persson_table4_b", 3)):
                scale = {"penetration_depth": 1e6, "excitation_depth_table4_b": 1e3}.get(name, 1.0)
                if name not in c:
                    continue
                cells.append(" / ".join(fmt(c[name].sel(closure=k) * scale, digits) for k in ("chapter", "persson")))
            rows.append([sample, str(sub)] + cells)
    lines = ["## Gap closures: the chapter's load balance beside Persson's mean separation", "",
             f"Wet DIK friction at {velocity * 1e3:g} mm/s, 12.3 kPa, 20 °C under closure='chapter' / closure='persson' "
             "(d from Persson's exact-elastic mean separation, THEORY.md §15). Nothing is tuned: μ_Hys per unit b, "
             "the b refitted to the virtual laboratory's wet data (linear least squares), the wet μ with Table 4's b, "
             "A_c/A_0, ⟨z_p⟩ [µm], the excitation depth b⟨z_p⟩ with Table 4's b [mm] (the chapter's samples are 2 mm "
             "thick, THEORY.md §5) and DIK (Table 4 b) over Persson's μ_visc.", ""]
    header = ["sample", "substrate", "μ_Hys/b", "b refitted", "μ (Table 4 b)", "A_c/A_0", "⟨z_p⟩ µm", "b⟨z_p⟩ mm",
              "DIK/Persson"]
    lines += _table([h for h in header if h != "b⟨z_p⟩ mm" or "excitation_depth_table4_b" in table], rows)
    t = table["t"] if "t" in table else None
    rise = (f" from {fmt(t.sel(closure='chapter').min(), 2)}–{fmt(t.sel(closure='chapter').max(), 2)} σ_HD to "
            f"{fmt(t.sel(closure='persson').min(), 2)}–{fmt(t.sel(closure='persson').max(), 2)} σ_HD") if t is not None else ""
    lines += ["", f"The physical closure raises d{rise}, which shrinks ⟨z_p⟩ and μ_Hys per unit b by one to three "
                  "orders of magnitude: with Table 4's b the wet μ drops far below measured levels and the refitted b "
                  "rises in proportion; under it the gap is also flagged where too few macro-asperities carry it "
                  "(gap_mean_field_limit); see THEORY.md §15 for what remains unexplained."]
    return "\n".join(lines) + "\n"


def persson_options_section(options) -> str:
    """μ_visc of each Persson option (THEORY.md §16.6–16.8) at a few velocities from 1e-5 to 30 m/s."""
    vel = options["velocity"].values
    picks = [vel[0], vel[len(vel) // 2], vel[-4], vel[-1]]
    rows = []
    for variant in options["variant"].values:
        one = options.sel(variant=variant)
        rows.append([str(variant)] + [fmt(one.mu_visc.sel(velocity=v), 3) for v in picks]
                    + [fmt(one.flash_temperature.sel(velocity=picks[-1]), 3)])
    lines = ["## Persson's options side by side", "",
             f"One compound's measured master curve as given (tabulated), the profiles' areal PSD, "
             f"{options.attrs['pressure'] / 1e6:g} MPa, {options.attrs['temperature']:g} °C: the basic theory, the "
             "flash temperature, q1 where the rms slope reaches "
             f"{options.attrs['q1_from_slope']:g}, strain softening (Kraus) and all three.", ""]
    lines += _table(["option"] + [f"μ at {v:.3g} m/s" for v in picks] + [f"T(q1) at {picks[-1]:.3g} m/s [°C]"], rows)
    return "\n".join(lines) + "\n"


def flag_summary(simulation) -> str:
    """Markdown lines counting the points of a simulation that carry each flag."""
    names = [v for v in simulation.data_vars if v.startswith("flag_")]
    total = int(np.prod([simulation.sizes[d] for d in simulation["mu_hys"].dims]))
    lines = ["## Simulation flags", "", f"Of {total} simulated points (compound × substrate × velocity):", ""]
    lines += [f"* {name[5:].replace('_', ' ')}: {int(simulation[name].sum())}" for name in names]
    return "\n".join(lines) + "\n"


def uncertainty_section(out, velocities=(1e-5, 1e-3, 3e-2)) -> str:
    """The fitted dry μ with its 95 % band and each source's share of the variance at three velocities."""
    band, shares = out["band"], out["shares"]
    rows = []
    for sub in band["substrate"].values if "substrate" in band.dims else [None]:
        b = band.sel(substrate=sub) if sub is not None else band
        s = shares.sel(substrate=sub) if sub is not None else shares
        for v in velocities:
            bv, sv = b.sel(velocity=v, method="nearest").squeeze(), s.sel(velocity=v, method="nearest").squeeze()
            q = bv["mu_quantile"]
            share = [f"{100 * float(sv['share'].sel(source=src)):.0f} %" for src in sv["source"].values]
            rows.append([str(sub), fmt(float(bv["velocity"]) * 1e3), fmt(bv["mu"]),
                         f"{fmt(q.sel(quantile=0.025))} – {fmt(q.sel(quantile=0.975))}",
                         f"{100 * float(bv['mu_std'] / bv['mu']):.1f} %"] + share + [fmt(sv["additivity"])])
    sources = [str(x) for x in shares["source"].values]
    sample = str(band["sample"].values.ravel()[0]) if "sample" in band.coords else ""
    lines = ["## Uncertainty of the fitted dry friction (THEORY.md §17)", "",
             f"{sample}: the end-to-end fit's μ(v) with {band.attrs.get('uncertainty_draws')} draws of the master "
             "curve's level (Prony fit residuals), the bifractal descriptors (standard errors and correlations) and "
             "b, τ0, v_c (standard errors and correlations), seed "
             f"{band.attrs.get('uncertainty_seed')}; each source's share of the variance from one run per source "
             "(additivity: their sum over the total variance).", ""]
    lines += _table(["substrate", "v [mm/s]", "μ", "95 % band", "σ/μ"] + [f"share {x}" for x in sources]
                    + ["additivity"], rows)
    return "\n".join(lines) + "\n"


def summary_table(sweeps, profiles, measured, dma_out, surf_out, end_to_end, oracle) -> str:
    """The whole Markdown summary of the demo's DMA, surface and fit stages (``profiles`` unused, kept for callers)."""
    return "\n".join([TITLE, "", dma_section(sweeps, dma_out), surface_section(surf_out),
                      fit_section(measured, end_to_end, oracle)])
