"""Plots of a DIK friction simulation (:func:`fricxr.friction.simulate` output).

* :func:`friction_curves` — mu_hys, mu_adh and mu against velocity, one row per
  quantity, one column per substrate, one colour per filler.
* :func:`contact_curves` — real contact area ratio A_c/A_0 and gap distance d
  against velocity, like Figs. 16-17 of the reference study.
* :func:`friction_master_curve` — a friction master curve
  (:func:`fricxr.friction.friction_master_curve`): μ over the reduced
  velocity, one colour per measured temperature.

Velocities are shown in m/s (the unit of the CLI's ``--vmin``/``--vmax``),
lengths in µm and the area ratio in % (display only; the data stay SI).
Each figure's title states the conditions (σ0, T and the parameters given as
``conditions=``); a wet run (no adhesion anywhere) draws μ_Hys alone and says so.  Flagged points (lambda_min held at xi_par or at the
numerical floor, no contact solution) are drawn as open markers.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import FricxrTypeError, SchemaError
from ._common import VELOCITY_UNIT, conditions_text, decimate, log_axis, subplots, temperature_of, title

__all__ = ["friction_curves", "contact_curves", "friction_master_curve"]

_V_SCALE = 1.0  # velocities shown in m/s

_LABELS = {
    "mu_hys": (r"$\mu_\mathrm{Hys}$ [1]", 1.0),
    "mu_adh": (r"$\mu_\mathrm{Adh}$ [1]", 1.0),
    "mu": (r"$\mu = \mu_\mathrm{Hys} + \mu_\mathrm{Adh}$ [1]", 1.0),
    "contact_area_ratio": (r"$A_c/A_0$ [%]", 100.0),
    "gap_distance": (r"gap distance $d$ [µm]", 1e6),
    "lambda_min": (r"$\lambda_\mathrm{min}$ [µm]", 1e6),
    "penetration_depth": (r"$\langle z_p\rangle$ [µm]", 1e6),
    "shear_strength": (r"$\tau_s$ [MPa]", 1e-6),
}
_SEVERE = 1 | 2 | 16  # at xi_par, at floor, no contact solution


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _check(ds, variables):
    if not isinstance(ds, xr.Dataset):
        raise FricxrTypeError(f"expected the Dataset returned by fricxr.friction.simulate, got {type(ds).__name__}.")
    if "velocity" not in ds.dims:
        raise SchemaError("friction plot: the dataset has no 'velocity' dimension.")
    for name in variables:
        if name not in ds:
            raise SchemaError(f"friction plot: variable {name!r} is missing; present are {list(ds.data_vars)}.")


def _hue_label(ds, hue, value):
    if hue == "filler" and "sample" in ds.coords and ds["sample"].dims == ("filler",):
        return f"{ds['sample'].sel(filler=value).item()} ({value:g} phr)"
    if hue == "filler":
        return f"{value:g} phr"
    return f"{hue} = {value}"


def _panels(ds, variables, hue, col, figsize, log_y, ax=None):
    """Draw one panel per (variable, column value); returns the Figure."""
    plt = _plt()
    cols = list(ds[col].values) if col in ds.dims else [None]
    hues = list(ds[hue].values) if hue in ds.dims else [None]
    if ax is None:
        fig, axes = subplots(len(variables), len(cols), panel=(3.9, 2.4), sharex=True, top=0.65, hgap=0.3)
        if figsize is not None:
            fig.set_size_inches(*figsize)
    else:
        axes = np.asarray(ax, dtype=object)
        if axes.size != len(variables) * len(cols):
            raise FricxrTypeError(f"friction plot: ax= needs {len(variables)} × {len(cols)} Axes (variables × "
                                  f"{col}); got {axes.size}.")
        axes = axes.reshape(len(variables), len(cols))
        fig = axes[0, 0].figure
    cmap = plt.get_cmap("viridis")
    colours = [cmap(x) for x in np.linspace(0.0, 0.85, max(len(hues), 1))]
    flags = ds["flags"] if "flags" in ds else None
    for j, c in enumerate(cols):
        sub = ds.sel({col: c}) if c is not None else ds
        for i, name in enumerate(variables):
            ax = axes[i, j]
            label, scale = _LABELS.get(name, (f"{name} [{ds[name].attrs.get('units', '')}]", 1.0))
            for h, colour in zip(hues, colours):
                cur = sub.sel({hue: h}) if h is not None else sub
                v = cur["velocity"].values * _V_SCALE
                y = cur[name].transpose("velocity", ...).values * scale
                if y.ndim > 1:
                    raise SchemaError(f"friction plot: {name!r} has extra dims {cur[name].dims}; select one "
                                      "value of each (e.g. ds.sel(pressure=...)).")
                ax.plot(*decimate(v, y), color=colour, lw=1.6, label=_hue_label(ds, hue, h) if h is not None else None)
                if flags is not None:
                    bad = (cur["flags"].transpose("velocity", ...).values & _SEVERE) > 0
                    if bad.any():
                        ax.plot(v[bad], y[bad], "o", mfc="none", color=colour, ms=4)
            log_axis(ax, "x")
            if name in log_y:
                log_axis(ax, "y")
            ax.set_ylabel(label)
            ax.grid(True, which="major", alpha=0.25)
            if i == 0 and c is not None:
                ax.set_title(str(c))
        axes[-1, j].set_xlabel(f"velocity [{VELOCITY_UNIT}]")
    if hues != [None]:
        axes[0, -1].legend(fontsize=8, loc="best")
    return fig


_DEFAULT_FRICTION = ("mu_hys", "mu_adh", "mu")


def friction_curves(ds, *, variables=_DEFAULT_FRICTION, hue="filler", col="substrate", figsize=None,
                    log_y=(), ax=None, conditions=None):
    """mu_hys, mu_adh and mu vs velocity per substrate (columns) and filler (colours).

    Parameters
    ----------
    ds : xarray.Dataset
        Output of :func:`fricxr.friction.simulate` over ``velocity`` (and ``filler``, ``substrate``).
    variables : sequence of str
        Quantities, one row each.
    hue, col : str
        Dims mapped to colours and columns.
    log_y : sequence of str
        Variables drawn on a log y axis.
    ax : array of Axes, optional
        ``len(variables)`` × (number of columns) Axes to draw on.
    conditions : str, optional
        Conditions for the title (e.g. ``"σ0 = 12.3 kPa, T = 0 °C, b = 5"``); default σ0 and T from ``ds``.

    Returns
    -------
    matplotlib.figure.Figure
        With the default ``variables``, a wet run (μ_Adh zero everywhere) has the μ_Hys row only.

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> material = fricxr.dma.synthetic_compound(300.0, 0.45)
    >>> surfaces = fricxr.datasets.load("busse2010_surfaces")
    >>> result = fricxr.friction.simulate(material, surfaces, np.logspace(-5, -2, 12), 12.3e3, b=7.0, temperature=20.0)
    >>> fig = friction_curves(result)                                # wet: the mu_Hys row only
    >>> len(fig.axes)
    2
    """
    _check(ds, variables)
    wet = tuple(variables) == _DEFAULT_FRICTION and _no_adhesion(ds)
    if wet:
        variables = ("mu_hys",)
    fig = _panels(ds, list(variables), hue, col, figsize, set(log_y), ax)
    text = f"DIK friction, {conditions or _conditions(ds)}"
    title(fig, text + (" — wet (no adhesion): μ = μ_Hys" if wet else ""))
    return fig


def _no_adhesion(ds) -> bool:
    adh = np.asarray(ds["mu_adh"].values, dtype=float)
    return bool(np.all((adh == 0) | np.isnan(adh)))


def _conditions(ds) -> str:
    """σ0 and T as ``ds`` records them (the test temperature is the reference one when none was given)."""
    return conditions_text(ds.attrs.get("pressure"), temperature_of(ds)) or "conditions: see data"


def contact_curves(ds, *, variables=("contact_area_ratio", "gap_distance"), hue="filler", col="substrate",
                   figsize=None, log_y=("contact_area_ratio",), ax=None, conditions=None):
    """Real contact area ratio and gap distance vs velocity (Figs. 16-17 of the study).

    Parameters as in :func:`friction_curves`; the area ratio is drawn on a log axis by default.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> material = fricxr.dma.synthetic_compound(300.0, 0.45)
    >>> surfaces = fricxr.datasets.load("busse2010_surfaces")
    >>> result = fricxr.friction.simulate(material, surfaces, np.logspace(-5, -2, 12), 12.3e3, b=7.0, temperature=20.0)
    >>> fig = contact_curves(result)                                  # A_c/A_0 and d over v, one column per substrate
    >>> len(fig.axes)
    4
    """
    _check(ds, variables)
    fig = _panels(ds, list(variables), hue, col, figsize, set(log_y), ax)
    title(fig, f"DIK contact mechanics ({ds.attrs.get('closure', 'chapter')} closure), {conditions or _conditions(ds)}")
    return fig


def friction_master_curve(shifted, *, ax=None, measured=True):
    """μ over the reduced velocity a_T v, one colour per measured temperature (THEORY.md §8.6).

    Parameters
    ----------
    shifted : xarray.Dataset
        Output of :func:`fricxr.friction.friction_master_curve` (``mu`` over
        ``velocity`` with the ``source_temperature`` and ``measured_velocity``
        of each point).
    ax : matplotlib Axes, optional
        Draw into it (otherwise a new figure).
    measured : bool
        Also draw each temperature's points at their measured velocity (light),
        to show the shift.

    Returns
    -------
    matplotlib Axes
    """
    _check(shifted, ("mu",))
    if "source_temperature" not in shifted.coords:
        raise SchemaError("plot.friction.friction_master_curve: 'source_temperature' is missing; give the output of "
                          "fricxr.friction.friction_master_curve.")
    if ax is None:
        ax = subplots(1, 1)[1][0, 0]
    import matplotlib

    temps = np.unique(shifted["source_temperature"].values)
    cmap = matplotlib.colormaps["coolwarm"]
    for k, t in enumerate(temps):
        sel = shifted["source_temperature"].values == t
        colour = cmap(k / max(len(temps) - 1, 1))
        v = shifted["velocity"].values[sel] * _V_SCALE
        ax.plot(v, shifted["mu"].values[sel], "o", ms=4, color=colour, label=f"{t:g} °C")
        if measured and "measured_velocity" in shifted.coords:
            ax.plot(shifted["measured_velocity"].values[sel] * _V_SCALE, shifted["mu"].values[sel], ".",
                    ms=3, color=colour, alpha=0.3)
    tref = shifted.attrs.get("reference_temperature")
    log_axis(ax, "x")
    ax.set_xlabel(rf"reduced velocity $a_T v$ [{VELOCITY_UNIT}]" + (f" at {float(tref):g} °C" if tref is not None else ""))
    ax.set_ylabel(r"$\mu$ [1]")
    ax.legend(fontsize=7, title="measured at", title_fontsize=7)
    return ax
