"""Plots of every stage; each function takes labelled fricxr data and returns matplotlib Axes or a Figure.

Every function takes ``ax=`` (an Axes, or the array of Axes it would create)
and returns what it drew on; without ``ax`` it makes a new Figure in a fixed
layout (:mod:`fricxr.plot._common`: no constrained/tight layout, light log
ticks, long curves reduced to a min/max envelope at figure resolution).

* :mod:`fricxr.plot.dma` — isotherms before/after shifting, shift factors with WLF/Arrhenius,
  vertical shifts, master curves, relaxation spectrum.
* :mod:`fricxr.plot.surface` — profile, height/summit distributions, HDC with the bifractal fit, PSD.
* :mod:`fricxr.plot.friction` — μ(v) and contact quantities of a simulation.
* :mod:`fricxr.plot.fit` — measured vs simulated friction with residual panels.
* :mod:`fricxr.plot.uncertainty` — μ(v) bands beside the measurement with its scatter; variance shares.

Axes show display units (µm or mm, MPa; velocities in m/s like the CLI); the data stay SI.
"""

from __future__ import annotations

import importlib

_MODULES = ("dma", "surface", "friction", "fit", "persson", "uncertainty")


def __getattr__(name):
    if name in _MODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'fricxr.plot' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_MODULES))
