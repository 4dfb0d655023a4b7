"""Pairwise matching of isotherms and the shift network (THEORY.md §3.2, steps 1-3).

Kernels on plain numpy arrays.  An isotherm is a :class:`Curve` in log-log
space (x = log10 f, rows of Y = log10 of the matched quantities); the
mismatch of two isotherms at a trial relative shift compares each curve's
points with the other's cubic-spline interpolant (evaluated in Hermite form), for a whole grid of
trial shifts in one vectorised evaluation.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.linalg import solve_banded

from ..errors import ModelError
from ..flags import Flags

#: bit flags of the ``shift_flag`` variable (CF flag_masks / flag_meanings); bit values are stable.
#: ``fixed``: every horizontal shift was given (``fixed=`` or ``wlf=``); ``override``: this one was pinned.
SHIFT_FLAGS = Flags("shift_flag", "shift quality flags",
                    ("at_bound", "no_overlap", "override", "fixed", "poorly_determined", "no_data"))
FLAGS = dict(SHIFT_FLAGS.bits)

#: trial-shift step of the coarse grid search [decades]
GRID_STEP = 0.02


class Curve(NamedTuple):
    """One isotherm in log-log space: sorted log10 frequencies ``x`` (n,), log10 quantities ``Y`` (q, n).

    ``dY`` (q, n) holds the knot slopes of its interpolant: the not-a-knot
    cubic spline for four or more points, the parabola for three, the line
    for two; :meth:`at` evaluates it in Hermite form (vectorised).
    """

    x: np.ndarray
    Y: np.ndarray
    dY: np.ndarray

    def __len__(self):
        return self.x.size

    def at(self, t):
        """The interpolant of every row of Y at ``t`` (any shape, clipped to the data) -> (q, *t.shape)."""
        x = self.x
        t = np.clip(t, x[0], x[-1])
        j = np.clip(np.searchsorted(x, t, side="right") - 1, 0, x.size - 2)
        h = x[j + 1] - x[j]
        u = (t - x[j]) / h
        u2 = u * u
        h01 = u2 * (3.0 - 2.0 * u)
        h10 = h * u * (1.0 - u) ** 2
        h11 = h * u2 * (u - 1.0)
        Y0, Y1 = self.Y[:, j], self.Y[:, j + 1]
        return Y0 + h01 * (Y1 - Y0) + h10 * self.dY[:, j] + h11 * self.dY[:, j + 1]


def spline_slopes(x, Y):
    """Knot slopes (q, n) of the not-a-knot cubic spline through (x, Y) (kernel; parabola/line below 4 points)."""
    n = x.size
    if n < 2:
        return np.zeros_like(Y)
    if n == 2:
        return np.repeat((Y[:, 1:] - Y[:, :1]) / (x[1] - x[0]), 2, axis=1)
    if n == 3:
        return np.gradient(Y, x, axis=1, edge_order=2)
    dx = np.diff(x)
    slope = np.diff(Y, axis=1) / dx
    A = np.zeros((3, n))
    b = np.zeros((n, Y.shape[0]))
    A[1, 1:-1] = 2.0 * (dx[:-1] + dx[1:])
    A[0, 2:] = dx[:-1]
    A[2, :-2] = dx[1:]
    b[1:-1] = (3.0 * (dx[1:, None] * slope[:, :-1].T + dx[:-1, None] * slope[:, 1:].T))
    d0, d1 = x[2] - x[0], x[-1] - x[-3]
    A[1, 0], A[0, 1] = dx[1], d0
    b[0] = ((dx[0] + 2.0 * d0) * dx[1] * slope[:, 0] + dx[0] ** 2 * slope[:, 1]) / d0
    A[1, -1], A[2, -2] = dx[-2], d1
    b[-1] = (dx[-1] ** 2 * slope[:, -2] + (2.0 * d1 + dx[-1]) * dx[-2] * slope[:, -1]) / d1
    return solve_banded((1, 1), A, b, check_finite=False).T


def make_curve(x, Y):
    """A :class:`Curve` from sorted x (n,) and Y (q, n)."""
    return Curve(x, Y, spline_slopes(x, Y))


def curves(log_f, log_quantities):
    """Per-isotherm :class:`Curve` from log10 f (nT, nf) or (nf,) and log10 quantities (q, nT, nf).

    Only points finite in every quantity (and in frequency) are kept.
    """
    Yall = np.asarray(log_quantities, dtype=float)
    lf = np.broadcast_to(np.asarray(log_f, dtype=float), Yall.shape[1:])
    out = []
    for k in range(Yall.shape[1]):
        Y = Yall[:, k]
        ok = np.all(np.isfinite(Y), axis=0) & np.isfinite(lf[k])
        order = np.argsort(lf[k][ok])
        out.append(make_curve(lf[k][ok][order], Y[:, ok][:, order]))
    return out


class PairShift(NamedTuple):
    """Result of :func:`pair_shift`: relative shift, its stderr, rms mismatch, residual count, flag bits."""

    d: float
    stderr: float
    rms: float
    count: int
    flag: int


def pair_mismatch(a, b, d, vshift=None):
    """Mean squared log-log mismatch of isotherm ``b`` shifted by ``d`` decades onto isotherm ``a``.

    Parameters
    ----------
    a, b : Curve
        Sorted log10 frequencies ``x`` (n,) and log10 quantities ``Y`` (q, n).
    d : array_like (G,)
        Trial relative shifts s_b - s_a [decades].
    vshift : ndarray (q,), optional
        Vertical offset of b relative to a [decades], subtracted from b.

    Returns
    -------
    F : ndarray (G,)
        Mean squared mismatch over all overlapping points (inf without overlap).
    count : ndarray (G,)
        Number of residuals entering F.
    """
    d = np.atleast_1d(np.asarray(d, dtype=float))
    vs = 0.0 if vshift is None else np.asarray(vshift, dtype=float)[:, None, None]
    Xb = b.x[None, :] + d[:, None]
    Xa = a.x[None, :] - d[:, None]
    mb = (Xb >= a.x[0]) & (Xb <= a.x[-1])
    ma = (Xa >= b.x[0]) & (Xa <= b.x[-1])
    rb = (b.Y[:, None, :] - vs) - a.at(Xb)
    ra = a.Y[:, None, :] - (b.at(Xa) - vs)
    ss = (np.where(mb, rb, 0.0) ** 2).sum(axis=(0, 2)) + (np.where(ma, ra, 0.0) ** 2).sum(axis=(0, 2))
    count = a.Y.shape[0] * (mb.sum(-1) + ma.sum(-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        F = np.where(count > 0, ss / np.maximum(count, 1), np.inf)
    return F, count


def _vertex(t, F):
    """Abscissa of the parabola through three points (t0 < t1 < t2), or t1 when it is not convex."""
    (t0, t1, t2), (f0, f1, f2) = t, F
    den = (t0 - t1) * (f2 - f1) + (t2 - t1) * (f0 - f1)
    if not np.all(np.isfinite(F)) or den >= 0:
        return t1
    num = (t0 - t1) ** 2 * (f2 - f1) - (t2 - t1) ** 2 * (f0 - f1)
    return float(np.clip(t1 + 0.5 * num / den, t0, t2))


def _curvature(t, F):
    """Second derivative of the least-squares parabola through (t, F)."""
    V = np.stack([np.ones_like(t), t, t * t], axis=1)
    coef, *_ = np.linalg.lstsq(V, F, rcond=None)
    return 2.0 * coef[2]


def pair_shift(a, b, *, bounds=(-np.inf, np.inf), min_overlap=0.3, step=GRID_STEP, vshift=None) -> PairShift:
    """Optimal relative shift d = s_b - s_a of two isotherms (THEORY.md §3.2, step 2).

    A grid search with ``step`` decades over every shift that keeps an
    overlap of ``min_overlap`` decades (and inside ``bounds``), refined on two
    successively ten times finer grids and by a parabola through the three
    best points.  The
    standard error follows from the curvature of the mismatch at the minimum,
    sigma^2 = 2 F0 / (n F'').

    Returns
    -------
    PairShift
        ``d`` [decades], ``stderr`` [decades], ``rms`` (root mean squared
        mismatch at the optimum [decades]), ``count``, ``flag`` (FLAGS bits);
        ``d = nan`` when the curves cannot overlap by ``min_overlap``.
    """
    xa, xb = a.x, b.x
    if not (len(xa) >= 2 and len(xb) >= 2):
        return PairShift(np.nan, np.nan, np.nan, 0, FLAGS["no_overlap"])
    lo = max(xa[0] - xb[-1] + min_overlap, bounds[0])
    hi = min(xa[-1] - xb[0] - min_overlap, bounds[1])
    if lo > hi:
        return PairShift(np.nan, np.nan, np.nan, 0, FLAGS["no_overlap"])
    n = max(3, int(np.ceil((hi - lo) / step)) + 1)
    grid = np.linspace(lo, hi, n)
    h = grid[1] - grid[0]
    F, _ = pair_mismatch(a, b, grid, vshift)
    k = int(np.argmin(F))
    lo_f, hi_f = grid[max(k - 1, 0)], grid[min(k + 1, n - 1)]
    for _ in range(2):              # two zooms by 10, to 1e-3 of the grid step
        fine = np.linspace(lo_f, hi_f, 21)
        Ff, _ = pair_mismatch(a, b, fine, vshift)
        j = int(np.clip(np.argmin(Ff), 1, fine.size - 2))
        lo_f, hi_f = fine[j - 1], fine[j + 1]
    d0 = _vertex(fine[j - 1:j + 2], Ff[j - 1:j + 2])
    hh = max(h, 0.02)
    pts = d0 + hh * np.array([0.0, -2.0, -1.0, 1.0, 2.0])
    Fp, cp = pair_mismatch(a, b, pts, vshift)
    if Fp[0] > Ff.min():            # the parabola vertex fell between worse points: keep the grid optimum
        d0 = float(fine[int(np.argmin(Ff))])
        pts = d0 + hh * np.array([0.0, -2.0, -1.0, 1.0, 2.0])
        Fp, cp = pair_mismatch(a, b, pts, vshift)
    F0, c0 = float(Fp[0]), int(cp[0])
    inside = (pts >= lo) & (pts <= hi) & np.isfinite(Fp)
    curv = _curvature(pts[inside] - d0, Fp[inside]) if inside.sum() >= 3 else np.nan
    noise = max(F0, 1e-8)
    stderr = float(np.sqrt(2.0 * noise / (max(c0, 1) * curv))) if np.isfinite(curv) and curv > 0 else np.inf
    flag = 0
    tol = 1.5 * h
    if d0 - lo < tol or hi - d0 < tol:
        at_user = (d0 - bounds[0] < tol) or (bounds[1] - d0 < tol)
        flag |= FLAGS["at_bound"] if at_user else FLAGS["no_overlap"]
    return PairShift(float(d0), stderr, float(np.sqrt(F0)), c0, flag)


def reference_weights(temps, tref):
    """Weights w (nT,) with s(T_ref) = w @ s (cubic-spline interpolation over temperature)."""
    t = np.asarray(temps, dtype=float)
    if not (t.min() - 1e-9 <= tref <= t.max() + 1e-9):
        raise ModelError(
            f"shift_factors: reference_temperature={tref} degC lies outside the measured temperatures "
            f"[{t.min():.4g}, {t.max():.4g}] degC; choose one inside, or shift afterwards with a fitted WLF law "
            "(fricxr.dma.rereference).")
    hit = np.isclose(t, tref, atol=1e-9)
    w = np.zeros(t.size)
    if hit.any():
        w[np.argmax(hit)] = 1.0
        return w
    order = np.argsort(t)
    if t.size < 4:
        w[order] = np.interp(tref, t[order], np.eye(t.size))
        return w
    w[order] = CubicSpline(t[order], np.eye(t.size))(tref)
    return w


def solve_network(n, pairs, tref_weights, pinned=None):
    """Weighted least-squares shifts from pair constraints (THEORY.md §3.2, step 3).

    Parameters
    ----------
    n : int
        Number of isotherms.
    pairs : list of (i, j, d, stderr)
        Constraints s_j - s_i = d with standard error ``stderr``.
    tref_weights : ndarray (n,)
        Row expressing s(T_ref) = 0.
    pinned : dict {index: value}, optional
        Hard constraints s_k = value (the user's overrides).

    Returns
    -------
    s, stderr : ndarray (n,)
    """
    pinned = pinned or {}
    big = 1e8
    m = len(pairs) + 1 + len(pinned)
    A = np.zeros((m, n))
    rhs = np.zeros(m)
    w = np.full(m, big)
    for r, (i, j, d, se) in enumerate(pairs):
        A[r, j], A[r, i], rhs[r], w[r] = 1.0, -1.0, d, 1.0 / se
    A[len(pairs)] = tref_weights
    for r, (k, v) in enumerate(pinned.items(), start=len(pairs) + 1):
        A[r, k], rhs[r] = 1.0, v
    A *= w[:, None]
    rhs *= w
    s, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    try:
        se = np.sqrt(np.clip(np.diag(np.linalg.pinv(A.T @ A)), 0, None))
    except np.linalg.LinAlgError:
        se = np.full(n, np.nan)
    return s, se


__all__ = ["Curve", "curves", "make_curve", "spline_slopes", "PairShift", "pair_mismatch", "pair_shift", "reference_weights", "solve_network",
           "SHIFT_FLAGS", "FLAGS", "GRID_STEP"]
