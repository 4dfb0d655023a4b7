"""Smooth representations of a master curve and their evaluation (THEORY.md §3.2, §3.3, §11.2).

* :func:`fit_polynomial`: log G', log G'' as polynomials of log f (the chapter's).
* :func:`fit_prony`: generalized Maxwell (Prony) series, Kramers-Kronig
  consistent by construction (G' and G'' from one positive spectrum),
  fitted by non-negative least squares on relative residuals, on a
  decade-aligned relaxation-time grid.
* :func:`evaluate`: either representation at any frequency, with an explicit
  extrapolation policy.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, ExtrapolationWarning, FitError, ModelError, SchemaError
from .common import case_coords, case_dims, conform_input, iter_cases, label_moduli, log10_positive
from .prony import decade_grid, prony_kernels, prony_moduli

POLICIES = ("raise", "clamp", "slope", "model")
REPRESENTATIONS = ("prony", "loglog_polynomial")


def _cases_of(master):
    """Case dims, their coords and shape of a master curve's moduli."""
    dims = case_dims(master["storage_modulus"], "frequency")
    return dims, case_coords(master, dims), [master.sizes[d] for d in dims]


# --------------------------------------------------------------------------
# polynomial (the chapter's representation)
# --------------------------------------------------------------------------

def _polyfit_kernel(x, y, degree):
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() <= degree:
        raise FitError(f"fit_polynomial: only {int(ok.sum())} finite points for degree {degree}; lower the degree.")
    return np.polynomial.polynomial.polyfit(x[ok], y[ok], degree)


def fit_polynomial(master, degree=8) -> xr.Dataset:
    """Fit log10 G' and log10 G'' as polynomials of log10 f (THEORY.md §3.2, the chapter's choice).

    The variable is z = (log10 f - center)/scale over the data range for
    conditioning (center, scale in attrs).

    Returns
    -------
    xarray.Dataset
        ``storage_coefficients``, ``loss_coefficients`` over (..., ``degree``);
        attrs ``representation="loglog_polynomial"``, ``frequency_min``,
        ``frequency_max``, ``log_frequency_center``, ``log_frequency_scale``,
        ``reference_temperature``, ``deformation``.

    Examples
    --------
    >>> import fricxr
    >>> sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    >>> master = fricxr.dma.master_curve(sweeps, fricxr.dma.shift_factors(sweeps, 20.0))
    >>> poly = fricxr.dma.fit_polynomial(master, degree=8)
    >>> poly.sizes["degree"], poly.attrs["representation"]
    (9, 'loglog_polynomial')
    """
    master = conform_input(master, "master_curve", "fit_polynomial")
    if not (isinstance(degree, (int, np.integer)) and degree >= 1):
        raise SchemaError(f"fit_polynomial: degree={degree!r}; give an integer >= 1.")
    f = master["frequency"].values
    x = np.log10(f)
    center, scale = 0.5 * (x.max() + x.min()), max(0.5 * (x.max() - x.min()), 1e-12)
    z = (x - center) / scale
    dims, coords, shape = _cases_of(master)
    data = {}
    for name, key in (("storage_modulus", "storage_coefficients"), ("loss_modulus", "loss_coefficients")):
        arr = np.empty(shape + [degree + 1])
        for sel, vals in iter_cases(master[name].transpose(*dims, "frequency"), "frequency"):
            arr[tuple(sel.values()) if sel else ()] = _polyfit_kernel(z, log10_positive(vals), degree)
        data[key] = (dims + ["degree"], arr, {"units": "1", "long_name": f"coefficients of log10 {name} in z"})
    ds = xr.Dataset(data, coords={**coords, "degree": np.arange(degree + 1)})
    ds.attrs = {"representation": "loglog_polynomial", "frequency_min": float(f.min()),
                "frequency_max": float(f.max()), "log_frequency_center": float(center),
                "log_frequency_scale": float(scale),
                "reference_temperature": float(master.attrs["reference_temperature"]),
                "deformation": master.attrs.get("deformation", "shear")}
    return schema.add_provenance(ds, "dma.fit_polynomial", parameters={"degree": degree})


