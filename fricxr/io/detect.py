"""The front door of every reader: what a file is, decided once, from its first bytes.

:func:`sniff` looks at a bounded prefix of the file (:data:`SNIFF_BYTES`; for
a zip archive its central directory) and decides, in this order:

1. **the container**, by content, never by the file name: a netCDF/HDF5
   signature; a zip archive, and inside it an OOXML workbook (``.xlsx``:
   ``[Content_Types].xml`` and ``xl/`` members) or an x3p (``main.xml``, also
   inside a folder of the archive); an old BIFF ``.xls`` (OLE2 compound
   file); the signature of an instrument map (Agilent/Molecular Imaging
   ``fileType``, Digital Surf, Gwyddion, Bruker, NumPy, ...); a text header
   followed by binary data (a map with a text header); XML; else text (UTF-8,
   UTF-16/32 with or without a byte-order mark, or a single-byte/CJK code page);
2. **the format and layout** within the reader's kind (a CAPTIF or Dektak
   profile, a "length, N, values" stylus export, an XML profile, a TRIOS or
   Eplexor sweep, a wide rheometer table, ...).

``format=`` (``--format`` at the command line) forces the reader's format;
the container is still checked (a workbook is opened as a workbook).  What was
decided, and what the reader found on the way (the units, the encoding, the
sheet, the undefined points), is recorded by :func:`record` in the attrs
(``read_as``, ``detected_*``) and in the provenance, and logged on the
``fricxr.io.detect`` logger, which the command line prints as one line.
"""

from __future__ import annotations

import dataclasses
import logging
import re
import zipfile
from pathlib import Path

from ..errors import ReadError
from . import _files

log = logging.getLogger("fricxr.io.detect")

#: bytes read to decide what a file is (never the whole file)
SNIFF_BYTES = 65536

#: the reader kinds and their formats (``format=`` takes one of these)
KIND_FORMATS = {
    "profile": ("captif", "dektak", "text", "length-n", "xml", "topography"),
    "dma": ("trios", "eplexor", "pyvisco", "csv", "wide"),
    "master_curve": ("eplexor", "csv"),
    "shifts": ("eplexor", "csv"),
    "friction": ("csv",),
    "psd": ("csv",),
    "archive": ("netcdf",),
}

_NETCDF = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")
_OLE2 = b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"
#: first bytes of instrument maps that SurfaceTopography reads (name, offset, signature)
_MAP_SIGNATURES = (
    ("Agilent/Molecular Imaging .mi", 0, b"fileType"),
    ("Digital Surf .sur", 0, b"DIGITAL SURF"),
    ("Digital Surf .sur (compressed)", 0, b"DSCOMPRESSED"),
    ("Gwyddion .gwy", 0, b"GWYP"),
    ("Bruker/Veeco Nanoscope", 0, b"\\*File list"),
    ("Bruker/Veeco Nanoscope", 0, b"\\*Force file list"),
    ("NumPy .npy", 0, b"\x93NUMPY"),
    ("BCR-STM/SDF", 0, b"aBCR-"),
    ("Keyence .vk4", 0, b"VK4_"),
    ("FRT .frt", 0, b"FRTM_"),
    ("Wyko .opd", 2, b"Directory"),
    ("Zygo MetroPro .dat", 0, b"\x88\x1b\x03\x6f"),
)


@dataclasses.dataclass(frozen=True)
class Detection:
    """What :func:`sniff` decided about a file.

    Attributes
    ----------
    path : pathlib.Path
    kind : str
        The reader's kind (``'profile'``, ``'dma'``, ``'master_curve'``, ``'shifts'``, ``'friction'``, ``'psd'``).
    container : str
        ``'text'``, ``'xml'``, ``'xlsx'``, ``'xls'``, ``'x3p'``, ``'zip'``, ``'netcdf'``, ``'map'`` (an
        instrument map with a known signature or a text header before binary data) or ``'binary'``.
    format : str
        The reader's format (see :data:`KIND_FORMATS`), ``'topography'`` for maps read through SurfaceTopography.
    layout : str
        What the content looked like (``'x-z'``, ``'length-n'``, ``'wide'``, ...); completed by the reader.
    encoding : str or None
        Of a text container, from the prefix (the reader records the one it used).
    forced : bool
        ``format=`` was given.
    notes : tuple of str
        Why (``'zip with xl/workbook.xml'``, ``'text header of 6210 bytes, then binary'``).
    members : tuple of str
        The member names of a zip archive.
    """

    path: Path
    kind: str
    container: str
    format: str
    layout: str = ""
    encoding: str | None = None
    forced: bool = False
    notes: tuple = ()
    members: tuple = ()

    @property
    def reader(self) -> str:
        """The fricxr.io function that reads this file."""
        if self.format == "topography":
            return "read_topography"
        return {"profile": "read_profile", "dma": "read_dma", "master_curve": "read_master_curve",
                "shifts": "read_shift_table", "friction": "read_friction", "psd": "read_psd",
                "archive": "open_dataset"}[self.kind]


