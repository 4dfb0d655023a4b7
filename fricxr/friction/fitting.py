"""Identification of b, tau0 and v_c from measured wet and dry friction (MODEL.md section 8).

Two layers live here.

Kernels (plain numpy arrays, one case at a time)
    :func:`fit_b` (wet data -> b, MODEL 8.2), :func:`fit_adhesion`
    (dry data with b fixed -> tau0, v_c, MODEL 8.3), :func:`fit_joint`
    (b, tau0, v_c on wet and dry data together), :func:`friction_model`
    (Eqs. 8, 15, 16 given mu1 = mu_Hys(b = 1) and A_c/A0) and
    :func:`friction_band` (delta-method confidence band of mu(v)).
    They take ``mu1(v)`` (the hysteresis friction computed with b = 1, which
    is exact because mu_Hys is linear in b, A18) and the contact-area ratio
    ``ac(v)``; no contact mechanics is solved during a fit.

Labelled function
    :func:`fit` turns a measured friction Dataset (``mu`` over ``velocity``
    with a ``condition`` coordinate and any ``filler``/``substrate`` dims)
    into one Dataset where the fitted parameters, their errors and the
    simulation sit beside the measurement on the same coordinates.

Every final estimate comes from an lmfit ``Minimizer`` started at the closed
form (b) or at the profile optimum (tau0, v_c); its standard errors are the
lmfit ones (covariance from the Jacobian, scaled by the reduced chi-square).
v_c is fitted as ``log10_vc`` because its uncertainty is multiplicative;
``vc_stderr`` is the delta-method value ``vc ln(10) se(log10 vc)`` and
confidence intervals for v_c are built in log space.
"""

from __future__ import annotations

import dataclasses
import json
import warnings

import numpy as np
from scipy import optimize, stats

from ..errors import FitError, FitWarning
from .adhesion import shear_strength

# ---------------------------------------------------------------------------
# flags (CF flag_masks / flag_meanings of the ``fit_flag`` variable)
# ---------------------------------------------------------------------------

FLAG_OK = 0
FLAG_TOO_FEW_POINTS = 1
FLAG_NO_ADHESION_SIGNAL = 2
FLAG_AT_BOUND = 4
FLAG_NOT_CONVERGED = 8
FLAG_POORLY_DETERMINED = 16
FLAG_NO_DATA = 32
FLAG_NO_STDERR = 64

FLAG_MEANINGS = {
    FLAG_TOO_FEW_POINTS: "too_few_points",
    FLAG_NO_ADHESION_SIGNAL: "no_adhesion_signal",
    FLAG_AT_BOUND: "parameter_at_bound",
    FLAG_NOT_CONVERGED: "not_converged",
    FLAG_POORLY_DETERMINED: "poorly_determined",
    FLAG_NO_DATA: "no_data",
    FLAG_NO_STDERR: "no_stderr",
}

#: flags after which the parameter values are NaN (undeterminable)
FATAL_FLAGS = FLAG_TOO_FEW_POINTS | FLAG_NO_ADHESION_SIGNAL | FLAG_AT_BOUND | FLAG_NO_DATA

RESIDUALS = ("log", "linear")
LN10 = np.log(10.0)


def flag_names(flag: int) -> list[str]:
    """Names of the bits set in a ``fit_flag`` value."""
    return [name for bit, name in FLAG_MEANINGS.items() if int(flag) & bit]


