"""μ(v) bands from the uncertainties of the inputs: sampled propagation (THEORY.md §17).

:func:`propagate` draws every selected source (:mod:`fricxr.uncertainty.sources`)
along a ``draw`` dim, evaluates :func:`fricxr.friction.simulate` or
:func:`fricxr.friction.persson` ONCE over that dim (the engines broadcast; the
central value is entry 0 of the same call, so that with zero uncertainty the band
is the central value bit for bit) and reduces the draws to quantiles.
:func:`variance_shares` repeats the run with one source at a time.
"""

from __future__ import annotations

import numbers
import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import FricxrTypeError, ModelError
from .sources import DRAW, SOURCES, _check_prony, draw_level, draw_material, draw_parameters, draw_surface

__all__ = ["propagate", "variance_shares", "band", "level_route", "QUANTILES", "LEVELS", "THEORIES"]

#: the quantiles every result carries (central 68 % and 95 % bands and the median)
QUANTILES = (0.025, 0.16, 0.5, 0.84, 0.975)
#: two-sided band levels -> (lower, upper) quantile
LEVELS = {0.68: (0.16, 0.84), 0.95: (0.025, 0.975)}
#: theory -> (engine name, output variable, sources it can use)
THEORIES = {"dik": ("friction.simulate", "mu", SOURCES), "persson": ("friction.persson", "mu_visc", ("dma", "surface"))}


# --------------------------------------------------------------------------
# input checks (the engines check everything they receive)
# --------------------------------------------------------------------------

def _check_int(name, value, low):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise FricxrTypeError(f"propagate: {name}={value!r}: must be an integer (e.g. {name}={max(low, 200)}).")
    if value < low:
        raise ModelError(f"propagate: {name}={value}: must be at least {low}.")
    return int(value)


def _check_sources(sources, theory):
    if theory not in THEORIES:
        raise ModelError(f"propagate: theory={theory!r}: use one of {sorted(THEORIES)}.")
    usable = THEORIES[theory][2]
    if sources == "all" or sources is None:
        return tuple(usable)
    chosen = (sources,) if isinstance(sources, str) else tuple(sources)
    bad = [s for s in chosen if s not in usable]
    if bad:
        raise ModelError(f"propagate: sources {bad} are not sources of theory={theory!r}; choose from {list(usable)} "
                         "or 'all'.")
    if not chosen:
        raise ModelError("propagate: sources is empty; name at least one of " f"{list(usable)} (or 'all').")
    return tuple(s for s in usable if s in chosen)


def _generators(seed):
    """One independent stream per source, the same whichever sources are selected."""
    seq = np.random.SeedSequence(seed)
    return dict(zip(SOURCES, (np.random.default_rng(s) for s in seq.spawn(len(SOURCES)))))


# --------------------------------------------------------------------------
# the inputs over draw
# --------------------------------------------------------------------------

def _parameters(parameters, draws, rng, use):
    if parameters is None:
        return {}
    if isinstance(parameters, dict):
        parameters = xr.Dataset({k: xr.DataArray(v) if not isinstance(v, xr.DataArray) else v
                                 for k, v in parameters.items()})
    if not isinstance(parameters, xr.Dataset):
        raise FricxrTypeError("propagate: parameters must be a fricxr.friction.fit result, a Dataset or a dict of "
                              f"b [, tau0, vc]; got {type(parameters).__name__}.")
    if use:
        out = draw_parameters(parameters, draws, rng)
    else:   # central values only: the same draws with zero standard errors
        plain = parameters[[k for k in ("b", "tau0", "log10_vc", "vc") if k in parameters]]
        out = draw_parameters(plain.assign_attrs(parameters.attrs), draws, rng)
    for k in ("modulus_ratio", "n"):   # the fit's adhesion constants, unless given to the engine
        if k in parameters and "tau0" in out:
            out[k] = parameters[k]
    return out


def _option(engine_kwargs, name):
    if not isinstance(engine_kwargs, dict):
        raise FricxrTypeError(f"level_route: engine_kwargs must be a dict of the engine's keywords, got "
                              f"{type(engine_kwargs).__name__}.")
    options = engine_kwargs.get("options")
    if name in engine_kwargs:
        return engine_kwargs[name]
    return options.get(name) if isinstance(options, dict) else getattr(options, name, None)


