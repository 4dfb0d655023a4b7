"""Plots of a friction fit: measured points beside the simulated lines, with residual panels.

Layout of :func:`fit_overview` (like Figs. 14-15 of the reference study):
one column per substrate, for each condition (wet, dry) a friction panel
mu(v) with one colour per filler (measured as markers, simulated as lines,
optional confidence band) and below it a residual panel (measured minus
simulated). Velocities are shown in m/s, the unit of the CLI's options; the
title states the conditions (σ0, T) and the fitted b.
"""

from __future__ import annotations

import numpy as np

from ..errors import FricxrTypeError
from ._common import VELOCITY_UNIT, conditions_text, log_axis, subplots, temperature_of, title

__all__ = ["fit_overview", "fit_case"]

_V_SCALE = 1.0  # velocities shown in m/s


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _values(da, dim_order):
    return da.transpose(*[d for d in dim_order if d in da.dims]).values


def _labels(fitted, dim):
    if dim not in fitted.dims:
        return [None]
    return list(fitted[dim].values)


def _filler_label(fitted, f):
    if f is None:
        return "measured"
    if "sample" in fitted.coords and "filler" in fitted["sample"].dims:
        return f"{fitted['sample'].sel(filler=f).item()} ({f:g} phr)"
    return f"{f:g} phr"


def _sel(fitted, **idx):
    return fitted.sel({k: v for k, v in idx.items() if v is not None and k in fitted.dims})


def fit_overview(fitted, *, conditions=None, substrates=None, fillers=None, band=True, residual="auto", figsize=None,
                 dense=200, ax=None, state=None):
    """mu vs v, measured and simulated, per substrate (columns) and condition (rows), with residual panels.

    Parameters
    ----------
    fitted : xarray.Dataset
        Result of :func:`fricxr.friction.fitting.fit` (``mu``,
        ``mu_simulated``, ``residual``, ``fit_mask`` over condition, filler,
        substrate, velocity; ``mu_lower``/``mu_upper`` when a band was
        computed).
    conditions, substrates, fillers : sequence, optional
        Subsets to show (default: all).
    band : bool
        Shade the confidence band when present.
    residual : {'auto', 'absolute', 'relative'}
        Residual panel: measured minus simulated [1], or relative to the
        simulation [%]; 'auto' is relative for fits with log residuals.
    dense : int
        Velocities of the simulated line (log-spaced over the measured
        range): the fitted model evaluated between the measured points, with
        μ_hys and A_c/A0 interpolated in log-log and the adhesion term
        (Eq. 16) exact; 0 draws it through the measured velocities only.
    ax : array of Axes, optional
        (2 × conditions) × substrates Axes: each friction row followed by its residual row.
    state : str, optional
        The test conditions for the title (e.g. ``"σ0 = 12.3 kPa, T = 40 °C"``); default σ0 and T
        from ``fitted``.  The fitted b follows them.

    Returns
    -------
    matplotlib.figure.Figure
        Axes in ``fig.axes`` ordered row by row; each friction axis has its
        residual axis below it (``ax.residual_axis``).
    """
    import xarray as xr

    if not isinstance(fitted, xr.Dataset) or not {"mu", "mu_simulated", "residual"} <= set(fitted.data_vars):
        raise FricxrTypeError("fit_overview: give the Dataset returned by fricxr.friction.fitting.fit "
                              "(it needs mu, mu_simulated and residual).")
    plt = _plt()
    relative = _relative(fitted, residual)
    conds = list(conditions or [str(c) for c in fitted["condition"].values])
    subs = list(substrates or _labels(fitted, "substrate"))
    fills = list(fillers or _labels(fitted, "filler"))
    ncol = len(subs)
    if ax is None:
        fig, axs = subplots(2 * len(conds), ncol, panel=(4.0, 1.9), height_ratios=[3, 1] * len(conds),
                            sharex=True, top=0.75, hgap=0.35)
        if figsize is not None:
            fig.set_size_inches(*figsize)
    else:
        axs = np.asarray(ax, dtype=object).reshape(2 * len(conds), ncol)
        fig = axs[0, 0].figure
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, max(len(fills), 1)))
    v = fitted["velocity"].values * _V_SCALE
    for r, cond in enumerate(conds):
        for c, sub in enumerate(subs):
            ax, axr = axs[2 * r, c], axs[2 * r + 1, c]
            ax.residual_axis = axr
            for colour, fil in zip(colours, fills):
                case = _sel(fitted, condition=cond, substrate=sub, filler=fil)
                _draw_case(ax, axr, case, v, colour, _filler_label(fitted, fil), band, relative, dense)
            ax.set_title(cond if sub is None else f"{sub}, {cond}", fontsize="medium")
            log_axis(ax, "x")
            ax.set_ylabel("friction coefficient $\\mu$ [1]")
            ax.tick_params(labelbottom=False)
            axr.axhline(0.0, color="0.5", lw=0.8)
            axr.set_ylabel("residual [%]" if relative else "residual [1]")
            if r == len(conds) - 1:
                axr.set_xlabel(f"sliding velocity $v$ [{VELOCITY_UNIT}]")
            if r == 0 and c == ncol - 1:
                ax.legend(fontsize="small", frameon=False)
    head = ", ".join(t for t in (state or _state(fitted), _fitted_b(fitted)) if t)
    title(fig, f"Fit: {head}\nmarkers measured (open: outside the fit range), lines simulated")
    return fig


