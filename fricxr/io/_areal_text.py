"""Areal x, y, z text exports (one row per pixel) read into a map over (y, x).

Instruments' and programs' ASCII exports of a topography map list one pixel
per row: ``x  y  z`` (e.g. mm, mm, µm; 101 × 101 rows).  The x and y columns
must lie on a regular grid — every position x0 + i dx, y0 + j dy within
``uniform_rtol`` (5 %) of the MEAN step dx, dy (positions rounded in the
export stay on the grid; whole missing grid lines are allowed); a truly
irregular map is read with ``resample=True`` (linear interpolation onto a
regular grid of about as many pixels); rows may come in any order and
pixels may be missing (written as NaN or left out): both become NaN
dropouts, counted in ``attrs["undefined_count"]``.  Each axis has its own
unit (units row, ``x (mm)`` in the header, ``x_unit=``/``y_unit=``/
``height_unit=``; y defaults to the unit of x).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import FricxrError, ReadError, SchemaError, UnitError

_X_KEYS = ("x", "x_position", "xpos", "pos_x")
_Y_KEYS = ("y", "y_position", "ypos", "pos_y")
_Z_KEYS = ("z", "h", "height", "heights", "depth", "z_height", "topography")
#: largest deviation of a position from its grid point, in steps
GRID_RTOL = 0.05
#: largest fraction of an axis's grid positions that may hold no pixel at all (whole missing columns)
MAX_EMPTY_POSITIONS = 0.25


@dataclasses.dataclass
class ArealColumns:
    """The x, y, z columns of an areal text table, their units and the reader's attrs."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    units: tuple
    attrs: dict


def areal_columns(keys):
    """(jx, jy, jz) when the column keys name x, y and a height, else None."""
    def first(names):
        return next((j for j, k in enumerate(keys) if k in names), None)
    cols = first(_X_KEYS), first(_Y_KEYS), first(_Z_KEYS)
    return cols if None not in cols and len(set(cols)) == 3 else None


class Irregular(SchemaError):
    """The positions of an axis are not on a regular grid (within ``uniform_rtol`` of the mean step)."""


def _grid_indices(u, rtol):
    """(step, grid index of every distinct position ``u``): the mean step, whole missing grid lines allowed."""
    step = float((u[-1] - u[0]) / (u.size - 1))
    k = np.arange(u.size)
    if np.max(np.abs(u - (u[0] + k * step))) <= rtol * step:
        return step, k                                  # no missing grid line: the mean step of all positions
    est = float(np.median(np.diff(u)))
    k = np.zeros(u.size, np.int64)
    for i in range(1, u.size):                          # gaps of whole steps: count them on the running mean step
        k[i] = k[i - 1] + max(1, int(round((u[i] - u[i - 1]) / est)))
        est = float((u[i] - u[0]) / k[i])
    return float((u[-1] - u[0]) / k[-1]), k


def _axis(values, name, p, rtol=GRID_RTOL):
    """Grid positions of one axis (mean step), the index of every row on it, and the step."""
    u = np.unique(values)
    if u.size < 2:
        raise SchemaError(f"{p}: the {name} column holds a single position; not an areal x, y, z map.")
    step, k_u = _grid_indices(u, rtol)
    off = np.abs(u - (u[0] + k_u * step)) / step
    n = int(k_u[-1]) + 1
    if off.max() <= rtol and u.size < (1 - MAX_EMPTY_POSITIONS) * n:
        # a stray position between grid lines halves the step: the map would be mostly holes
        raise Irregular(f"{p}: the {name} positions are not on a regular grid: with the step {step:.4g} m only "
                        f"{u.size} of {n} grid positions hold a pixel (a position off the others' step?); check "
                        "the rows whose position is not a multiple of the step, or pass resample=True.")
    if off.max() > rtol:
        raise Irregular(f"{p}: the {name} positions are not on a regular grid: {u.size} distinct positions, a "
                        f"position lies {off.max():.3g} mean steps ({step:.4g} m) off x0 + i*step (tolerance "
                        f"uniform_rtol={rtol:g}); pass resample=True to interpolate the map onto a regular grid.")
    k = k_u[np.searchsorted(u, values)]
    return u[0] + step * np.arange(n), k, step


