"""Plots of surface roughness: profile, height/summit distributions, HDC with the bifractal fit, PSD.

Lateral lengths are shown in mm; heights in nm, µm or mm, whichever keeps the
tick labels short (display only); HDC and PSD on log-log axes.
Every function takes the labelled output of :mod:`fricxr.surface` and
returns the matplotlib Axes it drew on (a new Figure when ``ax`` is None).
"""

from __future__ import annotations

import numpy as np

from ..errors import FricxrTypeError
from ._common import curves, decimate, log_axis, new_axes, subplots

__all__ = ["profile", "distributions", "hdc", "psd", "overview"]

_MM, _UM = 1e3, 1e6


def height_unit(values) -> tuple[float, str]:
    """(factor from m, label) of the display unit of heights: mm from 1 mm on, nm below 1 µm, else µm.

    Short tick labels ("-6" mm rather than "-6000" µm) keep the axis label inside the figure.
    """
    with np.errstate(invalid="ignore"):
        top = float(np.nanmax(np.abs(np.asarray(values, dtype=float)))) if np.size(values) else 0.0
    if not np.isfinite(top) or 1e-6 <= top < 1e-3:
        return _UM, "µm"
    return (1e3, "mm") if top >= 1e-3 else (1e9, "nm")


def _axes(ax, panel=(5.0, 3.6)):
    return new_axes(ax, 1, panel=panel)


def _need(ds, names, what):
    missing = [n for n in names if n not in ds.variables]
    if missing:
        raise FricxrTypeError(f"plot.surface.{what}: the data lack {missing}; pass the output of "
                              f"fricxr.surface.{what if what != 'distributions' else 'fit_s_parameter'}.")


def profile(prof, *, line=0, ax=None, x_range=None):
    """Height [µm] along x [mm] of one line (dropouts left as gaps).

    Parameters
    ----------
    prof : xarray.Dataset
        A ``profile`` (``height`` over ``x``, optionally ``line`` or ``y``).
    line : int
        Index of the line (or y row) shown.
    x_range : (float, float), optional
        Window [m] along x.

    Examples
    --------
    >>> import fricxr
    >>> road = fricxr.surface.synthetic_profile(2.3, 2.6, 1e-4, 1e-3, 1e-5, 2**14, 1e-6, seed=0)
    >>> ax = profile(road, x_range=(0.0, 2e-3))                      # the first 2 mm [m]
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('x [mm]', 'height [µm]')
    """
    _need(prof, ["height"], "profile")
    h = prof["height"]
    for d in h.dims:
        if d != "x":
            h = h.isel({d: line})
    if x_range is not None:
        h = h.sel(x=slice(*x_range))
    ax = _axes(ax, (8, 3))
    scale, unit = height_unit(h.values)
    ax.plot(*decimate(h["x"].values * _MM, h.values * scale), lw=0.6, color="0.2")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel(f"height [{unit}]")
    frac = float(np.isnan(h.values).mean())
    ax.set_title(f"profile ({h.sizes['x']} points, {100 * frac:.1f} % dropouts)", fontsize="medium")
    return ax


def distributions(sfit, *, ax=None):
    """Height density φ, summit density φ_s and the s-transformed φ (THEORY.md §2.7, Eq. 7).

    ``sfit`` is the output of :func:`fricxr.surface.fit_s_parameter` (or of
    ``summit_height_distribution`` with ``s`` given).

    Examples
    --------
    >>> import fricxr
    >>> road = fricxr.surface.synthetic_profile(2.3, 2.6, 1e-4, 1e-3, 1e-5, 2**14, 1e-6, seed=0)
    >>> ax = distributions(fricxr.surface.fit_s_parameter(road))
    >>> ax.get_xlabel()
    'height z [µm]'
    """
    _need(sfit, ["height_pdf", "summit_pdf", "height_pdf_transformed", "z"], "distributions")
    ax = _axes(ax)
    scale, unit = height_unit(sfit["z"].values)
    z = sfit["z"].values * scale
    w = np.diff(z).mean()
    # one filled outline, not a bar patch per bin (a bar each costs matplotlib an artist to draw)
    ax.stairs(sfit["height_pdf"].values / scale, np.r_[z - w / 2, z[-1] + w / 2], fill=True, color="C0", alpha=0.35,
              label="heights φ(z)")
    ax.step(z, sfit["summit_pdf"].values / scale, where="mid", color="C3", lw=1.2, label="summits φ_s(z)")
    s = float(sfit["s"]) if "s" in sfit else sfit["height_pdf_transformed"].attrs.get("s", np.nan)
    ax.plot(z, sfit["height_pdf_transformed"].values / scale, color="k", lw=1.5,
            label=f"s-transform of φ, s = {s:.3f}")
    if "z_max" in sfit:
        ax.axvline(float(sfit["z_max"]) * scale, color="0.5", ls=":", lw=1, label="z_max (fixed point)")
    ax.set_xlabel(f"height z [{unit}]")
    ax.set_ylabel(f"probability density [1/{unit}]")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))   # 2e-4, not 0.00020, beside the label
    ax.legend(fontsize="small")
    return ax


