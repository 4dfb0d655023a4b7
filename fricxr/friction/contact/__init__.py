"""The shared contact layer of fricxr.friction: the surface as both theories see it.

:mod:`~fricxr.friction.contact.psd` puts an areal power spectrum on a wavenumber grid;
:mod:`~fricxr.friction.contact.separation` is Persson's mean interfacial separation (THEORY.md §15), which
Persson's theory and the DIK ``closure="persson"`` both use.
"""

from .separation import mean_separation

__all__ = ["mean_separation"]