@dataclasses.dataclass
class KernelFit:
    """Result of one fitting kernel (one case, one stage).

    Attributes
    ----------
    names : list of str
        Fitted parameter names, among ``"b"``, ``"tau0"``, ``"log10_vc"``.
    values, stderr : dict
        Parameter value and standard error (NaN when undeterminable);
        ``vc`` [m/s] and its delta-method stderr are added when ``log10_vc``
        was fitted.
    covariance : ndarray, shape (len(names), len(names))
        Covariance of the fitted parameters (NaN when unavailable).
    flag : int
        Bit flags, see :data:`FLAG_MEANINGS`; 0 is a clean fit.
    message : str
        Empty for a clean fit, otherwise what went wrong and what to do.
    mask : ndarray of bool
        Points of the input used in the fit.
    result : lmfit.minimizer.MinimizerResult or None
        The lmfit result of the final refinement.
    """

    names: list
    values: dict
    stderr: dict
    covariance: np.ndarray
    flag: int = FLAG_OK
    message: str = ""
    mask: np.ndarray | None = None
    ndata: int = 0
    nvarys: int = 0
    chisqr: float = np.nan
    redchi: float = np.nan
    aic: float = np.nan
    bic: float = np.nan
    rmse: float = np.nan
    velocity_min: float = np.nan
    velocity_max: float = np.nan
    success: bool = False
    residual: str = "log"
    result: object = None

    @property
    def dof(self) -> int:
        return max(self.ndata - self.nvarys, 0)

    def correlation(self, a: str, b: str) -> float:
        """Correlation of two fitted parameters (NaN when unavailable)."""
        if a not in self.names or b not in self.names:
            return np.nan
        i, j = self.names.index(a), self.names.index(b)
        c = self.covariance
        return float(c[i, j] / np.sqrt(c[i, i] * c[j, j])) if np.all(np.isfinite(c[[i, j], [i, j]])) else np.nan

    def params_json(self) -> str:
        """The lmfit Parameters as a JSON string (``Parameters.dumps``), '' when no lmfit result."""
        return self.result.params.dumps() if self.result is not None else ""


# ---------------------------------------------------------------------------
# model pieces (Eqs. 8, 15, 16)
# ---------------------------------------------------------------------------

def adhesion_basis(velocity, ac, vc, modulus_ratio, n, pressure):
    """mu_Adh per unit tau0 [1/Pa]: ``beta = tau_s(v; tau0=1) A_c/A0 / sigma0`` (Eqs. 15, 16).

    Parameters
    ----------
    velocity : array_like [m/s]
    ac : array_like [1]
        Real over nominal contact area A_c/A0 at ``velocity``.
    vc : float or array_like [m/s]
        Critical velocity; an array with a trailing length-1 axis gives a
        grid of bases (used by the tau0 profile).
    modulus_ratio, n : float
        E_inf/E0 and the adhesion exponent (from DMA, not fitted).
    pressure : float [Pa]
        Nominal pressure sigma0.
    """
    return shear_strength(velocity, 1.0, vc, modulus_ratio, n) * np.asarray(ac, dtype=float) / pressure


def friction_model(velocity, mu1, ac, b, tau0, vc, modulus_ratio, n, pressure):
    """Total friction mu = b mu1 + tau_s A_c/(sigma0 A0), MODEL.md Eqs. (8), (10), (15), (16).

    Returns ``(mu, mu_hys, mu_adh)``; with ``tau0 = 0`` this is wet friction.
    """
    mu_hys = b * np.asarray(mu1, dtype=float)
    mu_adh = tau0 * adhesion_basis(velocity, ac, vc, modulus_ratio, n, pressure)
    return mu_hys + mu_adh, mu_hys, mu_adh


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

def _prepare(velocity, mu, *arrays, weights=None, velocity_range=None, residual="log"):
    """Mask of usable points (finite, inside the fit range, positive where logs are taken)."""
    if residual not in RESIDUALS:
        raise FitError(f"residual={residual!r}: use 'log' or 'linear'.")
    v = np.asarray(velocity, dtype=float)
    y = np.asarray(mu, dtype=float)
    if v.shape != y.shape:
        raise FitError(f"velocity {v.shape} and mu {y.shape} have different shapes; give one value of mu per velocity.")
    w = np.ones_like(y) if weights is None else np.broadcast_to(np.asarray(weights, dtype=float), y.shape)
    mask = np.isfinite(v) & np.isfinite(y) & np.isfinite(w) & (w > 0)
    for a in arrays:
        mask &= np.isfinite(np.asarray(a, dtype=float))
    if residual == "log":
        mask &= y > 0
        for a in arrays[:1]:
            mask &= np.asarray(a, dtype=float) > 0
    if velocity_range is not None:
        lo, hi = velocity_range
        if lo is not None:
            mask &= v >= lo
        if hi is not None:
            mask &= v <= hi
    return mask, np.array(w, dtype=float)


def _range(v, mask):
    if not mask.any():
        return np.nan, np.nan
    return float(np.min(v[mask])), float(np.max(v[mask]))


