"""One case of the labelled fit: its points in, one small Dataset out (THEORY.md §8).

A case is one combination of the case dims (filler, substrate,
temperature, ...).  Inside it every condition ('wet', 'dry') may hold
several series over ``velocity`` (one per measured pressure); the series of
one condition are fitted together, as one set of points.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .bands import PARAMETERS
from .dry import fit_adhesion
from .flags import FATAL_FLAGS, FLAG_B_BELOW_ONE, FLAG_NONPOSITIVE_DATA
from .joint import fit_joint
from .kernelfit import KernelFit
from .model import adhesion_basis, residuals
from .profile import fit_dry
from .settings import CaseOptions, DryBasis
from .wet import fit_b

#: how b is determined, by the conditions present and the options
METHODS = {
    "fixed": "b given; tau0, v_c from dry (THEORY.md §8.3)",
    "sequential": "b from wet (closed form + lmfit, THEORY.md §8.2), then tau0, v_c from dry (tau0 profile over log10 vc, "
                  "bounded Brent, lmfit, THEORY.md §8.3)",
    "joint": "b, tau0, v_c together on wet and dry (lmfit from the sequential estimates, THEORY.md §8)",
    "dry profile": "b, tau0, v_c from dry alone: profile of b (tau0, v_c solved inside), then lmfit on all three "
                   "(THEORY.md §8)",
    "wet": "b from wet (closed form + lmfit, THEORY.md §8.2)",
}


@dataclasses.dataclass
class Case:
    """The points of one case: arrays of shape (condition, series, velocity)."""

    label: str
    conditions: list
    velocity: np.ndarray
    mu: np.ndarray
    weights: np.ndarray
    mu1: np.ndarray
    ac: np.ndarray
    pressure: np.ndarray
    modulus_ratio: float
    n: float
    b: float | None = None

    def points(self, cond):
        """(velocity, mu, weights, mu1, ac, pressure) of one condition, flattened over its series."""
        k = self.conditions.index(cond)
        v = np.broadcast_to(self.velocity, self.mu[k].shape).ravel()
        return (v,) + tuple(np.asarray(a[k], dtype=float).ravel()
                            for a in (self.mu, self.weights, self.mu1, self.ac, self.pressure))


def fit_case(case: Case, opts: CaseOptions):
    """Fit one case.

    Returns
    -------
    (dict, list)
        The case's result in Dataset layout, ``{name: (dims, values)}`` over
        (condition, series, velocity), parameter and b_grid dims (stacked
        into one Dataset by :func:`fricxr.friction.fitting.labelled.stack_cases`),
        and the (flag, message) issues to warn about.
    """
    fits = _fit_stages(case, opts)
    _flag_b_below_one(fits, opts)
    params, cov = _parameters(fits)
    if opts.method == "fixed":
        params[0]["b"] = case.b
    return _to_dataset(case, opts, fits, params, cov)


def _fit_stages(case, opts):
    """{condition: KernelFit} (the joint fit appears under both conditions)."""
    R, n = case.modulus_ratio, case.n
    has = set(case.conditions)
    fits = {}
    if opts.method == "joint":
        v, yw, ww, xw, aw, pw = case.points("wet")      # both conditions share the case's velocity grid
        _, yd, wd, xd, ad, pd = case.points("dry")
        j = fit_joint(v, yw, yd, DryBasis(xw, aw, pw, R, n), DryBasis(xd, ad, pd, R, n), weights_wet=ww,
                      weights_dry=wd, options=opts)
        fits["wet"] = fits["dry"] = j
        return fits
    if opts.method == "dry profile":
        v, y, w, x, a, p = case.points("dry")
        fd, _ = fit_dry(v, y, DryBasis(x, a, p, R, n), weights=w, options=opts)
        fits["dry"] = fd
        return fits
    b, b_se = (case.b, np.nan) if opts.method == "fixed" else (np.nan, np.nan)
    if opts.method != "fixed" and "wet" in has:
        v, y, w, x, _, _ = case.points("wet")
        fw = fit_b(v, y, x, residual=opts.residual, weights=w, velocity_range=opts.range_for("wet"))
        b, b_se = fw.values["b"], fw.stderr["b"]
        fits["wet"] = fw
    if "dry" in has:
        v, y, w, x, a, p = case.points("dry")
        bse = b_se if opts.propagate_b and np.isfinite(b_se) else None
        fits["dry"] = fit_adhesion(v, y, DryBasis(x, a, p, R, n), b=b, weights=w, b_stderr=bse, options=opts)
    return fits


def _b_stage(fits, opts):
    return "dry" if opts.method in ("joint", "dry profile") else ("wet" if "wet" in fits else None)


def _flag_b_below_one(fits, opts):
    stage = _b_stage(fits, opts)
    if stage is None:
        return
    b = fits[stage].values.get("b", np.nan)
    if np.isfinite(b) and b < 1:
        fits[stage].note(FLAG_B_BELOW_ONE, f"b = {b:.3g} < 1: an excitation depth below the penetration depth has no "
                         "meaning in the DIK model (THEORY.md §8); check the hysteresis basis (material, surface, "
                         "pressure, temperature) or give b=....")


def _parameters(fits):
    """Values and standard errors of b, tau0, log10_vc, vc, and the 3 x 3 covariance."""
    val = {k: np.nan for k in ("b", "tau0", "log10_vc", "vc")}
    err = dict(val)
    cov = np.full((3, 3), np.nan)
    for fit_ in {id(f): f for f in fits.values()}.values():
        for k in fit_.values:
            val[k], err[k] = fit_.values[k], fit_.stderr[k]
        idx = [PARAMETERS.index(k) for k in fit_.names]
        cov[np.ix_(idx, idx)] = fit_.covariance
    return (val, err), cov


def _corr(cov):
    d = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        c = cov / np.outer(d, d)
    c[~np.isfinite(c)] = np.nan
    return c


def _goodness(mask, r, nvarys, v):
    """chi-square, reduced chi-square, rmse, AIC, BIC and the velocity range over the used points."""
    nd = int(mask.sum())
    chi = float(np.sum(np.where(mask, r, 0.0) ** 2))
    dof = nd - nvarys
    ll = nd * np.log(chi / nd) if nd > 0 and chi > 0 else (-np.inf if nd > 0 else np.nan)
    vv = np.broadcast_to(v, mask.shape)
    return {"ndata": nd, "chisqr": chi if nd else np.nan, "redchi": chi / dof if dof > 0 else np.nan,
            "rmse": np.sqrt(chi / nd) if nd else np.nan, "aic": ll + 2 * nvarys, "bic": ll + np.log(max(nd, 1)) * nvarys,
            "velocity_min": float(vv[mask].min()) if nd else np.nan,
            "velocity_max": float(vv[mask].max()) if nd else np.nan}


def _to_dataset(case, opts, fits, params, cov):
    (val, err), C = params, len(case.conditions)
    shape = case.mu.shape[1:]
    v = case.velocity
    b, tau0, vc = val["b"], val["tau0"], val["vc"]
    mu_hys = b * case.mu1
    beta = adhesion_basis(v, case.ac, vc if np.isfinite(vc) else 1.0, case.modulus_ratio, case.n, case.pressure)
    is_dry = np.array([c == "dry" for c in case.conditions])[:, None, None]
    mu_adh = np.where(is_dry, tau0 * beta, 0.0)
    sim = mu_hys + mu_adh
    per = {k: np.full(C, np.nan) for k in ("chisqr", "redchi", "rmse", "aic", "bic", "velocity_min", "velocity_max")}
    ints = {k: np.zeros(C, dtype=np.int64) for k in ("ndata", "nvarys", "fit_flag", "fit_success")}
    text = {k: np.full(C, "", dtype=object) for k in ("fit_message", "lmfit_params")}
    mask = np.zeros(case.mu.shape, dtype=np.int8)
    issues = []
    for k, cond in enumerate(case.conditions):
        kf = fits.get(cond)
        if kf is None:
            if opts.method == "fixed" and cond == "wet":
                text["fit_message"][k] = "b fixed by the argument b=...; the wet data were not fitted."
            continue
        m = _condition_mask(kf, cond, fits, shape, case.mu.shape[-1])
        mask[k] = m
        _flag_nonpositive(kf, case.mu[k], m, opts)
        ints["fit_flag"][k], ints["fit_success"][k], ints["nvarys"][k] = kf.flag, int(kf.success), kf.nvarys
        text["fit_message"][k], text["lmfit_params"][k] = kf.message, kf.params_json()
        if kf.flag & FATAL_FLAGS:
            sim[k] = mu_adh[k] = np.nan
        r = _residual(case.mu[k], sim[k], case.weights[k], m.astype(bool), opts.residual)
        gof = _goodness(m.astype(bool), r, kf.nvarys, v)
        ints["ndata"][k] = gof.pop("ndata")
        for key, x in gof.items():
            per[key][k] = x
        if kf.flag:
            issues.append((kf.flag, f"fit [{case.label}] {cond}: {kf.message}"))
    curve = ("condition", "series", "velocity")
    data = {k: ((), val[k]) for k in val}
    data.update({f"{k}_stderr": ((), err[k]) for k in err})
    data["correlation"] = (("parameter", "parameter_2"), _corr(cov))
    data.update({k: (("condition",), a) for k, a in {**per, **ints, **text}.items()})
    data.update({"mu_simulated": (curve, sim), "mu_hys": (curve, mu_hys), "mu_adh": (curve, mu_adh),
                 "residual": (curve, case.mu - sim), "fit_mask": (curve, mask),
                 "contact_area_ratio": (curve, np.asarray(case.ac, float)),
                 "pressure_value": (curve[:2], case.pressure[..., 0]),
                 "modulus_ratio": ((), case.modulus_ratio), "n": ((), case.n)})
    data["fit_flag"] = (("condition",), ints["fit_flag"].astype(np.int32))
    prof = fits["dry"].profile if "dry" in fits else None
    if opts.method == "dry profile":
        from .profile import b_grid

        grid = b_grid(opts.b_range)
        data["b_profile_chisqr"] = (("b_grid",), prof.chisqr if prof is not None else np.full(grid.size, np.nan))
        data["b_profile_lower"] = ((), prof.lower if prof is not None else np.nan)
        data["b_profile_upper"] = ((), prof.upper if prof is not None else np.nan)
    return data, issues


def _condition_mask(kf: KernelFit, cond, fits, shape, nv):
    if kf.mask is None:
        return np.zeros(shape, dtype=np.int8)
    m = kf.mask
    if fits.get("wet") is fits.get("dry") and m.size == 2 * int(np.prod(shape)):  # joint: wet points then dry points
        half = m.size // 2
        m = m[:half] if cond == "wet" else m[half:]
    return m.reshape(shape).astype(np.int8)


def _flag_nonpositive(kf, mu, m, opts):
    bad = int(np.sum(np.isfinite(mu) & (mu <= 0)))
    if bad and opts.residual == "log" and not kf.flag & FLAG_NONPOSITIVE_DATA:
        kf.note(FLAG_NONPOSITIVE_DATA, f"{bad} point(s) with mu <= 0 were left out (log residuals); check the data's "
                "sign and zero offset or use residual='linear'.")


def _residual(mu, sim, w, m, residual):
    """Weighted residuals of the used points (0 elsewhere)."""
    return residuals(np.where(m, mu, 1.0), np.where(m, sim, 1.0), np.where(m, w, 0.0), residual)
