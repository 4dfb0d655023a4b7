"""The front door's cost: detecting what a file is, against reading it, and against the file's size.

Run from the checkout:

    PYTHONPATH=$PWD python benchmarks/bench_io_detect.py [--megabytes 50 500]

Figures of merit (ratios, no lone absolute times):

* ``sniff / read_profile`` on the stylus profile of tests/io/data/round3 (what the detection adds to a read;
  goal: below 0.05);
* ``sniff(N MB) / sniff(small)``: the detection of a large (sparse) file costs what a small one costs (it
  reads a prefix; goal: below 3 for any size), and its peak memory stays below 2 x SNIFF_BYTES.

``run(sizes)`` returns the lines (for benchmarks/run.py).
"""

from __future__ import annotations

import argparse
import tempfile
import time
import tracemalloc
import warnings
from pathlib import Path

import fricxr.io as fio
from fricxr.io import detect

from _timing import best_time

ROUND3 = Path(__file__).parents[1] / "tests" / "io" / "data" / "round3"


def _best(fn, repeat=7):
    return best_time(fn, repeat)


def run(sizes=(50, 500)):
    stylus = ROUND3 / "stylus_nodata_inch.txt"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t_read = _best(lambda: fio.read_profile(stylus), 3)
    t_sniff = _best(lambda: detect.sniff(stylus, "profile"))
    lines = [f"io detect: sniff / read_profile (stylus profile, 4000 points) = {t_sniff / t_read:.3f}"]
    with tempfile.TemporaryDirectory() as tmp:
        small = Path(tmp) / "small.txt"
        small.write_text("x (um) z (um)\n" + "".join(f"{i} {i % 7}\n" for i in range(100)))
        t_small = _best(lambda: detect.sniff(small, "profile"))
        for mb in sizes:
            big = Path(tmp) / f"big{mb}.txt"
            with open(big, "wb") as fh:
                fh.write(small.read_bytes())
                fh.truncate(mb * 1_000_000)
            t_big = _best(lambda: detect.sniff(big, "profile"))
            tracemalloc.start()
            detect.sniff(big, "profile")
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
            lines.append(f"io detect: sniff({mb} MB) / sniff(small) = {t_big / t_small:.2f}; peak memory "
                         f"{peak / detect.SNIFF_BYTES:.2f} x SNIFF_BYTES")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--megabytes", type=int, nargs="+", default=[50, 500])
    args = parser.parse_args()
    for line in run(args.megabytes):
        print(line)


if __name__ == "__main__":
    main()
