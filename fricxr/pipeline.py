"""The whole chain, stage by stage, as used by ``fricxr demo`` and the CLI.

Each ``*_stage`` function takes labelled data and returns a dict of labelled
Datasets (one per product of the stage); ``run_*`` functions add file output
(netCDF per stage, a combined archive, PNG figures, a summary table).  They
only call the public functions of :mod:`fricxr.dma`, :mod:`fricxr.surface`
and :mod:`fricxr.friction`; nothing here is physics.
"""

from __future__ import annotations

import contextlib
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from . import schema
from .errors import FricxrWarning, ReadError

#: Conditions of the reference study (MODEL.md §0.1).
STUDY_PRESSURE = 12.3e3
STUDY_TEMPERATURE = 20.0


# --------------------------------------------------------------------------
# progress
# --------------------------------------------------------------------------

class Progress:
    """Numbered progress lines with the time each step took (steps over a second show it)."""

    def __init__(self, total: int, enabled: bool = True, stream=None):
        self.total, self.enabled, self.stream = total, enabled, stream or sys.stderr
        self.index, self.t0 = 0, time.perf_counter()

    def step(self, label: str):
        return _Step(self, label)

    def _print(self, text):
        if self.enabled:
            print(text, file=self.stream, flush=True)


class _Step:
    def __init__(self, progress, label):
        self.progress, self.label = progress, label

    def __enter__(self):
        p = self.progress
        p.index += 1
        self.start = time.perf_counter()
        p._print(f"[{p.index}/{p.total}] {self.label} ...")
        return self

    def __exit__(self, *exc):
        p = self.progress
        dt = time.perf_counter() - self.start
        if exc[0] is None:
            p._print(f"[{p.index}/{p.total}] {self.label}: done in {dt:.1f} s (total {time.perf_counter() - p.t0:.1f} s)")
        return False


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------

def _write(ds: xr.Dataset, path: Path) -> Path:
    from .io import to_netcdf

    path.parent.mkdir(parents=True, exist_ok=True)
    to_netcdf(ds, path)
    return path


def write_archive(products: dict[str, xr.Dataset], path: Path) -> Path:
    """Write several Datasets into one netCDF file, one group per product.

    Read back with ``xarray.open_datatree(path)`` or
    ``fricxr.open_dataset(path, group="dma/shifts")``.
    """
    from .io.netcdf import encode

    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        path.unlink()
    for i, (group, ds) in enumerate(products.items()):
        encode(ds).to_netcdf(path, mode="w" if i == 0 else "a", group=group, engine="netcdf4")
    return path


