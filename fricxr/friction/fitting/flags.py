"""The bit flags of a friction fit (CF ``flag_masks``/``flag_meanings`` of ``fit_flag``).

The first seven bits keep the values of the earlier ``fitting.py`` so that
archived results still decode; new conditions are appended as new bits.
"""

from __future__ import annotations

from ...flags import Flags

FIT_FLAGS = Flags("fit_flag", "fit quality flags", [
    "too_few_points",         # 1
    "no_adhesion_signal",     # 2
    "at_bound",               # 4 (a parameter at a bound; "parameter_at_bound" before issue 22)
    "not_converged",          # 8
    "poorly_determined",      # 16
    "no_data",                # 32
    "no_stderr",              # 64
    "b_not_identifiable",     # 128: flat b profile or its minimum at the end of b_range (dry-only fit)
    "b_below_one",            # 256: b < 1 has no meaning in the DIK model (THEORY.md §8)
    "not_moved",              # 512: the optimiser ended at its start values
    "nonpositive_data",       # 1024: mu <= 0 points dropped (log residuals) or sign-reversed data
    "parameter_implausible",  # 2048: a best value outside ranges.PLAUSIBLE_RANGES (b, tau0, vc)
    "mu_above_bound",         # 4096: simulated mu beyond ranges.MU_BOUND (or not finite) at a fitted velocity
    "contact_area_above_one",  # 8192: A_c/A0 > 1 in the basis: full contact, outside the DIK model
])

FLAG_OK = 0
FLAG_TOO_FEW_POINTS = FIT_FLAGS.bit("too_few_points")
FLAG_NO_ADHESION_SIGNAL = FIT_FLAGS.bit("no_adhesion_signal")
FLAG_AT_BOUND = FIT_FLAGS.bit("at_bound")
FLAG_NOT_CONVERGED = FIT_FLAGS.bit("not_converged")
FLAG_POORLY_DETERMINED = FIT_FLAGS.bit("poorly_determined")
FLAG_NO_DATA = FIT_FLAGS.bit("no_data")
FLAG_NO_STDERR = FIT_FLAGS.bit("no_stderr")
FLAG_B_NOT_IDENTIFIABLE = FIT_FLAGS.bit("b_not_identifiable")
FLAG_B_BELOW_ONE = FIT_FLAGS.bit("b_below_one")
FLAG_NOT_MOVED = FIT_FLAGS.bit("not_moved")
FLAG_NONPOSITIVE_DATA = FIT_FLAGS.bit("nonpositive_data")
FLAG_PARAMETER_IMPLAUSIBLE = FIT_FLAGS.bit("parameter_implausible")
FLAG_MU_ABOVE_BOUND = FIT_FLAGS.bit("mu_above_bound")
FLAG_CONTACT_AREA_ABOVE_ONE = FIT_FLAGS.bit("contact_area_above_one")

#: bit -> name, in bit order (the ``flag_meanings`` of ``fit_flag``)
FLAG_MEANINGS = {bit: name for name, bit in FIT_FLAGS.bits.items()}

#: flags after which the parameter values are NaN (undeterminable)
FATAL_FLAGS = FLAG_TOO_FEW_POINTS | FLAG_NO_ADHESION_SIGNAL | FLAG_AT_BOUND | FLAG_NO_DATA


def fit_flag_names(flag: int) -> list[str]:
    """Names of the bits set in a ``fit_flag`` value.

    Examples
    --------
    >>> fit_flag_names(0)
    []
    >>> fit_flag_names(FIT_FLAGS.bit("at_bound") | FIT_FLAGS.bit("poorly_determined"))
    ['at_bound', 'poorly_determined']
    """
    return FIT_FLAGS.names_of(int(flag))


__all__ = ["FIT_FLAGS", "FLAG_MEANINGS", "FATAL_FLAGS", "fit_flag_names"] + [k for k in dir() if k.startswith("FLAG_")]
