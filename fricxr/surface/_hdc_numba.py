"""The compiled HDC sums of :mod:`fricxr.surface.hdc` (THEORY.md §2.3, Eq. 2), imported on first use.

Exact direct summation of ``Σ (z_{i+k} - z_i)²`` over the valid pairs of a
line, parallel over blocks of points.  :func:`fricxr.surface.hdc.hdc_sums`
calls :func:`block_sums` only for lines with enough work to win back numba's
start-up (~0.3 s once per process); smaller ones are summed by numpy.
"""

from __future__ import annotations

import threading

import numba
import numpy as np
from numba import prange

# numba's default "workqueue" threading layer must not be entered from two threads at once
# (dask's threaded scheduler would do so); the kernels themselves run in parallel.
_LOCK = threading.Lock()

# Reassociation only: the compiler may split each block's sum over several vector
# accumulators (exact IEEE products and differences, positive terms, so the
# relative error stays below ~(block / accumulators) * 2^-53); no 'nnan', so the
# NaN test of the masked kernel is kept.  Blocks are summed in a fixed order,
# hence the result does not depend on the number of threads.
_FASTMATH = {"reassoc"}


@numba.njit(cache=True, fastmath=_FASTMATH)
def _lag_sum(z, i0, i1, k):  # pragma: no cover - compiled
    """Σ (z[i+k] - z[i])² for i in [i0, i1)."""
    s = 0.0
    for i in range(i0, i1):
        d = z[i + k] - z[i]
        s += d * d
    return s


@numba.njit(cache=True, fastmath=_FASTMATH)
def _lag_sum_masked(z, i0, i1, k):  # pragma: no cover - compiled
    """Σ over the pairs without NaN of (z[i+k] - z[i])² and their number, i in [i0, i1)."""
    s = 0.0
    q = 0
    for i in range(i0, i1):
        d = z[i + k] - z[i]
        ok = d == d
        s += d * d if ok else 0.0
        q += ok
    return s, q


# Lags are taken four at a time: the block's z[i] is loaded once for four
# differences (5 loads per 4 pairs instead of 8), which cuts the CPU time by a
# third; the shorter lags of a group finish their few remaining pairs near the
# end of the line in _lag_sum.

@numba.njit(cache=True, parallel=True, fastmath=_FASTMATH)
def _sums_dense(z, lags, block, order):  # pragma: no cover - compiled
    n = z.size
    nb = (n + block - 1) // block
    K = lags.size
    part = np.zeros((nb, K))
    for t in prange(nb):
        i0 = order[t] * block
        i1 = min(i0 + block, n)
        j = 0
        while j + 4 <= K:
            k0, k1, k2, k3 = lags[j], lags[j + 1], lags[j + 2], lags[j + 3]
            stop = min(i1, n - k3)             # all four lags have their pairs below stop
            if stop <= i0:
                break
            a = z[i0:stop]
            c0 = z[i0 + k0:stop + k0]
            c1 = z[i0 + k1:stop + k1]
            c2 = z[i0 + k2:stop + k2]
            c3 = z[i0 + k3:stop + k3]
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            s3 = 0.0
            for i in range(stop - i0):
                x = a[i]
                d0 = c0[i] - x
                d1 = c1[i] - x
                d2 = c2[i] - x
                d3 = c3[i] - x
                s0 += d0 * d0
                s1 += d1 * d1
                s2 += d2 * d2
                s3 += d3 * d3
            part[t, j] = s0 + _lag_sum(z, stop, min(i1, n - k0), k0)
            part[t, j + 1] = s1 + _lag_sum(z, stop, min(i1, n - k1), k1)
            part[t, j + 2] = s2 + _lag_sum(z, stop, min(i1, n - k2), k2)
            part[t, j + 3] = s3
            j += 4
        while j < K:
            k = lags[j]
            stop = min(i1, n - k)
            if stop <= i0:
                break
            part[t, j] = _lag_sum(z, i0, stop, k)
            j += 1
    return part


@numba.njit(cache=True, parallel=True, fastmath=_FASTMATH)
def _sums_masked(z, lags, block, order):  # pragma: no cover - compiled
    # z holds NaN at dropouts: a pair counts when its difference is not NaN;
    # the select and the integer count vectorise (no branch in the loop).
    n = z.size
    nb = (n + block - 1) // block
    K = lags.size
    part = np.zeros((nb, K))
    cnt = np.zeros((nb, K), np.int64)
    for t in prange(nb):
        i0 = order[t] * block
        i1 = min(i0 + block, n)
        j = 0
        while j + 4 <= K:
            k0, k1, k2, k3 = lags[j], lags[j + 1], lags[j + 2], lags[j + 3]
            stop = min(i1, n - k3)
            if stop <= i0:
                break
            a = z[i0:stop]
            c0 = z[i0 + k0:stop + k0]
            c1 = z[i0 + k1:stop + k1]
            c2 = z[i0 + k2:stop + k2]
            c3 = z[i0 + k3:stop + k3]
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            s3 = 0.0
            q0 = 0
            q1 = 0
            q2 = 0
            q3 = 0
            for i in range(stop - i0):
                x = a[i]
                d0 = c0[i] - x
                d1 = c1[i] - x
                d2 = c2[i] - x
                d3 = c3[i] - x
                ok0 = d0 == d0
                ok1 = d1 == d1
                ok2 = d2 == d2
                ok3 = d3 == d3
                s0 += d0 * d0 if ok0 else 0.0
                s1 += d1 * d1 if ok1 else 0.0
                s2 += d2 * d2 if ok2 else 0.0
                s3 += d3 * d3 if ok3 else 0.0
                q0 += ok0
                q1 += ok1
                q2 += ok2
                q3 += ok3
            r0, n0 = _lag_sum_masked(z, stop, min(i1, n - k0), k0)
            r1, n1 = _lag_sum_masked(z, stop, min(i1, n - k1), k1)
            r2, n2 = _lag_sum_masked(z, stop, min(i1, n - k2), k2)
            part[t, j] = s0 + r0
            part[t, j + 1] = s1 + r1
            part[t, j + 2] = s2 + r2
            part[t, j + 3] = s3
            cnt[t, j] = q0 + n0
            cnt[t, j + 1] = q1 + n1
            cnt[t, j + 2] = q2 + n2
            cnt[t, j + 3] = q3
            j += 4
        while j < K:
            k = lags[j]
            stop = min(i1, n - k)
            if stop <= i0:
                break
            part[t, j], cnt[t, j] = _lag_sum_masked(z, i0, stop, k)
            j += 1
    return part, cnt


def block_sums(line, lags, block, order, dense):
    """Sums [m^2] and pair counts of one line at ``lags`` (all < n), by the dense or the masked kernel."""
    n = line.size
    with _LOCK:
        if dense:
            part = _sums_dense(line, lags, block, order)
            cnt = (n - lags).astype(float)
        else:
            part, cnt_b = _sums_masked(line, lags, block, order)
            cnt = cnt_b.sum(axis=0).astype(float)
    return part.sum(axis=0), cnt


@numba.njit(cache=True, fastmath=True)
def grid_deviation(x, dx):  # pragma: no cover - compiled
    """max |x_i - (x_0 + i dx)| in one vectorised pass (the uniform-grid check of long profiles; x is finite,
    checked by schema.validate before)."""
    dev = 0.0
    x0 = x[0]
    for i in range(x.size):
        dev = max(dev, abs(x[i] - (x0 + i * dx)))
    return dev