def looks_areal(data) -> bool:
    """True when the first two columns of a 3-column table form a grid of many rows each."""
    if data.shape[1] != 3 or data.shape[0] < 64:
        return False
    a, b = np.unique(data[:, 0]).size, np.unique(data[:, 1]).size
    return 4 <= a and 4 <= b and a * b <= 2 * data.shape[0] and a * b >= data.shape[0] // 2 \
        and not np.allclose(data[:, 2], np.round(data[:, 2]))


def build(p, cols: ArealColumns, params, options=None) -> xr.Dataset:
    """The ``profile`` Dataset of a map over (y, x) [m] from x, y, z rows (module docstring)."""
    from . import _nodata

    rtol = GRID_RTOL if options is None else options.uniform_rtol
    xu, yu, zu = cols.units
    attrs = dict(cols.attrs)
    z = _nodata.apply(cols.z, zu, "auto" if options is None else options.nodata, p, attrs)
    conv = []
    for values, unit, what, arg in ((cols.x, xu, "x", "x_unit"), (cols.y, yu, "y", "y_unit"),
                                    (z, zu, "height", "height_unit")):
        if unit is None:
            raise UnitError(f"{p}: the {what} column has no unit (no units row, no unit in the header such as "
                            f"'{what} (mm)'); pass {arg}='um' (or 'mm', 'm', 'nm').")
        conv.append(_units.to_canonical(values, unit, "m", what=f"{p}: {what}"))
    x, y, z = conv
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.all():
        raise ReadError(f"{p}: {int((~ok).sum())} row(s) have no x or y position; every row needs both.")
    try:
        xs, ix, dx = _axis(x, "x", p, rtol)
        ys, iy, dy = _axis(y, "y", p, rtol)
    except Irregular:
        if options is None or not options.resample:
            raise
        return _finish(p, *_resampled(x, y, z), {**attrs, "resampled": 1,
                                                 "resampled_from": f"{x.size} scattered x, y, z points"}, params, 0)
    height = np.full((ys.size, xs.size), np.nan)
    flat = iy * xs.size + ix
    if np.unique(flat).size != flat.size:
        raise SchemaError(f"{p}: a pixel (x, y) appears in more than one row; remove the duplicated rows.")
    height.reshape(-1)[flat] = z
    return _finish(p, xs, ys, height, attrs, params, int(height.size - flat.size))


def _resampled(x, y, z):
    """Scattered points linearly interpolated onto a regular grid of about as many pixels (NaN outside their hull)."""
    from scipy.interpolate import griddata

    ok = np.isfinite(z)
    lx, ly = float(np.ptp(x)), float(np.ptp(y))
    nx = max(int(round(np.sqrt(x.size * lx / max(ly, 1e-300)))), 2)
    ny = max(int(round(x.size / nx)), 2)
    xs, ys = np.linspace(x.min(), x.max(), nx), np.linspace(y.min(), y.max(), ny)
    gx, gy = np.meshgrid(xs, ys)
    return xs, ys, griddata((x[ok], y[ok]), z[ok], (gx, gy), method="linear")


def _finish(p, xs, ys, height, attrs, params, missing):
    undefined = int(np.count_nonzero(~np.isfinite(height)))
    attrs = dict(attrs, source_format="text (x, y, z map)", dx=float(xs[1] - xs[0]), dy=float(ys[1] - ys[0]),
                 uniform_grid=1, undefined_count=undefined, dropout_fraction=undefined / height.size,
                 missing_rows=missing)
    ds = xr.Dataset({"height": (("y", "x"), height)}, coords={"x": ("x", xs), "y": ("y", ys)}, attrs=attrs)
    ds = schema.annotate(ds)
    try:
        schema.validate(ds, "profile")
    except FricxrError as exc:
        raise type(exc)(f"{p}: {exc}") from None
    return schema.add_provenance(ds, "io.read_profile", source=p, parameters=params)
