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
from scipy.linalg import solve_banded

from ..errors import ModelError
from ..flags import Flags

#: bit flags of the ``shift_flag`` variable (CF flag_masks / flag_meanings); bit values are stable.
#: ``fixed``: every horizontal shift was given (``fixed=`` or ``fixed_wlf=``); ``override``: this one was pinned.
SHIFT_FLAGS = Flags("shift_flag", "shift quality flags",
                    ("at_bound", "no_overlap", "override", "fixed", "poorly_determined", "no_data"))

#: trial-shift step of the coarse grid search [decades]; three zooms refine it 1000-fold
#: resolution of the curvature (stderr) and bound tests [decades]
FINE_STEP = 0.02
GRID_STEP = 0.1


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


def curves(log_f, log_quantities, slopes=True):
    """Per-isotherm :class:`Curve` from log10 f (nT, nf) or (nf,) and log10 quantities (q, nT, nf).

    Only points finite in every quantity (and in frequency) are kept; without
    ``slopes`` the spline slopes are left zero (for uses that need the points only).
    """
    Yall = np.asarray(log_quantities, dtype=float)
    lf = np.broadcast_to(np.asarray(log_f, dtype=float), Yall.shape[1:])
    out = []
    for k in range(Yall.shape[1]):
        Y = Yall[:, k]
        ok = np.all(np.isfinite(Y), axis=0) & np.isfinite(lf[k])
        order = np.argsort(lf[k][ok])
        x, Yk = lf[k][ok][order], Y[:, ok][:, order]
        out.append(make_curve(x, Yk) if slopes else Curve(x, Yk, np.zeros_like(Yk)))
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

    The one-pair reference of :func:`batch_mismatch` (which the shift search uses; the
    tests check that both agree).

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


#: offset between curves in the flattened search keys of a CurveSet [decades]; far beyond any log10 f
_KEY_OFFSET = 1.0e4


class CurveSet(NamedTuple):
    """Curves padded to one length for batched evaluation: x (nC, N) padded with +inf, Y and dY (q, nC, N)."""

    x: np.ndarray
    Y: np.ndarray
    dY: np.ndarray
    n: np.ndarray       #: number of points of each curve (nC,)
    keys: np.ndarray    #: x + k * offset flattened (sorted), padding just below the next curve's keys


def curve_set(cs):
    """Pad a list of :class:`Curve` into a :class:`CurveSet`."""
    N = max(2, max(len(c) for c in cs))
    q = cs[0].Y.shape[0]
    x = np.full((len(cs), N), np.inf)
    Y = np.zeros((q, len(cs), N))
    dY = np.zeros((q, len(cs), N))
    for k, c in enumerate(cs):
        x[k, :len(c)], Y[:, k, :len(c)], dY[:, k, :len(c)] = c.x, c.Y, c.dY
    base = _KEY_OFFSET * np.arange(len(cs))[:, None]
    keys = (np.where(np.isfinite(x), x, 0.5 * _KEY_OFFSET) + base).ravel()
    return CurveSet(x, Y, dY, np.array([len(c) for c in cs]), keys)


def _ends(cs, c):
    """First and last abscissa of curves ``c``."""
    return cs.x[c, 0], cs.x[c, np.maximum(cs.n[c] - 1, 0)]


def _interp_set(cs, c, t):
    """Interpolants of curves ``c`` (P,) at ``t`` (P, G, M), clipped to each curve's range -> (q, P, G, M)."""
    first, last = _ends(cs, c)
    tc = np.minimum(np.maximum(t, first[:, None, None]), last[:, None, None])
    N = cs.x.shape[1]
    base = c[:, None, None]
    j = np.searchsorted(cs.keys, tc + _KEY_OFFSET * base, side="right") - 1 - N * base
    j = np.minimum(np.maximum(j, 0), np.maximum(cs.n[c] - 2, 0)[:, None, None])
    flat = (j + N * base).ravel()                 # one flat index into the padded rows, gathered by take
    flat1 = flat + 1
    xs = cs.x.ravel()
    x0 = xs.take(flat).reshape(j.shape)
    h = xs.take(flat1).reshape(j.shape) - x0
    u = (tc - x0) / h
    u2 = u * u
    q = cs.Y.shape[0]
    Ys, dYs = cs.Y.reshape(q, -1), cs.dY.reshape(q, -1)
    shape = (q,) + j.shape
    Y0, Y1 = Ys.take(flat, axis=1).reshape(shape), Ys.take(flat1, axis=1).reshape(shape)
    return (Y0 + u2 * (3.0 - 2.0 * u) * (Y1 - Y0) + h * u * (1.0 - u) ** 2 * dYs.take(flat, axis=1).reshape(shape)
            + h * u2 * (u - 1.0) * dYs.take(flat1, axis=1).reshape(shape))


