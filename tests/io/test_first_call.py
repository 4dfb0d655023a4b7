"""First-call speed: building the first Dataset does not import dask; dask arrays still work."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).parents[2]


def test_first_reader_call_imports_no_dask():
    code = ("import sys, warnings; warnings.simplefilter('ignore'); import fricxr.io as fio; "
            "ds = fio.read_profile(sys.argv[1]); "
            "print(int('dask' in sys.modules), int('dask.array' in sys.modules), ds.sizes['x'])")
    src = ROOT / "datasets" / "dektak" / "dektak-1.csv"
    out = subprocess.run([sys.executable, "-c", code, str(src)], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT).stdout.split()
    assert out[:2] == ["0", "0"] and int(out[2]) > 1000


def test_dask_arrays_still_recognised():
    import dask.array as da

    import fricxr.io  # noqa: F401  (installs the lazy entries)
    from xarray.namedarray.pycompat import array_type, is_chunked_array

    arr = xr.DataArray(da.ones(10, chunks=5), dims="x")
    assert arr.chunks == ((5, 5),) and is_chunked_array(arr.data) and da.Array in array_type("dask")
    assert float(xr.apply_ufunc(np.sqrt, arr * 4, dask="parallelized").sum().compute()) == 20.0
