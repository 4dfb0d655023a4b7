"""fricxr.dma: viscoelastic analysis of DMA sweeps (THEORY.md §3).

Shift factors (time-temperature superposition), WLF/Arrhenius fits, master
curves with polynomial and Prony representations, Williams-Ferry relaxation
spectra, the flank slope m, the adhesion exponent n and E_inf/E_0.

Modules by topic: ``shifting`` (with the kernels ``pairs`` and ``refine``),
``fits`` and ``laws`` (shift-factor laws), ``mastercurve`` (master curve,
unshift, re-referencing), ``representations`` (polynomial, Prony, evaluate),
``conversions`` (E = 3 G), ``spectrum`` (relaxation spectrum, m, n),
``parameters`` (E_inf/E_0, the characterised material), ``stacking``
(ragged collections), ``prony`` (the Prony kernels), ``synthetic``.
"""

from .conversions import to_shear, to_tensile
from .fits import fit_arrhenius, fit_wlf, wlf_shifts
from .laws import wlf_from_signed, wlf_log_aT, wlf_to_signed
from .mastercurve import master_curve, rereference, unshift
from .parameters import characterise, modulus_ratio
from .prony import prony_moduli
from .representations import evaluate, fit_polynomial, fit_prony
from .shift_options import ShiftOptions
from .shifting import shift_factors
from .spectrum import adhesion_exponent, correction_factor, relaxation_spectrum, spectrum_slope
from .stacking import stack_materials
from .synthetic import busse2010_series, synthetic_compound

__all__ = [
    "shift_factors", "ShiftOptions", "fit_wlf", "fit_arrhenius", "wlf_shifts", "wlf_log_aT", "wlf_from_signed", "wlf_to_signed",
    "master_curve", "unshift", "rereference", "fit_polynomial", "fit_prony", "evaluate", "modulus_ratio",
    "characterise", "stack_materials", "to_tensile", "to_shear",
    "relaxation_spectrum", "spectrum_slope", "adhesion_exponent", "correction_factor", "prony_moduli",
    "synthetic_compound", "busse2010_series",
]
