"""Writing results without losing data: temp file in the same folder, then rename; no silent overwrite.

Every product of the demo and the CLI runners goes through :func:`write_netcdf`,
:func:`write_archive` (both :func:`fricxr.io.to_netcdf`), :func:`save_figure` or
:func:`write_text`.  Each writes to a temporary file beside the target and
renames it into place only when complete (:func:`fricxr.io._files.atomic_write`,
the one mechanism of every writer), so a failed write leaves an existing
file intact and no stub; an existing target is an
:class:`~fricxr.errors.OutputExistsError` unless ``overwrite=True``.
:func:`check_free` checks all outputs of a run before anything is computed.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import OutputExistsError, WriteError
from ..io._files import atomic_write

__all__ = ["OutputExistsError", "WriteError", "check_folder", "check_free", "write_netcdf", "write_archive",
           "save_figure", "write_text"]


def check_folder(folder) -> None:
    """Raise :class:`~fricxr.errors.WriteError` when ``folder`` cannot be created or written (nothing is created)."""
    folder = Path(folder)
    probe = folder
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        raise WriteError(f"output folder {str(folder)!r}: {str(probe)!r} is a file, not a folder; "
                         "choose another --out.")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise WriteError(f"output folder {str(folder)!r}: {str(probe)!r} is not writable; "
                         "choose another --out or fix its permissions.")


def check_free(paths, overwrite: bool) -> None:
    """Check that every output of ``paths`` can be written before a run starts.

    Raises :class:`~fricxr.errors.WriteError` when a folder cannot be created
    or written, and :class:`~fricxr.errors.OutputExistsError` naming the first
    path that exists (unless ``overwrite``): nothing is computed for outputs
    that cannot be written.
    """
    paths = [Path(os.path.expanduser(os.fspath(p))) for p in paths]
    for folder in {p.parent for p in paths}:
        check_folder(folder)
    if overwrite:
        return
    for path in paths:
        if os.path.lexists(path):  # a symbolic link, even dangling, counts as existing
            raise OutputExistsError(f"output {str(path)!r} exists; pass --overwrite (overwrite=True) to replace it, "
                                    "or choose another --out folder.")


def _prepared(path, overwrite: bool) -> Path:
    """``path`` checked (:func:`check_free`) with its folder created, ready for :func:`fricxr.io._files.atomic_write`."""
    path = Path(os.path.expanduser(os.fspath(path)))
    check_free([path], overwrite)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def write_netcdf(ds, path, *, overwrite: bool = False) -> Path:
    """One Dataset as a fricxr netCDF file (:func:`fricxr.io.to_netcdf`, atomic)."""
    from ..io import to_netcdf

    return to_netcdf(ds, _prepared(path, overwrite), overwrite=overwrite)


def write_archive(products: dict, path, *, overwrite: bool = False) -> Path:
    """Several Datasets in one netCDF file, one group per product (``"dma/shifts"``, ...), atomic.

    Opens as a tree of stage -> product with ``fricxr.open_datatree(path)`` or
    ``xarray.open_datatree(path)``; one product with
    ``fricxr.open_dataset(path, group="dma/shifts")``.
    """
    from ..io import to_netcdf

    return to_netcdf(dict(products), _prepared(path, overwrite), overwrite=overwrite)


def save_figure(fig, path, *, overwrite: bool = False, dpi: int = 110) -> Path:
    """A Figure as PNG (fixed layout, no tight bounding box), written safely; the Figure is closed."""
    import matplotlib.pyplot as plt

    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    # zlib level 1: a third of the encoding time of the default, files ~20 % larger
    extra = {"pil_kwargs": {"compress_level": 1}} if fmt == "png" else {}
    try:
        return atomic_write(_prepared(path, overwrite), lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt, **extra),
                            overwrite=overwrite)
    finally:
        plt.close(fig)


def write_text(text: str, path, *, overwrite: bool = False) -> Path:
    """A UTF-8 text file (the summary table), written safely."""
    return atomic_write(_prepared(path, overwrite), lambda tmp: tmp.write_text(text, encoding="utf-8"),
                        overwrite=overwrite)
