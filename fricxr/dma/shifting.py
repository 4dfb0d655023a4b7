"""Automatic time-temperature superposition (THEORY.md §3.2).

Algorithm (data-driven, global over all temperatures)
-----------------------------------------------------
1. Each isotherm is a curve in log-log space: x = log10 f, y = log10 of the
   storage modulus, the loss modulus and tan delta (:mod:`fricxr.dma.pairs`).
2. For every pair of neighbouring isotherms (first and second neighbours)
   the relative horizontal shift d_ij = s_j - s_i minimising the mean squared
   mismatch of the overlapping parts (both curves interpolated into each other
   by cubic Hermite splines, all quantities together, a whole grid of trial shifts in one
   vectorised evaluation) is found and refined by a parabola.  Its standard
   error follows from the curvature of the mismatch at the minimum.
3. The pair shifts form an over-determined linear network s_j - s_i = d_ij,
   solved by weighted least squares with log a_T(T_ref) = 0 (interpolated
   when T_ref is not an isotherm) and with any user overrides pinned; the
   network covariance gives the per-temperature stderr.
3b. Global refinement: all shifts at once against one penalised B-spline
   master curve per quantity (:class:`fricxr.dma.refine.GlobalRefinement`).
4. Vertical shifts (optional) follow one law for all temperatures, never
   one free value per isotherm: Arrhenius log b_T = A (1/T - 1/T_ref) with
   A fitted separately for G' and G'' together with the horizontal shifts in
   the global refinement, or Ferry's density-temperature factor.

Nothing is clipped silently: a pair optimum at a user bound sets flag
``at_bound``, an optimum limited by the minimum overlap ``no_overlap``; both
raise a :class:`FitWarning`.  An isotherm without two valid points is left
out (flag ``no_data``, NaN shift, DataQualityWarning).
"""

from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, FitWarning, ModelError, SchemaError
from . import laws
from .common import case_dims, conform_input, log10_positive
from .pairs import (SHIFT_FLAGS, Curve, batch_mismatch, curve_set, curves, pair_mismatch, pair_shift,
                    pair_shifts, reference_weights, solve_network)
from .refine import GlobalRefinement
from .shift_options import QUANTITIES, ShiftOptions, shift_options  # noqa: F401 - QUANTITIES, ShiftOptions re-exported


VERTICAL_LAWS = (False, "arrhenius", "density")

#: a shift whose stderr exceeds this is flagged ``poorly_determined`` [decades]
POORLY_DETERMINED = 0.5


class CaseShifts(NamedTuple):
    """Shift table of one case (one compound), all arrays over its temperatures."""

    log_aT: np.ndarray
    stderr: np.ndarray
    residual: np.ndarray
    flag: np.ndarray
    log_bT_storage: np.ndarray
    log_bT_loss: np.ndarray
    slopes: dict            #: {'storage': (A, stderr), 'loss': (A, stderr)} of the Arrhenius vertical law


class _Options(NamedTuple):
    vertical: object
    quantities: tuple
    bounds: tuple
    min_overlap: float
    neighbours: int
    overrides: dict
    given_log_aT: np.ndarray | None
    density: dict | None
    refine: bool


# --------------------------------------------------------------------------
# one case
# --------------------------------------------------------------------------

def _log_quantities(log_s, log_l, names):
    table = {"storage": log_s, "loss": log_l, "tan_delta": log_l - log_s}
    return np.stack([table[q] for q in names])


