"""Provenance attributes: what made a dataset, from which file, with which parameters.

Every stage stamps its outputs with :func:`add_provenance`: the fricxr version,
a line of the CF ``history`` attribute, the parameters of the step as JSON and,
for readers, the source file's name and SHA-256.  All values are netCDF-safe
strings.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os

import numpy as np
import xarray as xr

__all__ = ["add_provenance", "file_sha256"]


def file_sha256(path) -> str:
    """SHA-256 hex digest of a file."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _jsonable(value):
    if isinstance(value, (np.generic,)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (xr.DataArray, xr.Dataset)):
        return f"<{type(value).__name__} {getattr(value, 'name', '')}>"
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    return repr(value)


def add_provenance(obj, step: str, *, parameters: dict | None = None, source=None):
    """Return ``obj`` with provenance attrs (netCDF-safe strings) added.

    Sets ``fricxr_version``, appends a line to the CF ``history`` attr, and
    records ``source_file``/``source_sha256`` (when ``source`` is a path) and
    ``<step>_parameters`` (JSON) for the step.
    """
    from ._version import __version__

    out = obj.copy(deep=False)
    out.attrs = dict(obj.attrs)
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    out.attrs["fricxr_version"] = __version__
    line = f"{now} fricxr {__version__}: {step}"
    out.attrs["history"] = (out.attrs.get("history", "") + "\n" + line).strip()
    if parameters is not None:
        out.attrs[f"{step}_parameters"] = json.dumps(_jsonable(parameters), sort_keys=True)
    if source is not None:
        path = os.fspath(source)
        out.attrs["source_file"] = os.path.basename(path)
        if os.path.isfile(path):
            out.attrs["source_sha256"] = file_sha256(path)
    return out