def hdc(h, fit=None, *, ax=None):
    """HDC C_z(λ) [µm²] over λ [mm] (log-log) with the bifractal fit and its three regimes.

    Parameters
    ----------
    h : xarray.Dataset
        Output of :func:`fricxr.surface.hdc` (one curve, or ``line`` dims: all drawn thin).
    fit : xarray.Dataset, optional
        Output of :func:`fricxr.surface.fit_bifractal` or ``fit_monofractal``.

    Examples
    --------
    >>> import fricxr
    >>> road = fricxr.surface.synthetic_profile(2.3, 2.6, 1e-4, 1e-3, 1e-5, 2**14, 1e-6, seed=0)
    >>> c = fricxr.surface.hdc(road)
    >>> ax = hdc(c, fricxr.surface.fit_bifractal(c))
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('lag λ [mm]', 'C_z(λ) [µm²]')
    """
    _need(h, ["hdc", "lag"], "hdc")
    ax = _axes(ax)
    lag = h["lag"].values * _MM
    rows, band = curves(h["hdc"], "lag")
    scale, unit = height_unit(np.sqrt(np.nanmax(rows)) if np.isfinite(rows).any() else 0.0)
    area = scale**2
    if band is not None:
        ax.fill_between(lag, band[0] * area, band[1] * area, color="C0", alpha=0.2, lw=0, label="range of the lines")
    for i, r in enumerate(rows):
        ax.plot(lag, r * area, "o", ms=3, color="C0", alpha=1 if len(rows) == 1 else 0.4,
                label="measured" if i == 0 else None)
    if fit is not None:
        _need(fit, ["hdc_fit", "D1", "xi_perp", "xi_par"], "fit_bifractal")
        ax.plot(fit["lag"].values * _MM, fit["hdc_fit"].values * area, color="k", lw=1.5, label="fit")
        _regimes(ax, fit, lag[0], lag[-1])
    log_axis(ax)
    ax.set_xlabel("lag λ [mm]")
    ax.set_ylabel(f"C_z(λ) [{unit}²]")
    ax.legend(fontsize="small", loc="upper left")
    return ax


def _length_text(metres) -> str:
    return f"{metres * 1e3:.3g} mm" if metres >= 1e-3 else f"{metres * 1e6:.3g} µm"


def _regimes(ax, fit, x0, x1):
    """The micro, meso and macro ranges as shaded spans named in the legend (no text in the panel to collide)."""
    xi = float(fit["xi_par"]) * _MM
    bi = "lambda2" in fit
    l2 = float(fit["lambda2"]) * _MM if bi else x0
    regimes = [(x0, l2, f"micro: D2 = {float(fit['D2']):.3f}" if bi else None, "C2"),
               (l2, xi, f"meso: D1 = {float(fit['D1']):.3f}", "C1"),
               (xi, x1, f"macro: ξ⊥ = {_length_text(float(fit['xi_perp']))}", "C7")]
    for a, b, text, colour in regimes:
        lo, hi = max(a, x0), min(b, x1)
        if text is None or hi <= lo:
            continue
        ax.axvspan(lo, hi, color=colour, alpha=0.12, lw=0, label=text)
    if bi:
        ax.axvline(l2, color="C2", ls="--", lw=1, label=f"λ2 = {_length_text(l2 / _MM)}")
    ax.axvline(xi, color="C1", ls="--", lw=1, label=f"ξ∥ = {_length_text(xi / _MM)}")


def _log_binned(q, c, per_decade):
    """Geometric-mean q [1/m] and mean C of the bins of ``psd(bins=per_decade)`` (decade-aligned, in 1/m)."""
    from ..surface.psd import log_bin

    idx, _, centre, counts = log_bin(q, per_decade)
    return centre, np.bincount(idx, weights=c) / counts


