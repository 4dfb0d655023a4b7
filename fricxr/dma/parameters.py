"""Material parameters of the DMA stage: E_inf/E_0, m, n, and the characterised material (THEORY.md §3.3, §3.4).

:func:`characterise` attaches ``modulus_ratio``, ``m`` and ``n`` to the Prony
material the DMA stage produces, each with ``attrs["source"]`` saying how it
was obtained, so that the friction fit and simulation read them from there.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, FricxrError, SchemaError
from ..flags import Flags
from .common import conform_input, log10_positive, modulus_symbol
from .representations import REPRESENTATIONS, evaluate

#: flags of the material parameters (``parameter_flag`` of :func:`characterise`)
PARAMETER_FLAGS = Flags("parameter_flag", "DMA material-parameter flags",
                        ("no_glassy_plateau", "m_outside_range", "n_outside_range", "no_flank_window"))

#: a glassy plateau rises by less than this per decade of frequency at the high-frequency end [decades/decade]
PLATEAU_SLOPE = 0.1


def _end_slope(log_f, log_s, decades=1.0):
    """Least-squares slope of log G' over the last ``decades`` of finite data (NaN with fewer than 2 points)."""
    ok = np.isfinite(log_f) & np.isfinite(log_s)
    x, y = log_f[ok], log_s[ok]
    if x.size < 2:
        return np.nan
    sel = x >= x.max() - decades
    if sel.sum() < 2:
        sel = np.argsort(x)[-2:]
    return float(np.polyfit(x[sel], y[sel], 1)[0])


def _master_ratio(s, log_f):
    def ends(v):
        ok = np.isfinite(v) & (v > 0)
        return v[ok][-1] / v[ok][0] if ok.sum() >= 2 else np.nan

    def slope(v):
        return _end_slope(log_f, log10_positive(v))

    r = xr.apply_ufunc(ends, s, input_core_dims=[["frequency"]], vectorize=True)
    return r, xr.apply_ufunc(slope, s, input_core_dims=[["frequency"]], vectorize=True)


def modulus_ratio(data, *, frequency=None) -> xr.DataArray:
    """E_inf/E_0 = G'_inf/G'_0 (THEORY.md §3.3).

    * T-sweep / DMA sweep (has ``temperature``): G' at the lowest over G' at
      the highest temperature, at the test frequency nearest ``frequency``
      [Hz] (default: the frequency nearest 1 Hz).
    * master curve: G' at the highest over G' at the lowest reduced frequency.
    * representation (Prony/polynomial): the same at frequency_max/frequency_min.

    Returns
    -------
    xarray.DataArray
        ``modulus_ratio`` over the case dims with the boolean coordinate
        ``no_glassy_plateau``: True (with a DataQualityWarning) where G' still
        rises by more than 0.1 decade per decade of frequency at the
        high-frequency (cold) end, so the ratio is only a lower bound.

    Examples
    --------
    >>> import fricxr
    >>> material = fricxr.dma.synthetic_compound(300.0, 0.45)
    >>> round(float(fricxr.dma.modulus_ratio(material)))
    300
    """
    if isinstance(data, xr.Dataset) and data.attrs.get("representation") in REPRESENTATIONS:
        fmin, fmax = float(data.attrs["frequency_min"]), float(data.attrs["frequency_max"])
        ev = evaluate(data, [fmin, fmax / 10.0, fmax])
        s = ev["storage_modulus"]
        r = s.isel(frequency=-1, drop=True) / s.isel(frequency=0, drop=True)
        slope = np.log10(s.isel(frequency=-1, drop=True) / s.isel(frequency=1, drop=True))
        method = "representation: G'(f_max)/G'(f_min)"
    elif isinstance(data, xr.Dataset) and "temperature" in data.dims:
        data = conform_input(data, "dma_sweep", "modulus_ratio")
        f0 = 1.0 if frequency is None else float(frequency)
        if not (np.isfinite(f0) and f0 > 0):
            raise SchemaError(f"modulus_ratio: frequency={frequency!r}; give a positive test frequency [Hz].")
        s = data["storage_modulus"].sel(frequency=f0, method="nearest").sortby("temperature")
        r = s.isel(temperature=0, drop=True) / s.isel(temperature=-1, drop=True)
        # a glassy plateau: the coldest two isotherms differ by less than the plateau criterion
        slope = np.abs(np.log10(s.isel(temperature=0, drop=True) / s.isel(temperature=1, drop=True)))
        method = f"T-sweep: G'(T_min)/G'(T_max) at {float(s['frequency']):.4g} Hz"
        r, slope = r.drop_vars("frequency", errors="ignore"), slope.drop_vars("frequency", errors="ignore")
    elif isinstance(data, xr.Dataset):
        data = conform_input(data, "master_curve", "modulus_ratio")
        r, slope = _master_ratio(data["storage_modulus"], np.log10(data["frequency"].values))
        method = "master curve: G'(f_max)/G'(f_min)"
    else:
        raise SchemaError("modulus_ratio: expected a DMA sweep, master curve or representation Dataset.")
    no_plateau = ~(np.abs(slope) < PLATEAU_SLOPE)
    sym = modulus_symbol(data)
    if bool(no_plateau.any()):
        warnings.warn(
            f"modulus_ratio: {sym}' still rises at the high-frequency (cold) end "
            f"(by {np.round(np.atleast_1d(slope.values), 2).tolist()} decades per decade; a glassy plateau rises by "
            f"< {PLATEAU_SLOPE}): no glassy plateau was measured, so {sym}_inf/{sym}_0 is only a lower bound "
            "(flag no_glassy_plateau). Extend the sweep to colder temperatures or higher frequencies.",
            DataQualityWarning, stacklevel=2)
    r = schema.set_attrs(r.rename("modulus_ratio"), "modulus_ratio", method=method)
    r.attrs["long_name"] = f"modulus step {sym}_inf/{sym}_0"
    r = r.assign_coords(no_glassy_plateau=no_plateau.astype(bool).variable)
    r["no_glassy_plateau"].attrs = {"long_name": "no glassy plateau in the data (ratio is a lower bound)"}
    return r


