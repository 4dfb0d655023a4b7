"""Two checks of a DIK result's levels that the per-point kernel does not make (THEORY.md §5, §15).

* **Excitation depth** ⟨δ⟩ = b⟨z_p⟩ (Eq. 10) [m]: the thickness of the rubber layer whose
  dissipation Eq. (9) counts.  It cannot exceed the rubber (``sample_thickness``; the
  chapter's samples are 2 mm thick) nor, sensibly, the largest roughness scale ξ∥, above
  which the surface is flat (HDC saturated).  Flag ``excitation_depth``.
* **Mean-field limit of a physical gap** (``closure='persson'`` or a callable): Persson's
  mean separation is a mean-field result for an infinite surface.  In a finite nominal area
  A0 the rubber rests on the few highest macro-asperities, whose number fluctuates.  With
  N = (A0/ξ∥²) F_0(d/σ_HD) the expected number of independent macro-asperities (correlation
  area ξ∥², where the HDC saturates) that rise above the gap d, the count is Poisson and its
  relative fluctuation 1/√N; the flag ``gap_mean_field_limit`` is set where two standard
  deviations of it exceed the 30 % the closure is meant to meet, N < (2/0.3)² ≈ 44 (two, not
  one, because the sample's own height variance fluctuates too and the check must be
  conservative).  F_0 is the Gaussian one (an order-of-magnitude count).  The same flag marks the
  other end, the approach to full contact, where the gap falls below a tenth of σ_HD
  (:data:`FULL_CONTACT_GAP`): the gap then vanishes, and with it any meaning of a relative
  error (the boundary elements give 0.8× there and 10× at full contact).  This is the extreme-value picture of a finite rough contact: at light
  load it is carried by the highest summits of the sample (Greenwood & Williamson 1966,
  Proc. R. Soc. A 295, 300), and exact simulations depart from Persson's theory at low
  pressure by a finite-size effect whose onset moves to lower pressure as the system grows
  (Pastewka, Prodanov, Lorenz, Müser, Robbins & Persson 2013, Phys. Rev. E 87, 062809).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr
from scipy.special import erfc

from ... import schema
from ...errors import DataQualityWarning

__all__ = ["FLUCTUATION_LIMIT", "FLUCTUATION_SIGMAS", "MEAN_FIELD_MIN_ASPERITIES", "FULL_CONTACT_GAP", "excitation_depth", "asperities_above_gap",
           "level_flags", "warn_closure_of_b"]

#: relative accuracy the physical gap is checked for (the closure's target against exact contact)
FLUCTUATION_LIMIT = 0.3
#: standard deviations of the Poisson count that must stay within FLUCTUATION_LIMIT
FLUCTUATION_SIGMAS = 2.0
#: fewer expected macro-asperities above d than this: 2/sqrt(N) above FLUCTUATION_LIMIT (about 44)
MEAN_FIELD_MIN_ASPERITIES = (FLUCTUATION_SIGMAS / FLUCTUATION_LIMIT) ** 2
#: a physical gap below this many sigma_HD is near full contact (flag gap_mean_field_limit as well)
FULL_CONTACT_GAP = 0.1


def excitation_depth(b, penetration_depth) -> xr.DataArray:
    """⟨δ⟩ = b⟨z_p⟩ (Eq. 10) [m], labelled."""
    return schema.set_attrs((b * penetration_depth).rename("excitation_depth"), "excitation_depth")


def asperities_above_gap(t, xi_par, nominal_area) -> xr.DataArray:
    """N = (A0/ξ∥²) F_0(t) with the Gaussian F_0(t) = ½ erfc(t/√2) [1] (module docstring)."""
    share = xr.apply_ufunc(lambda x: 0.5 * erfc(np.asarray(x, dtype=float) / math.sqrt(2.0)), t)
    return schema.set_attrs((nominal_area / xi_par**2 * share).rename("asperities_above_gap"), "asperities_above_gap")


def level_flags(outs, points, options, flag_bit):
    """The two flags (int32 masks) and the variables to add: ``excitation_depth`` and, under a physical gap,
    ``asperities_above_gap``."""
    depth = excitation_depth(points["b"], outs["penetration_depth"])
    too_deep = (depth > options.sample_thickness) | (depth > points["xi_par"])
    flags = too_deep.astype(np.int32) * np.int32(flag_bit("excitation_depth"))
    extra = {"excitation_depth": depth}
    if options.closure_label != "chapter":
        count = asperities_above_gap(outs["t"], points["xi_par"], options.nominal_area)
        limit = (count < MEAN_FIELD_MIN_ASPERITIES) | (outs["t"] < FULL_CONTACT_GAP)
        flags = flags | (limit.astype(np.int32) * np.int32(flag_bit("gap_mean_field_limit")))
        count.attrs["threshold"] = MEAN_FIELD_MIN_ASPERITIES
        extra["asperities_above_gap"] = count
    return flags, extra


def warn_closure_of_b(b, options, stacklevel=3):
    """DataQualityWarning when ``b`` says it was fitted under another closure than the one simulated."""
    fitted = getattr(b, "attrs", {}).get("fitted_closure") if isinstance(b, xr.DataArray) else None
    if fitted is None or fitted == options.closure_label:
        return
    warnings.warn(
        f"simulate: b was fitted under closure={fitted!r} but is used with closure={options.closure_label!r}; "
        "b absorbs the closure's gap (THEORY.md §15: the levels differ by one to two orders of magnitude between "
        "the chapter's closure and the physical gap), so refit b under the closure simulated.",
        DataQualityWarning, stacklevel=stacklevel)