def psd(spectrum, *, ax=None, model=None, label="measured", per_decade=10):
    """One-sided PSD C(q) [µm²·mm] over q [1/mm] (log-log), optionally with a model curve.

    Parameters
    ----------
    spectrum : xarray.Dataset
        Output of :func:`fricxr.surface.psd`.
    model : (array, array), optional
        ``(q [1/m], C [m^3])`` drawn as a line (e.g. the designed spectrum of a synthetic profile).
    per_decade : int or None
        Also draw the average over log-spaced bins (this many per decade).

    Examples
    --------
    >>> import fricxr
    >>> road = fricxr.surface.synthetic_profile(2.3, 2.6, 1e-4, 1e-3, 1e-5, 2**14, 1e-6, seed=0)
    >>> ax = psd(fricxr.surface.psd(road, bins=10))
    >>> ax.get_xlabel()
    'wavenumber q = 2π/λ [1/mm]'
    """
    _need(spectrum, ["psd", "wavenumber"], "psd")
    ax = _axes(ax)
    q = spectrum["wavenumber"].values / _MM
    rows, band = curves(spectrum["psd"], "wavenumber")
    if band is not None:
        lo, hi = (decimate(q, b * _UM**2 * _MM, log_x=True) for b in band)
        ax.fill_between(lo[0], lo[1], np.interp(lo[0], hi[0], hi[1]), color="C0", alpha=0.2, lw=0,
                        label="range of the lines")
    for i, r in enumerate(rows):
        ax.plot(*decimate(q, r * _UM**2 * _MM, log_x=True), lw=0.5, color="C0", alpha=0.5,
                label=label if i == 0 else None)
        if per_decade:
            ok = np.isfinite(r) & (r > 0)
            qb, cb = _log_binned(spectrum["wavenumber"].values[ok], r[ok], per_decade)
            ax.plot(qb / _MM, cb * _UM**2 * _MM, "o-", ms=3, lw=1, color="C3",
                      label=f"log-bin mean ({per_decade}/decade)" if i == 0 else None)
    if model is not None:
        ax.plot(*decimate(np.asarray(model[0]) / _MM, np.asarray(model[1]) * _UM**2 * _MM, log_x=True),
                color="k", lw=1.5, label="model")
    log_axis(ax)
    ax.set_xlabel("wavenumber q = 2π/λ [1/mm]")
    ax.set_ylabel("C(q) [µm²·mm]")
    ax.set_title(f"one-sided PSD, ∫C dq = σ² ({spectrum['psd'].attrs.get('window', '')} window)", fontsize="medium")
    ax.legend(fontsize="small")
    return ax


def overview(prof, h, fit, spectrum, sfit=None, *, figsize=None, ax=None, title=None):
    """Four panels: profile, distributions (if ``sfit``), HDC with fit, PSD.

    ``ax`` may give the four Axes (a 2 × 2 array or a sequence in that order);
    ``title`` (e.g. the file name) heads the sheet.  Returns the Figure drawn on.

    Examples
    --------
    >>> import fricxr
    >>> road = fricxr.surface.synthetic_profile(2.3, 2.6, 1e-4, 1e-3, 1e-5, 2**14, 1e-6, seed=0)
    >>> c = fricxr.surface.hdc(road)
    >>> fig = overview(road, c, fricxr.surface.fit_bifractal(c), fricxr.surface.psd(road, bins=10))
    >>> len(fig.axes)
    4
    """
    if ax is None:
        fig, axs = subplots(2, 2, panel=(5.2, 3.4), left=0.95, wgap=1.1, top=0.7 if title else 0.45)
        if figsize is not None:
            fig.set_size_inches(*figsize)
    else:
        axs = np.asarray(ax, dtype=object).reshape(2, 2)
        fig = axs[0, 0].figure
    profile(prof, ax=axs[0, 0])
    if sfit is not None:
        distributions(sfit, ax=axs[0, 1])
    else:
        axs[0, 1].set_axis_off()
    hdc(h, fit, ax=axs[1, 0])
    psd(spectrum, ax=axs[1, 1])
    if title:
        fig.suptitle(title, fontsize="medium", y=1 - 0.12 / fig.get_figheight(), va="top")
    return fig
