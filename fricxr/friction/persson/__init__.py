"""Persson's wing of fricxr.friction (THEORY.md §16): :func:`persson`, its options and flags.

Inside: the model (:mod:`~fricxr.friction.persson.model`), the wavenumber kernel, the flash temperature,
strain softening, flags and the scalar references.
"""

from .flags import PERSSON_FLAGS
from .model import persson
from .options import PerssonOptions

__all__ = ["persson", "PerssonOptions", "PERSSON_FLAGS"]
