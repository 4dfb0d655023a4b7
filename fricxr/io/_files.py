"""File checks shared by the readers and the archive: readable paths, bytes, output paths, atomic writes."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import FricxrError, OutputExistsError, ReadError, WriteError


def _as_path(path, error, what):
    """``path`` (str, bytes or os.PathLike) as a Path; ``error`` naming ``what`` was expected otherwise."""
    if isinstance(path, (bytes, bytearray)):
        path = os.fsdecode(path)
    try:
        return Path(os.fspath(path))
    except TypeError:
        raise error(f"expected {what} (str or os.PathLike), got {type(path).__name__}.") from None


def check_path(path) -> Path:
    """Return ``path`` as a Path after checking that it is a readable, non-empty file.

    Raises
    ------
    ReadError
        For a missing file, a directory or an empty file (the message names the path).
    """
    p = _as_path(path, ReadError, "a file path")
    try:
        exists, is_dir = p.exists(), p.is_dir()
    except OSError as exc:  # e.g. a path through a folder without search permission
        raise ReadError(f"{p}: cannot be accessed ({exc.strerror or exc}); check the permissions of its folders.") from None
    if not exists:
        folder = _missing_folder(p)
        if folder is not None:
            raise ReadError(f"{p}: no such directory {str(folder)!r}; check the path "
                            f"(current directory is {os.getcwd()}).")
        raise ReadError(f"{p}: no such file; check the path (current directory is {os.getcwd()}).")
    if is_dir:
        raise ReadError(f"{p}: is a directory, not a file; pass the path of one data file inside it.")
    if p.stat().st_size == 0:
        raise ReadError(f"{p}: the file is empty (0 bytes); re-export the data from the instrument.")
    if not os.access(p, os.R_OK):
        raise ReadError(f"{p}: permission denied (the file is not readable by this user); "
                        "change its permissions or copy it somewhere readable.")
    return p


def _missing_folder(p: Path):
    """The first folder on the way to ``p`` that does not exist (None if all exist)."""
    parent = p.absolute().parent
    missing = None
    while not parent.exists():
        missing, parent = parent, parent.parent
        if parent == parent.parent:
            break
    return missing


def read_bytes(path: Path) -> bytes:
    """``path.read_bytes()`` with OS errors turned into a ReadError naming the file."""
    try:
        return path.read_bytes()
    except PermissionError:
        raise ReadError(f"{path}: permission denied (the file is not readable by this user); "
                        "change its permissions or copy it somewhere readable.") from None
    except OSError as exc:
        raise ReadError(f"{path}: cannot be read ({exc.strerror or exc}).") from None


def output_path(path, *, overwrite: bool = False) -> Path:
    """Check an output path before writing: its folder exists and is writable; no silent replacement.

    Raises
    ------
    WriteError
        Missing folder, a directory given as the file, an unwritable folder.
    OutputExistsError
        The file exists and ``overwrite`` is False.
    """
    p = _as_path(path, WriteError, "an output file path")
    if p.is_dir():
        raise WriteError(f"{p}: is a directory; give a file name such as {str(p / 'data.nc')!r}.")
    folder = p.absolute().parent
    if not folder.is_dir():
        missing = _missing_folder(p) or folder
        raise WriteError(f"{p}: no such directory {str(missing)!r}; create it first "
                         f"(os.makedirs({str(folder)!r})) or choose another output path.")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise WriteError(f"{p}: permission denied: the folder {str(folder)!r} is not writable; "
                         "choose another output folder.")
    if p.exists() and not overwrite:
        raise OutputExistsError(f"{p}: the file already exists; pass overwrite=True to replace it "
                                "(CLI: --overwrite) or choose another name.")
    return p


def atomic_write(path, writer, *, overwrite: bool = False) -> Path:
    """Write a file through a temporary file in the same folder, renamed into place when complete.

    ``writer(tmp_path)`` writes the whole file to ``tmp_path``.  If it fails, the
    temporary file is removed and an existing file at ``path`` is left untouched; the
    error is re-raised (a non-fricxr exception as :class:`~fricxr.errors.WriteError`).

    Returns
    -------
    pathlib.Path
        The written path.
    """
    import tempfile

    p = output_path(path, overwrite=overwrite)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.absolute().parent, prefix=f".{p.name}.", suffix=".part")
    except OSError as exc:  # read-only file system, quota, ...
        raise WriteError(f"{p}: cannot create a file in {str(p.absolute().parent)!r} ({exc.strerror or exc}); "
                         "choose another output folder.") from None
    os.close(fd)
    try:
        writer(Path(tmp))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        if p.exists() and not overwrite:  # created meanwhile by someone else
            raise OutputExistsError(f"{p}: the file appeared while writing; pass overwrite=True to replace it.")
        os.replace(tmp, p)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, FricxrError) or not isinstance(exc, Exception):
            raise
        raise WriteError(f"{p}: could not be written ({type(exc).__name__}: {exc}); "
                         + ("the existing file was left unchanged." if p.exists() else "no file was created.")) from exc
    return p
