"""``fricxr demo``: the reference study end to end on the bundled data, as a list of stages.

Each demo stage is one function ``stage(run)`` that reads earlier products
from ``run.products`` and adds its own with :meth:`DemoRun.add`, its figures
with :meth:`DemoRun.figure` and its summary section with
:meth:`DemoRun.section`.  :data:`DEMO_STAGES` lists them in order; adding a
stage is one function plus one line in that list.  The runner writes every
product (one netCDF per product and a combined archive), the summary and the
figures.

A further stage, e.g. Persson's theory beside the DIK fit, is::

    def persson_demo(run):
        # μ of Persson's theory beside the DIK μ_hys (fitted b) and the wet measurements
        fitted = run.get("fit", "end_to_end")                  # products of earlier stages
        spectra = run.get("surface", "psd")
        result = ...                                           # the Persson model on run.get("dma", "prony")
        run.add("persson", friction=result)                    # -> netcdf/persson_friction.nc, archive group
        run.figure([("persson_friction.png", lambda: plot_function(result, fitted, run.inputs["measured"]))])
        run.section(markdown_table)                            # -> summary.md

plus one line ``("Persson: ...", persson_demo),`` in :data:`DEMO_STAGES` after
the fit line.  ``run.quick`` says whether the quick subset is running.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path


from ..plot._common import conditions_text
from .._warmup import warm_up
from . import figures as figs, report
from .output import check_free, write_archive, write_netcdf, write_text
from .progress import Progress, quiet
from .stages import (dma_stage, fit_stage, friction_stage, persson_options_stage, persson_stage, surface_stage,
                     uncertainty_stage)

#: the quick demo (tests, a first look): two compounds, one scan per substrate
QUICK_FILLERS = (0.0, 80.0)


@dataclasses.dataclass
class DemoRun:
    """What the demo stages share: inputs, products, figures and summary sections so far."""

    quick: bool = False
    inputs: dict = dataclasses.field(default_factory=dict)
    products: dict = dataclasses.field(default_factory=dict)
    figures: list = dataclasses.field(default_factory=list)
    sections: list = dataclasses.field(default_factory=list)

    def add(self, stage: str, **products) -> None:
        """Store products as ``"<stage>/<name>"`` (netCDF file ``<stage>_<name>.nc``, archive group)."""
        self.products.update({f"{stage}/{k}": v for k, v in products.items()})

    def get(self, stage: str, name: str):
        return self.products[f"{stage}/{name}"]

    def stage_products(self, stage: str) -> dict:
        """The products of one stage by short name (``run.stage_products("dma")["master"]``)."""
        head = stage + "/"
        return {k[len(head):]: v for k, v in self.products.items() if k.startswith(head)}

    def figure(self, specs) -> None:
        """Register figures: a list of ``(file name, maker)`` (see :mod:`fricxr.pipeline.figures`)."""
        self.figures.extend(specs)

    def section(self, text: str) -> None:
        """Add a Markdown section to ``summary.md``."""
        self.sections.append(text)


# --------------------------------------------------------------------------
# the stages of the demo, in order
# --------------------------------------------------------------------------

def load_stage(run: DemoRun) -> None:
    """The bundled virtual laboratory (SYNTHETIC): DMA sweeps, profiles, friction curves."""
    from .. import datasets

    sweeps = datasets.load("virtual_lab_dma")
    profiles = datasets.load("virtual_lab_profiles")
    measured = datasets.load("virtual_lab_friction")
    if run.quick:
        sweeps, measured = sweeps.sel(filler=list(QUICK_FILLERS)), measured.sel(filler=list(QUICK_FILLERS))
        profiles = profiles.isel(line=[0]) if "line" in profiles.dims else profiles
    run.inputs.update(sweeps=sweeps, profiles=profiles, measured=measured)


def dma_demo(run: DemoRun) -> None:
    """Shift factors from S0K, WLF/Arrhenius, master curves, Prony fits, spectra, m, n, E∞/E0."""
    sweeps = run.inputs["sweeps"]
    from ..datasets import virtual_lab

    # WLF above the generating law's change of branch (as the chapter chose its range above T_g), Arrhenius below
    wlf_range = (virtual_lab.WLF_LOWER_LIMIT, float(sweeps["temperature"].max()))
    out = dma_stage(sweeps[["storage_modulus", "loss_modulus"]], horizontal_from={"filler": 0.0},   # at 20 °C
                    wlf_range=wlf_range)
    run.add("dma", **out)
    run.figure(figs.dma_figures(sweeps, out))
    run.section(report.dma_section(sweeps, out))


def surface_demo(run: DemoRun) -> None:
    """Levelling, HDC, PSD, bifractal descriptors and summit parameter s of granite and asphalt."""
    out = surface_stage(run.inputs["profiles"][["height"]])
    run.add("surface", **out)
    run.figure(figs.surface_figures(out))
    run.section(report.surface_section(out))


def friction_demo(run: DemoRun) -> None:
    """DIK simulation of the recovered compounds on the recovered surfaces with the generating b, τ0, v_c."""
    from ..datasets import virtual_lab

    gen = virtual_lab.generating_parameters().sel(filler=run.inputs["sweeps"]["filler"].values)
    matp = run.get("dma", "material_parameters")
    sim = friction_stage(run.get("dma", "prony"), run.get("surface", "descriptors"), virtual_lab.VELOCITIES,
                         virtual_lab.PRESSURE, b=gen["b"], tau0=gen["tau0"], vc=gen["vc"],
                         modulus_ratio=matp["modulus_ratio_tsweep"], n=matp["n"])["simulation"]
    run.add("friction", simulation=sim)
    state = conditions_text(virtual_lab.PRESSURE, virtual_lab.REFERENCE_TEMPERATURE) + ", generating b, τ0, v_c"
    run.figure(figs.friction_figures(sim, conditions=state))


def fit_demo(run: DemoRun) -> None:
    """b from wet, τ0 and v_c from dry friction: end to end, and with the generating inputs."""
    from ..datasets import virtual_lab

    measured = run.inputs["measured"]
    fillers = measured["filler"].values
    matp = run.get("dma", "material_parameters")
    gen = virtual_lab.generating_parameters().sel(filler=fillers)
    end_to_end = fit_stage(measured[["mu"]], run.get("dma", "prony"), run.get("surface", "descriptors"),
                           virtual_lab.PRESSURE, modulus_ratio=matp["modulus_ratio_tsweep"], n=matp["n"])["fit"]
    oracle = fit_stage(measured[["mu"]], virtual_lab.materials().sel(filler=fillers), virtual_lab.friction_surfaces(),
                       virtual_lab.PRESSURE, modulus_ratio=gen["modulus_ratio_tsweep"], n=gen["n"])["fit"]
    run.add("fit", end_to_end=end_to_end, generating_inputs=oracle)
    run.figure(figs.fit_figures(end_to_end, state=conditions_text(virtual_lab.PRESSURE,
                                                                  virtual_lab.REFERENCE_TEMPERATURE)))
    run.section(report.fit_section(measured, end_to_end, oracle))
    run.section(report.flag_summary(run.get("friction", "simulation")))


def persson_demo(run: DemoRun) -> None:
    """Persson's μ_visc beside the DIK μ_hys with the fitted b and the wet measurements."""
    import numpy as np

    fitted_b = run.get("fit", "end_to_end")["b"]
    velocity = np.logspace(-5, np.log10(3e-2), 36)
    out = persson_stage(run.get("dma", "prony"), run.get("surface", "descriptors"), run.get("surface", "levelled"),
                        velocity, b=fitted_b)
    master = run.get("dma", "master")
    one = {d: 0 for d in master["storage_modulus"].dims if d != "frequency"}
    spectrum = out["spectra"].sel(spectrum="profiles").isel(substrate=0)
    options = persson_options_stage(master.isel(one), spectrum)      # the measured master curve as given
    run.add("persson", **out, options=options)
    wet = run.inputs["measured"]["mu"].sel(condition="wet")
    run.figure(figs.persson_figures(out, wet) + figs.persson_option_figures(options))
    run.section(report.persson_section(out["comparison"]))
    run.section(report.persson_options_section(options))


