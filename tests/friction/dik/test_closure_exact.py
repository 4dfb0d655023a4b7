"""The 'persson' gap closure against exact elastic contact (ContactMechanics boundary elements, THEORY.md §15)."""

from importlib.util import find_spec

import numpy as np
import pytest

from fricxr.datasets import load
from fricxr.friction.dik.contact_reference import closure_table, exact_contact, penetration_tracking

# found, not imported: importing ContactMechanics at collection costs seconds in every xdist worker
needs_solver = pytest.mark.skipif(not all(find_spec(m) for m in ("ContactMechanics", "SurfaceTopography")),
                                  reason="the exact contact solver ContactMechanics is not installed "
                                  "(pip install 'fricxr[check]')")

#: cases where the closure is worst (stiff rubber, light load) and the softest; the benchmark runs all 18
#: (512 x 512 points, box of 4 roll-off wavelengths: about 30 s here)
CASES = [("granite", 3e6, 3e3), ("granite", 100e6, 3e3), ("granite", 100e6, 50e3),
         ("asphalt", 100e6, 3e3), ("asphalt", 3e6, 12.3e3)]


@needs_solver
@pytest.mark.parametrize("share", [0.1, 0.5, 1.2])
def test_exact_contact_of_a_wavy_surface_matches_westergaard(share):
    # h = h0 cos(2πx/λ): full contact at p* = π E* h0/λ, E* = E/(1 − ν²); below it the contact
    # strips have p/p* = sin²(πa/λ) (Westergaard 1939, J. Appl. Mech. 6, A49; Johnson 1985,
    # Contact Mechanics §13.2) and the mean gap is h0 [1 − (p/p*)(1 − ln(p/p*))]
    n, length, h0, modulus = 128, 1e-3, 1e-6, 1e6
    x = np.arange(n) * length / n
    heights = np.tile(h0 * np.cos(2 * np.pi * x / length)[:, None], (1, n))
    p_full = np.pi * modulus / (1 - 0.5**2) * h0 / length
    r = exact_contact(heights, length, modulus, share * p_full, poisson=0.5)
    f = min(share, 1.0)
    assert r["contact_area_ratio"] == pytest.approx(2 * np.arcsin(np.sqrt(f)) / np.pi, abs=1.5 / n)
    assert r["mean_separation"] == pytest.approx(h0 * (1 - f * (1 - np.log(f))), rel=1e-2, abs=1e-4 * h0)
    assert r["mean_indentation"] == pytest.approx(r["mean_separation"] - r["z_low"])
    assert np.array_equal(heights[:, 0], h0 * np.cos(2 * np.pi * x / length))   # the input is left alone


@pytest.mark.slow
@needs_solver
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


@pytest.mark.slow
@needs_solver
def test_mean_field_flag_marks_every_miss_on_a_fresh_realisation():
    """Seed 7 (not among the stored table's seeds), a box of three roll-off wavelengths at 384²: every case where
    the persson closure is more than 30 % off the exact mean separation carries gap_mean_field_limit (THEORY.md §15)."""
    import xarray as xr

    from fricxr.friction.dik.levels import MEAN_FIELD_MIN_ASPERITIES, asperities_above_gap

    surfaces = load("busse2010_surfaces")
    rows = closure_table(surfaces, n=384, box_roll_offs=3.0, seed=7, pressures=(3e3, 12.3e3, 50e3),
                         moduli=(3e6, 30e6))
    for r in rows:
        xi = float(surfaces["xi_par"].sel(substrate=r["substrate"]))
        count = float(asperities_above_gap(xr.DataArray(r["persson_d"]), xi, r["length"] ** 2))
        assert r["persson_asperities"] == pytest.approx(count, rel=1e-12)
        if abs(r["persson_d"] / r["exact_ubar"] - 1) > 0.3:
            assert count < MEAN_FIELD_MIN_ASPERITIES and r["persson_gap_mean_field_limit"], r
