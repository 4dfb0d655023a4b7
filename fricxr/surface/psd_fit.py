"""Self-affine fits of a power spectrum: the DIK descriptors from a PSD (THEORY.md §2.5, §16.1).

Two routes, both returning the descriptors in the form of
:func:`fricxr.surface.fit_bifractal` (D1, D2, xi_perp, xi_par, lambda2 with
``_stderr``, ``correlation``), plus the spectral view of the result: the
Hurst exponents ``hurst1``/``hurst2`` (H = 3 − D), the roll-off
``roll_off_wavenumber`` q0 and the cross-over ``crossover_wavenumber`` q2 of
:func:`fricxr.surface.bifractal_psd` [1/m].

* ``method="hdc"`` (default): the PSD is turned into the HDC it implies
  (exactly: C_z(λ) = 2 ∫ (1 − cos qλ) C⁺ dq for a profile PSD, 4π ∫ q C (1 − J0(qλ)) dq
  for an areal one; flat below the first wavenumber) and that HDC is fitted
  with the bifractal HDC model — the descriptors mean exactly what the DIK
  model expects of them.
* ``method="spectrum"``: log-space least squares of the PSD itself against
  :func:`bifractal_psd_arrays` (roll-off q0, Hurst exponents, cross-over),
  started from the ``"hdc"`` result and from a grid search of the piecewise
  power law in log-log space (the better fit is kept).

On the spectrum of a synthetic bifractal profile (``synthetic_profile``, whose
HDC follows the sharp-cornered model) the ``"hdc"`` route returns the
generating descriptors (D within 0.02, lengths within 6 %); on the idealised
per-range spectrum of :func:`bifractal_psd` the ``"spectrum"`` route returns its
parameters exactly, while the ``"hdc"`` route returns the descriptors of that
spectrum's (rounder) HDC, e.g. D1 = 2.44, D2 = 2.20 for the reference granite
(2.37, 2.14).  The sharp-cornered HDC model and the
  piecewise power-law PSD are not exact transforms of each other near the
  corners, so the lengths differ somewhat from the ``"hdc"`` route.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

import warnings

from .. import fitresult, schema
from ..errors import FitError, FitWarning, ModelError
from .bifractal import fit_bifractal_arrays, fit_monofractal_arrays
from .fit import ROUGHNESS_FIT_FLAGS as FIT_FLAGS, auto_lag_max
from .psd_convert import bifractal_psd_arrays, hdc_from_psd_arrays, psd_of

__all__ = ["fit_psd", "psd_hdc_lags", "band_flag"]

BIFRACTAL = ("D1", "D2", "xi_perp", "xi_par", "lambda2")
MONOFRACTAL = ("D1", "xi_perp", "xi_par")

#: a fitted length more than this factor outside the sampled wavelengths 2π/q_max … 2π/q_min is flagged
BAND_TOLERANCE = 2.0


def band_flag(values, q):
    """``(flag, notes)``: ``outside_sampled_band`` when λ2 or ξ∥ lies beyond the sampled wavelengths.

    The PSD samples wavelengths 2π/q_max … 2π/q_min; a cross-over λ2 below
    (2π/q_max)/:data:`BAND_TOLERANCE` or a cut-off ξ∥ above
    :data:`BAND_TOLERANCE`·2π/q_min is an extrapolation of the fitted law, not
    a property of the data (e.g. λ2 = 12 nm from a profile sampled at 1 mm).
    """
    lo, hi = 2 * np.pi / float(q[-1]), 2 * np.pi / float(q[0])
    notes = []
    if "lambda2" in values and values["lambda2"] < lo / BAND_TOLERANCE:
        notes.append(f"fit_psd: lambda2 = {values['lambda2']:.3g} m lies below the shortest sampled wavelength "
                     f"{lo:.3g} m (2 pi/q_max); it is an extrapolation: treat it as 'below {lo:.3g} m' or fit the "
                     "monofractal model (model='monofractal').")
    if values["xi_par"] > BAND_TOLERANCE * hi:
        notes.append(f"fit_psd: xi_par = {values['xi_par']:.3g} m lies beyond the longest sampled wavelength "
                     f"{hi:.3g} m (2 pi/q_min); measure a longer profile or fix the range with q_min.")
    return (FIT_FLAGS.bit("outside_sampled_band") if notes else 0), notes


def psd_hdc_lags(q, per_decade=15):
    """Log-spaced lags [m] from π/q_max to π/(2 q_min) (the lags a profile with these wavenumbers resolves)."""
    lo, hi = math.pi / q[-1], math.pi / (2.0 * q[0])
    return np.logspace(math.log10(lo), math.log10(hi), int(per_decade * math.log10(hi / lo)) + 1)


def _spectral_start(q, c, dimension, roll_off):
    """Descriptors from a grid search of the piecewise power law (flat, e1, e2) in log-log space, or None."""
    from .psd_convert import _I, self_affine_factor

    ok = np.isfinite(c) & (c > 0)
    u, y = np.log10(q[ok]), np.log10(c[ok])
    cand = np.linspace(u[0], u[-1], 31)[1:-1]
    i, j = np.triu_indices(cand.size, k=1)
    a, b = cand[i], cand[j]                                  # u0 < u2
    X = np.stack([np.ones((a.size, u.size)), -np.maximum(u[None] - a[:, None], 0.0),
                  -np.maximum(u[None] - b[:, None], 0.0)], axis=-1)
    XtX = np.einsum("pni,pnj->pij", X, X)
    good = np.abs(np.linalg.det(XtX)) > 1e-12
    coef = np.zeros((a.size, 3))
    coef[good] = np.linalg.solve(XtX[good], np.einsum("pni,n->pi", X, y)[good][..., None])[..., 0]
    off = 1.0 if dimension == 1 else 2.0
    e1, e2 = coef[:, 1], coef[:, 1] + coef[:, 2]
    h1, h2 = (e1 - off) / 2, (e2 - off) / 2
    good &= (h1 > 0.02) & (h1 < 0.98) & (h2 > 0.02) & (h2 < 0.98)
    if not np.any(good):
        return None
    sse = np.sum((np.einsum("pni,pi->pn", X, coef) - y) ** 2, axis=1)
    k = np.flatnonzero(good)[np.argmin(sse[good])]
    H1, H2, q0, q2 = h1[k], h2[k], 10 ** a[k], 10 ** b[k]
    B1 = 10 ** coef[k, 0] * q0 ** e1[k]
    A1 = B1 / 2 if dimension == 1 else B1 / self_affine_factor(H1)
    a1 = 4 * _I(H1) * A1
    if dimension == 1:
        var = B1 * q0 ** (-2 * H1) * (1 + 1 / (2 * H1))
    else:
        var = np.pi * B1 * q0 ** (-2 * H1) * (1 + 1 / H1)
    xi_perp = math.sqrt(2 * var)
    xi_par = (xi_perp**2 / a1) ** (1 / (2 * H1))
    kappa = _I(H1) / _I(H2) * (1.0 if dimension == 1 else self_affine_factor(H2) / self_affine_factor(H1))
    lam2 = kappa ** (1 / (2 * (H2 - H1))) / q2 if abs(H2 - H1) > 1e-3 else 2 * math.pi / q2
    if roll_off == "xi_par":
        xi_par = 2 * math.pi / q0
    return {"D1": 3 - H1, "D2": 3 - H2, "xi_perp": xi_perp, "xi_par": xi_par, "lambda2": min(lam2, 0.9 * xi_par)}


def _spectrum_fit(q, c, starts, dimension, roll_off, mono):
    best = None
    for start in starts:
        if start is None:
            continue
        res = _spectrum_fit_one(q, c, start, dimension, roll_off, mono)
        if best is None or res.chisqr < best.chisqr:
            best = res
    return best


def _spectrum_fit_one(q, c, start, dimension, roll_off, mono):
    import lmfit

    ok = np.isfinite(c) & (c > 0)
    q, y = q[ok], np.log10(c[ok])
    p = lmfit.Parameters()
    p.add("D1", value=min(max(start["D1"], 2.01), 2.99), min=2.0, max=3.0)
    if mono:
        p.add("D2", expr="D1")
        p.add("lambda2", value=1e-3 * start["xi_par"], vary=False)
    else:
        p.add("D2", value=min(max(start["D2"], 2.01), 2.99), min=2.0, max=3.0)
        p.add("lambda2", value=start["lambda2"], min=0.1 * math.pi / q[-1], max=start["xi_par"] * 10)
    p.add("xi_perp", value=start["xi_perp"], min=0.0)
    p.add("xi_par", value=start["xi_par"], min=0.1 * math.pi / q[-1], max=100 * 2 * math.pi / q[0])

    def residual(par):
        v = par.valuesdict()
        model, _, _ = bifractal_psd_arrays(q, v["D1"], v["D2"], v["xi_perp"], v["xi_par"], v["lambda2"],
                                           dimension=dimension, roll_off=roll_off)
        r = np.log10(model) - y
        return np.where(np.isfinite(r), r, 10.0)

    return lmfit.minimize(residual, p, method="leastsq")


def _one(q, c, dimension, model, method, roll_off):
    names = BIFRACTAL if model == "bifractal" else MONOFRACTAL
    lag = psd_hdc_lags(q)
    cz = hdc_from_psd_arrays(lag, q, c, dimension)
    kernel = fit_bifractal_arrays if model == "bifractal" else fit_monofractal_arrays
    lag_max, _ = auto_lag_max(lag, cz)         # the fit window of fit_bifractal's default (roads: no megatexture)
    res = kernel(lag, cz, lag_max=lag_max)
    if method == "spectrum":
        start = {k: res.params[k].value for k in names}
        start.setdefault("D2", start["D1"])
        start.setdefault("lambda2", 1e-3 * start["xi_par"])
        starts = [start] if model == "monofractal" else [start, _spectral_start(q, c, dimension, roll_off)]
        res = _spectrum_fit(q, c, starts, dimension, roll_off, model == "monofractal")
    ds = fitresult.to_dataset(res, names=list(names))
    v = {k: float(res.params[k].value) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2") if k in res.params}
    if model == "monofractal":
        v["D2"], v["lambda2"] = v["D1"], 1e-3 * v["xi_par"]
    _, q0, q2 = bifractal_psd_arrays(q[:1], v["D1"], v["D2"], v["xi_perp"], v["xi_par"], v["lambda2"],
                                     dimension=dimension, roll_off=roll_off)
    ds["hurst1"] = xr.DataArray(3.0 - v["D1"], attrs={"units": "1", "long_name": "Hurst exponent of the mesoscopic range"})
    if model == "bifractal":
        ds["hurst2"] = xr.DataArray(3.0 - v["D2"], attrs={"units": "1", "long_name": "Hurst exponent of the microscopic range"})
        ds["crossover_wavenumber"] = xr.DataArray(float(q2), attrs={"units": "1/m", "long_name": "cross-over wavenumber q2"})
    ds["roll_off_wavenumber"] = xr.DataArray(float(q0), attrs={"units": "1/m",
                                                               "long_name": f"roll-off wavenumber q0 ({roll_off})"})
    flag, notes = band_flag({k: float(res.params[k].value) for k in names}, q)
    for note in notes:
        warnings.warn(note, FitWarning, stacklevel=4)
    return FIT_FLAGS.attach(ds, xr.DataArray(np.int32(flag)))


def fit_psd(psd, *, model: str = "bifractal", method: str = "hdc", roll_off: str = "variance",
            q_min: float | None = None, q_max: float | None = None) -> xr.Dataset:
    """Bifractal (or monofractal) descriptors of a surface from its PSD (module docstring).

    Parameters
    ----------
    psd : xarray.Dataset
        ``psd`` over ``wavenumber`` with ``psd_dimension`` 1 (profile, m^3) or
        2 (areal, m^4); a log-binned PSD (``psd(profile, bins=10)``) fits best.
        Other dims (``substrate``) are fitted case by case.
    model : {'bifractal', 'monofractal'}
        Two scaling ranges (D1, D2, ξ⊥, ξ∥, λ2) or one (D1, ξ⊥, ξ∥).
    method : {'hdc', 'spectrum'}
        Fit the HDC implied by the PSD (default) or the PSD itself.
    roll_off : {'variance', 'xi_par'}
        Roll-off convention of the spectral model (:func:`bifractal_psd`).
    q_min, q_max : float, optional
        Wavenumber range to use [1/m].

    Returns
    -------
    xarray.Dataset
        As :func:`fit_bifractal`: ``D1``, ``D2``, ``xi_perp``, ``xi_par``,
        ``lambda2`` with ``_stderr`` and ``correlation``; plus ``hurst1``,
        ``hurst2``, ``roll_off_wavenumber``, ``crossover_wavenumber`` [1/m];
        ``roughness_flag`` with ``flag_outside_sampled_band`` (λ2 or ξ∥ more than a
        factor 2 outside the sampled wavelengths 2π/q_max … 2π/q_min, with a
        :class:`~fricxr.errors.FitWarning`, :func:`band_flag`).  Feed it to
        :func:`fricxr.friction.simulate` together with a summit parameter ``s``.

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> table = fricxr.datasets.load("busse2010_surfaces").sel(substrate="granite")
    >>> c = fricxr.surface.bifractal_psd(table, np.logspace(1.5, 6, 91), psd_dimension=1)
    >>> fit = fricxr.surface.fit_psd(c, method="spectrum")
    >>> round(float(fit.D1), 2), round(float(fit.D2), 2)
    (2.37, 2.14)
    """
    if model not in ("bifractal", "monofractal"):
        raise ModelError(f"fit_psd: model={model!r}; use 'bifractal' or 'monofractal'.")
    if method not in ("hdc", "spectrum"):
        raise ModelError(f"fit_psd: method={method!r}; use 'hdc' or 'spectrum'.")
    c, dim = psd_of(psd, what="fit_psd")
    q_min, q_max = (None if q is None else schema.check_parameter("wavenumber", q, what=f"fit_psd: {name}", scalar=True)
                    for name, q in (("q_min", q_min), ("q_max", q_max)))  # [1/m]; '1/mm', units attrs converted
    if q_min is not None or q_max is not None:
        c = c.sel(wavenumber=slice(q_min, q_max))
    q = c["wavenumber"].values
    if q.size < 8:
        raise FitError(f"fit_psd: only {q.size} wavenumbers in the fit range; need at least 8.")
    rest = [d for d in c.dims if d != "wavenumber"]
    if not rest:
        out = _one(q, c.values, dim, model, method, roll_off)
    else:
        stacked = c.stack(case=rest).transpose("case", "wavenumber")
        parts = [_one(q, stacked.isel(case=i).values, dim, model, method, roll_off) for i in range(stacked.sizes["case"])]
        out = xr.concat(parts, dim="case", combine_attrs="drop_conflicts").assign_coords(case=stacked["case"]).unstack("case")
    out = schema.annotate(out)
    out.attrs.update(model=f"fit_psd {model}", fit_method=method, roll_off=roll_off, psd_dimension=dim,
                     fit_wavenumber_min=float(q[0]), fit_wavenumber_max=float(q[-1]))
    if "sampling_step" in getattr(psd, "attrs", {}):
        out.attrs["sampling_step"] = float(psd.attrs["sampling_step"])
    return schema.add_provenance(out, "surface.fit_psd", parameters={"model": model, "method": method,
                                                                      "roll_off": roll_off})