def closure_demo(run: DemoRun) -> None:
    """Both gap closures side by side (THEORY.md §15): μ_Hys per unit b, refitted b, wet μ with Table 4's b."""
    import numpy as np
    import xarray as xr

    from ..datasets import load, virtual_lab
    from ..friction import simulate

    measured = run.inputs["measured"]["mu"].sel(condition="wet")
    fillers = measured["filler"].values
    prony, desc = run.get("dma", "prony"), run.get("surface", "descriptors")
    velocity = measured["velocity"].values
    b4 = load("busse2010_friction_parameters")["b"].sel(filler=fillers)
    theory = run.get("persson", "persson")["mu_visc"].sel(spectrum="descriptors")
    parts = {}
    for closure in ("chapter", "persson"):
        per_b = simulate(prony, desc, velocity, virtual_lab.PRESSURE, b=1.0, temperature=20.0, closure=closure)
        mu1 = per_b["mu_hys"]
        # μ_Hys is linear in b (A18): the least-squares b of the wet data is Σ μ μ1 / Σ μ1²
        ok = np.isfinite(measured) & np.isfinite(mu1)
        b_fit = (measured * mu1).where(ok).sum("velocity") / (mu1**2).where(ok).sum("velocity")
        fast = per_b.sel(velocity=velocity.max(), method="nearest")
        persson_fast = theory.sel(velocity=velocity.max(), method="nearest")
        parts[closure] = xr.Dataset({"mu_hys_per_b": fast["mu_hys"], "b_refitted": b_fit,
                                     "mu_table4_b": fast["mu_hys"] * b4, "contact_area_ratio": fast["contact_area_ratio"],
                                     "penetration_depth": fast["penetration_depth"],
                                     "excitation_depth_table4_b": fast["penetration_depth"] * b4,
                                     "t": fast["t"], "dik_over_persson_table4_b": fast["mu_hys"] * b4 / persson_fast})
    table = xr.concat([parts["chapter"], parts["persson"]], dim="closure", coords="minimal", compat="override")
    table = table.assign_coords(closure=("closure", ["chapter", "persson"]))
    run.add("closures", comparison=table)
    run.section(report.closure_section(table, float(velocity.max())))