def head(path: Path, n: int = SNIFF_BYTES) -> bytes:
    """The first ``n`` bytes of ``path`` (a ReadError naming the file when it cannot be read)."""
    try:
        with open(path, "rb") as fh:
            return fh.read(n)
    except OSError as exc:
        raise ReadError(f"{path}: cannot be read ({exc.strerror or exc}).") from None


def sniff(path, kind: str, format: str | None = None) -> Detection:
    """Decide what ``path`` is for a reader of ``kind`` (module docstring); reads a prefix only.

    Parameters
    ----------
    path : str or path-like
    kind : str
        One of the keys of :data:`KIND_FORMATS`.
    format : str, optional
        Force the reader's format (one of ``KIND_FORMATS[kind]``).

    Returns
    -------
    Detection

    Raises
    ------
    ReadError
        Missing, empty or unreadable file; an unknown ``format``.
    """
    p = _files.check_path(path) if not isinstance(path, Path) or not path.is_file() else path
    if format is not None and format not in KIND_FORMATS[kind]:
        raise ReadError(f"{p}: format={format!r} is not a format of fricxr.io.{_reader_name(kind)}; use one of "
                        f"{list(KIND_FORMATS[kind])} (or leave it out to detect it).")
    raw = head(p)
    container, notes, members, encoding = _container(p, raw)
    fmt, layout = _format(kind, container, raw, encoding, members)
    if format is not None:
        fmt, notes = format, notes + (f"format={format!r} given",)
    det = Detection(p, kind, container, fmt, layout, encoding, format is not None, notes, members)
    log.debug("%s: sniffed %s", p.name, det)
    return det


def _reader_name(kind):
    return Detection(Path("."), kind, "text", "text").reader


def _container(p, raw):
    """(container, notes, zip members, text encoding) from the first bytes."""
    if raw.startswith(_NETCDF):
        return "netcdf", ("netCDF/HDF5 signature",), (), None
    if raw.startswith(b"PK\x03\x04"):
        members = _zip_members(p)
        if members is None:
            return "zip", ("zip signature, but the archive's directory cannot be read (truncated or damaged)",), (), None
        if "[Content_Types].xml" in members and any(m.startswith("xl/") for m in members):
            return "xlsx", ("zip with [Content_Types].xml and xl/ (an OOXML workbook)",), members, None
        mains = [m for m in members if m == "main.xml" or m.endswith("/main.xml")]
        inner = [m for m in members if m.lower().endswith(".x3p")]
        if not mains and inner:
            return "x3p", (f"zip archive holding the x3p file {inner[0]!r}" + (
                f" and {len(inner) - 1} more" if len(inner) > 1 else ""),), members, None
        if mains:
            where = "" if "main.xml" in mains else f" (inside the folder {mains[0].rsplit('/', 1)[0]!r})"
            return "x3p", (f"zip with main.xml{where}",), members, None
        return "zip", (f"zip archive of {len(members)} member(s)",), members, None
    if raw.startswith(_OLE2):
        return "xls", ("OLE2 compound file (a BIFF .xls workbook)",), (), None
    for name, offset, sig in _MAP_SIGNATURES:
        if raw[offset:offset + len(sig)] == sig:
            return "map", (f"signature of a {name} file",), (), None
    encoding = _text_encoding(raw)
    if encoding is None:
        first_nul = raw.find(b"\x00")
        text_part = raw[:first_nul] if first_nul > 0 else b""
        if first_nul >= 64 and not re.search(rb"[\x01-\x08\x0e-\x1a\x1c-\x1f]", text_part):
            return "map", (f"text header of {first_nul} bytes, then binary data",), (), None
        return "binary", ("binary data (NUL bytes that are not UTF-16 text)",), (), None
    start = raw.lstrip(b"\xef\xbb\xbf").lstrip()
    if encoding.startswith(("utf-16", "utf-32")):
        start = raw.decode(encoding.replace("-sig", ""), errors="ignore").lstrip("\ufeff").lstrip().encode("ascii", "ignore")
    if start.startswith(b"<?xml") or re.match(rb"<[A-Za-z_][\w.:-]*[\s>/]", start[:200]):
        return "xml", ("XML",), (), encoding
    return "text", (), (), encoding


