"""The one timing rule of the benchmark scripts: the fastest of ``repeat`` calls [s].

The scripts run as ``python benchmarks/NAME.py`` (their folder is on ``sys.path``), so they
import this as ``from _timing import best_time``.
"""

from __future__ import annotations

import time


def best_time(fn, repeat: int = 3) -> float:
    """Wall time of the fastest of ``repeat`` calls of ``fn()`` [s] (the least disturbed by the machine)."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)
