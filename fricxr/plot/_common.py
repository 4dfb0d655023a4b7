"""Shared figure machinery of :mod:`fricxr.plot`: fixed layouts, light log axes, decimation.

Layouts are fixed (margins in inches, :meth:`Figure.subplots_adjust`) instead of
matplotlib's constrained or tight layout: those measure every tick label of
every axes several times per draw, which made a sheet of ten log-log panels
take seconds.  Log axes get a bounded number of major ticks and minor ticks
only over short spans.  Long curves are reduced to a min/max envelope per
pixel column before drawing, which looks the same at figure resolution.
"""

from __future__ import annotations

import numpy as np

#: margins of the fixed layout [inch]: left, right, bottom, top, gap between columns, gap between rows
MARGINS = {"left": 0.8, "right": 0.25, "bottom": 0.55, "top": 0.45, "wgap": 0.85, "hgap": 0.75}
COLORBAR_WIDTH = 0.9  # inch reserved on the right for one shared colour bar
#: points kept per curve by :func:`decimate` (about two per pixel column of a 6-inch, 120 dpi panel)
MAX_POINTS = 1500


def subplots(nrows=1, ncols=1, *, panel=(5.0, 3.6), colorbar=False, height_ratios=None, sharex=False,
             sharey=False, **margins):
    """A pyplot Figure with ``nrows`` × ``ncols`` Axes in a fixed layout (always a 2-D array).

    Parameters
    ----------
    panel : (float, float)
        Size of one panel [inch]; the figure size follows from it and the margins.
    colorbar : bool
        Reserve room on the right for one colour bar (see :func:`colorbar`).
    height_ratios : sequence, optional
        Relative row heights (``panel[1]`` is the mean row height).
    margins
        Overrides of :data:`MARGINS` [inch].
    """
    import matplotlib.pyplot as plt

    m = {**MARGINS, **margins}
    w, h = panel
    right = m["right"] + (COLORBAR_WIDTH if colorbar else 0.0)
    width = m["left"] + right + ncols * w + (ncols - 1) * m["wgap"]
    height = m["bottom"] + m["top"] + nrows * h + (nrows - 1) * m["hgap"]
    kw = {"height_ratios": height_ratios} if height_ratios is not None else {}
    # a fixed title position: matplotlib otherwise measures the tick labels of every axes to place each title
    with plt.rc_context({"axes.titley": 1.0}):
        fig, axs = plt.subplots(nrows, ncols, figsize=(width, height), squeeze=False, sharex=sharex, sharey=sharey,
                                gridspec_kw=kw)
    fig.subplots_adjust(left=m["left"] / width, right=1 - right / width, bottom=m["bottom"] / height,
                        top=1 - m["top"] / height, wspace=m["wgap"] / w, hspace=m["hgap"] / h)
    fig._fricxr_colorbar_room = colorbar
    fig._fricxr_top = m["top"]
    return fig, axs


#: velocities on every plot are shown in this unit, the unit of the CLI's --vmin/--vmax (display only)
VELOCITY_UNIT = "m/s"


def temperature_of(ds, prefix: str = ""):
    """The test temperature a result states, for a title: its scalar ``temperature`` [degC], else
    ``"<Tref> °C (reference)"`` when the model ran at the material's reference temperature, else None.

    ``prefix`` names the attrs of a nested step (``"simulate_"`` for the simulation behind a fit).

    Examples
    --------
    >>> import xarray as xr
    >>> temperature_of(xr.Dataset(attrs={"test_temperature_source": "reference (none given)",
    ...                                  "reference_temperature": 20.0}))
    '20 °C (reference)'
    """
    if "temperature" in ds.coords and ds["temperature"].size == 1:
        return float(ds["temperature"])
    tref = ds.attrs.get(prefix + "reference_temperature")
    if str(ds.attrs.get(prefix + "test_temperature_source", "")).startswith("reference") and tref is not None:
        return f"{float(tref):g} °C (reference)"
    return None


def conditions_text(pressure=None, temperature=None, **named) -> str:
    """``"σ0 = 12.3 kPa, T = 20 °C, b = 5"``: the conditions a figure's title states (None entries left out).

    ``pressure`` [Pa] and ``temperature`` [degC] (a number or a text such as ``"20 °C (reference)"``); other
    ``named`` values (``b``, ``q1`` …) are shown as ``name = value`` with 3 significant digits.

    Examples
    --------
    >>> conditions_text(12.3e3, 20.0, b=5.0)
    'σ0 = 12.3 kPa, T = 20 °C, b = 5'
    """
    parts = []
    if pressure is not None:
        p = float(pressure)
        parts.append(f"σ0 = {p / 1e3:.3g} kPa" if p < 1e6 else f"σ0 = {p / 1e6:.3g} MPa")
    if temperature is not None:
        parts.append(f"T = {temperature}" if isinstance(temperature, str) else f"T = {float(temperature):g} °C")
    symbols = {"tau0": "τ0", "gamma": "γ"}
    for name, value in named.items():
        if value is None:
            continue
        shown = value if isinstance(value, str) else f"{float(value):.3g}"
        parts.append(f"{symbols.get(name, name)} = {shown}")
    return ", ".join(parts)


