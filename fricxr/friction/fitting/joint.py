"""b, tau0 and v_c fitted together on wet and dry friction (an option of THEORY.md §8)."""

from __future__ import annotations

import numpy as np

from .dry import VC_BOUNDS, check_vc_bounds, fit_adhesion
from .flags import FATAL_FLAGS
from .kernelfit import blank_if_fatal, check_bounds, empty, finish, minimize, poorly_determined, prepare
from .model import adhesion_basis, residuals
from .wet import fit_b


def fit_joint(velocity, mu_wet, mu_dry, mu1, ac, *, modulus_ratio, n, pressure, residual="log", weights_wet=None,
              weights_dry=None, velocity_range=None, velocity_range_dry="same", vc_bounds=VC_BOUNDS,
              grid_per_decade=20, min_signal=2.0, mu1_dry=None, ac_dry=None, pressure_dry=None):
    """Fit b, tau0 and v_c together to wet and dry friction (option of THEORY.md §8).

    Starts from the sequential estimates (:func:`fit_b` then
    :func:`fit_adhesion`) and refines all three with one lmfit call on the
    stacked wet and dry residuals; the covariance then includes the b-tau0-v_c
    correlations.

    ``velocity_range`` applies to the wet data and, unless
    ``velocity_range_dry`` is given, also to the dry data. ``mu1_dry``,
    ``ac_dry`` and ``pressure_dry`` give the dry basis when the dry data were
    measured at another pressure than the wet data (default: the wet ones).

    Returns
    -------
    KernelFit
        Parameters (b, tau0, log10_vc) and vc; ``mask`` is the concatenation
        of the wet and dry masks.
    """
    import lmfit

    names = ["b", "tau0", "log10_vc"]
    mu1_d = mu1 if mu1_dry is None else mu1_dry
    ac_d = ac if ac_dry is None else ac_dry
    p_d = pressure if pressure_dry is None else pressure_dry
    wet = fit_b(velocity, mu_wet, mu1, residual=residual, weights=weights_wet, velocity_range=velocity_range)
    if wet.flag & FATAL_FLAGS:
        return empty(names, wet.flag, "joint fit: " + wet.message, None, residual, wet.ndata, None)
    range_dry = velocity_range if isinstance(velocity_range_dry, str) and velocity_range_dry == "same" else velocity_range_dry
    dry = fit_adhesion(velocity, mu_dry, mu1_d, ac_d, b=wet.values["b"], modulus_ratio=modulus_ratio, n=n,
                       pressure=p_d, residual=residual, weights=weights_dry, velocity_range=range_dry,
                       vc_bounds=vc_bounds, grid_per_decade=grid_per_decade, min_signal=min_signal)
    if dry.flag & FATAL_FLAGS:
        out = empty(names, dry.flag, "joint fit: " + dry.message, None, residual, dry.ndata, None)
        out.values["b"], out.stderr["b"] = wet.values["b"], wet.stderr["b"]
        return out
    v = np.asarray(velocity, float)
    mw, md = wet.mask, dry.mask
    yw, xw = np.asarray(mu_wet, float)[mw], np.asarray(mu1, float)[mw]
    yd, xd, ad, vd = np.asarray(mu_dry, float)[md], np.asarray(mu1_d, float)[md], np.asarray(ac_d, float)[md], v[md]
    pd = np.broadcast_to(np.asarray(p_d, float), v.shape)[md]
    ww = prepare(v, mu_wet, weights=weights_wet)[1][mw]
    wd = prepare(v, mu_dry, weights=weights_dry)[1][md]
    llo, lhi = np.log10(check_vc_bounds(vc_bounds))

    def resid(p):
        b, tau0, lv = p["b"].value, p["tau0"].value, p["log10_vc"].value
        m_d = b * xd + tau0 * adhesion_basis(vd, ad, 10.0 ** lv, modulus_ratio, n, pd)
        return np.concatenate([residuals(yw, b * xw, ww, residual), residuals(yd, m_d, wd, residual)])

    params = lmfit.Parameters()
    params.add("b", value=wet.values["b"], min=0.0)
    params.add("tau0", value=dry.values["tau0"], min=0.0)
    params.add("log10_vc", value=dry.values["log10_vc"], min=llo, max=lhi)
    out = finish(names, minimize(resid, params), np.concatenate([mw, md]), np.concatenate([v, v]), residual)
    check_bounds(out, "log10_vc", llo, lhi, rel=1e-4)
    if not out.flag & FATAL_FLAGS:
        poorly_determined(out, names)
    return blank_if_fatal(out, names)


__all__ = ["fit_joint"]
