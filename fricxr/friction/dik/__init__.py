"""The DIK (Klüppel) wing of fricxr.friction (THEORY.md §4-8): :func:`simulate`, its options and flags.

Inside: the model (:mod:`~fricxr.friction.dik.model`), the per-point kernel, the Greenwood-Williamson
statistics, geometry, adhesion, surface descriptors and the scalar references.
"""

from .model import FLAGS, simulate
from .options import SimulateOptions

__all__ = ["simulate", "SimulateOptions", "FLAGS"]
