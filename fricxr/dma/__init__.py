"""fricxr.dma: viscoelastic analysis of DMA sweeps (MODEL.md 3).

Shift factors (time-temperature superposition), WLF/Arrhenius fits, master
curves with polynomial and Prony representations, Williams-Ferry relaxation
spectra, the flank slope m, the adhesion exponent n and E_inf/E_0.
"""

from .fits import fit_arrhenius, fit_wlf, wlf_shifts
from .laws import wlf_from_signed, wlf_log_aT, wlf_to_signed
from .mastercurve import (evaluate, fit_polynomial, fit_prony, master_curve, modulus_ratio, to_shear, to_tensile,
                          unshift)
from .prony import prony_moduli
from .shifting import shift_factors
from .spectrum import adhesion_exponent, correction_factor, relaxation_spectrum, spectrum_slope
from .synthetic import busse2010_series, synthetic_compound

__all__ = [
    "shift_factors", "fit_wlf", "fit_arrhenius", "wlf_shifts", "wlf_log_aT", "wlf_from_signed", "wlf_to_signed",
    "master_curve", "unshift", "fit_polynomial", "fit_prony", "evaluate", "modulus_ratio", "to_tensile", "to_shear",
    "relaxation_spectrum", "spectrum_slope", "adhesion_exponent", "correction_factor", "prony_moduli",
    "synthetic_compound", "busse2010_series",
]
