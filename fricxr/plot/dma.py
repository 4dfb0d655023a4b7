"""Plots of the viscoelastic stage (THEORY.md §3): isotherms, shift factors, master curves, spectrum.

Moduli are shown in MPa (display only), frequencies in Hz, on log axes.
Every function takes the labelled output of :mod:`fricxr.dma` and returns the
matplotlib Axes (or array of Axes) it drew on; a new Figure when ``ax`` is None.
"""

from __future__ import annotations

import numpy as np

from ..errors import FricxrTypeError
from ._common import colorbar, log_axis, new_axes

__all__ = ["isotherms", "shift_factors", "vertical_shifts", "master_curve", "master_curves", "relaxation_spectrum"]

_MPA = 1e-6
_LABEL = {"storage_modulus": "storage modulus", "loss_modulus": "loss modulus", "tan_delta": r"tan $\delta$"}


def _axes(ax, n=1, colorbar=False):
    return np.atleast_1d(new_axes(ax, n, panel=(5.0, 3.6), colorbar=colorbar)) if n > 1 else new_axes(ax, 1)


def _n_panels(ax, wanted):
    """Panels to draw: ``wanted``, or 1 when the caller passed a single Axes."""
    if ax is None:
        return wanted
    return min(wanted, np.atleast_1d(np.asarray(ax, dtype=object)).size)


def _need(ds, names, what, source, dims=None):
    """Refuse data that is not what the plot draws: variables missing, other dimensions, no points."""
    missing = [n for n in names if n not in ds.variables]
    if missing:
        raise FricxrTypeError(f"plot.dma.{what}: the data lack {missing}; pass the output of fricxr.dma.{source}.")
    if dims is not None:
        have = tuple(sorted(ds[names[0]].dims))
        if have != tuple(sorted(dims)):
            raise FricxrTypeError(f"plot.dma.{what}: {names[0]!r} has the dimensions {have}, this plot draws data over "
                                  f"{tuple(dims)}; pass the output of fricxr.dma.{source} (select one curve first "
                                  "with .sel()/.isel() if there are more).")
        if ds[names[0]].size == 0:
            raise FricxrTypeError(f"plot.dma.{what}: {names[0]!r} holds no points; nothing to draw.")


def _letter(ds):
    """E for tensile data, G for shear (``attrs["deformation"]``)."""
    return "E" if str(ds.attrs.get("deformation", "shear")).lower() in ("tensile", "extension", "e") else "G"


def _symbol(ds, name):
    g = _letter(ds)
    return {"storage_modulus": f"{g}'", "loss_modulus": f"{g}''", "tan_delta": r"tan $\delta$"}[name]


def _colours(values):
    import matplotlib.pyplot as plt

    v = np.asarray(values, dtype=float)
    norm = plt.Normalize(v.min(), v.max() if v.max() > v.min() else v.min() + 1)
    return plt.cm.coolwarm, norm


