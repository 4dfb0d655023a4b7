"""The persson gap closure at light load against exact elastic contact, on several surface realisations.

For issue 27 (THEORY.md §15, "The mean-field limit of the physical gap"): the 18 cases of
``closure_table`` (σ0 = 3, 12.3, 50 kPa; E = 3, 10, 100 MPa; granite and asphalt, ν = 1/2) on
independent periodic surfaces (seeds 0-3: box of 4 roll-off wavelengths, 512 × 512 points; seed 4:
a box of 2 roll-off wavelengths, 256 × 256, the same grid step, a quarter of the nominal area), and
the soft, heavily loaded corner (seed 11: E = 1, 3 MPa at 0.1, 0.3, 1 MPa, up to full contact),
exact boundary elements (ContactMechanics, extra ``check``) beside the persson closure's ū.
Writes the compact table ``tests/data/bem_gap_limit.csv`` that the fast test reads (it keeps an
existing file unless ``--overwrite``), and prints the agreement table with the flag
``gap_mean_field_limit`` of each case.

    python benchmarks/bench_gap_limit.py [--overwrite] [--quick]

About 7 minutes on the shared 2-core machine (102 exact solutions); ``--quick`` runs seed 11 only;
``--table`` prints the stored table's agreement without solving.
"""

from __future__ import annotations

import argparse
import csv
import os
import tempfile
import time
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "tests" / "data" / "bem_gap_limit.csv"
#: (seed, box in roll-off wavelengths, grid points per side, pressures [Pa], moduli [Pa]); the last one is the
#: soft, heavily loaded corner (contact areas 0.09-1), the others the 18 cases of ``closure_table``
LIGHT = dict(pressures=(3e3, 12.3e3, 50e3), moduli=(3e6, 10e6, 100e6))
HEAVY = dict(pressures=(100e3, 300e3, 1e6), moduli=(1e6, 3e6))
REALISATIONS = ((0, 4.0, 512, LIGHT), (1, 4.0, 512, LIGHT), (2, 4.0, 512, LIGHT), (3, 4.0, 512, LIGHT),
                (4, 2.0, 256, LIGHT), (11, 2.0, 256, HEAVY))
COLUMNS = ("substrate", "seed", "n", "length", "modulus", "pressure", "sigma", "exact_ubar", "persson_d",
           "exact_area", "persson_area", "surface_rms")


def run(realisations=REALISATIONS):
    from fricxr.datasets import load
    from fricxr.friction.dik.contact_reference import closure_table

    rows = []
    for seed, box, n, cases in realisations:
        for r in closure_table(load("busse2010_surfaces"), n=n, box_roll_offs=box, seed=seed, **cases):
            r["seed"] = seed
            rows.append({k: r[k] for k in COLUMNS})
    return rows


def write(rows, path=OUT, overwrite=False):
    """The table as CSV (written to a temporary file and renamed; an existing file only with ``overwrite``)."""
    if path.exists() and not overwrite:
        raise SystemExit(f"{path} exists; pass --overwrite to replace it")
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".part")
    with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    os.replace(tmp, path)


def agreement(rows):
    """Per case: ratio persson/exact ū, expected macro-asperities above the gap (A0 = the box) and the flag."""
    import xarray as xr

    from fricxr.datasets import load
    from fricxr.friction.dik.levels import FULL_CONTACT_GAP, MEAN_FIELD_MIN_ASPERITIES, asperities_above_gap

    xi = load("busse2010_surfaces")["xi_par"]
    out = []
    for r in rows:
        count = float(asperities_above_gap(xr.DataArray(float(r["persson_d"])), float(xi.sel(substrate=r["substrate"])),
                                           float(r["length"]) ** 2))
        out.append({**r, "ratio": float(r["persson_d"]) / float(r["exact_ubar"]), "asperities": count,
                    "flagged": count < MEAN_FIELD_MIN_ASPERITIES or float(r["persson_d"]) < FULL_CONTACT_GAP})
    return out


def report(rows):
    """The agreement table as text, and the summary line (misses flagged, worst unflagged)."""
    table = agreement(rows)
    lines = [f"{'substrate':8s} {'seed':>4s} {'E/MPa':>6s} {'p/kPa':>6s} {'exact':>6s} {'persson':>7s} {'ratio':>6s} "
             f"{'N':>9s} flagged"]
    for r in table:
        lines.append(f"{r['substrate']:8s} {int(r['seed']):4d} {float(r['modulus']) / 1e6:6.0f} "
                     f"{float(r['pressure']) / 1e3:6.1f} {float(r['exact_ubar']):6.2f} {float(r['persson_d']):7.2f} "
                     f"{r['ratio']:6.2f} {r['asperities']:9.3g} {'yes' if r['flagged'] else 'no'}")
    misses = [r for r in table if abs(r["ratio"] - 1) > 0.3]
    free = [abs(r["ratio"] - 1) for r in table if not r["flagged"]]
    lines.append(f"outside 30 %: {len(misses)}, of them flagged: {sum(r['flagged'] for r in misses)}; flagged "
                 f"{sum(r['flagged'] for r in table)} of {len(table)}; worst unflagged |ratio - 1| = "
                 f"{max(free) if free else float('nan'):.3f}")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description="persson closure vs exact contact on several realisations")
    parser.add_argument("--overwrite", action="store_true")
    parser.add_argument("--quick", action="store_true", help="seed 11 only; prints, writes nothing")
    parser.add_argument("--table", action="store_true", help="print the stored table's agreement, solve nothing")
    args = parser.parse_args(argv)
    if args.table:
        with OUT.open(encoding="utf-8") as fh:
            print(report(list(csv.DictReader(fh))))
        return
    t0 = time.perf_counter()
    rows = run(REALISATIONS[-1:] if args.quick else REALISATIONS)
    elapsed = time.perf_counter() - t0
    print(report(rows))
    if not args.quick:
        write(rows, overwrite=args.overwrite)
        print(f"wrote {OUT}")
    print(f"{len(rows)} exact solutions in {elapsed:.0f} s")


if __name__ == "__main__":
    main()
