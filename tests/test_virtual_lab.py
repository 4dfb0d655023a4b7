"""The virtual laboratory behaves like the chapter's compounds (datasets/virtual_lab/SOURCE.md, THEORY.md §11.2, §14).

DMA: the filled compounds' loss curves are flatter and lossier over 0.01–1e4 rad/s, the G'' maximum does not
move, and the lab's T-sweeps measure Table 3's E_inf/E0 (m is recovered in tests/dma/test_spectrum.py).
Friction (made on the descriptors of the lab's own profiles): wet μ with the generating b (Table 4, the stated
anchors on asphalt S6K/S8K) lies in the measured order 0.2-1.5 for every compound x substrate, rises with filler
from 40 phr on at every speed on both substrates, and S8K's μ(v) is flatter than S0K's; fits recover the generating
b, tau0, v_c.
"""

import numpy as np
import pytest
import xarray as xr

from fricxr import datasets, dma
from fricxr.datasets import virtual_lab
from fricxr.dma.prony import prony_moduli


@pytest.fixture(scope="module")
def curves():
    material = virtual_lab.materials()
    omega = np.logspace(-2, 4, 25)
    storage, loss = prony_moduli(omega[None, :], material.relaxation_time.values, material.relaxation_strength.values,
                                 material.equilibrium_modulus.values)
    return material, omega, storage, loss


def test_filled_loss_curves_are_flatter_and_lossier(curves):
    material, omega, _, loss = curves
    rise = loss[:, -1] / loss[:, 0]                                   # G''(1e4)/G''(0.01 rad/s)
    assert rise[0] == pytest.approx(25.5, rel=0.02)
    assert np.all(rise[1:] < 0.5 * rise[0])                           # 6.6-11.5 against 25.5
    assert np.all(np.diff(loss[:, 0]) > 0)                            # lossier with filler at low frequency
    slope = np.polyfit(np.log10(omega), np.log10(loss.T), 1)[0]
    assert np.all(slope[1:] < slope[0])


def test_the_loss_maximum_does_not_move_with_filler(curves):
    material = curves[0]
    peaks = [virtual_lab._loss_peak(material.isel(filler=i)) for i in range(material.sizes["filler"])]
    np.testing.assert_allclose(peaks, material.attrs["loss_peak_frequency"], rtol=0.03)


def test_the_lab_tsweeps_measure_table3():
    lab = datasets.load("virtual_lab_dma")
    table = datasets.load("busse2010_materials")
    ratio = dma.modulus_ratio(lab[["storage_modulus", "loss_modulus"]])
    np.testing.assert_allclose(ratio, table.modulus_ratio_tsweep, rtol=0.04)     # 1 % noise: measured <= 2.4 %
    material = virtual_lab.materials()
    np.testing.assert_array_equal(material["m"], table["m"])
    np.testing.assert_array_equal(material["n"], table["n"])


@pytest.fixture(scope="module")
def friction():
    return datasets.load("virtual_lab_friction")


def test_every_wet_curve_lies_in_the_measured_band(friction):
    """All compound x substrate wet curves (true and 3 % noisy) within 0.2-1.5 over 0.01-30 mm/s."""
    wet = friction["true_mu"].sel(condition="wet")
    low, high = virtual_lab.WET_LEVEL_BAND
    cases = wet.notnull().any("velocity")
    assert int(cases.sum()) == 9                                               # asphalt S0K: no Table 4 values
    ok = wet.where(cases)
    assert float(ok.min()) >= low and float(ok.max()) <= high                 # 0.218 ... 1.380
    measured = friction["mu"].sel(condition="wet").where(cases)
    assert float(measured.min()) > 0.9 * low and float(measured.max()) < 1.1 * high


