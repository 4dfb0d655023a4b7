"""fricxr.friction: rubber friction on rough surfaces, the DIK model and Persson's theory side by side.

What a user calls (THEORY.md §4-8, §15-16):

* :func:`simulate` — the DIK model (gap distance, λ_min, contact area, hysteresis and adhesion
  friction) over every broadcast dimension; :class:`SimulateOptions` holds its choices.
* :func:`persson` — Persson's viscoelastic friction and contact area; :class:`PerssonOptions`.
* :func:`mean_separation` — Persson's mean interfacial separation ū(σ0) and contact stiffness,
  shared by the DIK ``closure='persson'`` and Persson's theory.
* :func:`fit` — b, τ0 and v_c from measured wet and dry friction, with :func:`confidence_band`,
  :func:`confidence_intervals`, :func:`fit_parameters`, :func:`fit_result`,
  :func:`friction_master_curve`; :class:`FitOptions`.
* :func:`compare_theories`, :func:`resolve_material` (the material at the test temperature, as
  every theory uses it), :func:`flag_names`; the Eq. 12 and Eq. 15-16 functions
  :func:`greenwood_williamson`, :func:`shear_strength`, :func:`adhesion_friction`.

Kernels sit one level down: :mod:`~fricxr.friction.dik.geometry` (K_L, the cascade, summit density),
:mod:`~fricxr.friction.dik.kernel`, :mod:`~fricxr.friction.persson.kernel`, the array-level fits of
:mod:`fricxr.friction.fitting` and the scalar references (:mod:`~fricxr.friction.dik.reference`,
:mod:`~fricxr.friction.persson.reference`).
"""

from .dik.adhesion import adhesion_friction, shear_strength
from .dik.gw import greenwood_williamson
from .material.inputs import resolve_material
from .dik.model import FLAGS, flag_names, simulate
from .persson.options import PerssonOptions
from .dik.options import SimulateOptions
from .persson.model import PERSSON_FLAGS, persson
from .compare import compare_theories
from .contact.separation import mean_separation

__all__ = [
    "simulate", "SimulateOptions", "FLAGS", "flag_names",
    "persson", "PerssonOptions", "PERSSON_FLAGS", "mean_separation", "compare_theories",
    "fit", "FitOptions", "confidence_band", "confidence_intervals", "fit_parameters", "fit_result",
    "friction_master_curve",
    "resolve_material", "greenwood_williamson", "shear_strength", "adhesion_friction",
]

#: the fits (lmfit, the fitting subpackage) load on first use: ``simulate`` and ``persson`` do not need them
_FITTING = {"FitOptions", "confidence_band", "confidence_intervals", "fit", "fit_parameters", "fit_result",
            "friction_master_curve", "fitting"}


def __getattr__(name):
    if name in _FITTING:
        import importlib

        fitting = importlib.import_module(".fitting", __name__)
        return fitting if name == "fitting" else getattr(fitting, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _FITTING)