def _scalar_pressure(pressure):
    """The nominal pressure [Pa] as a float when it is one value, else None."""
    from ..quantity import magnitude

    if isinstance(pressure, xr.DataArray) and pressure.ndim:
        return None
    p = magnitude(pressure, "Pa", name="pressure", what="propagate")
    return float(p) if np.ndim(p) == 0 else None


def level_route(pressure, engine_kwargs, material=None):
    """How the DMA level enters: ``'pressure'`` (one modulus table) or ``'material'`` (a table per draw).

    Both theories depend on the moduli and the nominal pressure only through E/σ0 (and
    τ0/σ0 for adhesion), so E·exp(ε) at σ0 is the same run as E at σ0·exp(−ε) with
    τ0·exp(−ε) (the two routes agree to 1e-12 in the tests).  The flash temperature (absolute heat),
    strain softening, a user's closure, several pressures at once and a drawn frequency shift
    (``log_aT_stderr`` in ``material``) take the material route.
    """
    if _option(engine_kwargs, "flash_temperature") or _option(engine_kwargs, "strain_softening") is not None:
        return "material"
    if material is not None and not isinstance(material, xr.Dataset):
        raise FricxrTypeError(f"propagate: material must be an xarray Dataset, got {type(material).__name__}.")
    if material is not None and "log_aT_stderr" in material and np.any(
            np.nan_to_num(np.asarray(material["log_aT_stderr"].values, float)) > 0):
        return "material"       # a shift of the frequency axis is no change of E/sigma0
    if callable(_option(engine_kwargs, "closure")) or _scalar_pressure(pressure) is None:
        return "material"
    tau0 = engine_kwargs.get("tau0")
    if tau0 is not None and not isinstance(tau0, xr.DataArray) and np.ndim(tau0) != 0:
        return "material"
    return "pressure"


def predrawn(obj):
    """Whether an input already carries its draws (a bootstrap result of :mod:`fricxr.uncertainty.bootstrap`)."""
    return isinstance(obj, xr.Dataset) and DRAW in obj.dims


def _as_drawn(obj, draws, what, use):
    """A pre-drawn input as it enters the engine: all its draws when its source is drawn, else its entry 0."""
    extra = [v for v in ("log_aT_draws",) if v in obj]
    if not use:
        return obj.drop_vars(extra).isel({DRAW: 0}, drop=True)
    if obj.sizes[DRAW] != draws + 1:
        raise ModelError(f"propagate: the {what} carries {obj.sizes[DRAW]} entries along 'draw' (central + "
                         f"{obj.sizes[DRAW] - 1} resampled); pass draws={obj.sizes[DRAW] - 1} or resample with "
                         f"draws={draws}.")
    return obj.drop_vars(extra)


def _inputs(material, surface, parameters, draws, chosen, gens, route):
    mat, level = material, None
    if predrawn(material):
        mat = _as_drawn(material, draws, "material", "dma" in chosen)
    elif "dma" in chosen:
        if route == "material":
            _check_prony(material)
            mat = draw_material(material, draws, gens["dma"])
        else:
            level = draw_level(material, draws, gens["dma"])
    if predrawn(surface) and ("surface" in chosen or _is_psd(surface)):
        surf = _as_drawn(surface, draws, "surface", "surface" in chosen)
    elif predrawn(surface):   # descriptors at their central entry, constant along draw
        surf = draw_surface(_no_stderr(_as_drawn(surface, draws, "surface", False)), draws, gens["surface"])
    elif _is_psd(surface):     # Persson on a measured PSD: no descriptors to draw
        surf = surface
    else:
        surf = draw_surface(surface if "surface" in chosen else _no_stderr(surface), draws, gens["surface"])
    params = _parameters(parameters, draws, gens["parameters"], "parameters" in chosen)
    return mat, surf, params, level


def _methods(chosen, material, surface):
    """How each selected input source is drawn (for attrs and provenance)."""
    out = {}
    if "dma" in chosen:
        out["dma"] = material.attrs.get("uncertainty_method", "bootstrap") if predrawn(material) else (
            "level (and frequency shift) from stored standard deviations")
    if "surface" in chosen:
        out["surface"] = surface.attrs.get("uncertainty_method", "bootstrap") if predrawn(surface) else (
            "descriptor covariance of the bifractal fit")
    return out


