"""Resampling sources: the master curve over its isotherms, the surface over its profile lines (THEORY.md §17.2b).

Both functions return the input of the engine with a ``draw`` dim (entry 0: the
fit on all the data, entries 1 … N: the resampled fits), which
:func:`fricxr.uncertainty.propagate` uses as drawn instead of drawing from
standard errors:

* :func:`bootstrap_isotherms` — delete-k jackknife over the isotherms of a DMA
  sweep set: each draw leaves out k isotherms (never the reference, never an
  end, never two neighbours, only where the two neighbours still overlap), redoes
  the shift factors, the master curve and the Prony fit on the central fit's
  relaxation times, and its deviation from the central fit is scaled by
  √((n − k)/k) (n the number of isotherms that can be left out) so that the
  draws carry the jackknife variance.  The shape of the master curve varies, not
  only its level.
* :func:`bootstrap_profiles` / :func:`bootstrap_psd` — the ordinary bootstrap
  over the lines of a profile set (with replacement): the pooled HDC of a draw is
  the pair-count weighted mean of the per-line HDCs with the multiplicities as
  weights (one matrix product for all draws), refitted per draw; the pooled PSD
  likewise (one product).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, ModelError, SchemaError
from .sources import DRAW

__all__ = ["bootstrap_isotherms", "bootstrap_profiles", "bootstrap_psd", "removable_isotherms"]

#: overlap [decades] the two neighbours of a left-out isotherm must keep (on the central shifts)
MIN_NEIGHBOUR_OVERLAP = 1.0
_SUBSET_TRIES = 200


def _check_draws(draws, seed=0):
    if isinstance(draws, bool) or not isinstance(draws, (int, np.integer)) or draws < 2:
        raise ModelError(f"bootstrap: draws={draws!r}: give an integer >= 2 (e.g. draws=50).")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ModelError(f"bootstrap: seed={seed!r}: give a non-negative integer (e.g. seed=0).")
    return int(draws)


# --------------------------------------------------------------------------
# isotherms
# --------------------------------------------------------------------------

def _windows(sweeps, log_aT):
    """(lower, upper) reduced log10 frequency of each isotherm's valid points, over the case dims, on the shifts."""
    logf = np.log10(sweeps["frequency"].values)
    ok = np.isfinite(sweeps["storage_modulus"]) & np.isfinite(sweeps["loss_modulus"])
    ok = ok.transpose(..., "temperature", "frequency").values
    lo = np.where(ok, logf, np.inf).min(-1) + log_aT
    hi = np.where(ok, logf, -np.inf).max(-1) + log_aT
    return lo, hi


def removable_isotherms(sweeps, shifts, reference_temperature, min_overlap=MIN_NEIGHBOUR_OVERLAP):
    """Indices (in temperature order) of the isotherms one draw may leave out.

    Interior isotherms other than the reference whose two neighbours overlap by at least
    ``min_overlap`` decades on the central shifts (for every case), so that a master curve
    without them is still connected.
    """
    temps = sweeps["temperature"].values
    la = shifts["log_aT"].transpose(..., "temperature").values
    lo, hi = _windows(sweeps, la)
    lo, hi = lo.reshape(-1, temps.size), hi.reshape(-1, temps.size)
    ref = int(np.argmin(np.abs(temps - reference_temperature)))
    out = []
    for i in range(1, temps.size - 1):
        overlap = np.minimum(hi[:, i - 1], hi[:, i + 1]) - np.maximum(lo[:, i - 1], lo[:, i + 1])
        if i != ref and np.all(overlap >= min_overlap):
            out.append(i)
    return np.array(out, dtype=int)


def _subsets(candidates, k, draws, rng):
    """``draws`` random k-subsets of ``candidates`` with no two neighbouring isotherms (rejection)."""
    out = []
    for _ in range(draws):
        for _ in range(_SUBSET_TRIES):
            pick = np.sort(rng.choice(candidates, k, replace=False))
            if np.all(np.diff(pick) > 1):
                out.append(pick)
                break
        else:
            raise ModelError(f"bootstrap_isotherms: cannot leave out {k} non-neighbouring isotherms of the "
                             f"{candidates.size} that may go ({candidates.tolist()}); give a smaller leave_out.")
    return out