def _empty(names, flag, message, mask=None, residual="log", ndata=0, v=None):
    nan = {k: np.nan for k in names}
    if "log10_vc" in names:
        nan["vc"] = np.nan
    vmin, vmax = _range(v, mask) if (v is not None and mask is not None) else (np.nan, np.nan)
    return KernelFit(names=list(names), values=dict(nan), stderr=dict(nan),
                     covariance=np.full((len(names), len(names)), np.nan), flag=flag, message=message,
                     mask=mask, ndata=ndata, nvarys=len(names), residual=residual,
                     velocity_min=vmin, velocity_max=vmax)


def _finish(names, result, mask, v, residual, resid_fn):
    """Collect an lmfit MinimizerResult into a KernelFit (values, covariance, goodness of fit)."""
    p = result.params
    values = {k: float(p[k].value) for k in names}
    stderr = {k: (np.nan if p[k].stderr is None else float(p[k].stderr)) for k in names}
    cov = np.full((len(names), len(names)), np.nan)
    if getattr(result, "covar", None) is not None:
        order = [k for k in result.var_names]
        for i, a in enumerate(names):
            for j, b in enumerate(names):
                if a in order and b in order:
                    cov[i, j] = result.covar[order.index(a), order.index(b)]
    vmin, vmax = _range(v, mask)
    r = resid_fn(p)
    out = KernelFit(names=list(names), values=values, stderr=stderr, covariance=cov, mask=mask,
                    ndata=int(result.ndata), nvarys=int(result.nvarys), chisqr=float(result.chisqr),
                    redchi=float(result.redchi), aic=float(result.aic), bic=float(result.bic),
                    rmse=float(np.sqrt(np.mean(r ** 2))) if r.size else np.nan,
                    velocity_min=vmin, velocity_max=vmax, success=bool(result.success),
                    residual=residual, result=result)
    if "log10_vc" in names:
        out.values["vc"] = 10.0 ** values["log10_vc"]
        out.stderr["vc"] = out.values["vc"] * LN10 * stderr["log10_vc"]
    if not result.success:
        out.flag |= FLAG_NOT_CONVERGED
        out.message = f"lmfit did not converge ({result.message}); check the start values and the fit range."
    if not np.all(np.isfinite([stderr[k] for k in names])):
        out.flag |= FLAG_NO_STDERR
        out.message = (out.message + " " if out.message else "") + (
            "the covariance could not be estimated (singular Jacobian); the parameters are not separately determined by these data.")
    return out


def _minimize(residual_fn, params):
    import lmfit

    mini = lmfit.Minimizer(residual_fn, params, nan_policy="raise")
    return mini.minimize(method="leastsq")


def _check_bounds(fit, name, lo, hi, rel=1e-6):
    """Flag (and blank) a parameter that ended at one of its bounds."""
    value = fit.values.get(name, np.nan)
    if not np.isfinite(value):
        return fit
    span = max(abs(hi - lo), 1.0) if np.isfinite(hi - lo) else max(abs(value), 1.0)
    if (np.isfinite(lo) and value - lo <= rel * span) or (np.isfinite(hi) and hi - value <= rel * span):
        fit.flag |= FLAG_AT_BOUND
        fit.message = (fit.message + " " if fit.message else "") + (
            f"{name} = {value:.4g} ended at its bound [{lo:.4g}, {hi:.4g}]; the data do not determine it; "
            "widen the bounds or the velocity range.")
    return fit


def _poorly_determined(fit, names, limit=1.0):
    for k in names:
        val, se = fit.values.get(k, np.nan), fit.stderr.get(k, np.nan)
        scale = 1.0 if k == "log10_vc" else abs(val)
        if np.isfinite(val) and np.isfinite(se) and se > limit * scale:
            fit.flag |= FLAG_POORLY_DETERMINED
            what = f"{k} = {val:.4g} +/- {se:.2g}" + (" decades" if k == "log10_vc" else "")
            fit.message = (fit.message + " " if fit.message else "") + (
                f"{what}: poorly determined (standard error above {limit:g}"
                + (" decade" if k == "log10_vc" else " times the value") + ").")
    return fit


