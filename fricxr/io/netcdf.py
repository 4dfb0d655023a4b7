"""The netCDF archive: exact round trips of every fricxr dataset kind, single or as a tree.

netCDF-4 cannot hold everything an xarray Dataset can: it has no bool attributes, no
None, no dict, tuple, nested-list, complex, datetime or float16 attributes, attribute
arrays are one-dimensional (a one-element array comes back as a scalar), strings end
at a NUL character, fixed-width numpy strings (``<U3``) come back as ``object`` and
Python scalars as numpy scalars; variable attributes such as ``_FillValue`` or
``scale_factor`` are taken by xarray as encoding instructions (a ``_FillValue = 1.0``
attribute would turn every 1.0 into NaN); there is no complex type.  :func:`to_netcdf`
encodes all of that (a complex variable as its real and imaginary parts along an extra
dimension ``fricxr_complex_part``) and
writes one global attribute ``fricxr_encoding`` (JSON) per group saying what was
encoded; :func:`open_dataset` and :func:`open_datatree` decode it, so that
``open_dataset(p).identical(ds)`` holds and attribute types are the original ones.
Decoding reads JSON and numbers only: nothing from a file is unpickled or evaluated.

Writes are atomic: the file is written under a temporary name in the same folder
and renamed into place only when complete, so a failed write leaves an existing
file untouched and no stub; an existing file is replaced only with
``overwrite=True``.

The encoding itself (tags, escapes, the JSON record) is in :mod:`._encode`; this module holds the
public writers and readers and the group handling.
"""

from __future__ import annotations

import os
import warnings

import xarray as xr

from ..errors import DataQualityWarning, FricxrTypeError, ReadError
from . import _files, _interrupts
from ._encode import ENCODING_ATTR, ENGINE, _check_stored_name, decode, encode  # noqa: F401  (ENCODING_ATTR re-exported)


# --------------------------------------------------------------------------
# trees
# --------------------------------------------------------------------------

def _groups(obj, prefix="", where="to_netcdf"):
    """Flatten a Dataset, DataTree or (nested) dict of them into [(group path, Dataset)]."""
    if isinstance(obj, xr.DataArray):
        raise FricxrTypeError(f"{where}: expected a Dataset, got a DataArray; convert with da.to_dataset(name=...) "
                              "first.")
    if isinstance(obj, xr.Dataset):
        return [(prefix or "/", obj)]
    if isinstance(obj, xr.DataTree):
        out = []
        for node in obj.subtree:
            rel = node.relative_to(obj)
            path = "/".join(p for p in (prefix.strip("/"), "" if rel == "." else rel) if p)
            ds = node.to_dataset(inherit=False)
            if ds.variables or ds.attrs or node is obj and not prefix:
                out.append(("/" + path, ds))
        return out
    if isinstance(obj, dict):
        out = []
        for key, val in obj.items():
            if key == "/" and not prefix and isinstance(val, xr.Dataset):  # the root group's own content
                out.insert(0, ("/", val))
                continue
            if not isinstance(key, str) or not key.strip("/") or "\x00" in key:
                raise FricxrTypeError(f"{where}: group name {key!r} must be a non-empty string ('/' for the root).")
            for part in key.strip("/").split("/"):
                _check_stored_name(part, where, f"group {key!r}:")
            out.extend(_groups(val, prefix.rstrip("/") + "/" + key.strip("/"), where))
        return out
    raise FricxrTypeError(f"{where}: expected an xarray Dataset, DataTree or a dict of stage -> Dataset/DataTree, "
                          f"got {type(obj).__name__}.")


