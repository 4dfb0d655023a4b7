"""Master curves and their smooth representations (MODEL.md 3.2, 3.3).

* :func:`master_curve` applies a shift table to DMA sweeps.
* :func:`fit_polynomial`: log G', log G'' as polynomials of log f (the chapter's).
* :func:`fit_prony`: generalized Maxwell (Prony) series, Kramers-Kronig
  consistent by construction (G' and G'' from one positive spectrum),
  fitted by non-negative least squares on relative residuals.
* :func:`evaluate`: either representation at any frequency, with an explicit
  extrapolation policy.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr
from scipy.optimize import nnls

from .. import schema
from ..errors import DataQualityWarning, ExtrapolationWarning, FitError, ModelError, SchemaError
from .prony import prony_moduli

MODULI = ("storage_modulus", "loss_modulus")
POLICIES = ("raise", "clamp", "slope", "model")


# --------------------------------------------------------------------------
# master curve
# --------------------------------------------------------------------------

def master_curve(sweeps, shifts) -> xr.Dataset:
    """Shift DMA sweeps into a master curve at the shift table's reference temperature.

    Parameters
    ----------
    sweeps : xarray.Dataset
        DMA sweep (``storage_modulus``, ``loss_modulus`` over temperature, frequency).
    shifts : xarray.Dataset
        Shift table from :func:`shift_factors` (``log_aT``; optional
        ``log_bT_storage``, ``log_bT_loss``).  When ``log_aT`` has an extra
        dim such as ``filler``, one master curve is built per case and they
        are stacked along it on the union of their reduced frequencies (NaN
        where a case has no point; identical grids when the horizontal shifts
        are common, as in the chapter).

    Returns
    -------
    xarray.Dataset
        ``storage_modulus``, ``loss_modulus``, ``tan_delta`` over reduced
        ``frequency`` = a_T f [Hz] (sorted), with coordinate
        ``source_temperature`` [degC] of each point; G_ref = G / b_T.
        Non-positive moduli become NaN (with a DataQualityWarning).
    """
    schema.validate(sweeps, "dma_sweep")
    schema.validate(shifts, "shifts")
    cases = [d for d in shifts["log_aT"].dims if d != "temperature"]
    if cases:
        return _per_case(sweeps, shifts, cases[0])
    temps = sweeps["temperature"].values
    missing = [t for t in temps if not np.any(np.isclose(shifts["temperature"].values, t, atol=1e-6))]
    if missing:
        raise SchemaError(f"master_curve: no shift for temperatures {missing[:5]} degC; compute shifts on the same "
                          "sweeps or interpolate the table to them.")
    sh = shifts.sel(temperature=temps, method="nearest")
    a = 10.0 ** sh["log_aT"].values
    out = {}
    for name, bname in (("storage_modulus", "log_bT_storage"), ("loss_modulus", "log_bT_loss")):
        g = sweeps[name]
        if bname in sh:
            b = sh[bname].assign_coords(temperature=sweeps["temperature"])
            g = g / 10.0 ** b
        out[name] = g
    ds = xr.Dataset(out)
    red = (a[:, None] * sweeps["frequency"].values[None, :])
    src = np.broadcast_to(temps[:, None], red.shape)
    ds = ds.transpose(..., "temperature", "frequency")
    extra = [d for d in ds.dims if d not in ("temperature", "frequency")]
    flat = ds.stack(_point=("temperature", "frequency")).reset_index("_point", drop=True)
    flat = flat.drop_vars([v for v in ("temperature", "frequency") if v in flat.coords])
    fr = red.ravel()
    order = np.argsort(fr, kind="stable")
    flat = flat.isel(_point=order)
    fr, src = fr[order], src.ravel()[order]
    flat = flat.assign_coords(frequency=("_point", fr), source_temperature=("_point", src)).swap_dims(_point="frequency")
    # identical reduced frequencies (equal shifts) would break the index: average them
    if np.unique(fr).size != fr.size:
        flat = flat.groupby("frequency").mean()
        flat = flat.assign_coords(source_temperature=("frequency", _first_source(fr, src)))
    for name in MODULI:
        bad = np.isfinite(flat[name].values) & (flat[name].values <= 0)
        if bad.any():
            where = flat["frequency"].values[np.any(bad.reshape(-1, flat.sizes["frequency"]), axis=0)][:5]
            warnings.warn(f"master_curve: {int(bad.sum())} non-positive {name} value(s) at reduced frequency "
                          f"{np.round(where, 5).tolist()} Hz set to NaN (phase/compliance error); fix the data "
                          "to keep them.", DataQualityWarning, stacklevel=2)
            flat[name] = flat[name].where(~bad)
    flat["tan_delta"] = flat["loss_modulus"] / flat["storage_modulus"]
    flat = flat.transpose(*extra, "frequency")
    for name in ("storage_modulus", "loss_modulus", "tan_delta", "frequency"):
        flat[name].attrs = {}
    flat["source_temperature"].attrs = {"units": "degC", "long_name": "temperature of the isotherm"}
    flat.attrs = {"reference_temperature": float(shifts.attrs["reference_temperature"]),
                  "deformation": sweeps.attrs.get("deformation", "shear")}
    flat = schema.annotate(flat)
    schema.validate(flat, "master_curve")
    return schema.add_provenance(flat, "master_curve", parameters={"vertical": "log_bT_storage" in shifts})


def unshift(master, shifts, frequency):
    """Rebuild the isotherms of a tabulated master curve from its shift list (inverse of :func:`master_curve`).

    For instrument exports (e.g. Eplexor master files) whose points are
    a_T f with f on a known test-frequency grid: each point is assigned to the
    temperature and test frequency whose a_T f lies nearest in log10.

    Parameters
    ----------
    master : xarray.Dataset
        Master curve over reduced ``frequency`` [Hz].
    shifts : xarray.Dataset
        Its shift table (``log_aT`` over ``temperature``).
    frequency : array_like
        The test frequencies f [Hz] of the isotherms.

    Returns
    -------
    xarray.Dataset
        DMA sweep over (temperature, frequency); NaN where no master point maps.
    """
    schema.validate(master, "master_curve")
    schema.validate(shifts, "shifts")
    lf = np.log10(master["frequency"].values)
    la = shifts["log_aT"].values
    lg = np.log10(np.asarray(frequency, dtype=float))
    dist = np.abs((lf[:, None] - la[None, :])[:, :, None] - lg[None, None, :])
    k_t = dist.min(-1).argmin(1)
    k_f = dist[np.arange(lf.size), k_t].argmin(-1)
    grids = {name: np.full((la.size, lg.size), np.nan) for name in MODULI}
    for name, grid in grids.items():
        grid[k_t, k_f] = master[name].values
    return schema.dma_sweep(shifts["temperature"].values, 10.0**lg, grids["storage_modulus"], grids["loss_modulus"],
                            deformation=master.attrs.get("deformation", "shear"))


def _per_case(sweeps, shifts, dim):
    """One master curve per label of ``dim``, stacked along it (see :func:`master_curve`)."""
    parts = [master_curve(sweeps.isel({dim: i}) if dim in sweeps.dims else sweeps, shifts.isel({dim: i}))
             for i in range(shifts.sizes[dim])]
    grids = [p["frequency"].values for p in parts]
    if any(g.shape != grids[0].shape or not np.allclose(g, grids[0], rtol=1e-12) for g in grids[1:]):
        warnings.warn(f"master_curve: the cases along {dim!r} have different reduced-frequency grids (different "
                      "horizontal shifts); they are stacked on the union of the grids with NaN elsewhere. "
                      f"Select one case (e.g. .sel({dim}=...)) to work on its own grid.", DataQualityWarning, stacklevel=3)
        parts = [p.drop_vars("source_temperature") for p in parts]
    else:
        parts = [p.assign_coords(frequency=parts[0]["frequency"]) for p in parts]   # bit-identical index
    out = xr.concat(parts, dim=dim, join="outer", coords="different", compat="equals", combine_attrs="override")
    return schema.annotate(out.assign_coords({dim: shifts[dim]}))


def _first_source(fr, src):
    u, first = np.unique(fr, return_index=True)
    return src[first]


# --------------------------------------------------------------------------
# helpers for cases over extra dims
# --------------------------------------------------------------------------

def _cases(da, core):
    """Iterate (index dict, 1-D values) over all dims of ``da`` except ``core``."""
    extra = [d for d in da.dims if d != core]
    if not extra:
        yield {}, da.values
        return
    shape = [da.sizes[d] for d in extra]
    for idx in np.ndindex(*shape):
        sel = dict(zip(extra, idx))
        yield sel, da.isel(sel).values


def _extra_dims(ds, core="frequency"):
    da = ds["storage_modulus"]
    dims = [d for d in da.dims if d != core]
    return dims, {d: ds[d] for d in dims if d in ds.coords}, [da.sizes[d] for d in dims]


# --------------------------------------------------------------------------
# polynomial (the chapter's representation)
# --------------------------------------------------------------------------

def _polyfit_kernel(x, y, degree):
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() <= degree:
        raise FitError(f"fit_polynomial: only {int(ok.sum())} finite points for degree {degree}; lower the degree.")
    return np.polynomial.polynomial.polyfit(x[ok], y[ok], degree)


def fit_polynomial(master, degree=8) -> xr.Dataset:
    """Fit log10 G' and log10 G'' as polynomials of log10 f (MODEL.md 3.2, the chapter's choice).

    The variable is z = (log10 f - center)/scale over the data range for
    conditioning (center, scale in attrs).

    Returns
    -------
    xarray.Dataset
        ``storage_coefficients``, ``loss_coefficients`` over (..., ``degree``);
        attrs ``representation="loglog_polynomial"``, ``frequency_min``,
        ``frequency_max``, ``log_frequency_center``, ``log_frequency_scale``,
        ``reference_temperature``, ``deformation``.
    """
    schema.validate(master, "master_curve")
    f = master["frequency"].values
    x = np.log10(f)
    center, scale = 0.5 * (x.max() + x.min()), max(0.5 * (x.max() - x.min()), 1e-12)
    z = (x - center) / scale
    dims, coords, shape = _extra_dims(master)
    data = {}
    for name, key in (("storage_modulus", "storage_coefficients"), ("loss_modulus", "loss_coefficients")):
        arr = np.empty(shape + [degree + 1])
        for sel, vals in _cases(master[name].transpose(*dims, "frequency"), "frequency"):
            with np.errstate(divide="ignore", invalid="ignore"):
                y = np.where(vals > 0, np.log10(np.where(vals > 0, vals, 1.0)), np.nan)
            arr[tuple(sel.values()) if sel else ()] = _polyfit_kernel(z, y, degree)
        data[key] = (dims + ["degree"], arr, {"units": "1", "long_name": f"coefficients of log10 {name} in z"})
    ds = xr.Dataset(data, coords={**coords, "degree": np.arange(degree + 1)})
    ds.attrs = {"representation": "loglog_polynomial", "frequency_min": float(f.min()),
                "frequency_max": float(f.max()), "log_frequency_center": float(center),
                "log_frequency_scale": float(scale),
                "reference_temperature": float(master.attrs["reference_temperature"]),
                "deformation": master.attrs.get("deformation", "shear")}
    return schema.add_provenance(ds, "fit_polynomial", parameters={"degree": degree})


def _poly_eval(rep, logf, derivative=False):
    """log10 G', log10 G'' (and their d/dlog10 f) of a polynomial representation; leading dims (..., K)."""
    c, sc = rep.attrs["log_frequency_center"], rep.attrs["log_frequency_scale"]
    z = (np.asarray(logf) - c) / sc
    out = []
    for key in ("storage_coefficients", "loss_coefficients"):
        coef = rep[key].transpose(..., "degree").values
        powers = z[..., None] ** np.arange(coef.shape[-1])
        val = np.einsum("...d,kd->...k", coef, powers) if z.ndim == 1 else np.einsum("...d,...kd->...k", coef, powers)
        if derivative:
            dcoef = coef[..., 1:] * np.arange(1, coef.shape[-1])
            dp = z[..., None] ** np.arange(dcoef.shape[-1])
            dval = (np.einsum("...d,kd->...k", dcoef, dp) if z.ndim == 1 else np.einsum("...d,...kd->...k", dcoef, dp)) / sc
            out.append((val, dval))
        else:
            out.append(val)
    return out


