"""Reader of areal topographies through SurfaceTopography (:func:`read_topography`).

Undefined pixels (instrument masks: non-measured points of a Digital Surf
``.sur``, the invalid marker of a Wyko ``.opd``, NaN in an x3p) arrive from
SurfaceTopography as a masked array.  They become NaN dropouts here: the fill
value behind the mask is never read as a height.  Their number is written to
``attrs["undefined_count"]`` (and the fraction to ``attrs["dropout_fraction"]``),
so every surface function treats them as it treats profile dropouts.
"""

from __future__ import annotations

import dataclasses
import logging
import re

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


#: detection notes -> the SurfaceTopography reader that matters for a file with that signature
_READER_OF = {"x3p": "X3PReader", ".mi": "MIReader", ".sur": "SURReader", ".gwy": "GWYReader", ".opd": "OPDReader",
              "Nanoscope": "DIReader", ".npy": "NPYReader", "SDF": "SDFReader", ".vk4": "VKReader", ".frt": "FRTReader",
              "MetroPro": "MetroProReader"}
#: keywords that go to SurfaceTopography's ``reader.topography`` (the read options go to fricxr's readers)
_ST_KEYWORDS = ("unit", "physical_sizes", "channel_index", "height_scale_factor", "periodic", "info")


def read_topography(path, options=None, /, **kwargs) -> xr.Dataset:
    """Read any topography format known to SurfaceTopography (optional dependency), or a text map.

    Parameters
    ----------
    path : str or path-like
    options : fricxr.io.ReadOptions, optional
        The read options (also as keywords): ``x_unit``, ``y_unit``, ``height_unit`` (each axis its
        own unit, for files that state none), ``nodata``, ``format`` (``'topography'`` forces
        SurfaceTopography for a text file), ``encoding``, ``columns``, ``sheet``, ``resample``,
        ``uniform_rtol``, ``dx``.
    **kwargs
        Besides the read options: ``unit``, ``physical_sizes``, ``channel_index``,
        ``height_scale_factor``, ``periodic``, ``info`` go to SurfaceTopography's
        ``reader.topography(...)``.  Without them a text table (x, z profile, x, y, z map)
        goes first to :func:`fricxr.io.read_profile`, which reads a unit per column from the
        header; SurfaceTopography reads it when read_profile cannot.

    Returns
    -------
    xarray.Dataset
        ``profile`` kind: ``height`` [m] over ``x`` [m] for line scans (uniform or not),
        over (``y``, ``x``) for areal scans.  Undefined (masked) pixels and fill values
        (``nodata``) are NaN; attrs ``undefined_count`` (their number), ``dropout_fraction``,
        ``source_format``, ``topography_unit``, ``read_as``.

    Raises
    ------
    FricxrError
        If SurfaceTopography is not installed (``pip install 'fricxr[topography]'``).
    ReadError
        If it cannot read the file: the reason of the one reader that matters (the one the
        file's signature or extension names), not the list of every reader's.

    Notes
    -----
    Importing SurfaceTopography takes several seconds; tests/io/test_maps.py shows
    the masked-pixel round trip for x3p, gwy, netCDF, Digital Surf .sur and Wyko .opd.
    An x3p archive whose members sit in a folder (a zipped export folder) is read as if
    they were at its root.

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
    from . import _nodata, detect
    from .options import ReadOptions

    st_kwargs = {k: kwargs.pop(k) for k in list(kwargs) if k in _ST_KEYWORDS}
    o = ReadOptions.of("read_topography", options, **kwargs)
    p = _files.check_path(path)
    det = detect.sniff(p, "profile", None if o.format in (None, "topography") else o.format)
    if o.format == "topography":
        det = dataclasses.replace(det, format="topography", forced=True)
    if det.format != "topography" and not st_kwargs:
        # a text table: fricxr's reader knows a unit per column (x, y in mm, z in µm); a table it
        # cannot read (a height matrix, ...) goes on to SurfaceTopography
        from .profile import read_profile

        try:
            return read_profile(p, o)
        except (ReadError, SchemaError, UnitError) as exc:
            if det.container != "text" or not isinstance(exc, ReadError) or o.given():
                raise           # fricxr understood the layout (a unit or a grid is missing): its reason matters
            first = exc
            log.info("%s: read_profile cannot read it (%s); trying SurfaceTopography.", p.name, exc)
    else:
        first = None
    text_only = [k for k in ("columns", "encoding", "sheet", "dx", "resample") if k in o.given()]
    if text_only:
        raise ReadError(f"{p}: {', '.join(f'{k}=' for k in text_only)}: the file is an instrument map read by "
                        f"SurfaceTopography ({'; '.join(det.notes) or det.container}); the option applies to text "
                        "exports only. Leave it out.")
    try:
        import SurfaceTopography as st
    except ImportError:
        raise ReadError(
            f"{p}: read_topography needs the optional package SurfaceTopography, which is not installed; "
            "install it with pip install 'fricxr[topography]' (or pip install SurfaceTopography), "
            "or use fricxr.io.read_profile for CAPTIF, Dektak and plain-text files.") from None
    try:
        reader = _open(st, p, det)
        stated = getattr(reader.default_channel, "unit", None)
    except Exception as exc:  # noqa: BLE001 - the library raises many reader-specific classes
        raise ReadError(_st_failure(st, p, det, exc, first)) from None
    _refuse_units_of_a_stated_file(p, o, stated, st_kwargs)
    units = None if stated is not None and "unit" not in st_kwargs else _given_units(p, o, st_kwargs)
    try:
        topo = reader.topography(**st_kwargs)
    except Exception as exc:  # the library raises many reader-specific classes
        raise ReadError(_st_failure(st, p, det, exc, first)) from None
    unit = topo.unit
    if unit is None:
        raise UnitError(f"{p}: the file states no length unit; pass x_unit='um' (or 'nm', 'mm', 'm'; and "
                        "height_unit= when the heights are in another unit).")
    to_m = float(_units.convert(1.0, str(unit), "m", what=f"{p}: unit"))
    h_to_m = float(_units.convert(1.0, units[1], "m")) if units and units[1] != units[0] else to_m
    attrs = {"source_format": f"SurfaceTopography:{type(reader).__name__}", "topography_unit": str(unit)}
    h = _nodata.apply(defined_heights(topo), units[1] if units else str(unit), o.nodata, p, attrs)
    undefined = int(np.count_nonzero(~np.isfinite(h)))
    attrs.update(undefined_count=undefined, dropout_fraction=undefined / max(h.size, 1))
    if undefined:
        log.info("%s: %d of %d pixels are undefined (masked); kept as NaN dropouts.", p.name, undefined, h.size)
    if topo.dim == 1:
        x, _ = topo.positions_and_heights()
        ds = xr.Dataset({"height": ("x", h * h_to_m)}, coords={"x": ("x", np.asarray(x, float) * to_m)}, attrs=attrs)
    else:
        x, y = topo.positions()
        ds = xr.Dataset({"height": (("y", "x"), h.T * h_to_m)},
                        coords={"x": ("x", np.asarray(x, float)[:, 0] * to_m), "y": ("y", np.asarray(y, float)[0, :] * to_m)},
                        attrs=attrs)
    ds = schema.annotate(ds)
    try:
        schema.validate(ds, "profile")
    except FricxrError as exc:
        raise type(exc)(f"{p}: {exc}") from None
    ds = schema.add_provenance(ds, "io.read_topography", source=p, parameters={**st_kwargs, **o.given()})
    from . import detect

    return detect.record(ds, det, layout="map" if topo.dim == 2 else "line scan",
                         units=f"{unit}" + (f", height {units[1]}" if units and units[1] != units[0] else ""))


def _refuse_units_of_a_stated_file(p, o, stated, st_kwargs):
    """x_unit/y_unit/height_unit describe files that state no unit: given for one that does (and differing), refused."""
    if stated is None or "unit" in st_kwargs:
        return
    given = {k: getattr(o, k) for k in ("x_unit", "y_unit", "height_unit") if getattr(o, k)}
    differ = [k for k, u in given.items() if not _same_unit(u, str(stated))]
    if differ:
        raise UnitError(f"{p}: the file states its length unit ({stated}); {', '.join(f'{k}=' for k in differ)} "
                        "describe files that state none. Leave them out.")


def _same_unit(a, b):
    try:
        return abs(float(_units.convert(1.0, a, b)) - 1.0) < 1e-12
    except Exception:  # noqa: BLE001 - an unknown unit is not the file's
        return False


def _given_units(p, o, st_kwargs):
    """(unit of the lateral axes, unit of the heights) given by the user, passed as ``unit=`` when the file has none."""
    xu = o.x_unit or o.y_unit
    if o.x_unit and o.y_unit and o.x_unit != o.y_unit:
        raise UnitError(f"{p}: x_unit={o.x_unit!r} and y_unit={o.y_unit!r} differ; SurfaceTopography reads maps "
                        "with one lateral unit. Convert the file, or export it as x, y, z text (read_profile takes "
                        "a unit per axis).")
    hu = o.height_unit or xu
    xu = xu or hu
    if xu is None:
        return None
    st_kwargs.setdefault("unit", xu)
    return xu, hu


#: the largest x3p member read from inside another zip archive (bytes)
MAX_INNER_X3P = 2_000_000_000


def _open(st, p, det):
    """SurfaceTopography's reader of ``p``; an x3p with its members in a folder of the archive is re-rooted in
    memory, and an x3p file inside a zip archive (a zipped export folder) is opened from it."""
    import io
    import zipfile

    if det.container != "x3p" or "main.xml" in det.members:
        return st.open_topography(str(p))
    with zipfile.ZipFile(p) as src:
        if not any(m == "main.xml" or m.endswith("/main.xml") for m in det.members):
            inner = [m for m in det.members if m.lower().endswith(".x3p")]
            if len(inner) > 1:
                raise ReadError(f"{p}: the archive holds {len(inner)} x3p files ({inner[:4]}); extract the one to "
                                "read.")
            if src.getinfo(inner[0]).file_size > MAX_INNER_X3P:
                raise ReadError(f"{p}: the x3p file {inner[0]!r} inside the archive is larger than "
                                f"{MAX_INNER_X3P // 10**9} GB; extract it first.")
            log.info("%s: reading the x3p file %r inside the archive.", p.name, inner[0])
            buf = io.BytesIO(src.read(inner[0]))
            with zipfile.ZipFile(buf) as x3p:
                names = tuple(x3p.namelist())
            if "main.xml" in names:
                return st.IO.X3PReader(buf)
            return _open(st, buf, dataclasses.replace(det, members=names))
        folder = next(m for m in det.members if m.endswith("/main.xml"))[: -len("main.xml")]
        out = io.BytesIO()
        with zipfile.ZipFile(out, "w") as dst:
            for name in src.namelist():
                if name.startswith(folder) and not name.endswith("/"):
                    dst.writestr(name[len(folder):], src.read(name))
    out.seek(0)
    log.info("%s: the x3p members are in the folder %r of the archive; read from there.", getattr(p, "name", p),
             folder)
    return st.IO.X3PReader(out)


def _st_failure(st, p, det, exc, first):
    """The reason of the one reader that matters: the one the signature or the extension names."""
    text = str(exc)
    tried = dict(re.findall(r"tried (\w+): \n (.*?)(?=\n\ntried |\Z)", text, re.S))
    want = next((r for key, r in _READER_OF.items() if any(key in n for n in det.notes) or key == det.container), None)
    if want is None:
        ext = p.suffix.lower().lstrip(".")
        want = next((r.__name__ for r in st.IO.readers if ext and ext in (r.file_extensions() or [])), None)
    if tried and want in tried:
        why = f"{want}: {' '.join(tried[want].split())[:300]}"
    elif tried:
        why = f"no reader recognised it ({len(tried)} tried; e.g. {next(iter(tried))})"
    else:
        why = f"{type(exc).__name__}: {' '.join(text.split())[:300]}"
    said = f" (fricxr's text reader: {first})" if first is not None else ""
    return (f"{p}: fricxr.io.read_topography: SurfaceTopography cannot read it ({why}){said}; check that the file "
            "is complete and of the format its name says.")

