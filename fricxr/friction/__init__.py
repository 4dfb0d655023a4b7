"""fricxr.friction: the DIK rubber-friction model (THEORY.md §4-7).

Public API: :func:`simulate`, :func:`greenwood_williamson`, the adhesion
kernels (:func:`shear_strength`, Eq. 16) and the surface-geometry kernels.
The fitting helpers live in :mod:`fricxr.friction.fitting`; the input
resolution shared by the friction theories in :mod:`fricxr.friction.inputs`.
"""

from .adhesion import adhesion_friction, shear_strength
from .geometry import K_L, bifractal_factor, cascade, summit_density
from .gw import greenwood_williamson
from .inputs import resolve_material
from .model import DEFAULT_OPTIONS, SimulateOptions, flag_names, simulate
from .options import PerssonOptions

__all__ = ["simulate", "greenwood_williamson", "shear_strength", "adhesion_friction",
           "K_L", "cascade", "summit_density", "bifractal_factor",
           "DEFAULT_OPTIONS", "SimulateOptions", "PerssonOptions", "flag_names", "resolve_material"]

# issue 6: fitting the model to measured wet and dry friction
from .fitting import FitOptions, confidence_band, confidence_intervals, fit, fit_parameters, fit_result  # noqa: E402
from .fitting import friction_master_curve  # noqa: E402  (issue 11)

__all__ += ["fit", "FitOptions", "confidence_band", "confidence_intervals", "fit_parameters", "fit_result",
            "friction_master_curve"]

# issue 10: Persson's theory beside the DIK model
from .persson import PERSSON_FLAGS, compare_theories, persson  # noqa: E402

__all__ += ["persson", "compare_theories", "PERSSON_FLAGS"]

# Persson's mean interfacial separation (shared by the DIK 'persson' closure and Persson's theory)
from .separation import mean_separation  # noqa: E402

__all__ += ["mean_separation"]
