"""Small least-squares fits with results shaped like lmfit's, for the shift laws (WLF, Arrhenius).

A WLF or Arrhenius fit has two or three parameters: lmfit (which imports
scipy.stats and costs about a second at start-up) is not needed to fit them.
:func:`fit` solves the weighted problem with :func:`scipy.optimize.least_squares`
(bounded trust region, or the closed-form linear solution) and returns a
:class:`Result` with the attributes :func:`fricxr.fitresult.to_dataset` reads
from an ``lmfit.MinimizerResult`` (``params`` with ``value``, ``stderr``,
``correl``, bounds, ``vary``; ``chisqr``, ``redchi``, ``aic``, ``bic``,
``ndata``, ``nvarys``, ``success``, ``message``, ``method``), so the stored
fit results, their netCDF round trip and :func:`fricxr.fitresult.parameters`
are the same as with lmfit.  Standard errors come from the covariance
``redchi · (JᵀJ)⁻¹`` at the optimum, as lmfit scales them.
"""

from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass
class Param:
    """One parameter: the fields of ``lmfit.Parameter`` that fits and archives read."""

    name: str
    value: float
    vary: bool = True
    min: float = -np.inf
    max: float = np.inf
    stderr: float | None = None
    correl: dict | None = None
    expr: str | None = None
    brute_step: float | None = None
    init_value: float | None = None


@dataclasses.dataclass
class Result:
    """The fields of ``lmfit.MinimizerResult`` used by :func:`fricxr.fitresult.to_dataset`."""

    params: dict
    success: bool
    message: str
    chisqr: float
    redchi: float
    aic: float
    bic: float
    ndata: int
    nvarys: int
    method: str


def parameters(*specs) -> dict:
    """``{name: Param}`` from ``(name, value, vary, min, max)`` tuples (lmfit's ``Parameters.add`` order)."""
    out = {}
    for name, value, vary, lo, hi in specs:
        out[name] = Param(name, float(value), bool(vary), float(lo), float(hi), init_value=float(value))
    return out


def fit(model, params: dict, y, weights, jacobian=None, linear=False) -> Result:
    """Minimise Σ (w·(model(**values) − y))² over the varied parameters.

    Parameters
    ----------
    model : callable
        ``model(**values)`` → array like ``y`` (every parameter by name).
    params : dict
        :func:`parameters` output; fixed ones keep their value.
    y, weights : array
        Data and weights (1/σ).
    jacobian : callable, optional
        ``jacobian(**values)`` → {name: d model / d name} (default: finite differences).
    linear : bool
        The model is linear in the varied parameters: solved in closed form (bounds must be infinite).
    """
    from scipy import optimize

    names = [n for n, p in params.items() if p.vary]
    y, w = np.asarray(y, float), np.asarray(weights, float)

    def values(x):
        return {n: (x[names.index(n)] if n in names else p.value) for n, p in params.items()}

    def resid(x):
        return w * (model(**values(x)) - y)

    def jac(x):
        d = jacobian(**values(x))
        return np.column_stack([w * np.broadcast_to(d[n], y.shape) for n in names])

    x0 = np.array([params[n].value for n in names], float)
    lo = np.array([params[n].min for n in names], float)
    hi = np.array([params[n].max for n in names], float)
    if linear:
        a = jac(x0)
        x = np.linalg.lstsq(a, -resid(np.zeros_like(x0)), rcond=None)[0]
        ok, message, method = True, "closed-form linear least squares", "linear least squares"
    else:
        sol = optimize.least_squares(resid, np.clip(x0, lo, hi), jac=jac if jacobian else "2-point",
                                     bounds=(lo, hi), method="trf", x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12)
        x, ok, message, method = sol.x, bool(sol.success), str(sol.message), "least_squares (trf)"
    r = resid(x)
    ndata, nvarys = int(y.size), len(names)
    chisqr = float(r @ r)
    redchi = chisqr / max(ndata - nvarys, 1)
    out = {n: dataclasses.replace(p) for n, p in params.items()}
    for n, v in zip(names, x):
        out[n].value = float(v)
    _errors(out, names, jac(x) if jacobian or linear else _numeric_jac(resid, x), redchi, ndata > nvarys)
    neg2ll = ndata * np.log(max(chisqr, 1e-250) / ndata)
    return Result(out, ok, message, chisqr, redchi, float(neg2ll + 2 * nvarys), float(neg2ll + np.log(ndata) * nvarys),
                  ndata, nvarys, method)


def _numeric_jac(resid, x):
    h = 1e-7 * np.maximum(np.abs(x), 1e-3)
    return np.column_stack([(resid(x + h[k] * e) - resid(x - h[k] * e)) / (2 * h[k]) for k, e in enumerate(np.eye(x.size))])


def _errors(params, names, jac, redchi, dof):
    """stderr and correlations from redchi (JᵀJ)⁻¹; None where the fit is singular (as lmfit leaves them)."""
    if not dof or not names:
        return
    jtj = jac.T @ jac
    if not np.all(np.isfinite(jtj)) or np.linalg.cond(jtj) > 1e15:
        return
    inv = np.linalg.inv(jtj)
    cov = inv * redchi
    sd = np.sqrt(np.diag(cov))
    if not np.all(np.isfinite(sd)):
        return
    # correlations from (JᵀJ)⁻¹ itself: defined also for an exact fit (redchi = 0, stderr 0)
    unit = np.sqrt(np.diag(inv))
    for i, a in enumerate(names):
        params[a].stderr = float(sd[i])
        params[a].correl = {b: float(inv[i, j] / (unit[i] * unit[j])) for j, b in enumerate(names) if j != i}
