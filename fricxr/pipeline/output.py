"""Writing results without losing data: temp file in the same folder, then rename; no silent overwrite.

Every product of the demo and the CLI runners goes through :func:`write_netcdf`,
:func:`write_archive` (both :func:`fricxr.io.to_netcdf`), :func:`save_figure` or
:func:`write_text`.  Each writes to a temporary file beside the target and
renames it into place only when complete, so a failed write leaves an existing
file intact and no stub; an existing target is an
:class:`~fricxr.errors.OutputExistsError` unless ``overwrite=True``.
:func:`check_free` checks all outputs of a run before anything is computed.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from ..errors import OutputExistsError, WriteError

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
    for folder in {Path(p).parent for p in paths}:
        check_folder(folder)
    if overwrite:
        return
    for path in paths:
        if Path(path).exists():
            raise OutputExistsError(f"output {str(path)!r} exists; pass --overwrite (overwrite=True) to replace it, "
                                    "or choose another --out folder.")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def _replacing(path, overwrite: bool):
    """Yield a temporary path beside ``path``; rename it onto ``path`` when the block succeeds."""
    path = Path(path)
    check_free([path], overwrite)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part" + path.suffix, dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())          # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_netcdf(ds, path, *, overwrite: bool = False) -> Path:
    """One Dataset as a fricxr netCDF file (:func:`fricxr.io.to_netcdf`, atomic)."""
    from ..io import to_netcdf

    check_free([path], overwrite)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    to_netcdf(ds, path, overwrite=overwrite)
    return Path(path)


def write_archive(products: dict, path, *, overwrite: bool = False) -> Path:
    """Several Datasets in one netCDF file, one group per product (``"dma/shifts"``, ...), atomic.

    Opens as a tree of stage -> product with ``fricxr.open_datatree(path)`` or
    ``xarray.open_datatree(path)``; one product with
    ``fricxr.open_dataset(path, group="dma/shifts")``.
    """
    from ..io import to_netcdf

    check_free([path], overwrite)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    to_netcdf(dict(products), path, overwrite=overwrite)
    return Path(path)


def save_figure(fig, path, *, overwrite: bool = False, dpi: int = 110) -> Path:
    """A Figure as PNG (fixed layout, no tight bounding box), written safely; the Figure is closed."""
    import matplotlib.pyplot as plt

    try:
        with _replacing(path, overwrite) as tmp:
            fmt = Path(path).suffix.lstrip(".").lower() or "png"
            # zlib level 1: a third of the encoding time of the default, files ~20 % larger
            extra = {"pil_kwargs": {"compress_level": 1}} if fmt == "png" else {}
            fig.savefig(tmp, dpi=dpi, format=fmt, **extra)
    finally:
        plt.close(fig)
    return Path(path)


def write_text(text: str, path, *, overwrite: bool = False) -> Path:
    """A UTF-8 text file (the summary table), written safely."""
    with _replacing(path, overwrite) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
