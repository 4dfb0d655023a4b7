"""Command-line flags generated from the fields of an options dataclass, so that CLI and API cannot drift.

Each field of an options class (``SimulateOptions``, ``PerssonOptions``,
``FitOptions`` with its ``model``, ``ShiftOptions``) becomes one flag
``--field-name``: its type and help come from the class's numpydoc
``Attributes`` section (``name : type`` then the description), its default
from the dataclass.  The type line decides the parser:

* ``bool`` -> ``--name`` / ``--no-name``;
* ``{'a', 'b'}`` or ``'a', 'b' or callable`` -> a choice (``'mode' or float``: either);
* ``(float, float)`` -> two numbers (``none`` for an open side);
* ``list of ...`` -> one or more values (of the choices when the line lists them);
* ``int`` / ``float`` -> a number (``none`` for a field that may be None);
* ``xarray.Dataset`` -> a file path, opened by the command (a data-valued field);
* ``dict``, ``list`` or anything else -> a JSON value.

A flag is set only when given, so flags override an ``--options FILE`` field
by field, and the options class validates the result (:func:`fricxr._options.resolve_options`).
Nothing heavy is imported here: the options modules are plain dataclasses.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
from pathlib import Path

from ._cli_options import Ranged, _path

#: prefix of the argparse ``dest`` of a generated flag (keeps them apart from the command's own arguments)
DEST = "option:"


@dataclasses.dataclass(frozen=True)
class FieldFlag:
    """One generated flag: the field, its flag, the argparse keywords and whether it names a file."""

    name: str
    flag: str
    kwargs: dict
    is_file: bool = False


def field_docs(cls) -> dict:
    """``{field: (type text, help text)}`` from the numpydoc ``Attributes`` section of ``cls``."""
    import inspect

    doc = inspect.cleandoc(cls.__doc__ or "")
    section = re.search(r"^Attributes\n-+\n(.*?)(?:\n\n[A-Z][a-z]+\n-+\n|\Z)", doc, re.S | re.M)
    out = {}
    if section is None:
        return out
    entries = re.split(r"\n(?=\S)", "\n" + section.group(1))
    for entry in entries:
        head, _, body = entry.strip("\n").partition("\n")
        names, sep, types = head.strip().partition(" : ")
        if not sep:
            continue
        help_text = _plain_text(" ".join(body.split()))
        names = [n.strip() for n in names.split(",")]
        kinds = _split_types(types, len(names))
        for name, kind in zip(names, kinds):
            out[name] = (kind.strip(), help_text)
    return out


def _plain_text(text):
    """Docstring markup as plain text for ``--help``: ````x```` -> x, ``:data:`~a.B``` -> B."""
    text = re.sub(r"``([^`]*)``", r"\1", text)
    return re.sub(r":\w+:`~?([^`]*)`", lambda m: m.group(1).rsplit(".", 1)[-1], text)


def _split_types(types, count):
    """The type text of each of ``count`` names (``float, int, float`` -> three; one text shared otherwise)."""
    parts = [p.strip() for p in types.split(",")]
    if count > 1 and len(parts) == count and all(re.fullmatch(r"\w+", p) for p in parts):
        return parts
    return [types] * count


def field_flags(cls, *, skip=(), base=None) -> list[FieldFlag]:
    """The generated flags of every field of ``cls`` (nested options classes flattened, ``skip`` left out).

    ``base`` (an instance) supplies the defaults shown in the help (default: the class's own).
    """
    docs = field_docs(cls)
    base = cls() if base is None else base
    out = []
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        value = getattr(base, f.name)
        if dataclasses.is_dataclass(f.default):
            out += field_flags(type(f.default), skip=skip, base=value)
            continue
        kind, help_text = docs.get(f.name, ("", ""))
        out.append(_flag(f.name, kind, help_text, value))
    return out


# --------------------------------------------------------------------------
# the fields read from the options module's source (no import: parser build stays cheap)
# --------------------------------------------------------------------------

class _Unknown(Exception):
    """A default the source reader cannot evaluate: the class is imported instead."""


@dataclasses.dataclass(frozen=True)
class _Nested:
    target: str      #: "module:Class" of a dataclass-valued field


def source_fields(target) -> tuple:
    """``(docstring, [(field, default or _Nested)])`` of the dataclass ``"module:Class"``, read with :mod:`ast`.

    Importing an options class imports its package (``fricxr.friction`` loads both theories); reading the
    source costs a few milliseconds.  Defaults are literals, module constants (also imported ones),
    ``np.inf`` or another options class called without arguments; anything else raises :class:`_Unknown`.
    """
    import ast

    module, name = target.split(":")
    tree = _module_ast(module)
    cls = next((n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == name), None)
    if cls is None:
        raise _Unknown(target)
    fields = [(stmt.target.id, _value(stmt.value, module, tree)) for stmt in cls.body
              if isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name) and stmt.value is not None]
    return ast.get_docstring(cls), fields


def _module_ast(module):
    import ast

    parts = module.split(".")
    path = Path(__file__).parent.joinpath(*parts[1:])
    path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
    return ast.parse(path.read_text(encoding="utf-8"))


def _value(node, module, tree):
    import ast

    try:
        return ast.literal_eval(node)
    except (ValueError, SyntaxError, TypeError):
        pass
    if isinstance(node, ast.Tuple):
        return tuple(_value(e, module, tree) for e in node.elts)
    if isinstance(node, ast.BinOp) and type(node.op) in _ARITHMETIC:     # e.g. 0.05 * 0.05
        return _ARITHMETIC[type(node.op)](_value(node.left, module, tree), _value(node.right, module, tree))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return -_value(node.operand, module, tree)
    if isinstance(node, ast.Attribute) and node.attr == "inf" and isinstance(node.value, ast.Name):
        return float("inf")
    if isinstance(node, ast.Name):
        return _constant(node.id, module, tree)
    if isinstance(node, ast.Call) and (getattr(node.func, "attr", None) == "field"
                                       or getattr(node.func, "id", None) == "field"):
        default = next((k.value for k in node.keywords if k.arg == "default"), None)   # dataclasses.field(default=)
        if default is None:
            raise _Unknown("a field without default=")
        return _value(default, module, tree)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.args and not node.keywords:
        return _Nested(_origin(node.func.id, module, tree) + ":" + node.func.id)
    raise _Unknown(ast.dump(node))


def _arithmetic():
    import ast
    import operator

    return {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
            ast.Pow: operator.pow}


_ARITHMETIC = _arithmetic()


def _constant(name, module, tree):
    """The value of a module-level constant ``name`` of ``module`` (or of the module it imports it from)."""
    import ast

    for stmt in tree.body:
        if isinstance(stmt, ast.Assign) and any(isinstance(t, ast.Name) and t.id == name for t in stmt.targets):
            return _value(stmt.value, module, tree)
    origin = _origin(name, module, tree)
    return _constant(name, origin, _module_ast(origin))


def _origin(name, module, tree):
    """The absolute module ``name`` is imported from in ``module`` (``from .x import name``)."""
    import ast

    for stmt in tree.body:
        if isinstance(stmt, ast.ImportFrom) and any((a.asname or a.name) == name for a in stmt.names):
            base = module.split(".")[: len(module.split(".")) - stmt.level] if stmt.level else []
            return ".".join(base + ([stmt.module] if stmt.module else []))
    if any(isinstance(n, ast.ClassDef) and n.name == name for n in tree.body):
        return module
    raise _Unknown(f"{module}: {name}")


def source_flags(target, *, base=None) -> list[FieldFlag]:
    """:func:`field_flags` of ``"module:Class"`` from its source (``base``: a dict of the command's own defaults)."""
    doc, fields = source_fields(target)
    holder = type("_Doc", (), {"__doc__": doc})
    docs = field_docs(holder)
    out = []
    for name, default in fields:
        if isinstance(default, _Nested):
            out += source_flags(default.target, base=base)
            continue
        kind, help_text = docs.get(name, ("", ""))
        out.append(_flag(name, kind, help_text, (base or {}).get(name, default)))
    return out


def options_class(target):
    """The options class of ``"module:Class"`` (imported: for resolving, not for building the parser)."""
    import importlib

    module, name = target.split(":")
    return getattr(importlib.import_module(module), name)


def _flag(name, kind, help_text, default) -> FieldFlag:
    flag = "--" + name.replace("_", "-")
    shown = "none" if default is None else _shown(default)
    kw = {"dest": DEST + name, "default": argparse.SUPPRESS,
          "help": (help_text or name).replace("%", "%%") + f" (default: {shown})"}
    choices = re.findall(r"'([^']*)'", kind)
    lowered = kind.lower()
    if lowered == "bool":
        return FieldFlag(name, flag, {**kw, "action": argparse.BooleanOptionalAction})
    if "xarray" in lowered or "dataset" in lowered:
        return FieldFlag(name, flag, {**kw, "type": _file, "metavar": "FILE"}, is_file=True)
    if kind.startswith("("):
        key = name[:-len("_range")] if name.endswith("_range") else None
        pair = ("LO", "HI") if name.endswith(("_range", "bounds")) else ("NUMBER", "NUMBER")
        return FieldFlag(name, flag, {**kw, "type": _ranged(key, float, True) or _number_or_none, "nargs": 2,
                                      "metavar": pair})
    if "list of" in lowered:
        extra = {"type": _choice(choices, False)} if choices else {}
        return FieldFlag(name, flag, {**kw, "nargs": "+", "metavar": "NAME", **extra})
    if choices:
        number = "float" in lowered
        return FieldFlag(name, flag, {**kw, "type": _choice(choices, number), "metavar": "{" + ",".join(
            choices + (["NUMBER"] if number else [])) + "}"})
    if lowered.startswith("int"):
        kind_ = int
    elif lowered.startswith("float"):
        kind_ = float
    else:
        return FieldFlag(name, flag, {**kw, "type": _json, "metavar": "JSON"})
    optional = "none" in lowered
    return FieldFlag(name, flag, {**kw, "type": _ranged(name, kind_, optional) or _number(kind_, optional),
                                  "metavar": "N" if kind_ is int else "NUMBER"})


def _ranged(key, kind, optional):
    """A :class:`~fricxr._cli_options.Ranged` type when ``key`` is a quantity of the API's range table, else None.

    The same table the constructors check (``fricxr.ranges.PHYSICAL_RANGES``), applied at parse time.
    """
    from .ranges import PHYSICAL_RANGES

    if key is None or key not in PHYSICAL_RANGES:
        return None
    return Ranged(key, kind is int, optional=optional)


def _shown(value):
    if isinstance(value, tuple):
        return " ".join(map(str, value))
    return str(value)


def _file(text):
    if not text.strip():
        raise argparse.ArgumentTypeError("give a path")
    return Path(text).expanduser()


class _choice:
    """argparse type: one of ``choices`` (or, with ``number``, a number)."""

    def __init__(self, choices, number):
        self.choices, self.number = choices, number
        self.__name__ = "choice"

    def __call__(self, text):
        if text in self.choices:
            return text
        if self.number:
            try:
                return float(text)
            except ValueError:
                pass
        raise argparse.ArgumentTypeError(f"{text!r}: use {', '.join(self.choices)}"
                                         + (" or a number" if self.number else ""))


class _number:
    """argparse type: an int or float (``none`` gives None when ``optional``)."""

    def __init__(self, kind, optional):
        self.kind, self.optional = kind, optional
        self.__name__ = "integer" if kind is int else "number"

    def __call__(self, text):
        if self.optional and text.lower() == "none":
            return None
        try:
            return self.kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if self.kind is int else 'a number'}"
                                             + (" (or none)" if self.optional else "")) from None


