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

# the labelled fit and what reads its results (the public API)
from .bands import confidence_band, confidence_intervals
from .flags import FIT_FLAGS, fit_flag_names
from .labelled import fit
from .mastercurve import friction_master_curve
from .options import FitOptions
from .params import fit_parameters, fit_result

# the array-level kernels, one case at a time (documented in their modules; kept importable here)
from .bands import PARAMETERS, friction_band, quantile  # noqa: F401
from .cases import METHODS  # noqa: F401
from .settings import CaseOptions, DryBasis  # noqa: F401
from .dry import VC_BOUNDS, fit_adhesion, profile_tau0  # noqa: F401
from .flags import (FATAL_FLAGS, FLAG_AT_BOUND, FLAG_B_BELOW_ONE, FLAG_B_NOT_IDENTIFIABLE, FLAG_MEANINGS,  # noqa: F401
                    FLAG_NO_ADHESION_SIGNAL, FLAG_NO_DATA, FLAG_NO_STDERR, FLAG_NONPOSITIVE_DATA, FLAG_NOT_CONVERGED,
                    FLAG_NOT_MOVED, FLAG_OK, FLAG_POORLY_DETERMINED, FLAG_TOO_FEW_POINTS)
from .inputs import CONDITIONS, simulate_basis  # noqa: F401
from .joint import fit_joint  # noqa: F401
from .kernelfit import KernelFit  # noqa: F401
from .model import LN10, RESIDUALS, adhesion_basis, friction_model  # noqa: F401
from .profile import B_RANGE, BProfile, fit_dry, profile_b  # noqa: F401
from .wet import fit_b, fit_b_closed_form  # noqa: F401

__all__ = [
    "fit", "FitOptions", "confidence_band", "confidence_intervals", "fit_parameters", "fit_result",
    "friction_master_curve", "fit_flag_names", "FIT_FLAGS",
]