def _equivalent(pressure, params, engine_kwargs, level):
    """Pressure and tau0 divided by the level factor (the 'pressure' route of :func:`level_route`)."""
    if level is None:
        return pressure, params, engine_kwargs
    p = xr.DataArray(_scalar_pressure(pressure), attrs={"units": "Pa"}) / level
    params, kw = dict(params), dict(engine_kwargs)
    from ..quantity import magnitude

    for where in (params, kw):
        tau0 = where.get("tau0")
        if isinstance(tau0, xr.DataArray):
            where["tau0"] = (tau0 / level).assign_attrs(tau0.attrs)
        elif tau0 is not None:
            where["tau0"] = (xr.DataArray(float(magnitude(tau0, "Pa", name="tau0", what="propagate"))) / level
                             ).assign_attrs(units="Pa")
    return p.assign_attrs(units="Pa"), params, kw


def _is_psd(surface):
    return isinstance(surface, xr.Dataset) and "psd" in surface.data_vars


def without_uncertainty(chosen, material, surface, parameters):
    """The selected sources whose inputs store no uncertainty (they draw their central value)."""
    from .sources import modulus_level_stderr

    out = []
    if predrawn(material):
        chosen = [c for c in chosen if c != "dma"]
    if predrawn(surface):
        chosen = [c for c in chosen if c != "surface"]
    stored = [modulus_level_stderr(material)] + ([material["log_aT_stderr"]] if "log_aT_stderr" in material else [])
    if "dma" in chosen and not any(np.any(np.nan_to_num(np.asarray(x.values, float)) > 0) for x in stored):
        out.append("dma")
    if "surface" in chosen and (_is_psd(surface) or not any(k.endswith("_stderr") for k in surface.data_vars)):
        out.append("surface")
    if "parameters" in chosen and (parameters is None or not any(
            str(k).endswith("_stderr") for k in (parameters.data_vars if isinstance(parameters, xr.Dataset)
                                                 else parameters))):
        out.append("parameters")
    return out


def _no_stderr(ds):
    return ds.drop_vars([k for k in ds.variables if k.endswith("_stderr") or k == "correlation"])


def _chunked(obj, chunks):
    if chunks is None or not hasattr(obj, "dims") or DRAW not in obj.dims:
        return obj
    return obj.chunk({DRAW: chunks})


def _default_wavenumber(surface):
    """Wavenumbers of the bifractal PSD for Persson's theory [1/m]: a quarter of the roll-off to 2π/1 µm."""
    xi = float(np.nanmax(np.asarray(surface["xi_par"].values, float)))
    return np.logspace(np.log10(0.25 * 2 * np.pi / xi), np.log10(2 * np.pi / 1e-6), 72)


def _evaluate(theory, mat, surf, velocity, pressure, params, chunks, engine_kwargs):
    """One engine call over every draw."""
    from ..friction import persson, simulate

    kw = dict(engine_kwargs)
    if theory == "dik":
        for k, v in params.items():
            kw.setdefault(k, v)
        b = kw.get("b", 1.0)
        if chunks is not None and not (isinstance(b, xr.DataArray) and DRAW in b.dims):
            # the engine resolves surface and material in memory: b carries the chunks along draw
            b = b if isinstance(b, xr.DataArray) else xr.DataArray(float(b), attrs={"units": "1"})
            kw["b"] = b.expand_dims({DRAW: surf.sizes[DRAW]}).copy()
        kw = {k: _chunked(v, chunks) for k, v in kw.items()}
        return simulate(mat, surf, velocity, pressure, **kw)
    from ..surface import bifractal_psd

    q = kw.pop("wavenumber", None)
    psd = surf if _is_psd(surf) else bifractal_psd(surf, _default_wavenumber(surf) if q is None else q)
    return persson(mat, _chunked(psd, chunks), velocity, pressure, **kw)


# --------------------------------------------------------------------------
# the reduction
# --------------------------------------------------------------------------

def _reduce(result, name, draws):
    values = result[name]
    central = values.isel({DRAW: 0}, drop=True)
    sample = values.isel({DRAW: slice(1, None)})
    if sample.chunks is not None:
        sample = sample.chunk({DRAW: -1})
    with warnings.catch_warnings():   # cases the engine masked (and warned about) are NaN in every draw
        warnings.filterwarnings("ignore", "All-NaN slice", RuntimeWarning)
        q = sample.quantile(list(QUANTILES), dim=DRAW).transpose("quantile", ...)
    spread = (sample - central).std(DRAW, ddof=1)   # deviations from the central value: exactly 0 without spread
    out = xr.Dataset({name: schema.set_attrs(central, name) if name in schema.VARIABLES else central,
                      f"{name}_quantile": q.assign_attrs(units="1", long_name=f"quantiles of {name} over the draws"),
                      f"{name}_std": spread.assign_attrs(
                          units="1", long_name=f"standard deviation of {name} over the draws")})
    if "flags" in result:
        flagged = (result["flags"].isel({DRAW: slice(1, None)}) != 0).mean(DRAW)
        out["draw_flagged_fraction"] = flagged.assign_attrs(
            units="1", long_name="fraction of draws whose engine result is flagged")
    out["quantile"].attrs.update(units="1", long_name="quantile over the draws")
    return out.compute()


