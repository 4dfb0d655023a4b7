"""Readers on plain files and dask-chunked data: fricxr no longer patches xarray's dask check (issue 22).

Without the patch the first Dataset of a process imports ``dask.array`` (xarray's own check for dask
arrays, docs/API.md "Import and start-up costs"); dask arrays are recognised and computed as before.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import xarray as xr

ROOT = Path(__file__).parents[2]


def test_first_reader_call_reads_the_file_in_a_fresh_process():
    code = ("import sys, warnings; warnings.simplefilter('ignore'); import fricxr.io as fio; "
            "ds = fio.read_profile(sys.argv[1]); print(ds.sizes['x'], ds['height'].attrs['units'])")
    src = ROOT / "datasets" / "dektak" / "dektak-1.csv"
    out = subprocess.run([sys.executable, "-c", code, str(src)], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}, cwd=ROOT).stdout.split()
    assert int(out[0]) > 1000 and out[1] == "m"


def test_dask_arrays_still_recognised():
    import dask.array as da

    import fricxr.io  # noqa: F401
    from xarray.namedarray.pycompat import array_type, is_chunked_array

    arr = xr.DataArray(da.ones(10, chunks=5), dims="x")
    assert arr.chunks == ((5, 5),) and is_chunked_array(arr.data) and da.Array in array_type("dask")
    assert float(xr.apply_ufunc(np.sqrt, arr * 4, dask="parallelized").sum().compute()) == 20.0
