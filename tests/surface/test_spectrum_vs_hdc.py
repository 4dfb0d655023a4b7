"""Eq. (5)'s spectrum against the transform of the HDC it is built from (THEORY.md §2.6, §10 A29).

For a self-affine range C_z(λ) = A λ^{2H}, the one-sided profile PSD with that HDC
(Wiener–Khinchin, C_z(λ) = 2 ∫_0^∞ P(q)(1 − cos qλ) dq) is P(q) = A q^{−(1+2H)} / (2 K(H)),
K(H) = ∫_0^∞ x^{−1−2H}(1 − cos x) dx = −Γ(−2H) cos(πH).  Eq. (5) maps λ to ω = 2πv/λ and carries
the same exponent β = 1 + 2H, so within a range the ratio of the two spectra' band powers is a
constant, (3 − D1)(2π)^{2H1} 2K(H1) in the mesoscopic range.  The factors below are what
THEORY.md states: Eq. (5) carries about 19× (granite) and 17× (asphalt) the HDC's power above λ2
and 70× / 114× below it.
"""

import math

import numpy as np
import pytest
from scipy.special import gamma

from fricxr.datasets import load
from fricxr.surface.bifractal import bifractal_hdc, spectrum_velocity_frame

KEYS = ("D1", "D2", "xi_perp", "xi_par", "lambda2")


def _k(hurst):
    return -gamma(-2.0 * hurst) * math.cos(math.pi * hurst)


def hdc_band_power(la, lb, D1, D2, xi_perp, xi_par, lambda2):
    """∫ P(q) dq over 2π/lb < q < 2π/la of the PSD of each HDC range (a band inside one range) [m²]."""
    h = 3.0 - (D2 if lb <= lambda2 else D1)
    assert lb <= lambda2 or la >= lambda2, "the band must lie inside one scaling range"
    lam = la if lb <= lambda2 else lb
    a = float(bifractal_hdc(lam, D1, D2, xi_perp, xi_par, lambda2)) / lam ** (2 * h)   # prefactor A of C_z = A λ^2H
    qa, qb = 2 * math.pi / lb, 2 * math.pi / la
    return a / (2 * _k(h)) * (qa ** (-2 * h) - qb ** (-2 * h)) / (2 * h)


def spectrum_band_power(la, lb, D1, D2, xi_perp, xi_par, lambda2, velocity=1e-3):
    """ξ∥² ∫ S(ω) dω over 2πv/lb < ω < 2πv/la (Eq. 5 is the spectrum of z/ξ∥) [m²]."""
    omega = np.geomspace(2 * math.pi * velocity / lb, 2 * math.pi * velocity / la, 20001)
    s = spectrum_velocity_frame(omega, D1, D2, xi_perp, xi_par, lambda2, velocity)
    return xi_par**2 * float(np.trapezoid(s, omega))


def test_the_power_law_transform_reproduces_its_hdc():
    """The P(q) used for the HDC's power, integrated back with Wiener–Khinchin, gives A λ^{2H} (brute force)."""
    from scipy.integrate import quad

    for h in (0.63, 0.86):
        # C_z(λ)/ (A λ^{2H}) = 2/(2K) ∫ x^{-1-2H}(1 - cos x) dx with x = qλ
        val = quad(lambda x: x ** (-1 - 2 * h) * (1 - math.cos(x)), 0, 200, limit=2000)[0]
        tail = quad(lambda x: x ** (-1 - 2 * h), 200, np.inf)[0]          # cos averages out beyond
        assert (val + tail) / _k(h) == pytest.approx(1.0, abs=2e-3)


@pytest.mark.parametrize("substrate, meso, micro", [("granite", 19.2, 69.9), ("asphalt", 17.2, 114.2)])
def test_eq5_carries_a_fixed_multiple_of_the_hdc_power(substrate, meso, micro):
    d = load("busse2010_surfaces").sel(substrate=substrate)
    desc = [float(d[k]) for k in KEYS]
    D1, _, _, xi_par, lambda2 = desc
    bands_meso = [(lambda2, 3 * lambda2), (3 * lambda2, xi_par)] if 3 * lambda2 < xi_par else [(lambda2, xi_par)]
    for la, lb in bands_meso:
        ratio = spectrum_band_power(la, lb, *desc) / hdc_band_power(la, lb, *desc)
        assert ratio == pytest.approx(meso, rel=0.01)
        h1 = 3 - D1
        assert ratio == pytest.approx((3 - D1) * (2 * math.pi) ** (2 * h1) * 2 * _k(h1), rel=1e-3)   # closed form
    for la, lb in ((1e-6, 10e-6), (10e-6, lambda2)):
        assert spectrum_band_power(la, lb, *desc) / hdc_band_power(la, lb, *desc) == pytest.approx(micro, rel=0.01)


def test_a_profile_with_the_hdc_agrees_with_the_transform_not_with_eq5():
    """Independent check in the mesoscopic range: the periodogram of the bundled granite profiles (their HDC
    follows Table 1) carries the HDC transform's power within 25 %, and about 1/16 of Eq. (5)'s."""
    prof = load("virtual_lab_profiles")
    d = load("busse2010_surfaces").sel(substrate="granite")
    desc = [float(d[k]) for k in KEYS]
    la, lb = float(d.lambda2), float(d.xi_par)
    z = prof["height"].sel(substrate="granite").values
    dx = float(prof["x"][1] - prof["x"][0])
    z = z - z.mean(axis=-1, keepdims=True)
    power = 2 * np.abs(np.fft.rfft(z, axis=-1)) ** 2 / z.shape[-1] ** 2       # one-sided, sums to the variance
    q = 2 * math.pi * np.fft.rfftfreq(z.shape[-1], dx)
    band = float(power[:, (q >= 2 * math.pi / lb) & (q < 2 * math.pi / la)].sum(-1).mean())
    assert band / hdc_band_power(la, lb, *desc) == pytest.approx(1.0, abs=0.25)
    assert 10 < spectrum_band_power(la, lb, *desc) / band < 25