def propagate(material, surface, velocity, pressure, parameters=None, *, theory="dik", sources="all", draws=200,
              seed=0, chunks=None, **engine_kwargs) -> xr.Dataset:
    """μ(v) with quantiles from the uncertainties of the master curve, the surface and the fit (THEORY.md §17).

    Parameters
    ----------
    material : xarray.Dataset
        Prony material (e.g. of :func:`fricxr.dma.fit_prony`, its fit residuals give the DMA source),
        or one already over ``draw`` (:func:`fricxr.uncertainty.bootstrap_isotherms`): used as drawn.
    surface : xarray.Dataset
        Descriptors (D1, D2, xi_perp, xi_par, lambda2 [m], s) with ``<name>_stderr`` and optionally
        the ``correlation`` of :func:`fricxr.surface.fit_bifractal`, or descriptors / a PSD already
        over ``draw`` (:func:`fricxr.uncertainty.bootstrap_profiles`, ``bootstrap_psd``): used as drawn
        (``draws`` must then be their number of draws).
    velocity : array_like or DataArray
        Sliding velocity [m/s].
    pressure : float or DataArray
        Nominal pressure [Pa].
    parameters : xarray.Dataset or dict, optional
        A :func:`fricxr.friction.fit` result (b, tau0, vc with standard errors and correlations,
        modulus_ratio, n) or plain values (DIK only).
    theory : {'dik', 'persson'}
        The engine: :func:`fricxr.friction.simulate` (output ``mu``) or
        :func:`fricxr.friction.persson` (``mu_visc``, on the bifractal PSD of the drawn descriptors).
    sources : 'all' or sequence of {'dma', 'surface', 'parameters'}
        What is drawn; the others stay at their central values.
    draws : int
        Number of random draws N (>= 2).
    seed : int
        Seed of :class:`numpy.random.SeedSequence`; each source has its own stream.
    chunks : int, optional
        Dask chunk size along ``draw`` (the engines run ``dask="parallelized"``; a
        ``dask.distributed`` client, when one exists, runs the chunks).  None: in memory.
    **engine_kwargs
        Passed to the engine (``temperature``, ``modulus_ratio``, ``n``, ``options``, fields of its
        options; ``wavenumber`` [1/m] of the PSD for Persson).

    Returns
    -------
    xarray.Dataset
        ``mu`` (or ``mu_visc``) at the central inputs, ``<name>_quantile`` over ``quantile``
        (:data:`QUANTILES`), ``<name>_std`` and ``draw_flagged_fraction`` (DIK); attrs
        ``uncertainty_sources``, ``uncertainty_seed``, ``uncertainty_draws`` and provenance.

    Examples
    --------
    >>> import numpy as np, xarray as xr
    >>> from fricxr.datasets import virtual_lab
    >>> mat = virtual_lab.materials().sel(filler=40.0)
    >>> surf = virtual_lab.surfaces().sel(substrate="granite").assign(D2_stderr=0.01)
    >>> res = propagate(mat, surf, [1e-4, 1e-3], 12.3e3, {"b": 7.0}, sources=["surface"], draws=20,
    ...                 temperature=20.0)
    >>> res["mu_quantile"].dims, bool((res["mu_quantile"].sel(quantile=0.025) <= res["mu"]).all())
    (('quantile', 'velocity'), True)
    """
    chosen = _check_sources(sources, theory)
    draws = _check_int("draws", draws, 2)
    seed = _check_int("seed", seed, 0)
    if chunks is not None:
        chunks = _check_int("chunks", chunks, 1)
    if theory == "persson" and parameters is not None:
        raise ModelError("propagate: theory='persson' takes no friction parameters (b, tau0, vc); drop parameters.")
    gens = _generators(seed)
    route = "none" if "dma" not in chosen else (
        "bootstrap" if predrawn(material) else level_route(pressure, engine_kwargs, material))
    mat, surf, params, level = _inputs(material, surface, parameters, draws, chosen, gens, route)
    p, params, kw = _equivalent(pressure, params, engine_kwargs, level)
    result = _evaluate(theory, mat, surf, velocity, p, params, chunks, kw)
    step, name, _ = THEORIES[theory]
    out = _reduce(result, name, draws)
    scheduler = _scheduler() if chunks is not None else "in memory"
    methods = _methods(chosen, material, surface)
    out.attrs.update({k: v for k, v in result.attrs.items() if k in ("model", "reference_temperature", "closure")})
    out.attrs.update(uncertainty_theory=theory, uncertainty_sources=list(chosen), uncertainty_seed=seed,
                     uncertainty_draws=draws, uncertainty_quantiles=list(QUANTILES), uncertainty_scheduler=scheduler,
                     uncertainty_engine=step, uncertainty_dma_route=route,
                     **{f"uncertainty_{k}_method": v for k, v in methods.items()},
                     uncertainty_sources_without_uncertainty=", ".join(
                         without_uncertainty(chosen, material, surface, parameters)) or "none")
    scalar = _scalar_pressure(pressure)
    if scalar is not None:
        out.attrs["pressure"] = scalar
    return schema.add_provenance(out, "uncertainty.propagate", parameters={
        "theory": theory, "sources": list(chosen), "seed": seed, "draws": draws, "chunks": chunks,
        "quantiles": list(QUANTILES), "scheduler": scheduler, "dma_route": route, "methods": methods})


