import numpy as np
import pytest

from fricxr.dma.laws import (activation_energy, arrhenius_log, arrhenius_slope, wlf_from_signed, wlf_log_aT,
                             wlf_shift_reference, wlf_to_signed)


def test_wlf_check_values_model_3_2():
    c1, c2 = wlf_from_signed(-3.85, 91.2)
    assert c1 == pytest.approx(3.85)
    got = wlf_log_aT(np.array([40.0, 0.0, -45.0, 20.0]), c1, c2, 20.0)
    np.testing.assert_allclose(got, [-0.6924, 1.0815, 9.5515, 0.0], atol=6e-5)
    assert wlf_to_signed(c1, c2)[0] == pytest.approx(-3.85)


def test_wlf_singularity_is_nan_not_inf():
    assert np.isnan(wlf_log_aT(-80.0, 3.85, 91.2, 20.0))


def test_wlf_shift_reference_is_same_law():
    t = np.linspace(-30, 80, 12)
    c1n, c2n = wlf_shift_reference(8.86, 101.6, 0.0, 30.0)
    a = wlf_log_aT(t, 8.86, 101.6, 0.0)
    b = wlf_log_aT(t, c1n, c2n, 30.0) + wlf_log_aT(30.0, 8.86, 101.6, 0.0)
    np.testing.assert_allclose(a, b, atol=1e-12)


def test_arrhenius_roundtrip():
    assert arrhenius_slope(activation_energy(5000.0)) == pytest.approx(5000.0)
    assert arrhenius_log(20.0, 5000.0, 20.0) == 0.0
    assert arrhenius_log(60.0, 5000.0, 20.0) < 0
