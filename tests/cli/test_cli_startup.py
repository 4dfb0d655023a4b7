"""Start-up: importing fricxr or a stage package loads neither numba nor lmfit; ``fricxr.warm_up()`` loads both.

Measured in a fresh interpreter each (``benchmarks/bench_cli.py`` has the timings): numba's start-up
(~0.3 s) and scipy.stats (~0.5 s, with lmfit) are what a small ``fricxr simulate`` used to wait for.
"""

import os
import subprocess
import sys
from pathlib import Path

import fricxr

ROOT = Path(__file__).parents[2]


def _run(code, *args):
    out = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT)
    return out.stdout.split()


def test_small_simulate_from_the_cli_loads_neither_numba_nor_scipy_stats(tmp_path):
    material, surface = tmp_path / "prony.nc", tmp_path / "descriptors.nc"
    fricxr.io.to_netcdf(fricxr.dma.synthetic_compound(300.0, 0.45, deformation="shear"), material)
    fricxr.io.to_netcdf(fricxr.datasets.load("busse2010_surfaces").isel(substrate=0), surface)
    code = ("import sys, warnings; warnings.simplefilter('ignore'); from fricxr.cli import main; "
            "rc = main(['simulate', '--material', sys.argv[1], '--surface', sys.argv[2], '--temperature', '20', "
            "'--out', sys.argv[3]]); "
            "print(rc, int('numba' in sys.modules), int('scipy.stats' in sys.modules), "
            "int('fricxr.friction' in sys.modules))")
    assert _run(code, material, surface, tmp_path / "out")[-4:] == ["0", "0", "0", "1"]
    assert (tmp_path / "out" / "simulation.nc").is_file()


def test_imports_load_neither_numba_nor_lmfit_and_warm_up_loads_both():
    code = ("import sys, fricxr, fricxr.dma, fricxr.surface, fricxr.friction, fricxr.pipeline; "
            "names = ('numba', 'lmfit', 'dask.array'); before = [m in sys.modules for m in names]; "
            "spent = fricxr.warm_up(); again = fricxr.warm_up(); "
            "print(*map(int, before + [m in sys.modules for m in names]), int(min(spent.values()) > 0), "
            "int(max(again.values()) == 0))")
    assert _run(code) == ["0", "0", "0", "1", "1", "1", "1", "1"]
