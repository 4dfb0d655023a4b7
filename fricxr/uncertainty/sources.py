"""Draws from the uncertainty of each input of a friction prediction (THEORY.md §17.2).

Three sources, each a function ``draw_<source>(obj, draws, rng) -> dict of DataArrays``
over a new ``draw`` dim (index 0 is the central value, draws 1 … N the random ones):

* ``parameters``: b, τ0, log10 v_c of a :func:`fricxr.friction.fit` result from a
  multivariate normal with their standard errors and ``correlation``, truncated to
  the parameter bounds (b > 0, τ0 > 0, v_c inside the fit's ``vc_bounds``);
* ``surface``: D1, D2, ξ⊥, ξ∥, λ2 and s from their standard errors (and the
  bifractal fit's ``correlation`` where given), truncated to 2 <= D1 < 3,
  2 < D2 < 3 and positive lengths;
* ``dma``: the level of the master curve, a common factor exp(ε) on every Prony
  strength and the equilibrium modulus (:func:`draw_level`), with ε normal of
  standard deviation the rms relative residual of the Prony fit
  (``fit_residual_storage``, ``fit_residual_loss``), or ``modulus_level_stderr``
  when the material carries it; and, when the material carries ``log_aT_stderr``
  (e.g. :func:`wlf_shift_stderr` of the WLF fit at the test temperature), a shift
  of its frequency axis.

A source without stored uncertainties draws its central value N times.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import FricxrTypeError, ModelError

DRAW = "draw"
#: the sources, in the order their random streams are spawned from the seed
SOURCES = ("dma", "surface", "parameters")
#: descriptors the surface source draws, with their (lower, upper) bounds
DESCRIPTOR_BOUNDS = {"D1": (2.0, 3.0), "D2": (2.0, 3.0), "xi_perp": (0.0, np.inf), "xi_par": (0.0, np.inf),
                     "lambda2": (0.0, np.inf)}
#: the summit parameter s is drawn on its own (no covariance with the HDC fit)
S_BOUNDS = (0.0, np.inf)
_REJECTION_ROUNDS = 50


def _dataset(obj, name, what):
    """``obj`` if it is an xarray Dataset; a FricxrTypeError naming ``name`` otherwise."""
    if not isinstance(obj, xr.Dataset):
        raise FricxrTypeError(f"{what}: {name} must be an xarray Dataset, got {type(obj).__name__}.")
    return obj


def _generator(rng, what="propagate"):
    """``rng`` if it is a numpy Generator (FricxrTypeError otherwise)."""
    if not isinstance(rng, np.random.Generator):
        raise FricxrTypeError(f"{what}: rng must be a numpy.random.Generator (np.random.default_rng(seed)), got "
                              f"{type(rng).__name__}.")
    return rng


def _case_dims(da):
    return [d for d in da.dims if d not in ("parameter", "parameter_2")]


def _mvn(mean, cov, lower, upper, draws, rng):
    """Draws of a truncated multivariate normal per case, by rejection (then clipped).

    ``mean``: (case, k), ``cov``: (case, k, k), bounds (k,).  Returns (draws, case, k);
    NaN covariance entries count as zero (independent) where the diagonal is finite,
    a NaN mean stays NaN.
    """
    mean = np.asarray(mean, float)
    cov = np.where(np.isfinite(cov), cov, 0.0)
    k = mean.shape[-1]
    # a covariance that is not positive definite (rounding) is repaired by its eigenvalues
    w, V = np.linalg.eigh(cov)
    root = V * np.sqrt(np.clip(w, 0.0, None))[..., None, :]
    centre = np.where(np.isfinite(mean), mean, 0.0)
    out = centre + np.einsum("...ij,d...j->d...i", root, rng.standard_normal((draws,) + mean.shape))
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    for _ in range(_REJECTION_ROUNDS):
        bad = np.any((out <= lower) | (out >= upper), axis=-1)
        if not bad.any():
            break
        fresh = centre + np.einsum("...ij,d...j->d...i", root, rng.standard_normal((draws,) + mean.shape))
        out = np.where(bad[..., None], fresh, out)
    span = np.where(np.isfinite(upper - lower), upper - lower, np.abs(centre) + 1.0)
    out = np.clip(out, lower + 1e-9 * span, upper - 1e-9 * span)
    return np.where(np.isfinite(mean), out, np.nan), k


def _stack(central, drawn, dims, coords):
    """Central value (index 0) and the draws along ``draw`` as a DataArray over (draw, *dims)."""
    data = np.concatenate([np.asarray(central, float)[None], drawn], axis=0)
    return xr.DataArray(data, dims=(DRAW, *dims), coords=coords)


def _covariance(ds, names, se_names):
    """(case..., k, k) covariance from standard errors and a ``correlation`` over (parameter, parameter_2)."""
    se = np.stack([np.asarray(ds[s].values if s in ds else np.zeros(ds[names[0]].shape), float) for s in se_names],
                  axis=-1)
    se = np.where(np.isfinite(se), se, 0.0)
    corr = np.broadcast_to(np.eye(len(names)), se.shape + (len(names),)).copy()
    if "correlation" in ds and "parameter" in ds["correlation"].dims:
        labels = [str(p) for p in ds["parameter"].values]
        c = ds["correlation"].transpose(..., "parameter", "parameter_2")
        for i, a in enumerate(names):
            for j, b in enumerate(names):
                if i != j and a in labels and b in labels:
                    corr[..., i, j] = np.asarray(c.isel(parameter=labels.index(a), parameter_2=labels.index(b)).values)
    return se[..., :, None] * corr * se[..., None, :]


def draw_parameters(fitted, draws, rng):
    """b, τ0, v_c over ``draw`` from a fit result's standard errors and correlations (truncated).

    Parameters
    ----------
    fitted : xarray.Dataset
        A :func:`fricxr.friction.fit` result (``b``, ``tau0``, ``log10_vc``, their ``_stderr``,
        ``correlation``), or any Dataset with ``b`` [and ``tau0``, ``vc``]; missing
        standard errors count as zero.  A NaN or zero ``tau0`` is wet friction (no adhesion drawn).
    draws : int
        Number of random draws N (the result has N + 1 entries along ``draw``).
    rng : numpy.random.Generator

    Returns
    -------
    dict
        ``b`` [1], ``tau0`` [Pa], ``vc`` [m/s] (the last two only when ``fitted`` has tau0).
    """
    _generator(rng)
    names = ["b", "tau0", "log10_vc"]
    ds = _dataset(fitted, "parameters", "propagate").copy()
    if "log10_vc" not in ds and "vc" in ds:
        ds["log10_vc"] = np.log10(ds["vc"])
        if "vc_stderr" in ds and "log10_vc_stderr" not in ds:
            ds["log10_vc_stderr"] = ds["vc_stderr"] / (ds["vc"] * np.log(10.0))
    present = [k for k in names if k in ds]
    if "b" not in present:
        raise ModelError("propagate: parameters: no 'b' in the parameters given (a fricxr.friction.fit result "
                         "or a Dataset with b [, tau0, vc]).")
    dims = _case_dims(ds["b"])
    means = xr.broadcast(*[ds[k] for k in present])
    dims = list(means[0].dims)
    mean = np.stack([np.asarray(m.values, float) for m in means], axis=-1)
    cov = _covariance(ds, present, [f"{k}_stderr" for k in present])
    cov = np.broadcast_to(cov, mean.shape + (len(present),)) if cov.shape[:-1] != mean.shape else cov
    vc_bounds = np.log10(np.asarray(fitted.attrs.get("vc_bounds", (1e-12, 1e6)), float))
    bounds = {"b": (0.0, np.inf), "tau0": (0.0, np.inf), "log10_vc": tuple(vc_bounds)}
    lower = [bounds[k][0] for k in present]
    upper = [bounds[k][1] for k in present]
    sample, _ = _mvn(mean, cov, lower, upper, draws, rng)
    coords = {k: v for k, v in means[0].coords.items() if set(v.dims) <= set(dims)}
    out = {}
    for i, k in enumerate(present):
        da = _stack(mean[..., i], sample[..., i], dims, coords)
        out["vc" if k == "log10_vc" else k] = 10.0 ** da if k == "log10_vc" else da
    if "tau0" in out:
        wet = ~(np.isfinite(out["tau0"].isel({DRAW: 0})) & (out["tau0"].isel({DRAW: 0}) > 0))
        if bool(wet.all()):
            out.pop("tau0"), out.pop("vc", None)
    out["b"].attrs["units"] = "1"
    if "tau0" in out:
        out["tau0"].attrs["units"] = "Pa"
        out["vc"].attrs["units"] = "m/s"
    return out


def draw_surface(descriptors, draws, rng):
    """Descriptors over ``draw`` from their standard errors (and the bifractal ``correlation``).

    Parameters
    ----------
    descriptors : xarray.Dataset
        D1, D2, xi_perp, xi_par, lambda2 [m] (and s) with optional ``<name>_stderr`` and a
        ``correlation`` over (parameter, parameter_2) as :func:`fricxr.surface.fit_bifractal`
        stores it.  Other variables (sigma_hd, z_max) are kept at their values.
    draws : int
    rng : numpy.random.Generator

    Returns
    -------
    xarray.Dataset
        The descriptors with a ``draw`` dim on the drawn variables.
    """
    _generator(rng)
    names = [k for k in DESCRIPTOR_BOUNDS if k in _dataset(descriptors, "surface", "propagate")]
    if len(names) < 5:
        raise ModelError(f"propagate: surface: needs D1, D2, xi_perp, xi_par, lambda2; got {sorted(descriptors)}.")
    means = xr.broadcast(*[descriptors[k] for k in names])
    dims = list(means[0].dims)
    mean = np.stack([np.asarray(m.values, float) for m in means], axis=-1)
    cov = _covariance(descriptors, names, [f"{k}_stderr" for k in names])
    sample, _ = _mvn(mean, cov, [DESCRIPTOR_BOUNDS[k][0] for k in names], [DESCRIPTOR_BOUNDS[k][1] for k in names],
                     draws, rng)
    coords = {k: v for k, v in means[0].coords.items() if set(v.dims) <= set(dims)}
    keep = [k for k in descriptors.data_vars if k in names or k in ("s", "sigma_hd", "z_max")]
    out = descriptors[keep].copy()
    for i, k in enumerate(names):
        out[k] = _stack(mean[..., i], sample[..., i], dims, coords).assign_attrs(descriptors[k].attrs)
    if "s" in descriptors:
        s = descriptors["s"]
        se = descriptors["s_stderr"].broadcast_like(s) if "s_stderr" in descriptors else xr.zeros_like(s)
        m, v = np.asarray(s.values, float), np.asarray(se.values, float)
        drawn, _ = _mvn(m[..., None], (np.where(np.isfinite(v), v, 0.0) ** 2)[..., None, None], [S_BOUNDS[0]],
                        [S_BOUNDS[1]], draws, rng)
        out["s"] = _stack(m, drawn[..., 0], s.dims, s.coords).assign_attrs(s.attrs)
    out.attrs = dict(descriptors.attrs)
    return out


def modulus_level_stderr(material):
    """Standard deviation of the master curve's level [1] (relative), as the DMA source uses it.

    ``modulus_level_stderr`` when the material carries it, else the rms of the Prony fit's
    relative residuals (``fit_residual_storage``, ``fit_residual_loss`` over ``frequency_band``),
    else 0 (no stored uncertainty).
    """
    if "modulus_level_stderr" in _dataset(material, "material", "propagate"):
        return material["modulus_level_stderr"].astype(float)
    parts = [material[k] ** 2 for k in ("fit_residual_storage", "fit_residual_loss") if k in material]
    if not parts:
        return xr.DataArray(0.0)
    mean_sq = sum(p.mean("frequency_band") if "frequency_band" in p.dims else p for p in parts) / len(parts)
    return np.sqrt(mean_sq)


def draw_level(material, draws, rng):
    """The factor exp(ε) on the moduli of each compound over ``draw`` (entry 0: 1) [1].

    ε is normal with the standard deviation of :func:`modulus_level_stderr`.
    """
    _generator(rng)
    sigma = modulus_level_stderr(material)
    sd = np.asarray(sigma.values, float)
    eps = np.where(np.isfinite(sd), sd, 0.0) * rng.standard_normal((draws,) + sd.shape)
    coords = {k: v for k, v in sigma.coords.items() if set(v.dims) <= set(sigma.dims)}
    return _stack(np.ones(sd.shape), np.exp(eps), sigma.dims, coords).assign_attrs(units="1")


def wlf_shift_stderr(wlf, temperature):
    """Standard deviation of the WLF log10 a_T at ``temperature`` from a :func:`fricxr.dma.fit_wlf` result [1].

    Delta method on (C1, C2) with their standard errors and correlation:
    log a_T = −C1 ΔT/(C2 + ΔT), ΔT = T − T_ref; 0 at the reference temperature.
    Attach it to a material as ``log_aT_stderr`` to draw the shift (THEORY.md §17.2).

    Parameters
    ----------
    wlf : xarray.Dataset
        ``C1``, ``C2`` [K], their ``_stderr`` and ``correlation``; attrs ``reference_temperature`` [degC].
    temperature : float
        Test temperature [degC].

    Examples
    --------
    >>> import xarray as xr
    >>> w = xr.Dataset({"C1": 3.85, "C2": 91.2, "C1_stderr": 0.0, "C2_stderr": 1.0},
    ...                attrs={"reference_temperature": 20.0})
    >>> float(wlf_shift_stderr(w, 20.0)), round(float(wlf_shift_stderr(w, 0.0)), 5)
    (0.0, 0.01519)
    """
    _dataset(wlf, "wlf", "wlf_shift_stderr")
    if not {"C1", "C2"} <= set(wlf.data_vars) or "reference_temperature" not in wlf.attrs:
        raise ModelError("wlf_shift_stderr: give the Dataset of fricxr.dma.fit_wlf (C1, C2, their stderr and "
                         "attrs['reference_temperature']).")
    from ..rules import numbers

    dT = float(numbers(temperature, "temperature", "wlf_shift_stderr")) - float(wlf.attrs["reference_temperature"])
    c1, c2 = wlf["C1"], wlf["C2"]
    grad = xr.concat([-dT / (c2 + dT), c1 * dT / (c2 + dT) ** 2], dim="parameter").assign_coords(
        parameter=["C1", "C2"]).transpose(..., "parameter")
    cov = _covariance(wlf, ["C1", "C2"], ["C1_stderr", "C2_stderr"])
    g = np.asarray(grad.values, float)
    var = np.einsum("...i,...ij,...j->...", g, cov, g)
    return xr.DataArray(np.sqrt(np.maximum(var, 0.0)), dims=grad.dims[:-1],
                        attrs={"units": "1", "long_name": "standard deviation of log10 a_T at the test temperature"})


def _shifted(strength, delta, *, tau):
    """Prony strengths (..., K) moved along log10 tau by ``delta`` (...) decades (linear weights)."""
    x = np.log10(np.asarray(tau, float))
    g, d = np.broadcast_arrays(np.asarray(strength, float), np.asarray(delta, float)[..., None])
    out = g.reshape(-1, x.size).copy()
    for i, di in enumerate(d.reshape(-1, x.size)[:, 0]):
        if di:
            out[i] = np.interp(x - di, x, out[i], left=0.0, right=0.0)
    return out.reshape(g.shape)


def draw_material(material, draws, rng):
    """The Prony material over ``draw`` with its level drawn (strengths and E_0 times :func:`draw_level`)
    and, when it carries ``log_aT_stderr`` [decades], its frequency axis shifted by a normal δ.

    The shift moves the Prony strengths along log10 τ (τ_i 10^δ, linear weights between the grid
    points: exact in the first moment, smoothing by less than a grid step).

    Parameters
    ----------
    material : xarray.Dataset
        Prony Dataset (``relaxation_strength``, ``equilibrium_modulus``), e.g. of
        :func:`fricxr.dma.fit_prony` (carrying its fit residuals).
    draws : int
    rng : numpy.random.Generator

    Returns
    -------
    xarray.Dataset
    """
    _generator(rng)
    _check_prony(material)
    factor = draw_level(material, draws, rng)
    out = material.copy()
    for k in ("relaxation_strength", "equilibrium_modulus"):
        out[k] = (material[k] * factor).assign_attrs(material[k].attrs)
    if "log_aT_stderr" in material:
        sd = material["log_aT_stderr"].astype(float)
        z = rng.standard_normal((draws,) + sd.shape)
        delta = _stack(np.zeros(sd.shape), np.nan_to_num(np.asarray(sd.values)) * z, sd.dims,
                       {k: v for k, v in sd.coords.items() if set(v.dims) <= set(sd.dims)})
        moved = xr.apply_ufunc(_shifted, out["relaxation_strength"], delta, kwargs={"tau": material["relaxation_time"]},
                               input_core_dims=[["relaxation_time"], []], output_core_dims=[["relaxation_time"]])
        out["relaxation_strength"] = moved.assign_attrs(material["relaxation_strength"].attrs)
        out["frequency_shift"] = delta.assign_attrs(units="1", long_name="drawn error of log10 a_T")
    out.attrs = dict(material.attrs)
    return out


def _check_prony(material):
    _dataset(material, "material", "propagate")
    if "relaxation_strength" not in material or "equilibrium_modulus" not in material:
        raise ModelError("propagate: dma: the material must be a Prony Dataset (relaxation_strength, "
                         "equilibrium_modulus; fricxr.dma.fit_prony) to draw its uncertainty; drop 'dma' from "
                         "sources for a tabulated master curve.")
