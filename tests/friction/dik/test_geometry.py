"""Surface geometry of the DIK model: Eqs. (3)-(6), Psi, n_s, Lambda, K_L (THEORY.md §2.5-2.8, §4.3-4.5)."""

import numpy as np
import pytest
from scipy import integrate

from fricxr.friction.dik import geometry as geo

GRANITE = dict(xi_perp=310e-6, xi_par=2490e-6, lambda2=93e-6, D1=2.37, D2=2.14)
ASPHALT = dict(xi_perp=430e-6, xi_par=1440e-6, lambda2=332e-6, D1=2.39, D2=2.09)


def test_constants():
    assert geo.K_L == pytest.approx(0.170171, abs=5e-7)
    assert geo.summit_density(2.14) == pytest.approx(0.12281, abs=5e-6)
    assert geo.summit_density(2.09) == pytest.approx(0.08257, abs=5e-6)
    assert geo.bifractal_factor(2490e-6, 93e-6, 2.37, 2.14) == pytest.approx(9.6633, abs=5e-5)
    assert geo.bifractal_factor(1440e-6, 332e-6, 2.39, 2.09) == pytest.approx(3.7454, abs=5e-5)
    # n_s = (3 - beta2)/(5 - beta2) with beta2 = 7 - 2 D2 (THEORY.md §2.8)
    b2 = 7 - 2 * 2.14
    assert geo.summit_density(2.14) == pytest.approx((3 - b2) / (5 - b2), rel=1e-14)


@pytest.mark.parametrize("s", [GRANITE, ASPHALT])
def test_hdc_continuity_and_saturation(s):
    l2, xi = s["lambda2"], s["xi_par"]
    eps = 1e-12
    a, b = geo.hdc_model(np.array([l2 * (1 - eps), l2 * (1 + eps)]), **s)
    assert a == pytest.approx(b, rel=1e-9)
    assert geo.hdc_model(xi, **s) == pytest.approx(s["xi_perp"] ** 2, rel=1e-14)
    assert geo.hdc_model(10 * xi, **s) == pytest.approx(s["xi_perp"] ** 2, rel=1e-14)
    # slopes 2H1 and 2H2 in the two ranges
    lam = np.array([l2 / 10, l2 / 5, 2 * l2, 4 * l2])
    c = geo.hdc_model(lam, **s)
    assert np.log(c[1] / c[0]) / np.log(2) == pytest.approx(2 * (3 - s["D2"]), rel=1e-12)
    assert np.log(c[3] / c[2]) / np.log(2) == pytest.approx(2 * (3 - s["D1"]), rel=1e-12)


@pytest.mark.parametrize("s", [GRANITE, ASPHALT])
def test_spectrum_continuous_at_omega2(s):
    v = 1e-3
    w2 = 2 * np.pi * v / s["lambda2"]
    a, b = geo.spectrum(np.array([w2 * (1 - 1e-12), w2 * (1 + 1e-12)]), v, **s)
    assert a == pytest.approx(b, rel=1e-9)
    assert geo.spectrum(0.5 * 2 * np.pi * v / s["xi_par"], v, **s) == 0


def test_monofractal_normalisation():
    s = dict(GRANITE, D2=GRANITE["D1"])
    v = 2e-3
    w_min = 2 * np.pi * v / s["xi_par"]
    f = lambda u: np.exp(u) * geo.spectrum(np.exp(u), v, **s)  # noqa: E731
    total = integrate.quad(f, np.log(w_min), np.log(w_min) + 80, epsabs=0, epsrel=1e-12, limit=400)[0]
    sigma = s["xi_perp"] / np.sqrt(2)
    assert total == pytest.approx(sigma**2 / s["xi_par"] ** 2, rel=1e-9)


@pytest.mark.parametrize("s", [GRANITE, ASPHALT])
def test_cascade_continuity_and_identity(s):
    l2, xi = s["lambda2"], s["xi_par"]
    kw = dict(xi_par=xi, lambda2=l2, D1=s["D1"], D2=s["D2"])
    a, b = geo.cascade(np.array([l2 * (1 - 1e-12), l2 * (1 + 1e-12)]), **kw)
    assert a == pytest.approx(b, rel=1e-9)
    assert geo.cascade(xi, **kw) == pytest.approx(1.0, rel=1e-15)
    lam = np.logspace(np.log10(xi) - 4, np.log10(xi), 41)
    psi = geo.cascade(lam, **kw)
    assert np.all(np.diff(psi) > 0)
    # C_z(lambda)/lambda^2 = (xi_perp/xi_par)^2 Psi^(-2/3), the identity behind the load balance (4.5)
    np.testing.assert_allclose(geo.hdc_model(lam, **s) / lam**2,
                               (s["xi_perp"] / xi) ** 2 * psi ** (-2.0 / 3.0), rtol=1e-12)
    # micro branch equals the printed Eq. (11) form (lambda/xi)^(3D2-6)/Lambda
    micro = lam[lam < l2]
    np.testing.assert_allclose(geo.cascade(micro, **kw),
                               (micro / xi) ** (3 * s["D2"] - 6) / geo.bifractal_factor(xi, l2, s["D1"], s["D2"]),
                               rtol=1e-12)
