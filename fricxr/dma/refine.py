"""Global refinement of all shifts against one smooth master curve per quantity (THEORY.md §3.2, step 3b).

Every point of every isotherm is a residual ``y - M_q(x + s_k) - A_q u_k``:
M_q is a penalised cubic B-spline over reduced log frequency (uniform knots),
``A_q u_k`` the optional vertical law (u_k = 1/T_k - 1/T_ref, Arrhenius).
The spline coefficients are linear and solved for each trial shift vector
(variable projection); shifts and vertical slopes are found by damped
Gauss-Newton with Kaufman's Jacobian and soft-L1 IRLS weights.  The
condition s(T_ref) = 0 enters as a stiff residual.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.linalg import cho_solve_banded, cholesky_banded

#: weight of the s(T_ref) = 0 residual
_STIFF = 1e3


class Refinement(NamedTuple):
    """Result of :meth:`GlobalRefinement.solve`."""

    shifts: np.ndarray            #: log a_T per isotherm (nT,)
    stderr: np.ndarray            #: their standard errors, 0 where not free (nT,)
    slopes: np.ndarray            #: vertical-law slope A per quantity (q,) [K], 0 where not fitted
    slopes_stderr: np.ndarray     #: their standard errors (q,), NaN where not fitted


class _Projection(NamedTuple):
    """Linear part of the model at one trial parameter vector."""

    resid: np.ndarray     # (q, N)
    coefs: np.ndarray     # (q, K)
    basis: "_Basis"       # sparse B-spline design matrix (4 non-zeros per row)
    factor: tuple         # banded Cholesky factor of B'B + P


def uniform_bspline(x, lo, h, n_basis):
    """Dense cubic B-spline design matrix and its d/dx on the uniform knots lo + h k (kernel).

    Basis j is supported on [lo + (j - 3) h, lo + (j + 1) h]; the n_basis
    functions span every cubic spline with breakpoints lo, lo + h, ... on
    [lo, lo + (n_basis - 3) h].  ``x`` is clipped into that interval.
    """
    sparse = _sparse_bspline(x, lo, h, n_basis)
    B = np.zeros((sparse.j.size, n_basis))
    dB = np.zeros((sparse.j.size, n_basis))
    rows = np.arange(sparse.j.size)[:, None]
    cols = sparse.j[:, None] + np.arange(4)
    B[rows, cols] = sparse.vals
    dB[rows, cols] = sparse.ders
    return B, dB


class _Basis(NamedTuple):
    """The design matrix of :func:`uniform_bspline` kept sparse: row n is non-zero in columns j[n] ... j[n] + 3."""

    j: np.ndarray       # first column of each row (N,)
    vals: np.ndarray    # basis values (N, 4)
    ders: np.ndarray    # their d/dx (N, 4)
    K: int

    def gram_banded(self):
        """B'B in upper banded storage with 3 super-diagonals (4, K)."""
        ab = np.zeros((4, self.K))
        for k in range(4):
            for a in range(4 - k):
                ab[3 - k] += np.bincount(self.j + a + k, self.vals[:, a] * self.vals[:, a + k], minlength=self.K)
        return ab

    def rmatmul(self, X):
        """B' X for X (N, m) -> (K, m)."""
        m = X.shape[1]
        out = np.zeros(self.K * m)
        cols = np.arange(m)[None, :]
        for a in range(4):
            out += np.bincount(((self.j + a)[:, None] * m + cols).ravel(), (self.vals[:, a, None] * X).ravel(),
                               minlength=self.K * m)
        return out.reshape(self.K, m)

    def matmul(self, C, vals=None):
        """B C (or dB C with ``vals=ders``) for C (K, m) -> (N, m)."""
        v = self.vals if vals is None else vals
        out = v[:, 0, None] * C[self.j]
        for a in range(1, 4):
            out += v[:, a, None] * C[self.j + a]
        return out


