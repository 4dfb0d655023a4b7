"""Persson's mean interfacial separation ū(σ0) of an elastic half-space on a rough surface (THEORY.md §16.6).

For a rigid, isotropic rough surface with areal PSD C(q) pressed against an
elastic half-space (contact modulus E* = E/(1 − ν²)) by the nominal pressure
p0 (Persson 2007, Phys. Rev. Lett. 99, 125502; Yang & Persson 2008, J. Phys.:
Condens. Matter 20, 215214):

    ū(p0) = √π ∫_{q0}^{q1} dq q² C(q) w(q) ∫_{p(q)}^∞ dp'/p' S'(q, p') exp(−[w(q) p'/E*]²)

with w(q) = (π ∫_{q0}^{q} q'³ C(q') dq')^{−1/2}, P(q, p) = erf(w(q) p/E*) the
contact-area ratio at magnification q, and S' = γ + 3(1 − γ) P²(q, p') the
derivative of Yang & Persson's area correction P[γ + (1 − γ)P²] of the elastic
energy (S' = 1, γ = 1, is the uncorrected form).  It follows from the elastic
energy U_el = A0 (π/2) E* ∫ dq q² C(q) P[γ + (1 − γ)P²] and the load balance
A0 p0 = −dU_el/dū.  The lower limit is p(q) = p0 (``pressure_limit="nominal"``,
default, what that derivation gives) or p0 P(q1)/P(q) (``"magnification"``, the
pressure in the contact patches seen at magnification q).

Numerics.  With m(q) = ∫_{q0}^{q} q'³C dq' and y = √m the measure √π q²C w dq
is (2/q) dy, and the inner integral depends on its lower limit
x0 = w(q) p(q)/E* alone:

    ū = 2 ∫_0^{√m(q1)} J(x0(y)) / q(y) dy,
    J(x) = ∫_x^∞ [γ + 3(1 − γ) erf²(t)] e^{−t²} dt/t = (γ/2) E1(x²) + 3(1 − γ) K(x).

C(q) is a power law between its nodes (log-log interpolation), so m and its
inverse q(m) are exact on each segment; the y integral is a Gauss–Legendre
rule on panels of at most 1/16 decade in q.  K(x) is tabulated once.  The
integrand is bounded (J → 0 where w → ∞), so no singularity is left.

At small load ū ≈ u0 ln(p_ref/p0) with u0 = γ √π ∫ q² C w dq = 2γ ∫ dy/q
(``separation_decay_length``), i.e. p0 ∝ exp(−ū/u0); the contact stiffness
K = −dp0/dū then tends to p0/u0.  At high load ū → 0.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import scipy.special
import xarray as xr

from ... import schema
from ... import units as _units
from ...errors import FricxrTypeError, ModelError
from ..material.inputs import as_parameter

__all__ = ["mean_separation", "mean_separation_arrays", "separation_integral_J", "GAMMA_YANG_PERSSON"]

#: the area-correction constant of Yang & Persson (2008) (γ ≈ 0.42–0.45 in their comparison with exact contact)
GAMMA_YANG_PERSSON = 0.45
#: lower limits p(q) of the inner integral (module docstring)
LIMITS = ("nominal", "magnification")

_GL_NODES = 8            # Gauss-Legendre nodes per panel of the y integral
_PANEL_DECADES = 1 / 16  # panels of at most 1/16 decade in q
_DLNP = 1e-4             # relative step of the central difference for the stiffness


@functools.lru_cache(maxsize=1)
def _k_table():
    """ln x grid and K(x) = ∫_x^∞ erf²(t) e^{−t²} dt/t on it (composite Simpson in ln t)."""
    u = np.linspace(math.log(1e-7), math.log(7.0), 8001)
    t = np.exp(u)
    f = scipy.special.erf(t) ** 2 * np.exp(-t * t)     # dt/t = du
    h = u[1] - u[0]
    # cumulative Simpson from the top end, pairwise (values at every other node, then midpoints by trapezoid+)
    seg = h / 6.0 * (f[:-1] + 4.0 * scipy.special.erf(np.exp(u[:-1] + h / 2)) ** 2
                     * np.exp(-np.exp(2 * (u[:-1] + h / 2))) + f[1:])
    tail = np.cumsum(seg[::-1])[::-1]


    # ln K as a cubic spline in ln x (K falls like exp(-x^2)); ~1e-9 relative
    from scipy.interpolate import CubicSpline   # here, not at import: the CLI's start-up does not pay for it

    return u[0], u[-2], CubicSpline(u[:-1], np.log(tail))


def separation_integral_J(x, gamma=1.0):
    """J(x) = ∫_x^∞ [γ + 3(1 − γ) erf²(t)] e^{−t²} dt/t [1] (module docstring).

    Examples
    --------
    >>> import numpy as np, scipy.special
    >>> bool(np.isclose(separation_integral_J(0.3), 0.5 * scipy.special.exp1(0.09)))
    True
    """
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore", over="ignore"):
        out = 0.5 * gamma * scipy.special.exp1(x * x)
    if gamma != 1.0:
        lo, hi, spline = _k_table()
        lx = np.clip(np.log(np.maximum(x, 1e-300)), lo, None)
        k = np.where(lx < hi, np.exp(spline(np.minimum(lx, hi))), 0.0)
        out = out + 3.0 * (1.0 - gamma) * k
    return out


def _segments(q, c):
    """Power-law exponents of C between nodes and m(q) = ∫_{q[0]}^{q} q'³C dq' at the nodes (exact per segment)."""
    lq, lc = np.log(q), np.log(c)
    slope = np.diff(lc, axis=-1) / np.diff(lq)
    e = 4.0 + slope                                   # q³C ∝ q^(e−1) on a segment
    qa, qb, ca = q[:-1], q[1:], c[..., :-1]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        pw = np.where(np.abs(e) > 1e-10, ca * qa**4 * np.expm1(e * np.log(qb / qa)) / np.where(np.abs(e) > 1e-10, e, 1),
                      ca * qa**4 * np.log(qb / qa))
    m = np.concatenate([np.zeros(c.shape[:-1] + (1,)), np.cumsum(pw, axis=-1)], axis=-1)
    return slope, m


def _panels(q):
    """Sub-panel edges in q (at most 1/16 decade each) and the index of the PSD segment of each panel."""
    edges, seg = [q[:1]], []
    for k in range(q.size - 1):
        n = max(1, int(math.ceil(math.log10(q[k + 1] / q[k]) / _PANEL_DECADES)))
        edges.append(q[k] * (q[k + 1] / q[k]) ** (np.arange(1, n + 1) / n))
        seg += [k] * n
    return np.concatenate(edges), np.array(seg)


def _nodes(q, c):
    """Quadrature nodes (q_j, y_j) and weights in y for every case (…, J) of the y integral; and y1 = √m(q1)."""
    slope, m_nodes = _segments(q, c)
    edges, seg = _panels(q)
    qa, ca, ma, sl = q[seg], c[..., seg], m_nodes[..., seg], slope[..., seg]
    e = 4.0 + sl
    def m_at(x):  # m at x within the panel's PSD segment
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return ma + np.where(np.abs(e) > 1e-10, ca * qa**4 * np.expm1(e * np.log(x / qa)) / np.where(np.abs(e) > 1e-10, e, 1),
                                 ca * qa**4 * np.log(x / qa))
    y_lo, y_hi = np.sqrt(m_at(edges[:-1])), np.sqrt(m_at(edges[1:]))
    xi, wi = np.polynomial.legendre.leggauss(_GL_NODES)
    half = 0.5 * (y_hi - y_lo)
    y = (0.5 * (y_hi + y_lo))[..., None] + half[..., None] * xi           # (..., panels, nodes)
    dm = y * y - ma[..., None]
    ee, cc, qq = e[..., None], ca[..., None], qa[..., None]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ratio = np.where(np.abs(ee) > 1e-10, np.log1p(np.maximum(dm * ee / (cc * qq**4), -1 + 1e-16)) / np.where(np.abs(ee) > 1e-10, ee, 1),
                         dm / (cc * qq**4))
    qn = qq * np.exp(ratio)
    w = half[..., None] * wi
    shape = y.shape[:-2] + (-1,)
    return qn.reshape(shape), y.reshape(shape), w.reshape(shape), np.sqrt(m_nodes[..., -1])


def _u_bar(qn, y, w, y1, ratio, gamma, limit):
    """ū [m] for the load ratio p0/E* (broadcast against the nodes' leading dims)."""
    r = ratio[..., None]
    a = r / (math.sqrt(math.pi) * y)                   # w(q) p0/E*
    if limit == "nominal":
        x0 = a
    else:                                               # p(q) = p0 P(q1)/P(q)
        a1 = r / (math.sqrt(math.pi) * y1[..., None])
        with np.errstate(divide="ignore", invalid="ignore"):
            frac = np.where(a > 1e-8, a / scipy.special.erf(a), math.sqrt(math.pi) / 2)
        x0 = frac * scipy.special.erf(a1)
    return 2.0 * np.sum(w * separation_integral_J(x0, gamma) / qn, axis=-1)


def mean_separation_arrays(q, c, modulus_star, pressure, *, gamma=1.0, limit="nominal"):
    """numpy kernel: ū [m], K = −dp0/dū [Pa/m], P(q1) [1] and u0 [m] (module docstring).

    Parameters
    ----------
    q : ndarray (K,)
        Increasing wavenumbers [1/m] from q0 to q1.
    c : ndarray (..., K)
        Isotropic areal PSD [m^4] (> 0) at ``q``.
    modulus_star, pressure : ndarray (...)
        Contact modulus E* = E/(1 − ν²) [Pa] and nominal pressure p0 [Pa]; they broadcast with ``c[..., 0]``.
    gamma : float
        Area-correction constant (1: Persson 2007; about 0.45: Yang & Persson 2008).
    limit : {'nominal', 'magnification'}
        Lower limit p(q) of the inner integral: p0, or p0 P(q1)/P(q).

    Examples
    --------
    >>> import numpy as np
    >>> q = np.geomspace(1e3, 1e5, 21)
    >>> c = 1e-16 * (q / 1e3) ** -3.6                       # self-affine, H = 0.8 [m^4]
    >>> u, k, area, u0 = mean_separation_arrays(q, c, 1e7, np.array([1e3, 1e4]), gamma=0.45)
    >>> bool(u[0] > u[1] > 0 and np.all(k > 0) and area[1] > area[0])
    True
    """
    if limit not in LIMITS:
        raise ModelError(f"mean_separation: pressure_limit={limit!r}; use one of {LIMITS}.")
    q = np.asarray(q, dtype=float)
    c = np.asarray(c, dtype=float)
    lead = np.broadcast_shapes(c.shape[:-1], np.shape(modulus_star), np.shape(pressure))
    c = np.broadcast_to(c, lead + q.shape)
    ratio = np.broadcast_to(np.asarray(pressure, float) / np.asarray(modulus_star, float), lead)
    qn, y, w, y1 = _nodes(q, c)
    u = _u_bar(qn, y, w, y1, ratio, gamma, limit)
    du = (_u_bar(qn, y, w, y1, ratio * math.exp(_DLNP), gamma, limit)
          - _u_bar(qn, y, w, y1, ratio * math.exp(-_DLNP), gamma, limit)) / (2 * _DLNP)
    with np.errstate(divide="ignore"):
        stiffness = -np.asarray(pressure, float) / du
    area = scipy.special.erf(ratio / (math.sqrt(math.pi) * y1))
    u0 = gamma * 2.0 * np.sum(w / qn, axis=-1)
    return u, np.broadcast_to(stiffness, lead), area, u0


def _modulus(modulus):
    """Young's modulus [Pa] as a float DataArray (number or labelled), checked positive and finite."""
    if isinstance(modulus, xr.Dataset):
        raise FricxrTypeError("mean_separation: modulus must be a number or a DataArray of Young's modulus [Pa], "
                              "not a Dataset (for a material use |E*| at the frequency of interest).")
    da = modulus if isinstance(modulus, xr.DataArray) else xr.DataArray(np.asarray(modulus, dtype=float))
    if np.iscomplexobj(da.values):
        raise ModelError("mean_separation: modulus is complex; give |E*| or E' [Pa] (the theory is elastic).")
    unit = da.attrs.get("units")
    if unit is not None:
        da = da.copy(data=_units.to_canonical(np.asarray(da.values, float), str(unit), "Pa", what="modulus"))
    da = da.astype(float)
    v = np.asarray(da.values)
    if np.any(~np.isfinite(v) | (v <= 0)):
        raise ModelError(f"mean_separation: modulus must be positive and finite [Pa] (got min {np.nanmin(v):g}).")
    return da.assign_attrs(units="Pa")


def _psd_range(psd, q0, q1):
    from .psd import areal_psd_of as _areal_psd

    c, note = _areal_psd(psd)
    q = c["wavenumber"].values
    # q0, q1: numbers [1/m], labelled scalars (1/mm converted) or quantity strings ('2 1/mm'), by the one rule
    lo = q[0] if q0 is None else schema.check_parameter("wavenumber", q0, scalar=True, what="mean_separation: q0")
    hi = q[-1] if q1 is None else schema.check_parameter("wavenumber", q1, scalar=True, what="mean_separation: q1")
    if not (q[0] * (1 - 1e-9) <= lo < hi <= q[-1] * (1 + 1e-9)):
        raise ModelError(f"mean_separation: q0 = {lo:g}, q1 = {hi:g} 1/m must satisfy {q[0]:g} <= q0 < q1 <= {q[-1]:g} "
                         "(the PSD's wavenumbers); extend the PSD or narrow the range.")
    inner = q[(q > lo) & (q < hi)]
    grid = np.concatenate([[lo], inner, [hi]])
    vals = np.asarray(c.values, float)
    if np.any(~np.isfinite(vals) | (vals <= 0)):
        raise ModelError("mean_separation: the PSD must be positive and finite at every wavenumber.")
    lc = xr.apply_ufunc(lambda v: np.interp(np.log(grid), np.log(q), np.log(v)), c,
                        input_core_dims=[["wavenumber"]], output_core_dims=[["qnode"]], vectorize=True)
    return grid, np.exp(lc), note


def mean_separation(psd, modulus, pressure, *, poisson=0.5, q0=None, q1=None, gamma=None,
                    pressure_limit="nominal") -> xr.Dataset:
    """Persson's mean interfacial separation ū(σ0), contact stiffness and area (THEORY.md §16.6).

    Elastic half-space (Young's modulus E, Poisson ratio ν) on a rigid, isotropic
    rough surface; Persson (2007), Yang & Persson (2008).

    Parameters
    ----------
    psd : xarray.Dataset
        Isotropic areal PSD (variable ``psd`` over ``wavenumber`` [1/m], ``psd_dimension`` 2,
        e.g. :func:`fricxr.surface.bifractal_psd`); a profile PSD (dimension 1) is converted
        with ``psd_2d(method="abel")``.  Extra dims (``substrate``) broadcast.
    modulus : float or DataArray
        Young's modulus E [Pa] (for a viscoelastic rubber |E*| at the frequency of interest).
    pressure : float or DataArray
        Nominal pressure σ0 [Pa] (> 0); a plain 1-D array becomes the ``pressure`` dim.
    poisson : float
        ν (rubber: 0.5); E* = E/(1 − ν²).
    q0, q1 : float, optional
        Wavenumber range [1/m] (default: the PSD's first and last wavenumber).  ū is set by the
        longest wavelengths present: q0 is the system size 2π/L.
    gamma : float, optional
        None: Persson's 2007 form; a number (Yang & Persson: :data:`GAMMA_YANG_PERSSON` = 0.45)
        applies the correction γ + 3(1 − γ) P² in the inner integral.  Against exact
        boundary-element contact on the Table 1 surfaces the corrected form gives 0.93–1.24
        times the exact ū (up to 1.5 at the lightest contact on other realisations, THEORY.md §15),
        the uncorrected one 2–3 times.
    pressure_limit : {'nominal', 'magnification'}
        Lower limit of the inner integral: p0 (default) or p0 P(q1)/P(q) (module docstring).

    Returns
    -------
    xarray.Dataset
        ``mean_separation`` ū [m], ``contact_stiffness`` K = −dσ0/dū [Pa/m],
        ``contact_area_ratio`` P(q1) [1] (the area–load curve over ``pressure``) and
        ``separation_decay_length`` u0 [m] (σ0 ∝ exp(−ū/u0) at small load).

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> granite = fricxr.datasets.load("busse2010_surfaces").sel(substrate="granite")
    >>> c = fricxr.surface.bifractal_psd(granite, np.logspace(2, 6, 81))
    >>> out = mean_separation(c, 10e6, [3e3, 12.3e3, 50e3], gamma=0.45)
    >>> (out.mean_separation / 0.31e-3 * np.sqrt(2)).round(2).values.tolist()    # over sigma = xi_perp/sqrt(2)
    [3.3, 2.5, 1.71]
    """
    if not 0.0 <= float(poisson) < 1.0:
        raise ModelError(f"mean_separation: poisson = {poisson}; give 0 <= nu < 1 (rubber: 0.5).")
    gam = 1.0 if gamma is None else float(gamma)
    if not 0.0 <= gam <= 1.0:
        raise ModelError(f"mean_separation: gamma = {gamma}; give a number in [0, 1] (Yang & Persson: 0.45) or None.")
    p = as_parameter("pressure", pressure, dim="pressure", what="mean_separation")
    E = _modulus(modulus)
    grid, c, note = _psd_range(psd, q0, q1)
    estar = E / (1.0 - float(poisson) ** 2)
    if pressure_limit not in LIMITS:
        raise ModelError(f"mean_separation: pressure_limit={pressure_limit!r}; use 'nominal' or 'magnification'.")
    outs = xr.apply_ufunc(lambda cc, ee, pp: mean_separation_arrays(grid, cc, ee, pp, gamma=gam, limit=pressure_limit),
                          c, estar, p,
                          input_core_dims=[["qnode"], [], []], output_core_dims=[[], [], [], []],
                          dask="parallelized", output_dtypes=[float] * 4)
    names = ("mean_separation", "contact_stiffness", "contact_area_ratio", "separation_decay_length")
    ds = xr.Dataset({n: schema.set_attrs(o, n) for n, o in zip(names, outs)})
    ds.attrs.update({"model": "Persson mean interfacial separation (Persson 2007; Yang & Persson 2008), THEORY.md 16.6",
                     "q0": float(grid[0]), "q1": float(grid[-1]), "poisson": float(poisson),
                     "gamma": "none (uncorrected)" if gamma is None else gam, "pressure_limit": pressure_limit,
                     "psd_note": note})
    return schema.add_provenance(ds, "friction.mean_separation",
                                 parameters={"q0": float(grid[0]), "q1": float(grid[-1]), "poisson": float(poisson),
                                             "gamma": gamma, "pressure_limit": pressure_limit})


# --------------------------------------------------------------------------
# the DIK gap closure (THEORY.md §4.5, A28): ū on the bifractal PSD of the descriptors
# --------------------------------------------------------------------------

#: the sample spans this many roll-off wavelengths (ū is converged to 3 % beyond it, THEORY.md §15)
CLOSURE_BOX_ROLL_OFFS = 4.0
#: nodes of the bifractal PSD per decade of q in the closure
CLOSURE_PER_DECADE = 24


def closure_gap(D1, D2, xi_perp, xi_par, lambda2, modulus, pressure, *, q_max, poisson=0.5,
                gamma=GAMMA_YANG_PERSSON):
    """Gap d = ū [m] of the 'persson' closure at flat points (numpy, THEORY.md §4.6 steps 2-3).

    ū of :func:`mean_separation_arrays` with Yang & Persson's γ on the bifractal PSD of the descriptors
    (``roll_off="variance"``) from a quarter of the roll-off wavenumber up to ``q_max`` [1/m];
    ``modulus`` is the tensile |E*| [Pa] at the closure's frequency.  Points with the same surface share
    one quadrature; NaN descriptors or loads give NaN.
    """
    from ...surface.psd_convert import bifractal_psd_arrays

    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (D1, D2, xi_perp, xi_par, lambda2,
                                                                         modulus, pressure)))
    surf = np.stack(arrays[:5], axis=-1).reshape(-1, 5)
    estar = arrays[5].reshape(-1) / (1.0 - poisson**2)
    p = arrays[6].reshape(-1)
    out = np.full(p.shape, np.nan)
    ok = np.all(np.isfinite(surf), axis=1) & np.isfinite(estar) & np.isfinite(p) & (estar > 0) & (p > 0)
    if not ok.any():
        return out.reshape(arrays[0].shape)
    uniq, inverse = np.unique(surf[ok], axis=0, return_inverse=True)
    idx = np.flatnonzero(ok)
    for k, row in enumerate(uniq):
        q_roll = float(bifractal_psd_arrays(np.array([1.0]), *row)[1])
        lo = q_roll / CLOSURE_BOX_ROLL_OFFS
        hi = max(float(q_max), 10.0 * lo)
        q = np.geomspace(lo, hi, max(8, int(math.ceil(CLOSURE_PER_DECADE * math.log10(hi / lo)))))
        q = np.unique(np.concatenate([q, [q_roll]]))
        c = bifractal_psd_arrays(q, *row)[0]
        sel = idx[inverse.reshape(-1) == k]
        ubar = _u_bar(*_nodes(q, c[None]), ratio=(p[sel] / estar[sel])[None], gamma=gamma, limit="nominal")
        out[sel] = ubar.reshape(-1)
    return out.reshape(arrays[0].shape)