# --------------------------------------------------------------------------
# Prony (generalized Maxwell), Kramers-Kronig consistent
# --------------------------------------------------------------------------

def prony_nnls(omega, storage, loss, tau, *, equilibrium=True, smoothing=0.0):
    """Non-negative Prony strengths fitting G'(w), G''(w) in relative terms (kernel).

    Minimises sum ((G'_model - G')/G')^2 + ((G''_model - G'')/G'')^2 with
    g_i >= 0, G_e >= 0 (MODEL.md 11.2 series).  ``smoothing`` adds a penalty
    on the second difference of log-scaled strengths (0 = plain NNLS).

    Returns
    -------
    g : ndarray (N,)   strengths [Pa]
    ge : float         equilibrium modulus [Pa]
    """
    x = omega[:, None] * tau[None, :]
    d = 1.0 / (1.0 + x * x)
    Ks, Kl = x * x * d, x * d
    okS = np.isfinite(storage) & (storage > 0)
    okL = np.isfinite(loss) & (loss > 0)
    rows = [Ks[okS] / storage[okS, None], Kl[okL] / loss[okL, None]]
    rhs = [np.ones(okS.sum()), np.ones(okL.sum())]
    ge_col = [np.ones((okS.sum(), 1)) / storage[okS, None] * (1 if equilibrium else 0), np.zeros((okL.sum(), 1))]
    M = np.vstack([np.hstack([rows[0], ge_col[0]]), np.hstack([rows[1], ge_col[1]])])
    b = np.concatenate(rhs)
    scale = np.linalg.norm(M, axis=0)
    scale[scale == 0] = 1.0
    Ms = M / scale
    if smoothing > 0:  # second differences of the column-scaled strengths
        D = np.diff(np.eye(tau.size), 2, axis=0)
        Ms = np.vstack([Ms, np.hstack([smoothing * D, np.zeros((D.shape[0], 1))])])
        b = np.concatenate([b, np.zeros(D.shape[0])])
    sol, _ = nnls(Ms, b, maxiter=50 * M.shape[1])
    sol = sol / scale
    return sol[:-1], float(sol[-1])