def batch_mismatch(cs, I, J, D):
    """Mean squared mismatch F (P, G) and residual count of curve J[p] shifted by D[p, g] onto curve I[p].

    Each curve's points are compared with the other's interpolant where they
    overlap (THEORY.md §3.2, step 2); F is inf without overlap.
    """
    fa, la = _ends(cs, I)
    fb, lb = _ends(cs, J)
    Xb = cs.x[J][:, None, :] + D[:, :, None]                           # (P, G, N)
    Xa = cs.x[I][:, None, :] - D[:, :, None]
    mb = (Xb >= fa[:, None, None]) & (Xb <= la[:, None, None])         # padding (inf) never inside
    ma = (Xa >= fb[:, None, None]) & (Xa <= lb[:, None, None])
    rb = cs.Y[:, J][:, :, None, :] - _interp_set(cs, I, np.where(mb, Xb, fa[:, None, None]))
    ra = cs.Y[:, I][:, :, None, :] - _interp_set(cs, J, np.where(ma, Xa, fb[:, None, None]))
    ss = (np.where(mb, rb, 0.0) ** 2).sum(axis=(0, 3)) + (np.where(ma, ra, 0.0) ** 2).sum(axis=(0, 3))
    count = cs.Y.shape[0] * (mb.sum(-1) + ma.sum(-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, ss / np.maximum(count, 1), np.inf), count


def _vertices(t, F):
    """Abscissae (P,) of the parabolas through three points per row (t0 < t1 < t2); t1 where not convex."""
    (t0, t1, t2), (f0, f1, f2) = t.T, F.T
    den = (t0 - t1) * (f2 - f1) + (t2 - t1) * (f0 - f1)
    num = (t0 - t1) ** 2 * (f2 - f1) - (t2 - t1) ** 2 * (f0 - f1)
    ok = np.all(np.isfinite(F), axis=1) & (den < 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        v = np.clip(t1 + 0.5 * num / np.where(ok, den, -1.0), t0, t2)
    return np.where(ok, v, t1)


def _curvatures(t, F, use):
    """Second derivatives (P,) of least-squares parabolas through the ``use``d points of each row; NaN below 3."""
    w = use.astype(float)
    V = np.stack([np.ones_like(t), t, t * t], axis=-1) * w[..., None]        # (P, M, 3)
    A = np.einsum("pmi,pmj->pij", V, V) + 1e-300 * np.eye(3)
    rhs = np.einsum("pmi,pm->pi", V, np.where(use, F, 0.0) * w)
    ok = use.sum(1) >= 3
    coef = np.full((t.shape[0], 3), np.nan)
    if ok.any():
        coef[ok] = np.linalg.solve(A[ok], rhs[ok][..., None])[..., 0]
    return 2.0 * coef[:, 2]


def _zoom(D, F, n=21):
    """Finer grids (P, n) spanning the neighbours of each row's best point."""
    k = np.argmin(F, axis=1)
    rows = np.arange(D.shape[0])
    lo = D[rows, np.maximum(k - 1, 0)]
    hi = D[rows, np.minimum(k + 1, D.shape[1] - 1)]
    return lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, n)[None, :]


def pair_shifts(cs, pairs, *, bounds=(-np.inf, np.inf), min_overlap=0.3, step=GRID_STEP):
    """Optimal relative shifts of many isotherm pairs at once (THEORY.md §3.2, step 2).

    For each pair (i, j): a grid search with ``step`` decades over every shift
    d = s_j - s_i that keeps an overlap of ``min_overlap`` decades (and lies
    inside ``bounds``), refined on three successively ten times finer grids and
    by a parabola through the three best points; all pairs are evaluated in
    one batched computation per stage.  The standard error follows from the
    curvature of the mismatch at the minimum, sigma^2 = 2 F0 / (n F'').

    Parameters
    ----------
    cs : CurveSet or list of Curve
    pairs : sequence of (i, j)

    Returns
    -------
    list of PairShift
        ``d = nan`` (flag ``no_overlap``) where a pair cannot overlap.
    """
    cs = cs if isinstance(cs, CurveSet) else curve_set(cs)
    I, J = (np.asarray(v, dtype=int) for v in zip(*pairs)) if len(pairs) else (np.zeros(0, int),) * 2
    fa, la = _ends(cs, I)
    fb, lb = _ends(cs, J)
    lo = np.maximum(fa - lb + min_overlap, bounds[0])
    hi = np.minimum(la - fb - min_overlap, bounds[1])
    ok = (cs.n[I] >= 2) & (cs.n[J] >= 2) & (lo <= hi)
    out = [PairShift(np.nan, np.nan, np.nan, 0, SHIFT_FLAGS.bit("no_overlap"))] * len(I)
    if not ok.any():
        return out
    I, J, lo, hi = I[ok], J[ok], lo[ok], hi[ok]
    G = max(3, int(np.ceil(np.max(hi - lo) / step)) + 1)
    D = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, G)[None, :]
    F, _ = batch_mismatch(cs, I, J, D)
    for _ in range(3):                           # three zooms by 10, to 1e-4 decades
        D = _zoom(D, F)
        F, _ = batch_mismatch(cs, I, J, D)
    rows = np.arange(I.size)
    j = np.clip(np.argmin(F, axis=1), 1, D.shape[1] - 2)
    d0 = _vertices(np.stack([D[rows, j - 1], D[rows, j], D[rows, j + 1]], 1),
                   np.stack([F[rows, j - 1], F[rows, j], F[rows, j + 1]], 1))
    hh = FINE_STEP * np.broadcast_to(np.array([0.0, -2.0, -1.0, 1.0, 2.0]), (I.size, 5))
    Fp, cp = batch_mismatch(cs, I, J, d0[:, None] + hh)
    worse = Fp[:, 0] > F.min(axis=1)             # the vertex fell between worse points: keep the grid optimum
    if worse.any():
        d0 = np.where(worse, D[rows, np.argmin(F, axis=1)], d0)
        Fp, cp = batch_mismatch(cs, I, J, d0[:, None] + hh)
    pts = d0[:, None] + hh
    use = (pts >= lo[:, None]) & (pts <= hi[:, None]) & np.isfinite(Fp)
    curv = _curvatures(hh, Fp, use)
    noise = np.maximum(Fp[:, 0], 1e-8)
    with np.errstate(invalid="ignore", divide="ignore"):
        stderr = np.where(np.isfinite(curv) & (curv > 0),
                          np.sqrt(2.0 * noise / (np.maximum(cp[:, 0], 1) * np.where(curv > 0, curv, 1.0))), np.inf)
    tol = 1.5 * FINE_STEP
    edge = (d0 - lo < tol) | (hi - d0 < tol)
    at_user = (d0 - bounds[0] < tol) | (bounds[1] - d0 < tol)
    flag = np.where(edge, np.where(at_user, SHIFT_FLAGS.bit("at_bound"), SHIFT_FLAGS.bit("no_overlap")), 0)
    for r, p in enumerate(np.flatnonzero(ok)):
        out[p] = PairShift(float(d0[r]), float(stderr[r]), float(np.sqrt(Fp[r, 0])), int(cp[r, 0]), int(flag[r]))
    return out