def to_netcdf(obj, path, *, overwrite: bool = False, **kwargs):
    """Write a Dataset, a DataTree or a dict of stage -> Dataset/DataTree to a netCDF-4 file.

    :func:`open_dataset` (a single Dataset) and :func:`open_datatree` (a tree) give the
    content back identically: bool, None, dict/tuple/list, complex, datetime,
    float16 and numpy-scalar attributes, fixed-width strings, object arrays of strings
    and None, complex and float16 variables, and variable attributes that xarray would take as encoding
    (``_FillValue``, ``scale_factor`` ...) are encoded (record in the attribute
    ``fricxr_encoding`` of each group).  The file is written under a temporary name
    in the same folder and renamed into place only when complete.

    Parameters
    ----------
    obj : xarray.Dataset, xarray.DataTree or dict
        A dict maps group names (e.g. ``"dma"``) to Datasets or DataTrees (nested
        dicts give nested groups).
    path : str or path-like
    overwrite : bool
        Replace an existing file (default False: :class:`~fricxr.errors.OutputExistsError`).
    **kwargs
        Passed to :meth:`xarray.Dataset.to_netcdf` (not ``mode``, ``group``).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    OutputExistsError
        The file exists and ``overwrite`` is False.
    WriteError
        Missing or unwritable folder, or the write failed (nothing replaced, no stub).
    FricxrTypeError
        Content netCDF cannot hold (the message names the variable or attribute).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = pathlib.Path(tempfile.mkdtemp())
    >>> import xarray as xr, fricxr.io as fio
    >>> ds = xr.Dataset({"mu": ("velocity", [0.8, 1.1])}, attrs={"wet": False})
    >>> p = fio.to_netcdf(ds, tmp / "mu.nc")
    >>> fio.open_dataset(p).attrs["wet"]
    False
    >>> fio.to_netcdf(ds, p)
    Traceback (most recent call last):
    ...
    fricxr.errors.OutputExistsError: ...: the file already exists; pass overwrite=True to replace it ...
    >>> tree = fio.to_netcdf({"dma": ds, "friction": ds}, tmp / "all.nc")
    """
    for bad in ("mode", "group"):
        if bad in kwargs:
            raise FricxrTypeError(f"to_netcdf: {bad}= is not supported; pass a DataTree or a dict of groups instead.")
    kwargs.setdefault("engine", ENGINE)
    kwargs.setdefault("format", "NETCDF4")
    groups = _groups(obj)
    if not groups:
        raise FricxrTypeError("to_netcdf: nothing to write (an empty tree or dict).")
    encoded = [(g, encode(ds, where=f"to_netcdf: group {g!r}" if g != "/" else "to_netcdf")) for g, ds in groups]

    if kwargs["engine"] == ENGINE and set(kwargs) <= {"engine", "format", "encoding", "unlimited_dims"}:
        def writer(tmp):
            _write_groups(tmp, encoded, kwargs)
    else:  # other engines or options: xarray's own writer, one group after the other
        def writer(tmp):
            for i, (group, ds) in enumerate(encoded):
                ds.to_netcdf(tmp, mode="w" if i == 0 else "a", group=None if group == "/" else group, **kwargs)

    return _files.atomic_write(path, writer, overwrite=overwrite)


def _library_lock():
    """xarray's lock around the netCDF/HDF5 libraries (they are not thread-safe), made interrupt-safe."""
    try:
        from xarray.backends.netCDF4_ import NETCDF4_PYTHON_LOCK as base
    except ImportError:  # a later xarray: serialise fricxr's own writes at least
        base = None
    return _interrupts.CriticalLock(base)


def _write_groups(tmp, encoded, kwargs):
    """Every group through one open file (reopening it per group cost time growing with the groups).

    The store holds a :class:`~fricxr.io._interrupts.CriticalLock` instead of xarray's lock
    chain, so that SIGINT/SIGTERM never leave the library lock held (see :mod:`._interrupts`).
    """
    from xarray.backends import NetCDF4DataStore
    from xarray.backends.common import ArrayWriter

    store = NetCDF4DataStore.open(os.fspath(tmp), mode="w", format=kwargs.get("format", "NETCDF4"),
                                  lock=_library_lock())
    unlimited = set(kwargs.get("unlimited_dims") or ())
    try:
        for group, ds in encoded:
            target = store if group == "/" else store.get_child_store(group.strip("/"))
            arrays = ArrayWriter()
            ds.dump_to_store(target, writer=arrays, encoding=kwargs.get("encoding"),
                             unlimited_dims=unlimited & set(ds.dims))
            arrays.sync()
    finally:
        store.close()


def _archive(path):
    """The checked path of a netCDF archive: the front door (:func:`fricxr.io.detect.sniff`) says what else it is."""
    from . import detect

    p = _files.check_path(path)
    det = detect.sniff(p, "archive")
    if det.container not in ("netcdf", "binary"):      # binary: let netCDF's own reader say what is wrong
        raise ReadError(detect.not_netcdf(det))
    return p


def _open_error(p, exc, group=None):
    if group is not None:
        groups = list_groups(p)
        if groups is not None and group.strip("/") not in [g.strip("/") for g in groups]:
            return ReadError(f"{p}: has no group {group!r}; its groups are {groups or ['/ (root only)']}. "
                             "Pass one of them as group=, or open the whole file with fricxr.open_datatree.")
    size = p.stat().st_size
    if isinstance(exc, PermissionError):
        return ReadError(f"{p}: permission denied; change the file's permissions.")
    return ReadError(
        f"{p}: cannot be read as netCDF ({type(exc).__name__}: {exc}); the file ({size} bytes) is truncated, "
        "corrupt or not netCDF. Re-create it with fricxr.io.to_netcdf.")


def list_groups(path):
    """Paths of every group in a netCDF-4 file (``[]`` for a root-only file, None if unreadable).

    Examples
    --------
    >>> import fricxr
    >>> tree = xr.DataTree.from_dict({"surface": fricxr.datasets.load("busse2010_surfaces"),
    ...                               "material": fricxr.dma.synthetic_compound(300.0, 0.45)})
    >>> _ = fricxr.io.to_netcdf(tree, "study.nc")
    >>> list_groups("study.nc")
    ['/surface', '/material']
    """
    try:
        import netCDF4

        with netCDF4.Dataset(os.fspath(path)) as nc:
            out = []

            def walk(g, prefix):
                for name, sub in g.groups.items():
                    out.append(f"{prefix}/{name}")
                    walk(sub, f"{prefix}/{name}")
            walk(nc, "")
            return out
    except Exception:  # noqa: BLE001 - any failure means "cannot list"
        return None


