"""Strain softening of filled rubber in Persson's theory (THEORY.md §16.8).

Filled compounds soften with the strain amplitude (Payne effect): the moduli
measured at small strain become E′(ω) f(ε) and E″(ω) g(ε) at strain ε.  In
Persson's theory the roughness at magnification q strains the rubber by about
half the rms slope of the wavelengths coarser than 2π/q,

    ε(q) ≈ ½ h′_rms(q),   h′_rms(q)² = 2π ∫_{q0}^{q} q′³ C(q′) dq′

(Persson 2001 and later papers of Persson and coworkers), so |E|² in G(q)
becomes f² E′² + g² E″² and Im E in μ becomes g E″.

f and g come as a labelled input: a Dataset over ``strain`` [1] with
``storage_factor`` and ``loss_factor`` (the ratios to the small-strain moduli),
or a measured amplitude sweep with ``storage_modulus`` and ``loss_modulus`` over
``strain`` (normalised here by its smallest-strain values), or the
parametrised law of Kraus (1984) from :func:`kraus_softening`.  Between the
strains the factors are interpolated linearly in ln ε; below the smallest
strain they keep its value (1 for a normalised sweep), above the largest they
keep the last value (flagged by the model as extrapolation).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ...errors import FricxrTypeError, ModelError, SchemaError
from ...rules import sorted_along

__all__ = ["kraus_softening", "softening_table", "softening_factors", "scale_strain"]


def kraus_softening(strain=None, *, storage_ratio=0.4, critical_strain=0.05, exponent=0.6, loss_peak=1.6):
    """Strain-softening factors f(ε), g(ε) of the Kraus (1984) law, normalised to small strain.

    f(ε) = f∞ + (1 − f∞)/(1 + (ε/ε_c)^(2m)),   g(ε) = 1 + 2 (g_peak − 1) (ε/ε_c)^m / (1 + (ε/ε_c)^(2m)).

    Parameters
    ----------
    strain : array_like, optional
        Strain amplitudes [1] (default 1e-5 … 10, 20 per decade).
    storage_ratio : float
        f∞ = E′(ε → ∞)/E′(0) in (0, 1] (filled SBR: 0.3–0.5).
    critical_strain : float
        ε_c [1] (> 0; filled SBR: 0.02–0.1).
    exponent : float
        m of Kraus (> 0; about 0.5–0.7).
    loss_peak : float
        g at ε = ε_c, the peak of E″(ε)/E″(0) (≥ 1 for a Payne maximum; filled SBR 1.3–2).

    Returns
    -------
    xarray.Dataset
        ``storage_factor``, ``loss_factor`` [1] over ``strain`` [1]; the parameters in attrs.

    Examples
    --------
    >>> ds = kraus_softening([1e-4, 0.05, 5.0])
    >>> ds.storage_factor.round(3).values.tolist(), ds.loss_factor.round(3).values.tolist()
    ([1.0, 0.7, 0.402], [1.029, 1.6, 1.075])
    """
    eps = np.logspace(-5, 1, 121) if strain is None else np.asarray(strain, float)
    for name, val, ok in (("storage_ratio", storage_ratio, 0 < storage_ratio <= 1),
                          ("critical_strain", critical_strain, critical_strain > 0),
                          ("exponent", exponent, exponent > 0), ("loss_peak", loss_peak, loss_peak > 0)):
        if not (np.isfinite(val) and ok):
            raise ModelError(f"kraus_softening: {name}={val!r} is outside its range (see the docstring).")
    if np.any(~np.isfinite(eps) | (eps <= 0)):
        raise ModelError("kraus_softening: strains must be positive and finite [1].")
    x = (eps / critical_strain) ** exponent
    f = storage_ratio + (1 - storage_ratio) / (1 + x * x)
    g = 1 + 2 * (loss_peak - 1) * x / (1 + x * x)
    return xr.Dataset({"storage_factor": ("strain", f, {"units": "1", "long_name": "E'(strain)/E'(0)"}),
                       "loss_factor": ("strain", g, {"units": "1", "long_name": "E''(strain)/E''(0)"})},
                      coords={"strain": ("strain", eps, {"units": "1", "long_name": "strain amplitude"})},
                      attrs={"law": "Kraus (1984)", "storage_ratio": storage_ratio, "critical_strain": critical_strain,
                             "exponent": exponent, "loss_peak": loss_peak})


def softening_table(softening) -> xr.Dataset:
    """The checked factors (``storage_factor``, ``loss_factor`` over ``strain`` [1], sorted) of a softening input.

    Examples
    --------
    >>> sweep = xr.Dataset({"storage_modulus": ("strain", [2e6, 1.5e6]), "loss_modulus": ("strain", [4e5, 5e5])},
    ...                    coords={"strain": ("strain", [0.1, 10.0], {"units": "%"})})
    >>> t = softening_table(sweep)
    >>> t.strain.values.tolist(), t.storage_factor.values.tolist(), t.loss_factor.values.tolist()
    ([0.001, 0.1], [1.0, 0.75], [1.0, 1.25])
    """
    if not isinstance(softening, xr.Dataset):
        raise FricxrTypeError("strain_softening: give a Dataset over 'strain' (storage_factor, loss_factor or a "
                              f"measured amplitude sweep storage_modulus, loss_modulus), got {type(softening).__name__}.")
    if "strain" not in softening.dims:
        raise SchemaError("strain_softening: the Dataset has no 'strain' dimension (strain amplitude [1]).")
    unit = softening["strain"].attrs.get("units", "1")
    scale = {"1": 1.0, "": 1.0, "%": 0.01, "percent": 0.01}.get(str(unit))
    if scale is None:
        raise SchemaError(f"strain_softening: strain has units {unit!r}; give '1' (a fraction) or '%'.")
    # sorted once, data with the strains (the one order rule, fricxr.rules): every later step pairs them
    softening = sorted_along(softening, "strain", name="strain_softening", what="strain_softening")
    if {"storage_factor", "loss_factor"} <= set(softening.data_vars):
        f, g = softening["storage_factor"], softening["loss_factor"]
    elif {"storage_modulus", "loss_modulus"} <= set(softening.data_vars):
        f = softening["storage_modulus"] / softening["storage_modulus"].isel(strain=0)
        g = softening["loss_modulus"] / softening["loss_modulus"].isel(strain=0)
    else:
        raise SchemaError("strain_softening: give storage_factor and loss_factor (ratios to small strain) or a "
                          "measured sweep with storage_modulus and loss_modulus over strain.")
    out = xr.Dataset({"storage_factor": f.astype(float), "loss_factor": g.astype(float)})
    out = out.assign_coords(strain=("strain", softening["strain"].values.astype(float) * scale, {"units": "1"}))
    out = out.sortby("strain")
    extra = [d for d in out["storage_factor"].dims if d != "strain"] + [d for d in out["loss_factor"].dims if d != "strain"]
    if extra:
        raise ModelError(f"strain_softening: one softening law per call (1-D over strain); it has dims {extra}.")
    for name in ("storage_factor", "loss_factor"):
        v = out[name].values
        if np.any(~np.isfinite(v) | (v <= 0)):
            raise ModelError(f"strain_softening: {name} must be positive and finite everywhere.")
    eps = out["strain"].values
    if eps.size < 2 or np.any(eps <= 0) or np.any(np.diff(eps) <= 0):
        raise ModelError("strain_softening: give at least two distinct positive strains.")
    return out


def softening_factors(table: xr.Dataset, strain):
    """f(ε), g(ε) at strains ``strain`` (ndarray) by linear interpolation in ln ε (held constant beyond the ends).

    Examples
    --------
    >>> f, g = softening_factors(softening_table(kraus_softening()), np.array([1e-7, 0.05]))
    >>> np.round(f, 3).tolist(), np.round(g, 3).tolist()
    ([1.0, 0.7], [1.007, 1.6])
    """
    le = np.log(table["strain"].values)
    x = np.log(np.maximum(np.asarray(strain, float), 1e-300))
    return (np.interp(x, le, table["storage_factor"].values), np.interp(x, le, table["loss_factor"].values))


def scale_strain(qc4, half):
    """ε(q) = ½ h′_rms(q) at the Gauss–Legendre nodes from q⁴ C(q) (last axis, as in persson/kernel.py).

    Examples
    --------
    >>> from fricxr.friction.persson.kernel import q_grid
    >>> edges, lq, half = q_grid(np.log([1e3, 1e4]), np.log(1e3), np.log(1e4), 8)
    >>> eps = scale_strain(np.full(lq.size, 1.0 / (2 * np.pi)), half)   # q^4 C = 1/(2 pi): h'^2 = ln(q/q0)
    >>> round(float(eps[-1] ** 2 * 4), 3), round(float(lq[-1] - np.log(1e3)), 3)
    (2.27, 2.27)
    """
    from .kernel import cumulative_gl

    m2, _ = cumulative_gl(qc4, half)
    return 0.5 * np.sqrt(2 * np.pi * np.maximum(m2, 0.0))
