"""Reader of areal topographies through SurfaceTopography (:func:`read_topography`).

Undefined pixels (instrument masks: non-measured points of a Digital Surf
``.sur``, the invalid marker of a Wyko ``.opd``, NaN in an x3p) arrive from
SurfaceTopography as a masked array.  They become NaN dropouts here: the fill
value behind the mask is never read as a height.  Their number is written to
``attrs["undefined_count"]`` (and the fraction to ``attrs["dropout_fraction"]``),
so every surface function treats them as it treats profile dropouts.
"""

from __future__ import annotations

import logging

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import FricxrError, ReadError, SchemaError, UnitError
from . import _files

log = logging.getLogger("fricxr.io")


def defined_heights(topo) -> np.ndarray:
    """Heights of a SurfaceTopography topography as floats, undefined (masked) pixels as NaN."""
    h = topo.heights()
    if np.ma.isMaskedArray(h):
        return np.ma.filled(h.astype(float), np.nan)
    return np.array(h, dtype=float)


def _is_text(p) -> bool:
    """A UTF-16 BOM, or no NUL byte in the first 8 kB (binary instrument formats all have them)."""
    with open(p, "rb") as f:
        head = f.read(8192)
    return head[:2] in (b"\xff\xfe", b"\xfe\xff") or (b"\x00" not in head and len(head) > 0)


def read_topography(path, **kwargs) -> xr.Dataset:
    """Read any topography format known to SurfaceTopography (optional dependency).

    Parameters
    ----------
    path : str or path-like
    **kwargs
        Passed to ``reader.topography(...)`` (for example ``unit='um'``,
        ``physical_sizes=...``, ``channel_index=...``).  Without them a text
        table (x, z profile, x, y, z map) goes first to
        :func:`fricxr.io.read_profile`, which reads a unit per column from the
        header; SurfaceTopography reads it when read_profile cannot.

    Returns
    -------
    xarray.Dataset
        ``profile`` kind: ``height`` [m] over ``x`` [m] for line scans (uniform or not),
        over (``y``, ``x``) for areal scans.  Undefined (masked) pixels are NaN;
        attrs ``undefined_count`` (their number), ``dropout_fraction``,
        ``source_format``, ``topography_unit``.

    Raises
    ------
    FricxrError
        If SurfaceTopography is not installed (``pip install 'fricxr[topography]'``).
    ReadError
        If it cannot read the file.

    Notes
    -----
    Importing SurfaceTopography takes several seconds; tests/io/test_maps.py shows
    the masked-pixel round trip for x3p, gwy, netCDF, Digital Surf .sur and Wyko .opd.

    Examples
    --------
    >>> import numpy as np
    >>> from pathlib import Path
    >>> x = np.arange(64) * 2.0
    >>> _ = Path("scan.txt").write_text("x (um),z (nm)\\n" + "".join(f"{a},{10 * np.sin(a / 9):.6f}\\n" for a in x))
    >>> scan = fricxr.io.read_topography("scan.txt")       # a text table: read_profile reads its units
    >>> scan["height"].attrs["units"], float(scan["x"][1])
    ('m', 2e-06)
    """
    p = _files.check_path(path)
    try:
        import SurfaceTopography as st
    except ImportError:
        raise ReadError(
            f"{p}: read_topography needs the optional package SurfaceTopography, which is not installed; "
            "install it with pip install 'fricxr[topography]' (or pip install SurfaceTopography), "
            "or use fricxr.io.read_profile for CAPTIF, Dektak and plain-text files.") from None
    if not kwargs and _is_text(p):
        # a text table: fricxr's reader knows a unit per column (x, y in mm, z in µm); a table it
        # cannot read (a height matrix, ...) goes on to SurfaceTopography
        from .profile import read_profile

        try:
            return read_profile(p)
        except (ReadError, SchemaError, UnitError) as exc:
            log.info("%s: read_profile cannot read it (%s); trying SurfaceTopography.", p.name, exc)
    try:
        reader = st.open_topography(str(p))
        topo = reader.topography(**kwargs)
    except Exception as exc:  # the library raises many reader-specific classes
        raise ReadError(f"{p}: SurfaceTopography cannot read it ({type(exc).__name__}: {exc}).") from None
    unit = topo.unit
    if unit is None:
        raise UnitError(f"{p}: the file states no length unit; pass unit='um' (or 'nm', 'mm', 'm').")
    to_m = float(_units.convert(1.0, str(unit), "m", what=f"{p}: unit"))
    h = defined_heights(topo)
    undefined = int(np.count_nonzero(~np.isfinite(h)))
    attrs = {"source_format": f"SurfaceTopography:{type(reader).__name__}", "topography_unit": str(unit),
             "undefined_count": undefined, "dropout_fraction": undefined / max(h.size, 1)}
    if undefined:
        log.info("%s: %d of %d pixels are undefined (masked); kept as NaN dropouts.", p.name, undefined, h.size)
    if topo.dim == 1:
        x, _ = topo.positions_and_heights()
        ds = xr.Dataset({"height": ("x", h * to_m)}, coords={"x": ("x", np.asarray(x, float) * to_m)}, attrs=attrs)
    else:
        x, y = topo.positions()
        ds = xr.Dataset({"height": (("y", "x"), h.T * to_m)},
                        coords={"x": ("x", np.asarray(x, float)[:, 0] * to_m), "y": ("y", np.asarray(y, float)[0, :] * to_m)},
                        attrs=attrs)
    ds = schema.annotate(ds)
    try:
        schema.validate(ds, "profile")
    except FricxrError as exc:
        raise type(exc)(f"{p}: {exc}") from None
    return schema.add_provenance(ds, "io.read_topography", source=p, parameters=kwargs)