def test_wet_friction_of_the_lab_follows_the_chapter(friction):
    wet = friction["true_mu"].sel(condition="wet")
    granite, asphalt = wet.sel(substrate="granite"), wet.sel(substrate="asphalt")
    slow = wet["velocity"] < 5e-3                                              # 0.01 to ~3 mm/s
    assert np.all(granite.sel(filler=80.0).where(slow, 2.0) > granite.sel(filler=0.0))  # S8K > S0K up to ~8 mm/s
    for sub in (granite, asphalt):
        assert np.all(sub.sel(filler=[40.0, 60.0, 80.0]).diff("filler") > 0)  # from 40 phr on, at every speed
    assert np.all(asphalt.sel(filler=40.0).where(slow, 2.0) > asphalt.sel(filler=20.0))  # S4K > S2K up to ~3 mm/s
    for sub in ("granite", "asphalt"):
        span = wet.sel(substrate=sub).isel(velocity=-1) / wet.sel(substrate=sub).isel(velocity=0)
        assert float(span.sel(filler=80.0)) < float(span.sel(filler=[0.0, 20.0]).max()) / 1.4
    measured = friction["mu"].sel(condition="wet", substrate="granite")
    span = measured.isel(velocity=-1) / measured.isel(velocity=0)
    assert float(span.sel(filler=80.0)) < 0.5 * float(span.sel(filler=0.0))  # 1.6x against 5.1x, 3 % noise


def test_the_generating_b_follows_the_stated_rule(friction):
    """Table 4's b where its wet curve (on the profiles' own descriptors) is in the band: granite and asphalt S2K,
    S4K; else the b of the anchor level at 1 mm/s, not below b = 1 (asphalt S6K, S8K: Table 4 gives up to 2.09, 3.04)."""
    import warnings

    from fricxr.errors import DataQualityWarning
    from fricxr.friction import simulate

    gen = virtual_lab.generating_parameters()
    np.testing.assert_array_equal(friction["true_b"], gen["b"])
    np.testing.assert_array_equal(friction["table4_b"], gen["b_table4"])
    cases = gen["b_table4"].notnull()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        table4 = simulate(virtual_lab.materials(), virtual_lab.friction_surfaces(), virtual_lab.VELOCITIES,
                          virtual_lab.PRESSURE, b=gen["b_table4"], temperature=20.0, n=gen["n"])["mu_hys"]
    low, high = virtual_lab.WET_LEVEL_BAND
    fits = (table4.min("velocity") >= low) & (table4.max("velocity") <= high)
    assert int((cases & ~fits).sum()) == 2                                     # asphalt S6K, S8K
    np.testing.assert_array_equal(gen["b"].where(fits), gen["b_table4"].where(fits))
    anchors = list(virtual_lab.WET_ANCHOR)
    out = table4.sel(substrate="asphalt", filler=anchors)
    assert not bool(fits.sel(substrate="asphalt", filler=anchors).any())
    per_b = out.interp(velocity=virtual_lab.WET_ANCHOR_VELOCITY) / gen["b_table4"].sel(substrate="asphalt", filler=anchors)
    anchor = xr.DataArray(list(virtual_lab.WET_ANCHOR.values()), dims="filler", coords={"filler": anchors})
    expected = np.maximum(anchor / per_b, virtual_lab.B_FLOOR)                 # 3.39, 3.18
    np.testing.assert_allclose(gen["b"].sel(substrate="asphalt", filler=anchors), expected, rtol=0.005)
    # the anchors lie above asphalt S4K's Table 4 level at the anchor speed, so friction rises with filler there
    s4k = table4.sel(substrate="asphalt", filler=40.0).interp(velocity=virtual_lab.WET_ANCHOR_VELOCITY)
    assert float(s4k) < min(virtual_lab.WET_ANCHOR.values())


def test_wet_and_dry_fits_recover_the_generating_asphalt_parameters(friction):
    """b, tau0, v_c of S2K (Table 4's b) and S8K (an anchor's b) on asphalt, on the descriptors that made the curves."""
    import warnings

    from fricxr.friction import fit

    measured = friction.sel(substrate="asphalt", filler=[20.0, 80.0])   # all 19 points: with 10, v_c of S8K is 16 % off
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        at_20 = measured.assign_coords(temperature=xr.DataArray(20.0, attrs={"units": "degC"}))   # test temperature
        out = fit(at_20, virtual_lab.materials().sel(filler=[20.0, 80.0]),
                  virtual_lab.friction_surfaces().sel(substrate="asphalt"), virtual_lab.PRESSURE)
    np.testing.assert_allclose(out.b, measured.true_b, rtol=0.02)
    np.testing.assert_allclose(out.tau0, measured.true_tau0, rtol=0.05)
    np.testing.assert_allclose(out.vc, measured.true_vc, rtol=0.10)
