"""The virtual laboratory behaves like the chapter's compounds (datasets/virtual_lab/SOURCE.md, THEORY.md §11.2, §14).

DMA: the filled compounds' loss curves are flatter and lossier over 0.01–1e4 rad/s, the G'' maximum does not
move, and the lab's T-sweeps measure Table 3's E_inf/E0 (m is recovered in tests/dma/test_spectrum.py).
Friction: wet μ with the generating (Table 4) b is of order 1 on granite, rises with filler (on granite from
40 phr on and S8K above S0K, on asphalt steadily), and S8K's μ(v) is flatter than S0K's.
"""

import numpy as np
import pytest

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


def test_wet_friction_of_the_lab_follows_the_chapter():
    fr = datasets.load("virtual_lab_friction")
    wet = fr["true_mu"].sel(condition="wet")
    granite, asphalt = wet.sel(substrate="granite"), wet.sel(substrate="asphalt")
    assert float(granite.min()) > 0.2 and float(granite.max()) < 1.5          # order 1 with Table 4's b
    assert np.all(granite.sel(filler=80.0) > granite.sel(filler=0.0))
    assert np.all(granite.sel(filler=[40.0, 60.0, 80.0]).diff("filler") > 0)  # from 40 phr on
    assert np.all(asphalt.sel(filler=[20.0, 40.0, 60.0, 80.0]).diff("filler") > 0)
    for sub in ("granite", "asphalt"):
        span = wet.sel(substrate=sub).isel(velocity=-1) / wet.sel(substrate=sub).isel(velocity=0)
        assert float(span.sel(filler=80.0)) < float(span.sel(filler=[0.0, 20.0]).max()) / 1.4
    measured = fr["mu"].sel(condition="wet", substrate="granite")
    span = measured.isel(velocity=-1) / measured.isel(velocity=0)
    assert float(span.sel(filler=80.0)) < 0.5 * float(span.sel(filler=0.0))  # 1.6x against 5.1x, 3 % noise