def _number_or_none(text):
    if text.lower() == "none":
        return None
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number (or none for an open side)") from None


def _json(text):
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text       # a plain word stands for itself


def add_options(p, target, *, base=None, aliases=None, title=None) -> list[FieldFlag]:
    """Add ``--options FILE``, ``--show-options`` and one generated flag per field of an options class to ``p``.

    ``target`` is the class as ``"module:Class"``: its fields and docstring are read from the source
    (:func:`source_fields`), so building the parser imports no theory; the class is imported when the
    options are resolved.  ``base`` is a dict of the command's own starting values (default: the class's);
    ``aliases`` maps a field to further flag spellings (earlier names of a flag).
    """
    name = target.split(":")[1]
    p.add_argument("--options", type=_file, default=None, metavar="FILE",
                   help=f"a {name} as a JSON or TOML file (as --show-options prints it); flags given "
                        "beside it override its fields")
    p.add_argument("--show-options", nargs="?", const="json", choices=("json", "toml"), default=None,
                   metavar="json|toml",
                   help="print the resolved options (defaults, --options FILE, flags) in the form --options reads "
                        "and stop")
    g = p.add_argument_group(title or f"options ({name}; the same fields as the Python API)")
    try:
        flags = source_flags(target, base=base)
    except _Unknown:                      # a default the reader cannot evaluate: ask the class itself
        cls = options_class(target)
        flags = field_flags(cls, base=None if base is None else dataclasses.replace(cls(), **base))
    for f in flags:
        g.add_argument(f.flag, *(aliases or {}).get(f.name, ()), **f.kwargs)
    p.set_defaults(options_class=target, options_flags=flags, options_base=base)
    return flags