def polynomial_log_moduli(rep, logf, derivative=False):
    """log10 G', log10 G'' (and their d/dlog10 f) of a :func:`fit_polynomial` representation (kernel).

    ``logf`` is log10 f [Hz]; results have the case dims of ``rep`` first, then the points.
    """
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
    """Non-negative Prony strengths fitting G'(w), G''(w) in relative terms (kernel; THEORY.md §11.2).

    Minimises sum ((G'_model - G')/G')^2 + ((G''_model - G'')/G'')^2 with
    g_i >= 0, G_e >= 0.  ``smoothing`` adds a penalty on the second
    difference of the column-scaled strengths (0 = plain NNLS).  Points that
    are not finite and positive are left out.

    Returns
    -------
    g : ndarray (N,)   strengths [Pa]
    ge : float         equilibrium modulus [Pa]
    """
    Ks, Kl = prony_kernels(omega, tau)
    okS = np.isfinite(storage) & (storage > 0)
    okL = np.isfinite(loss) & (loss > 0)
    ge_col = np.r_[(1.0 if equilibrium else 0.0) / storage[okS], np.zeros(okL.sum())]
    M = np.hstack([np.vstack([Ks[okS] / storage[okS, None], Kl[okL] / loss[okL, None]]), ge_col[:, None]])
    b = np.ones(M.shape[0])
    scale = np.linalg.norm(M, axis=0)
    scale[scale == 0] = 1.0
    Ms = M / scale
    if smoothing > 0:
        D = np.diff(np.eye(tau.size), 2, axis=0)
        Ms = np.vstack([Ms, np.hstack([smoothing * D, np.zeros((D.shape[0], 1))])])
        b = np.concatenate([b, np.zeros(D.shape[0])])
    from scipy.optimize import nnls   # on use: scipy.optimize costs 0.1 s at import

    sol, _ = nnls(Ms, b, maxiter=50 * M.shape[1])
    sol = sol / scale
    return sol[:-1], float(sol[-1])


#: fit_prony warns when the rms relative residual of E', E'' or tan delta in a frequency decade exceeds this
PRONY_FOLLOW_LIMIT = 0.10
_QUALITY = (("storage", "E'"), ("loss", "E''"), ("tan_delta", "tan delta"))