def _state(fitted) -> str:
    """σ0 (the ``pressure`` variable, when one value) and T (the reference one when no test temperature was given)."""
    pressure = None
    if "pressure" in fitted:
        values = np.unique(np.asarray(fitted["pressure"].values, dtype=float))
        values = values[np.isfinite(values)]
        pressure = float(values[0]) if values.size == 1 else None
    return conditions_text(pressure, temperature_of(fitted, prefix="simulate_"))


def _fitted_b(fitted) -> str:
    """``b = 5.02 ± 0.03`` (one case), ``b = 5.0, 7.1`` (up to four cases) or ''."""
    if "b" not in fitted:
        return ""
    b = np.atleast_1d(np.asarray(fitted["b"].values, dtype=float)).ravel()
    err = np.atleast_1d(np.asarray(fitted["b_stderr"].values, dtype=float)).ravel() if "b_stderr" in fitted else None
    fixed = str(fitted.attrs.get("b_fixed", "0")) in ("1", "True", "true")
    if b.size == 1:
        if not np.isfinite(b[0]):
            return "b undetermined"
        shown = f"b = {b[0]:.3g}" + (f" ± {err[0]:.2g}" if err is not None and np.isfinite(err[0]) and not fixed else "")
        return shown + (" (fixed)" if fixed else "")
    return "b = " + ", ".join(f"{x:.3g}" for x in b) if b.size <= 4 else ""


def _relative(fitted, residual):
    if residual not in ("auto", "absolute", "relative"):
        raise ValueError(f"residual={residual!r}: use 'auto', 'absolute' or 'relative'.")
    return residual == "relative" or (residual == "auto" and fitted.attrs.get("residual") == "log")


def _dense_model(case, n):
    """(v [m/s], mu) of the fitted model at ``n`` log-spaced velocities, or None when not computable.

    μ_hys and A_c/A0 are smooth in log v and interpolated log-log between the
    fit's velocities; the adhesion term tau0 [1 + R/(1 + v_c/v)^n] A_c/(A0 σ0)
    (THEORY.md §4.6, Eq. 16) is evaluated exactly on the dense grid.
    """
    from ..friction.dik.adhesion import shear_strength

    v = case["velocity"].values
    hys = case["mu_hys"].values if "mu_hys" in case else None
    if n <= 0 or hys is None or v.size < 2 or not np.all(np.isfinite(hys) & (hys > 0)):
        return None
    lv = np.log10(v)
    vv = np.logspace(lv.min(), lv.max(), int(n))
    mu = 10.0 ** np.interp(np.log10(vv), lv, np.log10(hys))
    adh = case["mu_adh"].values if "mu_adh" in case else np.zeros(1)
    if not np.any(np.nan_to_num(adh)):        # wet: hysteresis only
        return vv, mu
    need = ("tau0", "vc", "modulus_ratio", "n", "pressure", "contact_area_ratio")
    if not all(k in case for k in need):
        return None
    tau0, vc, ratio, nn, p = (float(case[k]) for k in need[:5])
    ac = case["contact_area_ratio"].values
    if not (np.isfinite([tau0, vc, ratio, nn, p]).all() and np.all(np.isfinite(ac) & (ac > 0))):
        return None
    acd = 10.0 ** np.interp(np.log10(vv), lv, np.log10(ac))
    return vv, mu + shear_strength(vv, tau0, vc, ratio, nn) * acd / p