def title(fig, text, *, fontsize=10.0):
    """A figure title wrapped to the figure's width; the figure grows at the top when it needs more room.

    Long titles are never cut at the figure's edges (as one-column sheets did):
    the text is wrapped at about the width of the figure, and when its lines
    do not fit above the panels the figure is made taller there (panel sizes
    stay the same).
    """
    import textwrap

    width, height = fig.get_size_inches()
    chars = max(int(width * 72 / (0.58 * fontsize)), 20)      # average glyph ~0.58 em of DejaVu Sans
    lines = [part for block in str(text).split("\n") for part in (textwrap.wrap(block, chars) or [""])]
    need = 0.12 + len(lines) * 1.25 * fontsize / 72 + 0.3       # title lines + room for the panels' own titles
    top = getattr(fig, "_fricxr_top", None)
    if top is not None and need > top:
        extra = need - top
        pars = fig.subplotpars
        bottom_in, top_in = pars.bottom * height, (1 - pars.top) * height + extra
        fig.set_size_inches(width, height + extra)
        height += extra
        fig.subplots_adjust(bottom=bottom_in / height, top=1 - top_in / height)
        fig._fricxr_top = need
    return fig.suptitle("\n".join(lines), fontsize=fontsize, y=1 - 0.1 / height, va="top")


def new_axes(ax, ncols=1, *, panel=(5.0, 3.6), colorbar=False):
    """``ax`` itself when given (an Axes or a sequence of ``ncols`` Axes), else new Axes in a fixed layout.

    Returns one Axes for ``ncols == 1``, else a 1-D array of Axes.
    """
    if ax is not None:
        axs = np.atleast_1d(np.asarray(ax, dtype=object)).ravel()
        if axs.size < ncols:
            from ..errors import FricxrTypeError

            raise FricxrTypeError(f"this plot draws {ncols} panels; pass ax= as a sequence of {ncols} Axes "
                                  f"(got {axs.size}).")
        return axs[0] if ncols == 1 else axs[:ncols]
    _, axs = subplots(1, ncols, panel=panel, colorbar=colorbar)
    return axs[0, 0] if ncols == 1 else axs[0]


def colorbar(fig, mappable, label, *, ax=None):
    """One colour bar: in the room reserved by :func:`subplots`, else beside ``ax`` (stealing space)."""
    if getattr(fig, "_fricxr_colorbar_room", False):
        if getattr(fig, "_fricxr_colorbar", None) is not None:
            return fig._fricxr_colorbar            # one per figure
        width = fig.get_figwidth()
        left = 1 - (MARGINS["right"] + COLORBAR_WIDTH) / width + 0.15 / width
        bottom, top = fig.subplotpars.bottom, fig.subplotpars.top
        cax = fig.add_axes((left, bottom, 0.15 / width, top - bottom))
        fig._fricxr_colorbar = fig.colorbar(mappable, cax=cax, label=label)
        return fig._fricxr_colorbar
    return fig.colorbar(mappable, ax=ax, label=label)


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def _power_of_ten(value, pos=None):
    """Tick label ``10⁻³`` in plain text (no mathtext parse per label); other values as ``%g``."""
    if value <= 0 or not np.isfinite(value):
        return ""
    exponent = np.log10(value)
    if abs(exponent - round(exponent)) < 1e-9:
        return "10" + str(int(round(exponent))).translate(_SUPERSCRIPT)
    return f"{value:g}"


def log_axis(ax, which="both"):
    """Log scale with at most ~7 labelled decades (plain-text labels) and sparse, unlabelled minor ticks.

    Minor ticks (at 2 and 5 × 10^k) are drawn only where the axis spans at most
    three decades; each tick costs matplotlib a few artists to build and lay out.
    """
    from matplotlib.ticker import FuncFormatter, LogLocator

    for name in ("x", "y") if which == "both" else (which,):
        axis = getattr(ax, f"{name}axis")
        getattr(ax, f"set_{name}scale")("log")
        axis.set_major_locator(LogLocator(base=10.0, numticks=7))
        axis.set_major_formatter(FuncFormatter(_power_of_ten))
        axis.set_minor_locator(_SparseMinor())
        axis.set_minor_formatter(_MinorLabels())
    return ax