def _build(sweeps, tref, shift_kw, tau_range, per_decade):
    from .. import dma

    with warnings.catch_warnings():        # left-out isotherms are NaN: 'no_data' is expected here
        warnings.simplefilter("ignore", DataQualityWarning)
        shifts = dma.shift_factors(sweeps, tref, **shift_kw)
        master = dma.master_curve(sweeps, shifts)
        return shifts, dma.fit_prony(master, per_decade=per_decade, tau_range=tau_range)


def _resampled_fits(sweeps, subsets, tref, shift_kw, tau, per_decade):
    """Shift factors and Prony fits of each subset (its isotherms left out), stacked along ``draw`` from 1.

    One draw at a time: :func:`fricxr.dma.shift_factors` works case by case anyway, and dropping the
    isotherms (rather than NaN-padding them as a case dim) keeps each master curve on its own
    reduced frequencies -- about half the cost of the padded route.
    """
    temps = sweeps["temperature"]
    la, strengths, equilibrium = [], [], []
    for pick in subsets:
        keep = np.setdiff1d(np.arange(temps.size), pick)
        shifts, prony = _build(sweeps.isel(temperature=keep), tref, shift_kw, (tau[0], tau[-1]), per_decade)
        if prony.sizes["relaxation_time"] != tau.size or not np.allclose(prony["relaxation_time"].values, tau):
            raise ModelError("bootstrap_isotherms: a resampled Prony fit is not on the central relaxation times.")
        la.append(shifts["log_aT"].reindex(temperature=temps.values))
        strengths.append(prony["relaxation_strength"])
        equilibrium.append(prony["equilibrium_modulus"])
    stack = {"relaxation_strength": xr.concat(strengths, dim=DRAW), "equilibrium_modulus": xr.concat(
        equilibrium, dim=DRAW)}
    return {"log_aT": xr.concat(la, dim=DRAW)}, stack