def open_dataset(path, *, group: str | None = None, chunks=None, **kwargs) -> xr.Dataset:
    """Open a netCDF file written by fricxr (or plain xarray) and restore what encoding lost.

    Parameters
    ----------
    path : str or path-like
    group : str, optional
        A group of a grouped archive (e.g. ``"dma/shifts"``); see :func:`open_datatree`
        to open all of them at once.
    chunks : optional
        Passed to xarray (dask arrays, lazy).  Without it the data are loaded into
        memory and the file is closed, so that a corrupt file fails here.

    Raises
    ------
    ReadError
        Missing file or folder, unreadable, truncated or corrupt file, missing group
        (the message lists the groups).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = pathlib.Path(tempfile.mkdtemp())
    >>> import xarray as xr, fricxr.io as fio
    >>> ds = xr.Dataset({"height": ("x", [1.0, 2.0])}, attrs={"levelled": True, "meta": {1: "a"}})
    >>> p = fio.to_netcdf(ds, tmp / "h.nc")
    >>> back = fio.open_dataset(p)
    >>> back.identical(ds), back.attrs["meta"]
    (True, {1: 'a'})
    """
    p = _archive(path)
    kwargs.setdefault("engine", ENGINE)
    if group is not None:
        if not isinstance(group, str) or "\x00" in group:
            raise ReadError(f"{p}: group={group!r} is not a group path; pass a string such as 'dma/shifts' "
                            f"(the file's groups: {list_groups(p)}), or omit group= for the root.")
        kwargs["group"] = group
    try:
        if chunks is None:
            with xr.open_dataset(p, **kwargs) as src:
                ds = src.load()
        else:
            ds = xr.open_dataset(p, chunks=chunks, **kwargs)
    except (OSError, RuntimeError, ValueError, KeyError, IndexError, TypeError) as exc:
        raise _open_error(p, exc, group) from None
    if group is None and not ds.variables:
        groups = list_groups(p)
        if groups:
            warnings.warn(f"{p}: the root group is empty; the data are in the groups {groups[:8]}"
                          + (" ..." if len(groups) > 8 else "") + ". Open them all with fricxr.open_datatree(path) "
                          "or one with open_dataset(path, group=...).", DataQualityWarning, stacklevel=2)
    return decode(ds, where=f"{p}" + (f" (group {group!r})" if group else ""))


def open_datatree(path, **kwargs) -> xr.DataTree:
    """Open a grouped netCDF archive as an ``xarray.DataTree`` of stage -> product, decoded.

    Every group is decoded like :func:`open_dataset` (units, flags, provenance and
    attribute types intact); data are loaded and the file closed.

    Raises
    ------
    ReadError
        Missing, unreadable or corrupt file; groups that do not form a tree (e.g. a
        child whose dimension conflicts with its parent's coordinate).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = pathlib.Path(tempfile.mkdtemp())
    >>> import xarray as xr, fricxr.io as fio
    >>> dma = xr.Dataset({"log_aT": ("temperature", [1.0, 0.0])}, coords={"temperature": [0.0, 20.0]})
    >>> p = fio.to_netcdf({"dma": {"shifts": dma}}, tmp / "tree.nc")
    >>> tree = fio.open_datatree(p)
    >>> tree["dma/shifts"].to_dataset().identical(dma)
    True
    """
    p = _archive(path)
    kwargs.setdefault("engine", ENGINE)
    try:
        groups = xr.open_groups(p, **kwargs)
    except (OSError, RuntimeError, ValueError, KeyError, IndexError, TypeError) as exc:
        raise _open_error(p, exc) from None
    # every group is loaded before any is closed: the groups share one open file, and closing
    # it after each group made the next group reopen it (a cost that grows with the number of
    # groups: quadratic in total)
    try:
        loaded = {g: ds.load() for g, ds in groups.items()}
    except (OSError, RuntimeError, ValueError) as exc:
        raise _open_error(p, exc) from None
    finally:
        for ds in groups.values():
            ds.close()
    decoded = {g: decode(ds, where=f"{p} (group {g!r})") for g, ds in loaded.items()}
    try:
        return xr.DataTree.from_dict(decoded)
    except (ValueError, KeyError) as exc:
        raise ReadError(f"{p}: its groups do not form a consistent tree ({exc}); open them one by one with "
                        f"fricxr.open_dataset(path, group=...) (groups: {list(decoded)}).") from None


__all__ = ["to_netcdf", "open_dataset", "open_datatree", "list_groups", "encode", "decode", "ENCODING_ATTR"]
