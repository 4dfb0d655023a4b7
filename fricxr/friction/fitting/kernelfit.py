"""The result of one fitting kernel and the bookkeeping shared by the kernels.

:class:`KernelFit` holds what the labelled layer needs from one case and one
stage (values, standard errors, covariance, flag, message, the points used)
and keeps the lmfit ``MinimizerResult`` itself for everything else: the
goodness-of-fit statistics are read from it, not copied.
"""

from __future__ import annotations

import dataclasses
import numpy as np

from ...errors import FitError
from .flags import FATAL_FLAGS, FLAG_AT_BOUND, FLAG_NO_STDERR, FLAG_NOT_CONVERGED, FLAG_NOT_MOVED, \
    FLAG_POORLY_DETERMINED
from .model import LN10, RESIDUALS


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
    ndata, nvarys : int
        Points used and parameters fitted.
    velocity_min, velocity_max : float
        Velocity range of the points used [m/s].
    result : lmfit.minimizer.MinimizerResult or None
        The lmfit result of the final refinement (``chisqr`` and ``success`` are
        read from it; the labelled layer computes the goodness of fit per condition).
    profile : BProfile or None
        The profile of b of a dry-only fit.
    """

    names: list
    values: dict
    stderr: dict
    covariance: np.ndarray
    flag: int = 0
    message: str = ""
    mask: np.ndarray | None = None
    ndata: int = 0
    nvarys: int = 0
    velocity_min: float = np.nan
    velocity_max: float = np.nan
    residual: str = "log"
    result: object = None
    profile: object = None

    def _stat(self, name):
        return float(getattr(self.result, name)) if self.result is not None else np.nan

    chisqr = property(lambda self: self._stat("chisqr"))
    success = property(lambda self: bool(self.result is not None and self.result.success))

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

    def note(self, flag: int, text: str) -> None:
        """Set ``flag`` and append ``text`` to the message."""
        self.flag |= int(flag)
        self.message = f"{self.message} {text}" if self.message else text

    def params_json(self) -> str:
        """The lmfit Parameters as plain JSON (:func:`fricxr.fitresult.parameters_to_json`); '' without lmfit."""
        from ...fitresult import parameters_to_json

        return "" if self.result is None else parameters_to_json(self.result.params)


# ---------------------------------------------------------------------------
# shared steps of the kernels
# ---------------------------------------------------------------------------

def prepare(velocity, mu, *arrays, weights=None, velocity_range=None, residual="log"):
    """Mask of usable points (finite, inside the fit range, positive where logs are taken) and the weights."""
    if residual not in RESIDUALS:
        raise FitError(f"residual={residual!r}: use 'log' or 'linear'.")
    v = np.asarray(velocity, dtype=float)
    y = np.asarray(mu, dtype=float)
    if v.shape != y.shape:
        raise FitError(f"velocity {v.shape} and mu {y.shape} have different shapes; give one value of mu per velocity.")
    w = np.ones_like(y) if weights is None else np.broadcast_to(np.asarray(weights, dtype=float), y.shape)
    if np.any(w < 0) or np.any(np.isinf(w)):
        raise FitError("weights: negative or infinite weights; give finite weights >= 0 (0 drops a point, "
                       "1/sigma weights each residual).")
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


def velocity_span(v, mask):
    if v is None or mask is None or not mask.any():
        return np.nan, np.nan
    return float(np.min(v[mask])), float(np.max(v[mask]))


def empty(names, flag, message, mask=None, residual="log", ndata=0, v=None):
    """A KernelFit with NaN values (an undeterminable fit)."""
    nan = {k: np.nan for k in names}
    if "log10_vc" in names:
        nan["vc"] = np.nan
    vmin, vmax = velocity_span(v, mask)
    return KernelFit(names=list(names), values=dict(nan), stderr=dict(nan),
                     covariance=np.full((len(names), len(names)), np.nan), flag=flag, message=message,
                     mask=mask, ndata=ndata, nvarys=len(names), residual=residual,
                     velocity_min=vmin, velocity_max=vmax)


def minimize(residual_fn, params):
    """One Levenberg-Marquardt lmfit run."""
    import lmfit

    return lmfit.Minimizer(residual_fn, params, nan_policy="raise").minimize(method="leastsq")


def finish(names, result, mask, v, residual):
    """A KernelFit from an lmfit MinimizerResult (values, covariance, convergence and stderr flags)."""
    p = result.params
    values = {k: float(p[k].value) for k in names}
    stderr = {k: (np.nan if p[k].stderr is None else float(p[k].stderr)) for k in names}
    cov = np.full((len(names), len(names)), np.nan)
    if getattr(result, "covar", None) is not None:
        order = list(result.var_names)
        idx = [order.index(k) if k in order else -1 for k in names]
        for i, a in enumerate(idx):
            for j, b in enumerate(idx):
                if a >= 0 and b >= 0:
                    cov[i, j] = result.covar[a, b]
    vmin, vmax = velocity_span(v, mask)
    out = KernelFit(names=list(names), values=values, stderr=stderr, covariance=cov, mask=mask,
                    ndata=int(result.ndata), nvarys=int(result.nvarys), velocity_min=vmin, velocity_max=vmax,
                    residual=residual, result=result)
    if "log10_vc" in names:
        out.values["vc"] = 10.0 ** values["log10_vc"]
        out.stderr["vc"] = out.values["vc"] * LN10 * stderr["log10_vc"]
        # vc = 10**log10_vc as a derived parameter (added after the fit: no expression evaluated per iteration)
        p.add("vc", value=out.values["vc"], vary=False)
        p["vc"].stderr = out.stderr["vc"] if np.isfinite(out.stderr["vc"]) else None
    if not result.success:
        out.note(FLAG_NOT_CONVERGED, f"lmfit did not converge ({result.message}); check the start values and the fit range.")
    if not np.all(np.isfinite([stderr[k] for k in names])):
        out.note(FLAG_NO_STDERR, "the covariance could not be estimated (singular Jacobian); the parameters are not "
                 "separately determined by these data.")
        if not any(_moved(p[k]) for k in names):
            out.note(FLAG_NOT_MOVED, "the optimiser did not move from its start values: the data do not constrain "
                     f"{', '.join(names)}; check the data and the fit range.")
    return out


def _moved(param) -> bool:
    start = getattr(param, "init_value", None)
    return start is None or abs(param.value - start) > 1e-10 * max(abs(start), 1.0)


def check_bounds(fit, name, lo, hi, rel=1e-6):
    """Flag a parameter that ended at one of its bounds."""
    value = fit.values.get(name, np.nan)
    if not np.isfinite(value):
        return fit
    span = max(abs(hi - lo), 1.0) if np.isfinite(hi - lo) else max(abs(value), 1.0)
    if (np.isfinite(lo) and value - lo <= rel * span) or (np.isfinite(hi) and hi - value <= rel * span):
        fit.note(FLAG_AT_BOUND, f"{name} = {value:.4g} ended at its bound [{lo:.4g}, {hi:.4g}]; the data do not "
                 "determine it; widen the bounds or the velocity range.")
    return fit


def poorly_determined(fit, names, limit=1.0):
    """Flag parameters whose standard error exceeds ``limit`` times the value (one decade for log10_vc)."""
    for k in names:
        val, se = fit.values.get(k, np.nan), fit.stderr.get(k, np.nan)
        scale = 1.0 if k == "log10_vc" else abs(val)
        if np.isfinite(val) and np.isfinite(se) and se > limit * scale:
            what = f"{k} = {val:.4g} +/- {se:.2g}" + (" decades" if k == "log10_vc" else "")
            fit.note(FLAG_POORLY_DETERMINED, f"{what}: poorly determined (standard error above {limit:g}"
                     + (" decade" if k == "log10_vc" else " times the value") + ").")
    return fit


def blank(fit, names):
    """Set the values, errors and covariance of ``names`` to NaN."""
    for k in names:
        fit.values[k] = np.nan
        fit.stderr[k] = np.nan
    if "log10_vc" in names:
        fit.values["vc"] = fit.stderr["vc"] = np.nan
    fit.covariance = np.full_like(fit.covariance, np.nan)
    return fit


def blank_if_fatal(fit, names):
    if fit.flag & FATAL_FLAGS:
        blank(fit, names)
    return fit


__all__ = ["KernelFit"]