def _blank(fit, names):
    for k in names:
        fit.values[k] = np.nan
        fit.stderr[k] = np.nan
    if "log10_vc" in names:
        fit.values["vc"] = fit.stderr["vc"] = np.nan
    fit.covariance = np.full_like(fit.covariance, np.nan)
    return fit


# ---------------------------------------------------------------------------
# wet: b (MODEL 8.2)
# ---------------------------------------------------------------------------

def fit_b_closed_form(mu, mu1, weights=None, residual="log"):
    """Closed-form least-squares b and its standard error (MODEL.md 8.2).

    Linear residuals ``w (mu - b mu1)``: ``b = sum w^2 mu mu1 / sum w^2 mu1^2``,
    ``var b = s^2 / sum w^2 mu1^2``. Log residuals ``w (ln mu - ln b - ln mu1)``:
    ``ln b = sum w^2 (ln mu - ln mu1) / sum w^2``, ``var ln b = s^2 / sum w^2``.
    ``s^2`` is the residual variance (chi-square over N - 1).

    Parameters
    ----------
    mu, mu1 : ndarray [1]
        Measured wet friction and mu_Hys computed with b = 1, at the same
        velocities (only finite points are passed here).
    weights : ndarray, optional
        Multiplies each residual (1/sigma for linear, 1/sigma_rel for log).

    Returns
    -------
    b, b_stderr : float
    """
    y, x = np.asarray(mu, dtype=float), np.asarray(mu1, dtype=float)
    w2 = np.ones_like(y) if weights is None else np.asarray(weights, dtype=float) ** 2
    n = y.size
    if residual == "linear":
        sxx = np.sum(w2 * x * x)
        b = np.sum(w2 * x * y) / sxx
        s2 = np.sum(w2 * (y - b * x) ** 2) / max(n - 1, 1)
        return float(b), float(np.sqrt(s2 / sxx)) if n > 1 else np.nan
    d = np.log(y) - np.log(x)
    lnb = np.sum(w2 * d) / np.sum(w2)
    s2 = np.sum(w2 * (d - lnb) ** 2) / max(n - 1, 1)
    b = np.exp(lnb)
    return float(b), float(b * np.sqrt(s2 / np.sum(w2))) if n > 1 else np.nan


def fit_b(velocity, mu, mu1, *, residual="log", weights=None, velocity_range=None, min_points=3,
          b_bounds=(0.0, np.inf)):
    """Fit the excitation-depth factor b to wet friction (MODEL.md 8.2, Eqs. 9, 10).

    mu_wet = b mu1(v) (A18). The closed form gives the start; lmfit refines
    it (identical for linear residuals) and gives the standard error from the
    residual variance.

    Parameters
    ----------
    velocity : ndarray [m/s]
    mu : ndarray [1]
        Measured wet friction (NaN = missing point).
    mu1 : ndarray [1]
        mu_Hys with b = 1 at ``velocity``.
    residual : {'log', 'linear'}
        ``ln mu - ln(b mu1)`` (default; data span decades) or ``mu - b mu1``.
    weights : ndarray, optional
        Multiplies each residual.
    velocity_range : (float or None, float or None), optional
        Fit only ``vmin <= v <= vmax`` [m/s].
    min_points : int
        Fewer usable points give NaN with FLAG_TOO_FEW_POINTS.

    Returns
    -------
    KernelFit
        ``values["b"]``, ``stderr["b"]``, goodness of fit, velocity range used.
    """
    import lmfit

    v = np.asarray(velocity, dtype=float)
    mask, w = _prepare(v, mu, mu1, weights=weights, velocity_range=velocity_range, residual=residual)
    ndata = int(mask.sum())
    if ndata < max(min_points, 2):
        return _empty(["b"], FLAG_TOO_FEW_POINTS,
                      f"wet fit of b: {ndata} usable point(s) in the fit range, at least {max(min_points, 2)} needed; "
                      "widen the velocity range or add measurements.", mask, residual, ndata, v)
    y, x, wm = np.asarray(mu, float)[mask], np.asarray(mu1, float)[mask], w[mask]
    if not np.any(x > 0):
        return _empty(["b"], FLAG_NO_DATA, "wet fit of b: mu_hys(b=1) is zero at every velocity; check the simulation.",
                      mask, residual, ndata, v)
    b0, _ = fit_b_closed_form(y, x, wm, residual)
    lo, hi = b_bounds

    def resid(p):
        b = p["b"].value
        r = (np.log(y) - np.log(b * x)) if residual == "log" else (y - b * x)
        return wm * r

    params = lmfit.Parameters()
    params.add("b", value=float(np.clip(b0, lo + 1e-12, hi)) if np.isfinite(b0) and b0 > 0 else 1.0, min=lo, max=hi)
    result = _minimize(resid, params)
    out = _finish(["b"], result, mask, v, residual, resid)
    out = _check_bounds(out, "b", lo, hi)
    if out.flag & FATAL_FLAGS:
        _blank(out, ["b"])
    return out


