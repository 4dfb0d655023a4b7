"""Closed loop on the virtual laboratory: the bands cover the generating curve at their nominal rates.

Noise (3 %, as the virtual lab's) is redrawn on the generating S4K/granite wet and dry curves, each
replicate is fitted (b, tau0, vc with standard errors and correlations) and its parameter uncertainty
propagated; the fraction of (replicate, velocity) points where the band holds the generating curve is
compared with 68 % and 95 %.
"""

import pytest

from .conftest import coverage


def test_coverage_reduced(truth):
    """Fast version: 12 replicates (the estimate itself scatters by ~±12 points at this size)."""
    cov = coverage(truth, replicates=12, draws=100, seed=11)
    assert abs(cov[0.68] - 0.68) <= 0.2
    assert abs(cov[0.95] - 0.95) <= 0.12


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2])
def test_coverage_nominal(truth, seed):
    """>= 50 redraws: both bands within ±10 points of their nominal coverage."""
    cov = coverage(truth, replicates=60, draws=400, seed=seed)
    assert abs(cov[0.68] - 0.68) <= 0.10, cov
    assert abs(cov[0.95] - 0.95) <= 0.10, cov