def _band_residuals(f, edges, storage, loss, ms, ml):
    """rms relative residual model/data - 1 of E', E'', tan delta per decade of frequency (NaN: no data)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = {"storage": ms / storage - 1.0, "loss": ml / loss - 1.0,
               "tan_delta": (ml / ms) / (loss / storage) - 1.0}
    band = np.clip(np.searchsorted(edges, np.log10(f), side="right") - 1, 0, edges.size - 2)
    out = {}
    for key, r in rel.items():
        vals = np.full(edges.size - 1, np.nan)
        for b in range(edges.size - 1):
            sel = (band == b) & np.isfinite(r)
            if sel.any():
                vals[b] = float(np.sqrt(np.mean(r[sel] ** 2)))
        out[key] = vals
    return out


def _attach_quality(ds, dims, shape, edges, bands_all):
    """Per-decade residuals as variables ``fit_residual_<storage|loss|tan_delta>`` over ``frequency_band``."""
    centre = 10.0 ** (0.5 * (edges[:-1] + edges[1:]))
    worst = 0.0
    for key, label in _QUALITY:
        arr = np.array([b[key] for b in bands_all]).reshape(shape + [centre.size])
        ds[f"fit_residual_{key}"] = (dims + ["frequency_band"], arr,
                                     {"units": "1", "long_name": f"rms relative residual of {label} of the Prony "
                                                                 "fit per decade of frequency"})
        if np.isfinite(arr).any():
            worst = max(worst, float(np.nanmax(arr)))
    ds = ds.assign_coords(frequency_band=("frequency_band", centre,
                                          {"units": "Hz", "long_name": "centre of the decade of frequency"}))
    ds.attrs["fit_residual_max"] = worst
    if worst > PRONY_FOLLOW_LIMIT:
        bad = [f"{label} {float(np.nanmax(ds[f'fit_residual_{key}'])):.0%}" for key, label in _QUALITY
               if np.isfinite(ds[f"fit_residual_{key}"].values).any()]
        warnings.warn(f"fit_prony: the Prony series cannot follow the master curve: the rms residual of a decade "
                      f"reaches {', '.join(bad)} (limit {PRONY_FOLLOW_LIMIT:.0%}; see fit_residual_*); the data may be "
                      "noisy or not Kramers-Kronig consistent — use the tabulated curve as given "
                      "(material_representation='tabulated') in the friction models.", DataQualityWarning,
                      stacklevel=3)
    return ds


def fit_prony(master, *, per_decade=2.0, tau_range=None, equilibrium=True, smoothing=0.0) -> xr.Dataset:
    """Fit a Kramers-Kronig-consistent generalized Maxwell (Prony) series to a master curve (THEORY.md §11.2).

    Parameters
    ----------
    master : xarray.Dataset
        Master curve (storage and loss modulus over reduced frequency [Hz]);
        extra dims (e.g. ``filler`` or ``sample``) give one series per case,
        NaN-padded (ragged) cases included.
    per_decade : float
        Relaxation times per decade; the grid is 10^(k/per_decade) for
        integer k (decade-aligned), so grids of different compounds coincide.
    tau_range : (float, float), optional
        [s]; default 1/(2 pi f_max)/3 .. 3/(2 pi f_min), widened to the
        decade-aligned grid.
    equilibrium : bool
        Fit an equilibrium modulus G_e >= 0 (else G_e = 0: a liquid).
    smoothing : float
        Second-difference penalty on the strengths (0: plain NNLS).

    Returns
    -------
    xarray.Dataset
        The Prony material (schema kind ``"prony"``): ``relaxation_strength``
        over (..., ``relaxation_time``), ``equilibrium_modulus`` over (...),
        attrs ``representation="prony"``, ``deformation``,
        ``reference_temperature``, ``frequency_min``, ``frequency_max``,
        ``fit_rms_log`` (largest rms log10 misfit of G', G'' over the cases); the quality
        report ``fit_residual_storage``, ``fit_residual_loss``, ``fit_residual_tan_delta``
        (rms relative residual per decade of frequency, over ``frequency_band`` [Hz]) and
        attrs ``fit_residual_max``; a DataQualityWarning when a decade's residual exceeds
        :data:`PRONY_FOLLOW_LIMIT` (10 %).

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> truth = fricxr.dma.synthetic_compound(300.0, 0.6, per_decade=10)
    >>> f = np.logspace(-2, 8, 60)
    >>> ev = fricxr.dma.evaluate(truth, f)
    >>> master = fricxr.constructors.master_curve_dataset(f, ev.storage_modulus.values, ev.loss_modulus.values,
    ...                                     reference_temperature=20.0)
    >>> prony = fricxr.dma.fit_prony(master)
    >>> bool(prony.attrs["fit_rms_log"] < 0.01)
    True
    >>> np.log10(prony.relaxation_time.values[:2]).tolist()   # 10^(k/2): decade-aligned
    [-9.5, -9.0]
    """
    master = conform_input(master, "master_curve", "fit_prony")
    per_decade = float(per_decade)
    if not (np.isfinite(per_decade) and per_decade > 0):
        raise SchemaError(f"fit_prony: per_decade={per_decade!r}; give a positive number of terms per decade.")
    f = master["frequency"].values
    omega = 2 * np.pi * f
    if tau_range is None:
        tau_range = (1.0 / omega.max() / 3.0, 3.0 / omega.min())
    tau_range = tuple(float(v) for v in np.atleast_1d(
        schema.check_parameter("relaxation_time", tau_range, what="fit_prony: tau_range")))
    if len(tau_range) != 2 or not tau_range[0] < tau_range[1]:
        raise SchemaError(f"fit_prony: tau_range={tau_range}; give (tau_min, tau_max) with tau_min < tau_max [s].")
    tau = decade_grid(tau_range[0], tau_range[1], per_decade)
    dims, coords, shape = _cases_of(master)
    g_all = np.empty(shape + [tau.size])
    ge_all = np.empty(shape)
    rms_all, bands_all = [], []
    edges = np.arange(np.floor(np.log10(f.min())), np.ceil(np.log10(f.max())) + 1.0)
    if edges.size < 2:
        edges = np.array([np.floor(np.log10(f.min())), np.floor(np.log10(f.min())) + 1.0])
    S = master["storage_modulus"].transpose(*dims, "frequency")
    L = master["loss_modulus"].transpose(*dims, "frequency")
    for (sel, s_vals), (_, l_vals) in zip(iter_cases(S, "frequency"), iter_cases(L, "frequency")):
        if np.sum(np.isfinite(s_vals) & (s_vals > 0)) < 3:
            raise FitError(f"fit_prony: fewer than 3 positive storage values for case {sel}; check the master curve.")
        g, ge = prony_nnls(omega, s_vals, l_vals, tau, equilibrium=equilibrium, smoothing=smoothing)
        key = tuple(sel.values()) if sel else ()
        g_all[key], ge_all[key] = g, ge
        ms, ml = prony_moduli(omega, tau, g, ge)
        r = np.concatenate([log10_positive(ms / s_vals), log10_positive(ml / l_vals)])
        rms_all.append(float(np.sqrt(np.mean(r[np.isfinite(r)] ** 2))))
        bands_all.append(_band_residuals(f, edges, s_vals, l_vals, ms, ml))
    ds = xr.Dataset(
        {"relaxation_strength": (dims + ["relaxation_time"], g_all),
         "equilibrium_modulus": (dims, ge_all)},
        coords={**coords, "relaxation_time": tau},
        attrs={"representation": "prony", "deformation": master.attrs.get("deformation", "shear"),
               "reference_temperature": float(master.attrs["reference_temperature"]),
               "frequency_min": float(f.min()), "frequency_max": float(f.max()),
               "fit_rms_log": float(max(rms_all)), "tau_per_decade": per_decade},
    )
    ds = label_moduli(schema.annotate(ds))
    ds = _attach_quality(ds, dims, shape, edges, bands_all)
    return schema.add_provenance(ds, "dma.fit_prony", parameters={"per_decade": per_decade, "tau_range": list(tau_range),
                                                              "equilibrium": equilibrium, "smoothing": smoothing})


# --------------------------------------------------------------------------
# evaluation with an explicit extrapolation policy
# --------------------------------------------------------------------------

def representation_kind(rep):
    """'prony' or 'loglog_polynomial' (SchemaError for anything else)."""
    kind = rep.attrs.get("representation") if isinstance(rep, xr.Dataset) else None
    if kind not in REPRESENTATIONS:
        raise SchemaError("evaluate: expected a representation Dataset from fit_prony, fit_polynomial or "
                          "synthetic_compound (attrs['representation'] 'prony' or 'loglog_polynomial').")
    return kind


def moduli_numpy(rep, kind, f):
    """(storage, loss) arrays of shape (*lead, K) at frequencies f (K,) [Hz]."""
    if kind == "prony":
        g = rep["relaxation_strength"].transpose(..., "relaxation_time").values
        ge = rep["equilibrium_modulus"].values
        return prony_moduli(2 * np.pi * f, rep["relaxation_time"].values, g, ge)
    ls, ll = polynomial_log_moduli(rep, np.log10(f))
    return 10.0 ** ls, 10.0 ** ll


def lead_dims(rep, kind=None):
    """Case dims of a representation (all dims but relaxation_time / degree)."""
    kind = kind or representation_kind(rep)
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

    Examples
    --------
    >>> import fricxr
    >>> material = fricxr.dma.synthetic_compound(300.0, 0.45, 1.0e6)    # E_inf/E_0, m, E_0 [Pa]
    >>> moduli = fricxr.dma.evaluate(material, [1e-12, 1.0, 1e12], extrapolation="model")
    >>> (moduli["storage_modulus"] / 1e6).round(1).values.tolist()     # MPa: rubbery ... glassy
    [1.0, 1.7, 300.0]
    """
    kind = representation_kind(representation)
    if kind == "prony":
        representation = conform_input(representation, "prony", "evaluate")
    if extrapolation not in POLICIES:
        raise SchemaError(f"evaluate: extrapolation={extrapolation!r}; use one of {POLICIES}.")
    if isinstance(frequency, xr.DataArray):
        fda = frequency
        if fda.ndim != 1:
            raise SchemaError("evaluate: frequency must be 1-D; flatten it (e.g. .stack(point=...)) first.")
    else:
        try:
            vals = np.atleast_1d(np.asarray(frequency, dtype=float))
        except (TypeError, ValueError):
            raise SchemaError(f"evaluate: frequency={frequency!r} is not numeric; give frequencies [Hz].") from None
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
        S, L = moduli_numpy(representation, kind, f)
    elif extrapolation == "clamp":
        S, L = moduli_numpy(representation, kind, np.clip(f, fmin, fmax))
    else:  # end slope in log-log
        fc = np.clip(f, fmin, fmax)
        S, L = moduli_numpy(representation, kind, fc)
        h = 1e-3
        edges = np.array([fmin, fmin * 10 ** h, fmax * 10 ** -h, fmax])
        Se, Le = moduli_numpy(representation, kind, edges)
        dx = np.log10(f / fc)
        for arr, E in ((S, Se), (L, Le)):
            with np.errstate(divide="ignore", invalid="ignore"):
                slope_lo = (np.log10(E[..., 1]) - np.log10(E[..., 0])) / h
                slope_hi = (np.log10(E[..., 3]) - np.log10(E[..., 2])) / h
            fac = np.where(out_lo, slope_lo[..., None] * dx, 0.0) + np.where(out_hi, slope_hi[..., None] * dx, 0.0)
            arr *= 10.0 ** fac
    lead = lead_dims(representation, kind)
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
    return label_moduli(schema.annotate(ds))


__all__ = ["fit_polynomial", "polynomial_log_moduli", "prony_nnls", "fit_prony", "evaluate", "representation_kind",
           "lead_dims", "moduli_numpy", "POLICIES", "REPRESENTATIONS"]