def _savefig(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _figure(func_path: str, *args, **kwargs):
    """Call a plot function ``module:function``; returns a Figure."""
    import importlib

    module, name = func_path.split(":")
    func = getattr(importlib.import_module(f"fricxr.plot.{module}"), name)
    return _as_figure(func(*args, **kwargs))


# --------------------------------------------------------------------------
# stages
# --------------------------------------------------------------------------

def dma_stage(sweeps: xr.Dataset, reference_temperature: float = STUDY_TEMPERATURE, *, vertical=True,
              horizontal_from=None, wlf_range=None, arrhenius_range=None, quantities=None,
              spectrum_window=None) -> dict:
    """DMA sweeps → shifts, WLF/Arrhenius laws, master curves, Prony fit, spectrum, m, n, E∞/E0.

    Parameters
    ----------
    sweeps : Dataset
        DMA sweep (optionally over ``filler``).
    horizontal_from : dict, optional
        Selection of the compound whose horizontal shifts serve all compounds
        (the chapter used the unfilled S0K: ``{"filler": 0.0}``); the others
        then get only law-constrained vertical shifts.
    quantities : sequence, optional
        What the shifting matches (default storage, loss and tan δ; materials
        that are not thermo-rheologically simple in G'' need ``("storage",)``).
    spectrum_window : (float, float), optional
        Flank window of the spectrum slope [s] (default: found automatically).
        Where m cannot be determined it is NaN and ``m.attrs["message"]`` says why.
    """
    from . import dma

    shift_kw = {} if quantities is None else {"quantities": tuple(quantities)}

    if horizontal_from:
        base = dma.shift_factors(sweeps.sel(horizontal_from), reference_temperature, refine=False, **shift_kw)
        shifts = dma.shift_factors(sweeps, reference_temperature, vertical=vertical,
                                   fixed=base["log_aT"].values, **shift_kw)
        shifts["log_aT_stderr"] = base["log_aT_stderr"].broadcast_like(shifts["log_aT"])
        shifts["overlap_residual_horizontal"] = base["overlap_residual"]
    else:
        shifts = dma.shift_factors(sweeps, reference_temperature, vertical=vertical, refine=False, **shift_kw)
        base = shifts
    temps = base["temperature"].values
    wlf_range = wlf_range or (max(temps.min(), reference_temperature - 60.0), temps.max())
    wlf = dma.fit_wlf(base, temperature_range=wlf_range)
    products = {"shifts": shifts, "wlf": wlf}
    if horizontal_from:
        products["shifts_horizontal"] = base     # the reference compound's own fitted shifts
    cold = temps[temps <= wlf_range[0]]
    if arrhenius_range is None and cold.size >= 3:
        arrhenius_range = (temps.min(), wlf_range[0])
    if arrhenius_range is not None:
        products["arrhenius"] = dma.fit_arrhenius(base, temperature_range=arrhenius_range)
    master = dma.master_curve(sweeps, shifts)
    prony = dma.fit_prony(master)
    spectrum = dma.relaxation_spectrum(master)
    m = _spectrum_slope(spectrum, spectrum_window)
    params = xr.Dataset({
        "m": m,
        "n": dma.adhesion_exponent(m),
        "modulus_ratio_tsweep": dma.modulus_ratio(sweeps),
        "modulus_ratio_fsweep": dma.modulus_ratio(master),
    })
    products.update(master=master, prony=prony, spectrum=spectrum, material_parameters=params)
    return products


def _spectrum_slope(spectrum, window):
    """m from :func:`fricxr.dma.spectrum_slope`, or NaN with the reason when the flank is not found."""
    from . import dma
    from .errors import FricxrValueError

    try:
        return dma.spectrum_slope(spectrum, window=window)
    except FricxrValueError as exc:
        template = spectrum["relaxation_spectrum"].isel(relaxation_time=0, drop=True)
        return xr.full_like(template, np.nan).rename("m").assign_attrs(
            units="1", long_name="negative slope of the relaxation spectrum", message=str(exc))


def surface_stage(profiles: xr.Dataset) -> dict:
    """Profiles → levelled heights, HDC, PSD, bifractal descriptors and summit parameter s.

    Scans (``line``) are pooled; cases such as ``substrate`` stay separate.
    """
    from . import surface

    levelled = surface.level(profiles)
    hdc = surface.hdc(levelled)
    psd = surface.psd(levelled)
    bifractal = surface.fit_bifractal(hdc)
    summit = surface.fit_s_parameter(levelled)
    names = ["D1", "D2", "xi_perp", "xi_par", "lambda2"]
    descriptors = xr.Dataset({k: bifractal[k] for k in names + [f"{k}_stderr" for k in names] if k in bifractal})
    descriptors["s"] = summit["s"]
    descriptors["s_stderr"] = summit["s_stderr"]
    descriptors["sigma_hd"] = summit["sigma_hd"]
    descriptors = schema.annotate(descriptors)
    descriptors.attrs = {"source": "fricxr.surface.fit_bifractal + fit_s_parameter"}
    return {"levelled": levelled, "hdc": hdc, "psd": psd, "bifractal": bifractal, "summits": summit,
            "descriptors": descriptors}


def friction_stage(material, descriptors, velocity, pressure=STUDY_PRESSURE, **parameters) -> dict:
    """Material + descriptors → DIK simulation over all broadcast dims."""
    from .friction import simulate

    return {"simulation": simulate(material, descriptors, velocity, pressure, **parameters)}


def fit_stage(measured, material, descriptors, pressure=STUDY_PRESSURE, **options) -> dict:
    """Measured wet/dry friction → b, τ0, v_c with simulation beside measurement."""
    from .friction.fitting import fit

    return {"fit": fit(measured, material, descriptors, pressure, **options)}


# --------------------------------------------------------------------------
# the demo on the bundled virtual laboratory
# --------------------------------------------------------------------------

@contextlib.contextmanager
def _quiet():
    """Silence fricxr warnings inside a demo step: their flags stay in the results and the summary."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FricxrWarning)
        yield


def run_demo(out, *, real: bool = False, progress: bool = True) -> dict:
    """Run the reference study end to end on the bundled data and write everything to ``out``."""
    if real:
        return run_real(out, progress=progress)
    from . import datasets
    from .datasets import virtual_lab

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    prog = Progress(7, progress)
    products: dict[str, xr.Dataset] = {}
    with prog.step("load the bundled virtual laboratory (SYNTHETIC data)"):
        sweeps = datasets.load("virtual_lab_dma")
        profiles = datasets.load("virtual_lab_profiles")
        measured = datasets.load("virtual_lab_friction")
    with prog.step("DMA: shift factors, WLF/Arrhenius, master curves, Prony fits, spectra, m, n, E_inf/E_0"):
        with _quiet():
            dma_out = dma_stage(sweeps[["storage_modulus", "loss_modulus"]], STUDY_TEMPERATURE,
                                horizontal_from={"filler": 0.0})
        products.update({f"dma/{k}": v for k, v in dma_out.items()})
    with prog.step("surface: levelling, HDC, PSD, bifractal descriptors, summit parameter s"):
        with _quiet():
            surf_out = surface_stage(profiles[["height"]])
        products.update({f"surface/{k}": v for k, v in surf_out.items()})
    material = dma_out["prony"]
    descriptors = surf_out["descriptors"]
    matp = dma_out["material_parameters"]
    generating = virtual_lab.generating_parameters()
    with prog.step("friction: DIK simulation of the recovered compounds on the recovered surfaces"):
        with _quiet():  # flags are kept in the result and counted in the summary
            sim = friction_stage(material, descriptors, virtual_lab.VELOCITIES, STUDY_PRESSURE,
                                 b=generating["b"], tau0=generating["tau0"], vc=generating["vc"],
                                 modulus_ratio=matp["modulus_ratio_tsweep"], n=matp["n"])
        products["friction/simulation"] = sim["simulation"]
    with prog.step("fit: b from wet, tau0 and v_c from dry friction (end to end, and with the generating inputs)"):
        with _quiet():
            end_to_end = fit_stage(measured[["mu"]], material, descriptors, STUDY_PRESSURE,
                                   modulus_ratio=matp["modulus_ratio_tsweep"], n=matp["n"])["fit"]
            oracle = fit_stage(measured[["mu"]], virtual_lab.materials(), virtual_lab.surfaces(), STUDY_PRESSURE,
                               modulus_ratio=generating["modulus_ratio_tsweep"], n=generating["n"])["fit"]
        products["fit/end_to_end"] = end_to_end
        products["fit/generating_inputs"] = oracle
    with prog.step("write netCDF archives (one per stage and a combined one) and the summary table"):
        for group, ds in products.items():
            _write(ds, out / "netcdf" / (group.replace("/", "_") + ".nc"))
        write_archive(products, out / "fricxr-demo.nc")
        table = summary_table(sweeps, profiles, measured, dma_out, surf_out, end_to_end, oracle)
        table += flag_summary(sim["simulation"])
        (out / "summary.md").write_text(table, encoding="utf-8")
        if progress:
            print(table)
    with prog.step("figures of every stage (PNG)"):
        figures = demo_figures(out / "figures", sweeps, dma_out, surf_out, sim["simulation"], end_to_end,
                               levelled=surf_out["levelled"])
    return {"products": products, "figures": figures, "summary": out / "summary.md"}


def demo_figures(folder: Path, sweeps, dma_out, surf_out, simulation, fitted, levelled=None) -> list[Path]:
    """One PNG per stage of the demo (per substrate for the surfaces); returns the paths written."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from .plot import dma as pdma, fit as pfit, friction as pfric, surface as psurf

    shifts, master, spectrum = dma_out["shifts"], dma_out["master"], dma_out["spectrum"]
    cases = _case_labels(sweeps)
    filled = cases[-1] if cases else {}
    specs = [
        (f"dma_isotherms{_suffix(filled)}.png", lambda: _grid(
            lambda q, ax: pdma.isotherms(_pick(sweeps, filled), _pick(shifts, filled), quantity=q, ax=ax),
            ["storage_modulus", "loss_modulus"], pairs=True)),
        ("dma_shift_factors.png", lambda: pdma.shift_factors(dma_out.get("shifts_horizontal", shifts),
                                                              wlf=dma_out["wlf"], arrhenius=dma_out.get("arrhenius"))),
        ("dma_master_curves.png", lambda: _grid(
            lambda c, ax: pdma.master_curve(_pick(master, c), _pick(dma_out["prony"], c), ax=ax), cases, pairs=True)),
        ("dma_relaxation_spectrum.png", lambda: _grid(
            lambda c, ax: _titled(pdma.relaxation_spectrum(_pick(spectrum, c),
                                                           slope=_pick(dma_out["material_parameters"]["m"], c), ax=ax), c),
            cases)),
    ]
    if "log_bT_storage" in shifts:
        specs.insert(2, ("dma_vertical_shifts.png", lambda: _grid(
            lambda c, ax: _titled(pdma.vertical_shifts(_pick(shifts, c), ax=ax), c), cases[1:] or [{}])))
    if levelled is not None and "substrate" in levelled.dims:
        for sub in levelled["substrate"].values:
            def one(sub=sub):
                pick = {"substrate": sub}
                return psurf.overview(levelled.sel(pick), surf_out["hdc"].sel(pick), surf_out["bifractal"].sel(pick),
                                      surf_out["psd"].sel(pick), surf_out["summits"].sel(pick))
            specs.append((f"surface_{sub}.png", one))
    specs += [
        ("friction_mu.png", lambda: pfric.friction_curves(simulation)),
        ("friction_contact.png", lambda: pfric.contact_curves(simulation)),
        ("fit_overview.png", lambda: pfit.fit_overview(fitted)),
    ]
    return [_savefig(_as_figure(make()), folder / name) for name, make in specs]


def _case_labels(ds) -> list[dict]:
    """One selection dict per compound (``filler``), or [] when there is no case dim."""
    return [{"filler": float(f)} for f in ds["filler"].values] if "filler" in ds.dims else []


def _pick(ds, case: dict):
    return ds.sel(case) if case else ds


def _suffix(case: dict) -> str:
    return "".join(f"_{v:g}{k[:1]}" for k, v in case.items())


def _titled(ax, case):
    if case:
        ax.set_title(ax.get_title() + " — " + ", ".join(f"{k} {v:g} phr" for k, v in case.items()), fontsize="small")
    return ax


def _grid(draw, items, *, pairs=False, width=5.0, height=3.6):
    """A figure with one row per item (two panels per row when ``pairs``); ``draw(item, ax)``."""
    import matplotlib.pyplot as plt

    items = list(items) or [{}]
    ncols = 2 if pairs else min(len(items), 2)
    nrows = len(items) if pairs else int(np.ceil(len(items) / ncols))
    fig, axs = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows), layout="constrained", squeeze=False)
    for i, item in enumerate(items):
        ax = axs[i] if pairs else axs.flat[i]
        draw(item, ax)
        if pairs and isinstance(item, dict) and item:
            _titled(ax[0], item)
    for extra in (axs.flat[len(items):] if not pairs else []):
        extra.set_axis_off()
    return fig


