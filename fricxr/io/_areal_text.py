"""Areal x, y, z text exports (one row per pixel) read into a map over (y, x).

Instruments' and programs' ASCII exports of a topography map list one pixel
per row: ``x  y  z`` (e.g. mm, mm, µm; 101 × 101 rows).  The x and y columns
must lie on a regular grid — every position x0 + i dx, y0 + j dy, with
steps uniform to 5 % (rounded positions); rows may come in any order and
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


def _axis(values, name, p):
    """Sorted grid positions of one axis and the index of every row on it."""
    u = np.unique(values)
    if u.size < 2:
        raise SchemaError(f"{p}: the {name} column holds a single position; not an areal x, y, z map.")
    step = float(np.min(np.diff(u)))
    k = np.rint((values - u[0]) / step).astype(np.int64)
    off = np.abs(values - (u[0] + k * step)) / step
    if off.max() > GRID_RTOL:
        raise SchemaError(f"{p}: the {name} positions are not on a regular grid (a position lies {off.max():.2f} "
                          f"steps off x0 + i*{step:.4g}); resample the map onto a grid before exporting it.")
    n = int(k.max()) + 1
    if u.size < (1 - MAX_EMPTY_POSITIONS) * n:
        # a stray position between grid lines halves the smallest step: the map would be mostly holes
        raise SchemaError(f"{p}: the {name} positions are not on a regular grid: with the smallest spacing "
                          f"{step:.4g} only {u.size} of {n} grid positions hold a pixel (a position off the "
                          "others' step?); check the rows whose position is not a multiple of the step, or "
                          "resample the map onto a grid before exporting it.")
    step = float((u[-1] - u[0]) / k.max())         # the mean step: rounded positions average out
    return u[0] + step * np.arange(int(k.max()) + 1), k, step


def looks_areal(data) -> bool:
    """True when the first two columns of a 3-column table form a grid of many rows each."""
    if data.shape[1] != 3 or data.shape[0] < 64:
        return False
    a, b = np.unique(data[:, 0]).size, np.unique(data[:, 1]).size
    return 4 <= a and 4 <= b and a * b <= 2 * data.shape[0] and a * b >= data.shape[0] // 2 \
        and not np.allclose(data[:, 2], np.round(data[:, 2]))


def build(p, cols: ArealColumns, params) -> xr.Dataset:
    """The ``profile`` Dataset of a map over (y, x) [m] from x, y, z rows (module docstring)."""
    xu, yu, zu = cols.units
    conv = []
    for values, unit, what, arg in ((cols.x, xu, "x", "x_unit"), (cols.y, yu, "y", "y_unit"),
                                    (cols.z, zu, "height", "height_unit")):
        if unit is None:
            raise UnitError(f"{p}: the {what} column has no unit (no units row, no unit in the header such as "
                            f"'{what} (mm)'); pass {arg}='um' (or 'mm', 'm', 'nm').")
        conv.append(_units.to_canonical(values, unit, "m", what=f"{p}: {what}"))
    x, y, z = conv
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.all():
        raise ReadError(f"{p}: {int((~ok).sum())} row(s) have no x or y position; every row needs both.")
    xs, ix, dx = _axis(x, "x", p)
    ys, iy, dy = _axis(y, "y", p)
    height = np.full((ys.size, xs.size), np.nan)
    flat = iy * xs.size + ix
    if np.unique(flat).size != flat.size:
        raise SchemaError(f"{p}: a pixel (x, y) appears in more than one row; remove the duplicated rows.")
    height.reshape(-1)[flat] = z
    undefined = int(np.count_nonzero(~np.isfinite(height)))
    attrs = dict(cols.attrs, source_format="text (x, y, z map)", dx=dx, dy=dy, uniform_grid=1,
                 undefined_count=undefined, dropout_fraction=undefined / height.size,
                 missing_rows=int(height.size - flat.size))
    ds = xr.Dataset({"height": (("y", "x"), height)}, coords={"x": ("x", xs), "y": ("y", ys)}, attrs=attrs)
    ds = schema.annotate(ds)
    try:
        schema.validate(ds, "profile")
    except FricxrError as exc:
        raise type(exc)(f"{p}: {exc}") from None
    return schema.add_provenance(ds, "io.read_profile", source=p, parameters=params)
