"""The ``fricxr`` command line.

``fricxr demo`` runs the whole chain on the bundled data; the other
subcommands run one stage on the user's own files and write netCDF and PNG
output.  Every subcommand has ``--help``.  Existing outputs are never
replaced unless ``--overwrite`` is given.  Bad input (an unreadable or
missing file, a read-only or missing ``--out``, a wrong format) ends with
one line ``fricxr: error: …`` and exit code 2, never a traceback; an
unexpected failure shows its traceback only with ``--debug``.

Adding a subcommand: a function ``_add_<name>(sub)`` that builds its parser
(``_add_out`` gives ``--out``, ``--overwrite``, ``--debug``;
``_add_reader_options`` the reader options) and sets ``func``
(``p.set_defaults(func=run)``, called with the parsed arguments), plus its
name in :data:`COMMANDS` and its help line in :data:`_HELP`.  A command with an
options class calls ``add_options(p, "module:TheOptions")`` (:mod:`fricxr._cli_fields`): one
flag per field generated from the class, read from its source so that no theory is imported
to build the parser (never declare a field's flag by hand),
``--options FILE`` and ``--show-options``; ``run`` passes
``_resolved_options(args, openers)`` to the runner as given.  Only the invoked
subcommand's parser is built (start-up).  The work goes into a runner in
:mod:`fricxr.pipeline.runners` (check the outputs first with ``check_free``,
read with ``call_reader`` / ``open_material`` / ``open_spectrum`` of
:mod:`fricxr.pipeline.inputs`, which recognise files by content, write with
``write_netcdf`` and ``figures.render``).  Numeric options take a
:class:`Ranged` type (the API's physical ranges, checked at parse time);
options that contradict each other are refused in the subcommand's ``run``
(:func:`_refuse`); error and warning hints are rewritten as this command's
flags (:mod:`fricxr.pipeline.hints`).
"""

from __future__ import annotations

import argparse
import logging
import sys

from ._cli_fields import _given, _resolved_options, _show_options, add_options
from ._cli_options import (_LOG_FILES, READ_OPTION_NAMES, Ranged, _add_conditions, _add_material_options, _add_out,  # noqa: F401
                           _add_reader_options, _add_velocities, _csv_list, _log_columns, _material_options,
                           _options, _path, _refuse, _shift_options, _shift_rules)
