"""Plots of Persson's theory beside the DIK model (:func:`fricxr.friction.persson` output).

* :func:`theories` — μ(v) of both theories side by side, one colour per case.
* :func:`contact` — P(q) and G(q) of Persson's contact theory against wavenumber.
* :func:`power_spectrum` — a PSD (1-D or 2-D) in log-log axes.

Velocities in m/s (the unit of the CLI's options), wavenumbers in 1/m (display only; the data stay SI).
A new figure's title states the conditions (σ0 when given, T, q1).
Every function takes ``ax=`` (``axes=`` is the same) and returns the axes it
drew on; new figures use the fixed layout and light log axes of
:mod:`fricxr.plot._common`.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import FricxrTypeError, SchemaError
from ._common import VELOCITY_UNIT, colorbar, conditions_text, decimate, log_axis, new_axes, temperature_of, title

__all__ = ["theories", "contact", "power_spectrum"]

_V = 1.0  # velocities shown in m/s


def _axes(ax, axes, ncols):
    """The Axes to draw on: ``ax`` or its alias ``axes``, else new ones in the fixed layout."""
    if ax is not None and axes is not None:
        raise FricxrTypeError("give ax= or its alias axes=, not both.")
    return np.atleast_1d(new_axes(ax if ax is not None else axes, ncols, panel=(4.4, 3.3)))


def _need(ds, names, what):
    if not isinstance(ds, xr.Dataset):
        raise FricxrTypeError(f"{what}: expected a Dataset, got {type(ds).__name__}.")
    for n in names:
        if n not in ds:
            raise SchemaError(f"{what}: variable {n!r} is missing; present are {list(ds.data_vars)}.")


def _cases(da, keep):
    """(label, 1-D DataArray over ``keep``) for every combination of the other dims."""
    other = [d for d in da.dims if d != keep]
    if not other:
        return [("", da)]
    stacked = da.stack(case=other)
    out = []
    for i in range(stacked.sizes["case"]):
        one = stacked.isel(case=i)
        label = ", ".join(f"{d}={one[d].item()}" if d != "filler" or "sample" not in da.coords
                          else str(da["sample"].sel(filler=one[d].item()).item()) for d in other)
        out.append((label, one))
    return out


def theories(persson_result, dik_result=None, *, measured=None, ax=None, axes=None, pressure=None, temperature=None):
    """μ(v): Persson's μ_visc (left) and the DIK model's μ_Hys (right), same cases, same colours.

    Parameters
    ----------
    persson_result : xarray.Dataset
        :func:`fricxr.friction.persson` output.
    dik_result : xarray.Dataset, optional
        :func:`fricxr.friction.simulate` output (``mu_hys``).
    measured : xarray.DataArray, optional
        Measured wet μ over ``velocity`` (and the case dims), drawn as markers on both panels.
    ax, axes : matplotlib Axes, optional
        One Axes (Persson only) or two (with ``dik_result``); new ones when not given.
    pressure, temperature : float, optional
        Nominal pressure σ0 [Pa] and test temperature [degC] for the title of a new figure (the result
        records neither; without ``temperature`` the reference temperature is named when it was used).

    Returns
    -------
    numpy.ndarray of Axes

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> material = fricxr.dma.synthetic_compound(300.0, 0.45)
    >>> surfaces = fricxr.datasets.load("busse2010_surfaces")
    >>> road = fricxr.surface.bifractal_psd(surfaces, np.logspace(2, 6, 41))
    >>> v = np.logspace(-5, -2, 6)
    >>> persson_result = fricxr.friction.persson(material, road, v, 12.3e3, temperature=20.0)
    >>> dik = fricxr.friction.simulate(material, surfaces, v, 12.3e3, b=7.0, temperature=20.0)
    >>> axes = theories(persson_result, dik)
    >>> len(axes) >= 1
    True
    """
    _need(persson_result, ("mu_visc",), "plot.persson.theories")
    n = 1 if dik_result is None else 2
    new = ax is None and axes is None
    axes = _axes(ax, axes, n)
    if new:
        title(axes[0].figure, "Persson's viscoelastic friction, " + _conditions(persson_result, pressure, temperature)
              + ("; DIK with the fitted b" if dik_result is not None else ""))
    colours = {}
    for label, da in _cases(persson_result["mu_visc"], "velocity"):
        line, = axes[0].plot(da["velocity"] * _V, da, label=label or "Persson")
        colours[label] = line.get_color()
    axes[0].set_title("Persson: $\\mu_\\mathrm{visc}$")
    if dik_result is not None:
        _need(dik_result, ("mu_hys",), "plot.persson.theories")
        for label, da in _cases(dik_result["mu_hys"], "velocity"):
            axes[1].plot(da["velocity"] * _V, da, color=colours.get(label), label=label or "DIK")
        axes[1].set_title("DIK: $\\mu_\\mathrm{Hys}$")
    if measured is not None:
        for label, da in _cases(measured, "velocity"):
            for ax in axes[:n]:
                ax.plot(da["velocity"] * _V, da, "o", ms=3, mfc="none", color=colours.get(label, "k"))
    for one in axes[:n]:
        log_axis(one, "x")
        one.set_xlabel(f"sliding velocity [{VELOCITY_UNIT}]")
        one.set_ylabel("friction coefficient [1]")
        one.grid(True, which="major", alpha=0.3)
    axes[0].legend(fontsize=7)
    return axes


def contact(persson_result, *, ax=None, axes=None, pressure=None, temperature=None):
    """P(q) (left) and G(q) (right) of Persson's contact theory; needs ``persson(..., detail=True)``.

    ``pressure`` [Pa] and ``temperature`` [degC] go into the title of a new figure.

    Returns
    -------
    numpy.ndarray of two Axes

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> material = fricxr.dma.synthetic_compound(300.0, 0.45)
    >>> surfaces = fricxr.datasets.load("busse2010_surfaces")
    >>> road = fricxr.surface.bifractal_psd(surfaces, np.logspace(2, 6, 41))
    >>> result = fricxr.friction.persson(material, road, np.logspace(-5, -2, 6), 12.3e3, temperature=20.0, detail=True)
    >>> axes = contact(result)
    >>> len(axes) >= 2
    True
    """
    _need(persson_result, ("contact_area_ratio_q", "persson_G"), "plot.persson.contact (use detail=True)")
    new = ax is None and axes is None
    axes = _axes(ax, axes, 2)
    if new:
        title(axes[0].figure, "Persson's contact mechanics, " + _conditions(persson_result, pressure, temperature))
    shown = _fewer_velocities(persson_result[["contact_area_ratio_q", "persson_G"]])
    if shown.sizes.get("velocity", 0) < persson_result.sizes.get("velocity", 0):
        axes[0].set_title(f"{shown.sizes['velocity']} of {persson_result.sizes['velocity']} velocities shown",
                          fontsize="small")
    by_velocity = _velocity_colours(shown["persson_G"])
    for i, (name, ylabel) in enumerate((("contact_area_ratio_q", "$P(q) = A(q)/A_0$ [1]"),
                                        ("persson_G", "$G(q)$ [1]"))):
        cases = _cases(shown[name], "wavenumber")
        for k, (label, da) in enumerate(cases):
            colour = by_velocity[0](by_velocity[1](k)) if by_velocity else None
            axes[i].plot(*decimate(da["wavenumber"].values, da.values, log_x=True), label=label, color=colour)
        log_axis(axes[i])
        axes[i].set_xlabel("wavenumber q [1/m]")
        axes[i].set_ylabel(ylabel)
        axes[i].grid(True, which="major", alpha=0.3)
    if by_velocity:
        import matplotlib.cm

        cmap, _, norm = by_velocity
        colorbar(axes[-1].figure, matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), f"log10 velocity [{VELOCITY_UNIT}]",
                 ax=axes[-1])
    elif len(_cases(shown["persson_G"], "wavenumber")) <= 12:
        axes[0].legend(fontsize=7)
    return axes


def _conditions(res, pressure, temperature=None) -> str:
    """σ0 (given), T (given, else the test or the reference temperature) and q1 [1/m] of a Persson result."""
    temperature = temperature_of(res) if temperature is None else temperature
    q1 = res["q1"] if "q1" in res.data_vars else res.attrs.get("q1")    # a variable when chosen per surface
    shown_q1 = None
    if q1 is not None and not isinstance(q1, str) and np.size(q1) == 1:
        shown_q1 = f"{float(q1):.3g} 1/m"
    elif q1 is not None and not isinstance(q1, str):
        shown_q1 = f"{float(np.min(q1)):.3g}–{float(np.max(q1)):.3g} 1/m"
    return conditions_text(pressure, temperature, q1=shown_q1) or "conditions: see data"


#: at most this many curves per panel of :func:`contact`: beyond, velocities are thinned (evenly over the grid)
MAX_LINES = 60


def _fewer_velocities(ds):
    """``ds`` with at most :data:`MAX_LINES` curves: every case, velocities thinned evenly when there are too many."""
    if "velocity" not in ds.dims:
        return ds
    others = int(np.prod([n for d, n in ds.sizes.items() if d not in ("velocity", "wavenumber")]))
    keep = max(1, MAX_LINES // max(others, 1))
    if keep >= ds.sizes["velocity"]:
        return ds
    order = np.argsort(ds["velocity"].values)
    picks = order[np.unique(np.round(np.linspace(0, ds.sizes["velocity"] - 1, keep)).astype(int))]
    return ds.isel(velocity=np.sort(picks))


def _velocity_colours(da):
    """(cmap, case index -> position in [0, 1], Normalize) when the cases are velocities only, else None."""
    other = [d for d in da.dims if d != "wavenumber"]
    if other != ["velocity"] or da.sizes["velocity"] < 2:
        return None
    import matplotlib
    from matplotlib.colors import Normalize

    log_v = np.log10(da["velocity"].values * _V)
    norm = Normalize(log_v.min(), log_v.max())
    return matplotlib.colormaps["viridis"], lambda k: float(norm(log_v[k])), norm


def power_spectrum(psd, *, ax=None, label=None):
    """A PSD over wavenumber in log-log axes (unit and dimension from its attrs); returns the Axes.

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> material = fricxr.dma.synthetic_compound(300.0, 0.45)
    >>> surfaces = fricxr.datasets.load("busse2010_surfaces")
    >>> road = fricxr.surface.bifractal_psd(surfaces, np.logspace(2, 6, 41))
    >>> ax = power_spectrum(road)
    >>> ax.get_xscale(), ax.get_yscale()
    ('log', 'log')
    """
    _need(psd, ("psd",), "plot.persson.power_spectrum")
    ax = new_axes(ax, 1, panel=(4.4, 3.3))
    for lab, da in _cases(psd["psd"], "wavenumber"):
        ax.plot(*decimate(da["wavenumber"].values, da.values, log_x=True), label=label or lab or None)
    dim = psd.attrs.get("psd_dimension", psd["psd"].attrs.get("psd_dimension"))
    log_axis(ax)
    ax.set_xlabel("wavenumber q [1/m]")
    ax.set_ylabel(f"{'areal' if dim == 2 else 'profile'} PSD C(q) [{psd['psd'].attrs.get('units', '')}]")
    ax.grid(True, which="major", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    return ax
