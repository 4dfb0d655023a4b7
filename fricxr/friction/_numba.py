"""Compiled (numba) loops of the friction models, used where a problem is large enough to pay for them.

The DIK kernel's two hot loops (THEORY.md §4.6 step 5, §5), the Prony modulus
table, the empirical Greenwood-Williamson integrals and Persson's table
look-ups.  Same mathematics as the numpy versions in
:mod:`fricxr.friction.dik.kernel`, :mod:`~fricxr.friction.material.tables` and
:mod:`~fricxr.friction.persson.kernel` (which stay as the reference and run
small problems); each point is handled independently, so the per-point node
counts can adapt to the point's frequency range.  Every kernel is
``njit(cache=True)``: compiled once per machine, loaded from the cache in
later processes.  This module is imported only when a compiled loop is
needed (or by :func:`fricxr.warm_up`).
"""

from __future__ import annotations

import math
import threading

import numpy as np
from numba import njit, prange

#: the DIK loops run in parallel over points (``prange``; every point independent, so the results do not
#: depend on the number of threads); numba's default "workqueue" threading layer must not be entered from
#: two threads at once (dask's threaded scheduler would), so callers hold this lock around them
LOCK = threading.Lock()


@njit(cache=True, inline="always")
def interp_table(tab, row, x, x0, h):
    """Four-point (cubic Lagrange) interpolation of row ``row`` of a table on the uniform grid x0 + k h."""
    K = tab.shape[1]
    u = (x - x0) / h
    i = int(math.floor(u))
    if i < 1:
        i = 1
    elif i > K - 3:
        i = K - 3
    w = u - i
    wm1 = w + 1.0
    w1 = w - 1.0
    w2 = w - 2.0
    return ((-w * w1 * w2 / 6.0) * tab[row, i - 1] + (wm1 * w1 * w2 / 2.0) * tab[row, i]
            - (wm1 * w * w2 / 2.0) * tab[row, i + 1] + (wm1 * w * w1 / 6.0) * tab[row, i + 2])


@njit(cache=True)
def hysteresis_integral_nb(ln_wmin, ln_w2, ln_wmax, ln_S0, beta1, beta2, rows, ln_aT, tab_loss, x0, h,
                           per_decade):
    """Bracket of Eq. (9) [Pa/s] by composite Simpson in ln(omega) with omega2 as a node."""
    P = ln_wmin.shape[0]
    out = np.zeros(P)
    ln10 = math.log(10.0)
    for p in range(P):
        lo = ln_wmin[p]
        lw2 = ln_w2[p]
        mid = min(lw2, ln_wmax[p])
        hi = ln_wmax[p]
        ls0, b1, b2, row, laT = ln_S0[p], beta1[p], beta2[p], rows[p], ln_aT[p]
        total = 0.0
        for seg in range(2):
            a = lo if seg == 0 else mid
            b = mid if seg == 0 else hi
            width = b - a
            if width <= 0.0:
                continue
            m = int(math.ceil(per_decade * width / ln10))
            if m < 8:
                m = 8
            if m % 2 == 1:
                m += 1
            hs = width / m
            acc = 0.0
            for k in range(m + 1):
                u = a + k * hs
                if seg == 0:
                    lns = ls0 - b1 * (u - lo)
                else:
                    lns = ls0 - b1 * (lw2 - lo) - b2 * (u - lw2)
                f = math.exp(2.0 * u + interp_table(tab_loss, row, u + laT, x0, h) + lns)
                if k == 0 or k == m:
                    wk = 1.0
                elif k % 2 == 1:
                    wk = 4.0
                else:
                    wk = 2.0
                acc += wk * f
            total += acc * hs / 3.0
        out[p] = total
    return out


@njit(cache=True, inline="always")
def _g(u, lb0, lwf, lxi, ll2, d1, d2, row, tab_abs, x0, h, ln_E_xi):
    """g(u) = ln Psi - ln B of Eq. (11) at u = ln lambda (ln_aT folded into lwf)."""
    if u < ll2:
        lpsi = (3.0 * d1 - 6.0) * (ll2 - lxi) + (3.0 * d2 - 6.0) * (u - ll2)
    else:
        lpsi = (3.0 * d1 - 6.0) * (u - lxi)
    return lpsi - lb0 - interp_table(tab_abs, row, lwf - u, x0, h) + ln_E_xi