from .errors import FricxrError


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line ``fricxr: error: …`` (exit code 2)."""

    def error(self, message):
        self.exit(2, f"fricxr: error: {self.prog}: {message} (see '{self.prog} --help')\n")


# --------------------------------------------------------------------------
# subcommands
# --------------------------------------------------------------------------

def _add_demo(sub):
    p = sub.add_parser("demo", help=_HELP["demo"],
                       description="Run the reference study end to end on the bundled synthetic virtual "
                       "laboratory (default) or the DMA and surface stages on the bundled real measurements (--real).")
    _add_out(p, "fricxr-demo")
    p.add_argument("--real", action="store_true", help="run the DMA and surface stages on the real external measurements")
    p.add_argument("--quick", action="store_true", help="two compounds and one scan per substrate (a first look)")
    p.add_argument("--quiet", action="store_true", help="no progress output")

    def run(args):
        from . import pipeline

        pipeline.run_demo(args.out, real=args.real, progress=not args.quiet, quick=args.quick, overwrite=args.overwrite,
                         figures=args.figures)

    p.set_defaults(func=run)


def _add_mastercurve(sub):
    p = sub.add_parser("mastercurve", help=_HELP["mastercurve"])
    p.add_argument("files", nargs="+", type=_path,
                   help="DMA exports (TRIOS .txt, Eplexor .xls/.csv or ASCII, long CSV); a study exported one file "
                        "per isotherm is given as all its files (e.g. T*.txt) and combined into one master curve")
    p.add_argument("--reference-temperature", "-T", type=Ranged("reference_temperature"), default=None,
                   help="reference temperature [degC] (default: the isotherm nearest 20 degC)")
    p.add_argument("--vertical", action="store_true", help="also fit vertical shifts (filled rubber)")
    p.add_argument("--combine", action=argparse.BooleanOptionalAction, default=None,
                   help="read all files as one study combined on temperature (--no-combine: one master curve per "
                        "file; default: combine when each file holds one isotherm)")
    _add_reader_options(p, unit_map=True, columns="temperature,frequency,E',E''", reader="read_dma")
    add_options(p, "fricxr.dma.shift_options:ShiftOptions", base={"refine": False},
                title="finding the shifts (fricxr.dma.ShiftOptions; --fixed takes a shift table file)")
    _add_out(p, "fricxr-mastercurve")

    def run(args):
        from . import pipeline

        from .pipeline.runners import open_shifts

        options = _resolved_options(args, {"fixed": open_shifts})
        pipeline.run_mastercurve(args.files, args.out, reference_temperature=args.reference_temperature,
                                 vertical=args.vertical, combine=args.combine, options=options,
                                 readers={"dma": _options(args, "encoding", "columns", "units", *READ_OPTION_NAMES)},
                                 overwrite=args.overwrite)

    p.set_defaults(func=run)


def _add_roughness(sub):
    p = sub.add_parser("roughness", help=_HELP["roughness"])
    p.add_argument("files", nargs="+", type=_path,
                   help="profiles (CAPTIF .dat, Dektak .csv, plain x z text) or instrument maps (x3p, sur, opd, ... "
                        "through SurfaceTopography: pip install 'fricxr[topography]')")
    _add_reader_options(p, units=True, columns="x,height", reader="read_profile")
    p.add_argument("--resample", action="store_const", const=True, default=None,
                   help="interpolate a non-uniform x grid (e.g. a stylus scan) onto a uniform one")
    g = p.add_argument_group("the bifractal fit (fricxr.surface.fit_bifractal)")
    g.add_argument("--lag-min", type=Ranged("lag"), default=None, help="smallest lag of the fit [m] (default: dx)")
    g.add_argument("--lag-max", type=Ranged("lag"), default=None,
                   help="largest lag of the fit [m] (default: the window fit_bifractal chooses from the HDC's slope, "
                        "recorded in the descriptors' lag_window attribute)")
    _add_out(p, "fricxr-roughness")

    def run(args):
        from . import pipeline

        lo, hi = args.lag_min or 0.0, args.lag_max or float("inf")
        _refuse(args, (not lo < hi, f"--lag-min {lo:g} and --lag-max {hi:g}: give --lag-min < --lag-max [m]."))
        pipeline.run_roughness(args.files, args.out, overwrite=args.overwrite,
                               **_options(args, "x_unit", "height_unit", "encoding", "columns", "resample",
                                          "lag_min", "lag_max", *READ_OPTION_NAMES))

    p.set_defaults(func=run)


def _at_least(low):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{value} is below {low}")
        return value
    return parse


def _add_draws(p):
    """``--draws N`` and ``--seed``: quantiles of mu from the inputs' uncertainties into the archive."""
    g = p.add_argument_group("uncertainty band (fricxr.uncertainty, THEORY.md 17)")
    g.add_argument("--draws", type=_at_least(2), default=None, metavar="N",
                   help="draw the stored uncertainties N times (master-curve level, descriptor and fit standard "
                        "errors) and write the quantiles of mu beside it (default: no band)")
    g.add_argument("--seed", type=_at_least(0), default=None, help="seed of the draws (default 0; with --draws)")


def _draw_rule(args):
    return (args.seed is not None and args.draws is None, "--seed seeds the draws of --draws N: give --draws too.")


def _band(args):
    """The runners' ``band=``: None, or ``{"draws": N, "seed": S}``."""
    return None if args.draws is None else {"draws": args.draws, "seed": 0 if args.seed is None else args.seed}


