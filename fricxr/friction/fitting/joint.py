"""b, tau0 and v_c fitted together on wet and dry friction (an option of THEORY.md §8)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .dry import check_vc_bounds, fit_adhesion
from .flags import FATAL_FLAGS
from .kernelfit import blank_if_fatal, check_bounds, empty, finish, minimize, poorly_determined, prepare
from .model import adhesion_basis, residuals
from .settings import CaseOptions, DryBasis
from .wet import fit_b


def fit_joint(velocity, mu_wet, mu_dry, basis: DryBasis, basis_dry: DryBasis = None, *, weights_wet=None,
              weights_dry=None, options: CaseOptions = None):
    """Fit b, tau0 and v_c together to wet and dry friction (option of THEORY.md §8).

    Starts from the sequential estimates (:func:`fit_b` then
    :func:`fit_adhesion`) and refines all three with one lmfit call on the
    stacked wet and dry residuals; the covariance then includes the b-tau0-v_c
    correlations.

    Parameters
    ----------
    velocity, mu_wet, mu_dry : ndarray, shape (N,)
        Velocity [m/s] and the measured wet and dry friction on it.
    basis : DryBasis
        mu_Hys(b = 1), A_c/A0, pressure and the DMA constants of the wet data (and of the dry data
        unless ``basis_dry`` is given, e.g. when they were measured at another pressure).
    weights_wet, weights_dry : ndarray, optional
        Multiply each residual.
    options : CaseOptions, optional
        The fit settings, taken as given (``velocity_range`` may give the wet and dry ranges apart,
        ``{'wet': ..., 'dry': ...}``).

    Returns
    -------
    KernelFit
        Parameters (b, tau0, log10_vc) and vc; ``mask`` is the concatenation
        of the wet and dry masks.
    """
    import lmfit

    opts = CaseOptions(method="joint") if options is None else options
    residual = opts.residual
    names = ["b", "tau0", "log10_vc"]
    basis_dry = basis if basis_dry is None else basis_dry
    mu1, modulus_ratio, n = basis.mu1, basis_dry.modulus_ratio, basis_dry.n
    mu1_d, ac_d, p_d = basis_dry.mu1, basis_dry.ac, basis_dry.pressure
    wet = fit_b(velocity, mu_wet, mu1, residual=residual, weights=weights_wet, velocity_range=opts.range_for("wet"))
    if wet.flag & FATAL_FLAGS:
        return empty(names, wet.flag, "joint fit: " + wet.message, None, residual, wet.ndata, None)
    dry = fit_adhesion(velocity, mu_dry, basis_dry, b=wet.values["b"], weights=weights_dry,
                       options=dataclasses.replace(opts, min_points=None))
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
    llo, lhi = np.log10(check_vc_bounds(opts.vc_bounds))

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
