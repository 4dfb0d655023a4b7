"""What the array kernels of the fit take besides the data: :class:`CaseOptions` and :class:`DryBasis`.

:func:`~fricxr.friction.fitting.fit` builds one :class:`CaseOptions` from its
:class:`~fricxr.friction.fitting.FitOptions` and passes it as given to every kernel
(:func:`~fricxr.friction.fitting.fit_adhesion`, :func:`~fricxr.friction.fitting.fit_dry`,
:func:`~fricxr.friction.fitting.fit_joint`, :func:`~fricxr.friction.fitting.profile_b`), so a
kernel never re-declares a fit setting as a loose keyword.  :class:`DryBasis` groups what
the dry model ``mu = b mu1 + tau0 beta(v; v_c)`` is built from (Eqs. 8, 15, 16).
"""

from __future__ import annotations

import dataclasses
from typing import Any, NamedTuple

#: default search interval of v_c [m/s]: far below laboratory speeds up to tyre speeds
VC_BOUNDS = (1e-9, 100.0)
#: default search range of b for dry-only data [1]
B_RANGE = (0.1, 1000.0)

__all__ = ["CaseOptions", "DryBasis", "VC_BOUNDS", "B_RANGE"]


@dataclasses.dataclass(frozen=True)
class CaseOptions:
    """The fit settings every case and every kernel of one :func:`fit` call share (from its FitOptions).

    Attributes
    ----------
    method : {'sequential', 'joint', 'dry profile', 'fixed', 'wet'}
        How b is found (``attrs['b_method']`` of the result).
    residual : {'log', 'linear'}
        ``ln mu_meas - ln mu_model`` or ``mu_meas - mu_model``.
    velocity_range : (vmin, vmax), dict {'wet': ..., 'dry': ...} or None
        Fit range [m/s]; None entries leave that side open.
    vc_bounds : (float, float)
        Search interval of v_c [m/s].
    b_range : (float, float)
        Search range of b for dry-only data [1].
    grid_per_decade : int
        Density of the coarse log10 v_c grid of the tau0 profile.
    min_signal : float
        tau0 must exceed this many standard errors for an adhesion signal.
    propagate_b : bool
        Add the uncertainty of b into the errors of tau0, v_c (sequential fit).
    min_points : int or None
        Fewest usable points of a fit (None: the kernel's own, 2 for b, 4 for tau0 and v_c, 5 for all three).
    level : float
        Confidence level of the profile interval of b (dry-only data).
    """

    method: str = "sequential"
    residual: str = "log"
    velocity_range: Any = None
    vc_bounds: tuple = VC_BOUNDS
    b_range: tuple = B_RANGE
    grid_per_decade: int = 20
    min_signal: float = 2.0
    propagate_b: bool = True
    min_points: Any = None
    level: float = 0.95

    def points_for(self, default: int) -> int:
        """``min_points``, or the kernel's ``default`` when it is None."""
        return default if self.min_points is None else int(self.min_points)

    def range_for(self, condition: str):
        """The velocity range [m/s] of one condition ('wet' or 'dry'), or None."""
        if self.velocity_range is None:
            return None
        if isinstance(self.velocity_range, dict):
            return self.velocity_range.get(condition)
        return tuple(self.velocity_range)


class DryBasis(NamedTuple):
    """What the dry model is built from, over the points (Eqs. 8, 15, 16).

    ``mu1`` is mu_Hys with b = 1, ``ac`` the contact-area ratio A_c/A0, ``pressure`` sigma0 [Pa]
    (a number or one per point); ``modulus_ratio`` (E_inf/E0) and ``n`` the DMA constants (not fitted,
    THEORY.md §8.4).
    """

    mu1: Any
    ac: Any
    pressure: Any
    modulus_ratio: float
    n: float