def _add_simulate(sub):
    p = sub.add_parser("simulate", help=_HELP["simulate"])
    p.add_argument("--material", type=_path, required=True,
                   help="master curve or Prony representation: netCDF from 'fricxr mastercurve', or a text master "
                        "curve (frequency, E', E'')")
    p.add_argument("--surface", type=_path, required=True, help="netCDF surface descriptors (from 'fricxr roughness')")
    _add_conditions(p, pressure_default=12.3e3)
    _add_velocities(p)
    p.add_argument("--b", type=Ranged("b"), default=10.0, help="excitation-depth factor b (default 10)")
    p.add_argument("--tau0", type=Ranged("tau0"), default=None,
                   help="interfacial shear strength tau0 [Pa] for dry friction (default: none, wet: hysteresis only)")
    p.add_argument("--vc", type=Ranged("vc"), default=None, help="critical velocity [m/s] (with --tau0; default 1e-3)")
    p.add_argument("--encoding", default=None, help="text encoding of the text files (default: detected)")
    p.add_argument("--log-columns", type=_csv_list, default=None, metavar="NAME",
                   help="'aT' when the --shifts table holds log10 aT under a plain header (default: detected)")
    _add_material_options(p)
    _add_draws(p)
    add_options(p, "fricxr.friction.dik.options:SimulateOptions", title="the DIK model's options (fricxr.friction.SimulateOptions)")
    _add_out(p, "fricxr-simulate")

    def run(args):
        from . import pipeline

        options = _resolved_options(args, _DATA_FILES)
        adhesion = [flag for flag, v in (("--vc", args.vc), ("--modulus-ratio", options.modulus_ratio),
                                         ("--n", options.n)) if v is not None]
        _refuse(args, *_shift_rules(args),
                (args.tau0 is None and bool(adhesion),
                 lambda: f"{', '.join(adhesion)}: adhesion parameters, used only for dry friction; give --tau0 too (or leave "
                 "them out for wet friction)."),
                (not args.vmin < args.vmax, f"--vmin {args.vmin:g} and --vmax {args.vmax:g}: give --vmin < --vmax [m/s]."),
                _draw_rule(args))
        parameters = {"b": args.b, **_options(args, "tau0", "vc")}
        pipeline.run_simulate(args.material, args.surface, args.out, conditions=_conditions(args),
                              parameters=parameters, options=options, readers=_readers(args), band=_band(args),
                              overwrite=args.overwrite)

    p.set_defaults(func=run)


def _add_fit(sub):
    p = sub.add_parser("fit", help=_HELP["fit"])
    p.add_argument("friction", type=_path, help="CSV of velocity, mu [, condition, filler, substrate]")
    p.add_argument("--material", type=_path, required=True,
                   help="master curve or Prony representation (netCDF, or a text master curve)")
    p.add_argument("--surface", type=_path, required=True, help="netCDF surface descriptors")
    _add_conditions(p, pressure_help="nominal pressure sigma0 [Pa] (default: the file's preamble, else 12.3e3 with a "
                                     "warning)",
                    temperature_help="test temperature [degC] (default: the file's preamble, else the material's "
                                     "reference temperature with a warning)")
    p.add_argument("--b", type=Ranged("b"), default=None, help="fix b instead of fitting it (e.g. for dry-only data)")
    _add_reader_options(p, log=True, velocity_unit=True, columns="velocity,mu", reader="read_friction")
    _add_material_options(p)
    _add_draws(p)
    add_options(p, "fricxr.friction.fitting.options:FitOptions", title="the fit's options (fricxr.friction.FitOptions, with the SimulateOptions of "
                                     "its model)")
    _add_out(p, "fricxr-fit")

    def run(args):
        from . import pipeline

        _refuse(args, *_shift_rules(args, file_temperature=True),
                (args.b is not None and _given(args, "b_range"),
                 lambda: f"--b {args.b:g} fixes b, --b-range bounds it when it is fitted: give one of them."),
                _draw_rule(args))
        read = _options(args, "encoding", "columns", "velocity_unit", *READ_OPTION_NAMES)
        if _log_columns(args, _LOG_FILES["fit"])["velocity"]:
            read["log_velocity"] = True
        pipeline.run_fit(args.friction, args.material, args.surface, args.out, conditions=_conditions(args),
                         parameters=_options(args, "b"), options=_resolved_options(args, _DATA_FILES),
                         readers={**_readers(args), "friction": read}, band=_band(args), overwrite=args.overwrite)

    p.set_defaults(func=run)