def isotherms(sweeps, shifts=None, *, quantity="storage_modulus", ax=None):
    """Isotherms of ``quantity`` vs frequency; with ``shifts`` a second panel after shifting.

    Parameters
    ----------
    sweeps : xarray.Dataset
        DMA sweep (temperature, frequency).
    shifts : xarray.Dataset, optional
        Shift table; the right panel shows a_T f and G / b_T.
    quantity : {'storage_modulus', 'loss_modulus', 'tan_delta'}
    ax : Axes or pair of Axes, optional
        Where to draw; with ``shifts`` and a single Axes only the shifted isotherms are drawn.

    Returns
    -------
    Axes, or an array of two Axes (unshifted, shifted)

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> shifts = fricxr.dma.shift_factors(sweeps, 20.0)
    >>> axes = isotherms(sweeps, shifts)                            # as measured | shifted
    >>> [ax.get_xlabel() for ax in axes]
    ['frequency f [Hz]', 'reduced frequency $a_T f$ [Hz]']
    """
    if quantity not in ("storage_modulus", "loss_modulus", "tan_delta"):
        raise FricxrTypeError(f"plot.dma.isotherms: quantity={quantity!r}; use 'storage_modulus', 'loss_modulus' or "
                              "'tan_delta'.")
    _need(sweeps, ("storage_modulus", "loss_modulus"), "isotherms", "shift_factors input (a DMA sweep)",
          dims=("temperature", "frequency"))
    panels = _n_panels(ax, 2 if shifts is not None else 1)
    axs = np.atleast_1d(_axes(ax, panels, colorbar=True))
    if shifts is None:
        raw, shifted = axs[0], None
    elif panels == 2:
        raw, shifted = axs
    else:
        raw, shifted = None, axs[0]
    cmap, norm = _colours(sweeps.temperature.values)
    y = sweeps["loss_modulus"] / sweeps["storage_modulus"] if quantity == "tan_delta" else sweeps[quantity]
    scale = 1.0 if quantity == "tan_delta" else _MPA
    f = sweeps.frequency.values
    values = y.transpose("temperature", "frequency").values * scale
    temps = sweeps.temperature.values
    # one collection per panel (not one Line2D per isotherm): the same picture with far fewer artists
    colour_of_point = np.repeat(temps, f.size)
    if raw is not None:
        from matplotlib.collections import LineCollection

        segments = [np.column_stack([f, yy]) for yy in values]
        raw.add_collection(LineCollection(segments, colors=cmap(norm(temps)), linewidths=0.8))
        raw.scatter(np.tile(f, temps.size), values.ravel(), s=9, c=colour_of_point, cmap=cmap, norm=norm)
        raw.autoscale_view()
    if shifted is not None:
        ab = np.array([_shift_of(shifts.sel(temperature=T, method="nearest"), quantity) for T in temps])
        shifted.scatter((ab[:, :1] * f).ravel(), (values / ab[:, 1:]).ravel(), s=9, c=colour_of_point, cmap=cmap,
                        norm=norm)
    unit = "" if quantity == "tan_delta" else " [MPa]"
    label = f"{_symbol(sweeps, quantity)}{unit}"
    if raw is not None:
        log_axis(raw)
        raw.set(xlabel="frequency f [Hz]", ylabel=label, title="isotherms")
    if shifted is not None:
        log_axis(shifted)
        tref = shifts.attrs.get("reference_temperature", float("nan"))
        shifted.set(xlabel=r"reduced frequency $a_T f$ [Hz]", ylabel=label, title=f"shifted to {tref:g} °C")
    import matplotlib.pyplot as plt

    colorbar(axs[-1].figure, plt.cm.ScalarMappable(norm=norm, cmap=cmap), "temperature [°C]", ax=axs[-1])
    return axs if axs.size > 1 else axs[0]


def _shift_of(s, quantity):
    """(a_T, b_T) of one isotherm for ``quantity`` (b_T = 1 without vertical shifts)."""
    a = 10.0 ** float(s["log_aT"])
    b = 1.0
    if quantity != "tan_delta" and f"log_bT_{quantity.split('_')[0]}" in s:
        b = 10.0 ** float(s[f"log_bT_{quantity.split('_')[0]}"])
    elif quantity == "tan_delta" and "log_bT_loss" in s:
        b = 10.0 ** float(s["log_bT_loss"] - s["log_bT_storage"])
    return a, b


