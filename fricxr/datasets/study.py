"""Conditions of the reference study (THEORY.md §0.1), without loading the virtual laboratory.

The CLI's defaults (the isotherm nearest 20 °C, 12.3 kPa) come from here, so a
command run on a user's file does not import :mod:`fricxr.datasets.virtual_lab`.
"""

#: nominal pressure of the study [Pa]
PRESSURE = 12.3e3
#: reference (and test) temperature of the study [degC]
REFERENCE_TEMPERATURE = 20.0
