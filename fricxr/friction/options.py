"""The option mechanism both friction theories share: :func:`resolve_options` and the checks of the fields.

Each theory's options are a frozen dataclass held in its wing (:class:`~fricxr.friction.dik.options.SimulateOptions`,
:class:`~fricxr.friction.persson.options.PerssonOptions`), the single source of its defaults.  :func:`simulate`,
:func:`persson` and :func:`fit` take ``options=`` (an instance, or a dict of
fields) and keyword overrides (``simulate(..., penetration="summit")``), which
:func:`resolve_options` checks against the dataclass's fields: a new field needs
no signature edit.  Numerical defaults that mean the same thing in both theories
(the modulus-table density, the WLF constants) are module constants read by both.
"""

from __future__ import annotations


from .._options import resolve_options  # noqa: F401 - the one mechanism (a leaf shared with fricxr.dma)
from ..errors import FricxrError, ModelError
from ..rules import check, check_fields

__all__ = ["WLF_CHAPTER", "MODULUS_PER_DECADE", "NUMBA_MIN_POINTS", "NUMBA_COLD_POINTS", "MAX_NODES", "resolved_engine",
           "resolve_options", "compiled_pays", "numba_started"]

#: chapter's WLF constants in Ferry's convention (C1 > 0, C2 [K]), T_ref = 20 degC (THEORY.md §3.2, A11)
WLF_CHAPTER = (3.85, 91.2)

#: nodes per decade of the modulus table E(omega) (THEORY.md §4.6), the same for both theories
MODULUS_PER_DECADE = 128

#: with engine="auto" the compiled loops run where they save time on the whole grid (every case dim counted;
#: same results to ~1e-15): from this many points once numba is loaded in the process (at 1000 points numpy
#: takes ~0.04 s, numba ~0.02 s) ...
NUMBA_MIN_POINTS = 1000
#: ... and from this many while its start is still to be paid (numba's import ~0.3 s and loading the cached
#: kernels ~0.4 s, once per process): measured, the DIK numpy path costs ~3.5e-5 s per point more than the
#: compiled one, so below ~20 000 points a one-off problem is faster on numpy, start included
NUMBA_COLD_POINTS = 20_000


def numba_started() -> bool:
    """True once numba is imported in this process (by a compiled loop or :func:`fricxr.warm_up`)."""
    import sys

    return "numba" in sys.modules


def compiled_pays(work: float, warm: float, cold: float) -> bool:
    """Whether a compiled loop pays for ``work`` units: at least ``warm`` with numba loaded, ``cold`` without."""
    return work >= (warm if numba_started() else cold)


def _check_representation(opts):
    """Validate (and normalise) ``material_representation`` and ``material_smoothing`` of an options object."""
    if opts.material_representation not in (None, "tabulated", "prony"):
        raise ModelError(f"material_representation={opts.material_representation!r}: use 'tabulated' (the master "
                         "curve as given), 'prony' (fit_prony) or None (tabulated for master curves).")
    check_fields(opts, ("material_smoothing",), what=type(opts).__name__)   # the one input rule (fricxr.rules)


def _choice(value, allowed):
    return isinstance(value, str) and value in allowed


def _in_unit(value, name, unit):
    """``value`` as a plain number in ``unit`` when it carries ``attrs['units']`` (a labelled scalar), else as given."""
    if isinstance(value, str) and value[:1].isdigit() or isinstance(value, str) and value[:1] in "+-.":
        from ..quantity import magnitude  # a quantity such as '1 um' (the labelled-input rule, CONVENTIONS.md)

        try:
            return float(magnitude(value, unit, name=name, what=name))
        except FricxrError as exc:
            raise ModelError(str(exc)) from None
    if isinstance(value, bool):
        raise ModelError(f"{name}={value!r}: a bool is not a number; give a number{'' if unit == '1' else ' in ' + unit}.")
    units = getattr(value, "attrs", {}).get("units") if hasattr(value, "attrs") else None
    if units is None:
        return value
    from .. import units as _units

    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{name}: give one number (got an array of shape {getattr(value, 'shape', '?')}).") from None
    try:
        return float(_units.to_canonical(number, str(units), unit, what=name))
    except FricxrError as exc:
        raise ModelError(str(exc)) from None
    except Exception:  # noqa: BLE001 - pint raises several classes for a unit of the wrong kind
        raise ModelError(f"{name}: its unit {units!r} is not {'dimensionless' if unit == '1' else 'a ' + unit + ' unit'}; "
                         f"give a number in {unit}.") from None


def _finite(value, name, what):
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ModelError(f"{name}={value!r}: give {what}.") from None
    if out != out or out in (float("inf"), float("-inf")):
        raise ModelError(f"{name}={value!r}: give {what} (not NaN or inf).")
    return out


def _pair(value, name):
    """A pair field (``wlf``, ``s_exponents``) by the one input rule: two numbers, never a split string."""
    return check(name, value, what=name)


#: Upper bounds of the node counts (about 30-100x the defaults, far past any accuracy gain: doubling a
#: default moves the results by < 1e-6), so that a typo cannot allocate gigabytes or run for minutes.
MAX_NODES = {"scan_per_decade": 4096, "hysteresis_per_decade": 4096, "table_per_decade": 1024,
             "q_per_decade": 2048, "angle_nodes": 512, "angle_per_decade": 128, "modulus_per_decade": 1024}


def _count(value, name):
    """A node count by the one input rule: a whole number (never a bool) within the registry's bounds."""
    return check(name, value, what=name)


def resolved_engine(engine: str, points: int) -> str:
    """'numba' or 'numpy' for a problem of ``points`` independent points ('auto': where it saves time).

    ``points`` counts every case dimension (compounds x substrates x velocities x pressures ...);
    the threshold is :data:`NUMBA_MIN_POINTS` once numba runs in this process, else
    :data:`NUMBA_COLD_POINTS` (a one-off problem does not pay numba's start).
    """
    if engine != "auto":
        return engine
    return "numba" if compiled_pays(points, NUMBA_MIN_POINTS, NUMBA_COLD_POINTS) else "numpy"
