"""Recovery of the Table-1 descriptors from synthetic profiles (THEORY.md §0.1, §2.5).

Granite: 2 µm sampling, 4 lines of 2^18 points (0.52 m, 210 ξ∥ each).  Asphalt:
5 µm sampling, 4 lines of 2^18 points (1.31 m, 910 ξ∥).  Lines of one seed are pooled
in one HDC (pair-count weights).  Tolerances of the issue: D1, D2 within
0.03, ξ⊥ and ξ∥ within 10 %, λ2 within 25 %.
"""

import numpy as np
import pytest

from fricxr.surface import fit_bifractal, hdc, level, synthetic_profile
from fricxr.surface.bifractal import bifractal_hdc
from fricxr.surface.synthetic import _calibrated, _design

TABLE1 = {
    "granite": dict(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93.0e-6),
    "asphalt": dict(D1=2.39, D2=2.09, xi_perp=430e-6, xi_par=1440e-6, lambda2=332e-6),
}
SAMPLING = {"granite": (2**18, 2e-6, 4), "asphalt": (2**18, 5e-6, 4)}
TOL = {"D1": 0.03, "D2": 0.03, "xi_perp": 0.10, "xi_par": 0.10, "lambda2": 0.25}
#: tolerances of the two fixed seeds, from the seed-to-seed spread sigma measured over seeds 11, 12, 20-25
#: (8 seeds; granite / asphalt sigma: D1 0.011/0.011, D2 0.0009/0.0014, xi_perp 0.032/0.009,
#: xi_par 0.025/0.028, lambda2 0.022/0.029): about 4 sigma, and at most the issue's tolerances above
FAST_TOL = {
    "granite": {"D1": 0.03, "D2": 0.005, "xi_perp": 0.10, "xi_par": 0.10, "lambda2": 0.09},
    "asphalt": {"D1": 0.03, "D2": 0.006, "xi_perp": 0.04, "xi_par": 0.10, "lambda2": 0.12},
}


def _errors(surface, seed):
    truth = TABLE1[surface]
    n, dx, lines = SAMPLING[surface]
    p = level(synthetic_profile(**truth, n=n, dx=dx, seed=seed, lines=lines))
    fit = fit_bifractal(hdc(p))
    err = {}
    for k, v in truth.items():
        got = float(fit[k])
        err[k] = got - v if k.startswith("D") else got / v - 1
    return err


def _check(err, tol=TOL):
    for k, e in err.items():
        assert abs(e) <= tol[k], f"{k}: error {e:+.4f} beyond {tol[k]} ({err})"


@pytest.mark.parametrize("surface", ["granite", "asphalt"])
def test_designed_hdc_follows_the_model(surface):
    truth = TABLE1[surface]
    n, dx, _ = SAMPLING[surface]
    _, _, lags, cz = _design(*truth.values(), n, dx)
    dev = cz / bifractal_hdc(lags, **truth) - 1
    assert np.max(np.abs(dev)) < 0.08
    assert _calibrated(*truth.values(), n, dx)[2] < 0.01   # its fit returns the truth to 1 %


@pytest.mark.parametrize("surface", ["granite", "asphalt"])
@pytest.mark.parametrize("seed", [11, 12])
def test_recovery_fast(surface, seed):
    _check(_errors(surface, seed), FAST_TOL[surface])


@pytest.mark.slow
@pytest.mark.parametrize("surface", ["granite", "asphalt"])
def test_recovery_many_seeds(surface):
    errs = [_errors(surface, seed) for seed in range(20, 30)]
    for e in errs:
        _check(e)
    # and no systematic bias: the mean error is well inside the tolerance
    for k in TOL:
        assert abs(np.mean([e[k] for e in errs])) < TOL[k] / 2