def _shift_case(x, log_s, log_l, temps, tref, opt: _Options) -> CaseShifts:
    """Shifts of one case whose every isotherm has at least two valid points."""
    n = temps.size
    wref = reference_weights(temps, tref)
    pinned = _override_indices(temps, opt.overrides)
    u = 1.0 / (temps + laws.T0_KELVIN) - 1.0 / (tref + laws.T0_KELVIN)
    v_storage = v_loss = np.zeros(n)
    if opt.vertical == "density":
        v_storage = v_loss = laws.density_log_bT(temps, tref, **(opt.density or {}))

    def curves_for(names, vs, vl, slopes=True):
        return curves(x, _log_quantities(log_s - vs[:, None], log_l - vl[:, None], names), slopes)

    free = np.ones(n, bool)
    free[list(pinned)] = False
    if opt.given_log_aT is not None:
        free[:] = False
    slopes = {"storage": (0.0, np.nan), "loss": (0.0, np.nan)}
    info = {}
    if opt.given_log_aT is not None:
        s, se = np.asarray(opt.given_log_aT, dtype=float).copy(), np.zeros(n)
    for _ in range(2 if opt.vertical == "arrhenius" else 1):
        # 1-3: pairwise matching and the network; with a fitted vertical law the neighbour steps are
        # first matched without it (its effect per step is small), then with it
        if opt.given_log_aT is None:
            s, se, info = _pairwise(curves_for(opt.quantities, v_storage, v_loss), temps, wref, pinned, opt)
        if not (opt.vertical == "arrhenius" or (opt.refine and free.any())):
            break
        # 3b: global refinement, with the vertical law fitted on the uncorrected moduli
        if opt.vertical == "arrhenius":
            gc, vcols = curves_for(("storage", "loss"), np.zeros(n), np.zeros(n), False), (0, 1)
        else:
            gc, vcols = curves_for(opt.quantities, v_storage, v_loss, False), ()
        ref = GlobalRefinement(gc, s, wref, free=free if opt.refine else np.zeros(n, bool), u=u,
                               vertical_columns=vcols).solve()
        steps = np.diff(ref.shifts)
        if np.all((steps >= opt.bounds[0]) & (steps <= opt.bounds[1])):
            s, se = ref.shifts, np.where(free, ref.stderr, se)
        if opt.vertical == "arrhenius":
            slopes = {"storage": (ref.slopes[0], ref.slopes_stderr[0]), "loss": (ref.slopes[1], ref.slopes_stderr[1])}
            v_storage, v_loss = slopes["storage"][0] * u, slopes["loss"][0] * u
    rms, flag = _residual_and_flags(curves_for(opt.quantities, v_storage, v_loss), s, info)
    for k in pinned:
        flag[k] |= SHIFT_FLAGS.bit("override")
    if opt.given_log_aT is not None:
        flag |= SHIFT_FLAGS.bit("fixed")
    flag[np.isfinite(se) & (se > POORLY_DETERMINED)] |= SHIFT_FLAGS.bit("poorly_determined")
    return CaseShifts(s, se, rms, flag, np.broadcast_to(v_storage, (n,)).copy(),
                      np.broadcast_to(v_loss, (n,)).copy(), slopes)


def _override_indices(temps, overrides):
    """Isotherm index -> pinned log_aT of ``ShiftOptions.pinned`` (already float pairs)."""
    pinned = {}
    spacing = np.min(np.diff(np.sort(temps))) if temps.size > 1 else np.inf
    for t_over, val in (overrides or {}).items():
        k = int(np.argmin(np.abs(temps - float(t_over))))
        if abs(temps[k] - float(t_over)) > 0.5 * spacing:
            raise ModelError(f"shift_factors: override temperature {t_over} degC is not an isotherm; "
                             f"measured temperatures are {np.round(temps, 3).tolist()}.")
        if not np.isfinite(float(val)):
            raise ModelError(f"shift_factors: override {t_over} degC -> {val!r} is not a finite log10 a_T; "
                             "give a number of decades.")
        pinned[k] = float(val)
    return pinned


def _pairwise(cs, temps, wref, pinned, opt):
    n = temps.size
    pairs, info = [], {}
    index = [(i, i + k) for k in range(1, opt.neighbours + 1) for i in range(n - k)]
    for (i, j), r in zip(index, pair_shifts(curve_set(cs), index, bounds=opt.bounds, min_overlap=opt.min_overlap)):
        info[(i, j)] = r
        if np.isfinite(r.d) and (j == i + 1 or r.flag == 0):
            pairs.append((i, j, r.d, max(min(r.stderr, 1e3), 1e-4)))
    for k in range(n - 1):
        if not any(i <= k < j for i, j, *_ in pairs) and not (k in pinned and k + 1 in pinned):
            raise ModelError(
                f"shift_factors: isotherms {temps[k]:.4g} and {temps[k + 1]:.4g} degC cannot be linked "
                f"(their frequency windows cannot overlap by min_overlap={opt.min_overlap} decades within "
                f"bounds={opt.bounds}); widen the bounds, lower min_overlap or override one of them.")
    s, se = solve_network(n, pairs, wref, pinned)
    return s, se, info


