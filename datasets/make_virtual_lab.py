"""Regenerate the bundled SYNTHETIC virtual-laboratory files in datasets/virtual_lab/.

    python datasets/make_virtual_lab.py --overwrite

The generating code is fricxr.datasets.virtual_lab; see datasets/virtual_lab/SOURCE.md.
Seeds are fixed, so a run reproduces the committed files (up to the history/time attrs).
Without ``--overwrite`` existing files are kept and the run stops at the first one.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fricxr.datasets import virtual_lab
from fricxr.io import to_netcdf

OUT = Path(__file__).resolve().parent / "virtual_lab"
MAKERS = {"dma_sweeps": virtual_lab.make_dma_sweeps, "profiles": virtual_lab.make_profiles,
          "friction": virtual_lab.make_friction}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--overwrite", action="store_true", help="replace the existing files")
    parser.add_argument("--only", nargs="+", choices=sorted(MAKERS), help="regenerate only these files")
    args = parser.parse_args(argv)
    OUT.mkdir(exist_ok=True)
    for name in args.only or MAKERS:
        path = OUT / f"{name}.nc"
        to_netcdf(MAKERS[name](), path, overwrite=args.overwrite)
        print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")


if __name__ == "__main__":
    main()