def characterise(material, master=None, *, spectrum_window=None, width=1.0, spectrum=None) -> xr.Dataset:
    """The Prony material with its E_inf/E_0, m and n attached (THEORY.md §3.3, §3.4).

    Parameters
    ----------
    material : xarray.Dataset
        Prony material (from :func:`fricxr.dma.fit_prony` or
        :func:`fricxr.dma.synthetic_compound`), optionally over case dims.
    master : xarray.Dataset, optional
        The master curve it was fitted to.  When given, E_inf/E_0 and the
        relaxation spectrum come from the data; otherwise from the material.
    spectrum_window : (float, float), optional
        Flank window of the spectrum slope [s] (default: found automatically).
    width : float
        Width of the sliding windows of the spectrum slope [decades].
    spectrum : xarray.Dataset, optional
        The relaxation spectrum of ``master`` (or of the material) when it is already
        at hand (:func:`fricxr.dma.relaxation_spectrum`); computed otherwise.

    Returns
    -------
    xarray.Dataset
        ``material`` with data variables ``modulus_ratio``, ``m`` and ``n``
        (over the case dims), each with ``attrs["source"]``, and
        ``parameter_flag`` (``no_glassy_plateau``, ``m_outside_range``,
        ``n_outside_range``, ``no_flank_window``).  Where m cannot be found
        it is NaN, flagged and ``m.attrs["message"]`` says why.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> master = fricxr.dma.master_curve(sweeps, fricxr.dma.shift_factors(sweeps, 20.0))
    >>> material = fricxr.dma.characterise(fricxr.dma.fit_prony(master), master)
    >>> round(float(material["m"]), 2), round(float(material["n"]), 2), int(material["parameter_flag"])
    (0.73, 0.21, 0)
    """
    from .spectrum import adhesion_exponent, relaxation_spectrum, spectrum_slope

    material = conform_input(material, "prony", "characterise")
    basis = material if master is None else conform_input(master, "master_curve", "characterise")
    what = "the Prony material" if master is None else "the master curve"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ratio = modulus_ratio(basis)
        spectrum = relaxation_spectrum(basis) if spectrum is None else spectrum
        try:
            m = spectrum_slope(spectrum, window=spectrum_window, width=width)
            message = ""
        except FricxrError as exc:
            template = spectrum["relaxation_spectrum"].isel(relaxation_time=0, drop=True)
            m = schema.set_attrs(xr.full_like(template, np.nan).rename("m"), "m")
            message = str(exc)
        n = adhesion_exponent(m)
    for w in caught:
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    flag = xr.zeros_like(ratio.drop_vars("no_glassy_plateau"), dtype=np.int32)
    flag = flag + PARAMETER_FLAGS.bit("no_glassy_plateau") * ratio["no_glassy_plateau"].astype(np.int32)
    for name, coord in (("m_outside_range", "outside_range"), ("n_outside_range", "outside_range")):
        src = m if name.startswith("m") else n
        if coord in src.coords:
            flag = flag + PARAMETER_FLAGS.bit(name) * src[coord].astype(np.int32)
    flag = flag + PARAMETER_FLAGS.bit("no_flank_window") * np.isnan(m).astype(np.int32)
    out = material.copy()
    for da in (ratio, m, n):
        out[da.name] = da.reset_coords(drop=True)
    out["modulus_ratio"].attrs["source"] = f"fricxr.dma.modulus_ratio of {what} ({ratio.attrs['method']})"
    out["m"].attrs["source"] = (f"fricxr.dma.spectrum_slope of the Williams-Ferry spectrum of {what}"
                                + (f"; not found: {message}" if message else ""))
    if message:
        out["m"].attrs["message"] = message
    out["n"].attrs["source"] = "n = (1 - m)/(2 - m) from m (THEORY.md §3.4, Eq. 17)"
    out = PARAMETER_FLAGS.attach(out, flag.reset_coords(drop=True))
    return schema.add_provenance(out, "dma.characterise", parameters={"spectrum_window": spectrum_window, "width": width,
                                                                   "from_master_curve": master is not None})


__all__ = ["modulus_ratio", "characterise", "PARAMETER_FLAGS", "PLATEAU_SLOPE"]
