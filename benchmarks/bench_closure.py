"""Gap closures of the DIK model against exact elastic contact (THEORY.md §15; issue 20).

Exact: ContactMechanics' periodic FFT boundary elements with the Polonsky-Keer constrained
conjugate gradient (MIT; extra ``check``) on one synthetic periodic surface per Table 1
substrate (box of 4 roll-off wavelengths: granite 46.8 mm, asphalt 30.3 mm; N x N points), at
sigma0 = 3, 12.3, 50 kPa and E = 3, 10, 100 MPa (nu = 1/2).  Prints d/sigma of both closures
against the exact mean separation, A_c/A0 (DIK at its lambda_min, Persson's P(q1) on the box's
wavenumbers, exact at the grid), and which A9 penetration depth tracks the exact mean
indentation (u_bar - z_low) with the most constant factor.

    python benchmarks/bench_closure.py [N]      (default N = 512; the slow test: 5 cases at 512)
"""

import sys
import time

import numpy as np

from fricxr.datasets import load
from fricxr.friction.dik.contact_reference import closure_table, penetration_tracking


def main(n=512):
    t0 = time.perf_counter()
    rows = closure_table(load("busse2010_surfaces"), n=n)
    elapsed = time.perf_counter() - t0
    boxes = sorted({f"{r['substrate']} L = {r['length'] * 1e3:.1f} mm, dx = {r['length'] / n * 1e6:.0f} um" for r in rows})
    print("box: " + ", ".join(boxes))
    print(f"{'substrate':8s} {'E/MPa':>6s} {'p/kPa':>6s} | {'exact':>6s} {'chapter':>8s} {'ratio':>6s} {'persson':>8s} {'ratio':>6s} |"
          f" {'A exact':>8s} {'A chap':>8s} {'A p-cl':>8s} {'P(q1)':>8s}")
    print("(A chap, A p-cl: DIK Eq. 14 area under the chapter / persson closure; P(q1): Persson's area on the box)")
    worst = 0.0
    for r in rows:
        rc, rp = r["chapter_d"] / r["exact_ubar"], r["persson_d"] / r["exact_ubar"]
        worst = max(worst, abs(rp - 1))
        print(f"{r['substrate']:8s} {r['modulus'] / 1e6:6.0f} {r['pressure'] / 1e3:6.1f} | {r['exact_ubar']:6.2f} "
              f"{r['chapter_d']:8.2f} {rc:6.2f} {r['persson_d']:8.2f} {rp:6.2f} | {r['exact_area']:8.2e} "
              f"{r['chapter_area']:8.2e} {r['persson_closure_area']:8.2e} {r['persson_area']:8.2e}")
    print(f"persson closure: largest |d/u_bar - 1| = {worst:.3f}")
    print("A9 penetration depth / exact mean indentation (u_bar - z_low): geometric mean ratio, scatter (std ln)")
    for closure in ("chapter", "persson"):
        for sub in ("granite", "asphalt"):
            tr = penetration_tracking(rows, closure, sub)
            best = min(tr, key=lambda k: tr[k][1])
            print(f"  {closure:8s} {sub:8s} " + "  ".join(f"{k} {m:.3g} ({s:.2f})" for k, (m, s) in tr.items())
                  + f"   -> most constant: {best}")
    print(f"time: {elapsed:.1f} s for {len(rows)} exact solutions at {n}^2")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 512)