def shift_factors(shifts, *, wlf=None, arrhenius=None, ax=None):
    """log a_T vs temperature with error bars, and the WLF / Arrhenius fits (results of fit_wlf, fit_arrhenius).

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> shifts = fricxr.dma.shift_factors(sweeps, 20.0)
    >>> ax = shift_factors(shifts, wlf=fricxr.dma.fit_wlf(shifts))
    >>> ax.get_xlabel(), len(ax.lines)                                # data, WLF, reference
    ('temperature T [°C]', 3)
    """
    from ..dma.laws import arrhenius_log, wlf_log_aT

    _need(shifts, ("log_aT",), "shift_factors", "shift_factors")
    ax = _axes(ax)
    T = shifts.temperature.values
    err = shifts["log_aT_stderr"].values if "log_aT_stderr" in shifts else None
    ax.errorbar(T, shifts.log_aT.values, yerr=err, fmt="o", ms=4, color="k", label="shift factors")
    flagged = shifts["shift_flag"].values != 0 if "shift_flag" in shifts else np.zeros(T.size, bool)
    if flagged.any():
        ax.plot(T[flagged], shifts.log_aT.values[flagged], "s", mfc="none", mec="r", ms=9, label="flagged")
    tt = np.linspace(T.min(), T.max(), 200)
    if wlf is not None:
        lo, hi = wlf.attrs.get("temperature_min", T.min()), wlf.attrs.get("temperature_max", T.max())
        t = tt[(tt >= lo) & (tt <= hi)]
        y = wlf_log_aT(t, float(wlf.C1), float(wlf.C2), wlf.attrs["reference_temperature"]) + float(wlf.get("offset", 0.0))
        ax.plot(t, y, "-", color="C0", label=f"WLF C1={float(wlf.C1):.2f}, C2={float(wlf.C2):.1f} K")
    if arrhenius is not None:
        lo, hi = arrhenius.attrs.get("temperature_min", T.min()), arrhenius.attrs.get("temperature_max", T.max())
        t = tt[(tt >= lo) & (tt <= hi)]
        y = arrhenius_log(t, float(arrhenius.slope), arrhenius.attrs["reference_temperature"]) + float(arrhenius.offset)
        ax.plot(t, y, "--", color="C1",
                label=f"Arrhenius E_a={float(arrhenius.activation_energy) / 1e3:.0f} kJ/mol")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set(xlabel="temperature T [°C]", ylabel=r"log$_{10}$ $a_T$",
           title=f"horizontal shift factors (T_ref = {shifts.attrs.get('reference_temperature'):g} °C)")
    ax.legend(fontsize="small")
    return ax


def vertical_shifts(shifts, *, ax=None):
    """log b_T of storage and loss modulus vs 1000/T [1/K] with the fitted Arrhenius lines.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> shifts = fricxr.dma.shift_factors(sweeps, 20.0)
    >>> ax = vertical_shifts(fricxr.dma.shift_factors(sweeps, 20.0, vertical=True))
    >>> ax.get_ylabel()
    'log$_{10}$ $b_T$'
    """
    _need(shifts, ("log_bT_storage", "log_bT_loss"), "vertical_shifts", "shift_factors(..., vertical=True)")
    ax = _axes(ax)
    x = 1000.0 / (shifts.temperature.values + 273.15)
    for name, c, lab in (("log_bT_storage", "C0", "storage"), ("log_bT_loss", "C3", "loss")):
        ax.plot(x, shifts[name].values, "o-", color=c, ms=4, label=f"{lab} modulus")
        slope = shifts.attrs.get(f"arrhenius_slope_{lab}")
        if isinstance(slope, float):
            ax.annotate(f"A = {slope:.0f} K", (x[0], shifts[name].values[0]), color=c, fontsize="small")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set(xlabel="1000 / T [1/K]", ylabel=r"log$_{10}$ $b_T$", title="vertical shift factors")
    ax.legend(fontsize="small")
    return ax