def bootstrap_isotherms(sweeps, reference_temperature, *, draws=50, seed=0, leave_out=None,
                        min_overlap=MIN_NEIGHBOUR_OVERLAP, per_decade=2.0, **shift_kw) -> xr.Dataset:
    """The Prony material over ``draw`` from a delete-k jackknife over the isotherms (THEORY.md §17.2b).

    Parameters
    ----------
    sweeps : xarray.Dataset
        DMA sweep set (``storage_modulus``, ``loss_modulus`` over ``temperature`` [degC],
        ``frequency`` [Hz]), one compound or several along a case dim (left out together).
    reference_temperature : float
        T_ref [degC] of the master curve (an isotherm of the set: it is never left out).
    draws : int
        Number N of resampled fits (the result has N + 1 entries along ``draw``).
    seed : int
        Seed of the choice of the left-out isotherms.
    leave_out : int, optional
        k isotherms left out per draw; default a quarter of those that may go (at least 1).
    min_overlap : float
        Overlap [decades] the neighbours of a left-out isotherm must keep on the central shifts.
    per_decade : float
        Relaxation times per decade of the Prony fits (all on the central fit's grid).
    **shift_kw
        Passed to :func:`fricxr.dma.shift_factors` (``vertical``, ``quantities``, ``refine``;
        default ``refine=False``).

    Returns
    -------
    xarray.Dataset
        The Prony material (``relaxation_strength`` over (``draw``, ..., ``relaxation_time``),
        ``equilibrium_modulus``), entry 0 the fit on every isotherm; ``log_aT_draws`` [1] over
        (``draw``, ..., ``temperature``) (the shifts, scaled the same way); attrs
        ``uncertainty_method``, ``bootstrap_leave_out``, ``bootstrap_removable``,
        ``bootstrap_scale`` (√((n − k)/k)), ``bootstrap_clipped`` (fraction of strengths
        clipped at 0 after scaling) and ``bootstrap_seed``.
    """
    draws = _check_draws(draws, seed)
    if not isinstance(sweeps, xr.Dataset):
        raise SchemaError(f"bootstrap_isotherms: expected a DMA sweep Dataset, got {type(sweeps).__name__}.")
    sweeps = schema.conform(sweeps, "dma_sweep")
    shift_kw.setdefault("refine", False)
    tref = float(schema.check_parameter("temperature", reference_temperature, what="bootstrap_isotherms",
                                        scalar=True))
    order = np.argsort(sweeps["temperature"].values)
    sweeps = sweeps.isel(temperature=order)
    shifts0, prony0 = _build(sweeps, tref, shift_kw, None, per_decade)
    candidates = removable_isotherms(sweeps, shifts0, tref, min_overlap)
    if candidates.size < 2:
        raise ModelError(f"bootstrap_isotherms: only {candidates.size} isotherm(s) can be left out (interior, not "
                         f"the reference, neighbours overlapping by >= {min_overlap} decades); the set is too "
                         "sparse to resample — lower min_overlap or use the level source (modulus_level_stderr).")
    k = max(1, candidates.size // 4) if leave_out is None else int(leave_out)
    if not 1 <= k < candidates.size:
        raise ModelError(f"bootstrap_isotherms: leave_out={leave_out!r}: give 1 <= k < {candidates.size} "
                         "(the isotherms that may be left out).")
    rng = np.random.default_rng(seed)
    subsets = _subsets(candidates, k, draws, rng)
    tau = prony0["relaxation_time"].values
    shifts, prony = _resampled_fits(sweeps, subsets, tref, shift_kw, tau, per_decade)
    scale = math.sqrt((candidates.size - k) / k)
    out = prony0.copy()
    for name in ("relaxation_strength", "equilibrium_modulus"):
        central = prony0[name]
        drawn = prony[name].transpose(DRAW, *central.dims).values
        moved = central.values + scale * (drawn - central.values)
        if name == "relaxation_strength":
            clipped = float(np.mean(moved < 0))
        values = np.concatenate([central.values[None], np.clip(moved, 0.0, None)])
        out[name] = xr.DataArray(values, dims=(DRAW, *central.dims), coords=central.coords, attrs=central.attrs)
    la0 = shifts0["log_aT"]
    drawn = shifts["log_aT"].transpose(DRAW, *la0.dims).values
    la = np.concatenate([la0.values[None], la0.values + scale * (drawn - la0.values)])
    out["log_aT_draws"] = xr.DataArray(la, dims=(DRAW, *la0.dims), coords=la0.coords,
                                       attrs={"units": "1", "long_name": "log10 a_T of each draw"})
    out = out.drop_vars([v for v in out.data_vars if v.startswith("fit_residual")] +
                        [c for c in out.coords if c == "frequency_band"])
    out.attrs.update(uncertainty_method="bootstrap over isotherms (delete-k jackknife)", bootstrap_leave_out=k,
                     bootstrap_removable=candidates.size, bootstrap_scale=scale, bootstrap_seed=int(seed),
                     bootstrap_clipped=clipped)
    return schema.add_provenance(out, "uncertainty.bootstrap_isotherms", parameters={
        "reference_temperature": tref, "draws": draws, "seed": int(seed), "leave_out": k,
        "min_overlap": min_overlap, "per_decade": per_decade,
        "shift_options": {k_: v for k_, v in shift_kw.items() if isinstance(v, (bool, int, float, str))}})


# --------------------------------------------------------------------------
# profile lines
# --------------------------------------------------------------------------

def _line_dim(height, dim):
    if dim not in height.dims:
        raise SchemaError(f"bootstrap: the profiles have no {dim!r} dim (dims {height.dims}); give several lines "
                          "along 'line' (or dim='y' for the rows of a map).")
    if height.sizes[dim] < 2:
        raise SchemaError(f"bootstrap: {height.sizes[dim]} profile line along {dim!r}: at least 2 are needed.")
    return height.sizes[dim]


def line_weights(n_lines, draws, seed, dim="line"):
    """Multiplicities of the lines over (``draw``, ``dim``): entry 0 all ones, then multinomial (N lines of N)."""
    rng = np.random.default_rng(seed)
    w = np.ones((draws + 1, n_lines))
    w[1:] = rng.multinomial(n_lines, np.full(n_lines, 1.0 / n_lines), size=draws)
    return xr.DataArray(w, dims=(DRAW, dim))


def _pooled(per_line, counts, weights, dim):
    """Σ w S / Σ w N over ``dim`` with S = value·N (the pair-count pooling of hdc/psd), one product."""
    sums = (per_line * counts).fillna(0.0)
    return xr.dot(weights, sums, dim=dim) / xr.dot(weights, counts.fillna(0.0), dim=dim)


def bootstrap_profiles(profiles, *, draws=50, seed=0, dim="line", fit_options=None) -> xr.Dataset:
    """Surface descriptors over ``draw`` from a bootstrap over the profile lines (THEORY.md §17.2b).

    Parameters
    ----------
    profiles : xarray.Dataset
        A profile set (``height`` over ``x`` and ``dim``), levelled here as
        :func:`fricxr.pipeline.surface_stage` does; a map's rows with ``dim='y'``.
    draws : int
        Number N of resampled sets (N + 1 entries along ``draw``; entry 0 all lines).
    seed : int
        Seed of the multiplicities (:func:`line_weights`); the same seed gives the same
        resampled sets in :func:`bootstrap_psd`.
    dim : str
        The dim of the lines.
    fit_options : dict, optional
        ``lag_min``, ``lag_max`` [m] of :func:`fricxr.surface.fit_bifractal`.

    Returns
    -------
    xarray.Dataset
        D1, D2 [1], xi_perp, xi_par, lambda2 [m] and s, sigma_hd over ``draw`` (the HDC refitted
        per draw; s and σ from the heights of the resampled lines) and ``fit_flag``; attrs
        ``uncertainty_method``, ``bootstrap_seed``, ``bootstrap_lines``.
    """
    from .. import surface

    draws = _check_draws(draws, seed)
    levelled = surface.level(profiles)
    n = _line_dim(levelled["height"], dim)
    weights = line_weights(n, draws, seed, dim)
    per_line = surface.hdc(levelled, average=False)
    hdc = _pooled(per_line["hdc"], per_line["pair_count"], weights, dim)
    hdc = xr.Dataset({"hdc": schema.set_attrs(hdc.transpose(DRAW, ..., "lag"), "hdc")}).assign_coords(
        lag=per_line["lag"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataQualityWarning)
        fit = surface.fit_bifractal(hdc, **(fit_options or {}))
    names = ["D1", "D2", "xi_perp", "xi_par", "lambda2"]
    out = xr.Dataset({k: fit[k] for k in names + ["fit_flag"] if k in fit})
    summit = [surface.fit_s_parameter(_resampled(levelled, w, dim)) for w in weights.values]
    for k in ("s", "sigma_hd"):
        out[k] = xr.concat([s_[k] for s_ in summit], dim=DRAW)
    out = schema.annotate(out.transpose(DRAW, ...))
    out.attrs = {"uncertainty_method": "bootstrap over profile lines", "bootstrap_seed": int(seed),
                 "bootstrap_lines": n, "sampling_step": per_line.attrs.get("sampling_step", np.nan)}
    return schema.add_provenance(out, "uncertainty.bootstrap_profiles", parameters={
        "draws": draws, "seed": int(seed), "dim": dim, "fit_options": fit_options or {}})


def _resampled(levelled, w, dim):
    """The lines of one draw, each repeated by its multiplicity (a fresh ``dim`` coordinate)."""
    idx = np.repeat(np.arange(w.size), w.astype(int))
    out = levelled.isel({dim: idx})
    return out.assign_coords({dim: np.arange(idx.size)})


def bootstrap_psd(profiles, *, draws=50, seed=0, dim="line", bins=10) -> xr.Dataset:
    """The profile PSD over ``draw`` from the same bootstrap over lines as :func:`bootstrap_profiles`.

    The per-line PSDs of the levelled lines (``bins`` per decade) are pooled with the
    multiplicities of each draw (one product); the result is a 1-D PSD Dataset that
    :func:`fricxr.friction.persson` converts to the areal PSD (THEORY.md §16.1), with
    entry 0 the PSD of all lines.
    """
    from .. import surface

    draws = _check_draws(draws, seed)
    levelled = surface.level(profiles)
    n = _line_dim(levelled["height"], dim)
    weights = line_weights(n, draws, seed, dim)
    per_line = surface.psd(levelled, average=False, bins=bins)
    ones = xr.ones_like(per_line["psd"])
    pooled = _pooled(per_line["psd"], ones, weights, dim)
    out = per_line.drop_vars([v for v in per_line.data_vars if dim in per_line[v].dims])
    out["psd"] = pooled.transpose(DRAW, ..., "wavenumber").assign_attrs(per_line["psd"].attrs)
    out.attrs.update(uncertainty_method="bootstrap over profile lines", bootstrap_seed=int(seed), bootstrap_lines=n)
    return schema.add_provenance(out, "uncertainty.bootstrap_psd", parameters={
        "draws": draws, "seed": int(seed), "dim": dim, "bins": bins})
