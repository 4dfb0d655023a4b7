"""Regenerate the bundled SYNTHETIC virtual-laboratory files in datasets/virtual_lab/.

    python datasets/make_virtual_lab.py

The generating code is fricxr.datasets.virtual_lab; see datasets/virtual_lab/SOURCE.md.
Seeds are fixed, so a run reproduces the committed files (up to the history/time attrs).
"""

from __future__ import annotations

from pathlib import Path

from fricxr.datasets import virtual_lab
from fricxr.io import to_netcdf

OUT = Path(__file__).resolve().parent / "virtual_lab"


def main() -> None:
    OUT.mkdir(exist_ok=True)
    to_netcdf(virtual_lab.make_dma_sweeps(), OUT / "dma_sweeps.nc")
    to_netcdf(virtual_lab.make_profiles(), OUT / "profiles.nc")
    to_netcdf(virtual_lab.make_friction(), OUT / "friction.nc")
    for path in sorted(OUT.glob("*.nc")):
        print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")


if __name__ == "__main__":
    main()