def closure_gap_spectrum(q, c, modulus, pressure, *, poisson=0.5, gamma=GAMMA_YANG_PERSSON):
    """Gap d = ū [m] of the 'persson' closure on a given areal PSD: ``c`` (P, K) at ``q`` (K,), flat points.

    Points with the same spectrum share one quadrature; the wavenumber range is the spectrum's own
    (its first wavenumber is the system size 2π/L).

    Examples
    --------
    >>> import numpy as np
    >>> q = np.geomspace(1e3, 1e5, 21)
    >>> c = 1e-16 * (q / 1e3) ** -3.6
    >>> d = closure_gap_spectrum(q, np.tile(c, (2, 1)), np.array([1e7, 1e7]), np.array([1e3, 1e4]))
    >>> bool(d[0] > d[1] > 0)
    True
    """
    c = np.asarray(c, dtype=float)
    estar = np.asarray(modulus, dtype=float).reshape(-1) / (1.0 - poisson**2)
    p = np.asarray(pressure, dtype=float).reshape(-1)
    out = np.full(p.shape, np.nan)
    ok = np.all(np.isfinite(c) & (c > 0), axis=1) & np.isfinite(estar) & np.isfinite(p) & (estar > 0) & (p > 0)
    if not ok.any():
        return out
    uniq, inverse = np.unique(c[ok], axis=0, return_inverse=True)
    idx = np.flatnonzero(ok)
    for k, row in enumerate(uniq):
        sel = idx[inverse.reshape(-1) == k]
        out[sel] = _u_bar(*_nodes(q, row[None]), ratio=(p[sel] / estar[sel])[None], gamma=gamma,
                          limit="nominal").reshape(-1)
    return out
