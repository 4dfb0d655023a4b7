"""The README's Python quick start runs as written (on the bundled real files)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

README = Path(__file__).resolve().parents[1] / "README.md"


def test_quick_start_example_runs(tmp_path, monkeypatch):
    from fricxr import datasets

    block = re.search(r"## Quick start in Python\s+```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S).group(1)
    code = (block.replace('"my_sweep.txt"', repr(str(datasets.path("ares_3m468mp"))))
                 .replace('"road.dat"', repr(str(datasets.path("captif_station0")))))
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        exec(compile(code, "README.md", "exec"), namespace)
    result = namespace["result"]
    assert result.mu_hys.dims == ("velocity",) and float(result.mu_hys.min()) > 0
    assert (tmp_path / "simulation.nc").is_file()
