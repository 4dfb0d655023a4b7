"""Identification of b, tau0 and v_c from measured friction (THEORY.md §8, parameter identification).

Layout
    ``model``       the model pieces the fits use (Eqs. 8, 15, 16) and the Jacobian
    ``kernelfit``   :class:`KernelFit` and the steps shared by the kernels
    ``wet``         b from wet friction (closed form + lmfit, §8.2)
    ``dry``         tau0, v_c from dry friction with b fixed (tau0 profile, lmfit, §8.3)
    ``joint``       b, tau0, v_c on wet and dry together
    ``profile``     b, tau0, v_c from dry friction alone by profiling b
    ``bands``       confidence intervals and bands
    ``flags``       the ``fit_flag`` bit table
    ``options``     :class:`FitOptions` (how to fit; the model options of the basis inside)
    ``inputs``      measurement, parameters, DMA constants and simulation basis of the labelled fit
    ``cases``       one case of the labelled fit -> one small Dataset
    ``labelled``    :func:`fit` (cases stacked with concat/unstack)
    ``params``      lmfit Parameters and fitresult Datasets of a stored fit (no unpickling)
    ``mastercurve`` :func:`friction_master_curve` (mu(T, v) shifted with the DMA's a_T)

Kernels (plain numpy arrays, one case at a time) take ``mu1(v)``, the
hysteresis friction computed with b = 1 (exact because mu_Hys is linear in
b, THEORY §10, A18), and the contact-area ratio ``ac(v)``; no contact
mechanics is solved during a fit.  Every final estimate comes from an lmfit
``Minimizer`` started at a closed form or a profile optimum; v_c is fitted
as ``log10_vc`` (its uncertainty is multiplicative) and ``vc_stderr`` is the
delta-method value.
"""

from .bands import PARAMETERS, confidence_band, confidence_intervals, friction_band, quantile
from .cases import METHODS
from .dry import VC_BOUNDS, fit_adhesion, profile_tau0
from .flags import (FATAL_FLAGS, FIT_FLAGS, FLAG_AT_BOUND, FLAG_B_BELOW_ONE, FLAG_B_NOT_IDENTIFIABLE, FLAG_MEANINGS,
                    FLAG_NO_ADHESION_SIGNAL, FLAG_NO_DATA, FLAG_NO_STDERR, FLAG_NONPOSITIVE_DATA, FLAG_NOT_CONVERGED,
                    FLAG_NOT_MOVED, FLAG_OK, FLAG_POORLY_DETERMINED, FLAG_TOO_FEW_POINTS, flag_names)
from .inputs import CONDITIONS, simulate_basis
from .joint import fit_joint
from .kernelfit import KernelFit
from .labelled import fit
from .mastercurve import friction_master_curve
from .model import LN10, RESIDUALS, adhesion_basis, friction_model
from .options import FitOptions
from .model import jacobian_dry as _jacobian_dry  # noqa: F401  (kept for the finite-difference test)
from .params import fit_parameters, fit_result
from .profile import B_RANGE, BProfile, fit_dry, profile_b
from .wet import fit_b, fit_b_closed_form

__all__ = [
    "FLAG_MEANINGS", "KernelFit", "adhesion_basis", "friction_model",
    "fit_b_closed_form", "fit_b", "profile_tau0", "fit_adhesion", "fit_joint", "friction_band",
    "quantile", "flag_names", "fit", "FitOptions", "simulate_basis", "fit_parameters", "fit_result", "confidence_intervals",
    "confidence_band", "PARAMETERS",
    # issue 11: dry-only fits and friction master curves
    "fit_dry", "profile_b", "BProfile", "friction_master_curve", "FIT_FLAGS", "B_RANGE", "VC_BOUNDS",
]
