"""The 'persson' gap closure against exact elastic contact (ContactMechanics boundary elements, THEORY.md §15)."""

import numpy as np
import pytest

from fricxr.datasets import load
from fricxr.friction.contact_reference import closure_table, penetration_tracking, exact_solver_available

pytestmark = pytest.mark.slow

#: cases where the closure is worst (stiff rubber, light load) and the softest; the benchmark runs all 18
#: (512 x 512 points, box of 4 roll-off wavelengths: about 30 s here)
CASES = [("granite", 3e6, 3e3), ("granite", 100e6, 3e3), ("granite", 100e6, 50e3),
         ("asphalt", 100e6, 3e3), ("asphalt", 3e6, 12.3e3)]


@pytest.mark.skipif(not exact_solver_available(), reason="the exact contact solver ContactMechanics is not installed "
                    "(pip install 'fricxr[check]')")
def test_persson_closure_within_30_percent_of_exact_contact():
    rows = closure_table(load("busse2010_surfaces"), n=512, cases=CASES)
    assert len(rows) == len(CASES)
    for r in rows:
        assert 0.9 < r["surface_rms"] < 1.1                    # the box carries the descriptors' variance
        assert r["persson_d"] / r["exact_ubar"] == pytest.approx(1.0, abs=0.3), r
        assert r["chapter_d"] / r["exact_ubar"] < 0.7, r       # the chapter's closure is too soft (§15)
        # Persson's area on the box's wavenumbers: the known underestimate of the small-area slope (§16.2)
        assert 0.4 < r["persson_area"] / r["exact_area"] < 1.0, r
    # under the chapter's closure the summit A9 variant tracks the exact mean indentation best
    for sub in ("granite", "asphalt"):
        tr = penetration_tracking(rows, "chapter", sub)
        assert tr["summit"][1] < tr["nominal"][1] and tr["summit"][1] < 0.3
