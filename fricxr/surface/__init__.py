"""fricxr.surface: levelling, height/summit distributions, HDC, PSD and bifractal descriptors (THEORY.md §2)."""

from .bifractal import bifractal_hdc, monofractal_hdc, spectrum_velocity_frame
from .fit import fit_bifractal, fit_monofractal
from .hdc import default_lags, hdc
from .level import level, rms_height, rms_slope
from .psd import psd, to_surfacetopography, to_velocity_frame
from .psd_areal import areal_psd, synthetic_map
from .psd_convert import bifractal_psd, psd_1d, psd_2d
from .psd_fit import fit_psd
from .summits import fit_s_parameter, height_distribution, summit_height_distribution, summits
from .synthetic import synthetic_profile

__all__ = [
    # levelling and distributions
    "level", "rms_height", "rms_slope", "height_distribution", "summits", "summit_height_distribution",
    "fit_s_parameter",
    # correlation and spectra
    "hdc", "default_lags", "psd", "areal_psd", "psd_2d", "psd_1d", "to_surfacetopography", "to_velocity_frame",
    # descriptors
    "fit_bifractal", "fit_monofractal", "fit_psd", "bifractal_hdc", "monofractal_hdc", "bifractal_psd",
    "spectrum_velocity_frame",
    # synthetic surfaces with known descriptors
    "synthetic_profile", "synthetic_map",
]