def _residual_and_flags(cs, s, info):
    n = len(cs)
    acc = [[] for _ in range(n)]
    flag = np.zeros(n, dtype=np.int32)
    I = np.arange(n - 1)
    F, _ = batch_mismatch(curve_set(cs), I, I + 1, np.diff(s)[:, None])
    for i in range(n - 1):
        if len(cs[i]) >= 2 and len(cs[i + 1]) >= 2 and np.isfinite(F[i, 0]):
            acc[i].append(F[i, 0]), acc[i + 1].append(F[i, 0])
        r = info.get((i, i + 1))
        if r is not None and r.flag:
            flag[i] |= r.flag
            flag[i + 1] |= r.flag
    rms = np.array([np.sqrt(np.mean(a)) if a else np.nan for a in acc])
    return rms, flag


def _one_case(x, log_s, log_l, temps, tref, opt: _Options) -> CaseShifts:
    """Shifts of one case; isotherms with fewer than two valid points are left out (flag ``no_data``)."""
    ok = np.array([np.sum(np.all(np.isfinite(_log_quantities(log_s[k], log_l[k], opt.quantities)), axis=0)
                          & np.isfinite(x)) >= 2 for k in range(temps.size)])
    if ok.all():
        return _shift_case(x, log_s, log_l, temps, tref, opt)
    if ok.sum() < 2:
        raise SchemaError(f"shift_factors: only {int(ok.sum())} isotherm(s) with two or more valid (finite, positive) "
                          f"points in {list(opt.quantities)}; a shift needs two. Check the sweeps for NaN or "
                          "non-positive moduli.")
    given = None if opt.given_log_aT is None else opt.given_log_aT[ok]
    sub = _shift_case(x, log_s[ok], log_l[ok], temps[ok], tref, opt._replace(given_log_aT=given))
    full = []
    for arr in sub[:6]:
        out = np.full(temps.size, 0 if arr.dtype.kind == "i" else np.nan, dtype=arr.dtype)
        out[ok] = arr
        full.append(out)
    full[3][~ok] = SHIFT_FLAGS.bit("no_data")
    return CaseShifts(*full, sub.slopes)


# --------------------------------------------------------------------------
# labelled function
# --------------------------------------------------------------------------

def _prepare(sweeps):
    ds = conform_input(sweeps, "dma_sweep", "shift_factors").sortby("temperature")
    g1 = ds["storage_modulus"].transpose(..., "temperature", "frequency")
    g2 = ds["loss_modulus"].transpose(..., "temperature", "frequency")
    bad = (np.isfinite(g2.values) & (g2.values <= 0)) | (np.isfinite(g1.values) & (g1.values <= 0))
    if bad.any():
        idx = np.argwhere(bad)[:5]
        where = [f"(T={float(ds.temperature[i[-2]]):.4g} degC, f={float(ds.frequency[i[-1]]):.4g} Hz)" for i in idx]
        warnings.warn(
            f"shift_factors: {int(bad.sum())} point(s) with non-positive storage or loss modulus {where} "
            "are left out of the log-log matching (instrument phase or compliance error); mask or fix them "
            "to silence this warning.", DataQualityWarning, stacklevel=3)
    return ds, g1, g2


