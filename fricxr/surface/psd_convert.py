"""Profile (1-D) and isotropic areal (2-D) power spectra: conversions and the bifractal PSD.

Conventions (THEORY.md §16.1)
-----------------------------
* 1-D, ``psd_dimension = 1``: fricxr's one-sided profile PSD C⁺(q) [m^3] with
  ∫_0^∞ C⁺ dq = ⟨h²⟩ (:func:`fricxr.surface.psd`).  The two-sided C1 = C⁺/2.
* 2-D, ``psd_dimension = 2``: the isotropic areal PSD C(q) [m^4], q = |q|, with
  ⟨h²⟩ = 2π ∫_0^∞ q C(q) dq and ⟨|∇h|²⟩ = 2π ∫_0^∞ q³ C(q) dq.

Profile of an isotropic surface (exact): C1(q_x) = ∫ C(√(q_x² + q_y²)) dq_y,
inverted by Abel's formula C(q) = −(1/π) ∫_q^∞ C1'(k) / √(k² − q²) dk.  With
k = q cosh t both become regular integrals,

    C1(q) = 2 ∫_0^∞ C(q cosh t) q cosh t dt,      C(q) = −(1/π) ∫_0^∞ C1'(q cosh t) dt,

evaluated by Simpson's rule in t (uniform in ln k for large t) on a PCHIP
interpolant of ln C over ln q, continued beyond the last wavenumber by the
power law of the last decade (``tail_slope`` in the attrs).

Self-affine segment C = K q^{−2(1+H)}: C1 = K q^{−(1+2H)} √π Γ(H+½)/Γ(H+1), so
C = C1 Γ(H+1)/(√π Γ(H+½) q) (C1 two-sided).

Bifractal surface (THEORY.md §2.5, §16.1): in each scaling range the HDC
C_z = a λ^{2H} belongs to C1 = A |q|^{−(1+2H)} with A = a/(4 I(H)),
I(H) = π/(2 Γ(1+2H) sin πH); the two ranges meet where their power laws cross
(continuous PSD) and below the roll-off q0 the PSD is flat.  ``roll_off``:
``"variance"`` (default) puts q0 where the variance is ξ⊥²/2, so the HDC of the
PSD has the model's plateau ξ⊥² and the model's power laws (its corner at ξ∥ is
rounded); ``"xi_par"`` takes q0 = 2π/ξ∥, whose variance is far lower (about
14 % of ξ⊥²/2 for the reference granite) while the slopes, which dominate
friction, are the same.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import scipy.special
import xarray as xr

from .. import schema
from ..errors import DataQualityWarning, ModelError, SchemaError

__all__ = ["psd_2d", "psd_1d", "bifractal_psd", "bifractal_psd_arrays", "self_affine_factor",
           "hdc_from_psd_arrays", "psd_of", "psd_dataset", "tail_slope", "ROLL_OFFS"]

ROLL_OFFS = ("variance", "xi_par")
_T_PER_DECADE = 256     # Simpson nodes per decade of k in the projection integrals
_TAIL_DECADES = 6.0     # decades of power-law continuation beyond the last wavenumber


# --------------------------------------------------------------------------
# kernels
# --------------------------------------------------------------------------

def self_affine_factor(H):
    """Γ(H+1)/(√π Γ(H+½)) [1]: C(q) = factor · C1(q)/q for a self-affine segment (C1 two-sided)."""
    H = np.asarray(H, dtype=float)
    return np.exp(scipy.special.gammaln(H + 1.0) - scipy.special.gammaln(H + 0.5)) / math.sqrt(math.pi)


def _I(H):
    H = np.asarray(H, dtype=float)
    return np.pi / (2.0 * scipy.special.gamma(1.0 + 2.0 * H) * np.sin(np.pi * H))


def tail_slope(q, c, decades=1.0):
    """Log-log slope of ``c`` over the last ``decades`` of ``q`` (least squares; at least 3 points)."""
    q, c = np.asarray(q, float), np.asarray(c, float)
    ok = np.isfinite(c) & (c > 0)
    q, c = q[ok], c[ok]
    sel = q >= q[-1] / 10.0**decades
    if sel.sum() < 3:
        sel = np.zeros(q.size, bool)
        sel[-min(3, q.size):] = True
    return float(np.polyfit(np.log(q[sel]), np.log(c[sel]), 1)[0])


class _LogLog:
    """PCHIP interpolant of ln c over ln q, continued as a power law beyond both ends."""

    def __init__(self, q, c, slope_hi=None):
        ok = np.isfinite(c) & (c > 0)
        if ok.sum() < 3:
            raise SchemaError("psd: fewer than 3 positive, finite values; nothing to convert.")
        self.lq, self.lc = np.log(q[ok]), np.log(c[ok])
        import scipy.interpolate   # on use: 0.15 s at import

        self.f = scipy.interpolate.PchipInterpolator(self.lq, self.lc, extrapolate=False)
        self.df = self.f.derivative()
        self.slope_hi = tail_slope(q[ok], c[ok]) if slope_hi is None else slope_hi
        self.slope_lo = 0.0

    def __call__(self, lq):
        lq = np.asarray(lq, float)
        lo, hi = self.lq[0], self.lq[-1]
        inner = self.f(np.clip(lq, lo, hi))
        return np.where(lq > hi, self.lc[-1] + self.slope_hi * (lq - hi),
                        np.where(lq < lo, self.lc[0] + self.slope_lo * (lq - lo), inner))

    def slope(self, lq):
        lq = np.asarray(lq, float)
        lo, hi = self.lq[0], self.lq[-1]
        return np.where(lq > hi, self.slope_hi, np.where(lq < lo, self.slope_lo, self.df(np.clip(lq, lo, hi))))


def _t_grid(q, q_top):
    """Simpson nodes t (uniform) from 0 to arccosh(q_top/q) for every q (shape (nq, nt))."""
    tmax = np.arccosh(np.maximum(q_top / q, 1.0 + 1e-12))
    n = int(math.ceil(_T_PER_DECADE * float(tmax.max()) / math.log(10.0)))
    n += n % 2
    n = max(n, 64)
    u = np.linspace(0.0, 1.0, n + 1)
    w = np.full(n + 1, 2.0)
    w[1::2] = 4.0
    w[0] = w[-1] = 1.0
    return tmax[:, None] * u[None, :], (tmax / (3.0 * n))[:, None] * w[None, :]


def abel_2d_arrays(q, c1_one_sided):
    """Exact isotropic 2-D PSD [m^4] from a one-sided profile PSD [m^3] (module docstring).

    Returns (C2 at q, slope of the power-law continuation).
    """
    q = np.asarray(q, float)
    c1 = 0.5 * np.asarray(c1_one_sided, float)
    ip = _LogLog(q, c1)
    if not ip.slope_hi < 0:
        raise ModelError(f"psd_2d: the profile PSD does not decrease at its largest wavenumbers (log-log slope "
                         f"{ip.slope_hi:.2f}); an instrument noise floor? Trim it (psd.sel(wavenumber=slice(None, q_max))).")
    t, w = _t_grid(q, q[-1] * 10.0**_TAIL_DECADES)
    lk = np.log(q)[:, None] + np.log(np.cosh(t))
    deriv = np.exp(ip(lk) - lk) * ip.slope(lk)          # dC1/dk
    return -(w * deriv).sum(axis=1) / np.pi, ip.slope_hi


def project_1d_arrays(q, c2):
    """One-sided profile PSD [m^3] of an isotropic surface with the 2-D PSD ``c2`` [m^4] (exact projection)."""
    q = np.asarray(q, float)
    ip = _LogLog(q, np.asarray(c2, float))
    if not ip.slope_hi < -1.0:
        raise ModelError(f"psd_1d: the 2-D PSD falls off as q^{ip.slope_hi:.2f} at its end; the projection needs "
                         "a steeper decay than q^-1 (trim a noise floor).")
    t, w = _t_grid(q, q[-1] * 10.0**_TAIL_DECADES)
    k = q[:, None] * np.cosh(t)
    c1 = 2.0 * (w * np.exp(ip(np.log(k))) * k).sum(axis=1)
    return 2.0 * c1, ip.slope_hi


def _ranges(D1, D2, xi_perp, xi_par, lambda2, dimension):
    """Amplitudes B_i (C = B_i q^-e_i), exponents e_i and the cross-over q2 in ``dimension`` (1 one-sided, 2)."""
    H1, H2 = 3.0 - D1, 3.0 - D2
    a1 = xi_perp**2 * xi_par ** (-2 * H1)
    a2 = xi_perp**2 * (lambda2 / xi_par) ** (2 * H1) * lambda2 ** (-2 * H2)
    A1, A2 = a1 / (4 * _I(H1)), a2 / (4 * _I(H2))
    if dimension == 1:
        B1, B2, e1, e2 = 2 * A1, 2 * A2, 1 + 2 * H1, 1 + 2 * H2
    else:
        B1, B2 = A1 * self_affine_factor(H1), A2 * self_affine_factor(H2)
        e1, e2 = 2 + 2 * H1, 2 + 2 * H2
    same = np.abs(H2 - H1) < 1e-9
    with np.errstate(divide="ignore", invalid="ignore"):
        q2 = np.where(same, 2 * np.pi / lambda2, (B2 / B1) ** (1.0 / np.where(same, 1.0, e2 - e1)))
    return B1, B2, e1, e2, H1, H2, q2


def _roll_off(B1, B2, e1, e2, H1, H2, q2, xi_perp, xi_par, dimension, roll_off):
    if roll_off == "xi_par":
        return 2 * np.pi / xi_par
    # variance = alpha q0^(-2 H1) + beta; set it to xi_perp^2 / 2
    if dimension == 1:
        alpha = B1 * (1 + 1 / (2 * H1))
        beta = B2 * q2 ** (-2 * H2) / (2 * H2) - B1 * q2 ** (-2 * H1) / (2 * H1)
    else:
        alpha = np.pi * B1 * (1 + 1 / H1)
        beta = np.pi * (B2 * q2 ** (-2 * H2) / H2 - B1 * q2 ** (-2 * H1) / H1)
    rest = xi_perp**2 / 2 - beta
    with np.errstate(invalid="ignore", divide="ignore"):
        q0 = np.where(rest > 0, (rest / alpha) ** (-1.0 / (2 * H1)), np.nan)
    return q0


def bifractal_psd_arrays(q, D1, D2, xi_perp, xi_par, lambda2, *, dimension=2, roll_off="variance"):
    """Bifractal PSD (module docstring) at wavenumbers ``q`` [1/m]; returns (C, q0, q2).

    C is one-sided [m^3] for ``dimension=1`` and the isotropic areal PSD [m^4] for 2;
    q0 is the roll-off and q2 the cross-over wavenumber [1/m].  Arguments broadcast.
    """
    if roll_off not in ROLL_OFFS:
        raise ModelError(f"bifractal_psd: roll_off={roll_off!r}; use 'variance' or 'xi_par'.")
    if dimension not in (1, 2):
        raise ModelError(f"bifractal_psd: psd_dimension={dimension!r}; use 1 (profile) or 2 (areal).")
    D1, D2, xi_perp, xi_par, lambda2 = (np.asarray(a, float) for a in (D1, D2, xi_perp, xi_par, lambda2))
    q = np.asarray(q, float)
    B1, B2, e1, e2, H1, H2, q2 = _ranges(D1, D2, xi_perp, xi_par, lambda2, dimension)
    q0 = _roll_off(B1, B2, e1, e2, H1, H2, q2, xi_perp, xi_par, dimension, roll_off)
    q0 = np.minimum(q0, q2)
    x = [np.asarray(a)[..., None] for a in (B1, B2, e1, e2, q0, q2)]   # parameters against the q axis
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        meso = x[0] * q ** (-x[2])
        micro = x[1] * q ** (-x[3])
        flat = x[0] * x[4] ** (-x[2])
    c = np.where(q < x[4], flat, np.where(q < x[5], meso, micro))
    return (c[..., 0, :] if c.ndim > q.ndim and np.ndim(B1) == 0 else c), q0, q2


def hdc_from_psd_arrays(lag, q, c, dimension, per_decade=200):
    """HDC C_z(λ) [m^2] of a profile from a PSD (check function, THEORY.md §16.1).

    1-D: C_z = 2 ∫ (1 − cos qλ) C⁺ dq; 2-D: C_z = 4π ∫ q C (1 − J0(qλ)) dq, both in
    ln q on a fine grid from the PSD's first to its last wavenumber (flat below, nothing above).
    """
    q, c, lag = np.asarray(q, float), np.asarray(c, float), np.asarray(lag, float)
    ok = np.isfinite(c) & (c > 0)           # masked points are bridged by the interpolant
    q, c = q[ok], c[ok]
    ip = _LogLog(q, c)
    lq = np.linspace(math.log(q[0]), math.log(q[-1]), int(per_decade * math.log10(q[-1] / q[0])) + 1)
    qq = np.exp(lq)
    cc = np.exp(ip(lq))
    x = qq[None, :] * lag[:, None]
    if dimension == 1:
        f = 2.0 * (1 - np.cos(x)) * cc * qq
        low = 2.0 * c[0] * (q[0] - np.sin(q[0] * lag) / lag)
    else:
        f = 4 * np.pi * qq * cc * (1 - scipy.special.j0(x)) * qq
        low = 4 * np.pi * c[0] * (q[0] ** 2 / 2 - q[0] * scipy.special.j1(q[0] * lag) / lag)
    return np.trapezoid(f, lq, axis=1) + low


# --------------------------------------------------------------------------
# labelled functions
# --------------------------------------------------------------------------

def psd_of(obj, *, what="psd"):
    """Validated (``psd`` DataArray, psd_dimension) of a PSD Dataset (kind "psd")."""
    if isinstance(obj, xr.DataArray):
        obj = obj.rename("psd").to_dataset()
        obj.attrs = dict(obj["psd"].attrs)
    if not isinstance(obj, xr.Dataset) or "psd" not in obj:
        hint = (" This looks like a profile: make its PSD with fricxr.surface.psd(profile, bins=10)."
                if isinstance(obj, xr.Dataset) and "height" in obj else "")
        raise SchemaError(f"{what}: expected a PSD Dataset with variable 'psd' over 'wavenumber' "
                          f"(fricxr.surface.psd, fricxr.io.read_psd).{hint}")
    dim = obj.attrs.get("psd_dimension", obj["psd"].attrs.get("psd_dimension"))
    if dim is None:
        raise SchemaError(f"{what}: attrs['psd_dimension'] is missing; set 1 (profile PSD, m^3) or "
                          "2 (isotropic areal PSD, m^4).")
    dim = int(dim)
    if dim not in (1, 2):
        raise SchemaError(f"{what}: psd_dimension={dim}; use 1 (profile PSD) or 2 (areal PSD).")
    obj = obj.copy()
    obj.attrs["psd_dimension"] = dim
    obj = schema.conform(obj, "psd")
    return obj["psd"], dim


def psd_dataset(values: xr.DataArray, dimension: int, *, step: str, parameters=None, **attrs) -> xr.Dataset:
    """Wrap a ``psd`` DataArray (over ``wavenumber``) as a PSD Dataset with units and provenance."""
    unit = "m^3" if dimension == 1 else "m^4"
    long_name = ("one-sided profile PSD (integral over q = variance)" if dimension == 1 else
                 "isotropic areal PSD (2 pi integral q C dq = variance)")
    da = values.rename("psd")
    da.attrs = {"units": unit, "long_name": long_name, "psd_dimension": dimension}
    wn = da["wavenumber"]
    da = da.assign_coords(wavenumber=("wavenumber", np.asarray(wn.values, float),
                                      {"units": "1/m", "long_name": "wavenumber q = 2 pi / wavelength"}))
    out = xr.Dataset({"psd": da}, attrs={"psd_dimension": dimension, **attrs})
    return schema.add_provenance(out, step, parameters=parameters)


def psd_2d(psd_1d, *, method: str = "abel", hurst=None) -> xr.Dataset:
    """Isotropic 2-D PSD [m^4] from a profile PSD (THEORY.md §16.1).

    Parameters
    ----------
    psd_1d : xarray.Dataset
        ``psd`` [m^3] over ``wavenumber`` [1/m], ``psd_dimension = 1`` (one-sided,
        as :func:`fricxr.surface.psd`); other dims (``substrate``) are kept.
        Use a log-binned PSD (``psd(profile, bins=10)``): the Abel inversion
        differentiates it.
    method : {'abel', 'self_affine'}
        ``'abel'``: the exact inversion for an isotropic surface,
        C(q) = −(1/π) ∫_q^∞ C1'(k)/√(k² − q²) dk (continued beyond the last q by the
        power law of the last decade).  ``'self_affine'``: the closed form
        C = C1 Γ(H+1)/(√π Γ(H+½) q) (C1 = C⁺/2), exact on a self-affine segment.
    hurst : float or DataArray, optional
        Hurst exponent H for ``'self_affine'``; default: the local log-log slope,
        H = −(1 + dln C1/dln q)/2, clipped to [0, 1].

    Returns
    -------
    xarray.Dataset
        ``psd`` [m^4] over the same ``wavenumber``, ``psd_dimension = 2``.

    Examples
    --------
    >>> import numpy as np, xarray as xr, fricxr
    >>> q = np.logspace(3, 6, 61)
    >>> one = xr.Dataset({"psd": ("wavenumber", 1e-12 * (q / 1e3) ** -2.2, {"units": "m^3"})},
    ...                  coords={"wavenumber": ("wavenumber", q, {"units": "1/m"})}, attrs={"psd_dimension": 1})
    >>> a = fricxr.surface.psd_2d(one).psd
    >>> b = fricxr.surface.psd_2d(one, method="self_affine").psd
    >>> bool(np.allclose(a, b, rtol=1e-12))
    True
    """
    c, dim = psd_of(psd_1d, what="psd_2d")
    if dim != 1:
        raise SchemaError("psd_2d: the input is already an areal PSD (psd_dimension = 2).")
    if method not in ("abel", "self_affine"):
        raise ModelError(f"psd_2d: method={method!r}; use 'abel' (exact, isotropic) or 'self_affine' (closed form).")
    q = c["wavenumber"].values
    if method == "abel":
        def kernel(v):
            return abel_2d_arrays(q, v)[0]
        out = xr.apply_ufunc(kernel, c, input_core_dims=[["wavenumber"]], output_core_dims=[["wavenumber"]],
                             vectorize=True, dask="parallelized", output_dtypes=[float])
        slope = tail_slope(q, np.asarray(c.mean([d for d in c.dims if d != "wavenumber"]).values))
        info = {"tail_slope_1d": slope}
    else:
        if hurst is None:
            def local_h(v):
                ip = _LogLog(q, v)
                return np.clip(-(1.0 + ip.slope(np.log(q))) / 2.0, 0.0, 1.0)
            H = xr.apply_ufunc(local_h, c, input_core_dims=[["wavenumber"]], output_core_dims=[["wavenumber"]],
                               vectorize=True, dask="parallelized", output_dtypes=[float])
        else:
            H = hurst if isinstance(hurst, xr.DataArray) else xr.DataArray(float(hurst))
            if np.any((np.asarray(H.values) <= -0.5) | (np.asarray(H.values) > 1)):
                raise ModelError(f"psd_2d: hurst = {H.values} lies outside (-0.5, 1].")
        factor = xr.apply_ufunc(self_affine_factor, H, dask="allowed")
        out = 0.5 * c * factor / c["wavenumber"]
        info = {"hurst": "local log-log slope" if hurst is None else "given"}
    neg = np.asarray(out.values) < 0
    if np.any(neg):
        qneg = c["wavenumber"].values[np.asarray(neg).reshape(-1, q.size).any(axis=0)]
        hint = ("" if isinstance(psd_1d, xr.Dataset) and "count" in psd_1d else
                "; a raw periodogram should be binned first (fricxr.surface.psd(profile, bins=10))")
        warnings.warn(f"psd_2d: the Abel inversion gives no areal power at {int(neg.sum())} point(s) "
                      f"(q = {qneg.min():.3g} ... {qneg.max():.3g} 1/m), where the profile PSD rises with q as an "
                      f"isotropic surface cannot; they are set to 0{hint}.", DataQualityWarning, stacklevel=2)
        out = out.clip(min=0.0)
    return psd_dataset(out.transpose(..., "wavenumber"), 2, step="surface.psd_2d",
                       parameters={"method": method, **info}, conversion=method, **info)


def psd_1d(psd_2d_ds) -> xr.Dataset:
    """One-sided profile PSD [m^3] of an isotropic surface from its 2-D PSD (exact projection,
    C1(q_x) = ∫ C(√(q_x² + q_y²)) dq_y, C⁺ = 2 C1; THEORY.md §16.1).

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> q = np.logspace(2, 6, 161)
    >>> areal = fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces").sel(substrate="granite"), q)
    >>> line = fricxr.surface.psd_1d(areal)
    >>> line["psd"].attrs["units"], line.attrs["psd_dimension"]
    ('m^3', 1)
    """
    c, dim = psd_of(psd_2d_ds, what="psd_1d")
    if dim != 2:
        raise SchemaError("psd_1d: the input is already a profile PSD (psd_dimension = 1).")
    q = c["wavenumber"].values
    out = xr.apply_ufunc(lambda v: project_1d_arrays(q, v)[0], c, input_core_dims=[["wavenumber"]],
                         output_core_dims=[["wavenumber"]], vectorize=True, dask="parallelized", output_dtypes=[float])
    return psd_dataset(out.transpose(..., "wavenumber"), 1, step="surface.psd_1d", conversion="projection")


def bifractal_psd(descriptors, wavenumber, *, psd_dimension: int = 2, roll_off: str = "variance") -> xr.Dataset:
    """PSD of a bifractal surface with the given descriptors (THEORY.md §2.5, §16.1).

    In each scaling range it is the power law whose HDC is the model's
    (ξ⊥²(λ/ξ∥)^{2H1} above λ2, its continuation with H2 below; H = 3 − D); the
    two power laws meet where they cross (``crossover_wavenumber``) and the PSD
    is flat below the roll-off q0 (``roll_off_wavenumber``, see ``roll_off``).

    Parameters
    ----------
    descriptors : xarray.Dataset
        D1, D2 [1], xi_perp, xi_par, lambda2 [m] (scalars or over ``substrate``),
        e.g. ``fricxr.datasets.load("busse2010_surfaces")`` or :func:`fit_bifractal` output.
    wavenumber : array_like or DataArray
        q [1/m] (> 0, increasing).
    psd_dimension : {2, 1}
        2: isotropic areal PSD [m^4] (Persson's C(q)); 1: one-sided profile PSD [m^3].
    roll_off : {'variance', 'xi_par'}
        'variance' (default): q0 such that the variance is ξ⊥²/2 (the HDC plateau);
        'xi_par': q0 = 2π/ξ∥.

    Returns
    -------
    xarray.Dataset
        ``psd`` over ``wavenumber`` (and the descriptors' dims), with
        ``roll_off_wavenumber`` and ``crossover_wavenumber`` [1/m].

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> surf = fricxr.datasets.load("busse2010_surfaces")
    >>> c = fricxr.surface.bifractal_psd(surf, np.logspace(2, 7, 101))
    >>> c.psd.dims, c.attrs["psd_dimension"]
    (('substrate', 'wavenumber'), 2)
    """
    schema.validate(descriptors, "descriptors")
    d = schema.to_canonical_units(descriptors).compute()   # a few numbers per surface (dask: computed, same result)
    q = np.asarray(getattr(wavenumber, "values", wavenumber), dtype=float)
    if isinstance(wavenumber, xr.DataArray) and "units" in wavenumber.attrs:
        from .. import units as _units
        q = _units.to_canonical(q, wavenumber.attrs["units"], "1/m", what="wavenumber")
    if q.ndim != 1 or q.size < 2 or np.any(q <= 0) or np.any(np.diff(q) <= 0):
        raise ModelError("bifractal_psd: wavenumber must be a 1-D increasing array of positive values [1/m].")
    for k in ("D1", "D2"):
        v = np.asarray(d[k].values, float)
        if np.any((v <= 2) | (v >= 3)):
            raise ModelError(f"bifractal_psd: {k} = {v} must lie in (2, 3) (THEORY.md §2.4).")
    qda = xr.DataArray(q, dims="wavenumber", coords={"wavenumber": q})
    c, q0, q2 = xr.apply_ufunc(
        lambda qq, *a: bifractal_psd_arrays(qq, *a, dimension=psd_dimension, roll_off=roll_off),
        qda, *(d[k].astype(float) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2")),
        input_core_dims=[["wavenumber"]] + [[]] * 5, output_core_dims=[["wavenumber"], [], []])
    if np.any(~np.isfinite(np.asarray(q0.values))):
        raise ModelError("bifractal_psd: the micro range alone carries more variance than xi_perp^2/2, so no "
                         "roll-off matches the HDC plateau; use roll_off='xi_par'.")
    out = psd_dataset(c.transpose(..., "wavenumber"), psd_dimension, step="surface.bifractal_psd",
                      parameters={"roll_off": roll_off, "psd_dimension": psd_dimension}, roll_off=roll_off,
                      model="bifractal (THEORY.md 2.5, 16.1)")
    out["roll_off_wavenumber"] = q0.assign_attrs(units="1/m", long_name="roll-off wavenumber q0")
    out["crossover_wavenumber"] = q2.assign_attrs(units="1/m", long_name="cross-over wavenumber of the two ranges")
    return out
