"""Start-up: importing fricxr or a stage package loads neither numba nor lmfit; ``fricxr.warm_up()`` loads both.

Measured in one fresh interpreter shared by both checks (the ``fresh`` fixture; a fresh interpreter costs
about a second; ``python -m benchmarks`` has the timings): first the imports (numba, lmfit, dask.array not
loaded), then a small ``fricxr simulate`` (neither numba nor scipy.stats loaded by it either), then
``warm_up`` (loads them). numba's start-up (~0.3 s) and scipy.stats (~0.5 s, with lmfit) are what a small
``fricxr simulate`` used to wait for.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import fricxr

pytestmark = pytest.mark.xdist_group("cli_startup")

ROOT = Path(__file__).parents[2]


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """Printed lines of one fresh interpreter: imports, a small CLI simulate, warm_up (in this order)."""
    tmp = tmp_path_factory.mktemp("startup")
    material, surface = tmp / "prony.nc", tmp / "descriptors.nc"
    fricxr.io.to_netcdf(fricxr.dma.synthetic_compound(300.0, 0.45, deformation="shear"), material)
    fricxr.io.to_netcdf(fricxr.datasets.load("busse2010_surfaces").isel(substrate=0), surface)
    code = ("import sys, warnings; warnings.simplefilter('ignore'); "
            "import fricxr, fricxr.dma, fricxr.surface, fricxr.friction, fricxr.pipeline; "
            "names = ('numba', 'lmfit', 'dask.array'); before = [m in sys.modules for m in names]; "
            "print('imports', *map(int, before)); "
            "from fricxr.cli import main; "
            "rc = main(['simulate', '--material', sys.argv[1], '--surface', sys.argv[2], '--temperature', '20', "
            "'--out', sys.argv[3]]); "
            "print('simulate', rc, int('numba' in sys.modules), int('scipy.stats' in sys.modules), "
            "int('fricxr.friction' in sys.modules)); "
            "spent = fricxr.warm_up(); again = fricxr.warm_up(); "
            "print('warm_up', *map(int, [m in sys.modules for m in names]), int(min(spent.values()) > 0), "
            "int(max(again.values()) == 0))")
    lines = _run_lines(code, material, surface, tmp / "out")
    return {line.split()[0]: line.split()[1:] for line in lines if line.split()[:1] in (["imports"], ["simulate"],
                                                                                       ["warm_up"])}, tmp


def _run_lines(code, *args):
    out = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT)
    return out.stdout.splitlines()


def test_small_simulate_from_the_cli_loads_neither_numba_nor_scipy_stats(fresh):
    lines, tmp = fresh
    assert lines["simulate"] == ["0", "0", "0", "1"]
    assert (tmp / "out" / "simulation.nc").is_file()


def test_imports_load_neither_numba_nor_lmfit_and_warm_up_loads_both(fresh):
    lines, _ = fresh
    assert lines["imports"] == ["0", "0", "0"]
    assert lines["warm_up"] == ["1", "1", "1", "1", "1"]
