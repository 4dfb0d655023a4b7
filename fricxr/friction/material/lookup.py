"""The one rule by which both theories read a modulus table: 4-point Lagrange on a uniform ln-omega grid.

The DIK kernel (:mod:`fricxr.friction.dik.kernel`), Persson's kernel (:mod:`fricxr.friction.persson.kernel`)
and the deviation check of a tabulated curve (:mod:`fricxr.friction.material.tabulated`) all look values up
through :func:`interp_uniform`; its compiled twin is ``interp_table`` in :mod:`fricxr.friction._numba`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["interp_uniform"]


def interp_uniform(table, rows, x, x0, h):
    """4-point Lagrange interpolation on a uniform grid (kernel).

    Parameters
    ----------
    table : ndarray, shape (R, K)
        Tabulated values at x0 + k h.
    rows : ndarray of int, shape (P,)
        Table row of each point.
    x : ndarray, shape (P,) or (P, M)
        Abscissae; clamped into the table (end values extrapolate linearly
        from the last cubic).
    """
    K = table.shape[1]
    u = (x - x0) / h
    i = np.clip(np.floor(u).astype(np.intp), 1, K - 3)
    w = u - i
    r = rows if x.ndim == 1 else rows[:, None]
    ym, y0, y1, y2 = table[r, i - 1], table[r, i], table[r, i + 1], table[r, i + 2]
    wm1, w1, w2 = w + 1.0, w - 1.0, w - 2.0
    return (-w * w1 * w2 / 6.0) * ym + (wm1 * w1 * w2 / 2.0) * y0 - (wm1 * w * w2 / 2.0) * y1 + (wm1 * w * w1 / 6.0) * y2