def _zip_members(p):
    """The member names of a zip archive, from its central directory (not its content)."""
    try:
        with zipfile.ZipFile(p) as zf:
            return tuple(zf.namelist())
    except (zipfile.BadZipFile, OSError, ValueError):
        return None


def _text_encoding(raw):
    """The encoding a text prefix reads in (None when it is binary)."""
    from ._encoding import decode_bytes

    if raw.startswith((b"\xef\xbb\xbf", b"\xff\xfe", b"\xfe\xff")):
        pass
    elif b"\x00" in raw[:4096]:
        n = raw[:4096].count(b"\x00")
        even, odd = raw[0:4096:2].count(b"\x00"), raw[1:4096:2].count(b"\x00")
        if not (n >= len(raw[:4096]) // 4 and (odd > 3 * max(even, 1) or even > 3 * max(odd, 1))):
            return None
    elif b"\x00" in raw:
        return None                     # a text header, then binary data
    import warnings

    cut = raw
    for _ in range(4):                  # the prefix may end inside a multi-byte character
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")          # a prefix cut inside a character is not a broken file
                return decode_bytes(cut, "prefix")[1]
        except ReadError:
            return None
        except UnicodeDecodeError:
            cut = cut[:-1]
    return "latin-1"


def _format(kind, container, raw, encoding, members):
    """(format, layout) of the content for the reader's kind."""
    if kind == "archive":
        return ("netcdf" if container == "netcdf" else container), ""
    if container in ("x3p", "map", "netcdf") and kind == "profile":
        return "topography", container
    if container == "xls":
        return "eplexor", "workbook"
    if container == "xlsx":
        return "csv" if kind != "profile" else "text", "workbook"
    if container == "xml":
        return ("xml", "xml") if kind == "profile" else ("csv", "xml")
    if container in ("binary", "zip"):
        return "binary", container
    text = _decode_prefix(raw, encoding)
    if kind == "profile":
        return _profile_format(text)
    if kind == "dma":
        return _dma_format(text), ""
    return "csv", ""


def _decode_prefix(raw, encoding):
    try:
        return raw.decode(encoding or "utf-8", errors="replace").lstrip("\ufeff")
    except LookupError:
        return raw.decode("latin-1")


def _profile_format(text):
    head3 = text[:3000]
    if "*****DATA*****" in head3:
        return "captif", "x-z"
    if "Scan Data" in text[:20000] and ("Scan Parameters" in head3 or "Lateral" in text[:20000]):
        return "dektak", "x-z"
    if length_n_header(text.replace("\r", "").split("\n")[:8]) is not None:
        return "length-n", "length-n"
    return "text", ""


_NUMBER = re.compile(r"^\s*[-+]?(?:\d+[.,]?\d*|[.,]\d+)(?:[eE][-+]?\d+)?\s*$")


def length_n_header(lines):
    """(length, n) when the first two lines are one number each (a length, a whole count >= 2) and the next
    ones are single numbers: a stylus "length, N, values" export; else None."""
    rows = [ln for ln in lines if ln.strip()]
    if len(rows) < 4 or not all(_NUMBER.match(r) for r in rows[:4]):
        return None
    length, n = float(rows[0].replace(",", ".")), float(rows[1].replace(",", "."))
    if not (length > 0 and n == int(n) and n >= 2 and not re.search(r"[.,eE]", rows[1])):
        return None
    return length, int(n)


def _dma_format(text):
    t = text
    if "[Step]" in t or t.lstrip().startswith("[Version]") or "TRIOS" in t.upper()[:200]:
        return "trios"
    first = t.split("\n", 1)[0]
    from ._columns import normalise_name

    names = {normalise_name(c) for c in re.split(r"[,;\t]", first)}
    if {"e_stor", "e_loss"} <= names or {"g_stor", "g_loss"} <= names:
        return "pyvisco"
    return "csv"


def read_text(det: Detection, encoding: str | None = None, sheet=None) -> tuple[str, str]:
    """The text a table reader parses: the decoded file, or a workbook sheet as tab-separated rows.

    Returns ``(text, how)``: ``how`` is the encoding used, or ``"xlsx sheet 'Name'"``.  Without ``sheet``
    the first sheet whose table has the columns of the reader's kind is taken (:func:`_fits_kind`).
    """
    from . import _encoding, _workbook

    if det.container in ("xlsx", "xls"):
        return _workbook.sheet_text(det.path, det.container, sheet, prefer=lambda t: _fits_kind(t, det))
    if det.container not in ("text", "xml"):
        raise ReadError(_not_text(det))
    if sheet is not None:
        raise ReadError(f"{det.path}: sheet={sheet!r} names a sheet of a workbook, but the file is text; leave "
                        "it out.")
    return _encoding.read_text(det.path, encoding)


#: column names (normalised) one of which a sheet must have for a reader's kind
_KIND_COLUMNS = {
    "master_curve": ("f", "frequency", "freq", "omega", "reduced_frequency", "f_red", "fr", "a_t_f", "at_f"),
    "dma": ("t", "temperature", "temp", "ts", "tr", "t_set"),
    "shifts": ("log_at", "at", "a_t", "log10_at", "log_a_t", "shift"),
    "friction": ("mu", "cof", "friction_coefficient", "friction", "μ", "µ"),
    "psd": ("q", "c", "psd", "wavenumber"),
    "profile": ("x", "z", "height", "h", "distance"),
}


def _fits_kind(text, det):
    """Whether a sheet's table names a column the reader's kind needs (a cheap look at the header)."""
    from ._columns import normalise_name
    from ._table import read_table

    try:
        names = read_table(text, det.path, mixed=True).names
    except ReadError:
        return False
    keys = {normalise_name(n).split("_(")[0] for n in names} | {normalise_name(n).split("_")[0] for n in names}
    return bool(keys & set(_KIND_COLUMNS.get(det.kind, ())))


def _not_text(det):
    what = "; ".join(det.notes) or det.container
    if det.kind == "profile":
        return (f"{det.path}: is a binary instrument file ({what}), not a text export; read it with "
                "fricxr.io.read_topography (pip install 'fricxr[topography]').")
    return (f"{det.path}: is a binary file ({what}), not a text or workbook export that "
            f"fricxr.io.{det.reader} reads; check that this is the right file.")


def not_netcdf(det: Detection) -> str:
    """Why a file given to the archive readers is not netCDF, and which reader takes it."""
    what = "; ".join(det.notes) or det.container
    if det.container in ("x3p", "map"):
        where = "an instrument map: read it with fricxr.io.read_topography"
    elif det.container in ("text", "xml", "xlsx", "xls"):
        kind = {"text": f"a text table ({det.encoding})", "xml": "an XML file"}.get(det.container, "a workbook")
        where = (f"{kind}: read it with the fricxr.io reader of its kind (read_dma, read_master_curve, "
                 "read_shift_table, read_profile, read_friction, read_psd)")
    else:
        where = "binary data of another kind"
    return f"{det.path}: is not netCDF ({what}); it is {where}."


def read_as_line(attrs: dict) -> str:
    """The one line that says how a file was read (from the ``detected_*`` attrs)."""
    parts = [f"{attrs.get('detected_reader', '?')}"]
    fmt = attrs.get("detected_format")
    if fmt:
        parts.append(f"format {fmt}" + (" (forced)" if attrs.get("detected_forced") else ""))
    for key, label in (("detected_layout", "layout"), ("detected_sheet", "sheet"), ("detected_units", "units"),
                       ("detected_encoding", "encoding")):
        if attrs.get(key):
            parts.append(f"{label} {attrs[key]}")
    n = attrs.get("nodata_count")
    if n:
        parts.append(f"{n} undefined point(s) ({attrs.get('nodata_values', 'fill values')})")
    elif attrs.get("undefined_count"):
        parts.append(f"{attrs['undefined_count']} undefined point(s)")
    return ", ".join(parts)


def record(ds, det: Detection, *, layout=None, units=None, encoding=None, sheet=None):
    """``ds`` with what was decided in its attrs (``read_as``, ``detected_*``) and logged in one line."""
    attrs = dict(ds.attrs)
    attrs.update(detected_reader=det.reader, detected_container=det.container, detected_format=det.format,
                 detected_forced=int(det.forced), detected_layout=layout or det.layout or "",
                 detected_encoding=encoding or det.encoding or "", detected_units=units or "",
                 detected_sheet="" if sheet is None else re.sub(r"^xlsx? sheet ", "", str(sheet)).strip("'"))
    if det.notes:
        attrs["detected_notes"] = "; ".join(det.notes)
    attrs["read_as"] = read_as_line(attrs)
    if attrs.get("history"):            # the provenance line of the read says how the file was read
        head, _, last = attrs["history"].rpartition("\n")
        attrs["history"] = (head + "\n" if head else "") + f"{last} (read as: {attrs['read_as']})"
    ds.attrs = attrs
    log.info("%s: %s", det.path.name, attrs["read_as"])
    return ds


__all__ = ["Detection", "KIND_FORMATS", "SNIFF_BYTES", "head", "sniff", "read_text", "record", "read_as_line",
           "not_netcdf",
           "length_n_header"]
