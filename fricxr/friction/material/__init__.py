"""The shared material layer of fricxr.friction: what both theories evaluate of a rubber.

:mod:`~fricxr.friction.material.inputs` resolves a material at the test temperature (master curve, Prony
series or tabulated curve, shift laws) and checks the labelled inputs; :mod:`~fricxr.friction.material.tables`
builds the modulus tables E(omega) both theories look up; :mod:`~fricxr.friction.material.tabulated` holds a
master curve as given (THEORY.md §16.6).
"""

from .inputs import resolve_material
from .tables import modulus_table

__all__ = ["resolve_material", "modulus_table"]
