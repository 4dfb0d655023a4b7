"""Hints in the user's own terms: Python keywords in error and warning messages rewritten as CLI flags.

The library's messages tell a Python user how to fix a problem in Python
(``pass x_unit='um'``, ``columns=['x', 'height']``,
``ds.expand_dims(condition=['wet'])``).  At the command line the same fix is a
flag (``--x-unit um``, ``--columns x,height``, ``--condition wet``).
:func:`as_flags` does that rewriting once, at the CLI boundary, from one
table (:data:`CLI_FLAGS`, keyword -> flag); it touches only keywords whose flag
the running subcommand has, and leaves calls such as
``fricxr.dma.rereference(shifts, reference_temperature=20)`` alone.  A
reader whose keywords mean another flag in one subcommand (the shift table's
``reference_temperature`` is ``--shifts-reference-temperature``) gets its own
table through :func:`fricxr.pipeline.runners.call_reader`.
"""

from __future__ import annotations

import re

__all__ = ["CLI_FLAGS", "MATERIAL_CLI_FLAGS", "SHIFT_TABLE_CLI_FLAGS", "TOPOGRAPHY_CLI_FLAGS", "as_flags", "reworded"]

#: API keyword -> CLI flag; ``{v}`` marks where the value goes when the flag is not simply followed by it,
#: a flag without ``{v}`` that stands for ``keyword=True`` takes no value
CLI_FLAGS = {
    "x_unit": "--x-unit", "height_unit": "--height-unit", "columns": "--columns", "units": "--units",
    "encoding": "--encoding", "resample": "--resample", "velocity_unit": "--velocity-unit",
    "log_velocity": "--log-columns velocity", "psd_dimension": "--psd-dimension",
    "reference_temperature": "--reference-temperature", "temperature": "--temperature", "pressure": "--pressure",
    "shifts": "--shifts", "b": "--b", "b_range": "--b-range", "tau0": "--tau0", "vc": "--vc",
    "modulus_ratio": "--modulus-ratio", "n": "--n", "q1": "--q1", "gamma": "--gamma", "resolution": "--resolution",
    "lag_min": "--lag-min", "lag_max": "--lag-max", "condition": "--condition", "overwrite": "--overwrite",
    "deformation": "--deformation", "y_unit": "--y-unit", "dx": "--dx", "nodata": "--nodata", "format": "--format",
    "layout": "--layout", "sheet": "--sheet", "wlf": "--wlf",
}
#: the text master curve of ``--material`` (simulate, fit, persson)
MATERIAL_CLI_FLAGS = {"units": "--material-units", "columns": "--material-columns",
                  "shifts": "--shifts {v} with --temperature <degC>"}
#: the ``--shifts`` table
SHIFT_TABLE_CLI_FLAGS = {"reference_temperature": "--shifts-reference-temperature", "log": "--log-columns aT"}
#: instrument files read by SurfaceTopography (one length unit for the file)
TOPOGRAPHY_CLI_FLAGS = {"unit": "--x-unit {v} --height-unit {v}"}

_VALUE = r"""'[^']*'|"[^"]*"|\[[^\]]*\]|\{[^}]*\}|\([^()]*\)|<[^<>]*>|True\b|False\b|None\b|\.\.\.|-?\d[\w.+-]*"""
_KEYWORD = re.compile(rf"(?<![\w.\-])([a-z][a-z0-9_]*)=({_VALUE})?")
#: calls that are a flag at the command line
_CALLS = [
    (re.compile(r"ds\.expand_dims\(condition=\[\s*['\"](\w+)['\"]\s*\]\)(?:\s*\(or '(\w+)'\))?"),
     lambda m: f"--condition {m.group(1)}" + (f" (or --condition {m.group(2)})" if m.group(2) else "")),
    # the friction table's velocity unit: `fricxr fit` has --velocity-unit, not --units
    (re.compile(r"units=\{\s*['\"]velocity['\"]\s*:\s*['\"]([^'\"]*)['\"]\s*\}"),
     lambda m: f"--velocity-unit {m.group(1)}"),
    (re.compile(r"(?:e\.g\.\s*)?ds\.interp\(x=np\.linspace\([^()]*\)\)"), lambda m: "e.g. with --resample"),
]
_CALL = re.compile(r"[A-Za-z_][\w.]*\((?:[^()]|\([^()]*\))*\)")