#: draws per propagation in the demo (four runs; enough for the 68 % band, a first look at the 95 % one)
DEMO_DRAWS = 100


def uncertainty_demo(run: DemoRun) -> None:
    """μ(v) bands of one compound on both substrates from the DMA, surface and fit uncertainties (THEORY.md §17)."""
    from ..datasets import virtual_lab

    fitted = run.get("fit", "end_to_end")
    fillers = [float(f) for f in fitted["filler"].values]
    one = {"filler": [40.0 if 40.0 in fillers else fillers[-1]]}     # S4K, the chapter's middle compound
    surface = run.get("surface", "descriptors").assign(correlation=run.get("surface", "bifractal")["correlation"])
    out = uncertainty_stage(run.get("dma", "prony").sel(one), surface, fitted.sel(one), virtual_lab.VELOCITIES,
                            virtual_lab.PRESSURE, draws=DEMO_DRAWS, seed=0)
    run.add("uncertainty", **out)
    measured = run.inputs["measured"]
    state = conditions_text(virtual_lab.PRESSURE, virtual_lab.REFERENCE_TEMPERATURE)
    run.figure(figs.uncertainty_figures(out, measured["mu"].sel(condition="dry", **one),
                                        scatter=float(measured.attrs.get("noise_relative", 0.0)) or None, state=state))
    run.section(report.uncertainty_section(out))


#: (progress label, stage function) in the order they run; each stage may use the products of those before it
DEMO_STAGES = [
    ("load the bundled virtual laboratory (SYNTHETIC data)", load_stage),
    ("DMA: shift factors, WLF/Arrhenius, master curves, Prony fits, spectra, m, n, E_inf/E_0", dma_demo),
    ("surface: levelling, HDC, PSD, bifractal descriptors, summit parameter s", surface_demo),
    ("friction: DIK simulation of the recovered compounds on the recovered surfaces", friction_demo),
    ("fit: b from wet, tau0 and v_c from dry friction (end to end, and with the generating inputs)", fit_demo),
    ("Persson: viscoelastic friction from the areal PSDs beside the DIK model with the fitted b", persson_demo),
    ("closures: the chapter's gap closure beside Persson's exact-elastic mean separation", closure_demo),
    ("uncertainty: mu(v) bands from the DMA, surface and fit uncertainties, and which input matters",
     uncertainty_demo),
]


def _outputs(out: Path, name: str) -> list[Path]:
    return [out / f"{name}.nc", out / "summary.md", out / "netcdf", out / "figures"]


def run_demo(out, *, real: bool = False, progress: bool = True, quick: bool = False, overwrite: bool = False,
             stages=None, figures: bool = True) -> dict:
    """Run the reference study end to end on the bundled data and write everything to ``out``.

    Parameters
    ----------
    out : path
        Output folder: ``netcdf/<stage>_<product>.nc``, ``fricxr-demo.nc``
        (one group per product), ``summary.md``, ``figures/*.png``.
    real : bool
        Run :func:`run_real` (the bundled real measurements) instead.
    quick : bool
        Two compounds (S0K, S8K) and one scan per substrate: the same chain in
        a fraction of the time.
    overwrite : bool
        Replace earlier results in ``out``; otherwise an existing output is an error.
    stages : list, optional
        Replacement for :data:`DEMO_STAGES`.
    figures : bool
        Draw the PNG figures (after the archives); False writes archives and summary only.

    Returns
    -------
    dict
        ``products`` (``"stage/product"`` → Dataset), ``figures`` (paths),
        ``summary`` (path), ``run`` (the :class:`DemoRun`).
    """
    if real:
        return run_real(out, progress=progress, overwrite=overwrite, figures=figures)
    out = Path(out)
    check_free(_outputs(out, "fricxr-demo")[:3 + figures], overwrite)
    stages = DEMO_STAGES if stages is None else stages
    prog = Progress(len(stages) + 1 + figures, progress)
    run = DemoRun(quick=quick)
    warm_up()   # every stage fits or runs compiled kernels: numba and lmfit start once, before the first stage's timer
    for label, stage in stages:
        with prog.step(label), quiet():
            stage(run)
    with prog.step("write netCDF archives (one per product and a combined one) and the summary table"):
        _write_products(run.products, out, "fricxr-demo", overwrite)
        table = "\n".join([report.TITLE, ""] + run.sections)
        write_text(table, out / "summary.md", overwrite=overwrite)
        if progress:
            print(table)
    paths = []
    if figures:
        with prog.step("figures of every stage (PNG)"):
            paths = figs.render(run.figures, out / "figures", overwrite=overwrite)
    return {"products": run.products, "figures": paths, "summary": out / "summary.md", "run": run}