def _given_shifts(temps, tref, fixed, wlf):
    """The horizontal shifts given by ``fixed=`` or ``wlf=`` (None when they are to be found)."""
    if fixed is not None and wlf is not None:
        raise SchemaError("shift_factors: give either fixed= or fixed_wlf=, not both.")
    if wlf is not None:
        vals = laws.wlf_log_aT(temps, wlf[0], wlf[1], tref)
        if not np.all(np.isfinite(vals)):
            raise ModelError(f"shift_factors: WLF law C1={wlf[0]}, C2={wlf[1]} is singular inside the measured "
                             "temperatures; use a larger C2 or drop the coldest isotherms.")
        return vals
    if fixed is None:
        return None
    if isinstance(fixed, xr.Dataset):
        vals = fixed["log_aT"].interp(temperature=temps).values
    else:
        vals = np.asarray(fixed, dtype=float)
    if vals.shape != temps.shape or not np.all(np.isfinite(vals)):
        raise SchemaError("shift_factors: fixed shifts must be finite, one per isotherm "
                          f"({temps.size} temperatures).")
    return vals


def shift_factors(sweeps, reference_temperature, vertical=False, *, options=None, **overrides) -> xr.Dataset:
    """Horizontal (and law-constrained vertical) shift factors from DMA sweeps (THEORY.md §3.2).

    Parameters
    ----------
    sweeps : xarray.Dataset
        DMA sweep: ``storage_modulus``, ``loss_modulus`` [Pa] over
        (``temperature`` [degC], ``frequency`` [Hz]); other units in
        ``attrs['units']`` (MPa, K, rad/s ...) are converted.  Extra dims (for
        example ``filler``) are shifted case by case; NaN-padded (ragged)
        isotherms are fine.
    reference_temperature : float
        T_ref [degC]; must lie within the measured temperatures
        (re-reference afterwards with :func:`fricxr.dma.rereference`).
    vertical : {False, True, 'arrhenius', 'density'}
        No vertical shift; Arrhenius law log b_T = A (1/T - 1/T_ref) with A
        fitted separately for G' and G'' (True is 'arrhenius'); or Ferry's
        b_T = rho T/(rho0 T0) (``density`` gives ``density`` and
        ``reference_density`` arrays or ``expansion_coefficient`` [1/K]).
    options : ShiftOptions or dict, optional
        How the shifts are searched and fitted (:class:`~fricxr.dma.ShiftOptions`: quantities, bounds,
        min_overlap, neighbours, pinned, fixed, fixed_wlf, density, refine); its defaults when None.
    **overrides
        Any field of :class:`~fricxr.dma.ShiftOptions` as a keyword (``quantities=("storage",)``,
        ``pinned={50.0: -1.0}``, ``fixed_wlf=(3.85, 91.2)`` ...), replacing the value in ``options``; an
        unknown keyword is a SchemaError listing the fields.

    Returns
    -------
    xarray.Dataset
        Shift table over ``temperature``: ``log_aT`` (reduced frequency =
        a_T f), ``log_aT_stderr``, ``overlap_residual`` (rms log-log mismatch
        to the neighbours [decades]), ``shift_flag`` (bit flags, CF
        ``flag_masks``/``flag_meanings``); with vertical shifts
        ``log_bT_storage``, ``log_bT_loss`` and their law parameters in
        attrs.  attrs ``reference_temperature`` [degC].

    Warns
    -----
    FitWarning
        When a pair optimum sits at a bound, isotherms do not overlap, or a
        shift is poorly determined (stderr > 0.5 decades).
    DataQualityWarning
        Non-positive moduli left out; isotherms without data left out.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> shifts = fricxr.dma.shift_factors(sweeps, 20.0)
    >>> float(shifts["log_aT"].sel(temperature=20.0))
    0.0
    >>> bool(abs(shifts["log_aT"] - fricxr.datasets.load("virtual_lab_dma")["true_log_aT"]).max() < 0.05)
    True
    """
    options = shift_options(options, overrides)
    ds, g1, g2 = _prepare(sweeps)
    vertical = "arrhenius" if vertical is True else (vertical or False)
    if vertical not in VERTICAL_LAWS:
        raise SchemaError(f"shift_factors: vertical={vertical!r}; use False, True/'arrhenius' or 'density'.")
    tref = schema.check_parameter("reference_temperature", reference_temperature, what="shift_factors", scalar=True)
    temps = ds["temperature"].values.astype(float)
    x = np.log10(ds["frequency"].values.astype(float))
    wlf = options.fixed_wlf
    opt = _Options(vertical, options.quantities, options.bounds, options.min_overlap, options.neighbours,
                   options.pinned, _given_shifts(temps, tref, options.fixed, wlf), options.density, options.refine)
    extra = case_dims(g1, ("temperature", "frequency"))
    stacked1 = g1.stack(_case=extra) if extra else g1.expand_dims("_case")
    stacked2 = g2.stack(_case=extra) if extra else g2.expand_dims("_case")
    results = [_one_case(x, log10_positive(stacked1.isel(_case=c).values),
                         log10_positive(stacked2.isel(_case=c).values), temps, tref, opt)
               for c in range(stacked1.sizes["_case"])]
    out = _assemble(results, ds, stacked1["_case"], extra, vertical)
    out.attrs = _attrs(results, ds, tref, opt, wlf, extra)
    _warn_flags(out)
    out = schema.validate(out, "shifts")
    return schema.add_provenance(out, "dma.shift_factors", parameters={
        "reference_temperature": tref, "vertical": vertical or "none", **options.record()})