def _sparse_bspline(x, lo, h, n_basis):
    """The cubic B-spline basis of :func:`uniform_bspline` as a :class:`_Basis` (never the dense (N, K) matrices)."""
    ncell = n_basis - 3
    t = np.clip((np.asarray(x, dtype=float) - lo) / h, 0.0, ncell)
    j = np.minimum(np.floor(t).astype(int), ncell - 1)
    u = t - j
    u2, u3, v = u * u, u * u * u, 1.0 - u
    vals = np.stack([v ** 3, 3 * u3 - 6 * u2 + 4, -3 * u3 + 3 * u2 + 3 * u + 1, u3], axis=1) / 6.0
    ders = np.stack([-v * v, 3 * u2 - 4 * u, -3 * u2 + 2 * u + 1, u2], axis=1) / (2.0 * h)
    return _Basis(j, vals, ders, n_basis)


def _banded(a, u):
    """Upper banded storage of the symmetric matrix ``a`` with ``u`` super-diagonals."""
    ab = np.zeros((u + 1, a.shape[0]))
    for k in range(u + 1):
        ab[u - k, k:] = np.diagonal(a, k)
    return ab


class GlobalRefinement:
    """All shifts (and the vertical-law slopes) at once against one penalised spline per quantity.

    Parameters
    ----------
    curves : list of Curve
        Isotherms in log-log space (x, Y with q rows).
    s0 : ndarray (nT,)
        Starting shifts [decades]; entries that are not ``free`` stay fixed.
    tref_weights : ndarray (nT,)
        Row expressing s(T_ref) = w @ s.
    free : ndarray of bool (nT,)
        Which shifts are refined.
    u : ndarray (nT,), optional
        Regressor of the vertical law (1/T - 1/T_ref [1/K]).
    vertical_columns : sequence of int
        Quantities (rows of Y) with a fitted vertical slope.
    knot_spacing : float
        Knot spacing of the master spline [decades].
    smoothing : float
        Weight of the second-difference penalty of the spline coefficients.
    f_scale : float
        Soft-L1 scale of the residuals [decades].
    """

    def __init__(self, curves, s0, tref_weights, *, free, u=None, vertical_columns=(), knot_spacing=0.25,
                 smoothing=1e-3, f_scale=0.05):
        self.n = len(curves)
        self.q = curves[0].Y.shape[0]
        self.idx = np.concatenate([np.full(c.x.size, k) for k, c in enumerate(curves)])
        self.X = np.concatenate([c.x for c in curves])
        self.Y = np.concatenate([c.Y for c in curves], axis=1)
        self.s0 = np.asarray(s0, dtype=float).copy()
        self.w_ref = np.asarray(tref_weights, dtype=float)
        self.free = np.asarray(free, dtype=bool)
        self.free_idx = np.flatnonzero(self.free)
        self.uu = np.zeros(self.idx.size) if u is None else np.asarray(u, dtype=float)[self.idx]
        self.vq = [k for k in range(self.q) if k in tuple(vertical_columns)]
        red = self.X + self.s0[self.idx]
        self.lo, hi = red.min() - 0.5, red.max() + 0.5
        ncell = max(3, int(np.ceil((hi - self.lo) / knot_spacing)))
        self.h = (hi - self.lo) / ncell
        self.K = ncell + 3
        D = np.diff(np.eye(self.K), 2, axis=0)
        self.P = smoothing * (D.T @ D) + 1e-12 * np.eye(self.K)
        self.P_banded = _banded(self.P, 3)
        self.f_scale = f_scale
        self._last = (None, None)

    @property
    def n_parameters(self):
        return self.free_idx.size + len(self.vq)

    def split(self, p):
        """Shifts (nT,) and vertical slopes (q,) of the parameter vector ``p``."""
        nf = self.free_idx.size
        s = self.s0.copy()
        s[self.free_idx] = p[:nf]
        A = np.zeros(self.q)
        A[self.vq] = p[nf:]
        return s, A

    def project(self, p) -> _Projection:
        """Solve the spline coefficients at ``p`` (kept for the Jacobian at the same ``p``)."""
        key = p.tobytes()
        if self._last[0] == key:
            return self._last[1]
        s, A = self.split(p)
        B = _sparse_bspline(self.X + s[self.idx], self.lo, self.h, self.K)
        factor = (cholesky_banded(B.gram_banded() + self.P_banded, check_finite=False), False)
        Yc = self.Y - A[:, None] * self.uu[None, :]
        coefs = cho_solve_banded(factor, B.rmatmul(Yc.T), check_finite=False).T
        proj = _Projection(Yc - B.matmul(coefs.T).T, coefs, B, factor)
        self._last = (key, proj)
        return proj

    def residual(self, p):
        """Residuals of all points of all quantities and the stiff s(T_ref) = 0 row."""
        s, _ = self.split(p)
        return np.r_[self.project(p).resid.ravel(), _STIFF * (self.w_ref @ s)]

    def jacobian(self, p):
        """Kaufman's variable-projection Jacobian of :meth:`residual` (spline coefficients projected out)."""
        proj = self.project(p)
        N, nf = self.X.size, self.free_idx.size
        B = proj.basis
        J = np.zeros((self.q * N + 1, self.n_parameters))
        col = np.searchsorted(self.free_idx, self.idx)
        is_free = self.free[self.idx]
        rows = np.flatnonzero(is_free)
        slope = B.matmul(proj.coefs.T, B.ders)                     # dM_q/dx at the points (N, q)
        for k in range(self.q):
            J[k * N + rows, col[is_free]] = -slope[is_free, k]
        for j, k in enumerate(self.vq):
            J[k * N:(k + 1) * N, nf + j] = -self.uu
        blocks = J[:-1].reshape(self.q, N, -1)
        sol = self._solve(proj, np.stack([B.rmatmul(b) for b in blocks]))
        for k in range(self.q):
            blocks[k] -= B.matmul(sol[k])
        J[-1, :nf] = _STIFF * self.w_ref[self.free_idx]
        return J

    @staticmethod
    def _solve(proj, rhs):
        q, K, m = rhs.shape
        sol = cho_solve_banded(proj.factor, rhs.transpose(1, 0, 2).reshape(K, q * m), check_finite=False)
        return sol.reshape(K, q, m).transpose(1, 0, 2)

    def _cost(self, r):
        f = self.f_scale
        return float(np.sum(2.0 * f ** 2 * (np.sqrt(1.0 + (r / f) ** 2) - 1.0)))

    def solve(self, maxiter=30, tol=1e-5) -> Refinement:
        """Damped Gauss-Newton with robust (soft-L1) IRLS weights from the starting shifts."""
        p = np.r_[self.s0[self.free_idx], np.zeros(len(self.vq))]
        if p.size == 0:
            return Refinement(self.s0.copy(), np.zeros(self.n), np.zeros(self.q), np.full(self.q, np.nan))
        nf = self.free_idx.size
        r = self.residual(p)
        c_old = self._cost(r)
        for _ in range(maxiter):
            J = self.jacobian(p)
            w = 1.0 / np.sqrt(np.sqrt(1.0 + (r / self.f_scale) ** 2))
            Jw = J * w[:, None]
            JtJ = np.einsum("ij,ik->jk", Jw, Jw) + 1e-12 * np.eye(p.size)
            step = np.linalg.solve(JtJ, -np.einsum("ij,i->j", Jw, r * w))
            lam = 1.0
            while lam > 1e-3:
                r_new = self.residual(p + lam * step)
                c_new = self._cost(r_new)
                if c_new <= c_old:
                    break
                lam *= 0.5
            if lam <= 1e-3:
                break
            p, r, c_old = p + lam * step, r_new, c_new
            if nf == 0 or np.max(np.abs(lam * step[:nf])) < tol:
                break
        return self._result(p)

    def _result(self, p):
        s, A = self.split(p)
        w_free = self.w_ref[self.free_idx].sum()
        if abs(w_free) > 1e-6:          # the stiff residual leaves ~1e-9: make s(T_ref) = 0 exact
            s[self.free_idx] -= (self.w_ref @ s) / w_free
        resid = self.project(p).resid
        J = self.jacobian(p)
        dof = max(resid.size - p.size - self.q * self.K, 1)
        sigma2 = float((resid ** 2).sum() / dof)
        try:
            d = np.sqrt(np.clip(np.diag(np.linalg.pinv(np.einsum("ij,ik->jk", J, J)) * sigma2), 0, None))
        except np.linalg.LinAlgError:
            d = np.full(p.size, np.nan)
        nf = self.free_idx.size
        se = np.zeros(self.n)
        se[self.free_idx] = d[:nf]
        slopes_se = np.full(self.q, np.nan)
        slopes_se[self.vq] = d[nf:]
        return Refinement(s, se, A, slopes_se)


__all__ = ["GlobalRefinement", "Refinement", "uniform_bspline"]