def fit_prony(master, *, per_decade=2.0, tau_range=None, equilibrium=True, smoothing=0.0) -> xr.Dataset:
    """Fit a Kramers-Kronig-consistent generalized Maxwell (Prony) series to a master curve.

    Parameters
    ----------
    master : xarray.Dataset
        Master curve (storage and loss modulus over reduced frequency [Hz]);
        extra dims (e.g. ``filler``) give one series per case.
    per_decade : float
        Relaxation times per decade (log-uniform).
    tau_range : (float, float), optional
        [s]; default 1/(2 pi f_max)/3 .. 3/(2 pi f_min).
    equilibrium : bool
        Fit an equilibrium modulus G_e >= 0 (else G_e = 0: a liquid).

    Returns
    -------
    xarray.Dataset
        The Prony representation of CONTRACT.md: ``relaxation_strength``
        over (..., ``relaxation_time``), ``equilibrium_modulus`` over (...),
        attrs ``representation="prony"``, ``deformation``,
        ``reference_temperature``, ``frequency_min``, ``frequency_max``,
        ``fit_rms_log`` (rms log10 misfit of G', G'').
    """
    schema.validate(master, "master_curve")
    f = master["frequency"].values
    omega = 2 * np.pi * f
    if tau_range is None:
        tau_range = (1.0 / omega.max() / 3.0, 3.0 / omega.min())
    lo, hi = np.log10(tau_range[0]), np.log10(tau_range[1])
    n = max(2, int(round((hi - lo) * per_decade)) + 1)
    tau = np.logspace(lo, hi, n)
    dims, coords, shape = _extra_dims(master)
    g_all = np.empty(shape + [n])
    ge_all = np.empty(shape)
    rms_all = []
    S = master["storage_modulus"].transpose(*dims, "frequency")
    L = master["loss_modulus"].transpose(*dims, "frequency")
    for (sel, s_vals), (_, l_vals) in zip(_cases(S, "frequency"), _cases(L, "frequency")):
        if np.sum(np.isfinite(s_vals) & (s_vals > 0)) < 3:
            raise FitError(f"fit_prony: fewer than 3 positive storage values for case {sel}; check the master curve.")
        g, ge = prony_nnls(omega, s_vals, l_vals, tau, equilibrium=equilibrium, smoothing=smoothing)
        key = tuple(sel.values()) if sel else ()
        g_all[key], ge_all[key] = g, ge
        ms, ml = prony_moduli(omega, tau, g, ge)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.concatenate([np.log10(ms / s_vals), np.log10(ml / l_vals)])
        rms_all.append(float(np.sqrt(np.nanmean(r[np.isfinite(r)] ** 2))))
    ds = xr.Dataset(
        {"relaxation_strength": (dims + ["relaxation_time"], g_all),
         "equilibrium_modulus": (dims, ge_all)},
        coords={**coords, "relaxation_time": tau},
        attrs={"representation": "prony", "deformation": master.attrs.get("deformation", "shear"),
               "reference_temperature": float(master.attrs["reference_temperature"]),
               "frequency_min": float(f.min()), "frequency_max": float(f.max()),
               "fit_rms_log": float(max(rms_all))},
    )
    ds = schema.annotate(ds)
    return schema.add_provenance(ds, "fit_prony", parameters={"per_decade": per_decade, "tau_range": list(tau_range),
                                                              "equilibrium": equilibrium, "smoothing": smoothing})


