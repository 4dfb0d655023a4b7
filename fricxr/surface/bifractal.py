"""Bifractal roughness model: HDC C_z(λ) and velocity-frame spectrum S(ω).

Kernels (plain numpy, no units, SI) for THEORY.md §2.4-2.6 and the lmfit
fits of a measured HDC to the three-regime model (§2.5).
"""

from __future__ import annotations

import inspect

import numpy as np

from ..rules import numbers


def bifractal_hdc(lag, D1, D2, xi_perp, xi_par, lambda2):
    """Bifractal height-difference correlation, THEORY.md §2.5, Eqs. (3), (4).

    ``C_z = ξ⊥²`` for λ ≥ ξ∥; ``ξ⊥² (λ/ξ∥)^{2H1}`` for λ2 ≤ λ < ξ∥;
    ``ξ⊥² (λ2/ξ∥)^{2H1} (λ/λ2)^{2H2}`` for λ < λ2 (typo A1 corrected),
    with ``H_i = 3 - D_i`` (Eq. 1).  Continuous at λ2 and ξ∥.

    Parameters
    ----------
    lag : array_like
        Lateral lag λ [m], > 0.
    D1, D2 : float or array_like
        Fractal dimensions of the mesoscopic and microscopic ranges [1].
    xi_perp, xi_par, lambda2 : float or array_like
        Vertical cut-off ξ⊥, lateral cut-off ξ∥ and cross-over λ2 [m].

    Returns
    -------
    numpy.ndarray
        C_z(λ) [m^2], broadcast over all arguments.

    Examples
    --------
    >>> import numpy as np
    >>> c = bifractal_hdc(np.array([1e-3, 1.0]), 2.3, 2.6, 1e-4, 1e-3, 1e-5)
    >>> bool(np.isclose(c[0], 1e-8) and np.isclose(c[1], 1e-8))     # xi_perp^2 from xi_par on
    True
    """
    lag = numbers(lag, "lag", "bifractal_hdc")
    H1 = 3.0 - numbers(D1, "D1", "bifractal_hdc")
    H2 = 3.0 - numbers(D2, "D2", "bifractal_hdc")
    xi_perp = numbers(xi_perp, "xi_perp", "bifractal_hdc")
    xi_par = numbers(xi_par, "xi_par", "bifractal_hdc")
    lambda2 = numbers(lambda2, "lambda2", "bifractal_hdc")
    u = np.log(lag)
    log_meso = 2.0 * H1 * (u - np.log(xi_par))
    log_micro = 2.0 * H1 * (np.log(lambda2) - np.log(xi_par)) + 2.0 * H2 * (u - np.log(lambda2))
    log_rel = np.where(lag >= xi_par, 0.0, np.where(lag >= lambda2, log_meso, log_micro))
    return xi_perp**2 * np.exp(log_rel)


def monofractal_hdc(lag, D1, xi_perp, xi_par):
    """Monofractal HDC: ``ξ⊥² min(λ/ξ∥, 1)^{2(3-D1)}`` [m^2] (THEORY.md §2.5 with λ2 → 0).

    One scaling range; the dimension is named ``D1`` as in :func:`bifractal_hdc`
    (so both fits report the same names).

    Examples
    --------
    >>> import numpy as np
    >>> c = monofractal_hdc(np.array([1e-5, 1e-3]), 2.5, 1e-4, 1e-3)
    >>> (c / 1e-8).round(6).tolist()                                 # (1e-2)^(2(3-D1)) = 1e-2 below xi_par
    [0.01, 1.0]
    """
    lag = numbers(lag, "lag", "monofractal_hdc")
    H = 3.0 - numbers(D1, "D1", "monofractal_hdc")
    rel = np.minimum(lag / numbers(xi_par, "xi_par", "monofractal_hdc"), 1.0)
    return numbers(xi_perp, "xi_perp", "monofractal_hdc") ** 2 * rel ** (2.0 * H)


