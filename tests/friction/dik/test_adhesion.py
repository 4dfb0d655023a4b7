import numpy as np

from fricxr.dma.spectrum import exponent_from_slope
from fricxr.friction.dik.adhesion import adhesion_friction, shear_strength


def test_shear_strength_limits_and_vc():
    tau0, vc, R, n = 15.4e3, 1.9e-3, 475.2, 0.283
    v = np.array([1e-40, vc, 1e40])
    ts = shear_strength(v, tau0, vc, R, n)
    np.testing.assert_allclose(ts[0], tau0, rtol=1e-6)
    np.testing.assert_allclose(ts[1], tau0 * (1 + R * 2 ** -n), rtol=1e-14)
    np.testing.assert_allclose(ts[2], tau0 * (1 + R), rtol=1e-6)
    direct = tau0 * (1 + R / (1 + vc / 3e-4) ** n)
    np.testing.assert_allclose(shear_strength(3e-4, tau0, vc, R, n), direct, rtol=1e-14)


def test_broadcasting():
    v = np.logspace(-6, -1, 7)
    ts = shear_strength(v[:, None], np.array([1e3, 2e3]), 1e-3, 300.0, 0.3)
    assert ts.shape == (7, 2)
    np.testing.assert_allclose(ts[:, 1], 2 * ts[:, 0])
    assert np.all(np.diff(ts, axis=0) > 0)


def test_eq15_eq17():
    assert adhesion_friction(1e5, 1e-3, 1e4) == 1e-2
    np.testing.assert_allclose(exponent_from_slope(0.714), 0.286 / 1.286)
