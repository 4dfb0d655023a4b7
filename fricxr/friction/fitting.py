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
import xarray as xr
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
        if self.result is None:
            return ""
        # the layout of Parameters.dumps without its (slow, dill-encoded) asteval symbol table
        states = [_jsonable_state(p.__getstate__()) for p in self.result.params.values()]
        return json.dumps({"unique_symbols": {}, "params": states})


def _jsonable_state(state):
    def conv(x):
        if isinstance(x, dict):
            return {str(k): conv(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [conv(v) for v in x]
        if isinstance(x, (np.floating, np.integer, np.bool_)):
            return x.item()
        return x

    return conv(state)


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
    params.add("vc", expr="10**log10_vc")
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
    if out.result is not None:  # keep the stored lmfit parameters consistent with the reported errors
        p = out.result.params
        for k in ("tau0", "log10_vc", "vc"):
            p[k].stderr = out.stderr[k]
        r = out.correlation("tau0", "log10_vc")
        p["tau0"].correl = {"log10_vc": r}
        p["log10_vc"].correl = {"tau0": r}
        out.result.covar = out.covariance.copy()
    return out


# ---------------------------------------------------------------------------
# joint b, tau0, vc on wet and dry data
# ---------------------------------------------------------------------------

def fit_joint(velocity, mu_wet, mu_dry, mu1, ac, *, modulus_ratio, n, pressure, residual="log", weights_wet=None,
              weights_dry=None, velocity_range=None, velocity_range_dry="same", vc_bounds=(1e-9, 1.0),
              grid_per_decade=20, min_signal=2.0):
    """Fit b, tau0 and v_c together to wet and dry friction (option of MODEL.md 8).

    Starts from the sequential estimates (:func:`fit_b` then
    :func:`fit_adhesion`) and refines all three with one lmfit call on the
    stacked wet and dry residuals; the covariance then includes the b-tau0-v_c
    correlations.

    ``velocity_range`` applies to the wet data and, unless
    ``velocity_range_dry`` is given, also to the dry data.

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
    range_dry = velocity_range if isinstance(velocity_range_dry, str) and velocity_range_dry == "same" else velocity_range_dry
    dry = fit_adhesion(velocity, mu_dry, mu1, ac, b=wet.values["b"], modulus_ratio=modulus_ratio, n=n,
                       pressure=pressure, residual=residual, weights=weights_dry, velocity_range=range_dry,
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
    params.add("vc", expr="10**log10_vc")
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
                  dof=None, method="delta", samples=2000, seed=0):
    """Confidence band of the model mu(v) from the parameter covariance (Eqs. 8, 15, 16).

    ``method="delta"``: ``var mu(v) = g^T C g`` with ``g = d mu / d(b, tau0,
    log10_vc)`` and a Student-t (or normal) quantile. ``method="sampling"``:
    percentiles of mu(v) over ``samples`` parameter draws from the normal
    distribution with covariance C (captures the curvature in log10 vc).

    Parameters
    ----------
    covariance : ndarray, shape (3, 3)
        Covariance over (b, tau0, log10_vc); NaN entries count as zero
        correlation where the diagonals are finite (e.g. b from a separate wet fit).
    tau0 : float
        0 (or NaN) gives the wet band (hysteresis only).
    level : float
        Two-sided confidence level.
    dof : int, optional
        Degrees of freedom for a Student-t quantile (normal when None; delta only).

    Returns
    -------
    lower, upper : ndarray [1]
        NaN where the needed variances are unknown.
    """
    if method not in ("delta", "sampling"):
        raise FitError(f"method={method!r}: use 'delta' or 'sampling'.")
    v = np.asarray(velocity, dtype=float)
    mu1, ac = np.asarray(mu1, float), np.asarray(ac, float)
    wet = not np.isfinite(tau0) or tau0 == 0
    t0 = 0.0 if wet else tau0
    lv = log10_vc if np.isfinite(log10_vc) else 0.0
    cov = np.array(covariance, dtype=float, copy=True)
    diag = np.diag(cov).copy()
    cov = np.where(np.isfinite(cov), cov, 0.0)
    if wet:
        cov[1:, :] = 0.0
        cov[:, 1:] = 0.0
    if not np.isfinite(diag[0]) or (not wet and not np.all(np.isfinite(diag[1:]))):
        nan = np.full(v.shape, np.nan)
        return nan, nan.copy()
    if method == "sampling":
        draws = np.random.default_rng(seed).multivariate_normal([b, t0, lv], cov, size=int(samples))
        mus = friction_model(v, mu1, ac, draws[:, :1], draws[:, 1:2], 10.0 ** draws[:, 2:3], modulus_ratio, n, pressure)[0]
        lo, hi = np.percentile(mus, [50 * (1 - level), 50 * (1 + level)], axis=0)
        return lo, hi
    mu = friction_model(v, mu1, ac, b, t0, 10.0 ** lv, modulus_ratio, n, pressure)[0]
    jac = _jacobian_dry(v, mu1, ac, b, t0, lv, modulus_ratio, n, pressure)
    var = np.einsum("...i,ij,...j->...", jac, cov, jac)
    half = quantile(level, dof) * np.sqrt(np.maximum(var, 0.0))
    return mu - half, mu + half


def quantile(level=0.95, dof=None):
    """Two-sided Student-t (or normal when ``dof`` is None) quantile for a confidence level."""
    return float(stats.norm.ppf(0.5 + level / 2) if dof is None or dof <= 0 else stats.t.ppf(0.5 + level / 2, dof))



# ===========================================================================
# labelled API
# ===========================================================================

PARAMETERS = ("b", "tau0", "log10_vc")
CONDITIONS = ("wet", "dry")


def _as_measured(measured):
    """Validated copy of the measured friction as a Dataset with a ``condition`` dim."""
    from .. import schema
    from ..errors import FricxrTypeError, SchemaError

    if isinstance(measured, xr.DataArray):
        measured = measured.to_dataset(name=measured.name or "mu")
    if not isinstance(measured, xr.Dataset):
        raise FricxrTypeError(f"fit: measured must be an xarray Dataset with 'mu' over 'velocity', got {type(measured).__name__}.")
    schema.validate(measured, "friction")
    ds = measured
    if "condition" not in ds.coords:
        raise SchemaError("fit: measured has no 'condition' coordinate; add one with "
                          "ds.expand_dims(condition=['wet']) (or 'dry').")
    if "condition" not in ds["mu"].dims:
        ds = ds.assign(mu=ds["mu"].expand_dims(condition=np.atleast_1d(ds["condition"].values)))
    conds = [str(c) for c in ds["condition"].values]
    bad = sorted(set(conds) - set(CONDITIONS))
    if bad:
        raise SchemaError(f"fit: condition values {bad} are not understood; use 'wet' (lubricated, hysteresis only) and 'dry'.")
    return ds.sortby("velocity")


def _resolve_dma(name, value, material, measured):
    """E_inf/E0 or n (Eq. 16): argument > material variable/attr > (n) Eq. 17 of the material's m
    > the busse2010_materials table (Table 3, T-sweep E_inf/E0 by A12) matched by filler."""
    if value is not None:
        return (value if isinstance(value, xr.DataArray) else xr.DataArray(float(value))), "argument"
    if material is not None:
        if name in getattr(material, "data_vars", {}):
            return material[name], "material"
        if name in getattr(material, "attrs", {}):
            return xr.DataArray(float(material.attrs[name])), "material attrs"
        if name == "n" and "m" in getattr(material, "data_vars", {}):
            from .adhesion import adhesion_exponent

            return xr.apply_ufunc(adhesion_exponent, material["m"]), "Eq. 17 from the material's m"
    if "filler" in measured.dims:
        try:
            from ..datasets import load

            table = load("busse2010_materials")
            col = "modulus_ratio_tsweep" if name == "modulus_ratio" else name
            found = table[col].sel(filler=measured["filler"].values)
            return found.drop_vars("sample", errors="ignore"), \
                "busse2010_materials (Table 3" + (", T-sweep, A12)" if name == "modulus_ratio" else ")")
        except (KeyError, ImportError, ValueError, OSError):  # table absent or fillers not tabulated
            pass
    raise FitError(f"fit: {name} (Eq. 16) is not known; pass {name}=... (from the DMA analysis, Table 3), or give a "
                   f"material with a '{name}' variable.")


def simulate_basis(material, surface, velocity, pressure, **simulate_kwargs):
    """mu_Hys with b = 1 and A_c/A0 from :func:`fricxr.friction.simulate` (the fitting basis).

    Returns
    -------
    xarray.Dataset
        ``mu_hys`` (b = 1) and ``contact_area_ratio`` over the broadcast dims of
        the material, surface and ``velocity``.
    """
    try:
        from .model import simulate
    except ImportError:  # pragma: no cover - layout of the model module
        from . import simulate

    kw = {k: val for k, val in simulate_kwargs.items() if k not in ("b", "tau0", "vc")}
    sim = simulate(material, surface, velocity, pressure, b=1.0, **kw)  # wet run: mu_hys(b = 1), A_c/A0
    out = sim[["mu_hys", "contact_area_ratio"]]
    out.attrs = dict(sim.attrs)
    return out


def _align_basis(basis, ds):
    """Select the basis at the measured coordinates (fillers, substrates, velocities)."""
    for var in ("mu_hys", "contact_area_ratio"):
        if var not in basis:
            raise FitError(f"fit: the simulation basis lacks {var!r}; it must hold mu_hys (computed with b = 1) and "
                           "contact_area_ratio over velocity.")
    basis = basis[["mu_hys", "contact_area_ratio"]]
    for dim in basis.dims:
        if dim not in ds.dims or dim not in basis.coords:
            continue
        want = ds[dim].values
        if basis[dim].dtype.kind in "fc":
            got = basis[dim].values
            idx = [int(np.argmin(np.abs(got - w))) for w in want]
            if not np.allclose(got[idx], want, rtol=1e-9, atol=0):
                missing = [w for w, i in zip(want, idx) if not np.isclose(got[i], w, rtol=1e-9, atol=0)]
                raise FitError(f"fit: the simulation has no {dim} = {missing[:5]}; simulate at the measured {dim} values.")
            basis = basis.isel({dim: idx}).assign_coords({dim: ds[dim]})
        else:
            try:
                basis = basis.sel({dim: want})
            except KeyError:
                raise FitError(f"fit: the simulation lacks some measured {dim} values {list(want)}; "
                               f"it has {list(basis[dim].values)}.") from None
    extra = [d for d in basis.dims if d not in ds.dims]
    if extra:
        raise FitError(f"fit: the simulation has dims {extra} that the measurement lacks; select one case or add "
                       "the dims to the measurement.")
    return basis.drop_vars([c for c in basis.coords if c not in basis.dims and c in ds.coords], errors="ignore")


def _range_for(velocity_range, cond):
    if velocity_range is None:
        return None
    if isinstance(velocity_range, dict):
        return velocity_range.get(cond)
    return tuple(velocity_range)


def _case_label(dims, coords, idx):
    return ", ".join(f"{d}={coords[d][i]!s}" for d, i in zip(dims, idx)) or "single case"


def fit(measured, material=None, surface=None, pressure=None, *, modulus_ratio=None, n=None, b=None,
        residual="log", velocity_range=None, weights=None, joint=False, vc_bounds=(1e-9, 1.0),
        grid_per_decade=20, min_signal=2.0, propagate_b=True, band=None, basis=None, errors="warn",
        simulate_kwargs=None):
    """Fit b (wet), tau0 and v_c (dry) of the DIK model to measured friction (MODEL.md section 8).

    Parameters
    ----------
    measured : xarray.Dataset
        ``mu`` over ``velocity`` [m/s] with a ``condition`` coordinate
        ('wet', 'dry' or both) and any of the ``filler``/``substrate`` dims
        (schema kind ``"friction"``). NaN marks missing points.
    material : xarray.Dataset, optional
        Master curve or Prony representation passed to
        :func:`fricxr.friction.simulate` (dims such as ``filler``); may carry
        ``modulus_ratio`` and ``n`` (or ``m``) variables.
    surface : xarray.Dataset, optional
        Surface descriptors (dims such as ``substrate``).
    pressure : float or xarray.DataArray
        Nominal pressure sigma0 [Pa].
    modulus_ratio, n : float or xarray.DataArray, optional
        E_inf/E0 and the adhesion exponent from the DMA analysis (not
        fitted, MODEL 8.4). Default: the material's variables, then the
        ``busse2010_materials`` table (T-sweep E_inf/E0, A12), then for n
        Eq. 17 of the material's m.
    b : float or xarray.DataArray, optional
        Fixed excitation-depth factor; needed for dry-only data.
    residual : {'log', 'linear'}
        Residuals ``ln mu_meas - ln mu_model`` (default) or ``mu_meas - mu_model``.
    velocity_range : (vmin, vmax) or dict {'wet': (...), 'dry': (...)}, optional
        Fit range [m/s]; None entries leave that side open.
    weights : xarray.DataArray, optional
        Multiplies each residual; broadcast against ``measured.mu``
        (for example 1/sigma); 0 drops a point.
    joint : bool
        Fit b, tau0, v_c together on wet and dry data instead of b on wet,
        then tau0, v_c on dry with b fixed.
    vc_bounds : (float, float)
        Search interval of v_c [m/s] (MODEL 8.3).
    grid_per_decade : int
        Density of the coarse log10 v_c grid of the profile.
    min_signal : float
        tau0 must exceed this many standard errors for an adhesion signal.
    propagate_b : bool
        Add the uncertainty of b into the errors of tau0, v_c (sequential fit).
    band : float, optional
        Confidence level of a delta-method band ``mu_lower``/``mu_upper``.
    basis : xarray.Dataset, optional
        Precomputed ``mu_hys`` (with b = 1) and ``contact_area_ratio`` on the
        measured velocities (see :func:`simulate_basis`); skips the simulation.
    errors : {'warn', 'raise'}
        Undeterminable fits give NaN values, a flag and a FitWarning
        ('warn') or raise FitError ('raise').
    simulate_kwargs : dict, optional
        Further model options passed to ``simulate``.

    Returns
    -------
    xarray.Dataset
        Over the case dims (``filler``, ``substrate``, ...): ``b``, ``tau0``
        [Pa], ``vc`` [m/s], ``log10_vc``, each with ``_stderr``;
        ``tau0_vc_correlation`` and ``correlation`` over (parameter,
        parameter_2); over (``condition``, case dims): ``chisqr``, ``redchi``,
        ``rmse``, ``ndata``, ``velocity_min``, ``velocity_max``, ``fit_flag``,
        ``fit_message``, ``lmfit_params``; over (``condition``, case dims,
        ``velocity``): the measured ``mu`` beside ``mu_simulated``, ``mu_hys``,
        ``mu_adh``, ``residual`` (measured minus simulated), ``fit_mask`` and
        ``contact_area_ratio``.
    """
    from .. import schema

    if errors not in ("warn", "raise"):
        raise FitError(f"errors={errors!r}: use 'warn' or 'raise'.")
    if residual not in RESIDUALS:
        raise FitError(f"residual={residual!r}: use 'log' or 'linear'.")
    ds = _as_measured(measured)
    if pressure is None:
        raise FitError("fit: give the nominal pressure [Pa] (the reference study used 12.3e3 Pa).")
    pressure_da = pressure if isinstance(pressure, xr.DataArray) else xr.DataArray(float(pressure))
    if np.any(pressure_da.values <= 0):
        raise FitError(f"fit: pressure must be positive [Pa], got {pressure_da.values}.")
    if basis is None:
        if material is None or surface is None:
            raise FitError("fit: give material and surface (to simulate mu_hys and A_c/A0) or a precomputed basis.")
        basis = simulate_basis(material, surface, ds["velocity"], pressure_da, **(simulate_kwargs or {}))
    basis = _align_basis(basis, ds)
    conds = [str(c) for c in ds["condition"].values]
    if "dry" in conds or joint:
        R_da, R_src = _resolve_dma("modulus_ratio", modulus_ratio, material, ds)
        n_da, n_src = _resolve_dma("n", n, material, ds)
    else:
        R_da, R_src, n_da, n_src = xr.DataArray(np.nan), "unused", xr.DataArray(np.nan), "unused"
    b_da = None if b is None else (b if isinstance(b, xr.DataArray) else xr.DataArray(float(b)))
    if "wet" not in conds and b_da is None:
        raise FitError("fit: dry data only; b cannot be separated from tau0 without wet data. Give b=... "
                       "(from a wet fit) or add the wet measurement.")
    if joint and not ("wet" in conds and "dry" in conds):
        raise FitError("fit: joint=True needs both wet and dry data.")
    w_da = xr.ones_like(ds["mu"]) if weights is None else xr.broadcast(ds["mu"], weights)[1]

    mu = ds["mu"]
    case_template = xr.broadcast(mu.isel(condition=0, velocity=0, drop=True), basis["mu_hys"].isel(velocity=0, drop=True),
                                 R_da, n_da, pressure_da, *( [b_da] if b_da is not None else []))[0]
    cdims = list(case_template.dims)
    shape = tuple(case_template.sizes[d] for d in cdims)
    order = cdims + ["velocity"]

    def arr(da, with_cond=False):
        dims = (["condition"] if with_cond else []) + order
        return xr.broadcast(da, case_template)[0].transpose(*dims).values

    mu_a = arr(mu, True)
    w_a = arr(w_da, True)
    mu1_a = arr(basis["mu_hys"])
    ac_a = arr(basis["contact_area_ratio"])
    scal = lambda da: xr.broadcast(da, case_template)[0].transpose(*cdims).values  # noqa: E731
    R_a, n_a, p_a = scal(R_da), scal(n_da), scal(pressure_da)
    bfix_a = scal(b_da) if b_da is not None else None
    v = ds["velocity"].values
    ic = {c: conds.index(c) for c in conds}

    nc = len(conds)
    par = {k: np.full(shape, np.nan) for k in ("b", "tau0", "log10_vc", "vc")}
    se = {k: np.full(shape, np.nan) for k in par}
    corr = np.full(shape + (3, 3), np.nan)
    per = {k: np.full((nc,) + shape, np.nan) for k in ("chisqr", "redchi", "rmse", "aic", "bic", "velocity_min", "velocity_max")}
    ndata = np.zeros((nc,) + shape, dtype=np.int64)
    nvarys = np.zeros((nc,) + shape, dtype=np.int64)
    flag = np.zeros((nc,) + shape, dtype=np.int32)
    success = np.zeros((nc,) + shape, dtype=np.int8)
    message = np.full((nc,) + shape, "", dtype=object)
    lmp = np.full((nc,) + shape, "", dtype=object)
    mask_a = np.zeros((nc,) + shape + (v.size,), dtype=np.int8)
    issues = []

    opts = dict(residual=residual, velocity_range=velocity_range, vc_bounds=vc_bounds,
                grid_per_decade=grid_per_decade, min_signal=min_signal, propagate_b=propagate_b)
    labels = {d: case_template[d].values if d in case_template.coords else np.arange(case_template.sizes[d]) for d in cdims}
    for idx in np.ndindex(*shape):
        rows = {c: mu_a[(k,) + idx] for c, k in ic.items()}
        wrows = {c: w_a[(k,) + idx] for c, k in ic.items()}
        b_k = float(bfix_a[idx]) if bfix_a is not None else None
        values, errs, corr[idx], fits = _fit_case(v, rows, wrows, mu1_a[idx], ac_a[idx], float(R_a[idx]), float(n_a[idx]),
                                                  float(p_a[idx]), b_k, joint, opts)
        for key in par:
            par[key][idx], se[key][idx] = values.get(key, np.nan), errs.get(key, np.nan)
        label = _case_label(cdims, labels, idx)
        for c, (kf, m) in fits.items():
            k = ic[c]
            mask_a[(k,) + idx] = (m if m is not None else np.zeros(v.size, bool)).astype(np.int8)
            flag[(k,) + idx] = kf.flag
            success[(k,) + idx] = int(kf.success)
            message[(k,) + idx] = kf.message
            lmp[(k,) + idx] = kf.params_json()
            nvarys[(k,) + idx] = kf.nvarys
            if kf.flag:
                issues.append((kf.flag, f"fit [{label}] {c}: {kf.message}"))
        if "wet" in ic and "wet" not in fits:
            message[(ic["wet"],) + idx] = "b fixed by the argument b=...; the wet data were not fitted."

    # simulation on the measured velocities, goodness of fit per condition
    b_full = par["b"][..., None]
    mu_hys = b_full * mu1_a
    tau_full = np.where(np.isfinite(par["tau0"]), par["tau0"], np.nan)[..., None]
    beta = adhesion_basis(v, ac_a, np.where(np.isfinite(par["vc"]), par["vc"], 1.0)[..., None], R_a[..., None], n_a[..., None],
                          p_a[..., None])
    mu_adh_dry = tau_full * beta
    sim = np.empty((nc,) + shape + (v.size,))
    adh = np.empty_like(sim)
    for c, k in ic.items():
        adh[k] = 0.0 if c == "wet" else mu_adh_dry
        sim[k] = mu_hys + adh[k]
    resid_a = mu_a - sim
    for c, k in ic.items():
        gof = _goodness(v, mask_a[k].astype(bool), mu_a[k], sim[k], w_a[k], nvarys[k], residual)
        ndata[k] = gof.pop("ndata")
        for key, val in gof.items():
            per[key][k] = val
        fatal = ((flag[k] & FATAL_FLAGS) != 0)[..., None]
        sim[k] = np.where(fatal, np.nan, sim[k])
        resid_a[k] = np.where(fatal, np.nan, resid_a[k])
        if c == "dry":
            adh[k] = np.where(fatal, np.nan, adh[k])

    out = _assemble(ds, case_template, cdims, conds, v, par, se, corr, per, ndata, nvarys, flag, success, message, lmp,
                    mask_a, sim, mu_hys, adh, resid_a, ac_a, R_a, n_a, p_a)
    out.attrs.update({
        "residual": residual, "joint": int(bool(joint)), "vc_bounds": list(vc_bounds),
        "modulus_ratio_source": R_src, "n_source": n_src, "propagate_b": int(bool(propagate_b)),
        "min_signal": float(min_signal), "b_fixed": int(b_da is not None),
        "method": "MODEL.md 8: b closed form + lmfit (wet); tau0 profile over log10 vc, bounded Brent, lmfit (dry)",
    })
    for key, val in basis.attrs.items():  # the model options of the simulation behind mu_hys and A_c/A0
        if key not in ("history", "fricxr_version") and not key.endswith("_parameters") and isinstance(val, (str, int, float)):
            out.attrs[f"simulate_{key}"] = val
    out = schema.add_provenance(out, "fit", parameters={
        "residual": residual, "velocity_range": velocity_range, "joint": joint, "vc_bounds": vc_bounds,
        "grid_per_decade": grid_per_decade, "min_signal": min_signal, "propagate_b": propagate_b,
        "simulate_kwargs": simulate_kwargs or {}})
    if band is not None:
        out = confidence_band(out, level=band)
    for fl, msg in issues:
        if errors == "raise" and fl & FATAL_FLAGS:
            raise FitError(msg)
    for fl, msg in issues:
        warnings.warn(msg, FitWarning, stacklevel=2)
    return out


def _fit_case(v, rows, wrows, mu1, ac, R, n, p, b_fixed, joint, opts):
    """Fit one case (wet then dry, or joint). Returns values, stderr, 3x3 correlation, {condition: (KernelFit, mask)}."""
    vr = opts["velocity_range"]
    common = dict(residual=opts["residual"], vc_bounds=opts["vc_bounds"], grid_per_decade=opts["grid_per_decade"],
                  min_signal=opts["min_signal"])
    if joint:
        j = fit_joint(v, rows["wet"], rows["dry"], mu1, ac, modulus_ratio=R, n=n, pressure=p, weights_wet=wrows["wet"],
                      weights_dry=wrows["dry"], velocity_range=_range_for(vr, "wet"),
                      velocity_range_dry=_range_for(vr, "dry"), **common)
        masks = (None, None) if j.mask is None else (j.mask[:v.size], j.mask[v.size:])
        return dict(j.values), dict(j.stderr), _corr(j.covariance), {"wet": (j, masks[0]), "dry": (j, masks[1])}
    fits = {}
    values, errs = {"b": np.nan if b_fixed is None else b_fixed}, {"b": np.nan}
    if b_fixed is None and "wet" in rows:
        fw = fit_b(v, rows["wet"], mu1, residual=opts["residual"], weights=wrows["wet"],
                   velocity_range=_range_for(vr, "wet"))
        values["b"], errs["b"] = fw.values["b"], fw.stderr["b"]
        fits["wet"] = (fw, fw.mask)
    c3 = np.full((3, 3), np.nan)
    if np.isfinite(errs["b"]):
        c3[0, 0] = errs["b"] ** 2
    if "dry" in rows:
        bse = errs["b"] if opts["propagate_b"] and np.isfinite(errs["b"]) else None
        fd = fit_adhesion(v, rows["dry"], mu1, ac, b=values["b"], modulus_ratio=R, n=n, pressure=p, weights=wrows["dry"],
                          velocity_range=_range_for(vr, "dry"), b_stderr=bse, **common)
        for key in ("tau0", "log10_vc", "vc"):
            values[key], errs[key] = fd.values[key], fd.stderr[key]
        fits["dry"] = (fd, fd.mask)
        c3[1:, 1:] = fd.covariance
    return values, errs, _corr(c3), fits


def _goodness(v, m, mu, sim, w, nvarys, residual):
    """chi-square, reduced chi-square, rmse, AIC, BIC and the velocity range over the used points (last axis)."""
    if residual == "log":
        r = np.log(np.where(m, mu, 1.0)) - np.log(np.where(m & (sim > 0), sim, 1.0))
    else:
        r = np.where(m, mu - sim, 0.0)
    r = r * np.where(m, w, 0.0)
    nd = m.sum(-1)
    chi = np.sum(r ** 2, axis=-1)
    dof = nd - nvarys
    with np.errstate(divide="ignore", invalid="ignore"):
        ll = nd * np.log(np.where(nd > 0, chi / np.maximum(nd, 1), np.nan))
    vv = np.broadcast_to(v, m.shape)
    return {
        "ndata": nd,
        "chisqr": np.where(nd > 0, chi, np.nan),
        "redchi": np.where(dof > 0, chi / np.maximum(dof, 1), np.nan),
        "rmse": np.where(nd > 0, np.sqrt(chi / np.maximum(nd, 1)), np.nan),
        "aic": ll + 2 * nvarys,
        "bic": ll + np.log(np.maximum(nd, 1)) * nvarys,
        "velocity_min": np.where(nd > 0, np.min(np.where(m, vv, np.inf), -1), np.nan),
        "velocity_max": np.where(nd > 0, np.max(np.where(m, vv, -np.inf), -1), np.nan),
    }


def _corr(cov):
    d = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        c = cov / np.outer(d, d)
    c[~np.isfinite(c)] = np.nan
    return c


def _assemble(ds, tmpl, cdims, conds, v, par, se, corr, per, ndata, nvarys, flag, success, message, lmp, mask_a, sim,
              mu_hys, adh, resid_a, ac_a, R_a, n_a, p_a):
    from .. import schema

    coords = {d: tmpl[d] for d in cdims if d in tmpl.coords}
    for name, c in ds.coords.items():  # label coords such as sample
        if name not in coords and set(c.dims) <= set(cdims) and c.dims:
            coords[name] = c
    coords["condition"] = ("condition", np.array(conds, dtype=object), ds["condition"].attrs)
    coords["velocity"] = ds["velocity"]
    coords["parameter"] = ("parameter", list(PARAMETERS))
    coords["parameter_2"] = ("parameter_2", list(PARAMETERS))
    C, V_ = ["condition"] + cdims, ["condition"] + cdims + ["velocity"]
    units = {"b": "1", "tau0": "Pa", "log10_vc": "1", "vc": "m/s"}
    long = {"b": "excitation-depth factor", "tau0": "interfacial shear strength at low velocity",
            "log10_vc": "log10 of the critical velocity in m/s", "vc": "critical velocity of adhesion"}
    data = {}
    for k in ("b", "tau0", "vc", "log10_vc"):
        data[k] = (cdims, par[k], {"units": units[k], "long_name": long[k]})
        data[f"{k}_stderr"] = (cdims, se[k], {"units": units[k], "long_name": f"standard error of {k}"})
    data["vc_stderr"][2]["comment"] = "delta method vc ln(10) se(log10_vc); build intervals for vc in log10 space"
    data["tau0_vc_correlation"] = (cdims, corr[..., 1, 2], {"units": "1", "long_name": "correlation of tau0 and log10 vc"})
    data["correlation"] = (cdims + ["parameter", "parameter_2"], corr,
                           {"units": "1", "long_name": "parameter correlation",
                            "comment": "NaN between parameters of separate fits (b from wet, tau0 and vc from dry)"})
    gof_long = {"chisqr": "chi-square of the fit", "redchi": "reduced chi-square", "rmse": "root-mean-square residual",
                "aic": "Akaike information criterion", "bic": "Bayesian information criterion",
                "velocity_min": "lowest velocity used in the fit", "velocity_max": "highest velocity used in the fit"}
    for k, val in per.items():
        data[k] = (C, val, {"units": "m/s" if k.startswith("velocity") else "1", "long_name": gof_long[k]})
    data["ndata"] = (C, ndata, {"units": "1", "long_name": "number of points used"})
    data["nvarys"] = (C, nvarys, {"units": "1", "long_name": "number of fitted parameters"})
    data["fit_flag"] = (C, flag, {"long_name": "fit quality flags", "flag_masks": np.array(list(FLAG_MEANINGS), np.int32),
                                  "flag_meanings": " ".join(FLAG_MEANINGS.values())})
    data["fit_success"] = (C, success, {"long_name": "lmfit success flag"})
    data["fit_message"] = (C, message.astype(str), {"long_name": "what went wrong and what to do ('' for a clean fit)"})
    data["lmfit_params"] = (C, lmp.astype(str), {"long_name": "lmfit Parameters.dumps() of the fit",
                                                 "comment": "restore with fricxr.friction.fitting.fit_parameters"})
    data["mu"] = ds["mu"].transpose(*[d for d in V_ if d in ds["mu"].dims])
    data["mu_simulated"] = (V_, sim, {})
    data["mu_hys"] = (cdims + ["velocity"], mu_hys, {})
    data["mu_adh"] = (V_, adh, {})
    data["residual"] = (V_, resid_a, {})
    data["contact_area_ratio"] = (cdims + ["velocity"], ac_a, {})
    data["fit_mask"] = (V_, mask_a, {"long_name": "1 where the point was used in the fit"})
    data["modulus_ratio"] = (cdims, R_a, {})
    data["n"] = (cdims, n_a, {})
    data["pressure"] = (cdims, p_a, {})
    out = xr.Dataset(data, coords=coords)
    out = schema.annotate(out)
    for k in ("mu_simulated", "mu_hys", "mu_adh", "residual", "contact_area_ratio", "modulus_ratio", "n", "pressure"):
        out[k] = schema.set_attrs(out[k], k)
    return out


def fit_parameters(fitted, condition="dry", **indexers):
    """lmfit ``Parameters`` of one case and condition of a :func:`fit` result (also after netCDF I/O).

    Example: ``fit_parameters(fitted, "dry", filler=40.0, substrate="granite")``.
    """
    import lmfit

    da = fitted["lmfit_params"].sel(condition=condition, **indexers)
    if da.ndim:
        raise FitError(f"fit_parameters: select one case; dims {da.dims} are left (give them as keywords).")
    text = str(da.values)
    if not text:
        raise FitError(f"fit_parameters: no lmfit result stored for condition={condition!r} {indexers}; "
                       f"fit_message: {str(fitted['fit_message'].sel(condition=condition, **indexers).values)!r}")
    return lmfit.Parameters().loads(text)


def fit_result(fitted, condition="dry", **indexers):
    """One case of a :func:`fit` result in the :func:`fricxr.fitresult.to_dataset` layout."""
    params = fit_parameters(fitted, condition, **indexers)
    sel = fitted.sel(condition=condition, **indexers)

    class _R:  # minimal MinimizerResult stand-in for fitresult.to_dataset
        pass

    r = _R()
    r.params = params
    r.success = bool(sel["fit_success"])
    r.message = str(sel["fit_message"].values)
    for k in ("chisqr", "redchi", "aic", "bic"):
        setattr(r, k, float(sel[k]))
    r.ndata, r.nvarys = int(sel["ndata"]), int(sel["nvarys"])
    r.method = "leastsq"
    from .. import fitresult

    out = fitresult.to_dataset(r, units={"tau0": "Pa", "vc": "m/s", "log10_vc": "1", "b": "1"})
    return out


def confidence_intervals(fitted, level=0.95):
    """Lower and upper confidence limits of b, tau0 and vc (Student t; vc in log10 space).

    Returns
    -------
    xarray.Dataset
        ``<name>_lower``, ``<name>_upper`` for b, tau0, vc over the case dims.
    """
    out = xr.Dataset()
    conds = [str(c) for c in fitted["condition"].values]

    def q(cond):
        if cond not in conds:
            return xr.DataArray(np.nan)
        dof = (fitted["ndata"] - fitted["nvarys"]).sel(condition=cond, drop=True)
        return xr.apply_ufunc(lambda d: stats.t.ppf(0.5 + level / 2, np.where(d > 0, d, np.nan)), dof)

    joint = bool(fitted.attrs.get("joint", 0))
    qb = q("dry") if joint else q("wet")
    qd = q("dry")
    for name, qq in (("b", qb), ("tau0", qd)):
        out[f"{name}_lower"] = fitted[name] - qq * fitted[f"{name}_stderr"]
        out[f"{name}_upper"] = fitted[name] + qq * fitted[f"{name}_stderr"]
        for s in ("lower", "upper"):
            out[f"{name}_{s}"].attrs = {"units": fitted[name].attrs.get("units", "1")}
    lv, lse = fitted["log10_vc"], fitted["log10_vc_stderr"]
    out["vc_lower"] = 10.0 ** (lv - qd * lse)
    out["vc_upper"] = 10.0 ** (lv + qd * lse)
    out["vc_lower"].attrs = out["vc_upper"].attrs = {"units": "m/s"}
    out.attrs["confidence_level"] = float(level)
    return out


def confidence_band(fitted, level=0.95, method="delta", samples=2000, seed=0):
    """Add ``mu_lower``/``mu_upper``: confidence band of mu(v) from the parameter covariance.

    Uses the stored ``mu_hys``/b (= mu1), ``contact_area_ratio``, standard
    errors and ``correlation`` of a :func:`fit` result (Eqs. 8, 15, 16);
    ``method`` is 'delta' (default) or 'sampling' (see :func:`friction_band`).
    """
    out = fitted.copy()
    lower = xr.full_like(out["mu_simulated"], np.nan)
    upper = xr.full_like(out["mu_simulated"], np.nan)
    cdims = [d for d in out["b"].dims]
    for cond in [str(c) for c in out["condition"].values]:
        sel = out.sel(condition=cond)
        b = sel["b"].transpose(*cdims).values
        tau0 = sel["tau0"].transpose(*cdims).values if cond == "dry" else np.zeros_like(b)
        lv = sel["log10_vc"].transpose(*cdims).values
        sd = np.stack([sel[f"{k}_stderr"].transpose(*cdims).values for k in PARAMETERS], -1)
        corr = sel["correlation"].transpose(*cdims, "parameter", "parameter_2").values
        corr = np.where(np.isfinite(corr), corr, 0.0)
        cov = corr * sd[..., :, None] * sd[..., None, :]
        mu1 = (sel["mu_hys"] / sel["b"]).transpose(*cdims, "velocity").values
        ac = sel["contact_area_ratio"].transpose(*cdims, "velocity").values
        R = sel["modulus_ratio"].transpose(*cdims).values
        nn = sel["n"].transpose(*cdims).values
        p = sel["pressure"].transpose(*cdims).values
        dof = (sel["ndata"] - sel["nvarys"]).transpose(*cdims).values
        lo = np.full(mu1.shape, np.nan)
        hi = np.full(mu1.shape, np.nan)
        for idx in np.ndindex(*b.shape):
            if not np.isfinite(b[idx]) or (cond == "dry" and not np.isfinite(tau0[idx])):
                continue
            lo[idx], hi[idx] = friction_band(out["velocity"].values, mu1[idx], ac[idx], b[idx], tau0[idx], lv[idx],
                                             cov[idx], modulus_ratio=R[idx], n=nn[idx], pressure=p[idx], level=level,
                                             dof=int(dof[idx]) if dof[idx] > 0 else None, method=method,
                                             samples=samples, seed=seed)
        k = [str(c) for c in out["condition"].values].index(cond)
        lower[{"condition": k}] = xr.DataArray(lo, dims=cdims + ["velocity"]).transpose(*[d for d in lower.dims if d != "condition"]).values
        upper[{"condition": k}] = xr.DataArray(hi, dims=cdims + ["velocity"]).transpose(*[d for d in upper.dims if d != "condition"]).values
    attrs = {"units": "1", "confidence_level": float(level),
             "method": ("delta method" if method == "delta" else f"{samples} parameter draws") + " from the parameter covariance"}
    out["mu_lower"] = lower.assign_attrs(long_name="lower confidence limit of the simulated friction", **attrs)
    out["mu_upper"] = upper.assign_attrs(long_name="upper confidence limit of the simulated friction", **attrs)
    return out


__all__ = [
    "FLAG_MEANINGS", "KernelFit", "adhesion_basis", "friction_model",
    "fit_b_closed_form", "fit_b", "profile_tau0", "fit_adhesion", "fit_joint", "friction_band",
    "quantile", "flag_names", "fit", "simulate_basis", "fit_parameters", "fit_result", "confidence_intervals",
    "confidence_band", "PARAMETERS",
]