def spectrum_velocity_frame(omega, D1, D2, xi_perp, xi_par, lambda2, velocity):
    """Velocity-frame spectrum S(ω) of z/ξ∥, THEORY.md §2.6, Eqs. (5), (6).

    ``S0 = (3-D1) ξ⊥² / (2π v ξ∥)`` [s]; ``S = 0`` below ``ω_min = 2πv/ξ∥``,
    ``S0 (ω/ω_min)^{-β1}`` up to ``ω2 = 2πv/λ2`` and
    ``S0 (ω_min/ω2)^{β1} (ω/ω2)^{-β2}`` above (A2), ``β_i = 7 - 2 D_i``.

    Parameters
    ----------
    omega : array_like
        Angular frequency ω [rad/s].
    D1, D2, xi_perp, xi_par, lambda2 : float
        Descriptors (see :func:`bifractal_hdc`).
    velocity : float or array_like
        Sliding velocity v [m/s].

    Returns
    -------
    numpy.ndarray
        S(ω) [s] (per rad/s), broadcast over the arguments.

    Examples
    --------
    >>> import numpy as np
    >>> v, xi_par = 0.01, 1e-3
    >>> omega_min = 2 * np.pi * v / xi_par
    >>> s = spectrum_velocity_frame(np.array([0.5, 2.0]) * omega_min, 2.3, 2.6, 1e-4, xi_par, 1e-5, v)
    >>> float(s[0]), bool(s[1] > 0)                                  # nothing below omega_min
    (0.0, True)
    """
    omega = numbers(omega, "omega", "spectrum_velocity_frame")
    v = numbers(velocity, "velocity", "spectrum_velocity_frame")
    b1 = 7.0 - 2.0 * numbers(D1, "D1", "spectrum_velocity_frame")
    b2 = 7.0 - 2.0 * numbers(D2, "D2", "spectrum_velocity_frame")
    w_min = 2.0 * np.pi * v / numbers(xi_par, "xi_par", "spectrum_velocity_frame")
    w2 = 2.0 * np.pi * v / numbers(lambda2, "lambda2", "spectrum_velocity_frame")
    S0 = (3.0 - numbers(D1, "D1", "spectrum_velocity_frame")) * numbers(xi_perp, "xi_perp", "spectrum_velocity_frame") ** 2 / (
        2.0 * np.pi * v * numbers(xi_par, "xi_par", "spectrum_velocity_frame"))
    with np.errstate(divide="ignore", invalid="ignore"):
        s1 = S0 * (omega / w_min) ** (-b1)
        s2 = S0 * (w_min / w2) ** b1 * (omega / w2) ** (-b2)
    return np.where(omega < w_min, 0.0, np.where(omega <= w2, s1, s2))


# --------------------------------------------------------------------------
# fits (kernel level: plain arrays)
# --------------------------------------------------------------------------

def _select(lag, value, lag_min, lag_max):
    lag = numbers(lag, "lag", "_select")
    value = numbers(value, "value", "_select")
    ok = np.isfinite(value) & (value > 0) & np.isfinite(lag) & (lag > 0)
    if lag_min is not None:
        ok &= lag >= lag_min
    if lag_max is not None:
        ok &= lag <= lag_max
    return lag[ok], value[ok]


def _grid_start(u, y, nbreak):
    """Global start for the piecewise-linear log-log model by a grid over breakpoints.

    For fixed breakpoints ``u2 < uξ`` the model ``y = c + a1 min(u-uξ, 0) + a2 min(u-u2, 0)``
    is linear in (c, a1, a2); every pair of candidate breakpoints is solved by least squares
    (batched normal equations).  Returns (sse, u2, uξ, coef, H1, H2) or None.
    """
    cand = np.linspace(u[0], u[-1], 41)[1:-1]
    if nbreak == 1:
        a = np.full(cand.size, np.nan)
        b = cand
    else:
        i, j = np.triu_indices(cand.size, k=1)
        a, b = cand[i], cand[j]
    cols = [np.ones((a.size, u.size)), np.minimum(u[None, :] - b[:, None], 0.0)]
    if nbreak == 2:
        cols.append(np.minimum(u[None, :] - a[:, None], 0.0))
    X = np.stack(cols, axis=-1)                      # (P, n, p)
    XtX = np.einsum("pni,pnj->pij", X, X)
    Xty = np.einsum("pni,n->pi", X, y)
    ok = np.abs(np.linalg.det(XtX)) > 1e-12
    coef = np.zeros(Xty.shape)
    coef[ok] = np.linalg.solve(XtX[ok], Xty[ok][..., None])[..., 0]
    h1 = coef[:, 1] / 2
    h2 = (coef[:, 1] + coef[:, 2]) / 2 if nbreak == 2 else h1
    sse = np.sum((np.einsum("pni,pi->pn", X, coef) - y) ** 2, axis=1)
    good = ok & (h1 > 0) & (h1 < 1) & (h2 > 0) & (h2 < 1)
    if not np.any(good):
        return None
    k = np.flatnonzero(good)[np.argmin(sse[good])]
    return float(sse[k]), float(a[k]), float(b[k]), coef[k], float(h1[k]), float(h2[k])