def _add_persson(sub):
    p = sub.add_parser("persson", help=_HELP["persson"])
    p.add_argument("material", type=_path,
                   help="master curve or Prony representation: netCDF from 'fricxr mastercurve', or a text master curve")
    p.add_argument("spectrum", type=_path,
                   help="PSD (netCDF, or a two-column q, C(q) text file), a profile file or an instrument map "
                        "(its PSD is used)")
    _add_conditions(p, pressure_required=True)
    _add_velocities(p)
    p.add_argument("--q1", type=Ranged("wavenumber"), default=None,
                   help="largest wavenumber [1/m] (default: the PSD's last)")
    p.add_argument("--psd-dimension", type=int, choices=(1, 2), default=None,
                   help="1: profile PSD [m^3], 2: areal PSD [m^4] (for text PSD files that do not say)")
    p.add_argument("--log-columns", type=_csv_list, default=None, metavar="NAME",
                   help="'aT' when the --shifts table holds log10 aT under a plain header (default: detected)")
    _add_reader_options(p, units=True, columns="x,height", reader="read_profile")
    _add_material_options(p)
    _add_draws(p)
    add_options(p, "fricxr.friction.persson.options:PerssonOptions", aliases={"q1_from_slope": ("--q1-slope",)},
                title="Persson's options (fricxr.friction.PerssonOptions; --strain-softening takes a file: netCDF "
                      "of storage_factor, loss_factor or storage_modulus, loss_modulus over strain, or text columns "
                      "strain, f = E'(strain)/E'(0), g = E''(strain)/E''(0))")
    _add_out(p, "fricxr-persson")

    def run(args):
        from . import pipeline

        from .pipeline.runners import open_softening

        options = _resolved_options(args, {"strain_softening": open_softening})
        _refuse(args, *_shift_rules(args),
                (not args.vmin < args.vmax, f"--vmin {args.vmin:g} and --vmax {args.vmax:g}: give --vmin < --vmax [m/s]."),
                (args.q1 is not None and options.q1_from_slope is not None,
                 "--q1 and --q1-from-slope both choose q1: give one of them."), _draw_rule(args))
        readers = {**_readers(args),
                   "spectrum": _options(args, "psd_dimension", "x_unit", "height_unit", "encoding", "columns",
                                        *READ_OPTION_NAMES)}
        pipeline.run_persson(args.material, args.spectrum, args.out, conditions=_conditions(args),
                             parameters=_options(args, "q1"), options=options, readers=readers, band=_band(args),
                             overwrite=args.overwrite)

    p.set_defaults(func=run)


def _open_heights(path):
    from .pipeline.runners import read_surface_file

    return read_surface_file(path)


def _open_psd(path):
    from .pipeline.runners import open_psd

    return open_psd(path)


#: the openers of the data-valued fields of SimulateOptions (a measured profile, a measured PSD)
_DATA_FILES = {"heights": _open_heights, "psd": _open_psd}


def _conditions(args) -> dict:
    """pressure [Pa], temperature [degC], the shift table file taking the material to it and the velocity grid
    [m/s] of the command (None where not given)."""
    out = {"pressure": args.pressure, "temperature": args.temperature, "shifts": args.shifts}
    if hasattr(args, "vmin"):
        import numpy as np

        out["velocity"] = np.logspace(np.log10(args.vmin), np.log10(args.vmax), 60)
    return out


def _readers(args) -> dict:
    """The reader options of the --material and --shifts files."""
    return {"material": _material_options(args), "shifts": _shift_options(args)}


def _add_datasets(sub):
    p = sub.add_parser("datasets", help=_HELP["datasets"])

    def run(args):
        from . import datasets

        for name in datasets.available():
            print(name)

    p.set_defaults(func=run)


#: the subcommands, in the order ``--help`` lists them
COMMANDS = [_add_demo, _add_mastercurve, _add_roughness, _add_simulate, _add_fit, _add_persson, _add_datasets]


