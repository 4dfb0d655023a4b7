"""The ``fricxr`` command line.

``fricxr demo`` runs the whole chain on the bundled data; the other
subcommands run one stage on the user's own files and write netCDF and PNG
output.  Every subcommand has ``--help``; bad files end with a one-line error
naming the file and the problem (exit code 2), never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import FricxrError


def _add_out(p, default):
    p.add_argument("--out", type=Path, default=Path(default), help=f"output folder (default: {default})")


def _parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="fricxr",
        description="Elastomer friction on rough surfaces: DMA master curves, roughness descriptors "
        "and the DIK (Klüppel) friction model.",
    )
    parser.add_argument("--version", action="version", version=f"fricxr {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("demo", help="run the whole chain on the bundled data",
                       description="Run the reference study end to end on the bundled synthetic virtual "
                       "laboratory (default) or the DMA and surface stages on the bundled real measurements (--real).")
    _add_out(p, "fricxr-demo")
    p.add_argument("--real", action="store_true", help="run the DMA and surface stages on the real external measurements")
    p.add_argument("--quiet", action="store_true", help="no progress output")

    p = sub.add_parser("mastercurve", help="DMA sweep files -> shift factors, WLF/Arrhenius, master curve, spectrum")
    p.add_argument("files", nargs="+", type=Path, help="DMA exports (TRIOS .txt, Eplexor .xls/.csv, long CSV)")
    p.add_argument("--reference-temperature", "-T", type=float, default=None, help="reference temperature [degC] (default: nearest isotherm to 20 degC)")
    p.add_argument("--vertical", action="store_true", help="also fit vertical shifts (filled rubber)")
    _add_out(p, "fricxr-mastercurve")

    p = sub.add_parser("roughness", help="profile files -> HDC, PSD, bifractal descriptors, summit parameter s")
    p.add_argument("files", nargs="+", type=Path, help="profiles (CAPTIF .dat, Dektak .csv, plain x z text)")
    _add_out(p, "fricxr-roughness")

    p = sub.add_parser("simulate", help="master curve + descriptors -> friction mu(v) (DIK model)")
    p.add_argument("--material", type=Path, required=True, help="netCDF master curve or Prony representation (from 'fricxr mastercurve')")
    p.add_argument("--surface", type=Path, required=True, help="netCDF surface descriptors (from 'fricxr roughness')")
    p.add_argument("--pressure", type=float, default=12.3e3, help="nominal pressure [Pa] (default 12.3e3)")
    p.add_argument("--vmin", type=float, default=1e-5, help="lowest velocity [m/s]")
    p.add_argument("--vmax", type=float, default=3e-2, help="highest velocity [m/s]")
    p.add_argument("--b", type=float, default=10.0, help="excitation-depth factor b")
    p.add_argument("--tau0", type=float, default=0.0, help="tau0 [Pa] (0: wet, hysteresis only)")
    p.add_argument("--vc", type=float, default=1e-3, help="critical velocity [m/s]")
    p.add_argument("--modulus-ratio", type=float, default=None, help="E_inf/E_0 (default: from the material)")
    p.add_argument("--n", type=float, default=None, help="adhesion exponent n (default: from the material)")
    _add_out(p, "fricxr-simulate")

    p = sub.add_parser("fit", help="measured wet/dry friction -> b, tau0, v_c with uncertainties")
    p.add_argument("friction", type=Path, help="CSV of velocity, mu [, condition, filler, substrate]")
    p.add_argument("--material", type=Path, required=True, help="netCDF master curve or Prony representation")
    p.add_argument("--surface", type=Path, required=True, help="netCDF surface descriptors")
    p.add_argument("--pressure", type=float, default=12.3e3, help="nominal pressure [Pa]")
    p.add_argument("--modulus-ratio", type=float, default=None, help="E_inf/E_0 (default: from the material)")
    p.add_argument("--n", type=float, default=None, help="adhesion exponent n (default: from the material)")
    _add_out(p, "fricxr-fit")

    sub.add_parser("datasets", help="list the bundled datasets")
    return parser


def main(argv=None) -> int:
    """Entry point of the ``fricxr`` command."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from . import pipeline

    try:
        if args.command == "demo":
            pipeline.run_demo(args.out, real=args.real, progress=not args.quiet)
        elif args.command == "mastercurve":
            pipeline.run_mastercurve(args.files, args.out, reference_temperature=args.reference_temperature, vertical=args.vertical)
        elif args.command == "roughness":
            pipeline.run_roughness(args.files, args.out)
        elif args.command == "simulate":
            pipeline.run_simulate(args.material, args.surface, args.out, pressure=args.pressure, vmin=args.vmin,
                                  vmax=args.vmax, b=args.b, tau0=args.tau0, vc=args.vc,
                                  modulus_ratio=args.modulus_ratio, n=args.n)
        elif args.command == "fit":
            pipeline.run_fit(args.friction, args.material, args.surface, args.out, pressure=args.pressure,
                             modulus_ratio=args.modulus_ratio, n=args.n)
        elif args.command == "datasets":
            from . import datasets

            for name in datasets.available():
                print(name)
    except FricxrError as exc:
        print(f"fricxr {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