# ---------------------------------------------------------------------------
# dry: tau0, vc with b fixed (MODEL 8.3)
# ---------------------------------------------------------------------------

def profile_tau0(log10_vc, velocity, y, ac, modulus_ratio, n, pressure, weights=None):
    """tau0 and the residual sum of squares profiled over log10 v_c (MODEL.md 8.3).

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


def _profile_start(v, y, ac, modulus_ratio, n, pressure, w, vc_bounds, grid_per_decade):
    """Coarse grid plus bounded Brent on the tau0 profile; returns (tau0, log10_vc, at_bound)."""
    llo, lhi = np.log10(vc_bounds[0]), np.log10(vc_bounds[1])
    k = max(int(np.ceil((lhi - llo) * grid_per_decade)) + 1, 5)
    grid = np.linspace(llo, lhi, k)
    tau_g, ssr_g = profile_tau0(grid, v, y, ac, modulus_ratio, n, pressure, w)
    i = int(np.nanargmin(ssr_g))
    step = grid[1] - grid[0]

    def f(lv):
        return float(profile_tau0(np.array([lv]), v, y, ac, modulus_ratio, n, pressure, w)[1][0])

    a, c = max(grid[i] - step, llo), min(grid[i] + step, lhi)
    res = optimize.minimize_scalar(f, bounds=(a, c), method="bounded", options={"xatol": 1e-5})
    lv = float(res.x) if res.fun <= ssr_g[i] else float(grid[i])
    tau0 = float(profile_tau0(np.array([lv]), v, y, ac, modulus_ratio, n, pressure, w)[0][0])
    at_bound = i == 0 or i == k - 1
    return tau0, lv, at_bound, (grid, tau_g, ssr_g)


def fit_adhesion(velocity, mu, mu1, ac, *, b, modulus_ratio, n, pressure, residual="log", weights=None,
                 velocity_range=None, vc_bounds=(1e-9, 1.0), grid_per_decade=20, min_points=4,
                 min_signal=2.0, b_stderr=None):
    """Fit tau0 and v_c to dry friction with b fixed (MODEL.md 8.3, Eqs. 8, 15, 16).

    Target ``mu_dry = b mu1 + tau0 beta(v; v_c)``. Start: tau0 profiled in
    closed form over log10 v_c on a coarse grid of ``grid_per_decade`` points
    per decade inside ``vc_bounds``, then bounded Brent around the grid
    minimum (for log residuals the profile uses linear residuals weighted by
    1/mu, their first-order equivalent). Final estimates, standard errors and
    the tau0-v_c covariance: lmfit (Levenberg-Marquardt) with the chosen
    residuals, parameters ``tau0`` [Pa] and ``log10_vc``.

    Parameters
    ----------
    velocity, mu, mu1, ac : ndarray, shape (N,)
        Velocity [m/s], measured dry friction, mu_Hys(b = 1), A_c/A0.
    b : float
        Excitation-depth factor from the wet fit.
    modulus_ratio, n : float
        E_inf/E0 and n from DMA (Eq. 16, 17); not fitted (MODEL 8.4).
    pressure : float
        Nominal pressure sigma0 [Pa].
    residual, weights, velocity_range, min_points
        As in :func:`fit_b`.
    vc_bounds : (float, float)
        Search interval of v_c [m/s]; a profile minimum at either end flags
        the fit (FLAG_AT_BOUND) and v_c, tau0 become NaN.
    min_signal : float
        The adhesion signal is accepted when tau0 exceeds ``min_signal``
        standard errors; otherwise FLAG_NO_ADHESION_SIGNAL and NaN values.
    b_stderr : float, optional
        Standard error of b; when given, it is propagated into the
        covariance of (tau0, log10_vc) (first order, b and the dry noise
        independent).

    Returns
    -------
    KernelFit
        ``values`` with tau0 [Pa], log10_vc, vc [m/s]; covariance over (tau0, log10_vc).
    """
    import lmfit

    names = ["tau0", "log10_vc"]
    v = np.asarray(velocity, dtype=float)
    if not (np.isfinite(b) and b >= 0):
        return _empty(names, FLAG_NO_DATA, f"dry fit: b = {b} is not a valid excitation-depth factor; fit b on wet data first "
                      "or give b.", None, residual, 0, None)
    if not (0 < vc_bounds[0] < vc_bounds[1]):
        raise FitError(f"vc_bounds={vc_bounds}: give 0 < vc_min < vc_max in m/s.")
    mask, w = _prepare(v, mu, mu1, ac, weights=weights, velocity_range=velocity_range, residual=residual)
    mask &= np.asarray(ac, dtype=float) > 0
    ndata = int(mask.sum())
    if ndata < max(min_points, 3):
        return _empty(names, FLAG_TOO_FEW_POINTS,
                      f"dry fit of tau0, vc: {ndata} usable point(s), at least {max(min_points, 3)} needed; "
                      "widen the velocity range or add measurements.", mask, residual, ndata, v)
    vm = v[mask]
    ym, x, a, wm = np.asarray(mu, float)[mask], np.asarray(mu1, float)[mask], np.asarray(ac, float)[mask], w[mask]
    target = ym - b * x
    wp = wm / ym if residual == "log" else wm
    tau_start, lv_start, grid_bound, _ = _profile_start(vm, target, a, modulus_ratio, n, pressure, wp,
                                                        vc_bounds, grid_per_decade)
    llo, lhi = np.log10(vc_bounds[0]), np.log10(vc_bounds[1])

    def model(p):
        return b * x + p["tau0"].value * adhesion_basis(vm, a, 10.0 ** p["log10_vc"].value, modulus_ratio, n, pressure)

    def resid(p):
        m = model(p)
        if residual == "log":
            return wm * (np.log(ym) - np.log(np.maximum(m, 1e-300)))
        return wm * (ym - m)

    if not (tau_start > 0):
        out = _empty(names, FLAG_NO_ADHESION_SIGNAL,
                     f"dry fit: no adhesion signal (mu_dry - b mu_hys1 does not rise above zero; profile tau0 = {tau_start:.3g} Pa); "
                     "tau0 and vc are undetermined. Check b, the dry data or fit the data as wet.", mask, residual, ndata, v)
        return out
    params = lmfit.Parameters()
    params.add("tau0", value=tau_start, min=0.0)
    params.add("log10_vc", value=float(np.clip(lv_start, llo, lhi)), min=llo, max=lhi)
    result = _minimize(resid, params)
    out = _finish(names, result, mask, v, residual, resid)
    if b_stderr is not None and np.isfinite(b_stderr) and b_stderr > 0 and np.all(np.isfinite(out.covariance)):
        out = _propagate_b(out, vm, x, a, wm, ym, b, b_stderr, modulus_ratio, n, pressure, residual)
    out = _check_bounds(out, "log10_vc", llo, lhi, rel=1e-4)
    if grid_bound and not out.flag & FLAG_AT_BOUND:
        out.flag |= FLAG_AT_BOUND
        out.message = (out.message + " " if out.message else "") + (
            f"the tau0 profile has its minimum at the end of vc_bounds {vc_bounds} m/s; vc is not determined by these data.")
    t, se = out.values["tau0"], out.stderr["tau0"]
    if not out.flag & FATAL_FLAGS and (not np.isfinite(se) or t < min_signal * se):
        out.flag |= FLAG_NO_ADHESION_SIGNAL
        out.message = (out.message + " " if out.message else "") + (
            f"no significant adhesion signal: tau0 = {t:.3g} +/- {se:.2g} Pa (below {min_signal:g} standard errors); "
            "tau0 and vc are undetermined.")
    if out.flag & FATAL_FLAGS:
        out.message += f" (estimates before blanking: tau0 = {t:.4g} Pa, vc = {out.values['vc']:.4g} m/s)"
        _blank(out, names)
    else:
        _poorly_determined(out, names)
    return out


def _jacobian_dry(vm, x, a, b, tau0, lv, modulus_ratio, n, pressure):
    """d mu / d(b, tau0, log10_vc) of the dry model (Eqs. 8, 15, 16)."""
    vc = 10.0 ** lv
    u = 1.0 + vc / vm
    beta = adhesion_basis(vm, a, vc, modulus_ratio, n, pressure)
    d_beta_dlv = a / pressure * modulus_ratio * (-n) * u ** (-n - 1.0) * (vc / vm) * LN10
    return np.stack([x, beta, tau0 * d_beta_dlv], axis=-1)


def _propagate_b(out, vm, x, a, wm, ym, b, b_stderr, modulus_ratio, n, pressure, residual):
    """Add the b uncertainty to cov(tau0, log10_vc): cov += (J^T J)^-1 J^T g var_b g^T J (J^T J)^-1."""
    tau0, lv = out.values["tau0"], out.values["log10_vc"]
    jac = _jacobian_dry(vm, x, a, b, tau0, lv, modulus_ratio, n, pressure)
    if residual == "log":
        mu = b * x + tau0 * adhesion_basis(vm, a, 10.0 ** lv, modulus_ratio, n, pressure)
        jac = jac / mu[:, None]
    jac = jac * wm[:, None]
    jt, gb = jac[:, 1:], jac[:, 0]
    try:
        sens = np.linalg.solve(jt.T @ jt, jt.T @ gb)  # d(theta)/d(b)
    except np.linalg.LinAlgError:
        return out
    out.covariance = out.covariance + np.outer(sens, sens) * b_stderr ** 2
    out.stderr["tau0"] = float(np.sqrt(out.covariance[0, 0]))
    out.stderr["log10_vc"] = float(np.sqrt(out.covariance[1, 1]))
    out.stderr["vc"] = out.values["vc"] * LN10 * out.stderr["log10_vc"]
    return out


# ---------------------------------------------------------------------------
# joint b, tau0, vc on wet and dry data
# ---------------------------------------------------------------------------

def fit_joint(velocity, mu_wet, mu_dry, mu1, ac, *, modulus_ratio, n, pressure, residual="log", weights_wet=None,
              weights_dry=None, velocity_range=None, vc_bounds=(1e-9, 1.0), grid_per_decade=20, min_signal=2.0):
    """Fit b, tau0 and v_c together to wet and dry friction (option of MODEL.md 8).

    Starts from the sequential estimates (:func:`fit_b` then
    :func:`fit_adhesion`) and refines all three with one lmfit call on the
    stacked wet and dry residuals; the covariance then includes the b-tau0-v_c
    correlations.

    Returns
    -------
    KernelFit
        Parameters (b, tau0, log10_vc) and vc; ``mask`` is the concatenation
        of the wet and dry masks.
    """
    import lmfit

    names = ["b", "tau0", "log10_vc"]
    wet = fit_b(velocity, mu_wet, mu1, residual=residual, weights=weights_wet, velocity_range=velocity_range)
    if wet.flag & FATAL_FLAGS:
        return _empty(names, wet.flag, "joint fit: " + wet.message, None, residual, wet.ndata, None)
    dry = fit_adhesion(velocity, mu_dry, mu1, ac, b=wet.values["b"], modulus_ratio=modulus_ratio, n=n,
                       pressure=pressure, residual=residual, weights=weights_dry, velocity_range=velocity_range,
                       vc_bounds=vc_bounds, grid_per_decade=grid_per_decade, min_signal=min_signal)
    if dry.flag & FATAL_FLAGS:
        out = _empty(names, dry.flag, "joint fit: " + dry.message, None, residual, dry.ndata, None)
        out.values["b"], out.stderr["b"] = wet.values["b"], wet.stderr["b"]
        return out
    v = np.asarray(velocity, float)
    mw, md = wet.mask, dry.mask
    yw, xw = np.asarray(mu_wet, float)[mw], np.asarray(mu1, float)[mw]
    yd, xd, ad, vd = np.asarray(mu_dry, float)[md], np.asarray(mu1, float)[md], np.asarray(ac, float)[md], v[md]
    ww = _prepare(v, mu_wet, weights=weights_wet)[1][mw]
    wd = _prepare(v, mu_dry, weights=weights_dry)[1][md]
    llo, lhi = np.log10(vc_bounds[0]), np.log10(vc_bounds[1])

    def resid(p):
        b, tau0, lv = p["b"].value, p["tau0"].value, p["log10_vc"].value
        m_w = b * xw
        m_d = b * xd + tau0 * adhesion_basis(vd, ad, 10.0 ** lv, modulus_ratio, n, pressure)
        if residual == "log":
            return np.concatenate([ww * (np.log(yw) - np.log(m_w)), wd * (np.log(yd) - np.log(np.maximum(m_d, 1e-300)))])
        return np.concatenate([ww * (yw - m_w), wd * (yd - m_d)])

    params = lmfit.Parameters()
    params.add("b", value=wet.values["b"], min=0.0)
    params.add("tau0", value=dry.values["tau0"], min=0.0)
    params.add("log10_vc", value=dry.values["log10_vc"], min=llo, max=lhi)
    result = _minimize(resid, params)
    mask = np.concatenate([mw, md])
    out = _finish(names, result, mask, np.concatenate([v, v]), residual, resid)
    out = _check_bounds(out, "log10_vc", llo, lhi, rel=1e-4)
    if out.flag & FATAL_FLAGS:
        _blank(out, names)
    else:
        _poorly_determined(out, names)
    return out


# ---------------------------------------------------------------------------
# confidence band (delta method)
# ---------------------------------------------------------------------------

def friction_band(velocity, mu1, ac, b, tau0, log10_vc, covariance, *, modulus_ratio, n, pressure, level=0.95,
                  dof=None, names=("b", "tau0", "log10_vc")):
    """Delta-method confidence band of the model mu(v) (Eqs. 8, 15, 16).

    ``var mu(v) = g^T C g`` with ``g = d mu / d(b, tau0, log10_vc)``.

    Parameters
    ----------
    covariance : ndarray, shape (3, 3)
        Covariance over ``names`` (NaN entries count as zero correlation
        where the diagonals are finite, e.g. b from a separate wet fit).
    tau0 : float
        0 (or NaN) gives the wet band (hysteresis only).
    level : float
        Two-sided confidence level.
    dof : int, optional
        Degrees of freedom for a Student-t quantile (normal when None).

    Returns
    -------
    lower, upper : ndarray [1]
    """
    v = np.asarray(velocity, dtype=float)
    wet = not np.isfinite(tau0) or tau0 == 0
    t0 = 0.0 if wet else tau0
    lv = log10_vc if np.isfinite(log10_vc) else 0.0
    mu, _, _ = friction_model(v, mu1, ac, b, t0, 10.0 ** lv, modulus_ratio, n, pressure)
    jac = _jacobian_dry(v, np.asarray(mu1, float), np.asarray(ac, float), b, t0, lv, modulus_ratio, n, pressure)
    cov = np.array(covariance, dtype=float, copy=True)
    diag = np.diag(cov).copy()
    cov = np.where(np.isfinite(cov), cov, 0.0)
    if wet:
        cov[1:, :] = 0.0
        cov[:, 1:] = 0.0
    var = np.einsum("...i,ij,...j->...", jac, cov, jac)
    if not np.isfinite(diag[0]) or (not wet and not np.all(np.isfinite(diag[1:]))):
        var = np.full_like(var, np.nan)
    q = stats.norm.ppf(0.5 + level / 2) if dof is None else stats.t.ppf(0.5 + level / 2, dof)
    half = q * np.sqrt(var)
    return mu - half, mu + half


def quantile(level=0.95, dof=None):
    """Two-sided Student-t (or normal when ``dof`` is None) quantile for a confidence level."""
    return float(stats.norm.ppf(0.5 + level / 2) if dof is None or dof <= 0 else stats.t.ppf(0.5 + level / 2, dof))


__all__ = [
    "FLAG_MEANINGS", "KernelFit", "adhesion_basis", "friction_model",
    "fit_b_closed_form", "fit_b", "profile_tau0", "fit_adhesion", "fit_joint", "friction_band",
    "quantile", "flag_names",
]