def _parser(command=None, lenient=False) -> argparse.ArgumentParser:
    """The ``fricxr`` parser; with ``command`` only that subcommand gets its (generated) options, the others a stub.

    ``lenient``: no argument is required (``--show-options`` prints the options without the input files).
    """
    from . import __version__

    parser = _Parser(
        prog="fricxr",
        description="Elastomer friction on rough surfaces: DMA master curves, roughness descriptors "
        "and the DIK (Klüppel) friction model.",
    )
    parser.add_argument("--version", action="version", version=f"fricxr {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an unexpected error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for add in COMMANDS:
        name = add.__name__[len("_add_"):]
        if command is None or name == command:   # command None: all of them (tests walk the whole parser)
            add(sub)
        else:   # listed with its help line; its flags (and the options modules) are built only when it runs
            sub.add_parser(name, help=_HELP[name], add_help=False)
    if lenient:
        for action in sub.choices[command]._actions if command in sub.choices else ():
            action.required = False
            if not action.option_strings and action.nargs in (None, "+"):
                action.nargs, action.default = "*", None
    return parser


#: the one-line help of each subcommand (the listing of ``fricxr --help``)
_HELP = {
    "demo": "run the whole chain on the bundled data",
    "mastercurve": "DMA sweep files -> shift factors, WLF/Arrhenius, master curve, spectrum",
    "roughness": "profile or map files -> HDC, PSD, bifractal descriptors, summit parameter s",
    "simulate": "master curve + descriptors -> friction mu(v) (DIK model)",
    "fit": "measured wet/dry friction -> b, tau0, v_c with uncertainties",
    "persson": "master curve + PSD or profile -> Persson's viscoelastic friction mu(v)",
    "datasets": "list the bundled datasets",
}


def _command_of(argv) -> str | None:
    """The subcommand named in ``argv`` (the first word that is one), or None."""
    names = [add.__name__[len("_add_"):] for add in COMMANDS]
    return next((a for a in argv if a in names), None)


def _error(message) -> int:
    text = " ".join(str(message).split())   # one line
    print(f"fricxr: error: {text}", file=sys.stderr)
    return 2


def _one_line_warning(message, category, filename, lineno, line=None):
    from .pipeline.hints import as_flags

    text = as_flags(" ".join(str(message).split()), _FLAGS_SHOWN, _FIELD_FLAGS)
    return f"fricxr: warning: {category.__name__}: {text}\n"


#: the flags of the running subcommand (the hints of warnings and errors name only those)
_FLAGS_SHOWN: set = set()
#: options field -> its generated flag, for the running subcommand
_FIELD_FLAGS: dict = {}


def _flags_of(parser, command) -> set:
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    return {s for a in sub._actions for s in a.option_strings}


def main(argv=None) -> int:
    """Entry point of the ``fricxr`` command; returns the exit code."""
    import warnings

    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command_of(argv)
    parser = _parser(command or "", lenient="--show-options" in argv)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from .pipeline.hints import as_flags

    global _FLAGS_SHOWN, _FIELD_FLAGS
    _FLAGS_SHOWN = _flags_of(parser, args.command)
    _FIELD_FLAGS = {f.name: f.flag for f in getattr(args, "options_flags", ())}
    if getattr(args, "show_options", None):
        try:
            print(_show_options(args))
        except FricxrError as exc:
            return _error(f"{args.command}: {as_flags(str(exc), _FLAGS_SHOWN, _FIELD_FLAGS)}")
        return 0
    shown = warnings.formatwarning
    if not getattr(args, "debug", False):
        warnings.formatwarning = _one_line_warning
    said = _ReadAs()
    detect_log = logging.getLogger("fricxr.io.detect")
    level = detect_log.level
    detect_log.addHandler(said)
    detect_log.setLevel(logging.INFO)
    from .pipeline.figures import drawing

    try:   # numba and lmfit are loaded only when the command's input needs them (no warm_up here)
        with drawing(getattr(args, "figures", True)):      # --no-figures: archives only, no matplotlib
            args.func(args)
    except FricxrError as exc:
        return _error(f"{args.command}: {as_flags(str(exc), _FLAGS_SHOWN, _FIELD_FLAGS)}")
    except OSError as exc:
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
        return _error(f"{args.command}:{where} {exc.strerror or exc}; check the path and its permissions.")
    except KeyboardInterrupt:
        return _error("interrupted")
    except Exception as exc:  # noqa: BLE001 - last resort: one line unless --debug
        if args.debug:
            raise
        return _error(f"{args.command}: unexpected {type(exc).__name__}: {exc} (run with --debug for the traceback "
                      "and report it)")
    finally:
        warnings.formatwarning = shown
        detect_log.removeHandler(said)
        detect_log.setLevel(level)
    return 0


class _ReadAs(logging.Handler):
    """Prints what the front door decided for each input file, one line each on stdout (``fricxr: read FILE: ...``;
    stderr keeps the one-line errors and warnings)."""

    def emit(self, record):
        if record.levelno >= logging.INFO:
            print(f"fricxr: read {record.getMessage()}", file=sys.stdout)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
