"""Many-group archives: fricxr's writer and reader against plain xarray's, in the same process.

Run from the checkout:

    PYTHONPATH=$PWD python benchmarks/bench_archive.py [--groups 200 400 1000]

Each archive holds N groups of one small Dataset (8 velocities, a coordinate with
units, a bool attribute).  xarray writes a DataTree with ``DataTree.to_netcdf`` and
reads it with ``open_datatree(...).load()``; fricxr writes the same groups with
``fricxr.io.to_netcdf`` (encoded, atomic) and reads them with
``fricxr.io.open_datatree`` (decoded, loaded, closed).  The ratios fricxr/xarray are
the figures of merit (goal: at most 2 on 1000 groups).
"""

from __future__ import annotations

import argparse
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

import fricxr.io as fio


def _dataset():
    return xr.Dataset({"mu": ("velocity", np.linspace(0.1, 1, 8), {"units": "1"})},
                      coords={"velocity": ("velocity", np.logspace(-3, 0, 8), {"units": "m/s"})},
                      attrs={"wet": 0})


def _timed(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def run(n: int, folder: Path) -> dict:
    ds = _dataset()
    groups = {f"g{i}": ds for i in range(n)}
    tree = xr.DataTree.from_dict(groups)
    px, pf = folder / f"xr{n}.nc", folder / f"fricxr{n}.nc"
    out = {"xarray write": _timed(lambda: tree.to_netcdf(px, engine="netcdf4")),
           "fricxr write": _timed(lambda: fio.to_netcdf(groups, pf)),
           "xarray open": _timed(lambda: xr.open_datatree(px, engine="netcdf4").load().close()),
           "fricxr open": _timed(lambda: fio.open_datatree(pf))}
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--groups", type=int, nargs="+", default=[200, 400, 1000])
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    print(f"{'groups':>7} {'xr write':>9} {'fx write':>9} {'ratio':>6} {'xr open':>8} {'fx open':>8} {'ratio':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.groups:
            t = run(n, Path(tmp))
            print(f"{n:7d} {t['xarray write']:9.2f} {t['fricxr write']:9.2f} "
                  f"{t['fricxr write'] / t['xarray write']:6.2f} {t['xarray open']:8.2f} {t['fricxr open']:8.2f} "
                  f"{t['fricxr open'] / t['xarray open']:6.2f}")


if __name__ == "__main__":
    main()
