"""The vectorised root solves of the DIK model (THEORY.md §4.3, §4.6 steps 2 and 5).

The load balance ln F_3/2(t) = target is solved by a safeguarded Newton iteration, Eq. (11)
Psi(lambda) = B(lambda) for lambda_min by a scan in ln lambda and Illinois regula falsi on each
bracket.  Flat arrays of P independent points, SI inside, no xarray; the compiled twin of
:func:`solve_cutoff` is ``solve_cutoff_nb`` in :mod:`fricxr.friction._numba`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["solve_load_balance", "solve_cutoff"]


def solve_load_balance(log_target, gw, *, tol=1e-12, maxiter=40):
    """Solve ln F_3/2(t) = log_target for t (THEORY.md §4.6 step 2), vectorised.

    Returns (t, outside) where ``outside`` marks targets outside the bracket
    [gw.t_low, gw.t_high] (t is clamped to the bracket there).
    """
    lo, hi = gw.t_low, gw.t_high
    f_lo, f_hi = gw.log32(np.array([lo]))[0][0], gw.log32(np.array([hi]))[0][0]
    outside = (log_target > f_lo) | (log_target < f_hi) | ~np.isfinite(log_target)
    lt = np.where(outside, np.clip(np.nan_to_num(log_target, nan=f_lo), f_hi, f_lo), log_target)
    t = np.clip(gw.start(lt), lo, hi)
    a = np.full_like(t, lo)
    b = np.full_like(t, hi)
    active = ~outside
    for _ in range(maxiter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        ti = t[idx]
        lf32, slope = gw.log32(ti)
        h = lf32 - lt[idx]
        # bracket update: h decreasing in t
        a[idx] = np.where(h > 0, ti, a[idx])
        b[idx] = np.where(h <= 0, ti, b[idx])
        with np.errstate(divide="ignore", invalid="ignore"):
            tn = ti - h / slope
        bad = ~np.isfinite(tn) | (tn <= a[idx]) | (tn >= b[idx])
        tn = np.where(bad, 0.5 * (a[idx] + b[idx]), tn)
        step = np.abs(tn - ti)
        t[idx] = tn
        active[idx] = step > tol
    t = np.where(outside, np.where(log_target > f_lo, lo, hi), t)
    return t, outside


def _illinois(fun, a, fa, b, fb, tol, maxiter=200):
    """Vectorised Illinois regula falsi on brackets with fa <= 0 < fb; returns the roots."""
    c = 0.5 * (a + b)
    side = np.zeros(a.shape, dtype=np.int8)
    active = np.ones(a.shape, dtype=bool)
    c_prev = np.full_like(a, np.inf)
    for _ in range(maxiter):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        ai, bi, fai, fbi = a[idx], b[idx], fa[idx], fb[idx]
        den = fbi - fai
        ci = np.where(den != 0, (ai * fbi - bi * fai) / np.where(den != 0, den, 1.0), 0.5 * (ai + bi))
        ci = np.where((ci <= np.minimum(ai, bi)) | (ci >= np.maximum(ai, bi)), 0.5 * (ai + bi), ci)
        fc = fun(ci, idx)
        pos = fc > 0
        s_i = side[idx]
        # replace the end with the same sign as fc; halve the other end's value if it is retained twice
        b[idx] = np.where(pos, ci, bi)
        fb[idx] = np.where(pos, fc, np.where(s_i == 1, fbi * 0.5, fbi))
        a[idx] = np.where(pos, ai, ci)
        fa[idx] = np.where(pos, np.where(s_i == -1, fai * 0.5, fai), fc)
        side[idx] = np.where(pos, -1, 1)
        done = (np.abs(ci - c_prev[idx]) <= tol) | (fc == 0) | (np.abs(b[idx] - a[idx]) <= tol)
        c[idx] = ci
        c_prev[idx] = ci
        active[idx] = ~done
    return c


def solve_cutoff(log_B0, modulus, ln_wfac, ln_xi, ln_l2, D1, D2, ln_floor, *, per_decade=20, tol=1e-12):
    """Solve Eq. (11) Psi(lambda) = B(lambda) for lambda_min (THEORY.md §4.3, §4.6 step 5).

    g(u) = ln Psi(e^u) - ln B(e^u), u = ln lambda, with
    ln B(u) = log_B0 + ln|E*(2 pi v e^-u)| - ln|E*(2 pi v/xi_par)|.

    Parameters
    ----------
    log_B0 : ndarray (P,)
        ln[0.09 pi (xi_perp/xi_par) n_s F_0(t) / (s^a F_3/2(t_s))].
    modulus : Modulus
    ln_wfac : ndarray (P,)
        ln(2 pi v) so that ln omega = ln_wfac - u.
    ln_xi, ln_l2, D1, D2, ln_floor : ndarray (P,)

    Returns
    -------
    u_min : ndarray
        ln lambda_min.
    flags : dict of bool arrays
        lambda_min_at_xi_par, lambda_min_at_floor, multiple_roots.
    """
    P = log_B0.size
    ln_E_xi = modulus.log_abs(ln_wfac - ln_xi)

    def g(u, idx):
        lpsi = np.where(u < _col(ln_l2, idx, u), _lpsi_micro(u, idx), _lpsi_meso(u, idx))
        lb = (log_B0[idx] if u.ndim == 1 else log_B0[idx][:, None])
        le = modulus.log_abs((ln_wfac[idx] if u.ndim == 1 else ln_wfac[idx][:, None]) - u, idx)
        lexi = ln_E_xi[idx] if u.ndim == 1 else ln_E_xi[idx][:, None]
        return lpsi - lb - le + lexi

    def _col(arr, idx, u):
        return arr[idx] if u.ndim == 1 else arr[idx][:, None]

    def _lpsi_meso(u, idx):
        return (3 * _col(D1, idx, u) - 6) * (u - _col(ln_xi, idx, u))

    def _lpsi_micro(u, idx):
        l2 = _col(ln_l2, idx, u)
        return (3 * _col(D1, idx, u) - 6) * (l2 - _col(ln_xi, idx, u)) + (3 * _col(D2, idx, u) - 6) * (u - l2)

    g_top = -log_B0  # Psi(xi) = 1, e(xi) = 1
    at_xi = g_top <= 0
    du = np.log(10.0) / per_decade
    n_nodes = int(np.ceil(np.max(ln_xi - ln_floor) / du)) + 1
    all_idx = np.arange(P)
    k = np.arange(n_nodes)
    u_grid = np.maximum(ln_xi[:, None] - k[None, :] * du, ln_floor[:, None])
    G = np.empty((P, n_nodes))
    step = max(1, 2_000_000 // n_nodes)
    for s in range(0, P, step):
        G[s:s + step] = g(u_grid[s:s + step], all_idx[s:s + step])
    G[:, 0] = g_top
    neg = G <= 0
    # first node (from xi_par downwards) where g <= 0 -> bracket [u_k, u_{k-1}]
    first = np.argmax(neg, axis=1)
    has_root = neg.any(axis=1) & ~at_xi
    at_floor = ~has_root & ~at_xi
    changes = np.sum(neg[:, 1:] != neg[:, :-1], axis=1)
    multiple = changes > 1
    u_min = np.where(at_xi, ln_xi, ln_floor)
    idx = np.flatnonzero(has_root)
    if idx.size:
        kk = first[idx]
        a = u_grid[idx, kk].copy()
        b = u_grid[idx, kk - 1].copy()
        fa = G[idx, kk].copy()
        fb = G[idx, kk - 1].copy()
        exact = fa == 0
        root = _illinois(lambda u, j: g(u, idx[j]), a, fa, b, fb, tol)
        u_min[idx] = np.where(exact, a, root)
    return u_min, {"lambda_min_at_xi_par": at_xi, "lambda_min_at_floor": at_floor, "multiple_roots": multiple & has_root}