@njit(cache=True)
def _cutoff_point(lb0, lwf, lxi, ll2, d1, d2, row, lfloor, tab_abs, x0, h, du, tol):
    """Eq. (11) of one point: (u_min, code) by the downward scan and Illinois regula falsi."""
    ln_E_xi = interp_table(tab_abs, row, lwf - lxi, x0, h)
    g_top = -lb0
    if not g_top > 0.0:
        return lxi, 1
    a = 0.0
    fa = 0.0
    b = lxi
    fb = g_top
    found = False
    changes = 0
    prev_neg = False
    u_prev = lxi
    g_prev = g_top
    k = 1
    while True:
        u = lxi - k * du
        last = False
        if u <= lfloor:
            u = lfloor
            last = True
        gu = _g(u, lb0, lwf, lxi, ll2, d1, d2, row, tab_abs, x0, h, ln_E_xi)
        neg = gu <= 0.0
        if neg != prev_neg:
            changes += 1
        prev_neg = neg
        if neg and not found:
            found = True
            a = u
            fa = gu
            b = u_prev
            fb = g_prev
        g_prev = gu
        u_prev = u
        if last:
            break
        k += 1
    if not found:
        return lfloor, 2
    flag = 32 if changes > 1 else 0
    if fa == 0.0:
        return a, flag
    # Illinois regula falsi on [a, b], g(a) <= 0 < g(b)
    side = 0
    c = a
    c_prev = 1e300
    for _ in range(200):
        den = fb - fa
        c = (a * fb - b * fa) / den if den != 0.0 else 0.5 * (a + b)
        if not (min(a, b) < c < max(a, b)):
            c = 0.5 * (a + b)
        fc = _g(c, lb0, lwf, lxi, ll2, d1, d2, row, tab_abs, x0, h, ln_E_xi)
        if fc > 0.0:
            b = c
            fb = fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a = c
            fa = fc
            if side == 1:
                fb *= 0.5
            side = 1
        if fc == 0.0 or abs(c - c_prev) <= tol or abs(b - a) <= tol:
            break
        c_prev = c
    return c, flag


@njit(cache=True, parallel=True)
def solve_cutoff_nb(log_B0, ln_wfac, ln_xi, ln_l2, D1, D2, ln_floor, rows, ln_aT, tab_abs, x0, h,
                    per_decade, tol):
    """Eq. (11) by a downward scan from xi_par (per_decade nodes) and Illinois regula falsi.

    Returns u_min = ln lambda_min and a code per point: bit 1 lambda_min at xi_par,
    bit 2 at the floor, bit 32 several sign changes (largest root taken).  Parallel over points
    (each independent: the results do not depend on the number of threads).
    """
    P = log_B0.shape[0]
    u_out = np.empty(P)
    code = np.zeros(P, dtype=np.int32)
    du = math.log(10.0) / per_decade
    for p in prange(P):
        u, c = _cutoff_point(log_B0[p], ln_wfac[p] + ln_aT[p], ln_xi[p], ln_l2[p], D1[p], D2[p], rows[p], ln_floor[p],
                             tab_abs, x0, h, du, tol)
        u_out[p] = u
        code[p] = c
    return u_out, code


@njit(cache=True)
def prony_table_nb(omega, tau, g, ge):
    """Storage and loss modulus of R Prony series sharing ``tau`` at frequencies ``omega`` (one pass).

    omega (K,), tau (N,), g (R, N), ge (R,) -> storage, loss (R, K); same sums as
    :func:`fricxr.dma.prony.prony_moduli`.
    """
    R, N = g.shape
    K = omega.shape[0]
    storage = np.empty((R, K))
    loss = np.empty((R, K))
    acc_s = np.empty(R)
    acc_l = np.empty(R)
    for k in range(K):
        for r in range(R):
            acc_s[r] = 0.0
            acc_l[r] = 0.0
        for i in range(N):
            x = omega[k] * tau[i]
            den = 1.0 / (1.0 + x * x)
            xs = x * x * den
            xl = x * den
            for r in range(R):
                acc_s[r] += g[r, i] * xs
                acc_l[r] += g[r, i] * xl
        for r in range(R):
            storage[r, k] = ge[r] + acc_s[r]
            loss[r, k] = acc_l[r]
    return storage, loss


@njit(cache=True)
def empirical_half_orders_nb(x_sorted, grid):
    """F_1/2 and F_3/2 of the empirical distribution of sorted samples at the grid points (THEORY.md §2.9)."""
    N = x_sorted.shape[0]
    K = grid.shape[0]
    f12 = np.zeros(K)
    f32 = np.zeros(K)
    start = 0
    for k in range(K):
        t = grid[k]
        while start < N and x_sorted[start] <= t:
            start += 1
        a12 = 0.0
        a32 = 0.0
        for i in range(start, N):
            d = x_sorted[i] - t
            r = math.sqrt(d)
            a12 += r
            a32 += d * r
        f12[k] = a12 / N
        f32[k] = a32 / N
    return f12, f32


@njit(cache=True)
def lookup_exp_stack_nb(stack, rows, s, s0, hs, out):
    """out[t, p, j] = exp(interp_table(stack[t], rows[p], s[p, j], s0, hs)): several tables, one pass."""
    T = stack.shape[0]
    for p in range(s.shape[0]):
        r = rows[p]
        for j in range(s.shape[1]):
            for t in range(T):
                out[t, p, j] = math.exp(interp_table(stack[t], r, s[p, j], s0, hs))


@njit(cache=True)
def lookup_exp_nb(table, rows, s, s0, hs, out):
    """out[p, j] = exp(interp_table(table, rows[p], s[p, j], s0, hs)) (the angular tables of Persson's theory)."""
    for p in range(s.shape[0]):
        r = rows[p]
        for j in range(s.shape[1]):
            out[p, j] = math.exp(interp_table(table, r, s[p, j], s0, hs))
