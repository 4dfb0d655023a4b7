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
name in :data:`COMMANDS`.  The work goes into a runner in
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

from ._cli_options import (_LOG_FILES, READ_OPTION_NAMES, Ranged, _add_conditions, _add_material_options, _add_out,  # noqa: F401
                           _add_reader_options, _add_velocities, _csv_list, _log_columns, _material_options, _options,
                           _path, _refuse, _shift_options, _shift_rules)
from .errors import FricxrError


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line ``fricxr: error: …`` (exit code 2)."""

    def error(self, message):
        self.exit(2, f"fricxr: error: {self.prog}: {message} (see '{self.prog} --help')\n")


# --------------------------------------------------------------------------
# subcommands
# --------------------------------------------------------------------------

def _add_demo(sub):
    p = sub.add_parser("demo", help="run the whole chain on the bundled data",
                       description="Run the reference study end to end on the bundled synthetic virtual "
                       "laboratory (default) or the DMA and surface stages on the bundled real measurements (--real).")
    _add_out(p, "fricxr-demo")
    p.add_argument("--real", action="store_true", help="run the DMA and surface stages on the real external measurements")
    p.add_argument("--quick", action="store_true", help="two compounds and one scan per substrate (a first look)")
    p.add_argument("--quiet", action="store_true", help="no progress output")

    def run(args):
        from . import pipeline

        pipeline.run_demo(args.out, real=args.real, progress=not args.quiet, quick=args.quick, overwrite=args.overwrite)

    p.set_defaults(func=run)


def _add_mastercurve(sub):
    p = sub.add_parser("mastercurve", help="DMA sweep files -> shift factors, WLF/Arrhenius, master curve, spectrum")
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
    _add_out(p, "fricxr-mastercurve")

    def run(args):
        from . import pipeline

        pipeline.run_mastercurve(args.files, args.out, reference_temperature=args.reference_temperature,
                                 vertical=args.vertical, overwrite=args.overwrite, combine=args.combine,
                                 **_options(args, "encoding", "columns", "units", *READ_OPTION_NAMES))

    p.set_defaults(func=run)


def _add_roughness(sub):
    p = sub.add_parser("roughness", help="profile or map files -> HDC, PSD, bifractal descriptors, summit parameter s")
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


def _draws(args):
    return {"draws": args.draws, "seed": 0 if args.seed is None else args.seed}


def _add_simulate(sub):
    p = sub.add_parser("simulate", help="master curve + descriptors -> friction mu(v) (DIK model)")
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
    p.add_argument("--modulus-ratio", type=Ranged("modulus_ratio"), default=None,
                   help="E_inf/E_0 (with --tau0; default: from the material)")
    p.add_argument("--n", type=Ranged("n"), default=None, help="adhesion exponent n (with --tau0; default: from the material)")
    p.add_argument("--resolution", type=Ranged("dx"), default=None,
                   help="profile resolution lambda_c [m] of the lambda_min flag (default 1e-6)")
    p.add_argument("--encoding", default=None, help="text encoding of the text files (default: detected)")
    p.add_argument("--log-columns", type=_csv_list, default=None, metavar="NAME",
                   help="'aT' when the --shifts table holds log10 aT under a plain header (default: detected)")
    _add_material_options(p)
    _add_draws(p)
    _add_out(p, "fricxr-simulate")

    def run(args):
        from . import pipeline

        adhesion = [flag for flag, v in (("--vc", args.vc), ("--modulus-ratio", args.modulus_ratio), ("--n", args.n))
                    if v is not None]
        _refuse(args, *_shift_rules(args),
                (args.tau0 is None and bool(adhesion),
                 lambda: f"{', '.join(adhesion)}: adhesion parameters, used only for dry friction; give --tau0 too (or leave "
                 "them out for wet friction)."),
                (not args.vmin < args.vmax, f"--vmin {args.vmin:g} and --vmax {args.vmax:g}: give --vmin < --vmax [m/s]."),
                _draw_rule(args))
        pipeline.run_simulate(args.material, args.surface, args.out, pressure=args.pressure, vmin=args.vmin,
                              vmax=args.vmax, b=args.b, tau0=args.tau0, vc=args.vc,
                              modulus_ratio=args.modulus_ratio, n=args.n, temperature=args.temperature,
                              shifts=args.shifts, shift_options=_shift_options(args),
                              material_options=_material_options(args), resolution=args.resolution,
                              overwrite=args.overwrite, **_draws(args))

    p.set_defaults(func=run)


def _add_fit(sub):
    p = sub.add_parser("fit", help="measured wet/dry friction -> b, tau0, v_c with uncertainties")
    p.add_argument("friction", type=_path, help="CSV of velocity, mu [, condition, filler, substrate]")
    p.add_argument("--material", type=_path, required=True,
                   help="master curve or Prony representation (netCDF, or a text master curve)")
    p.add_argument("--surface", type=_path, required=True, help="netCDF surface descriptors")
    _add_conditions(p, pressure_help="nominal pressure sigma0 [Pa] (default: the file's preamble, else 12.3e3 with a "
                                     "warning)",
                    temperature_help="test temperature [degC] (default: the file's preamble, else the material's "
                                     "reference temperature with a warning)")
    p.add_argument("--modulus-ratio", type=Ranged("modulus_ratio"), default=None,
                   help="E_inf/E_0 (default: from the material)")
    p.add_argument("--n", type=Ranged("n"), default=None, help="adhesion exponent n (default: from the material)")
    p.add_argument("--b", type=Ranged("b"), default=None, help="fix b instead of fitting it (e.g. for dry-only data)")
    p.add_argument("--b-range", type=Ranged("b"), nargs=2, default=None, metavar=("LO", "HI"),
                   help="bounds of b when it is fitted (not with --b)")
    p.add_argument("--condition", choices=("wet", "dry"), default=None,
                   help="condition of a file without a condition column")
    p.add_argument("--resolution", type=Ranged("dx"), default=None,
                   help="profile resolution lambda_c [m] of the lambda_min flag (default 1e-6)")
    _add_reader_options(p, log=True, velocity_unit=True, columns="velocity,mu", reader="read_friction")
    _add_material_options(p)
    _add_draws(p)
    _add_out(p, "fricxr-fit")

    def run(args):
        from . import pipeline

        b_range = args.b_range
        lo, hi = b_range or (0.0, 1.0)
        _refuse(args, *_shift_rules(args, file_temperature=True),
                (args.b is not None and b_range is not None,
                 lambda: f"--b {args.b:g} fixes b, --b-range bounds it when it is fitted: give one of them."),
                (not lo < hi, f"--b-range {lo:g} {hi:g}: give LO < HI."), _draw_rule(args))
        read = _options(args, "encoding", "columns", "velocity_unit", *READ_OPTION_NAMES)
        if _log_columns(args, _LOG_FILES["fit"])["velocity"]:
            read["log_velocity"] = True
        pipeline.run_fit(args.friction, args.material, args.surface, args.out, pressure=args.pressure,
                         temperature=args.temperature, modulus_ratio=args.modulus_ratio, n=args.n, b=args.b,
                         b_range=b_range, condition=args.condition, shifts=args.shifts,
                         shift_options=_shift_options(args), material_options=_material_options(args),
                         resolution=args.resolution, overwrite=args.overwrite, **_draws(args), **read)

    p.set_defaults(func=run)


def _add_persson(sub):
    p = sub.add_parser("persson", help="master curve + PSD or profile -> Persson's viscoelastic friction mu(v)")
    p.add_argument("material", type=_path,
                   help="master curve or Prony representation: netCDF from 'fricxr mastercurve', or a text master curve")
    p.add_argument("spectrum", type=_path,
                   help="PSD (netCDF, or a two-column q, C(q) text file), a profile file or an instrument map "
                        "(its PSD is used)")
    _add_conditions(p, pressure_required=True)
    _add_velocities(p)
    p.add_argument("--q1", type=Ranged("wavenumber"), default=None,
                   help="largest wavenumber [1/m] (default: the PSD's last)")
    p.add_argument("--gamma", type=Ranged("gamma"), default=None,
                   help="weight of the area correction S = gamma + (1 - gamma) P^2 (default: Persson's choice)")
    p.add_argument("--q1-slope", type=Ranged("rms_slope"), default=None,
                   help="choose q1 where the rms slope h'_rms(q1) reaches this value [1] (e.g. 1.0; not with --q1)")
    p.add_argument("--flash-temperature", action="store_true",
                   help="include the self-consistent flash temperature T(q, v) (THEORY.md 16.7)")
    p.add_argument("--strain-softening", type=_path, default=None,
                   help="strain-softening file: netCDF (storage_factor, loss_factor or storage_modulus, loss_modulus "
                        "over strain) or text columns strain [1], f = E'(strain)/E'(0), g = E''(strain)/E''(0)")
    p.add_argument("--material-representation", choices=("tabulated", "prony"), default=None,
                   help="a master curve as given (tabulated, default) or refitted as a Prony series")
    p.add_argument("--psd-dimension", type=int, choices=(1, 2), default=None,
                   help="1: profile PSD [m^3], 2: areal PSD [m^4] (for text PSD files that do not say)")
    p.add_argument("--log-columns", type=_csv_list, default=None, metavar="NAME",
                   help="'aT' when the --shifts table holds log10 aT under a plain header (default: detected)")
    _add_reader_options(p, units=True, columns="x,height", reader="read_profile")
    _add_material_options(p)
    _add_draws(p)
    _add_out(p, "fricxr-persson")

    def run(args):
        from . import pipeline

        _refuse(args, *_shift_rules(args),
                (not args.vmin < args.vmax, f"--vmin {args.vmin:g} and --vmax {args.vmax:g}: give --vmin < --vmax [m/s]."),
                (args.q1 is not None and args.q1_slope is not None,
                 "--q1 and --q1-slope both choose q1: give one of them."), _draw_rule(args))
        pipeline.run_persson(args.material, args.spectrum, args.out, pressure=args.pressure,
                             temperature=args.temperature, shifts=args.shifts, vmin=args.vmin, vmax=args.vmax,
                             q1=args.q1, gamma=args.gamma, overwrite=args.overwrite,
                             shift_options=_shift_options(args), material_options=_material_options(args),
                             q1_slope=args.q1_slope, flash_temperature=args.flash_temperature,
                             strain_softening=args.strain_softening,
                             material_representation=args.material_representation, **_draws(args),
                             **_options(args, "psd_dimension", "x_unit", "height_unit", "encoding", "columns",
                                        *READ_OPTION_NAMES))

    p.set_defaults(func=run)


def _add_datasets(sub):
    p = sub.add_parser("datasets", help="list the bundled datasets")

    def run(args):
        from . import datasets

        for name in datasets.available():
            print(name)

    p.set_defaults(func=run)


#: the subcommands, in the order ``--help`` lists them
COMMANDS = [_add_demo, _add_mastercurve, _add_roughness, _add_simulate, _add_fit, _add_persson, _add_datasets]


def _parser() -> argparse.ArgumentParser:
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
        add(sub)
    return parser


def _error(message) -> int:
    text = " ".join(str(message).split())   # one line
    print(f"fricxr: error: {text}", file=sys.stderr)
    return 2


def _one_line_warning(message, category, filename, lineno, line=None):
    from .pipeline.hints import as_flags

    text = as_flags(" ".join(str(message).split()), _FLAGS_SHOWN)
    return f"fricxr: warning: {category.__name__}: {text}\n"


#: the flags of the running subcommand (the hints of warnings and errors name only those)
_FLAGS_SHOWN: set = set()


def _flags_of(parser, command) -> set:
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    return {s for a in sub._actions for s in a.option_strings}


def main(argv=None) -> int:
    """Entry point of the ``fricxr`` command; returns the exit code."""
    import warnings

    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from .pipeline.hints import as_flags

    global _FLAGS_SHOWN
    _FLAGS_SHOWN = _flags_of(parser, args.command)
    shown = warnings.formatwarning
    if not getattr(args, "debug", False):
        warnings.formatwarning = _one_line_warning
    said = _ReadAs()
    detect_log = logging.getLogger("fricxr.io.detect")
    level = detect_log.level
    detect_log.addHandler(said)
    detect_log.setLevel(logging.INFO)
    try:   # numba and lmfit are loaded only when the command's input needs them (no warm_up here)
        args.func(args)
    except FricxrError as exc:
        return _error(f"{args.command}: {as_flags(str(exc), _FLAGS_SHOWN)}")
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
