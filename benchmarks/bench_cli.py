"""Where a person waits at the command line: each ``fricxr`` subcommand on small bundled input.

Run from the checkout (or with fricxr installed):

    PYTHONPATH=$PWD python benchmarks/bench_cli.py [--repeat 3]

Each command runs in a fresh interpreter (``python -m fricxr.cli …``), as a user
starts it; the table gives the minimum and median wall time of ``--repeat`` runs
and the time above ``python -c "import fricxr"`` and ``import xarray`` measured in
the same way.  A first, untimed run of every command fills the numba cache.  The
inputs are the bundled ARES-G2 sweeps (master curve) and the Dektak scan (surface);
``simulate`` and ``persson`` take the products of those two commands.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "datasets"


def commands(out: Path) -> dict[str, list[str]]:
    mc, rough = out / "mc", out / "rough"
    prony = mc / "test_frequency_sweep_tts_ARES_prony.nc"
    return {
        "mastercurve (ARES-G2, 20 T x 17 f)": ["mastercurve", str(DATA / "ares_3m468mp/test_frequency_sweep_tts_ARES.txt"),
                                                "--out", str(mc)],
        "roughness (Dektak, 1.7 k points)": ["roughness", str(DATA / "dektak/dektak-1.csv"), "--resample",
                                             "--out", str(rough)],
        "simulate (60 velocities)": ["simulate", "--material", str(prony), "--surface",
                                     str(rough / "dektak-1_descriptors.nc"), "--temperature", "20",
                                     "--out", str(out / "sim")],
        "persson (60 velocities)": ["persson", str(prony), str(rough / "dektak-1_roughness.nc"), "--pressure", "12.3e3",
                                    "--temperature", "20", "--out", str(out / "persson")],
    }


def timed(argv, env) -> float:
    t = time.perf_counter()
    done = subprocess.run([sys.executable, *argv], env=env, capture_output=True, text=True)
    elapsed = time.perf_counter() - t
    if done.returncode:
        raise SystemExit(f"{' '.join(argv)} failed:\n{done.stderr}")
    return elapsed


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    with tempfile.TemporaryDirectory() as tmp:
        cmds = commands(Path(tmp))
        for argv in cmds.values():              # warm-up: numba cache, file-system cache
            timed(["-m", "fricxr.cli", *argv, "--overwrite"], env)
        rows = {"import xarray": ["-c", "import xarray"], "import fricxr": ["-c", "import fricxr"]}
        rows.update({name: ["-m", "fricxr.cli", *argv, "--overwrite"] for name, argv in cmds.items()})
        times = {name: [timed(argv, env) for _ in range(args.repeat)] for name, argv in rows.items()}
    base = min(times["import fricxr"])
    print(f"{'command':40s} {'min [s]':>8s} {'median [s]':>10s} {'above import fricxr [s]':>24s}")
    for name, ts in times.items():
        print(f"{name:40s} {min(ts):8.2f} {statistics.median(ts):10.2f} {min(ts) - base:24.2f}")


if __name__ == "__main__":
    main()