def pair_shift(a, b, *, bounds=(-np.inf, np.inf), min_overlap=0.3, step=GRID_STEP, vshift=None) -> PairShift:
    """Optimal relative shift d = s_b - s_a of two isotherms (:func:`pair_shifts` for one pair).

    ``vshift`` (q,) is a vertical offset of b relative to a [decades], subtracted from b.

    Returns
    -------
    PairShift
        ``d`` [decades], ``stderr`` [decades], ``rms`` (root mean squared
        mismatch at the optimum [decades]), ``count``, ``flag`` (SHIFT_FLAGS bits);
        ``d = nan`` when the curves cannot overlap by ``min_overlap``.
    """
    if vshift is not None:
        b = Curve(b.x, b.Y - np.asarray(vshift, dtype=float)[:, None], b.dY)
    return pair_shifts([a, b], [(0, 1)], bounds=bounds, min_overlap=min_overlap, step=step)[0]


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
    if t.size < 4:   # two or three temperatures: linear between them (np.interp per basis vector; it takes 1-D only)
        w[order] = [np.interp(tref, t[order], basis) for basis in np.eye(t.size)]
        return w
    from scipy.interpolate import CubicSpline   # on use: scipy.interpolate costs 0.15 s at import

    w[order] = CubicSpline(t[order], np.eye(t.size))(tref)
    return w


def spline_at(temps, values, targets):
    """``values`` given at ``temps`` interpolated at each of ``targets`` by :func:`reference_weights`
    (the cubic spline the shift-factor stage uses; exact at the tabulated temperatures)."""
    t, v = np.asarray(temps, dtype=float), np.asarray(values, dtype=float)
    return np.array([reference_weights(t, float(x)) @ v for x in np.ravel(targets)]).reshape(np.shape(targets))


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
        se = np.sqrt(np.clip(np.diag(np.linalg.pinv(np.einsum("mi,mj->ij", A, A))), 0, None))
    except np.linalg.LinAlgError:
        se = np.full(n, np.nan)
    return s, se


__all__ = ["Curve", "curves", "make_curve", "spline_slopes", "spline_at", "CurveSet", "curve_set", "batch_mismatch", "PairShift",
           "pair_mismatch", "pair_shift", "pair_shifts", "reference_weights", "solve_network",
           "SHIFT_FLAGS", "GRID_STEP"]