def master_curve(master, representation=None, *, ax=None):
    """Master curves of G', G'' (or E', E''; left, log-log) and tan delta (right).

    Points are coloured by the isotherm they come from when the master curve
    was built from isotherms (coordinate ``source_temperature``); a tabulated
    master curve is drawn in one colour, without a colour bar.
    ``representation`` (from fit_prony / fit_polynomial) is drawn as lines.

    Parameters
    ----------
    ax : Axes or pair of Axes, optional
        Where to draw; a single Axes receives the moduli only.

    Returns
    -------
    array of Axes (moduli, tan delta), or the single Axes given

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> shifts = fricxr.dma.shift_factors(sweeps, 20.0)
    >>> axes = master_curve(fricxr.dma.master_curve(sweeps, shifts))
    >>> len(axes), axes[0].get_xlabel()
    (2, 'reduced frequency [Hz]')
    """
    _need(master, ("storage_modulus", "loss_modulus"), "master_curve", "master_curve", dims=("frequency",))
    panels = _n_panels(ax, 2)
    axs = np.atleast_1d(_axes(ax, panels, colorbar="source_temperature" in master.coords))
    f = master.frequency.values
    if "source_temperature" in master.coords:
        src = master["source_temperature"].values
        cmap, norm = _colours(src)
        style = {"c": src, "cmap": cmap, "norm": norm}
    else:
        cmap = None
        style = {"color": "C0"}
    td = master["tan_delta"] if "tan_delta" in master else master["loss_modulus"] / master["storage_modulus"]
    axs[0].scatter(f, master.storage_modulus.values * _MPA, s=8, marker="o",
                   label=_symbol(master, "storage_modulus"), **style)
    axs[0].scatter(f, master.loss_modulus.values * _MPA, s=8, marker="^",
                   label=_symbol(master, "loss_modulus"), **style)
    if panels > 1:
        axs[1].scatter(f, td.values, s=8, **style)
    if representation is not None:
        from ..dma import evaluate

        ff = np.logspace(np.log10(representation.attrs["frequency_min"]),
                         np.log10(representation.attrs["frequency_max"]), 300)
        ev = evaluate(representation, ff)
        kind = representation.attrs.get("representation")
        axs[0].plot(ff, ev.storage_modulus.values * _MPA, "k-", lw=1, label=f"{kind} fit")
        axs[0].plot(ff, ev.loss_modulus.values * _MPA, "k--", lw=1)
        if panels > 1:
            axs[1].plot(ff, ev.tan_delta.values, "k-", lw=1)
    for a in axs:
        log_axis(a)
    tref = master.attrs.get("reference_temperature", float("nan"))
    axs[0].set(xlabel="reduced frequency [Hz]", ylabel=f"{_letter(master)}', {_letter(master)}'' [MPa]",
               title=f"master curve at {tref:g} °C")
    if panels > 1:
        axs[1].set(xlabel="reduced frequency [Hz]", ylabel=r"tan $\delta$")
    axs[0].legend(fontsize="small")
    if cmap is not None:
        import matplotlib.pyplot as plt

        colorbar(axs[-1].figure, plt.cm.ScalarMappable(norm=norm, cmap=cmap), "isotherm [°C]", ax=axs[-1])
    return axs if ax is None or panels > 1 else axs[0]


def relaxation_spectrum(spectrum, m=None, *, slope=None, ax=None):
    """H(tau) on log-log axes; with ``m`` (or ``slope``; from spectrum_slope) the slope line over its window.

    Returns the Axes drawn on (``ax`` when given).

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> shifts = fricxr.dma.shift_factors(sweeps, 20.0)
    >>> spectrum = fricxr.dma.relaxation_spectrum(fricxr.dma.master_curve(sweeps, shifts))
    >>> ax = relaxation_spectrum(spectrum)
    >>> ax.get_ylabel().endswith("[MPa]"), ax.get_xscale()
    (True, 'log')
    """
    m = slope if m is None else m
    _need(spectrum, ("relaxation_spectrum",), "relaxation_spectrum", "relaxation_spectrum")
    ax = _axes(ax)
    H = spectrum["relaxation_spectrum"]
    tau = spectrum.relaxation_time.values
    extra = [d for d in H.dims if d != "relaxation_time"]
    rows = H.transpose(*extra, "relaxation_time").values.reshape(-1, tau.size)
    for k, row in enumerate(rows):
        ax.plot(tau, row * _MPA, "-", color=f"C{k}")
    if m is not None:
        lo, hi = m.attrs["window_min"], m.attrs["window_max"]
        steep = np.asarray(m.attrs.get("steepest_window", [lo, hi]), dtype=float).reshape(-1, 2)
        for k, (row, mv) in enumerate(zip(rows, np.atleast_1d(m.values).ravel())):
            s_lo, s_hi = steep[min(k, len(steep) - 1)]
            t0 = np.sqrt(s_lo * s_hi)
            pos = row > 0
            h0 = np.exp(np.interp(np.log(t0), np.log(tau[pos]), np.log(row[pos])))
            tt = np.array([lo, hi])
            ax.plot(tt, h0 * (tt / t0) ** (-mv) * _MPA, "k--", lw=1.2)
            ax.annotate(f"m = {mv:.3f}", (t0, h0 * _MPA), textcoords="offset points", xytext=(5, 8),
                        fontsize="small")
        ax.axvspan(lo, hi, color="0.9", zorder=0)
    log_axis(ax)
    ax.set(xlabel=r"relaxation time $\tau$ [s]", ylabel=r"H($\tau$) [MPa]",
           title="relaxation spectrum (Williams–Ferry)")
    return ax


#: alias (plural form used in the notebooks)
master_curves = master_curve