def _write_products(products: dict, out: Path, archive: str, overwrite: bool) -> None:
    for group, ds in products.items():
        write_netcdf(ds, out / "netcdf" / (group.replace("/", "_") + ".nc"), overwrite=overwrite)
    write_archive(products, out / f"{archive}.nc", overwrite=overwrite)


def run_real(out, *, progress: bool = True, overwrite: bool = False, figures: bool = True) -> dict:
    """DMA and surface stages on the bundled real measurements (ARES-G2, Eplexor, CAPTIF, Dektak)."""
    from .. import datasets, surface
    from .stages import nearest_isotherm

    out = Path(out)
    check_free(_outputs(out, "fricxr-demo-real")[:1] + [out / "netcdf"] + [out / "figures"] * figures, overwrite)
    prog = Progress(3 + figures, progress)
    products, specs = {}, []
    with prog.step("DMA: TA ARES-G2 sweeps of 3M 468MP (shear) and Eplexor sweeps of EMS-CA (tensile)"), quiet():
        # ARES: the acrylic's spectrum has a double maximum, so the flank window is given;
        # Eplexor: EMS-CA superposes in E' only (not in E'' or tan δ), so only E' is matched
        options = {"ares": {"spectrum_window": (1e-6, 1e-1)}, "eplexor": {"shift_options": {"quantities": ("storage",)}}}
        for name, key in (("ares", "ares_3m468mp"), ("eplexor", "eplexor_raw")):
            sweeps = datasets.load(key)
            res = dma_stage(sweeps[["storage_modulus", "loss_modulus"]], nearest_isotherm(sweeps), vertical=False,
                            **options[name])
            products.update({f"{name}/{k}": v for k, v in res.items()})
            specs += [s for s in figs.dma_figures(sweeps, res, prefix=f"{name}_")
                      if "spectrum" not in s[0]]
    with prog.step("surface: CAPTIF road profile (plates trimmed, dropouts kept) and Dektak stylus scan"), quiet():
        res = surface_stage(datasets.load("captif_station0")[["height"]])
        products.update({f"captif/{k}": v for k, v in res.items()})
        # a road HDC that does not level off before L/4 leaves the bifractal xi_par undetermined;
        # the monofractal fit is the meaningful summary there
        products["captif/monofractal"] = surface.fit_monofractal(res["hdc"])
        specs += figs.surface_figures(res, name="captif_surface")
        dektak = datasets.load("dektak")
        products["dektak/levelled"] = surface.level(dektak)
        dektak_rms = (float(surface.rms_height(dektak)), float(surface.rms_slope(dektak)))  # untilted, as SOURCE.md
    with prog.step("write netCDF archives"):
        _write_products(products, out, "fricxr-demo-real", overwrite)
    paths = []
    if figures:
        with prog.step("figures"):
            paths = figs.render(specs, out / "figures", overwrite=overwrite)
    if progress:
        _print_real(products, dektak_rms)
    return {"products": products, "figures": paths}


def _print_real(products, dektak_rms) -> None:
    for name in ("ares", "eplexor"):
        w = products[f"{name}/wlf"]
        print(f"{name}: WLF C1 = {float(w['C1']):.3g}, C2 = {float(w['C2']):.4g} K at "
              f"{products[f'{name}/shifts'].attrs['reference_temperature']:g} degC")
    d, mono = products["captif/descriptors"], products["captif/monofractal"]
    print("CAPTIF bifractal: " + ", ".join(f"{k} = {float(d[k]):.4g}" for k in ("D1", "D2", "xi_perp", "xi_par",
                                                                               "lambda2", "s"))
          + "; monofractal: " + ", ".join(f"{k} = {float(mono[k]):.4g} ± {float(mono[k + '_stderr']):.2g}"
                                         for k in ("D1", "xi_perp", "xi_par")))
    print(f"Dektak (untilted, non-uniform x): rms height {dektak_rms[0] * 1e6:.6f} um, rms slope {dektak_rms[1]:.6f}")


#: the name the issue tracker and the README use
run_real_demo = run_real
