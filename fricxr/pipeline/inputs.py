"""The input files of the CLI runners, recognised by their content (not their name).

Every file goes through the front door of :mod:`fricxr.io.detect` (a bounded
prefix decides): a material, shift table or spectrum is a fricxr netCDF file
when it starts with the netCDF-3 or HDF5 signature, else a text table or a
workbook read by the :mod:`fricxr.io` reader of its kind; a profile is a text
export (:func:`fricxr.io.read_profile`) or an instrument map read through
SurfaceTopography (:func:`fricxr.io.read_topography`).  Reader
options are passed on only when given; an option that does not apply to the
file found is refused rather than ignored.
"""

from __future__ import annotations

import inspect
from pathlib import Path

from ..errors import FricxrError, ReadError
from . import hints

def _container(path):
    """The container the front door finds (:func:`fricxr.io.detect.sniff`), None when the file cannot be read."""
    from ..io import detect
    from ..errors import ReadError

    try:
        return detect.sniff(path, "profile").container
    except (ReadError, OSError):
        return None


def is_netcdf(path) -> bool:
    """True when the file at ``path`` starts with a netCDF-3 or HDF5 signature (False when it cannot be read)."""
    return Path(path).is_file() and _container(path) == "netcdf"


def is_binary(path) -> bool:
    """True for a file that is neither text, XML nor a workbook (a zip such as x3p, a binary map, ...).

    UTF-16 text (with a byte-order mark, or without one: NULs in every other byte) is text.
    """
    return Path(path).is_file() and _container(path) not in (None, "text", "xml", "xlsx", "xls")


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
    """A profile or map through the front door: text exports, XML profiles and workbooks go to
    :func:`fricxr.io.read_profile`, instrument maps (x3p, .mi, sur, opd, ...) to :func:`fricxr.io.read_topography`
    (needs ``pip install "fricxr[topography]"``), each with the read options given (a unit per axis, ``nodata``,
    ``format`` ...); an option that does not describe the file found is refused by the reader.
    """
    from ..io import detect, read_profile, read_topography

    path = Path(path)
    det = detect.sniff(path, "profile", read_options.get("format")) if path.is_file() else None
    binary = det is not None and det.format in ("topography", "binary")
    reader = read_topography if binary else read_profile
    return call_reader(reader, path, flags=hints.TOPOGRAPHY_CLI_FLAGS if binary else None, **read_options)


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