def _assemble(results, ds, cases, extra, vertical):
    dims = ("_case", "temperature")

    def stack(field, dtype=float):
        return (dims, np.stack([getattr(r, field) for r in results]).astype(dtype))

    data = {"log_aT": stack("log_aT"), "log_aT_stderr": stack("stderr"), "overlap_residual": stack("residual"),
            SHIFT_FLAGS.variable: stack("flag", np.int32) + (SHIFT_FLAGS.cf_attrs(),)}
    if vertical:
        data.update(log_bT_storage=stack("log_bT_storage"), log_bT_loss=stack("log_bT_loss"))
    out = xr.Dataset(data, coords={"temperature": ds["temperature"], "_case": cases})
    out = out.unstack("_case").transpose(*extra, "temperature") if extra else out.isel(_case=0, drop=True)
    return schema.annotate(out)


def _attrs(results, ds, tref, opt, wlf, extra):
    attrs = {"reference_temperature": tref, "deformation": ds.attrs.get("deformation", "shear"),
             "shift_method": "fixed" if opt.given_log_aT is not None else "pairwise log-log matching + network LSQ",
             "quantities": ",".join(opt.quantities), "vertical_law": opt.vertical or "none"}
    if wlf is not None:
        attrs.update(wlf_C1=float(wlf[0]), wlf_C2=float(wlf[1]))
    if opt.vertical == "arrhenius":
        for q in ("storage", "loss"):
            vals = np.array([r.slopes[q] for r in results], dtype=float)
            attrs[f"arrhenius_slope_{q}"] = vals[:, 0].tolist() if extra else float(vals[0, 0])
            attrs[f"arrhenius_slope_{q}_stderr"] = vals[:, 1].tolist() if extra else float(vals[0, 1])
        attrs["arrhenius_slope_units"] = "K"
    return attrs


_FIXES = {"at_bound": "widen bounds=",
          "no_overlap": "check those isotherms, lower min_overlap or override them",
          "poorly_determined": "the data are flat there (plateau); fix the shift with pinned= or fixed_wlf=",
          "no_data": "those isotherms have fewer than two valid points and were left out (NaN shift)"}


def _warn_flags(out):
    flags = out["shift_flag"]
    for name, fix in _FIXES.items():
        hit = (flags & SHIFT_FLAGS.bit(name)) != 0
        if bool(hit.any()):
            temps = np.unique(hit.where(hit, drop=True)["temperature"].values)
            kind = DataQualityWarning if name == "no_data" else FitWarning
            warnings.warn(f"shift_factors: {name.replace('_', ' ')} at T = {np.round(temps, 3).tolist()} degC "
                          f"(see shift_flag); {fix}.", kind, stacklevel=3)


__all__ = ["shift_factors", "ShiftOptions", "pair_shift", "pair_mismatch", "solve_network", "SHIFT_FLAGS",
           "CaseShifts", "Curve"]
