"""b, tau0 and v_c from dry friction alone, by profiling b (THEORY.md §8).

mu_dry = b mu1(v) + tau0 beta(v; v_c): for fixed b and v_c the model is
linear in tau0, so the objective is profiled in closed form over a grid of
(b, log10 v_c); its minimum over v_c at each b is the profile of b.  lmfit
then refines (b, tau0, log10_vc) from the best grid point.  b is only
identified when the hysteresis and adhesion terms have different shapes
over the measured velocities (data on both sides of v_c, and a rising mu1);
the profile says how well, and :func:`fit_dry` flags a flat one.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .dry import DryPoints, _signal_or_blank, check_vc_bounds, dry_points, log10_vc_grid, profile_tau0, refine_profile
from .flags import FATAL_FLAGS, FLAG_B_NOT_IDENTIFIABLE, FLAG_NO_ADHESION_SIGNAL, FLAG_TOO_FEW_POINTS
from .kernelfit import KernelFit, check_bounds, empty, finish, minimize
from .model import adhesion_basis, residuals
from .settings import B_RANGE, CaseOptions, DryBasis
#: a 95 % profile interval of b wider than this ratio (upper/lower) flags b as not identifiable
B_SPREAD = 2.0


@dataclasses.dataclass
class BProfile:
    """The profile of b: the objective with tau0 and v_c re-optimised at each b.

    Attributes
    ----------
    b : ndarray
        Grid of b (log-spaced over ``b_range``).
    chisqr : ndarray
        Objective (weighted residual sum of squares in the fit's residual
        metric) at each b with tau0, v_c at their best values for that b.
    tau0, log10_vc : ndarray
        The profiled tau0 [Pa] and log10 v_c at each b.
    lower, upper : float
        Profile-likelihood confidence interval of b (NaN where the profile
        does not rise above the threshold inside ``b_range``).
    """

    b: np.ndarray
    chisqr: np.ndarray
    tau0: np.ndarray
    log10_vc: np.ndarray
    lower: float = np.nan
    upper: float = np.nan


def b_grid(b_range=B_RANGE, per_decade=20):
    """Log-spaced grid of b over ``b_range`` (at least 11 points)."""
    lo, hi = np.log10(b_range[0]), np.log10(b_range[1])
    return np.logspace(lo, hi, max(int(np.ceil((hi - lo) * per_decade)) + 1, 11))


def profile_b(b_values, velocity, mu, basis: DryBasis, *, weights=None, options: CaseOptions = None, exact=False):
    """Profile of the dry objective over b (tau0 in closed form, v_c on a grid), THEORY.md §8.

    At each b, tau0 is the closed-form least-squares value for each v_c of
    the log10 v_c grid (residuals weighted by 1/mu for log residuals, their
    first-order equivalent); the best grid point is refined by a parabola
    through its neighbours (``exact=True``: bounded Brent) and the objective
    is evaluated there in the fit's own residual metric.

    Parameters
    ----------
    b_values : ndarray, shape (k,)
        Values of b to profile.
    velocity, mu : ndarray, shape (N,)
        Usable dry points only: velocity [m/s], mu_dry.
    basis : DryBasis
        mu_Hys(b = 1), A_c/A0 at those points, the nominal pressure [Pa] and E_inf/E0, n.
    weights : ndarray, optional
        Multiplies each residual.
    options : CaseOptions, optional
        ``residual``, ``vc_bounds`` and ``grid_per_decade`` of the fit, taken as given.

    Returns
    -------
    BProfile
        Without the interval (see :func:`fit_dry`).
    """
    opts = CaseOptions() if options is None else options
    residual, vc_bounds, grid_per_decade = opts.residual, opts.vc_bounds, opts.grid_per_decade
    modulus_ratio, n, pressure = basis.modulus_ratio, basis.n, basis.pressure
    v, y, x, a = (np.asarray(t, dtype=float) for t in (velocity, mu, basis.mu1, basis.ac))
    w = np.ones_like(y) if weights is None else np.asarray(weights, dtype=float)
    wp = w / y if residual == "log" else w
    grid = log10_vc_grid(vc_bounds, grid_per_decade)
    bs = np.atleast_1d(np.asarray(b_values, dtype=float))
    target = y[None, :] - bs[:, None] * x[None, :]                                                      # (k, N)
    if exact:
        lv = np.empty(bs.size)
        for i in range(bs.size):
            ssr_i = profile_tau0(grid, v, target[i], a, modulus_ratio, n, pressure, wp)[1]
            lv[i] = refine_profile(grid, ssr_i, v, target[i], a, modulus_ratio, n, pressure, wp)[1]
    else:
        lv = _grid_minimum(grid, _ssr_grid(grid, v, target, a, modulus_ratio, n, pressure, wp))
    beta = adhesion_basis(v[None, :], a[None, :], 10.0 ** lv[:, None], modulus_ratio, n, pressure)      # (k, N)
    w2 = wp ** 2
    tau0 = np.maximum(np.sum(w2 * beta * target, axis=1) / np.sum(w2 * beta * beta, axis=1), 0.0)
    model = bs[:, None] * x[None, :] + tau0[:, None] * beta
    chi = np.sum(residuals(y[None, :], model, w[None, :], residual) ** 2, axis=1)
    return BProfile(b=bs, chisqr=chi, tau0=tau0, log10_vc=lv)


def _ssr_grid(grid, v, target, a, modulus_ratio, n, pressure, wp):
    """Residual sum of squares over (b, log10 v_c) with tau0 >= 0 profiled out, shape (k, g)."""
    beta = adhesion_basis(v[None, :], a[None, :], 10.0 ** grid[:, None], modulus_ratio, n, pressure)   # (g, N)
    w2 = wp ** 2
    stb = (target * w2) @ beta.T
    sbb = np.sum(w2 * beta * beta, axis=1)
    stt = np.sum(w2 * target * target, axis=1)
    return np.where(stb > 0, stt[:, None] - stb ** 2 / sbb, stt[:, None])


def _grid_minimum(grid, ssr):
    """log10 v_c of the minimum of each row: the grid minimum refined by a parabola through its neighbours."""
    i = np.clip(np.argmin(ssr, axis=1), 1, grid.size - 2)
    rows = np.arange(ssr.shape[0])
    f0, f1, f2 = ssr[rows, i - 1], ssr[rows, i], ssr[rows, i + 1]
    den = f0 - 2 * f1 + f2
    step = grid[1] - grid[0]
    shift = np.where(den > 0, 0.5 * (f0 - f2) / np.where(den > 0, den, 1.0), 0.0)
    return grid[i] + np.clip(shift, -1.0, 1.0) * step


def profile_interval(chisqr_of, b_hat, chisqr_min, dof, b_range, level=0.95):
    """Profile-likelihood interval of b: where chi2(b) <= chi2_min (1 + F(1, dof; level) / dof).

    ``chisqr_of(b)`` is the profiled objective at one b.  Each end is found
    by Brent's method between ``b_hat`` and the first point of a log grid
    outward where the profile exceeds the threshold.

    Returns (lower, upper, closed): an end that does not rise above the
    threshold inside ``b_range`` is NaN and ``closed`` is False.
    """
    from scipy.optimize import brentq

    if dof <= 0 or not np.isfinite(chisqr_min) or not np.isfinite(b_hat):
        return np.nan, np.nan, False
    from scipy import stats   # on use: scipy.stats costs 0.25 s at import

    limit = chisqr_min * (1.0 + stats.f.ppf(level, 1, dof) / dof)

    def excess(lb):
        return chisqr_of(float(np.exp(lb))) - limit

    ends = []
    for edge in (b_range[0], b_range[1]):
        steps = np.linspace(np.log(b_hat), np.log(edge), 25)[1:]
        inner, end = np.log(b_hat), np.nan
        for lb in steps:
            if excess(lb) > 0:
                end = float(np.exp(brentq(excess, inner, lb, xtol=1e-4))) if excess(inner) < 0 else float(np.exp(inner))
                break
            inner = lb
        ends.append(end)
    return ends[0], ends[1], bool(np.all(np.isfinite(ends)))


def fit_dry(velocity, mu, basis: DryBasis, *, weights=None, options: CaseOptions = None):
    """Fit b, tau0 and v_c to dry friction alone by profiling b (THEORY.md §8).

    The profile of b (:func:`profile_b`, tau0 and v_c solved inside) gives
    the start and a profile-likelihood interval; lmfit refines all three
    parameters on the dry residuals and gives the covariance.  b is flagged
    ``b_not_identifiable`` (values kept) when its profile interval reaches
    an end of ``b_range``, the best b lies at a bound, or the interval spans
    more than a factor :data:`B_SPREAD`.

    Parameters
    ----------
    velocity, mu : ndarray, shape (N,)
        Velocity [m/s], measured dry friction.
    basis : DryBasis
        mu_Hys(b = 1), A_c/A0, the nominal pressure [Pa] and E_inf/E0, n from DMA (Eqs. 16, 17; not fitted).
    weights : ndarray, optional
        Multiplies each residual.
    options : CaseOptions, optional
        The fit settings, taken as given: ``residual``, the dry ``velocity_range``, ``b_range`` (search
        range of b, default 0.1 to 1000), ``vc_bounds``, ``grid_per_decade``, ``min_signal``,
        ``min_points`` (default 5) and ``level`` (confidence level of the profile interval of b), as in
        :func:`fit_adhesion`.

    Returns
    -------
    (KernelFit, BProfile)
        The fit over (b, tau0, log10_vc) and the profile of b (None when
        there are too few points).
    """
    import lmfit

    opts = CaseOptions() if options is None else options
    residual, b_range, vc_bounds, grid_per_decade = opts.residual, opts.b_range, opts.vc_bounds, opts.grid_per_decade
    mu1, ac, pressure, modulus_ratio, n = basis
    names = ["b", "tau0", "log10_vc"]
    v = np.asarray(velocity, dtype=float)
    llo, lhi = np.log10(check_vc_bounds(vc_bounds))
    mask, pts = dry_points(v, mu, mu1, ac, pressure, modulus_ratio=modulus_ratio, n=n, weights=weights,
                           velocity_range=opts.range_for("dry"), residual=residual)
    ndata = int(mask.sum())
    need = max(opts.points_for(5), 4)
    if ndata < need:
        return empty(names, FLAG_TOO_FEW_POINTS, f"dry-only fit of b, tau0, vc: {ndata} usable point(s), at least "
                     f"{need} needed; widen the velocity range or add measurements.", mask, residual, ndata, v), None
    vm, ym, x, a, wm, pm = pts.v, pts.y, pts.x, pts.a, pts.w, pts.pressure
    points = DryBasis(x, a, pm, modulus_ratio, n)
    prof = profile_b(b_grid(b_range), vm, ym, points, weights=wm, options=opts)
    start = _start(prof, pts, residual, log10_vc_grid(vc_bounds, 2 * grid_per_decade), b_range)
    if start is None:
        return empty(names, FLAG_NO_ADHESION_SIGNAL, "dry-only fit: the best fit has no adhesion (tau0 = 0); the "
                     "data look like hysteresis friction alone: fit them as wet.", mask, residual, ndata, v), prof

    def resid(p):
        return residuals(ym, pts.model(p["b"].value, p["tau0"].value, p["log10_vc"].value), wm, residual)

    params = lmfit.Parameters()
    params.add("b", value=start[0], min=float(b_range[0]), max=float(b_range[1]))
    params.add("tau0", value=start[1], min=0.0)
    params.add("log10_vc", value=float(np.clip(start[2], llo, lhi)), min=llo, max=lhi)
    out = finish(names, minimize(resid, params), mask, v, residual)
    check_bounds(out, "log10_vc", llo, lhi, rel=1e-4)
    chi_min = np.nanmin([out.chisqr, np.nanmin(prof.chisqr)])

    def chisqr_of(b):
        return float(profile_b([b], vm, ym, points, weights=wm, options=opts, exact=True).chisqr[0])

    prof.lower, prof.upper, closed = profile_interval(chisqr_of, out.values["b"], chi_min, ndata - 3, b_range,
                                                      opts.level)
    _check_b_identified(out, prof, closed, b_range, opts.level)
    out = _signal_or_blank(out, names, opts.min_signal)
    if out.flag & FATAL_FLAGS and not out.flag & FLAG_B_NOT_IDENTIFIABLE:
        out.note(FLAG_B_NOT_IDENTIFIABLE, "b, tau0 and vc are not separately identified by these dry data.")
    out.profile = prof
    return out, prof


def linear_start(velocity, y, x, a, *, modulus_ratio, n, pressure, weights, vc_grid):
    """(b, tau0, log10_vc) minimising the weighted squares over a log10 v_c grid, (b, tau0) in closed form.

    For fixed v_c the dry model b mu1 + tau0 beta is linear in (b, tau0):
    the 2 x 2 normal equations are solved at every grid point (b > 0,
    tau0 > 0 required), so the global minimum over v_c is found on the grid.
    Returns None when no grid point has b > 0 and tau0 > 0.
    """
    beta = adhesion_basis(velocity[None, :], a[None, :], 10.0 ** vc_grid[:, None], modulus_ratio, n, pressure)
    w2 = weights ** 2
    sxx, sxy, syy = np.sum(w2 * x * x), np.sum(w2 * x * y), np.sum(w2 * y * y)
    sxb, sbb, sby = beta @ (w2 * x), np.sum(w2 * beta * beta, axis=1), beta @ (w2 * y)
    det = sxx * sbb - sxb ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        b = (sbb * sxy - sxb * sby) / det
        t = (sxx * sby - sxb * sxy) / det
    ssr = np.where((b > 0) & (t > 0) & (det > 0), syy - b * sxy - t * sby, np.inf)
    if not np.isfinite(ssr).any():
        return None
    i = int(np.argmin(ssr))
    return float(b[i]), float(t[i]), float(vc_grid[i])


def _start(prof, pts: DryPoints, residual, vc_grid, b_range):
    """The better start of the b profile and of the linear (b, tau0) profile over v_c, by the fit's objective."""
    starts = []
    k = int(np.nanargmin(prof.chisqr))
    if prof.tau0[k] > 0:
        starts.append((float(prof.b[k]), float(prof.tau0[k]), float(prof.log10_vc[k])))
    lin = linear_start(pts.v, pts.y, pts.x, pts.a, modulus_ratio=pts.modulus_ratio, n=pts.n, pressure=pts.pressure,
                       weights=pts.w / pts.y if residual == "log" else pts.w, vc_grid=vc_grid)
    if lin is not None and b_range[0] <= lin[0] <= b_range[1]:
        starts.append(lin)
    if not starts:
        return None
    return min(starts, key=lambda s: float(np.sum(residuals(pts.y, pts.model(*s), pts.w, residual) ** 2)))


def _check_b_identified(out: KernelFit, prof: BProfile, closed: bool, b_range, level) -> None:
    b = out.values["b"]
    at_edge = not (b_range[0] * 1.001 < b < b_range[1] / 1.001)
    spread = prof.upper / prof.lower if closed else np.inf
    if at_edge or not closed or spread > B_SPREAD:
        where = (f"its {100 * level:.0f} % profile interval [{prof.lower:.3g}, {prof.upper:.3g}]"
                 if closed else f"its profile does not close inside b_range {tuple(b_range)}")
        out.note(FLAG_B_NOT_IDENTIFIABLE,
                 f"b = {b:.3g} is not identified by the dry data alone ({where}{'; b at a bound' if at_edge else ''}): "
                 "measure wet friction, give b=..., or add velocities on both sides of the adhesion peak.")


__all__ = ["BProfile", "profile_b", "profile_interval", "fit_dry", "b_grid", "B_RANGE", "B_SPREAD"]
