"""Uncertainty of friction predictions: μ(v) bands from the inputs' uncertainties (THEORY.md §17).

A layer above :mod:`fricxr.dma`, :mod:`fricxr.surface` and :mod:`fricxr.friction`
(it uses only their public functions): :func:`propagate` draws the master curve,
the surface descriptors and the fitted parameters along a ``draw`` dim, runs the
engine once over it and returns quantiles beside the central value;
:func:`variance_shares` says which input matters; :func:`bootstrap_isotherms` and
:func:`bootstrap_profiles` resample the master curve's isotherms and the surface's lines.
"""

from .bootstrap import bootstrap_isotherms, bootstrap_profiles, bootstrap_psd
from .fitted import fit_band
from .propagate import LEVELS, QUANTILES, THEORIES, band, level_route, propagate, variance_shares
from .sources import (SOURCES, draw_level, draw_material, draw_parameters, draw_surface,
                      modulus_level_stderr, wlf_shift_stderr)

__all__ = ["propagate", "variance_shares", "fit_band", "bootstrap_isotherms", "bootstrap_profiles", "bootstrap_psd", "band", "level_route", "QUANTILES", "LEVELS", "THEORIES",
           "SOURCES",
           "draw_level", "draw_material", "draw_parameters", "draw_surface", "modulus_level_stderr",
           "wlf_shift_stderr"]