def _cli_value(text: str) -> str:
    """``'um'`` -> ``um``; ``['x', 'height']`` -> ``x,height``; ``{'f': 'rad/s'}`` -> ``f=rad/s``; ``(1, 10)`` -> ``1 10``."""
    t = text.strip()
    if t[:1] in "'\"":
        return t[1:-1]
    if t[:1] == "[":
        return ",".join(part.strip().strip("'\"") for part in t[1:-1].split(",") if part.strip())
    if t[:1] == "{":
        pairs = (item.split(":", 1) for item in t[1:-1].split(",") if ":" in item)
        return ",".join(f"{k.strip().strip(chr(39) + chr(34))}={v.strip().strip(chr(39) + chr(34))}" for k, v in pairs)
    if t[:1] == "(":
        return " ".join(part.strip() for part in t[1:-1].split(",") if part.strip())
    return t


def _flag_text(flag: str, value: str | None) -> str:
    if value == "None":          # shifts=None: leave the flag out
        return f"omit {flag.replace(' {v}', '')}"
    if value is None or value == "False":
        return flag.replace(" {v}", "")
    if value == "True":
        return flag.replace(" {v}", "")
    shown = _cli_value(value)
    return flag.replace("{v}", shown) if "{v}" in flag else f"{flag} {shown}"


def as_flags(message: str, available=None, extra: dict | None = None) -> str:
    """``message`` with its Python keyword hints written as the CLI flags of :data:`CLI_FLAGS` (and ``extra``).

    Parameters
    ----------
    message : str
        An error or warning text.
    available : collection of str, optional
        The flags of the running subcommand; keywords whose flag is not among
        them stay as they are (default: every flag of the tables).
    extra : dict, optional
        Keyword -> flag entries that take precedence (a reader's own meaning).

    Examples
    --------
    >>> as_flags("no unit; pass x_unit='um' and columns=['x', 'height'].")
    'no unit; pass --x-unit um and --columns x,height.'
    >>> as_flags("add one with ds.expand_dims(condition=['wet']) (or 'dry').")
    'add one with --condition wet (or --condition dry).'
    >>> as_flags("or use WLF (shifts=None).", available={"--shifts"})
    'or use WLF (omit --shifts).'
    >>> as_flags("use fricxr.dma.rereference(shifts, reference_temperature=20).")
    'use fricxr.dma.rereference(shifts, reference_temperature=20).'
    """
    table = {**CLI_FLAGS, **(extra or {})}
    for pattern, replace in _CALLS:
        if available is None or _has(replace(_Dummy()), available):
            message = pattern.sub(replace, message)
    protected: list[str] = []

    def protect(match):
        protected.append(match.group(0))
        return f"\x00{len(protected) - 1}\x00"

    text = _CALL.sub(protect, message)

    def keyword(match):
        name, value = match.group(1), match.group(2)
        flag = table.get(name)
        if flag is None or (available is not None and not _has(flag, available)):
            return match.group(0)
        return _flag_text(flag, value)

    text = _KEYWORD.sub(keyword, text)
    text = re.sub(r"(--[\w-]+) \(\1\)", r"\1", text)       # 'pass --overwrite (overwrite=True)'
    return re.sub("\x00(\\d+)\x00", lambda m: protected[int(m.group(1))], text)


class _Dummy:
    """A stand-in match object: lets :func:`as_flags` ask which flag a call rewrite produces."""

    def group(self, i):
        return "x"


def _has(flag_text: str, available) -> bool:
    return all(word in available for word in flag_text.split() if word.startswith("--"))


def reworded(exc, available=None, extra=None):
    """A copy of the FricxrError ``exc`` whose message is :func:`as_flags` of its own (same class)."""
    text = str(exc)
    new = as_flags(text, available, extra)
    if new == text:
        return exc
    try:
        out = type(exc)(new)
    except Exception:  # noqa: BLE001 - a class that takes other arguments keeps its message
        return exc
    out.__cause__ = exc.__cause__
    return out
