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
read with ``call_reader`` / ``open_material`` / ``open_spectrum``, write with
``write_netcdf`` and ``figures.render``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import FricxrError


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors as one line ``fricxr: error: …`` (exit code 2)."""

    def error(self, message):
        self.exit(2, f"fricxr: error: {self.prog}: {message} (see '{self.prog} --help')\n")


def _add_out(p, default):
    p.add_argument("--out", type=Path, default=Path(default), help=f"output folder (default: {default})")
    p.add_argument("--overwrite", action="store_true", help="replace existing outputs (default: stop with an error)")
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


def _add_reader_options(p, *, units=False, columns=True, log=False, velocity_unit=False, unit_map=False):
    """The reader options of ``fricxr.io``; each is passed on only when given."""
    g = p.add_argument_group("reading the input files (passed to the fricxr.io reader only when given)")
    g.add_argument("--encoding", default=None, help="text encoding of the files (default: detected)")
    if columns:
        g.add_argument("--columns", type=_csv_list, default=None, metavar="NAME,NAME",
                       help="column names in file order, for files without a usable header (e.g. x,height)")
    if units:
        g.add_argument("--x-unit", default=None, help="unit of the positions (e.g. mm, um)")
        g.add_argument("--height-unit", default=None, help="unit of the heights (e.g. um, nm)")
    if unit_map:
        g.add_argument("--units", type=_unit_map, default=None, metavar="Q=UNIT,Q=UNIT",
                       help="units of columns the file states none for, e.g. frequency=rad/s,modulus=MPa")
    if velocity_unit:
        g.add_argument("--velocity-unit", default=None, help="unit of the velocities (e.g. mm/s)")
    if log:
        g.add_argument("--log-columns", type=_csv_list, default=None, metavar="NAME,NAME",
                       help="columns that hold log10 values (e.g. velocity)")


def _options(args, *names):
    """``{name: value}`` of the given argparse attributes that were set."""
    return {n: getattr(args, n) for n in names if getattr(args, n, None) is not None}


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
    p.add_argument("files", nargs="+", type=Path, help="DMA exports (TRIOS .txt, Eplexor .xls/.csv, long CSV)")
    p.add_argument("--reference-temperature", "-T", type=float, default=None,
                   help="reference temperature [degC] (default: the isotherm nearest 20 degC)")
    p.add_argument("--vertical", action="store_true", help="also fit vertical shifts (filled rubber)")
    _add_reader_options(p, unit_map=True)
    _add_out(p, "fricxr-mastercurve")

    def run(args):
        from . import pipeline

        pipeline.run_mastercurve(args.files, args.out, reference_temperature=args.reference_temperature,
                                 vertical=args.vertical, overwrite=args.overwrite,
                                 **_options(args, "encoding", "columns", "units"))

    p.set_defaults(func=run)


def _add_roughness(sub):
    p = sub.add_parser("roughness", help="profile files -> HDC, PSD, bifractal descriptors, summit parameter s")
    p.add_argument("files", nargs="+", type=Path, help="profiles (CAPTIF .dat, Dektak .csv, plain x z text)")
    _add_reader_options(p, units=True)
    p.add_argument("--resample", action="store_const", const=True, default=None,
                   help="interpolate a non-uniform x grid (e.g. a stylus scan) onto a uniform one")
    _add_out(p, "fricxr-roughness")

    def run(args):
        from . import pipeline

        pipeline.run_roughness(args.files, args.out, overwrite=args.overwrite,
                               **_options(args, "x_unit", "height_unit", "encoding", "columns", "resample"))

    p.set_defaults(func=run)


def _add_simulate(sub):
    p = sub.add_parser("simulate", help="master curve + descriptors -> friction mu(v) (DIK model)")
    p.add_argument("--material", type=Path, required=True,
                   help="netCDF master curve or Prony representation (from 'fricxr mastercurve')")
    p.add_argument("--surface", type=Path, required=True, help="netCDF surface descriptors (from 'fricxr roughness')")
    p.add_argument("--pressure", type=float, default=12.3e3, help="nominal pressure [Pa] (default 12.3e3)")
    p.add_argument("--temperature", type=float, default=None,
                   help="test temperature [degC] (default: the material's reference temperature, with a warning)")
    p.add_argument("--shifts", type=Path, default=None,
                   help="shift table (netCDF from 'fricxr mastercurve' or a lab file) taking the material to --temperature")
    p.add_argument("--vmin", type=float, default=1e-5, help="lowest velocity [m/s]")
    p.add_argument("--vmax", type=float, default=3e-2, help="highest velocity [m/s]")
    p.add_argument("--b", type=float, default=10.0, help="excitation-depth factor b")
    p.add_argument("--tau0", type=float, default=0.0, help="tau0 [Pa] (0: wet, hysteresis only)")
    p.add_argument("--vc", type=float, default=1e-3, help="critical velocity [m/s]")
    p.add_argument("--modulus-ratio", type=float, default=None, help="E_inf/E_0 (default: from the material)")
    p.add_argument("--n", type=float, default=None, help="adhesion exponent n (default: from the material)")
    g = p.add_argument_group("reading the --shifts file (passed to fricxr.io.read_shift_table only when given)")
    g.add_argument("--encoding", default=None, help="text encoding (default: detected)")
    g.add_argument("--shifts-reference-temperature", dest="shift_reference", type=float, default=None,
                   help="reference temperature of the shift table [degC] when the file does not state it")
    g.add_argument("--log-columns", type=_csv_list, default=None, metavar="NAME",
                   help="'aT' when the table holds log10 aT under a plain header (default: detected)")
    _add_out(p, "fricxr-simulate")

    def run(args):
        from . import pipeline

        shift_options = _options(args, "encoding")
        if args.shift_reference is not None:
            shift_options["reference_temperature"] = args.shift_reference
        if args.log_columns is not None and any(c.lower() in ("at", "log_at", "a_t", "log10_at")
                                                 for c in args.log_columns):
            shift_options["log"] = True      # naming other columns leaves the detection on
        pipeline.run_simulate(args.material, args.surface, args.out, pressure=args.pressure, vmin=args.vmin,
                              vmax=args.vmax, b=args.b, tau0=args.tau0, vc=args.vc,
                              modulus_ratio=args.modulus_ratio, n=args.n, temperature=args.temperature,
                              shifts=args.shifts, shift_options=shift_options, overwrite=args.overwrite)

    p.set_defaults(func=run)


def _add_fit(sub):
    p = sub.add_parser("fit", help="measured wet/dry friction -> b, tau0, v_c with uncertainties")
    p.add_argument("friction", type=Path, help="CSV of velocity, mu [, condition, filler, substrate]")
    p.add_argument("--material", type=Path, required=True, help="netCDF master curve or Prony representation")
    p.add_argument("--surface", type=Path, required=True, help="netCDF surface descriptors")
    p.add_argument("--pressure", type=float, default=None,
                   help="nominal pressure [Pa] (default: the file's preamble, else 12.3e3 with a warning)")
    p.add_argument("--temperature", type=float, default=None,
                   help="test temperature [degC] (default: the file's preamble, else the material's reference "
                        "temperature with a warning)")
    p.add_argument("--modulus-ratio", type=float, default=None, help="E_inf/E_0 (default: from the material)")
    p.add_argument("--n", type=float, default=None, help="adhesion exponent n (default: from the material)")
    p.add_argument("--b", type=float, default=None, help="fix b instead of fitting it (e.g. for dry-only data)")
    p.add_argument("--b-range", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help="bounds of b when it is fitted")
    p.add_argument("--condition", choices=("wet", "dry"), default=None,
                   help="condition of a file without a condition column")
    _add_reader_options(p, log=True, velocity_unit=True)
    _add_out(p, "fricxr-fit")

    def run(args):
        from . import pipeline

        read = _options(args, "encoding", "columns", "velocity_unit")
        if args.log_columns is not None and any(c.lower() in ("velocity", "v", "log_velocity", "log10_v")
                                                 for c in args.log_columns):
            read["log_velocity"] = True      # naming other columns leaves the velocity's detection on
        pipeline.run_fit(args.friction, args.material, args.surface, args.out, pressure=args.pressure,
                         temperature=args.temperature,
                         modulus_ratio=args.modulus_ratio, n=args.n, b=args.b, b_range=args.b_range,
                         condition=args.condition, overwrite=args.overwrite, **read)

    p.set_defaults(func=run)


def _add_persson(sub):
    p = sub.add_parser("persson", help="master curve + PSD or profile -> Persson's viscoelastic friction mu(v)")
    p.add_argument("material", type=Path, help="netCDF master curve or Prony representation (from 'fricxr mastercurve')")
    p.add_argument("spectrum", type=Path,
                   help="PSD (netCDF, or a two-column q, C(q) text file) or a profile file (its PSD is used)")
    p.add_argument("--pressure", type=float, required=True, help="nominal pressure [Pa]")
    p.add_argument("--temperature", type=float, default=None,
                   help="test temperature [degC] (default: the material's reference temperature, with a warning)")
    p.add_argument("--shifts", type=Path, default=None, help="shift table taking the material to --temperature")
    p.add_argument("--vmin", type=float, default=1e-5, help="lowest velocity [m/s]")
    p.add_argument("--vmax", type=float, default=3e-2, help="highest velocity [m/s]")
    p.add_argument("--q1", type=float, default=None, help="largest wavenumber [1/m] (default: the PSD's last)")
    p.add_argument("--psd-dimension", type=int, choices=(1, 2), default=None,
                   help="1: profile PSD [m^3], 2: areal PSD [m^4] (for text PSD files that do not say)")
    _add_reader_options(p, units=True)
    _add_out(p, "fricxr-persson")

    def run(args):
        from . import pipeline

        pipeline.run_persson(args.material, args.spectrum, args.out, pressure=args.pressure,
                             temperature=args.temperature, shifts=args.shifts, vmin=args.vmin, vmax=args.vmax,
                             q1=args.q1, overwrite=args.overwrite,
                             **_options(args, "psd_dimension", "x_unit", "height_unit", "encoding", "columns"))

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
    return f"fricxr: warning: {category.__name__}: {' '.join(str(message).split())}\n"


def main(argv=None) -> int:
    """Entry point of the ``fricxr`` command; returns the exit code."""
    import warnings

    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    shown = warnings.formatwarning
    if not getattr(args, "debug", False):
        warnings.formatwarning = _one_line_warning
    try:   # numba and lmfit are loaded only when the command's input needs them (no warm_up here)
        args.func(args)
    except FricxrError as exc:
        return _error(f"{args.command}: {exc}")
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
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
