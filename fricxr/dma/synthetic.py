"""Synthetic SBR-like master curves (THEORY.md §11.2) as Prony Datasets.

The relaxation spectrum per d ln tau at the reference temperature is

    H(tau) = A_g (tau/tau_g)^-m exp(-tau_g/tau) exp(-tau/tau_c)
           + A_r (tau/1 s)^-0.1 exp(-1e-4 s/tau) exp(-tau/1e8 s)

with A_r = (2/pi) tan_delta_tail G_e and A_g fixed by G'(inf)/G'(0) =
modulus_ratio.  It is discretised on a log-uniform tau grid into Prony terms
g_i = H(tau_i) Delta ln tau.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import schema
from ..errors import ModelError

__all__ = ["synthetic_spectrum", "synthetic_compound", "busse2010_series"]


def synthetic_spectrum(tau, modulus_ratio, m, equilibrium_modulus, *, tan_delta_tail=0.1,
                       tau_g=3e-8, tau_c=1e-3, per_decade=None):
    """Prony strengths of the THEORY.md §11.2 spectrum (kernel, plain numpy).

    Parameters
    ----------
    tau : ndarray, shape (N,)
        Log-uniform relaxation times [s].
    modulus_ratio, m, equilibrium_modulus, tan_delta_tail : array_like, shape (...)
        E_inf/E_0 [1], flank slope m [1], G_e [Pa], plateau loss factor [1];
        broadcast against each other.
    tau_g, tau_c : float
        Glassy cut-off and end of the flank [s].

    Returns
    -------
    g : ndarray, shape (..., N)
        Relaxation strengths [Pa] with sum(g) = (modulus_ratio - 1) G_e.
    """
    tau = np.asarray(tau, dtype=float)
    dlog = np.log(tau[1] / tau[0])
    R, m, ge, tdt = (np.asarray(a, dtype=float)[..., None] for a in
                     (modulus_ratio, m, equilibrium_modulus, tan_delta_tail))
    glassy = (tau / tau_g) ** (-m) * np.exp(-tau_g / tau - tau / tau_c)
    rubbery = (2.0 / np.pi) * tdt * ge * tau ** (-0.1) * np.exp(-1e-4 / tau - tau / 1e8)
    g_r = rubbery * dlog
    total = (R - 1.0) * ge
    a_g = (total - g_r.sum(-1, keepdims=True)) / (glassy * dlog).sum(-1, keepdims=True)
    if np.any(a_g <= 0):
        raise ModelError("synthetic_compound: modulus_ratio is too small for the rubbery tail "
                         "(glassy amplitude would be negative); raise modulus_ratio or lower tan_delta_tail.")
    return a_g * glassy * dlog + g_r


_UNITS = {"equilibrium_modulus": "Pa"}


def _as_da(value, name):
    """A parameter as a DataArray in its canonical unit (units attrs and strings such as '1 MPa' converted)."""
    from ..quantity import as_dataarray, magnitude

    unit = _UNITS.get(name, "1")
    if isinstance(value, xr.DataArray):
        out = as_dataarray(value, name, unit, what="synthetic_compound")
        return out.drop_attrs() if hasattr(out, "drop_attrs") else out.copy(data=out.values)
    return xr.DataArray(magnitude(value, unit, name=name, what="synthetic_compound"), name=name)


def synthetic_compound(modulus_ratio, m, equilibrium_modulus=1.0e6, *, tan_delta_tail=0.1,
                       tau_g=3e-8, tau_c=1e-3, tau_range=(1e-13, 1e11), per_decade=20,
                       deformation="shear", reference_temperature=20.0) -> xr.Dataset:
    """SBR-like generalized Maxwell material (THEORY.md §11.2) as a Prony Dataset.

    Parameters
    ----------
    modulus_ratio : float or DataArray
        Modulus step E_inf/E_0 = G'(inf)/G'(0) [1] (Table 3).
    m : float or DataArray
        Negative slope of the spectrum's flank [1] (Table 3).
    equilibrium_modulus : float or DataArray
        Rubbery plateau G_e [Pa] (E_e if ``deformation='tensile'``).
    tan_delta_tail : float or DataArray
        Loss factor of the rubbery plateau near 1 rad/s [1].
    tau_g, tau_c : float
        Glassy cut-off and end of the flank [s].
    tau_range : (float, float)
        Range of the log-uniform relaxation-time grid [s].
    per_decade : int
        Prony terms per decade.
    deformation : {'shear', 'tensile'}
        What the moduli are (no conversion is made).
    reference_temperature : float
        Temperature of the master curve [degC].

    Returns
    -------
    xarray.Dataset
        ``relaxation_strength`` over (..., ``relaxation_time``) and
        ``equilibrium_modulus`` over (...), where (...) are the broadcast dims of
        the inputs (for example ``filler`` with its ``sample`` coordinate);
        attrs as in the Prony interface of THEORY.md §11.1.  The frequency range
        attrs span the tau grid (the synthetic curve is exact there).

    Examples
    --------
    >>> material = synthetic_compound(300.0, 0.45, 1.0e6)          # E_inf/E_0, m, E_0 [Pa]
    >>> material.attrs["representation"], material.attrs["deformation"], float(material["m"])
    ('prony', 'shear', 0.45)
    """
    if deformation not in schema.DEFORMATIONS:
        raise ModelError(f"synthetic_compound: deformation={deformation!r}; use 'shear' or 'tensile'.")
    arrays = xr.broadcast(*[_as_da(v, k) for v, k in ((modulus_ratio, "modulus_ratio"), (m, "m"),
                                                       (equilibrium_modulus, "equilibrium_modulus"),
                                                       (tan_delta_tail, "tan_delta_tail"))])
    R, mm, ge, tdt = arrays
    if np.any(R.values <= 1):
        raise ModelError("synthetic_compound: modulus_ratio must exceed 1 (it is E_inf/E_0).")
    if np.any((mm.values <= -1) | (mm.values >= 2)):
        raise ModelError("synthetic_compound: m must lie in (-1, 2) (Table 3 values are 0.36-0.71).")
    if np.any(ge.values <= 0):
        raise ModelError("synthetic_compound: equilibrium_modulus must be positive [Pa].")
    from ..quantity import magnitude

    tau_g, tau_c = (float(magnitude(t, "s", name=k, what="synthetic_compound")) for k, t in
                    (("tau_g", tau_g), ("tau_c", tau_c)))
    lo, hi = np.log10(magnitude(tau_range, "s", name="tau_range", what="synthetic_compound"))
    n_tau = int(round((hi - lo) * per_decade)) + 1
    tau = np.logspace(lo, hi, n_tau)
    g = synthetic_spectrum(tau, R.values, mm.values, ge.values, tan_delta_tail=tdt.values,
                           tau_g=tau_g, tau_c=tau_c)
    dims = R.dims
    coords = {k: v for k, v in R.coords.items()}
    coords["relaxation_time"] = ("relaxation_time", tau, {"units": "s", "long_name": schema.VARIABLES["relaxation_time"][1]})
    ds = xr.Dataset(
        {
            "relaxation_strength": (dims + ("relaxation_time",), g),
            "equilibrium_modulus": (dims, ge.values.copy()),
            "modulus_ratio": (dims, R.values.copy()),
            "m": (dims, mm.values.copy()),
        },
        coords=coords,
        attrs={
            "representation": "prony",
            "deformation": deformation,
            "reference_temperature": schema.check_parameter("reference_temperature", reference_temperature,
                                                            what="synthetic_compound", scalar=True),
            "frequency_min": float(1.0 / (2 * np.pi * tau[-1])),
            "frequency_max": float(1.0 / (2 * np.pi * tau[0])),
            "source": "synthetic_compound (THEORY.md §11.2)",
        },
    )
    ds = schema.annotate(ds)
    return schema.add_provenance(ds, "dma.synthetic_compound", parameters={
        "tan_delta_tail": tdt.values, "tau_g": tau_g, "tau_c": tau_c, "tau_range": list(tau_range),
        "per_decade": per_decade})


#: Table 3 of the chapter (THEORY.md §0.1), used when fricxr.datasets is unavailable


def _table3():
    from ..datasets import load

    return load("busse2010_materials")


def busse2010_series(*, modulus_ratio="tsweep", unfilled_modulus=0.8e6, filler_density=2.0,
                     rubber_density=0.94, **kwargs) -> xr.Dataset:
    """Synthetic S0K-S8K compound series (THEORY.md §11.2 with the Table 3 values).

    The rubbery plateau of each compound is reinforced with the Guth-Gold law
    G_e = G_e0 (1 + 2.5 phi + 14.1 phi^2), phi the silica volume fraction from
    the phr content and the densities; the glassy modulus is G_e * E_inf/E_0.
    This is an assumption for tests and demos (the chapter prints no moduli):
    it makes filled compounds stiffer at low frequency, as the chapter reports.

    Parameters
    ----------
    modulus_ratio : {'tsweep', 'fsweep'}
        Which Table 3 estimate of E_inf/E_0 to use (A12; default T-sweep).
    unfilled_modulus : float
        G_e of the unfilled compound [Pa].
    filler_density, rubber_density : float
        Densities [g/cm^3] for the volume fraction.
    **kwargs
        Passed to :func:`synthetic_compound`.

    Returns
    -------
    xarray.Dataset
        Prony Dataset over ``filler`` (with ``sample``), also holding
        ``modulus_ratio``, ``m`` and the printed ``n`` (A13).

    Examples
    --------
    >>> series = busse2010_series()
    >>> series["sample"].values.tolist()
    ['S0K', 'S2K', 'S4K', 'S6K', 'S8K']
    """
    if modulus_ratio not in ("tsweep", "fsweep"):
        raise ModelError(f"busse2010_series: modulus_ratio={modulus_ratio!r}; use 'tsweep' or 'fsweep' (A12).")
    table = _table3()
    phr = table["filler"]
    phi = (phr / filler_density) / (100.0 / rubber_density + phr / filler_density)
    ge = (unfilled_modulus * (1.0 + 2.5 * phi + 14.1 * phi**2)).rename("equilibrium_modulus")
    ge.attrs = {"units": "Pa"}   # a modulus (the arithmetic kept the filler coordinate's 'phr')
    ds = synthetic_compound(table[f"modulus_ratio_{modulus_ratio}"], table["m"], ge, **kwargs)
    ds["n"] = table["n"].astype(float)
    ds = schema.annotate(ds)
    ds.attrs["modulus_ratio_source"] = modulus_ratio
    ds.attrs["equilibrium_modulus_model"] = f"Guth-Gold, G_e0 = {unfilled_modulus} Pa"
    return ds