def _minor_labels_class():
    from matplotlib.ticker import Formatter

    class MinorLabels(Formatter):
        """Labels at the minor ticks only when the axis spans less than ~1.5 decades (else one label or none)."""

        def __call__(self, x, pos=None):
            lo, hi = sorted(self.axis.get_view_interval())
            return f"{x:g}" if lo > 0 and hi / lo < 30 else ""

    return MinorLabels


def _MinorLabels():
    return _minor_labels_class()()


class _SparseMinor:
    """Minor log ticks at 2 and 5 per decade when the axis spans at most 3 decades, none beyond."""

    def __new__(cls):
        from matplotlib.ticker import LogLocator

        class SparseMinor(LogLocator):
            def tick_values(self, vmin, vmax):
                if not (vmin > 0 and vmax > 0) or abs(np.log10(vmax / vmin)) > 3:
                    return np.array([])
                return super().tick_values(vmin, vmax)

        return SparseMinor(base=10.0, subs=(2.0, 5.0), numticks=12)


def decimate(x, y, max_points=MAX_POINTS, *, log_x=False):
    """Min/max envelope of ``y(x)`` over ``max_points // 2`` bins of x; NaN gaps are kept.

    Below ``max_points`` points the data come back unchanged.  Each bin keeps
    its smallest and largest value in their original order, so peaks and the
    curve's shape survive at figure resolution; a bin holding a NaN (a
    dropout) is followed by a NaN, so the gap stays visible.  ``log_x`` bins
    in log10 x (spectra on log axes).
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size <= max_points:
        return x, y
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.log10(x) if log_x else x
    ok = np.isfinite(u)
    if not ok.any() or np.nanmax(u[ok]) <= np.nanmin(u[ok]):
        return x, y
    x, y, u = x[ok], y[ok], u[ok]
    nb = max(max_points // 2, 1)
    bins = np.minimum(((u - u[0]) / (u[-1] - u[0]) * nb).astype(int), nb - 1)
    starts = np.flatnonzero(np.r_[True, bins[1:] != bins[:-1]])
    ends = np.r_[starts[1:], bins.size]
    xo, yo = [], []
    for s, e in zip(starts, ends):
        seg = y[s:e]
        finite = np.isfinite(seg)
        if finite.any():
            idx = sorted({s + int(np.nanargmin(seg)), s + int(np.nanargmax(seg))})
            xo.extend(x[idx])
            yo.extend(y[idx])
        if not finite.all():
            xo.append(x[e - 1])
            yo.append(np.nan)
    return np.asarray(xo), np.asarray(yo)


#: beyond this many curves in one panel (lines of an areal scan, …) the mean and a min–max band are drawn
MAX_CURVES = 12


def curves(da, dim):
    """Rows of ``da`` along ``dim`` as an array (k, n), and an envelope (min, max) when there are too many.

    With at most :data:`MAX_CURVES` rows: ``(rows, None)``.  Beyond: the row
    mean (ignoring NaN) as the one row and ``(min, max)`` over the rows as the
    envelope, so a 1000-line areal scan draws as one curve and one band.
    """
    values = np.asarray(da.transpose(..., dim).values, dtype=float).reshape(-1, da.sizes[dim])
    if values.shape[0] <= MAX_CURVES:
        return values, None
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # all-NaN columns stay NaN
        return np.nanmean(values, axis=0)[None, :], (np.nanmin(values, axis=0), np.nanmax(values, axis=0))


def grid(draw, items, *, pairs=False, panel=(5.0, 3.6), colorbar=False, sharex=False, titles=None):
    """A sheet with one panel per item (one row of two panels per item when ``pairs``).

    ``draw(item, ax)`` draws one item (``ax`` is a pair of Axes when ``pairs``);
    ``titles(item)`` gives a text added to the first panel's title.  Unused
    panels are switched off.  Returns the Figure.
    """
    items = list(items) or [None]
    ncols = 2 if pairs else min(len(items), 2)
    nrows = len(items) if pairs else int(np.ceil(len(items) / ncols))
    fig, axs = subplots(nrows, ncols, panel=panel, colorbar=colorbar, sharex=sharex)
    for i, item in enumerate(items):
        ax = axs[i] if pairs else axs.flat[i]
        draw(item, ax)
        if titles is not None and item is not None:
            first = ax[0] if pairs else ax
            text = titles(item)
            if text:
                first.set_title((first.get_title() + " — " if first.get_title() else "") + text, fontsize="small")
    if not pairs:
        for extra in axs.flat[len(items):]:
            extra.set_axis_off()
    if sharex:
        for a in axs[:-1].flat:
            a.set_xlabel("")
    return fig


def as_figure(out):
    """The Figure of what a plot function returned (a Figure, an Axes or an array of Axes)."""
    if hasattr(out, "savefig"):
        return out
    if hasattr(out, "figure"):
        return out.figure
    return np.ravel(out)[0].figure
