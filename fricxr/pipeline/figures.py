"""Figures of the demo and the CLI runners: one list of ``(file name, maker)`` per stage.

A *maker* is a function without arguments that returns what a
:mod:`fricxr.plot` function returns (a Figure, Axes or array of Axes);
:func:`render` draws each and writes it as PNG.  Sheets of several compounds
use :func:`fricxr.plot._common.grid` (fixed layout, one shared colour bar).
"""

from __future__ import annotations

import contextlib
import contextvars
from pathlib import Path

from .output import save_figure

#: whether :func:`render` draws (False inside ``drawing(False)``: the CLI's ``--no-figures``)
_DRAWING = contextvars.ContextVar("fricxr_drawing", default=True)


@contextlib.contextmanager
def drawing(enabled: bool = True):
    """Within this block :func:`render` draws (True) or draws nothing and returns [] (False, ``--no-figures``)."""
    token = _DRAWING.set(bool(enabled))
    try:
        yield
    finally:
        _DRAWING.reset(token)


def _agg():
    import matplotlib

    if matplotlib.get_backend().lower() != "agg":
        matplotlib.use("Agg", force=False)


def case_labels(ds) -> list[dict]:
    """One selection dict per compound (``filler``), or [] when there is no case dim."""
    return [{"filler": float(f)} for f in ds["filler"].values] if "filler" in ds.dims else []


def pick(ds, case):
    """``ds.sel(case)``, or ``ds`` for an empty case."""
    return ds.sel(case) if case else ds


def case_title(case) -> str:
    return ", ".join(f"{k} {v:g} phr" for k, v in case.items()) if case else ""


def _suffix(case: dict) -> str:
    return "".join(f"_{v:g}{k[:1]}" for k, v in case.items())


def dma_figures(sweeps, dma_out, prefix="dma_") -> list:
    """Isotherms of the most filled compound, shift factors, vertical shifts, master curves, spectra."""
    from ..plot import _common, dma as pdma

    shifts, master, spectrum = dma_out["shifts"], dma_out["master"], dma_out["spectrum"]
    cases = case_labels(sweeps)
    last = cases[-1] if cases else {}
    quantities = ["storage_modulus", "loss_modulus"]
    specs = [
        (f"{prefix}isotherms{_suffix(last)}.png", lambda: _common.grid(
            lambda q, ax: pdma.isotherms(pick(sweeps, last), pick(shifts, last), quantity=q, ax=ax),
            quantities, pairs=True, colorbar=True, titles=lambda q: case_title(last))),
        (f"{prefix}shift_factors.png", lambda: pdma.shift_factors(
            dma_out.get("shifts_horizontal", shifts), wlf=dma_out["wlf"], arrhenius=dma_out.get("arrhenius"))),
    ]
    if "log_bT_storage" in shifts:
        specs.append((f"{prefix}vertical_shifts.png", lambda: _common.grid(
            lambda c, ax: pdma.vertical_shifts(pick(shifts, c), ax=ax), cases[1:] or [{}], titles=case_title)))
    specs += [
        (f"{prefix}master_curves.png", lambda: _common.grid(
            lambda c, ax: pdma.master_curve(pick(master, c), pick(dma_out["prony"], c), ax=ax),
            cases or [{}], pairs=True, colorbar="source_temperature" in master.coords, sharex=True,
            titles=case_title)),
        (f"{prefix}relaxation_spectrum.png", lambda: _common.grid(
            lambda c, ax: pdma.relaxation_spectrum(pick(spectrum, c),
                                                   slope=pick(dma_out["material_parameters"]["m"], c), ax=ax),
            cases or [{}], titles=case_title)),
    ]
    return specs


def surface_figures(surf_out, name="surface", source=None) -> list:
    """One overview sheet (profile, distributions, HDC, PSD) per substrate (or one without the dim).

    ``source`` (e.g. the file name) goes into the sheet's title.
    """
    from ..plot import surface as psurf

    keys = ("levelled", "hdc", "bifractal", "psd", "summits")
    levelled = surf_out["levelled"]
    subs = list(levelled["substrate"].values) if "substrate" in levelled.dims else [None]

    def one(sub):
        sel = {"substrate": sub} if sub is not None else {}
        title = ", ".join(str(t) for t in (source, sub) if t is not None) or None
        return lambda: psurf.overview(*(pick(surf_out[k], sel) for k in keys), title=title)

    return [(f"{name}_{sub}.png" if sub is not None else f"{name}.png", one(sub)) for sub in subs]


def friction_figures(simulation, prefix="friction_", conditions=None) -> list:
    """μ_hys, μ_adh, μ and the contact quantities against velocity (``conditions``: text for the titles)."""
    from ..plot import friction as pfric

    return [(f"{prefix}mu.png", lambda: pfric.friction_curves(simulation, conditions=conditions)),
            (f"{prefix}contact.png", lambda: pfric.contact_curves(simulation, conditions=conditions))]


def fit_figures(fitted, name="fit_overview.png", state=None) -> list:
    """Measured beside fitted friction with residual panels (``state``: the test conditions for the title)."""
    from ..plot import fit as pfit

    return [(name, lambda: pfit.fit_overview(fitted, state=state))]


