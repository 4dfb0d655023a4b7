"""The one mechanism behind every options object of fricxr (a leaf: it imports only :mod:`fricxr.errors`).

An options object is a frozen dataclass whose ``__post_init__`` validates its
fields (:class:`fricxr.friction.SimulateOptions`, ``PerssonOptions``,
``FitOptions``, :class:`fricxr.dma.ShiftOptions`).  Every entry point takes
``options=`` (an instance or a dict of fields) plus keyword overrides and
resolves them with :func:`resolve_options`; the command line reads the same
dicts from a JSON or TOML file (:func:`read_options_file`) and prints them back
(:func:`options_document`), so one rule validates options wherever they come
from: an unknown key is an error listing the known ones.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from .errors import FricxrError, ModelError, ReadError

__all__ = ["resolve_options", "options_document", "read_options_file", "dump_options"]


def resolve_options(cls, options=None, overrides=None, *, what: str, error=ModelError, renamed=None):
    """One ``cls`` instance from ``options=`` and keyword ``overrides`` (the one mechanism of every entry point).

    Parameters
    ----------
    cls : dataclass type
        The options class (e.g. :class:`fricxr.friction.SimulateOptions`).
    options : cls instance, dict or None
        The starting options (None: the defaults; a dict: field -> value, lists
        read from a file standing for tuples).  An instance of the type of one of
        ``cls``'s dataclass-valued fields (e.g. a ``SimulateOptions`` given to
        ``fit``) fills that field.
    overrides : dict, optional
        Keyword overrides: fields of ``cls`` or of its dataclass-valued fields.
    what : str
        The calling function, for messages.
    error : exception class
        Raised for an unknown key or an options value of the wrong type.
    renamed : dict, optional
        Old keyword -> new field name; an old keyword is an error naming the new one.

    Returns
    -------
    cls instance
        Validated (``__post_init__`` of every class involved runs again).

    Examples
    --------
    >>> import dataclasses
    >>> @dataclasses.dataclass(frozen=True)
    ... class Demo:
    ...     width: float = 1.0
    >>> resolve_options(Demo, {"width": 2.0}, what="demo").width
    2.0
    >>> resolve_options(Demo, None, {"widht": 3.0}, what="demo")
    Traceback (most recent call last):
    ...
    fricxr.errors.ModelError: demo: unknown keyword 'widht'; the options are width (Demo).
    """
    nested = {f.name: type(f.default) for f in dataclasses.fields(cls) if dataclasses.is_dataclass(f.default)}
    rule = _Rule(cls, nested, what, error, renamed or {})
    if options is None:
        base = cls()
    elif isinstance(options, cls):
        base = options
    elif isinstance(options, dict):
        base = rule.replace(cls(), dict(options), "options field")
    else:
        into = next((name for name, typ in nested.items() if isinstance(options, typ)), None)
        if into is None:
            kinds = " or ".join([cls.__name__] + [t.__name__ for t in nested.values()])
            raise error(f"{what}: options={type(options).__name__}: give a {kinds}, or a dict of its fields.")
        base = dataclasses.replace(cls(), **{into: options})
    return rule.replace(base, dict(overrides or {}), "keyword") if overrides else base


@dataclasses.dataclass
class _Rule:
    cls: type
    nested: dict
    what: str
    error: type
    renamed: dict

    def replace(self, base, changes, kind):
        own = {f.name for f in dataclasses.fields(self.cls)}
        inner = {name: {f.name for f in dataclasses.fields(typ)} for name, typ in self.nested.items()}
        unknown = [k for k in changes if k not in own and not any(k in fields for fields in inner.values())]
        if unknown:
            self.refuse(unknown, own, inner, kind)
        mine = {k: _frozen(v) for k, v in changes.items() if k in own}
        for name, fields in inner.items():
            sub = {k: _frozen(v) for k, v in changes.items() if k in fields and k not in own}
            start = mine.pop(name, getattr(base, name))
            if isinstance(start, dict):
                start = resolve_options(self.nested[name], start, None, what=self.what, error=self.error)
            mine[name] = dataclasses.replace(start, **sub) if sub else start
        return dataclasses.replace(base, **mine)

    def refuse(self, unknown, own, inner, kind):
        moved = [f"{k!r} is now {self.renamed[k]!r}" for k in unknown if k in self.renamed]
        valid = sorted(own - set(self.nested) | set().union(*inner.values())) if inner else sorted(own)
        names = ", ".join(repr(k) for k in unknown)
        owners = " and ".join([self.cls.__name__] + [t.__name__ for t in self.nested.values()])
        hint = f" ({'; '.join(moved)})" if moved else ""
        raise self.error(f"{self.what}: unknown {kind}{'s' if len(unknown) > 1 else ''} {names}{hint}; the options "
                         f"are {', '.join(valid)} ({owners}).")


def _frozen(value):
    """Lists (as JSON and TOML give sequences) as tuples, recursively; dicts keep their keys."""
    if isinstance(value, list):
        return tuple(_frozen(v) for v in value)
    if isinstance(value, dict):
        return {k: _frozen(v) for k, v in value.items()}
    return value


def options_document(options, files=None) -> dict:
    """The fields of an options object as plain JSON/TOML data (what :func:`read_options_file` reads back).

    Parameters
    ----------
    options : dataclass instance
        A resolved options object; nested options objects become tables.
    files : dict, optional
        Field -> the file path a data-valued field (a Dataset) was read from; such a
        field is written as its path, and one without a path as null.

    Returns
    -------
    dict
        field -> value, tuples as lists, infinities as the strings ``"inf"``/``"-inf"``.
    """
    files = files or {}
    out = {}
    for f in dataclasses.fields(options):
        value = getattr(options, f.name)
        if dataclasses.is_dataclass(value):
            out[f.name] = options_document(value, files)
        elif f.name in files:
            out[f.name] = None if files[f.name] is None else str(files[f.name])
        else:
            out[f.name] = _plain(value, f.name)
    return out


def _plain(value, name):
    if isinstance(value, (list, tuple)):
        return [_plain(v, name) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v, name) for k, v in value.items()}
    if isinstance(value, float) and value in (float("inf"), float("-inf")):
        return "inf" if value > 0 else "-inf"
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if callable(value):
        raise FricxrError(f"options field {name}: a callable ({getattr(value, '__name__', value)!r}) cannot be "
                          "written to an options file; give one of the named choices.")
    raise FricxrError(f"options field {name}: a {type(value).__name__} cannot be written to an options file; "
                      "give it as a file path.")


def dump_options(document: dict, fmt: str = "json") -> str:
    """An options document as JSON (``fmt='json'``) or TOML (``'toml'``; a None field is left out, so it reads back as its default)."""
    if fmt == "json":
        return json.dumps(document, indent=2, ensure_ascii=False)
    if fmt != "toml":
        raise FricxrError(f"options format {fmt!r}: use 'json' or 'toml'.")
    return _toml(document)


def _toml(document):
    """TOML text: one ``key = value`` line per field, nested tables inline (TOML has no null: None is left out)."""
    return "\n".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in document.items() if v is not None) + "\n"


def _toml_key(key):
    key = str(key)
    return key if key.replace("_", "").replace("-", "").isalnum() and key.isascii() else json.dumps(key)


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value) if value == value else "nan"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in value.items() if v is not None) + "}"
    raise FricxrError(f"options: {value!r} has no TOML form.")


def read_options_file(path) -> dict:
    """The options document of a JSON (``.json``) or TOML (``.toml``) file, as a dict (not yet validated).

    Infinities may be written as the strings ``"inf"``/``"-inf"`` (JSON has none); the
    options class validates the fields (:func:`resolve_options`).

    Raises
    ------
    ReadError
        For a missing file, a suffix other than .json/.toml, a syntax error, a top
        level that is not a table, or TOML on a Python without :mod:`tomllib` (< 3.11).
    """
    path = Path(path)
    if not path.is_file():
        raise ReadError(f"options file {str(path)!r} does not exist or is not a file.")
    suffix = path.suffix.lower()
    text = path.read_text(encoding="utf-8")
    if suffix == ".json":
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ReadError(f"options file {str(path)!r}: not valid JSON ({exc.msg}, line {exc.lineno}).") from None
    elif suffix == ".toml":
        try:
            import tomllib
        except ImportError:   # Python 3.10
            raise ReadError(f"options file {str(path)!r}: reading TOML needs Python >= 3.11 (tomllib); write the "
                            "options as JSON (--show-options prints them so).") from None
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ReadError(f"options file {str(path)!r}: not valid TOML ({exc}).") from None
    else:
        raise ReadError(f"options file {str(path)!r}: give a .json or .toml file.")
    if not isinstance(doc, dict):
        raise ReadError(f"options file {str(path)!r}: the top level must be a table of option fields, "
                        f"not a {type(doc).__name__}.")
    return _numbers(doc)


def _numbers(value):
    """The strings 'inf', '-inf' as floats (JSON's missing infinities), recursively."""
    if isinstance(value, dict):
        return {k: _numbers(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_numbers(v) for v in value]
    if value in ("inf", "-inf", "+inf"):
        return float(value)
    return value
