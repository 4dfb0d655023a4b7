"""File checks shared by the readers and the archive: readable paths, bytes, output paths, atomic writes.

Writes keep what they replace: a file replaced with ``overwrite=True`` keeps its
permission bits (and its owner and group where the user may set them); a symbolic
link at the output path counts as an existing file, dangling or looping ones
included, and ``overwrite=True`` replaces the link itself by a regular file (the
file the link pointed to is left untouched; the new file takes its permission
bits when it exists).  SIGINT and SIGTERM during a write remove the temporary file
(:mod:`._interrupts`).  The temporary name is shortened to fit the file system's
name limit.  ``~`` at the start of a path is the user's home folder.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from . import _interrupts

from ..errors import FricxrError, OutputExistsError, ReadError, WriteError


def _as_path(path, error, what):
    """``path`` (str, bytes or os.PathLike) as a Path; ``error`` naming ``what`` was expected otherwise."""
    if isinstance(path, (bytes, bytearray)):
        path = os.fsdecode(path)
    try:
        return Path(os.path.expanduser(os.fspath(path)))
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


def read_bytes(path: Path, limit: int | None = None) -> bytes:
    """``path.read_bytes()`` (at most ``limit`` bytes: a bounded prefix to sniff a format) with OS errors turned
    into a ReadError naming the file."""
    try:
        if limit is not None:
            with open(path, "rb") as handle:
                return handle.read(limit)
        return path.read_bytes()
    except PermissionError:
        raise ReadError(f"{path}: permission denied (the file is not readable by this user); "
                        "change its permissions or copy it somewhere readable.") from None
    except OSError as exc:
        raise ReadError(f"{path}: cannot be read ({exc.strerror or exc}).") from None


def _name_limit(p: Path) -> int:
    """Longest file name [bytes] of the file system holding ``p``'s folder (255 when it cannot be asked)."""
    try:
        return int(os.pathconf(p.absolute().parent if p.absolute().parent.exists() else ".", "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return 255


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
    limit = _name_limit(p)
    if len(os.fsencode(p.name)) > limit:
        raise WriteError(f"{str(p)[:80]}...: the file name is {len(os.fsencode(p.name))} bytes long; this file system "
                         f"takes at most {limit}: choose a shorter name.")
    try:
        is_dir = p.is_dir()
    except OSError as exc:
        raise WriteError(f"{str(p)[:80]}: cannot be used as an output path ({exc.strerror or exc}).") from None
    if is_dir:
        raise WriteError(f"{p}: is a directory; give a file name such as {str(p / 'data.nc')!r}.")
    folder = p.absolute().parent
    if not folder.is_dir():
        missing = _missing_folder(p) or folder
        raise WriteError(f"{p}: no such directory {str(missing)!r}; create it first "
                         f"(os.makedirs({str(folder)!r})) or choose another output path.")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise WriteError(f"{p}: permission denied: the folder {str(folder)!r} is not writable; "
                         "choose another output folder.")
    if os.path.lexists(p) and not overwrite:
        what = "a symbolic link" + ("" if p.exists() else " (dangling)") if p.is_symlink() else "the file"
        raise OutputExistsError(f"{p}: {what} already exists; pass overwrite=True to replace it "
                                "(CLI: --overwrite) or choose another name.")
    return p


def _temporary_prefix(p: Path) -> str:
    """``.<name>.`` shortened so that the temporary name (prefix, 8 random characters, ``.part``) fits."""
    try:
        limit = os.pathconf(p.absolute().parent, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        limit = 255
    room = max(limit - len(".") - len(".") - 8 - len(".part"), 1)
    name = p.name
    while len(os.fsencode(name)) > room:
        name = name[:-1]
    return f".{name}."


def _kept_status(p: Path):
    """The status to give the new file: that of the file (or the link's target) it replaces, else None."""
    try:
        st = os.stat(p)
    except OSError:  # nothing there, a dangling or looping link
        return None
    return st if stat.S_ISREG(st.st_mode) else None


def _apply_status(tmp, st):
    """Permission bits of ``st`` (or the umask default) on ``tmp``; its owner and group where allowed."""
    if st is None:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        return
    if hasattr(os, "chown"):
        mine = os.stat(tmp)
        if (mine.st_uid, mine.st_gid) != (st.st_uid, st.st_gid):
            for uid, gid in ((st.st_uid, st.st_gid), (-1, st.st_gid)):
                try:
                    os.chown(tmp, uid, gid)
                    break
                except OSError:  # not root and not a member of the group: keep ours
                    continue
    os.chmod(tmp, stat.S_IMODE(st.st_mode))  # after chown, which may clear set-id bits


def _move_into_place(tmp, p: Path, overwrite: bool):
    """Rename ``tmp`` to ``p``; without ``overwrite`` never replace a file that appeared meanwhile."""
    if overwrite:
        os.replace(tmp, p)  # replaces a symbolic link itself, not its target
        return
    try:
        os.link(tmp, p)  # fails if anything (a file, a link) has appeared at p
    except FileExistsError:
        raise OutputExistsError(f"{p}: the file appeared while writing; pass overwrite=True to replace it.") from None
    except OSError:  # no hard links on this file system: check, then rename
        if os.path.lexists(p):
            raise OutputExistsError(f"{p}: the file appeared while writing; pass overwrite=True to replace it.") \
                from None
        os.replace(tmp, p)
        return
    os.unlink(tmp)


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
    folder = p.absolute().parent
    tmp = None
    with _interrupts.deferred_interrupts():
        try:
            try:
                fd, tmp = tempfile.mkstemp(dir=folder, prefix=_temporary_prefix(p), suffix=".part")
            except OSError as exc:  # read-only file system, quota, ...
                raise WriteError(f"{p}: cannot create a file in {str(folder)!r} ({exc.strerror or exc}); "
                                 "choose another output folder.") from None
            os.close(fd)
            writer(Path(tmp))
            _apply_status(tmp, _kept_status(p) if overwrite else None)
            _move_into_place(tmp, p, overwrite)
        except BaseException as exc:
            if tmp is not None:
                try:
                    os.unlink(tmp)
                except OSError:
                    pass
            if isinstance(exc, FricxrError) or not isinstance(exc, Exception):
                raise
            raise WriteError(f"{p}: could not be written ({type(exc).__name__}: {exc}); "
                             + ("the existing file was left unchanged." if os.path.lexists(p)
                                else "no file was created.")) from exc
    return p
