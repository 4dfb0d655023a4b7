"""Option types and groups of the ``fricxr`` command line (:mod:`fricxr.cli`).

:class:`Ranged` checks a number against the API's physical ranges at parse
time; the ``_add_*`` functions build the option groups several subcommands
share; :func:`_refuse` turns contradictory options into one clear error.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .errors import FricxrError


class Ranged:
    """argparse type: a number checked against :data:`fricxr.ranges.PHYSICAL_RANGES` ``[key]``.

    The same table and check as the API (:func:`fricxr.ranges.check_parameter`), at
    parse time: ``--tau0 -1`` is a usage error naming the flag, the range and the
    quantity, before any file is read.
    """

    def __init__(self, key: str, integer: bool = False, optional: bool = False):
        self.key, self.integer, self.optional = key, integer, optional
        self.__name__ = "integer" if integer else "number"     # argparse names the type in its messages

    def __call__(self, text):
        from .ranges import PHYSICAL_RANGES, _range_text, check_parameter

        if self.optional and text.strip().lower() == "none":   # an options field that may be None
            return None

        try:
            value = int(text) if self.integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if self.integer else 'a number'}") from None
        low, high, low_inc, high_inc, meaning = PHYSICAL_RANGES[self.key]
        try:
            check_parameter(self.key, value)
        except FricxrError:
            raise argparse.ArgumentTypeError(
                f"{text} is outside {_range_text(low, high, low_inc, high_inc)} ({meaning}); check the value and "
                "its unit") from None
        return value


def _path(text):
    """A path with ``~`` expanded."""
    if not text.strip():
        raise argparse.ArgumentTypeError("give a path")
    return Path(text).expanduser()


def _add_out(p, default):
    p.add_argument("--out", type=_path, default=Path(default), help=f"output folder (default: {default})")
    p.add_argument("--overwrite", action="store_true", help="replace existing outputs (default: stop with an error)")
    p.add_argument("--no-figures", dest="figures", action="store_false",
                   help="write the netCDF archives (and the summary) only, no PNG figures (faster; no matplotlib)")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help="show the traceback of an unexpected error")


def _csv_list(text):
    return [part.strip() for part in text.split(",") if part.strip()]


def _unit_map(text):
    """``"frequency=rad/s,modulus=MPa"`` -> ``{"frequency": "rad/s", "modulus": "MPa"}``."""
    out = {}
    for part in _csv_list(text):
        key, sep, unit = part.partition("=")
        if not sep or not key.strip() or not unit.strip():
            raise argparse.ArgumentTypeError(f"{part!r}: give QUANTITY=UNIT pairs, e.g. frequency=rad/s,modulus=MPa")
        out[key.strip()] = unit.strip()
    return out


def _nodata_value(text):
    """``--nodata``: 'auto', 'off' or fill values '-25400' / '-25400,1e38' (as for the keyword)."""
    t = text.strip().lower()
    if t in ("auto", "off", "none"):
        return t if t == "auto" else "off"
    try:
        values = [float(v) for v in t.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give fill values such as -25400 or -25400,1e38, or auto, "
                                         "or off") from None
    return values if len(values) > 1 else values[0]


def _sheet(text):
    return int(text) if text.strip().isdigit() else text


#: flags generated from the fields of :class:`fricxr.io.ReadOptions` (same names as the keywords)
_READ_OPTION_FLAGS = {
    "format": {"metavar": "FORMAT"},
    "y_unit": {"metavar": "UNIT"},
    "dx": {"metavar": "STEP", "help": "sampling step of a file of heights only, e.g. '0.5 um' (default: the "
                                      "file's, e.g. length/N)"},
    "nodata": {"type": _nodata_value, "metavar": "VALUES",
               "help": "fill values of undefined points in the file's height unit, e.g. -25400 (default auto: "
                       "runs of one identical extreme value and known instrument codes; off: none)"},
    "layout": {"metavar": "LAYOUT"},
    "sheet": {"type": _sheet, "metavar": "SHEET", "help": "sheet of an .xlsx/.xls workbook (name or index from 0; "
                                                         "default: the first with a table of numbers)"},
}


def _add_read_options(g, reader):
    """The flags of the :class:`fricxr.io.ReadOptions` fields ``reader`` takes (help and choices from the fields)."""
    import dataclasses

    from .io import detect
    from .io.options import APPLIES, LAYOUTS, ReadOptions

    kind = {"read_profile": "profile", "read_dma": "dma", "read_friction": "friction"}[reader]
    choices = {"format": detect.KIND_FORMATS[kind], "layout": LAYOUTS}
    for f in dataclasses.fields(ReadOptions):
        if f.name not in _READ_OPTION_FLAGS or f.name not in APPLIES[reader]:
            continue
        if f.name == "format" and len(choices["format"]) < 2:
            continue
        extra = dict(_READ_OPTION_FLAGS[f.name])
        extra.setdefault("help", f.metadata["help"] + (" (default: detected)" if f.name in ("format", "layout") else ""))
        if f.name in choices:
            extra["choices"] = choices[f.name]
            extra.pop("metavar", None)
        g.add_argument("--" + f.name.replace("_", "-"), dest=f.name, default=None, **extra)


#: the read options a command's file reader takes as flags (see :func:`_add_read_options`)
READ_OPTION_NAMES = tuple(_READ_OPTION_FLAGS)


def _add_reader_options(p, *, units=False, columns=None, log=False, velocity_unit=False, unit_map=False,
                        reader=None):
    """The reader options of ``fricxr.io``; each is passed on only when given.

    ``columns`` is the example of ``--columns`` for this command's files (None: no ``--columns``);
    ``reader`` (``'read_profile'``, ``'read_dma'``, ``'read_friction'``) adds the flags of the
    :class:`fricxr.io.ReadOptions` fields it takes (``--format``, ``--dx``, ``--nodata``, ``--y-unit``,
    ``--layout``, ``--sheet``).
    """
    g = p.add_argument_group("reading the input files (passed to the fricxr.io reader only when given)")
    if reader is not None:
        _add_read_options(g, reader)
    g.add_argument("--encoding", default=None, help="text encoding of the text files (default: detected)")
    if columns:
        g.add_argument("--columns", type=_csv_list, default=None, metavar="NAME,NAME",
                       help=f"column names in file order, for files without a usable header (e.g. {columns})")
    if units:
        g.add_argument("--x-unit", default=None, help="unit of the positions (e.g. mm, um; see README 'Units')")
        g.add_argument("--height-unit", default=None, help="unit of the heights (e.g. um, nm)")
    if unit_map:
        g.add_argument("--units", type=_unit_map, default=None, metavar="Q=UNIT,Q=UNIT",
                       help="units of columns the file states none for, e.g. frequency=rad/s,modulus=MPa")
    if velocity_unit:
        g.add_argument("--velocity-unit", default=None, help="unit of the velocities (e.g. mm/s)")
    if log:
        g.add_argument("--log-columns", type=_csv_list, default=None, metavar="NAME,NAME",
                       help="columns that hold log10 values (e.g. velocity)")


def _add_material_options(p):
    """``--material`` as netCDF or text master curve, and the options of a text one."""
    g = p.add_argument_group("a text master curve as --material (passed to fricxr.io.read_master_curve)")
    g.add_argument("--reference-temperature", type=Ranged("reference_temperature"), default=None, metavar="DEGC",
                   help="reference temperature of a text master curve [degC] when the file states none "
                        "(else: the file, then the --shifts table, then a shift table beside the file)")
    g.add_argument("--material-units", type=_unit_map, default=None, metavar="Q=UNIT,Q=UNIT",
                   help="units of its columns when the file states none, e.g. frequency=rad/s,modulus=MPa")
    g.add_argument("--material-columns", type=_csv_list, default=None, metavar="NAME,NAME",
                   help="its column names in file order, e.g. frequency,E',E''")
    g.add_argument("--deformation", choices=("shear", "tensile"), default=None,
                   help="shear (G) or tensile (E) moduli, when the column names do not say")


def _material_options(args):
    return {"reference_temperature": args.reference_temperature, "units": args.material_units,
            "columns": args.material_columns, "deformation": args.deformation,
            **_options(args, "encoding")}


def _add_conditions(p, *, pressure_default=None, pressure_required=False, pressure_help=None, temperature_help=None):
    p.add_argument("--pressure", type=Ranged("pressure"), default=pressure_default, required=pressure_required,
                   help=pressure_help or "nominal pressure sigma0 [Pa]"
                   + (f" (default {pressure_default:g})" if pressure_default else ""))
    p.add_argument("--temperature", type=Ranged("temperature"), default=None,
                   help=temperature_help or "test temperature [degC] (default: the material's reference temperature, "
                                            "with a warning)")
    p.add_argument("--shifts", type=_path, default=None,
                   help="shift table (netCDF from 'fricxr mastercurve' or a lab text file) taking the material to "
                        "--temperature (needs --temperature; default: the WLF law)")
    g = p.add_argument_group("reading the --shifts table (passed to fricxr.io.read_shift_table only when given)")
    g.add_argument("--shifts-reference-temperature", dest="shift_reference", type=Ranged("reference_temperature"),
                   metavar="DEGC", default=None, help="reference temperature of the shift table [degC] when the file does not state it")


_AT_NAMES = ("at", "log_at", "a_t", "log10_at", "log_a_t")
_VELOCITY_NAMES = ("velocity", "v", "log_velocity", "log10_v", "log_v")


def _log_columns(args, allowed):
    """``--log-columns`` split by file: {'velocity': bool, 'aT': bool}; a name no file of the command has is an error."""
    names = [c.lower() for c in (getattr(args, "log_columns", None) or [])]
    known = {"velocity": _VELOCITY_NAMES, "aT": _AT_NAMES}
    unknown = [n for n in names if not any(n in known[k] for k in allowed)]
    if unknown:
        raise FricxrError(f"--log-columns {','.join(unknown)}: not a column of this command's files; name "
                          + " or ".join({"velocity": "velocity (the friction file)", "aT": "aT (the --shifts table)"}[k]
                                        for k in allowed) + ".")
    return {k: any(n in known[k] for n in names) for k in allowed}


def _shift_options(args):
    out = _options(args, "encoding")
    if args.shift_reference is not None:
        out["reference_temperature"] = args.shift_reference
    if _log_columns(args, _LOG_FILES[args.command]).get("aT"):
        out["log"] = True
    return out


#: which files of each command can hold log10 columns
_LOG_FILES = {"simulate": ("aT",), "persson": ("aT",), "fit": ("velocity", "aT")}


def _add_velocities(p):
    p.add_argument("--vmin", type=Ranged("velocity"), default=1e-5, help="lowest velocity [m/s] (default 1e-5)")
    p.add_argument("--vmax", type=Ranged("velocity"), default=3e-2, help="highest velocity [m/s] (default 3e-2)")


def _refuse(args, *rules):
    """Contradictory or ineffective options: each rule is (condition, message); the first that holds is an error.

    ``message`` may be a function without arguments (for texts that format values only set when the rule holds).
    """
    for condition, message in rules:
        if condition:
            raise FricxrError(message() if callable(message) else message)


def _shift_rules(args, *, file_temperature=False):
    """``--shifts`` needs a test temperature (``file_temperature``: the input file may state it; checked later)."""
    return [
        (args.shifts is not None and args.temperature is None and not file_temperature,
         "--shifts takes the material to a test temperature: give --temperature too (without both, the material is "
         "used at its reference temperature)."),
        (args.shifts is None and args.shift_reference is not None,
         "--shifts-reference-temperature describes the --shifts table: give --shifts or leave it out."),
        (args.shifts is None and _log_columns(args, _LOG_FILES[args.command]).get("aT", False),
         "--log-columns aT describes the --shifts table: give --shifts or leave it out."),
    ]


def _options(args, *names):
    """``{name: value}`` of the given argparse attributes that were set."""
    return {n: getattr(args, n) for n in names if getattr(args, n, None) is not None}

