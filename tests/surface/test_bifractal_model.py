"""Closed-form checks of the bifractal model kernels (THEORY.md §2.5, §2.6, §11.3)."""

import numpy as np
from scipy import integrate

from fricxr.surface.bifractal import bifractal_hdc, monofractal_hdc, spectrum_velocity_frame

GRANITE = dict(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93.0e-6)
ASPHALT = dict(D1=2.39, D2=2.09, xi_perp=430e-6, xi_par=1440e-6, lambda2=332e-6)


def test_hdc_continuous_and_saturates():
    for p in (GRANITE, ASPHALT):
        eps = 1e-12
        l2, xp = p["lambda2"], p["xi_par"]
        below, above = bifractal_hdc([l2 * (1 - eps), l2 * (1 + eps)], **p)
        assert np.isclose(below, above, rtol=1e-9)
        assert np.isclose(bifractal_hdc(xp, **p), p["xi_perp"] ** 2, rtol=1e-14)
        assert np.isclose(bifractal_hdc(xp * (1 - eps), **p), p["xi_perp"] ** 2, rtol=1e-9)
        assert np.allclose(bifractal_hdc([10 * xp, 1.0], **p), p["xi_perp"] ** 2)


def test_hdc_slopes():
    p = GRANITE
    lag = np.array([1e-6, 2e-6])
    slope = np.diff(np.log(bifractal_hdc(lag, **p))) / np.log(2)
    assert np.isclose(slope[0], 2 * (3 - p["D2"]))
    lag = np.array([200e-6, 400e-6])
    slope = np.diff(np.log(bifractal_hdc(lag, **p))) / np.log(2)
    assert np.isclose(slope[0], 2 * (3 - p["D1"]))


def test_monofractal_limit():
    lag = np.logspace(-6, -2, 30)
    a = bifractal_hdc(lag, 2.3, 2.3, 1e-4, 1e-3, 1e-5)
    b = monofractal_hdc(lag, 2.3, 1e-4, 1e-3)
    assert np.allclose(a, b, rtol=1e-12)


def test_spectrum_continuity_and_normalisation():
    v = 1e-3
    p = GRANITE
    w2 = 2 * np.pi * v / p["lambda2"]
    a, b = spectrum_velocity_frame([w2 * (1 - 1e-12), w2 * (1 + 1e-12)], velocity=v, **p)
    assert np.isclose(a, b, rtol=1e-9)
    w_min = 2 * np.pi * v / p["xi_par"]
    assert spectrum_velocity_frame(0.5 * w_min, velocity=v, **p) == 0.0
    # monofractal normalisation: integral of S = xi_perp^2 / (2 xi_par^2)  (THEORY.md §2.6)
    mono = dict(p, D2=p["D1"])
    val, _ = integrate.quad(lambda w: spectrum_velocity_frame(w, velocity=v, **mono), w_min, np.inf, limit=200)
    assert np.isclose(val, p["xi_perp"] ** 2 / (2 * p["xi_par"] ** 2), rtol=1e-6)