def _draw_case(ax, axr, case, v, colour, label, band, relative=False, dense=200):
    mu = case["mu"].values
    sim = case["mu_simulated"].values
    res = case["residual"].values
    if relative:
        with np.errstate(invalid="ignore", divide="ignore"):
            res = 100.0 * res / sim
    used = case["fit_mask"].values.astype(bool) if "fit_mask" in case else np.isfinite(mu)
    ax.plot(v[used], mu[used], "o", color=colour, ms=4, label=label)
    ax.plot(v[~used], mu[~used], "o", mfc="none", color=colour, ms=4)
    model = _dense_model(case, dense)
    if model is None:
        ax.plot(v, sim, "-", color=colour, lw=1.5)
    else:
        ax.plot(model[0] * _V_SCALE, model[1], "-", color=colour, lw=1.5)
    if band and "mu_lower" in case and np.any(np.isfinite(case["mu_lower"].values)):
        ax.fill_between(v, case["mu_lower"].values, case["mu_upper"].values, color=colour, alpha=0.2, lw=0)
    axr.plot(v[used], res[used], "o", color=colour, ms=3)
    axr.plot(v[~used], res[~used], "o", mfc="none", color=colour, ms=3)
    if "b" in case and np.ndim(case["b"].values) == 0:
        flag = int(case["fit_flag"].values) if "fit_flag" in case else 0
        if flag and not np.any(np.isfinite(sim)):
            ax.text(0.02, 0.95, f"{label}: fit undetermined", transform=ax.transAxes, va="top", fontsize="small",
                    color=colour)


def fit_case(fitted, *, filler=None, substrate=None, band=True, figsize=None, ax=None):
    """One compound on one substrate: wet and dry mu(v) with hysteresis/adhesion parts and residuals.

    ``ax`` may give the two Axes (friction, residual).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import xarray as xr

    if not isinstance(fitted, xr.Dataset) or not {"mu", "mu_simulated", "residual"} <= set(fitted.data_vars) \
            or "velocity" not in fitted.dims or "condition" not in fitted.dims:
        raise FricxrTypeError("fit_case: give the Dataset returned by fricxr.friction.fitting.fit (it needs mu, "
                              "mu_simulated and residual over condition and velocity).")
    case = _sel(fitted, filler=filler, substrate=substrate)
    if ax is None:
        fig, axs = subplots(2, 1, panel=(4.6, 2.2), sharex=True, height_ratios=[3, 1], hgap=0.3)
        if figsize is not None:
            fig.set_size_inches(*figsize)
        ax, axr = axs[:, 0]
    else:
        ax, axr = np.ravel(np.asarray(ax, dtype=object))[:2]
        fig = ax.figure
    v = fitted["velocity"].values * _V_SCALE
    styles = {"wet": ("tab:blue", "s"), "dry": ("tab:red", "o")}
    for cond in [str(c) for c in case["condition"].values]:
        colour, marker = styles.get(cond, ("k", "o"))
        cc = case.sel(condition=cond)
        ax.plot(v, cc["mu"].values, marker, color=colour, ms=4, ls="none", label=f"{cond} measured")
        model = _dense_model(cc, 200)
        mx, my = (v, cc["mu_simulated"].values) if model is None else (model[0] * _V_SCALE, model[1])
        ax.plot(mx, my, "-", color=colour, label=f"{cond} simulated")
        if band and "mu_lower" in cc:
            ax.fill_between(v, cc["mu_lower"].values, cc["mu_upper"].values, color=colour, alpha=0.2, lw=0)
        if cond == "dry":
            ax.plot(v, cc["mu_adh"].values, ":", color=colour, label="$\\mu_{adh}$ (dry)")
        axr.plot(v, cc["residual"].values, marker, color=colour, ms=3)
    ax.plot(v, case["mu_hys"].values, "--", color="0.4", label="$\\mu_{hys}$")
    log_axis(ax, "x")
    ax.set_ylabel("friction coefficient $\\mu$ [1]")
    parts = []
    if "filler" in fitted.dims and filler is not None:
        parts.append(_filler_label(fitted, filler))
    if substrate is not None:
        parts.append(str(substrate))
    ax.set_title(", ".join(parts))
    ax.legend(fontsize="small", frameon=False)
    axr.axhline(0.0, color="0.5", lw=0.8)
    axr.set_ylabel("residual [1]")
    axr.set_xlabel(f"sliding velocity $v$ [{VELOCITY_UNIT}]")
    return fig
