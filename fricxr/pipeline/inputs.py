"""The input files of the CLI runners, recognised by their content (not their name).

A material, shift table or spectrum is a fricxr netCDF file when it starts
with the netCDF-3 or HDF5 signature, else a text (or Eplexor ``.xls``) table
read by the :mod:`fricxr.io` reader of its kind; a profile is a text export
(:func:`fricxr.io.read_profile`) or, when it is binary, an instrument file
read through SurfaceTopography (:func:`fricxr.io.read_topography`).  Reader
options are passed on only when given; an option that does not apply to the
file found is refused rather than ignored.
"""

from __future__ import annotations

import inspect
from pathlib import Path

from ..errors import FricxrError, ReadError
from . import hints

#: the first bytes of a netCDF-3 (classic, 64-bit offset, CDF-5) and of a netCDF-4 (HDF5) file
_NETCDF_MAGIC = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


def is_netcdf(path) -> bool:
    """True when the file at ``path`` starts with a netCDF-3 or HDF5 signature (False when it cannot be read)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(8)
    except OSError:
        return False
    return head.startswith(_NETCDF_MAGIC)


def is_binary(path) -> bool:
    """True for a zip archive (x3p) or a file whose first 4 KiB hold NUL bytes that are not UTF-16 text.

    UTF-16 text (with a byte-order mark, or without one: NULs in every other byte) is text.
    """
    try:
        with open(path, "rb") as fh:
            head = fh.read(4096)
    except OSError:
        return False
    if head.startswith(b"PK\x03\x04"):
        return True
    if head.startswith((b"\xff\xfe", b"\xfe\xff", b"\xef\xbb\xbf")) or b"\x00" not in head:
        return False
    even, odd = head[0::2].count(b"\x00"), head[1::2].count(b"\x00")
    utf16 = head.count(b"\x00") >= len(head) // 4 and (odd > 3 * max(even, 1) or even > 3 * max(odd, 1))
    return not utf16


def call_reader(reader, path, *, flags=None, **options):
    """``reader(path, **options)`` with the options that were given (not None).

    An option the installed reader does not take is a :class:`FricxrError`
    naming its flag (instead of a TypeError).  ``flags`` (keyword -> CLI flag,
    see :mod:`fricxr.pipeline.hints`) rewrites the reader's hints where its
    keywords mean other flags than the usual ones.
    """
    given = {k: v for k, v in options.items() if v is not None}
    params = inspect.signature(reader).parameters
    unknown = [k for k in given if k not in params and not any(p.kind == p.VAR_KEYWORD for p in params.values())]
    if unknown:
        flagged = ", ".join(hints.CLI_FLAGS.get(k, "--" + k.replace("_", "-")) for k in unknown)
        raise FricxrError(f"{flagged}: not supported by fricxr.io.{reader.__name__} in this fricxr version; "
                          "leave the option out or update fricxr.")
    path = Path(path)
    if not path.exists():
        raise ReadError(f"{str(path)!r} does not exist; check the path.")
    if path.is_dir():
        raise ReadError(f"{str(path)!r} is a folder; give a file.")
    if not flags:
        return reader(path, **given)
    try:
        return reader(path, **given)
    except FricxrError as exc:
        raise hints.reworded(exc, extra=flags) from None


def open_product(path, what, groups=()):
    """A netCDF file written by fricxr, with a clear error when it is missing or not a file.

    For a grouped archive whose root is empty (``*_roughness.nc``, ``fricxr-demo.nc``),
    the first group whose name is one of ``groups`` is opened instead (e.g. ``"psd"``
    finds ``/psd`` or ``/surface/psd``).
    """
    from ..io import open_dataset
    from ..io.netcdf import list_groups

    path = Path(path)
    if not path.is_file():
        raise ReadError(f"{what} file {str(path)!r} does not exist or is not a file; give a netCDF file written by fricxr.")
    if groups:
        available = list_groups(path) or []
        for name in groups:
            match = next((g for g in available if g.rsplit("/", 1)[-1] == name), None)
            if match is not None and _root_is_empty(path):
                return open_dataset(path, group=match)
    return open_dataset(path)


def _root_is_empty(path) -> bool:
    import netCDF4

    with netCDF4.Dataset(str(path)) as nc:
        return not nc.variables


def open_material(path, *, shifts=None, **read_options):
    """The material a model takes: a Prony representation or a master curve, from netCDF or a text table.

    A master curve is returned as given: the models evaluate it directly (tabulated, THEORY.md
    §16.6) unless ``material_representation='prony'`` asks for the refit.  A file that is not
    netCDF is read by :func:`fricxr.io.read_master_curve` with ``read_options``
    (``reference_temperature``, ``units``, ``columns``, ``deformation``, ``encoding``) and
    ``shifts`` (a shift-table Dataset that belongs to the curve: its reference temperature serves
    when the file states none).  Those options describe a text table: given with a netCDF material
    they are refused (a reference temperature is accepted when it is the file's).
    """
    path = Path(path)
    given = {k: v for k, v in read_options.items() if v is not None}
    if not path.is_file() or is_netcdf(path):
        ds = open_product(path, "material", groups=("prony", "master"))
        _refuse_text_options(path, ds, given)
        return ds
    from ..io import read_master_curve

    return call_reader(read_master_curve, path, shifts=shifts, flags=hints.MATERIAL_CLI_FLAGS, **given)


def _refuse_text_options(path, ds, given):
    tref = given.pop("reference_temperature", None)
    stated = ds.attrs.get("reference_temperature")
    if tref is not None and (stated is None or abs(float(stated) - tref) > 1e-9):
        raise FricxrError(f"--reference-temperature {tref:g}: {str(path)!r} is a fricxr netCDF material referenced at "
                          f"{float(stated):g} degC; the option states the reference temperature of a text master "
                          "curve. Leave it out, or give --temperature to simulate at another temperature."
                          if stated is not None else
                          f"--reference-temperature {tref:g}: {str(path)!r} is a netCDF material without a reference "
                          "temperature; re-create it with 'fricxr mastercurve'.")
    others = [hints.MATERIAL_CLI_FLAGS.get(k, hints.CLI_FLAGS.get(k, "--" + k.replace("_", "-"))) for k in given
              if k != "encoding"]
    if others:
        raise FricxrError(f"{', '.join(others)}: {str(path)!r} is a fricxr netCDF material; these options describe a "
                          "text master curve. Leave them out.")


def _refuse_text_only(path, read_options, what):
    """ReadError when options of a text reader are given with a netCDF file (which states its own units)."""
    given = sorted(k for k, v in read_options.items() if v is not None)
    if given and is_netcdf(path):
        flags = ", ".join("--" + k.replace("_", "-") for k in given)
        raise ReadError(f"{flags}: {str(path)!r} is a netCDF {what}, which states its own units and layout; these "
                        "options apply to text files only: drop them.")


def open_shifts(path, **read_options):
    """A shift table: a fricxr netCDF file, or any file :func:`fricxr.io.read_shift_table` reads."""
    _refuse_text_only(path, read_options, "shift table")
    if is_netcdf(path) or not Path(path).is_file():
        return open_product(path, "shift table", groups=("shifts",))
    from ..io import read_shift_table

    return call_reader(read_shift_table, path, flags=hints.SHIFT_TABLE_CLI_FLAGS, **read_options)


def read_surface_file(path, **read_options):
    """A profile or map: a text export (:func:`fricxr.io.read_profile`) or an instrument file (read_topography).

    A binary file (x3p, sur, opd, ...) goes to :func:`fricxr.io.read_topography`
    (needs ``pip install "fricxr[topography]"``): its length unit, when the file
    states none, comes from ``x_unit``/``height_unit`` (one unit for both
    unless the installed reader takes them separately); options for text files
    (columns, resample) are refused there.
    """
    from ..io import read_profile, read_topography

    if not is_binary(path):
        return call_reader(read_profile, path, **read_options)
    given = {k: v for k, v in read_options.items() if v is not None}
    params = inspect.signature(read_topography).parameters
    options = {k: given.pop(k) for k in list(given) if k in params and params[k].kind != params[k].VAR_KEYWORD}
    units = {given.pop(k) for k in ("x_unit", "height_unit") if k in given}
    if len(units) > 1:
        raise FricxrError(f"--x-unit and --height-unit differ ({sorted(units)}): {str(path)!r} is an instrument file "
                          "read by SurfaceTopography, which takes one length unit for the whole file.")
    if units:
        options["unit"] = units.pop()
    if given:
        flags = ", ".join(hints.CLI_FLAGS.get(k, "--" + k.replace("_", "-")) for k in given)
        raise FricxrError(f"{flags}: {str(path)!r} is a binary instrument file read by fricxr.io.read_topography; "
                          "the option applies to text exports only. Leave it out.")
    return call_reader(read_topography, path, flags=hints.TOPOGRAPHY_CLI_FLAGS, **options)


def open_spectrum(path, **read_options):
    """A surface's PSD: a fricxr netCDF file holding ``psd`` (from :func:`fricxr.surface.psd`), or a
    profile (netCDF or any file :func:`read_surface_file` reads) levelled and transformed here.

    For commands whose theory works on the spectrum (Persson's) rather than the bifractal descriptors.
    """
    from .. import surface

    _refuse_text_only(path, read_options, "surface")
    if is_netcdf(path) or not Path(path).is_file():
        ds = open_product(path, "surface", groups=("psd", "levelled"))
        if "psd" in ds:
            return ds
        if "height" not in ds:
            raise ReadError(f"{str(path)!r} holds neither a PSD ('psd') nor a profile ('height'); give the output of "
                            "'fricxr roughness' (*_roughness.nc, group psd) or a profile.")
        profile = ds
    else:
        profile = read_surface_file(path, **read_options)
    return surface.psd(surface.level(profile[["height"]]))


def open_psd(path, **read_options):
    """A PSD from a fricxr netCDF file or a two-column PSD text file, else the PSD of a profile file."""
    from ..io import read_psd

    path = Path(path)
    _refuse_text_only(path, read_options, "PSD")   # it states its units and dimension: a text option would be ignored
    if is_netcdf(path) or not path.is_file():
        return open_spectrum(path, **{k: v for k, v in read_options.items() if k != "psd_dimension"})
    if is_binary(path):
        return open_spectrum(path, **{k: v for k, v in read_options.items() if k != "psd_dimension"})
    try:
        return call_reader(read_psd, path, **{k: v for k, v in read_options.items() if k in ("encoding", "psd_dimension")})
    except ReadError as psd_error:
        try:
            return open_spectrum(path, **{k: v for k, v in read_options.items() if k != "psd_dimension"})
        except FricxrError as profile_error:
            raise ReadError(f"{str(path)!r} is neither a PSD file ({psd_error}) nor a profile ({profile_error}).") from None
