"""Automatic time-temperature superposition (MODEL.md 3.2).

Algorithm (data-driven, global over all temperatures)
-----------------------------------------------------
1. Each isotherm is a curve in log-log space: x = log10 f, y = log10 of the
   storage modulus, the loss modulus and tan delta.
2. For every pair of neighbouring isotherms (first and second neighbours)
   the relative horizontal shift d_ij = s_j - s_i minimising the mean squared
   mismatch of the overlapping parts (both curves interpolated into each
   other, all quantities together) is found by a grid search refined by a
   bounded scalar minimisation.  Its standard error follows from the
   curvature of the mismatch at the minimum, sigma^2 = 2 F0 / (n F'').
3. The pair shifts form an over-determined linear network s_j - s_i = d_ij,
   solved by weighted least squares with log a_T(T_ref) = 0 (interpolated
   when T_ref is not an isotherm) and with any user overrides as hard
   constraints; the network covariance gives the per-temperature stderr.
4. Vertical shifts (optional) follow one law for all temperatures, never
   one free value per isotherm: Arrhenius log b_T = A (1/T - 1/T_ref) with
   A fitted separately for G' and G'' by linear least squares on the
   overlap residuals, or Ferry's density-temperature factor rho T/(rho0 T0).
   The pairwise start uses tan delta alone (free of a common vertical
   shift); the law slopes are then fitted together with the horizontal
   shifts in the global refinement (step 3b).
3b. Global refinement: all shifts at once against one penalised B-spline
   master curve per quantity (variable projection, robust soft-L1 loss).

Nothing is clipped silently: a pair optimum at a user bound sets flag
``at_bound``, an optimum limited by the minimum overlap (isotherms that do
not overlap) sets ``no_overlap``; both raise a :class:`FitWarning`.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr
from scipy.interpolate import BSpline, CubicSpline
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.optimize import minimize_scalar

from .. import schema
from ..errors import DataQualityWarning, FitWarning, ModelError, SchemaError
from . import laws

#: bit flags of the ``shift_flag`` variable (CF flag_masks / flag_meanings)
FLAGS = {"at_bound": 1, "no_overlap": 2, "override": 4, "fixed": 8, "poorly_determined": 16}

QUANTITIES = ("storage", "loss", "tan_delta")


# --------------------------------------------------------------------------
# kernels (plain numpy)
# --------------------------------------------------------------------------

def _curves(log_f, log_storage, log_loss, quantities):
    """Per-isotherm (x, Y) with Y of shape (q, n); only points finite in every quantity."""
    out = []
    for k in range(log_storage.shape[0]):
        ys = {"storage": log_storage[k], "loss": log_loss[k], "tan_delta": log_loss[k] - log_storage[k]}
        Y = np.vstack([ys[q] for q in quantities])
        ok = np.all(np.isfinite(Y), axis=0) & np.isfinite(log_f)
        x = log_f[ok]
        order = np.argsort(x)
        out.append(_Curve(x[order], Y[:, ok][:, order]))
    return out


class _Curve:
    """One isotherm in log-log space with a cubic-spline interpolant of each quantity."""

    __slots__ = ("x", "Y", "spline")

    def __init__(self, x, Y):
        self.x, self.Y = x, Y
        if x.size >= 4:
            self.spline = CubicSpline(x, Y, axis=1)
        elif x.size >= 2:
            self.spline = lambda t, x=x, Y=Y: np.stack([np.interp(t, x, row) for row in Y])
        else:
            self.spline = None

    def __len__(self):
        return self.x.size

    def __iter__(self):  # unpacks as (x, Y)
        return iter((self.x, self.Y))


def pair_mismatch(a, b, d, vshift=None):
    """Mean squared log-log mismatch of isotherm ``b`` shifted by ``d`` decades onto isotherm ``a``.

    Parameters
    ----------
    a, b : _Curve
        Sorted log10 frequencies ``x`` (n,) and log10 quantities ``Y`` (q, n).
    d : ndarray (G,)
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
    vs = 0.0 if vshift is None else np.asarray(vshift)[:, None, None]
    xa, Ya, xb, Yb = a.x, a.Y, b.x, b.Y
    Xb = xb[None, :] + d[:, None]
    mb = (Xb >= xa[0]) & (Xb <= xa[-1])
    rb = (Yb[:, None, :] - vs) - a.spline(np.clip(Xb, xa[0], xa[-1]))
    Xa = xa[None, :] - d[:, None]
    ma = (Xa >= xb[0]) & (Xa <= xb[-1])
    ra = Ya[:, None, :] - (b.spline(np.clip(Xa, xb[0], xb[-1])) - vs)
    q = Ya.shape[0]
    ss = (np.where(mb, rb, 0.0) ** 2).sum(axis=(0, 2)) + (np.where(ma, ra, 0.0) ** 2).sum(axis=(0, 2))
    count = q * (mb.sum(-1) + ma.sum(-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        F = np.where(count > 0, ss / np.maximum(count, 1), np.inf)
    return F, count


def pair_shift(a, b, *, bounds=(-np.inf, np.inf), min_overlap=0.3, step=0.02, vshift=None):
    """Optimal relative shift d = s_b - s_a of two isotherms (kernel of step 2).

    Returns
    -------
    dict
        ``d`` [decades], ``stderr`` [decades], ``rms`` (root mean squared
        mismatch at the optimum [decades]), ``count``, ``flag`` (FLAGS bits),
        or ``d = nan`` when the curves cannot overlap by ``min_overlap``.
    """
    xa, xb = a.x, b.x
    lo_ov = xa[0] - xb[-1] + min_overlap
    hi_ov = xa[-1] - xb[0] - min_overlap
    lo, hi = max(lo_ov, bounds[0]), min(hi_ov, bounds[1])
    if not (len(xa) >= 2 and len(xb) >= 2) or lo > hi:
        return {"d": np.nan, "stderr": np.nan, "rms": np.nan, "count": 0, "flag": FLAGS["no_overlap"]}
    n = max(3, int(np.ceil((hi - lo) / step)) + 1)
    grid = np.linspace(lo, hi, n)
    F, cnt = pair_mismatch(a, b, grid, vshift)
    k = int(np.argmin(F))
    h = grid[1] - grid[0]
    g_lo, g_hi = grid[max(k - 1, 0)], grid[min(k + 1, n - 1)]
    res = minimize_scalar(lambda t: pair_mismatch(a, b, t, vshift)[0][0], bounds=(g_lo, g_hi),
                          method="bounded", options={"xatol": 1e-5})
    d0 = float(res.x) if res.fun <= F[k] else float(grid[k])
    F0, c0 = pair_mismatch(a, b, d0, vshift)
    F0, c0 = float(F0[0]), int(c0[0])
    # curvature from a parabola through the mismatch around the optimum
    hh = max(h, 0.02)
    pts = np.array([d0 - 2 * hh, d0 - hh, d0, d0 + hh, d0 + 2 * hh])
    pts = pts[(pts >= lo) & (pts <= hi)]
    curv = np.nan
    if pts.size >= 3:
        Fp, _ = pair_mismatch(a, b, pts, vshift)
        if np.all(np.isfinite(Fp)):
            curv = 2.0 * np.polyfit(pts - d0, Fp, 2)[0]
    noise = max(F0, 1e-8)
    stderr = float(np.sqrt(2.0 * noise / (max(c0, 1) * curv))) if np.isfinite(curv) and curv > 0 else np.inf
    flag = 0
    tol = 1.5 * h
    if d0 - lo < tol or hi - d0 < tol:
        at_user = (d0 - bounds[0] < tol) or (bounds[1] - d0 < tol)
        flag |= FLAGS["at_bound"] if at_user else FLAGS["no_overlap"]
    return {"d": d0, "stderr": stderr, "rms": float(np.sqrt(F0)), "count": c0, "flag": flag}


def _reference_weights(temps, tref):
    """Weights w (nT,) with s(T_ref) = w @ s (cubic-spline interpolation over temperature)."""
    t = np.asarray(temps, dtype=float)
    if not (t.min() - 1e-9 <= tref <= t.max() + 1e-9):
        raise ModelError(
            f"shift_factors: reference_temperature={tref} degC lies outside the measured temperatures "
            f"[{t.min():.4g}, {t.max():.4g}] degC; choose one inside, or shift afterwards with a fitted WLF law.")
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


def solve_network(n, pairs, tref_weights, fixed=None):
    """Weighted least-squares shifts from pair constraints (step 3).

    Parameters
    ----------
    n : int
        Number of isotherms.
    pairs : list of (i, j, d, stderr)
        Constraints s_j - s_i = d with standard error ``stderr``.
    tref_weights : ndarray (n,)
        Row expressing s(T_ref) = 0.
    fixed : dict {index: value}, optional
        Hard constraints s_k = value.

    Returns
    -------
    s, stderr : ndarray (n,)
    """
    fixed = fixed or {}
    rows, rhs, w = [], [], []
    for i, j, d, se in pairs:
        r = np.zeros(n)
        r[j], r[i] = 1.0, -1.0
        rows.append(r), rhs.append(d), w.append(1.0 / se)
    big = 1e8
    rows.append(tref_weights), rhs.append(0.0), w.append(big)
    for k, v in fixed.items():
        r = np.zeros(n)
        r[k] = 1.0
        rows.append(r), rhs.append(v), w.append(big)
    A = np.array(rows) * np.array(w)[:, None]
    b = np.array(rhs) * np.array(w)
    s, *_ = np.linalg.lstsq(A, b, rcond=None)
    try:
        cov = np.linalg.pinv(A.T @ A)
        se = np.sqrt(np.clip(np.diag(cov), 0, None))
    except np.linalg.LinAlgError:
        se = np.full(n, np.nan)
    return s, se


def _bspline_basis(x, knots_inner, degree=3):
    """Sparse (CSR) cubic B-spline design matrix on ``x`` for the given inner knots.

    Kept sparse on purpose: the products are then done without a threaded
    BLAS, which for these small matrices is much slower on a busy machine.
    """
    t = np.r_[[knots_inner[0]] * degree, knots_inner, [knots_inner[-1]] * degree]
    xc = np.clip(x, knots_inner[0], knots_inner[-1])
    return BSpline.design_matrix(xc, t, degree).tocsr()


def _banded_cholesky(a, u):
    """Cholesky factor (upper banded storage) of a symmetric banded matrix with ``u`` super-diagonals.

    Banded LAPACK avoids the threaded level-3 BLAS calls that make these
    small solves slow on a loaded machine.
    """
    n = a.shape[0]
    ab = np.zeros((u + 1, n))
    for k in range(u + 1):
        ab[u - k, k:] = np.diagonal(a, k)
    return cholesky_banded(ab, lower=False, check_finite=False), False


def global_refine(curves, s0, tref_weights, *, free, u=None, vertical_columns=(), knot_spacing=0.25,
                  smoothing=1e-3, f_scale=0.05, maxiter=30, tol=1e-5):
    """Refine all shifts at once against one smooth master curve per quantity (step 3b).

    Every point of every isotherm is a residual ``y - M_q(x + s_k) - A_q u_k``
    where M_q is a penalised cubic B-spline over reduced log frequency and
    A_q u_k the optional vertical law; the spline coefficients and A_q are
    solved linearly for each trial ``s`` (variable projection), ``s`` by
    damped Gauss-Newton with Kaufman's Jacobian and soft-L1 IRLS
    weights.  The condition s(T_ref) = 0 enters as a stiff
    residual.  Returns (s, stderr, A) with A the vertical slopes per quantity
    (0 when not fitted).
    """
    n = len(curves)
    q = curves[0].Y.shape[0]
    xs = [c.x for c in curves]
    idx = np.concatenate([np.full(c.x.size, k) for k, c in enumerate(curves)])
    X = np.concatenate(xs)
    Y = np.concatenate([c.Y for c in curves], axis=1)
    red = X + s0[idx]
    lo, hi = red.min() - 0.5, red.max() + 0.5
    nk = max(4, int(np.ceil((hi - lo) / knot_spacing)) + 1)
    knots = np.linspace(lo, hi, nk)
    K = nk + 2
    D = np.diff(np.eye(K), 2, axis=0)
    P = smoothing * (D.T @ D)
    uu = np.zeros(idx.size) if u is None else u[idx]
    vcols = [k in vertical_columns for k in range(q)]
    big = 1e3
    s_fixed = s0.copy()

    tk = np.r_[[knots[0]] * 3, knots, [knots[-1]] * 3]
    cache = {}
    free_idx = np.flatnonzero(free)
    nf = free_idx.size
    vq = [k for k in range(q) if vcols[k]]

    def split(p):
        s = s_fixed.copy()
        s[free] = p[:nf]
        A = np.zeros(q)
        A[vq] = p[nf:]
        return s, A

    def linear_solve(p):
        key = p.tobytes()
        if key in cache:
            return cache[key]
        s, A = split(p)
        B = _bspline_basis(X + s[idx], knots)
        BtB = (B.T @ B).toarray() + P + 1e-12 * np.eye(K)
        fac = _banded_cholesky(BtB, 3)
        resid = np.empty_like(Y)
        coefs = []
        for k in range(q):
            yk = Y[k] - A[k] * uu
            coef = cho_solve_banded(fac, B.T @ yk, check_finite=False)
            resid[k] = yk - B @ coef
            coefs.append(coef)
        cache.clear()
        cache[key] = (resid, coefs, B, fac)
        return cache[key]

    def fun(p):
        s, _ = split(p)
        resid = linear_solve(p)[0]
        return np.r_[resid.ravel(), big * (tref_weights @ s)]

    def jac(p):
        # variable projection with Kaufman's simplification for the spline
        # coefficients; shifts and vertical slopes are outer parameters
        s, _ = split(p)
        _, coefs, B, fac = linear_solve(p)
        xr_ = np.clip(X + s[idx], knots[0], knots[-1])
        J = np.zeros((q * X.size + 1, nf + len(vq)))
        col = np.searchsorted(free_idx, idx)
        is_free = free[idx]
        rows = np.arange(X.size)
        for k in range(q):
            dm = BSpline(tk, coefs[k], 3).derivative()(xr_)
            J[k * X.size + rows[is_free], col[is_free]] = -dm[is_free]
        for j, k in enumerate(vq):
            J[k * X.size + rows, nf + j] = -uu
        for k in range(q):  # project out what the spline coefficients absorb
            blk = J[k * X.size:(k + 1) * X.size]
            blk -= B @ cho_solve_banded(fac, B.T @ blk, check_finite=False)
        J[-1, :nf] = big * tref_weights[free_idx]
        return J

    p0 = np.r_[s0[free], np.zeros(len(vq))]
    if p0.size == 0:
        resid = linear_solve(p0)[0]
        return s0, np.zeros(n), np.zeros((q, 2))
    # damped Gauss-Newton with robust (soft-L1) IRLS weights
    p = p0.copy()
    r = fun(p)

    def cost(rv):
        return float(np.sum(2.0 * f_scale ** 2 * (np.sqrt(1.0 + (rv / f_scale) ** 2) - 1.0)))

    c_old = cost(r)
    for _ in range(maxiter):
        J = jac(p)
        w = 1.0 / np.sqrt(np.sqrt(1.0 + (r / f_scale) ** 2))
        Jw = J * w[:, None]
        # normal equations via einsum: no threaded BLAS for these small products
        JtJ = np.einsum("ij,ik->jk", Jw, Jw) + 1e-12 * np.eye(p.size)
        step = np.linalg.solve(JtJ, -np.einsum("ij,i->j", Jw, r * w))
        lam = 1.0
        while lam > 1e-3:
            r_new = fun(p + lam * step)
            c_new = cost(r_new)
            if c_new <= c_old:
                break
            lam *= 0.5
        if lam <= 1e-3:
            break
        p, r, c_old = p + lam * step, r_new, c_new
        if nf == 0 or np.max(np.abs(lam * step[:nf])) < tol:
            break
    s, Aval = split(p)
    resid = linear_solve(p)[0]
    J = jac(p)
    dof = max(resid.size - p0.size - q * K, 1)
    sigma2 = float((resid ** 2).sum() / dof)
    se = np.zeros(n)
    A = np.zeros((q, 2))
    try:
        cov = np.linalg.pinv(np.einsum("ij,ik->jk", J, J)) * sigma2
        d = np.sqrt(np.clip(np.diag(cov), 0, None))
    except np.linalg.LinAlgError:
        d = np.full(p.size, np.nan)
    se[free] = d[:nf]
    for j, k in enumerate(vq):
        A[k] = Aval[k], d[nf + j]
    return s, se, A


# --------------------------------------------------------------------------
# labelled function
# --------------------------------------------------------------------------

def _prepare(sweeps):
    if not isinstance(sweeps, xr.Dataset):
        raise SchemaError("shift_factors: expected a DMA sweep Dataset (storage_modulus, loss_modulus over "
                          "temperature, frequency), got " + type(sweeps).__name__ + ".")
    schema.validate(sweeps, "dma_sweep")
    ds = sweeps.sortby("temperature")
    g1 = ds["storage_modulus"].transpose(..., "temperature", "frequency")
    g2 = ds["loss_modulus"].transpose(..., "temperature", "frequency")
    bad = (np.isfinite(g2.values) & (g2.values <= 0)) | (np.isfinite(g1.values) & (g1.values <= 0))
    if bad.any():
        idx = np.argwhere(bad)[:5]
        where = [f"(T={float(ds.temperature[i[-2]]):.4g} degC, f={float(ds.frequency[i[-1]]):.4g} Hz)" for i in idx]
        warnings.warn(
            f"shift_factors: {int(bad.sum())} point(s) with non-positive storage or loss modulus {where} "
            "are left out of the log-log matching (instrument phase or compliance error); mask or fix them "
            "to silence this warning.", DataQualityWarning, stacklevel=3)
    return ds, g1, g2


def _log(a):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a > 0, np.log10(np.where(a > 0, a, 1.0)), np.nan)


def _one_case(x, log_s, log_l, temps, tref, *, vertical, quantities, bounds, min_overlap, neighbours,
              overrides, fixed_log_aT, law_kw, refine):
    qsel = tuple(quantities)
    n = temps.size
    wref = _reference_weights(temps, tref)
    fixed = _override_indices(temps, overrides)
    u = 1.0 / (temps + laws.T0_KELVIN) - 1.0 / (tref + laws.T0_KELVIN)
    v_storage = np.zeros(n)
    v_loss = np.zeros(n)
    if vertical == "density":
        v_storage = v_loss = laws.density_log_bT(temps, tref, **(law_kw or {}))

    def curves_for(qs, corrected=True):
        vs, vl = (v_storage, v_loss) if corrected else (0.0, 0.0)
        return _curves(x, log_s - np.asarray(vs)[..., None], log_l - np.asarray(vl)[..., None], qs)

    # 1-2: pairwise matching; with a fitted vertical law the neighbour steps are
    # first matched without it (its effect per step is small), then with it.
    free = np.ones(n, bool)
    free[list(fixed)] = False
    if fixed_log_aT is not None:
        free[:] = False
    A = {"storage": (0.0, np.nan), "loss": (0.0, np.nan)}
    info = {}
    s, se = (np.asarray(fixed_log_aT, dtype=float).copy(), np.zeros(n)) if fixed_log_aT is not None else (None, None)
    passes = 2 if vertical == "arrhenius" else 1
    for _ in range(passes):
        if fixed_log_aT is None:
            s, se, info = _pairwise(curves_for(qsel), temps, wref, fixed, bounds, min_overlap, neighbours)
        if not (vertical == "arrhenius" or (refine and free.any())):
            break
        # 3b: global refinement (and the vertical law fit)
        if vertical == "arrhenius":
            gc, vcols = curves_for(("storage", "loss"), corrected=False), (0, 1)
        else:
            gc, vcols = curves_for(qsel), ()
        s_g, se_g, Av = global_refine(gc, s, wref, free=free if refine else np.zeros(n, bool), u=u,
                                      vertical_columns=vcols)
        steps = np.diff(s_g)
        if np.all((steps >= bounds[0]) & (steps <= bounds[1])):
            s, se = s_g, np.where(free, se_g, se)
        if vertical == "arrhenius":
            A = {"storage": tuple(Av[0]), "loss": tuple(Av[1])}
            v_storage, v_loss = A["storage"][0] * u, A["loss"][0] * u
    rms, flags = _residual_and_flags(curves_for(qsel), s, info)
    for k in fixed:
        flags[k] |= FLAGS["override"]
    if fixed_log_aT is not None:
        flags |= FLAGS["fixed"]
    flags[np.isfinite(se) & (se > 0.5)] |= FLAGS["poorly_determined"]
    return s, se, rms, flags, v_storage, v_loss, A


def _override_indices(temps, overrides):
    fixed = {}
    spacing = np.min(np.diff(np.sort(temps))) if temps.size > 1 else np.inf
    for t_over, val in (overrides or {}).items():
        k = int(np.argmin(np.abs(temps - float(t_over))))
        if abs(temps[k] - float(t_over)) > 0.5 * spacing:
            raise ModelError(f"shift_factors: override temperature {t_over} degC is not an isotherm; "
                             f"measured temperatures are {np.round(temps, 3).tolist()}.")
        fixed[k] = float(val)
    return fixed


def _pairwise(curves, temps, wref, fixed, bounds, min_overlap, neighbours):
    n = temps.size
    pairs, info = [], {}
    for k in range(1, neighbours + 1):
        for i in range(n - k):
            r = pair_shift(curves[i], curves[i + k], bounds=bounds, min_overlap=min_overlap)
            info[(i, i + k)] = r
            if np.isfinite(r["d"]) and (k == 1 or r["flag"] == 0):
                pairs.append((i, i + k, r["d"], max(min(r["stderr"], 1e3), 1e-4)))
    for k in range(n - 1):
        if not any(i <= k < j for i, j, *_ in pairs) and not (k in fixed and k + 1 in fixed):
            raise ModelError(
                f"shift_factors: isotherms {temps[k]:.4g} and {temps[k + 1]:.4g} degC cannot be linked "
                f"(their frequency windows cannot overlap by min_overlap={min_overlap} decades within "
                f"bounds={bounds}); widen the bounds, lower min_overlap or override one of them.")
    s, se = solve_network(n, pairs, wref, fixed)
    return s, se, info


def _residual_and_flags(curves, s, info):
    n = len(curves)
    rms = np.full(n, np.nan)
    flags = np.zeros(n, dtype=np.int32)
    acc = [[] for _ in range(n)]
    for i in range(n - 1):
        if len(curves[i]) >= 2 and len(curves[i + 1]) >= 2:
            F, _ = pair_mismatch(curves[i], curves[i + 1], s[i + 1] - s[i])
            if np.isfinite(F[0]):
                acc[i].append(F[0]), acc[i + 1].append(F[0])
        r = info.get((i, i + 1))
        if r is not None and r["flag"]:
            flags[i] |= r["flag"]
            flags[i + 1] |= r["flag"]
    for k in range(n):
        if acc[k]:
            rms[k] = float(np.sqrt(np.mean(acc[k])))
    return rms, flags


def shift_factors(sweeps, reference_temperature, vertical=False, *, quantities=QUANTITIES,
                  bounds=(-np.inf, np.inf), min_overlap=0.3, neighbours=2, overrides=None,
                  fixed=None, wlf=None, density=None, refine=True) -> xr.Dataset:
    """Horizontal (and law-constrained vertical) shift factors from DMA sweeps (MODEL.md 3.2).

    Parameters
    ----------
    sweeps : xarray.Dataset
        DMA sweep: ``storage_modulus``, ``loss_modulus`` [Pa] over
        (``temperature`` [degC], ``frequency`` [Hz]); extra dims (for example
        ``filler``) are shifted case by case.
    reference_temperature : float
        T_ref [degC]; must lie within the measured temperatures.
    vertical : {False, True, 'arrhenius', 'density'}
        No vertical shift; Arrhenius law log b_T = A (1/T - 1/T_ref) with A
        fitted separately for G' and G'' (True is 'arrhenius'); or Ferry's
        b_T = rho T/(rho0 T0) (``density`` gives ``density`` and
        ``reference_density`` arrays or ``expansion_coefficient`` [1/K]).
    quantities : sequence of {'storage', 'loss', 'tan_delta'}
        What is matched (log10 of each).
    bounds : (float, float)
        Allowed range of each neighbour step s_j - s_i [decades]; default
        unbounded (limited only by the frequency windows and ``min_overlap``).
    min_overlap : float
        Smallest overlap of two frequency windows that counts [decades].
    neighbours : int
        Match first (1) or first and second (2) neighbours.
    overrides : dict {temperature: log_aT}, optional
        Manual shifts of single isotherms, kept exactly (flag ``override``).
    fixed : array_like or Dataset, optional
        All horizontal shifts given (array over temperature, or a shift table);
        only vertical law and residuals are computed (flag ``fixed``).
    wlf : (C1, C2), optional
        Horizontal shifts from a WLF law at ``reference_temperature`` (Ferry
        convention, C1 > 0); like ``fixed``.
    refine : bool
        Refine the pairwise network solution by the global master-curve fit
        (step 3b); the vertical law is always fitted globally.

    Returns
    -------
    xarray.Dataset
        Shift table over ``temperature``: ``log_aT`` (reduced frequency =
        a_T f), ``log_aT_stderr``, ``overlap_residual`` (rms log-log mismatch
        to the neighbours [decades]), ``shift_flag`` (bit flags, see attrs);
        with vertical shifts ``log_bT_storage``, ``log_bT_loss`` and their law
        parameters in attrs.  attrs ``reference_temperature`` [degC].

    Warns
    -----
    FitWarning
        When a pair optimum sits at a bound, isotherms do not overlap, or a
        shift is poorly determined (stderr > 0.5 decades).
    """
    ds, g1, g2 = _prepare(sweeps)
    vertical = "arrhenius" if vertical is True else (vertical or False)
    if vertical not in (False, "arrhenius", "density"):
        raise SchemaError(f"shift_factors: vertical={vertical!r}; use False, True/'arrhenius' or 'density'.")
    bad_q = [q for q in quantities if q not in QUANTITIES]
    if bad_q or not quantities:
        raise SchemaError(f"shift_factors: unknown quantities {bad_q}; choose from {QUANTITIES}.")
    tref = float(reference_temperature)
    temps = ds["temperature"].values.astype(float)
    x = np.log10(ds["frequency"].values.astype(float))
    if fixed is not None and wlf is not None:
        raise SchemaError("shift_factors: give either fixed= or wlf=, not both.")
    fixed_arr = None
    if wlf is not None:
        fixed_arr = laws.wlf_log_aT(temps, wlf[0], wlf[1], tref)
        if not np.all(np.isfinite(fixed_arr)):
            raise ModelError(f"shift_factors: WLF law C1={wlf[0]}, C2={wlf[1]} is singular inside the measured "
                             "temperatures; use a larger C2 or drop the coldest isotherms.")
    elif fixed is not None:
        if isinstance(fixed, xr.Dataset):
            fixed_arr = fixed["log_aT"].interp(temperature=temps).values
        else:
            fixed_arr = np.asarray(fixed, dtype=float)
        if fixed_arr.shape != temps.shape or not np.all(np.isfinite(fixed_arr)):
            raise SchemaError("shift_factors: fixed shifts must be finite, one per isotherm "
                              f"({temps.size} temperatures).")

    extra = [d for d in g1.dims if d not in ("temperature", "frequency")]
    stacked1 = g1.stack(_case=extra) if extra else g1.expand_dims("_case")
    stacked2 = g2.stack(_case=extra) if extra else g2.expand_dims("_case")
    results = []
    for c in range(stacked1.sizes["_case"]):
        ls = _log(stacked1.isel(_case=c).values)
        ll = _log(stacked2.isel(_case=c).values)
        results.append(_one_case(x, ls, ll, temps, tref, vertical=vertical, quantities=quantities, bounds=bounds,
                                 min_overlap=min_overlap, neighbours=neighbours, overrides=overrides,
                                 fixed_log_aT=fixed_arr, law_kw=density, refine=refine))

    def stack(idx, dtype=float):
        return np.stack([r[idx] for r in results]).astype(dtype)

    case_coords = stacked1["_case"]
    dims = ("_case", "temperature")
    out = xr.Dataset(
        {
            "log_aT": (dims, stack(0)),
            "log_aT_stderr": (dims, stack(1)),
            "overlap_residual": (dims, stack(2)),
            "shift_flag": (dims, stack(3, np.int32)),
        },
        coords={"temperature": ds["temperature"], "_case": case_coords},
    )
    if vertical:
        out["log_bT_storage"] = (dims, stack(4))
        out["log_bT_loss"] = (dims, stack(5))
    out = out.unstack("_case").transpose(*extra, "temperature") if extra else out.isel(_case=0, drop=True)
    out = schema.annotate(out)
    out["log_aT_stderr"].attrs = {"units": "1", "long_name": "standard error of log10 a_T"}
    out["overlap_residual"].attrs = {"units": "1", "long_name": "rms log-log mismatch to neighbouring isotherms"}
    out["shift_flag"].attrs = {"long_name": "shift quality flags", "flag_masks": list(FLAGS.values()),
                               "flag_meanings": " ".join(FLAGS)}
    attrs = {"reference_temperature": tref, "deformation": ds.attrs.get("deformation", "shear"),
             "shift_method": "fixed" if fixed_arr is not None else "pairwise log-log matching + network LSQ",
             "quantities": ",".join(quantities), "vertical_law": vertical or "none"}
    if wlf is not None:
        attrs.update(wlf_C1=float(wlf[0]), wlf_C2=float(wlf[1]))
    if vertical == "arrhenius":
        for q in ("storage", "loss"):
            vals = np.array([r[6][q] for r in results])
            attrs[f"arrhenius_slope_{q}"] = vals[:, 0].tolist() if extra else float(vals[0, 0])
            attrs[f"arrhenius_slope_{q}_stderr"] = vals[:, 1].tolist() if extra else float(vals[0, 1])
        attrs["arrhenius_slope_units"] = "K"
    out.attrs = attrs
    _warn_flags(out)
    out = schema.validate(out, "shifts")
    return schema.add_provenance(out, "shift_factors", parameters={
        "reference_temperature": tref, "vertical": vertical or "none", "quantities": list(quantities),
        "bounds": list(bounds), "min_overlap": min_overlap, "neighbours": neighbours,
        "overrides": {str(k): v for k, v in (overrides or {}).items()}, "wlf": wlf})


def _warn_flags(out):
    flags = out["shift_flag"]
    for name in ("at_bound", "no_overlap", "poorly_determined"):
        hit = (flags & FLAGS[name]) != 0
        if bool(hit.any()):
            temps = np.unique(hit.where(hit, drop=True)["temperature"].values)
            fix = {"at_bound": "widen bounds=",
                   "no_overlap": "check those isotherms, lower min_overlap or override them",
                   "poorly_determined": "the data are flat there (plateau); fix the shift with overrides= or wlf="}[name]
            warnings.warn(f"shift_factors: {name.replace('_', ' ')} at T = {np.round(temps, 3).tolist()} degC "
                          f"(see shift_flag); {fix}.", FitWarning, stacklevel=3)


__all__ = ["shift_factors", "pair_shift", "pair_mismatch", "solve_network", "FLAGS"]
