"""tau0 and v_c from dry friction with b fixed (THEORY.md §8.3, Eqs. 8, 15, 16).

For fixed v_c the adhesion part is linear in tau0, so tau0 is profiled out
in closed form over a grid of log10 v_c; lmfit refines (tau0, log10_vc) from
the profile optimum and gives the covariance.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...errors import FitError
from .flags import FATAL_FLAGS, FLAG_AT_BOUND, FLAG_NO_ADHESION_SIGNAL, FLAG_NO_DATA, FLAG_TOO_FEW_POINTS
from .kernelfit import blank, check_bounds, empty, finish, minimize, poorly_determined, prepare
from .model import LN10, adhesion_basis, jacobian_dry, residuals
from .settings import VC_BOUNDS, CaseOptions, DryBasis


@dataclasses.dataclass(frozen=True)
class DryPoints:
    """The usable dry points of one case and the DMA constants of its adhesion term."""

    v: np.ndarray
    y: np.ndarray
    x: np.ndarray
    a: np.ndarray
    w: np.ndarray
    pressure: object
    modulus_ratio: float
    n: float

    def model(self, b, tau0, lv):
        """b mu1 + tau0 beta(v; 10**lv) at the points."""
        return b * self.x + tau0 * adhesion_basis(self.v, self.a, 10.0 ** lv, self.modulus_ratio, self.n, self.pressure)



def dry_points(velocity, mu, mu1, ac, pressure, *, modulus_ratio, n, weights=None, velocity_range=None,
               residual="log"):
    """Mask of the usable dry points (as :func:`prepare`, and A_c > 0) and those points as :class:`DryPoints`."""
    v = np.asarray(velocity, dtype=float)
    mask, w = prepare(v, mu, mu1, ac, weights=weights, velocity_range=velocity_range, residual=residual)
    mask &= np.asarray(ac, dtype=float) > 0
    pm = np.broadcast_to(np.asarray(pressure, dtype=float), v.shape)[mask] if np.ndim(pressure) else float(pressure)
    pts = DryPoints(v[mask], np.asarray(mu, float)[mask], np.asarray(mu1, float)[mask], np.asarray(ac, float)[mask],
                    w[mask], pm, modulus_ratio, n)
    return mask, pts

def profile_tau0(log10_vc, velocity, y, ac, modulus_ratio, n, pressure, weights=None):
    """tau0 and the residual sum of squares profiled over log10 v_c (THEORY.md §8.3).

    For fixed v_c the adhesion model y = tau0 beta(v) is linear in tau0:
    ``tau0 = sum w^2 y beta / sum w^2 beta^2``. Vectorised over ``log10_vc``.

    Parameters
    ----------
    log10_vc : ndarray, shape (k,)
        Grid of log10(v_c / (m/s)).
    velocity, y, ac : ndarray, shape (N,)
        Velocities [m/s], adhesion target mu_dry - b mu1 [1], A_c/A0 [1].
    weights : ndarray, shape (N,), optional

    Returns
    -------
    tau0 : ndarray, shape (k,) [Pa]
    ssr : ndarray, shape (k,)
        Weighted residual sum of squares at each grid point.
    """
    lv = np.atleast_1d(np.asarray(log10_vc, dtype=float))[:, None]
    w2 = np.ones_like(y) if weights is None else np.asarray(weights, dtype=float) ** 2
    beta = adhesion_basis(velocity[None, :], ac[None, :], 10.0 ** lv, modulus_ratio, n, pressure)
    sbb = np.sum(w2 * beta * beta, axis=1)
    tau0 = np.sum(w2 * beta * y, axis=1) / sbb
    ssr = np.sum(w2 * (y - tau0[:, None] * beta) ** 2, axis=1)
    return tau0, ssr


def log10_vc_grid(vc_bounds, grid_per_decade):
    """The coarse log10 v_c grid of the profile (at least 5 points)."""
    llo, lhi = np.log10(vc_bounds[0]), np.log10(vc_bounds[1])
    return np.linspace(llo, lhi, max(int(np.ceil((lhi - llo) * grid_per_decade)) + 1, 5))


def refine_profile(grid, ssr_grid, v, y, ac, modulus_ratio, n, pressure, w):
    """Bounded Brent around the grid minimum of the tau0 profile.

    Returns
    -------
    tau0, log10_vc, ssr : float
    at_bound : bool
        The grid minimum lies at an end of the grid.
    """
    i = int(np.nanargmin(ssr_grid))
    step = grid[1] - grid[0]

    def f(lv):
        return float(profile_tau0(np.array([lv]), v, y, ac, modulus_ratio, n, pressure, w)[1][0])

    from scipy import optimize   # on use: scipy.optimize costs 0.1 s at import

    res = optimize.minimize_scalar(f, bounds=(max(grid[i] - step, grid[0]), min(grid[i] + step, grid[-1])),
                                   method="bounded", options={"xatol": 1e-5})
    lv, ssr = (float(res.x), float(res.fun)) if res.fun <= ssr_grid[i] else (float(grid[i]), float(ssr_grid[i]))
    tau0 = float(profile_tau0(np.array([lv]), v, y, ac, modulus_ratio, n, pressure, w)[0][0])
    return tau0, lv, ssr, i in (0, grid.size - 1)


def check_vc_bounds(vc_bounds):
    lo, hi = (float(x) for x in vc_bounds)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise FitError(f"vc_bounds={tuple(vc_bounds)}: give finite 0 < vc_min < vc_max in m/s, e.g. (1e-9, 100).")
    return lo, hi


def fit_adhesion(velocity, mu, basis: DryBasis, *, b, weights=None, b_stderr=None, options: CaseOptions = None):
    """Fit tau0 and v_c to dry friction with b fixed (THEORY.md §8.3, Eqs. 8, 15, 16).

    Target ``mu_dry = b mu1 + tau0 beta(v; v_c)``. Start: tau0 profiled in
    closed form over log10 v_c on a coarse grid of ``grid_per_decade`` points
    per decade inside ``vc_bounds``, then bounded Brent around the grid
    minimum (for log residuals the profile uses linear residuals weighted by
    1/mu, their first-order equivalent). Final estimates, standard errors and
    the tau0-v_c covariance: lmfit (Levenberg-Marquardt) with the chosen
    residuals, parameters ``tau0`` [Pa] and ``log10_vc``.

    Parameters
    ----------
    velocity, mu : ndarray, shape (N,)
        Velocity [m/s], measured dry friction.
    basis : DryBasis
        mu_Hys(b = 1), A_c/A0 (shape (N,)), the nominal pressure sigma0 [Pa] and E_inf/E0, n from DMA
        (Eqs. 16, 17; not fitted, THEORY.md §8.4).
    b : float
        Excitation-depth factor from the wet fit.
    weights : ndarray, optional
        Multiplies each residual (as in :func:`fit_b`).
    b_stderr : float, optional
        Standard error of b; when given, it is propagated into the
        covariance of (tau0, log10_vc) (first order, b and the dry noise
        independent).
    options : CaseOptions, optional
        The fit settings, taken as given: ``residual``, the dry ``velocity_range``, ``vc_bounds`` (a
        profile minimum at either end flags the fit, FLAG_AT_BOUND, and v_c, tau0 become NaN),
        ``grid_per_decade``, ``min_signal`` (tau0 must exceed that many standard errors, else
        FLAG_NO_ADHESION_SIGNAL and NaN values) and ``min_points`` (default 4).

    Returns
    -------
    KernelFit
        ``values`` with tau0 [Pa], log10_vc, vc [m/s]; covariance over (tau0, log10_vc).
    """
    import lmfit

    opts = CaseOptions() if options is None else options
    residual, vc_bounds, grid_per_decade = opts.residual, opts.vc_bounds, opts.grid_per_decade
    mu1, ac, pressure, modulus_ratio, n = basis
    names = ["tau0", "log10_vc"]
    v = np.asarray(velocity, dtype=float)
    if not (np.isfinite(b) and b >= 0):
        return empty(names, FLAG_NO_DATA, f"dry fit: b = {b} is not a valid excitation-depth factor; fit b on wet data "
                     "first or give b.", None, residual, 0, None)
    llo, lhi = np.log10(check_vc_bounds(vc_bounds))
    mask, pts = dry_points(v, mu, mu1, ac, pressure, modulus_ratio=modulus_ratio, n=n, weights=weights,
                           velocity_range=opts.range_for("dry"), residual=residual)
    ndata = int(mask.sum())
    need = max(opts.points_for(4), 3)
    if ndata < need:
        return empty(names, FLAG_TOO_FEW_POINTS, f"dry fit of tau0, vc: {ndata} usable point(s), at least {need} "
                     "needed; widen the velocity range or add measurements.", mask, residual, ndata, v)
    vm, ym, x, a, wm, pm = pts.v, pts.y, pts.x, pts.a, pts.w, pts.pressure
    target = ym - b * x
    wp = wm / ym if residual == "log" else wm
    grid = log10_vc_grid(vc_bounds, grid_per_decade)
    ssr_grid = profile_tau0(grid, vm, target, a, modulus_ratio, n, pm, wp)[1]
    tau_start, lv_start, _, grid_bound = refine_profile(grid, ssr_grid, vm, target, a, modulus_ratio, n, pm, wp)
    if not (tau_start > 0):
        return empty(names, FLAG_NO_ADHESION_SIGNAL,
                     f"dry fit: no adhesion signal (mu_dry - b mu_hys1 does not rise above zero; profile tau0 = "
                     f"{tau_start:.3g} Pa); tau0 and vc are undetermined. Check b, the dry data or fit the data as wet.",
                     mask, residual, ndata, v)

    def resid(p):
        return residuals(ym, pts.model(b, p["tau0"].value, p["log10_vc"].value), wm, residual)

    params = lmfit.Parameters()
    params.add("tau0", value=tau_start, min=0.0)
    params.add("log10_vc", value=float(np.clip(lv_start, llo, lhi)), min=llo, max=lhi)
    out = finish(names, minimize(resid, params), mask, v, residual)
    if b_stderr is not None and np.isfinite(b_stderr) and b_stderr > 0 and np.all(np.isfinite(out.covariance)):
        propagate_b(out, pts, b, b_stderr, residual)
    check_bounds(out, "log10_vc", llo, lhi, rel=1e-4)
    if grid_bound and not out.flag & FLAG_AT_BOUND:
        out.note(FLAG_AT_BOUND, f"the tau0 profile has its minimum at the end of vc_bounds {tuple(vc_bounds)} m/s; "
                 "vc is not determined by these data.")
    return _signal_or_blank(out, names, opts.min_signal)


def _signal_or_blank(out, names, min_signal):
    """Flag an insignificant tau0; blank fatal fits (keeping the estimates in the message)."""
    t, se = out.values["tau0"], out.stderr["tau0"]
    if not out.flag & FATAL_FLAGS and (not np.isfinite(se) or t < min_signal * se):
        out.note(FLAG_NO_ADHESION_SIGNAL, f"no significant adhesion signal: tau0 = {t:.3g} +/- {se:.2g} Pa (below "
                 f"{min_signal:g} standard errors); tau0 and vc are undetermined.")
    if out.flag & FATAL_FLAGS:
        out.message += f" (estimates before blanking: tau0 = {t:.4g} Pa, vc = {out.values['vc']:.4g} m/s)"
        blank(out, names)
    else:
        poorly_determined(out, names)
    return out


def propagate_b(out, pts: DryPoints, b, b_stderr, residual):
    """Add the b uncertainty to cov(tau0, log10_vc): cov += s s^T var_b with s = d(theta)/d(b)."""
    tau0, lv = out.values["tau0"], out.values["log10_vc"]
    jac = jacobian_dry(pts.v, pts.x, pts.a, b, tau0, lv, pts.modulus_ratio, pts.n, pts.pressure)
    if residual == "log":
        jac = jac / pts.model(b, tau0, lv)[:, None]
    jac = jac * pts.w[:, None]
    jt, gb = jac[:, 1:], jac[:, 0]
    try:
        sens = np.linalg.solve(jt.T @ jt, jt.T @ gb)
    except np.linalg.LinAlgError:
        return out
    out.covariance = out.covariance + np.outer(sens, sens) * b_stderr ** 2
    out.stderr["tau0"] = float(np.sqrt(out.covariance[0, 0]))
    out.stderr["log10_vc"] = float(np.sqrt(out.covariance[1, 1]))
    out.stderr["vc"] = out.values["vc"] * LN10 * out.stderr["log10_vc"]
    p = out.result.params  # keep the stored lmfit parameters consistent with the reported errors
    for k in ("tau0", "log10_vc", "vc"):
        p[k].stderr = out.stderr[k]
    r = out.correlation("tau0", "log10_vc")
    p["tau0"].correl = {"log10_vc": r}
    p["log10_vc"].correl = {"tau0": r}
    out.result.covar = out.covariance.copy()
    return out


__all__ = ["profile_tau0", "fit_adhesion", "VC_BOUNDS", "DryPoints", "dry_points"]