# --------------------------------------------------------------------------
# evaluation with an explicit extrapolation policy
# --------------------------------------------------------------------------

def _rep_kind(rep):
    kind = rep.attrs.get("representation") if isinstance(rep, xr.Dataset) else None
    if kind not in ("prony", "loglog_polynomial"):
        raise SchemaError("evaluate: expected a representation Dataset from fit_prony, fit_polynomial or "
                          "synthetic_compound (attrs['representation'] 'prony' or 'loglog_polynomial').")
    return kind


def _moduli_numpy(rep, kind, f):
    """(storage, loss) arrays of shape (*lead, K) at frequencies f (K,) [Hz]."""
    if kind == "prony":
        g = rep["relaxation_strength"].transpose(..., "relaxation_time").values
        ge = rep["equilibrium_modulus"].values
        return prony_moduli(2 * np.pi * f, rep["relaxation_time"].values, g, ge)
    ls, ll = _poly_eval(rep, np.log10(f))
    return 10.0 ** ls, 10.0 ** ll


def _lead_dims(rep, kind):
    da = rep["relaxation_strength"] if kind == "prony" else rep["storage_coefficients"]
    core = "relaxation_time" if kind == "prony" else "degree"
    return [d for d in da.dims if d != core]


def evaluate(representation, frequency, *, extrapolation="raise") -> xr.Dataset:
    """Storage, loss, tan delta and |G*| of a smooth representation at any frequency.

    Parameters
    ----------
    representation : xarray.Dataset
        From :func:`fit_prony`, :func:`fit_polynomial` or ``synthetic_compound``.
    frequency : array_like or DataArray
        Frequencies [Hz] (1-D; a DataArray keeps its dim name and coords).
    extrapolation : {'raise', 'clamp', 'slope', 'model'}
        Outside [frequency_min, frequency_max]: raise ModelError; hold the
        edge value; continue log-log with the end slope; or evaluate the
        representation itself.  All but 'raise' set ``extrapolated`` and warn
        (ExtrapolationWarning).

    Returns
    -------
    xarray.Dataset
        ``storage_modulus``, ``loss_modulus``, ``complex_modulus``,
        ``tan_delta`` over (..., frequency dim) and boolean ``extrapolated``.
    """
    kind = _rep_kind(representation)
    if extrapolation not in POLICIES:
        raise SchemaError(f"evaluate: extrapolation={extrapolation!r}; use one of {POLICIES}.")
    if isinstance(frequency, xr.DataArray):
        fda = frequency
        if fda.ndim != 1:
            raise SchemaError("evaluate: frequency must be 1-D; flatten it (e.g. .stack(point=...)) first.")
    else:
        vals = np.atleast_1d(np.asarray(frequency, dtype=float))
        fda = xr.DataArray(vals, dims="frequency", coords={"frequency": vals}, attrs={"units": "Hz"})
    f = fda.values.astype(float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise SchemaError("evaluate: frequencies must be finite and positive [Hz].")
    fmin, fmax = float(representation.attrs["frequency_min"]), float(representation.attrs["frequency_max"])
    tol = 1e-9
    out_lo, out_hi = f < fmin * (1 - tol), f > fmax * (1 + tol)
    outside = out_lo | out_hi
    if outside.any():
        if extrapolation == "raise":
            raise ModelError(
                f"evaluate: {int(outside.sum())} frequencies outside the fitted range [{fmin:.4g}, {fmax:.4g}] Hz "
                f"(from {f.min():.4g} to {f.max():.4g} Hz); pass extrapolation='clamp', 'slope' or 'model' to accept "
                "an extrapolation, or extend the master curve.")
        warnings.warn(f"evaluate: {int(outside.sum())} frequencies outside [{fmin:.4g}, {fmax:.4g}] Hz are "
                      f"extrapolated ({extrapolation!r}); see the 'extrapolated' flag.", ExtrapolationWarning,
                      stacklevel=2)
    if extrapolation == "model" or not outside.any():
        S, L = _moduli_numpy(representation, kind, f)
    elif extrapolation == "clamp":
        S, L = _moduli_numpy(representation, kind, np.clip(f, fmin, fmax))
    else:  # end slope in log-log
        fc = np.clip(f, fmin, fmax)
        S, L = _moduli_numpy(representation, kind, fc)
        h = 1e-3
        edges = np.array([fmin, fmin * 10 ** h, fmax * 10 ** -h, fmax])
        Se, Le = _moduli_numpy(representation, kind, edges)
        dx = np.log10(f / fc)
        for arr, E in ((S, Se), (L, Le)):
            with np.errstate(divide="ignore", invalid="ignore"):
                slope_lo = (np.log10(E[..., 1]) - np.log10(E[..., 0])) / h
                slope_hi = (np.log10(E[..., 3]) - np.log10(E[..., 2])) / h
            fac = np.where(out_lo, slope_lo[..., None] * dx, 0.0) + np.where(out_hi, slope_hi[..., None] * dx, 0.0)
            arr *= 10.0 ** fac
    lead = _lead_dims(representation, kind)
    fdim = fda.dims[0]
    dims = lead + [fdim]
    coords = {d: representation[d] for d in lead if d in representation.coords}
    coords.update({k: v for k, v in fda.coords.items()})
    with np.errstate(divide="ignore", invalid="ignore"):
        tan = L / S
    ds = xr.Dataset({"storage_modulus": (dims, S), "loss_modulus": (dims, L),
                     "complex_modulus": (dims, np.hypot(S, L)), "tan_delta": (dims, tan),
                     "extrapolated": (fdim, outside)}, coords=coords)
    ds["extrapolated"].attrs = {"long_name": f"outside the fitted frequency range (policy {extrapolation})"}
    ds.attrs = {"deformation": representation.attrs.get("deformation", "shear"),
                "reference_temperature": representation.attrs.get("reference_temperature"),
                "representation": kind, "extrapolation": extrapolation}
    return schema.annotate(ds)


# --------------------------------------------------------------------------
# modulus ratio and shear/tensile conversion
# --------------------------------------------------------------------------

def modulus_ratio(data, *, frequency=None) -> xr.DataArray:
    """E_inf/E_0 = G'_inf/G'_0 (MODEL.md 3.3).

    * T-sweep / DMA sweep (has ``temperature``): G' at the lowest over G' at
      the highest temperature, at the test frequency nearest ``frequency``
      [Hz] (default: the frequency nearest 1 Hz).
    * master curve: G' at the highest over G' at the lowest reduced frequency.
    * representation (Prony/polynomial): the same at frequency_max/frequency_min.
    """
    if isinstance(data, xr.Dataset) and data.attrs.get("representation") in ("prony", "loglog_polynomial"):
        ev = evaluate(data, [data.attrs["frequency_min"], data.attrs["frequency_max"]])
        s = ev["storage_modulus"]
        r = s.isel(frequency=-1, drop=True) / s.isel(frequency=0, drop=True)
        method = "representation: G'(f_max)/G'(f_min)"
    elif isinstance(data, xr.Dataset) and "temperature" in data.dims:
        schema.validate(data, "dma_sweep")
        f0 = 1.0 if frequency is None else float(frequency)
        s = data["storage_modulus"].sel(frequency=f0, method="nearest")
        s = s.sortby("temperature")
        r = s.isel(temperature=0, drop=True) / s.isel(temperature=-1, drop=True)
        method = f"T-sweep: G'(T_min)/G'(T_max) at {float(s['frequency']):.4g} Hz"
        r = r.drop_vars("frequency", errors="ignore")
    elif isinstance(data, xr.Dataset):
        schema.validate(data, "master_curve")
        s = data["storage_modulus"]

        def ends(v):
            v = v[np.isfinite(v) & (v > 0)]
            return v[-1] / v[0] if v.size >= 2 else np.nan
        r = xr.apply_ufunc(ends, s, input_core_dims=[["frequency"]], vectorize=True)
        method = "master curve: G'(f_max)/G'(f_min)"
    else:
        raise SchemaError("modulus_ratio: expected a DMA sweep, master curve or representation Dataset.")
    r = schema.set_attrs(r.rename("modulus_ratio"), "modulus_ratio", method=method)
    return r


def _convert(ds, factor, target, what):
    if not isinstance(ds, xr.Dataset):
        raise SchemaError(f"{what}: expected a Dataset with attrs['deformation'].")
    current = ds.attrs.get("deformation")
    if current not in schema.DEFORMATIONS:
        raise SchemaError(f"{what}: attrs['deformation'] is {current!r}; set it to 'shear' or 'tensile' first.")
    if current == target:
        raise SchemaError(f"{what}: data are already {target}; no conversion made.")
    out = ds.copy()
    for name in ("storage_modulus", "loss_modulus", "complex_modulus", "relaxation_strength", "equilibrium_modulus"):
        if name in out:
            out[name] = out[name] * factor
            out[name].attrs = dict(ds[name].attrs)
    for key in ("storage_coefficients", "loss_coefficients"):
        if key in out:
            c = out[key].copy()
            c.loc[{"degree": 0}] = c.sel(degree=0) + np.log10(factor)
            out[key] = c
    out.attrs = {**ds.attrs, "deformation": target}
    return schema.add_provenance(out, what, parameters={"factor": factor, "poisson_ratio": 0.5})


def to_tensile(ds) -> xr.Dataset:
    """E = 3 G (incompressible, nu = 1/2; MODEL.md 3.1) for sweeps, master curves and representations."""
    return _convert(ds, 3.0, "tensile", "to_tensile")


def to_shear(ds) -> xr.Dataset:
    """G = E / 3 (incompressible, nu = 1/2; MODEL.md 3.1) for sweeps, master curves and representations."""
    return _convert(ds, 1.0 / 3.0, "shear", "to_shear")


__all__ = ["master_curve", "fit_polynomial", "fit_prony", "prony_nnls", "evaluate", "modulus_ratio",
           "to_tensile", "to_shear"]
