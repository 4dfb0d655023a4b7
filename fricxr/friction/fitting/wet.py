"""b from wet friction (THEORY.md §8.2, Eqs. 9, 10): mu_wet = b mu1(v)."""

from __future__ import annotations

import numpy as np

from .flags import FLAG_NO_DATA, FLAG_TOO_FEW_POINTS
from .kernelfit import blank_if_fatal, check_bounds, empty, finish, minimize, prepare
from .model import residuals


def fit_b_closed_form(mu, mu1, weights=None, residual="log"):
    """Closed-form least-squares b and its standard error (THEORY.md §8.2).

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
    """Fit the excitation-depth factor b to wet friction (THEORY.md §8.2, Eqs. 9, 10).

    mu_wet = b mu1(v) (THEORY §10, A18). The closed form gives the start;
    lmfit refines it (identical for linear residuals) and gives the standard
    error from the residual variance.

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
    b_bounds : (float, float)
        Bounds of b in the refinement.

    Returns
    -------
    KernelFit
        ``values["b"]``, ``stderr["b"]``, goodness of fit, velocity range used.

    Examples
    --------
    >>> import numpy as np
    >>> v = np.logspace(-5, -1, 12)
    >>> mu1 = 0.05 * (v / 1e-3) ** 0.2                                 # mu_hys per unit b
    >>> out = fit_b(v, 6.5 * mu1, mu1)                                 # exact wet data with b = 6.5
    >>> round(out.values["b"], 6), out.stderr["b"] < 1e-9
    (6.5, True)
    """
    import lmfit

    v = np.asarray(velocity, dtype=float)
    mask, w = prepare(v, mu, mu1, weights=weights, velocity_range=velocity_range, residual=residual)
    ndata = int(mask.sum())
    need = max(min_points, 2)
    if ndata < need:
        return empty(["b"], FLAG_TOO_FEW_POINTS,
                     f"wet fit of b: {ndata} usable point(s) in the fit range, at least {need} needed; "
                     "widen the velocity range or add measurements.", mask, residual, ndata, v)
    y, x, wm = np.asarray(mu, float)[mask], np.asarray(mu1, float)[mask], w[mask]
    if not np.any(x > 0):
        return empty(["b"], FLAG_NO_DATA, "wet fit of b: mu_hys(b=1) is zero at every velocity; check the simulation.",
                     mask, residual, ndata, v)
    b0, _ = fit_b_closed_form(y, x, wm, residual)
    lo, hi = b_bounds
    params = lmfit.Parameters()
    params.add("b", value=float(np.clip(b0, lo + 1e-12, hi)) if np.isfinite(b0) and b0 > 0 else 1.0, min=lo, max=hi)
    result = minimize(lambda p: residuals(y, p["b"].value * x, wm, residual), params)
    out = check_bounds(finish(["b"], result, mask, v, residual), "b", lo, hi)
    return blank_if_fatal(out, ["b"])


__all__ = ["fit_b_closed_form", "fit_b"]