def given_fields(args) -> dict:
    """``{field: value}`` of the generated flags given on the command line (lists as tuples)."""
    return {k[len(DEST):]: (tuple(v) if isinstance(v, list) else v) for k, v in vars(args).items()
            if k.startswith(DEST)}


# --------------------------------------------------------------------------
# the options object of a command: defaults, then --options FILE, then the generated flags
# --------------------------------------------------------------------------

def _file_fields(args) -> set:
    return {f.name for f in getattr(args, "options_flags", ()) if f.is_file}


def _pop_files(doc, names, files):
    """``doc`` without its data-valued fields (file paths, collected into ``files``), nested tables too."""
    out = {}
    for key, value in doc.items():
        if key in names:
            files[key] = None if value is None else _path(str(value))
        elif isinstance(value, dict) and any(k in names for k in value):
            out[key] = _pop_files(value, names, files)
        else:
            out[key] = value
    return out


def _options_parts(args):
    """The validated options without their data-valued fields, and those fields' file paths."""
    from ._options import read_options_file, resolve_options

    cls, names, files = options_class(args.options_class), _file_fields(args), {}
    doc = _pop_files(read_options_file(args.options), names, files) if args.options else {}
    given = given_fields(args)
    files.update({k: given.pop(k) for k in names & set(given)})
    opts = resolve_options(cls, {**(getattr(args, "options_base", None) or {}), **doc}, None, what=args.command)
    return resolve_options(cls, opts, given, what=args.command), files


def _resolved_options(args, openers=None):
    """The command's options object: data-valued fields read from their files with ``openers[field](path)``."""
    from ._options import resolve_options

    opts, files = _options_parts(args)
    opened = {k: (openers or {})[k](path) for k, path in files.items() if path is not None}
    return resolve_options(options_class(args.options_class), opts, opened, what=args.command) if opened else opts


def _show_options(args) -> str:
    """The resolved options as the JSON or TOML text that ``--options`` reads back."""
    from ._options import dump_options, options_document

    opts, files = _options_parts(args)
    return dump_options(options_document(opts, files={k: files.get(k) for k in _file_fields(args)}),
                        args.show_options)


def _given(args, name) -> bool:
    """Whether the generated flag of field ``name`` was given on the command line."""
    return hasattr(args, DEST + name)