def _as_figure(out):
    if hasattr(out, "savefig"):
        return out
    if hasattr(out, "figure"):
        return out.figure
    return np.ravel(out)[0].figure


# --------------------------------------------------------------------------
# summary table
# --------------------------------------------------------------------------

def _fmt(x, digits=3):
    x = float(x)
    return f"{x:.{digits}g}" if np.isfinite(x) else "–"


def summary_table(sweeps, profiles, measured, dma_out, surf_out, end_to_end, oracle) -> str:
    """Markdown table: recovered vs generating parameters, with the chapter's Tables 1, 3, 4."""
    from . import datasets

    t1 = datasets.load("busse2010_surfaces")
    t3 = datasets.load("busse2010_materials")
    lines = ["# fricxr demo: recovered vs generating parameters (SYNTHETIC virtual laboratory)", ""]
    shifts = dma_out["shifts"]
    err = shifts["log_aT"] - sweeps["true_log_aT"]
    rms = float(np.sqrt((err**2).mean()))
    wlf = dma_out["wlf"]
    lines += ["## DMA", "",
              f"log a_T rms error vs generating law: {rms:.4f} decades over {sweeps.sizes['temperature']} isotherms", "",
              "| quantity | recovered | generating / chapter |", "|---|---|---|",
              f"| WLF C1 (Ferry sign) | {_fmt(wlf['C1'])} ± {_fmt(wlf['C1_stderr'])} | 3.85 |",
              f"| WLF C2 [K] | {_fmt(wlf['C2'])} ± {_fmt(wlf['C2_stderr'])} | 91.2 |", ""]
    if "arrhenius" in dma_out:
        arr = dma_out["arrhenius"]
        ea = arr.get("activation_energy")
        if ea is not None:
            lines += [f"Arrhenius below the WLF range: E_a = {_fmt(float(ea) / 1e3)} kJ/mol", ""]
    p = dma_out["material_parameters"]
    lines += ["| sample | m | m (Table 3) | n | n (Table 3) | E∞/E0 T-sweep | (Table 3) | E∞/E0 f-sweep | (Table 3) | A_b' [K] | (gen.) | A_b'' [K] | (gen.) |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    slope_s = np.atleast_1d(shifts.attrs.get("arrhenius_slope_storage", np.full(sweeps.sizes.get("filler", 1), np.nan)))
    slope_l = np.atleast_1d(shifts.attrs.get("arrhenius_slope_loss", np.full(sweeps.sizes.get("filler", 1), np.nan)))
    from .datasets import virtual_lab as vl

    for i, f in enumerate(sweeps["filler"].values):
        row3 = t3.sel(filler=f)
        pi = p.sel(filler=f)
        gen_s, gen_l = vl.VERTICAL_SLOPE_STORAGE_80 * f / 80, vl.VERTICAL_SLOPE_LOSS_80 * f / 80
        lines.append(f"| {str(row3['sample'].values)} | {_fmt(pi['m'])} | {_fmt(row3['m'])} | {_fmt(pi['n'])} | {_fmt(row3['n'])} | "
                     f"{_fmt(pi['modulus_ratio_tsweep'])} | {_fmt(row3['modulus_ratio_tsweep'])} | "
                     f"{_fmt(pi['modulus_ratio_fsweep'])} | {_fmt(row3['modulus_ratio_fsweep'])} | "
                     f"{_fmt(slope_s[i])} | {_fmt(gen_s)} | {_fmt(slope_l[i])} | {_fmt(gen_l)} |")
    d = surf_out["descriptors"]
    lines += ["", "## Surfaces", "", "| substrate | D1 | (Table 1) | D2 | (T1) | ξ⊥ [µm] | (T1) | ξ∥ [µm] | (T1) | λ2 [µm] | (T1) | s | (T1) |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for sub in d["substrate"].values:
        r, g = d.sel(substrate=sub), t1.sel(substrate=sub)
        lines.append(f"| {sub} | {_fmt(r.D1)} | {_fmt(g.D1)} | {_fmt(r.D2)} | {_fmt(g.D2)} | {_fmt(r.xi_perp * 1e6)} | {_fmt(g.xi_perp * 1e6)} | "
                     f"{_fmt(r.xi_par * 1e6)} | {_fmt(g.xi_par * 1e6)} | {_fmt(r.lambda2 * 1e6)} | {_fmt(g.lambda2 * 1e6)} | {_fmt(r.s)} | {_fmt(g.s)} |")
    lines += ["", "(The synthetic profiles have Gaussian heights; their summit parameter s is what it is, not Table 1's 1.25.)",
              "", "## Friction fits", "",
              "b from wet, τ0 and v_c from dry friction. *generating inputs*: fitted with the generating master curves and Table 1 "
              "surfaces (tests the fit); *end to end*: with the master curves and descriptors recovered above.", "",
              "| sample | substrate | b gen. | b (gen. inputs) | b (end to end) | τ0 gen. [kPa] | τ0 (gen. inputs) | τ0 (end to end) | v_c gen. [mm/s] | v_c (gen. inputs) | v_c (end to end) |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for f in measured["filler"].values:
        for sub in measured["substrate"].values:
            g = measured.sel(filler=f, substrate=sub)
            o, e = oracle.sel(filler=f, substrate=sub), end_to_end.sel(filler=f, substrate=sub)
            sample = str(measured["sample"].sel(filler=f).values) if "sample" in measured.coords else f"{f:g} phr"
            lines.append(f"| {sample} | {sub} | {_fmt(g.true_b)} | {_fmt(o.b)} | {_fmt(e.b)} | {_fmt(g.true_tau0 / 1e3)} | "
                         f"{_fmt(o.tau0 / 1e3)} | {_fmt(e.tau0 / 1e3)} | {_fmt(g.true_vc * 1e3)} | {_fmt(o.vc * 1e3)} | {_fmt(e.vc * 1e3)} |")
    lines += ["", "Generating values are the chapter's Table 4 (Busse, Le Gal, Klüppel 2010); asphalt S0K has none.", ""]
    return "\n".join(lines)


# --------------------------------------------------------------------------
# the real-data path and single stages on user files
# --------------------------------------------------------------------------

def flag_summary(simulation: xr.Dataset) -> str:
    """Markdown lines counting the points of a simulation that carry each flag."""
    names = [v for v in simulation.data_vars if v.startswith("flag_")]
    total = int(np.prod([simulation.sizes[d] for d in simulation["mu_hys"].dims]))
    lines = ["## Simulation flags", "", f"Of {total} simulated points (compound × substrate × velocity):", ""]
    for name in names:
        lines.append(f"* {name[5:].replace('_', ' ')}: {int(simulation[name].sum())}")
    return "\n".join(lines) + "\n"


def run_real(out, *, progress: bool = True) -> dict:
    """DMA and surface stages on the bundled real measurements (ARES-G2, Eplexor, CAPTIF, Dektak)."""
    from . import datasets, surface

    out = Path(out)
    prog = Progress(4, progress)
    products = {}
    with prog.step("DMA: TA ARES-G2 sweeps of 3M 468MP (shear) and Eplexor sweeps of EMS-CA (tensile)"):
        with _quiet():
            ares = datasets.load("ares_3m468mp")
            eplexor = datasets.load("eplexor_raw")
            # ARES: the acrylic's spectrum has a double maximum, so the flank window is given;
            # Eplexor: EMS-CA superposes in E' only (not in E'' or tan δ), so only E' is matched
            options = {"ares": {"spectrum_window": (1e-6, 1e-1)}, "eplexor": {"quantities": ("storage",)}}
            for name, sweeps in (("ares", ares), ("eplexor", eplexor)):
                tref = float(sweeps["temperature"].values[np.argmin(np.abs(sweeps["temperature"].values - 20.0))])
                res = dma_stage(sweeps[["storage_modulus", "loss_modulus"]], tref, vertical=False, **options[name])
                products.update({f"{name}/{k}": v for k, v in res.items()})
    with prog.step("surface: CAPTIF road profile (plates trimmed, dropouts kept) and Dektak stylus scan"):
        with _quiet():
            captif = datasets.load("captif_station0")
            res = surface_stage(captif[["height"]])
            products.update({f"captif/{k}": v for k, v in res.items()})
            # a road HDC that does not level off before L/4 leaves the bifractal xi_par undetermined;
            # the monofractal fit is the meaningful summary there
            products["captif/monofractal"] = surface.fit_monofractal(res["hdc"])
            dektak = datasets.load("dektak")
            products["dektak/levelled"] = surface.level(dektak)
            dektak_rms = (float(surface.rms_height(dektak)), float(surface.rms_slope(dektak)))  # untilted, as SOURCE.md
    with prog.step("write netCDF archives"):
        for group, ds in products.items():
            _write(ds, out / "netcdf" / (group.replace("/", "_") + ".nc"))
        write_archive(products, out / "fricxr-demo-real.nc")
    with prog.step("figures"):
        import matplotlib

        matplotlib.use("Agg", force=False)
        paths = []
        for name, sweeps in (("ares", ares), ("eplexor", eplexor)):
            paths.append(_savefig(_figure("dma:isotherms", sweeps, products[f"{name}/shifts"]), out / "figures" / f"{name}_isotherms.png"))
            paths.append(_savefig(_figure("dma:master_curves", products[f"{name}/master"], representation=products[f"{name}/prony"]),
                                  out / "figures" / f"{name}_master_curves.png"))
            paths.append(_savefig(_figure("dma:shift_factors", products[f"{name}/shifts"], wlf=products[f"{name}/wlf"]),
                                  out / "figures" / f"{name}_shift_factors.png"))
        paths.append(_savefig(_figure("surface:overview", products["captif/levelled"], products["captif/hdc"],
                                      products["captif/bifractal"], products["captif/psd"], products["captif/summits"]),
                              out / "figures" / "captif_surface.png"))
    if progress:
        for name in ("ares", "eplexor"):
            w = products[f"{name}/wlf"]
            print(f"{name}: WLF C1 = {float(w['C1']):.3g}, C2 = {float(w['C2']):.4g} K at "
                  f"{products[f'{name}/shifts'].attrs['reference_temperature']:g} degC")
        d, mono = products["captif/descriptors"], products["captif/monofractal"]
        print("CAPTIF bifractal: " + ", ".join(f"{k} = {float(d[k]):.4g}" for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s"))
              + "; monofractal: " + ", ".join(f"{k} = {float(mono[k]):.4g} ± {float(mono[k + '_stderr']):.2g}"
                                             for k in ("D1", "xi_perp", "xi_par")))
        print(f"Dektak (untilted, non-uniform x): rms height {dektak_rms[0] * 1e6:.6f} um, rms slope {dektak_rms[1]:.6f}")
    return {"products": products, "figures": paths}


def run_mastercurve(files, out, *, reference_temperature=None, vertical=False):
    """``fricxr mastercurve``: DMA files → shifts, laws, master curve, Prony, spectrum (netCDF + PNG)."""
    from .io import read_dma

    out = Path(out)
    for path in files:
        sweeps = read_dma(path)
        temps = sweeps["temperature"].values
        tref = reference_temperature
        if tref is None:
            tref = float(temps[np.argmin(np.abs(temps - 20.0))])
        res = dma_stage(sweeps[["storage_modulus", "loss_modulus"]], tref, vertical=vertical)
        stem = Path(path).stem
        write_archive(res, out / f"{stem}_mastercurve.nc")
        _write(res["prony"], out / f"{stem}_prony.nc")
        _savefig(_figure("dma:master_curves", res["master"], representation=res["prony"]), out / f"{stem}_master_curves.png")
        _savefig(_figure("dma:shift_factors", res["shifts"], wlf=res["wlf"]), out / f"{stem}_shift_factors.png")
        w = res["wlf"]
        print(f"{path}: {sweeps.sizes['temperature']} isotherms, Tref = {tref:g} degC, WLF C1 = {float(w['C1']):.4g}, "
              f"C2 = {float(w['C2']):.4g} K; m = {float(res['material_parameters']['m']):.3f}; wrote {out}/{stem}_*")


def run_roughness(files, out):
    """``fricxr roughness``: profile files → HDC, PSD, descriptors (netCDF + PNG)."""
    from .io import read_profile

    out = Path(out)
    for path in files:
        profile = read_profile(path)
        res = surface_stage(profile[["height"]])
        stem = Path(path).stem
        write_archive(res, out / f"{stem}_roughness.nc")
        _write(res["descriptors"], out / f"{stem}_descriptors.nc")
        _savefig(_figure("surface:overview", res["levelled"], res["hdc"], res["bifractal"], res["psd"], res["summits"]),
                 out / f"{stem}_surface.png")
        d = res["descriptors"]
        print(f"{path}: " + ", ".join(f"{k} = {float(d[k]):.4g}" for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s"))
              + f"; wrote {out}/{stem}_*")


def _open(path, what):
    from .io import open_dataset

    path = Path(path)
    if not path.is_file():
        raise ReadError(f"{what} file {str(path)!r} does not exist or is not a file; give a netCDF file written by fricxr.")
    return open_dataset(path)


def _material(path):
    ds = _open(path, "material")
    if ds.attrs.get("representation") == "prony" or "relaxation_strength" in ds:
        return ds
    from .dma import fit_prony

    return fit_prony(ds)


def run_simulate(material, surface, out, *, pressure, vmin, vmax, b, tau0, vc, modulus_ratio=None, n=None):
    """``fricxr simulate``: material + descriptors → μ(v) (netCDF + PNG)."""
    mat = _material(material)
    sur = _open(surface, "surface")
    velocity = np.logspace(np.log10(vmin), np.log10(vmax), 60)
    kwargs = {"b": b}
    if tau0 > 0:
        kwargs.update(tau0=tau0, vc=vc, modulus_ratio=modulus_ratio, n=n)
    res = friction_stage(mat, sur, velocity, pressure, **kwargs)["simulation"]
    out = Path(out)
    _write(res, out / "simulation.nc")
    _savefig(_figure("friction:friction_curves", res), out / "friction_mu.png")
    _savefig(_figure("friction:contact_curves", res), out / "friction_contact.png")
    print(f"simulated {velocity.size} velocities {vmin:g}-{vmax:g} m/s at {pressure:g} Pa; wrote {out}/simulation.nc")


def run_fit(friction, material, surface, out, *, pressure, modulus_ratio=None, n=None):
    """``fricxr fit``: measured friction CSV → b, τ0, v_c (netCDF + PNG)."""
    from .io import read_friction

    measured = read_friction(friction)
    res = fit_stage(measured, _material(material), _open(surface, "surface"), pressure,
                    modulus_ratio=modulus_ratio, n=n)["fit"]
    out = Path(out)
    _write(res, out / "fit.nc")
    _savefig(_figure("fit:fit_overview", res), out / "fit_overview.png")
    for name in ("b", "tau0", "vc"):
        if name in res:
            print(f"{name} = {np.round(res[name].values, 6).tolist()}")
    print(f"wrote {out}/fit.nc")
