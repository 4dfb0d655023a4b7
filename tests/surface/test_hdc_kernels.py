"""The vectorised HDC kernels: exact against math.fsum on long lines, independent of the
thread count, dropouts (NaN and inf) handled like the plain double sum (THEORY.md §2.3)."""

import math

import numba
import numpy as np
import pytest

from fricxr.surface._hdc_numba import _sums_dense, _sums_masked
from fricxr.surface.hdc import _interleaved, default_lags, hdc_sums

#: relative error allowed against exactly rounded sums (achieved ~4e-16 at 2^18 points)
EXACT = 2e-15


def fsum_hdc(z, k):
    d = z[k:] - z[:-k]
    d = d[np.isfinite(d)]
    return math.fsum((d * d).tolist()), d.size


@pytest.fixture(scope="module")
def long_walk():
    rng = np.random.default_rng(11)
    return np.cumsum(rng.standard_normal(2**18)) * 1e-7 + 0.3   # offset: differences must not care


@pytest.mark.parametrize("small_work", [0, 10**9], ids=["numba", "numpy"])
@pytest.mark.parametrize("dropout", [0.0, 0.05])
def test_exact_on_a_long_line(long_walk, dropout, small_work):
    z = long_walk.copy()
    z[np.random.default_rng(2).random(z.size) < dropout] = np.nan
    lags = default_lags(z.size)
    s, c = hdc_sums(z, lags, small_work=small_work)
    for j in [0, 1, 2, 7, 20, 40, len(lags) - 1]:
        ref, n = fsum_hdc(z, int(lags[j]))
        assert c[j] == n
        assert abs(s[j] / ref - 1) <= EXACT


def test_independent_of_the_thread_count(long_walk):
    z = long_walk.copy()
    lags = default_lags(z.size)
    zn = z.copy()
    zn[::13] = np.nan
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = hdc_sums(z, lags), hdc_sums(zn, lags)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        many = hdc_sums(z, lags), hdc_sums(zn, lags)
    finally:
        numba.set_num_threads(threads)
    for a, b in zip(one, many):
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_masked_kernel_equals_dense_on_finite_data(long_walk):
    z = long_walk[:50000]
    lags = default_lags(z.size)
    order = _interleaved((z.size + 4095) // 4096)
    dense = _sums_dense(z, lags, 4096, order)
    masked, counts = _sums_masked(z, lags, 4096, order)
    assert np.array_equal(dense, masked)            # same arithmetic, no pair dropped
    assert np.array_equal(counts.sum(0), z.size - lags)


@pytest.mark.parametrize("small_work", [0, 10**9], ids=["numba", "numpy"])
def test_infinite_heights_are_dropouts(small_work):
    rng = np.random.default_rng(4)
    z = np.cumsum(rng.standard_normal(5000))
    zi, zn = z.copy(), z.copy()
    zi[[10, 11, 400, 4999]] = [np.inf, -np.inf, np.inf, np.nan]
    zn[[10, 11, 400, 4999]] = np.nan
    lags = np.array([1, 2, 3, 389, 390, 1000])
    si, ci = hdc_sums(zi, lags, small_work=small_work)
    sn, cn = hdc_sums(zn, lags, small_work=small_work)
    assert np.array_equal(si, sn) and np.array_equal(ci, cn)
    assert np.isfinite(zi).sum() == 4996                       # the caller's array is untouched
