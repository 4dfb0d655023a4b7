"""fricxr.surface: levelling, height/summit distributions, HDC, PSD and bifractal descriptors (MODEL.md §2)."""

from .bifractal import bifractal_hdc, monofractal_hdc, spectrum_velocity_frame

__all__ = ["bifractal_hdc", "monofractal_hdc", "spectrum_velocity_frame"]
