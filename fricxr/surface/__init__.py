"""fricxr.surface: levelling, height/summit distributions, HDC, PSD and bifractal descriptors (THEORY.md §2)."""

from .bifractal import bifractal_hdc, monofractal_hdc, spectrum_velocity_frame
from .fit import fit_bifractal, fit_monofractal
from .hdc import default_lags, hdc
from .level import level, rms_height, rms_slope
from .psd import psd, to_surfacetopography, to_velocity_frame
from .summits import fit_s_parameter, height_distribution, summit_height_distribution, summits
from .synthetic import synthetic_profile

__all__ = [
    "level", "rms_height", "rms_slope", "height_distribution", "summits", "summit_height_distribution",
    "fit_s_parameter", "hdc", "default_lags", "psd", "to_surfacetopography", "to_velocity_frame",
    "fit_bifractal", "fit_monofractal", "synthetic_profile", "bifractal_hdc", "monofractal_hdc",
    "spectrum_velocity_frame",
]

# issue 10: power spectra as a surface input (areal PSD, conversions, bifractal PSD, PSD fit)
from .psd_convert import bifractal_psd, psd_1d, psd_2d  # noqa: E402

__all__ += ["psd_2d", "psd_1d", "bifractal_psd"]
from .psd_fit import fit_psd  # noqa: E402

__all__ += ["fit_psd"]

# the areal PSD of a map (2-D FFT, radially averaged) and synthetic isotropic maps
from .psd_areal import areal_psd, synthetic_map  # noqa: E402

__all__ += ["areal_psd", "synthetic_map"]
