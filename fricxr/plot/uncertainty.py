"""Plots of μ(v) bands (:func:`fricxr.uncertainty.propagate` output) and of the variance shares.

* :func:`bands` — the central μ(v) with its 68 % and 95 % bands shaded and the measurement with its
  scatter (error bars) on the same axes, one colour per case.
* :func:`shares` — each source's share of the variance of μ against velocity (stacked).

Velocities in m/s (display only; the data stay SI).  Every function takes ``ax=`` (``axes=`` is the
same) and returns the Axes it drew on; new figures use the fixed layout of :mod:`fricxr.plot._common`.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import FricxrTypeError, SchemaError
from ._common import VELOCITY_UNIT, log_axis, new_axes, title

__all__ = ["bands", "shares"]

#: band level -> fill opacity (the wider band lighter)
_ALPHA = {0.95: 0.18, 0.68: 0.35}


def _one_axes(ax, axes):
    if ax is not None and axes is not None:
        raise FricxrTypeError("give ax= or its alias axes=, not both.")
    return new_axes(ax if ax is not None else axes, 1, panel=(5.4, 3.8))


def _name(result):
    if not isinstance(result, xr.Dataset):
        raise FricxrTypeError(f"plot.uncertainty: expected a propagate() Dataset, got {type(result).__name__}.")
    for name in ("mu", "mu_visc"):
        if f"{name}_quantile" in result:
            return name
    raise SchemaError("plot.uncertainty.bands: no mu_quantile or mu_visc_quantile in the Dataset (use "
                      f"fricxr.uncertainty.propagate); present are {list(result.data_vars)}.")


def _cases(da, keep, skip=()):
    """(label, selection dict) for every combination of the dims other than ``keep`` and ``skip``."""
    other = [d for d in da.dims if d != keep and d not in skip]
    if not other:
        return [("", {})]
    out = []
    for idx in np.ndindex(*[da.sizes[d] for d in other]):
        sel = {d: i for d, i in zip(other, idx)}
        one = da.isel(sel)
        parts = []
        for d in other:
            value = one[d].item() if d in one.coords else sel[d]
            if d == "filler" and "sample" in one.coords:
                value = one["sample"].item()
            parts.append(f"{value}" if d in ("filler", "substrate") else f"{d}={value}")
        out.append((", ".join(parts), sel))
    return out


def _measurement(ax, measured, sel, colour, scatter, replicate_dim):
    m = measured.isel({k: v for k, v in sel.items() if k in measured.dims})
    if replicate_dim in m.dims:
        centre, err = m.mean(replicate_dim), m.std(replicate_dim, ddof=1)
    else:
        centre = m
        err = None if scatter is None else (scatter * m if np.ndim(scatter) == 0 else scatter.isel(
            {k: v for k, v in sel.items() if k in scatter.dims}))
    ax.errorbar(centre["velocity"].values, centre.values, yerr=None if err is None else np.asarray(err),
                fmt="o", ms=3.5, mfc="white", color=colour, capsize=2, lw=0.8)


def bands(result, measured=None, *, scatter=None, replicate_dim="replicate", levels=(0.95, 0.68), ax=None,
          axes=None, conditions=None):
    """μ(v) with its shaded bands and the measurement with its scatter on the same axes.

    Parameters
    ----------
    result : xarray.Dataset
        :func:`fricxr.uncertainty.propagate` output (``mu`` or ``mu_visc`` with ``<name>_quantile``).
    measured : xarray.DataArray, optional
        Measured μ over ``velocity`` (and the case dims); over ``replicate_dim`` too, its mean and
        standard deviation are drawn.
    scatter : float or DataArray, optional
        Scatter of a single measurement: a relative standard deviation (e.g. 0.03) or absolute
        values over ``velocity``, drawn as error bars.
    levels : sequence of {0.95, 0.68}
        The bands drawn (:data:`fricxr.uncertainty.LEVELS`).
    conditions : str, optional
        Text for the title of a new figure (e.g. ``conditions_text(pressure, temperature)``).

    Returns
    -------
    matplotlib Axes

    Examples
    --------
    >>> import numpy as np, xarray as xr, fricxr
    >>> from fricxr.datasets import virtual_lab
    >>> from fricxr.uncertainty import propagate
    >>> surf = virtual_lab.surfaces().sel(substrate="granite").assign(D2_stderr=0.01)
    >>> res = propagate(virtual_lab.materials().sel(filler=40.0), surf, np.logspace(-5, -2, 4), 12.3e3,
    ...                 {"b": 7.0}, sources="surface", draws=10, temperature=20.0)
    >>> ax = bands(res)
    >>> len(ax.collections) >= 2
    True
    """
    from ..uncertainty import LEVELS

    name = _name(result)
    bad = [lv for lv in levels if lv not in LEVELS]
    if bad:
        raise SchemaError(f"plot.uncertainty.bands: levels {bad}: use {sorted(LEVELS)}.")
    new = ax is None and axes is None
    ax = _one_axes(ax, axes)
    if new:
        sources = ", ".join(result.attrs.get("uncertainty_sources", []))
        symbol = "μ" if name == "mu" else "μ_visc"
        shown = ", ".join(f"{lv:.0%}" for lv in levels)
        draws = result.attrs.get("uncertainty_draws", "?")
        title(ax.figure, f"{symbol}(v) with {shown} bands from {sources} ({draws} draws)"
              + (f"; {conditions}" if conditions else ""))
    q = result[f"{name}_quantile"]
    for label, sel in _cases(result[name], "velocity"):
        centre = result[name].isel(sel)
        line, = ax.plot(centre["velocity"].values, centre.values, label=label or name)
        colour = line.get_color()
        for lv in levels:
            lo, hi = LEVELS[lv]
            ax.fill_between(centre["velocity"].values, q.isel(sel).sel(quantile=lo).values,
                            q.isel(sel).sel(quantile=hi).values, color=colour, alpha=_ALPHA.get(lv, 0.25), lw=0)
        if measured is not None:
            _measurement(ax, measured, sel, colour, scatter, replicate_dim)
    log_axis(ax, "x")
    ax.set_xlabel(f"sliding velocity [{VELOCITY_UNIT}]")
    ax.set_ylabel("friction coefficient [1]")
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=7)
    return ax


def shares(result, *, ax=None, axes=None, case=None):
    """Each source's share of the variance of μ over velocity (stacked areas summing to one).

    Parameters
    ----------
    result : xarray.Dataset
        :func:`fricxr.uncertainty.variance_shares` output.
    case : dict, optional
        Selection of one case (e.g. ``{"substrate": "granite"}``); default the first of each other dim.

    Returns
    -------
    matplotlib Axes
    """
    if not isinstance(result, xr.Dataset) or "share" not in result:
        raise SchemaError("plot.uncertainty.shares: expected a variance_shares() Dataset with 'share'.")
    share = result["share"]
    if case:
        share = share.sel(case)
    share = share.isel({d: 0 for d in share.dims if d not in ("source", "velocity")})
    new = ax is None and axes is None
    ax = _one_axes(ax, axes)
    if new:
        where = ", ".join(f"{k}={share[k].item()}" for k in share.coords if share[k].ndim == 0 and k != "sample")
        title(ax.figure, "share of the variance of μ by source" + (f" ({where})" if where else ""))
    v = share["velocity"].values
    ax.stackplot(v, *[np.nan_to_num(share.sel(source=s).values) for s in share["source"].values],
                 labels=[str(s) for s in share["source"].values], alpha=0.8)
    log_axis(ax, "x")
    ax.set_xlim(float(v.min()), float(v.max()))
    ax.set_ylim(0, 1)
    ax.set_xlabel(f"sliding velocity [{VELOCITY_UNIT}]")
    ax.set_ylabel("share of the variance [1]")
    ax.legend(fontsize=7, loc="upper left")
    return ax