def _fit_name(law) -> str:
    return f"fit_{law.__name__.removesuffix('_hdc')}"


def law_parameters(law) -> list[str]:
    """Parameter names of a roughness law ``law(lag, *params)``: its signature after ``lag``."""
    return list(inspect.signature(law).parameters)[1:]


def log_model(law):
    """``lmfit.Model`` of ``log10 law(lag, ...)`` with the parameter names of ``law``'s signature."""
    import lmfit

    names = law_parameters(law)

    def log10_law(lag, **params):
        return np.log10(law(lag, **params))

    log10_law.__name__ = f"log10_{law.__name__}"
    log10_law.__signature__ = inspect.signature(law)  # lmfit reads the names from here
    return lmfit.Model(log10_law, independent_vars=["lag"], param_names=names)


def _start_and_bounds(law, lag, value, bounds_xi_par=None):
    """Start values and bounds of every parameter of ``law`` from the breakpoint grid (THEORY.md §2.5)."""
    from ..errors import FitError

    names = law_parameters(law)
    nbreak = 2 if "lambda2" in names else 1
    start = _grid_start(np.log10(lag), np.log10(value), nbreak)
    if start is None:
        raise FitError(f"{_fit_name(law)}: no breakpoint {'pair ' if nbreak == 2 else ''}gives Hurst "
                       "exponents in (0, 1); the HDC does not follow this law (check the levelling and the "
                       "fit range, or try the other model).")
    _, a, b, coef, h1, h2 = start
    lo, hi = lag[0], lag[-1]
    table = {"D1": (3 - h1, 2.0, 3.0), "D2": (3 - h2, 2.0, 3.0), "D": (3 - h1, 2.0, 3.0),
             "xi_perp": (float(10 ** (coef[0] / 2)), 0.0, np.inf),
             "xi_par": (float(10**b), lo, bounds_xi_par or 2 * hi),
             "lambda2": (float(10**a), lo, 2 * hi)}
    return {k: table[k] for k in names}


def fit_law_arrays(law, lag, value, *, lag_min=None, lag_max=None, bounds_xi_par=None, min_points=None):
    """Least-squares fit of a roughness law to C_z(λ) in log space (THEORY.md §2.5 steps 1-5).

    Residuals ``log10 C_model − log10 C`` with equal weight per (log-spaced)
    lag, through :func:`log_model` (parameter names from ``law``'s
    signature); start from a grid over the breakpoints (two if ``law`` has a
    ``lambda2``, else one), then Levenberg-Marquardt with bounds 2 ≤ D ≤ 3
    and lag_min ≤ λ2, ξ∥ ≤ 2 lag_max.

    Returns
    -------
    lmfit.model.ModelResult
        With the extra attributes ``fit_lag`` (the lags used [m]) and
        ``init_values`` (the grid start of each parameter).
    """
    from ..errors import FitError

    names = law_parameters(law)
    need = min_points or (8 if len(names) > 3 else 5)
    lag, value = _select(lag, value, lag_min, lag_max)
    if lag.size < need:
        raise FitError(f"{_fit_name(law)}: only {lag.size} usable HDC points (need >= {need} positive, "
                       "finite values in the fit range); widen lag_min/lag_max or use more lags.")
    model = log_model(law)
    params = model.make_params()
    for k, (v, vmin, vmax) in _start_and_bounds(law, lag, value, bounds_xi_par).items():
        params[k].set(value=v, min=vmin, max=vmax)
    result = model.fit(np.log10(value), params, lag=lag, method="leastsq")
    result.fit_lag = lag
    return result


def fit_bifractal_arrays(lag, value, *, lag_min=None, lag_max=None, bounds_xi_par=None):
    """:func:`fit_law_arrays` of :func:`bifractal_hdc` (parameters D1, D2, xi_perp, xi_par, lambda2)."""
    return fit_law_arrays(bifractal_hdc, lag, value, lag_min=lag_min, lag_max=lag_max, bounds_xi_par=bounds_xi_par)


def fit_monofractal_arrays(lag, value, *, lag_min=None, lag_max=None):
    """:func:`fit_law_arrays` of :func:`monofractal_hdc` (parameters D1, xi_perp, xi_par)."""
    return fit_law_arrays(monofractal_hdc, lag, value, lag_min=lag_min, lag_max=lag_max)


__all__ = ["bifractal_hdc", "monofractal_hdc", "spectrum_velocity_frame", "fit_bifractal_arrays", "fit_monofractal_arrays",
           "fit_law_arrays", "log_model", "law_parameters"]