def _scheduler():
    try:
        from distributed import get_client

        return f"dask.distributed ({get_client().scheduler.address})"
    except (ImportError, ValueError):
        return "dask (local threads)"


def band(result, level=0.95):
    """(lower, upper) of a :func:`propagate` result at a two-sided level in :data:`LEVELS`."""
    if level not in LEVELS:
        raise ModelError(f"band: level={level!r}: use one of {sorted(LEVELS)}.")
    if not isinstance(result, xr.Dataset) or "uncertainty_theory" not in result.attrs:
        raise FricxrTypeError(f"band: give the Dataset of fricxr.uncertainty.propagate, got {type(result).__name__}.")
    name = result.attrs.get("uncertainty_theory", "dik")
    var = f"{THEORIES.get(name, THEORIES['dik'])[1]}_quantile"
    lo, hi = LEVELS[level]
    return result[var].sel(quantile=lo, drop=True), result[var].sel(quantile=hi, drop=True)


def variance_shares(material, surface, velocity, pressure, parameters=None, *, theory="dik", sources="all",
                    draws=200, seed=0, **engine_kwargs) -> xr.Dataset:
    """Each source's share of the variance of μ per velocity (one run per source, one with all).

    Arguments as :func:`propagate` (without ``chunks``).

    The draws of a source are the same alone and together (one stream per source from
    ``seed``), so for small independent uncertainties the per-source variances add up
    to the total (``additivity`` ≈ 1; THEORY.md §17.3).

    Returns
    -------
    xarray.Dataset
        ``variance`` over (``source``, ...), ``total_variance``, ``share`` (variance over the
        sum of the per-source variances) and ``additivity`` (that sum over the total) [1].
    """
    chosen = _check_sources(sources, theory)
    name = THEORIES[theory][1]
    kw = dict(parameters=parameters, theory=theory, draws=draws, seed=seed, **engine_kwargs)
    parts = [propagate(material, surface, velocity, pressure, sources=[s], **kw)[f"{name}_std"] ** 2 for s in chosen]
    total = propagate(material, surface, velocity, pressure, sources=list(chosen), **kw)[f"{name}_std"] ** 2
    var = xr.concat(parts, dim=xr.DataArray(list(chosen), dims="source", name="source"))
    summed = var.sum("source")
    out = xr.Dataset({"variance": var.assign_attrs(units="1", long_name=f"variance of {name} from one source"),
                      "total_variance": total.assign_attrs(units="1", long_name=f"variance of {name}, all sources"),
                      "share": (var / summed.where(summed > 0)).assign_attrs(units="1",
                                                                             long_name="share of the variance"),
                      "additivity": (summed / total.where(total > 0)).assign_attrs(
                          units="1", long_name="sum of the per-source variances over the total")})
    out.attrs.update(uncertainty_theory=theory, uncertainty_sources=list(chosen), uncertainty_seed=seed,
                     uncertainty_draws=draws)
    return schema.add_provenance(out, "uncertainty.variance_shares", parameters={
        "theory": theory, "sources": list(chosen), "seed": seed, "draws": draws})