def persson_figures(persson_out, measured_wet, name="persson_vs_dik.png") -> list:
    """Persson's μ_visc (PSD of the profiles) beside the DIK μ_hys, with the wet measurements."""
    from ..plot import persson as pper
    from ..plot._common import log_axis
    from .stages import STUDY_PRESSURE, STUDY_TEMPERATURE

    theory = persson_out["persson"].sel(spectrum="profiles")

    def draw():
        axes = pper.theories(theory, persson_out["dik_wet"], measured=measured_wet, pressure=STUDY_PRESSURE,
                             temperature=STUDY_TEMPERATURE)
        top = max(float(ax.get_ylim()[1]) for ax in axes)
        for ax in axes:                      # the theories differ by decades: one shared log scale
            log_axis(ax, "y")
            ax.set_ylim(1e-2, top)
        return axes

    return [(name, draw)]


def persson_option_figures(options, name="persson_options.png") -> list:
    """μ_visc(v) at 1e-5 … 30 m/s for each Persson option side by side, and the flash temperature."""

    def draw():
        import matplotlib.pyplot as plt

        from ..plot._common import log_axis

        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
        for variant in options["variant"].values:
            one = options.sel(variant=variant)
            a.plot(one["velocity"], one["mu_visc"], label=str(variant))
            b.plot(one["velocity"], one["flash_temperature"], label=str(variant))
        for ax, ylabel in ((a, "mu_visc [1]"), (b, "flash temperature T(q1) [degC]")):
            log_axis(ax, "x")
            ax.set_xlabel("sliding velocity [m/s]")
            ax.set_ylabel(ylabel)
        a.legend(fontsize=8)
        a.set_title(f"Persson options: σ0 = {options.attrs['pressure'] / 1e6:g} MPa, T = {options.attrs['temperature']:g} °C")
        return [a, b]

    return [(name, draw)]


#: most worker processes :func:`render` starts (``FRICXR_FIGURE_WORKERS`` overrides; 1 draws in this process)
MAX_WORKERS = 4
#: fewer figures than this are drawn in this process (a CLI command's one or two: the workers' start does not pay)
MIN_PARALLEL_FIGURES = 4


def figure_workers(count: int) -> int:
    """Processes to draw ``count`` figures: the cores (at most :data:`MAX_WORKERS`); 1 without ``fork`` or for
    fewer than :data:`MIN_PARALLEL_FIGURES` figures."""
    import multiprocessing
    import os

    env = os.environ.get("FRICXR_FIGURE_WORKERS", "").strip()
    wanted = int(env) if env.isdigit() and int(env) > 0 else min(os.cpu_count() or 1, MAX_WORKERS)
    if "fork" not in multiprocessing.get_all_start_methods() or (not env and count < MIN_PARALLEL_FIGURES):
        return 1
    return max(1, min(wanted, count))


#: the figures of the running :func:`render` (the forked workers inherit them; makers are closures)
_JOBS: list = []


def _draw_one(index):
    import time

    from ..plot._common import as_figure

    name, make, folder, overwrite = _JOBS[index]
    t0 = time.process_time()
    path = save_figure(as_figure(make()), Path(folder) / name, overwrite=overwrite)
    return index, path, time.process_time() - t0


def render(specs, folder, *, overwrite: bool = False, timings: dict | None = None, workers: int | None = None) -> list[Path]:
    """Draw every ``(file name, maker)`` and write it into ``folder``; returns the paths written (in order).

    Several figures are drawn in parallel, in ``workers`` forked processes
    (default :func:`figure_workers`): matplotlib's fixed cost per Axes is most
    of the drawing, and the makers close over data already in memory, which
    ``fork`` shares without copying or pickling.  ``timings``, when given,
    receives the CPU seconds each figure took (drawing and writing).
    """
    global _JOBS

    if not _DRAWING.get():
        return []
    _agg()
    import matplotlib.pyplot  # noqa: F401  - loaded once here, shared by the workers

    specs = list(specs)
    workers = figure_workers(len(specs)) if workers is None else max(1, min(int(workers), len(specs)))
    _JOBS = [(name, make, folder, overwrite) for name, make in specs]
    try:
        if workers == 1:
            done = [_draw_one(i) for i in range(len(specs))]
        else:
            import multiprocessing

            with multiprocessing.get_context("fork").Pool(workers) as pool:
                done = sorted(pool.imap_unordered(_draw_one, range(len(specs))))
    finally:
        _JOBS = []
    if timings is not None:
        timings.update({specs[i][0]: cpu for i, _, cpu in done})
    return [path for _, path, _ in done]


def demo_figures(folder, sweeps, dma_out, surf_out, simulation, fitted, levelled=None, *, overwrite=False) -> list[Path]:
    """Every figure of the demo (``levelled`` is taken from ``surf_out``; kept for callers)."""
    specs = (dma_figures(sweeps, dma_out) + surface_figures(surf_out) + friction_figures(simulation)
             + fit_figures(fitted))
    return render(specs, folder, overwrite=overwrite)


def uncertainty_figures(out, measured, *, scatter=None, state=None) -> list:
    """μ(v) with its 68 % / 95 % bands beside the dry measurement (error bars: its scatter); variance shares."""
    from ..plot import _common, uncertainty as pun

    band, shares = out["band"], out["shares"]
    substrates = [{"substrate": s} for s in shares["substrate"].values] if "substrate" in shares.dims else [{}]
    return [("uncertainty_bands.png", lambda: pun.bands(band, measured, scatter=scatter, conditions=state)),
            ("uncertainty_shares.png", lambda: _common.grid(lambda c, ax: pun.shares(shares, case=c, ax=ax), substrates,
                                                            titles=lambda c: ", ".join(map(str, c.values()))))]
