"""Vectorised kernels of the DIK friction model (THEORY.md §4.6, §4.7, §5-7).

Everything works on flat arrays of P independent points (one point = one
compound x surface x pressure x velocity ...); the vectorised root solves (load
balance, Eq. 11) are in :mod:`fricxr.friction.dik.solvers`; the hysteresis integral is a composite Simpson rule in ln(omega) with
omega2 as a node.  No xarray, no units (SI inside).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ... import ranges as _ranges
from ...flags import Flags
from . import geometry as geo
from .gw import _f32_table, f1_gaussian, gw_gaussian, log_f32_fast
from ..material.lookup import interp_uniform
from .solvers import solve_cutoff, solve_load_balance

__all__ = ["GaussianGW", "Modulus", "FLAGS", "FLAG_BITS", "MU_BOUND", "Points", "hysteresis_integral", "penetration_depth", "friction_kernel", "OUTPUTS", "EmpiricalAdapter"]

#: the flags of the DIK model; the first six keep their bit values of issue 5 (1 ... 32)
FLAGS = Flags("flags", "DIK model flags", [
    "lambda_min_at_xi_par",          # Eq. (11) satisfied already at xi_par: no hysteresis
    "lambda_min_at_floor",           # no root of Eq. (11) above the numerical floor
    "lambda_min_below_resolution",   # lambda_min below the profile resolution
    "master_curve_extrapolated",     # frequencies outside the master curve's data
    "no_contact_solution",           # load balance outside the GW bracket (t clamped)
    "multiple_roots",                # several sign changes of Eq. (11); the largest root taken
    "contact_area_above_one",        # A_c/A0 > 1: full contact, outside the model (THEORY.md §4.5)
    "mu_above_bound",                # mu > MU_BOUND or not finite
    "non_finite_output",             # an output is NaN or inf although every input is finite
    "parameter_missing",             # a parameter is NaN (a masked case): outputs NaN
    "gap_below_summits",             # d below the lowest summits (>= 99 % of summits above d): GW picture fails
    "material_deviates",             # the material representation departs > 5 % from the data it sampled
    "parameter_implausible",         # b, tau0 or vc outside ranges.PLAUSIBLE_RANGES (possible, not plausible)
    "excitation_depth",              # b<z_p> exceeds the sample thickness or xi_par (THEORY.md §5)
    "gap_mean_field_limit",          # physical gap: too few macro-asperities above d for a mean-field gap (§15)
])
#: the summit fraction above d from which ``gap_below_summits`` is set
SUMMITS_ALL_ABOVE = 0.99
#: bit of each flag in the ``flags`` mask (name -> bit)
FLAG_BITS = FLAGS.bits

#: tolerance of the Eq. (11) root in u = ln lambda (both engines)
CUTOFF_TOL = 1e-12
#: friction coefficients above this are flagged as unphysical (dry rubber rarely exceeds 3); one bound for
#: every model and fit (:data:`fricxr.ranges.MU_BOUND`)
MU_BOUND = _ranges.MU_BOUND


class Points(NamedTuple):
    """Flat arrays (P,) of the independent inputs of the kernel, by name (SI)."""

    velocity: np.ndarray
    pressure: np.ndarray
    D1: np.ndarray
    D2: np.ndarray
    xi_perp: np.ndarray
    xi_par: np.ndarray
    lambda2: np.ndarray
    s: np.ndarray
    sigma_hd: np.ndarray
    zmax_hat: np.ndarray
    b: np.ndarray
    tau0: np.ndarray
    vc: np.ndarray
    modulus_ratio: np.ndarray
    n: np.ndarray
    ln_aT: np.ndarray

T_BRACKET = (-8.0, 30.0)


class GaussianGW:
    """Gaussian Greenwood-Williamson functions with the interface the solvers use.

    F_0, F_1 closed forms; ln F_3/2 from the quintic-Hermite table of
    :func:`fricxr.friction.dik.gw.log_f32_fast` (~3e-13 absolute in ln F).
    """

    t_low, t_high = T_BRACKET

    def __call__(self, n, t):
        if n == 0:
            return gw_gaussian(0, t)
        if n == 1:
            return f1_gaussian(t)
        if n == 1.5:
            return np.exp(log_f32_fast(t))
        return gw_gaussian(n, t)

    def log32(self, t):
        return log_f32_fast(t, derivative=True)

    def start(self, log_target):
        grid, table = _f32_table()[:2]
        return np.interp(-log_target, -table, grid)


class EmpiricalAdapter:
    """Wrap :class:`fricxr.friction.dik.gw.EmpiricalGW` for the solvers."""

    def __init__(self, emp):
        self.emp = emp
        self.t_low = emp.t0
        self.t_high = emp.t_max - 1e-9
        self._grid = emp.grid
        with np.errstate(divide="ignore"):
            self._log32 = np.log(emp.f32)

    def __call__(self, n, t):
        return self.emp(n, t)

    def log32(self, t):
        f32 = np.maximum(self.emp(1.5, t), 1e-300)
        return np.log(f32), -1.5 * self.emp(0.5, t) / f32

    def start(self, log_target):
        ok = np.isfinite(self._log32)
        return np.interp(-log_target, -self._log32[ok], self._grid[ok])


class Modulus:
    """ln|E*| and ln E'' at reduced frequency from a table (see material.modulus_table)."""

    def __init__(self, ln_abs, ln_loss, rows, ln_omega0, step, ln_aT):
        self.ln_abs, self.ln_loss, self.rows = ln_abs, ln_loss, rows
        self.x0, self.h, self.ln_aT = ln_omega0, step, ln_aT

    def log_abs(self, ln_omega, idx=slice(None)):
        shift = self.ln_aT[idx] if ln_omega.ndim == 1 else self.ln_aT[idx][:, None]
        return interp_uniform(self.ln_abs, self.rows[idx], ln_omega + shift, self.x0, self.h)

    def log_loss(self, ln_omega, idx=slice(None)):
        shift = self.ln_aT[idx] if ln_omega.ndim == 1 else self.ln_aT[idx][:, None]
        return interp_uniform(self.ln_loss, self.rows[idx], ln_omega + shift, self.x0, self.h)


def penetration_depth(kind, t, t_s_shifted, sigma_hd, sigma_shd, gw):
    """Mean penetration depth <z_p> [m] (THEORY.md §4.7, A9).

    kind = 'nominal' : sigma_HD F_1(t) (default), 'conditional' : sigma_HD F_1(t)/F_0(t),
    'summit' : sigma_SHD F_1^(s)(t_s).
    """
    if kind == "nominal":
        return sigma_hd * gw(1, t)
    if kind == "conditional":
        f0 = gw(0, t)
        f1 = gw(1, t)
        # F_1/F_0 -> 1/t (Gaussian Mills ratio) where F_0 underflows
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(f0 > 1e-300, f1 / np.where(f0 > 0, f0, 1.0), 1.0 / np.maximum(t, 1e-300))
        return sigma_hd * ratio
    if kind == "summit":
        return sigma_shd * gw(1, t_s_shifted)
    raise ValueError(kind)


def hysteresis_integral(ln_wmin, ln_w2, ln_wmax, ln_S0, beta1, beta2, modulus, *, per_decade=64, chunk=3_000_000):
    """Bracket of Eq. (9): int_{w_min}^{w_max} omega E''(omega) S(omega) d omega [Pa/s].

    Composite Simpson in u = ln omega on two segments [w_min, min(w2, w_max)]
    and [min(w2, w_max), w_max] (omega2 is a node; the S2 term vanishes when
    lambda_min >= lambda2, A22).  Each point's segment gets its own even number
    of intervals, ``max(8, ceil(per_decade * decades))`` (the rule of the
    compiled loop), so a point's value does not depend on the points computed
    with it (dask chunks give the in-memory result).
    """
    P = ln_wmin.size
    out = np.zeros(P)
    ln_wc = np.minimum(ln_w2, ln_wmax)
    ln10 = np.log(10.0)
    segments = ((ln_wmin, ln_wc, 1), (ln_wc, ln_wmax, 2))
    for lo, hi, which in segments:
        width = np.maximum(hi - lo, 0.0)
        m = np.maximum(8, np.ceil(per_decade * width / ln10)).astype(np.int64)
        m += m % 2
        m_max = int(m[width > 0].max()) if np.any(width > 0) else 0
        if m_max == 0:
            continue
        nodes = np.arange(m_max + 1)
        step = max(1, chunk // (m_max + 1))
        for s in range(0, P, step):
            sl = slice(s, min(P, s + step))
            idx = np.arange(sl.start, sl.stop)
            ms = m[sl, None]
            hstep = width[sl] / m[sl]
            # nodes beyond a point's own m get weight 0 (and stay at its upper end, so exp cannot overflow)
            wts = np.where((nodes == 0) | (nodes == ms), 1.0, np.where(nodes % 2 == 1, 4.0, 2.0)) / 3.0
            wts = np.where(nodes <= ms, wts, 0.0)
            u = np.minimum(lo[sl, None] + hstep[:, None] * nodes[None, :], hi[sl, None])
            if which == 1:
                lns = ln_S0[sl, None] - beta1[sl, None] * (u - ln_wmin[sl, None])
            else:
                lns = (ln_S0[sl, None] - beta1[sl, None] * (ln_w2[sl, None] - ln_wmin[sl, None])
                       - beta2[sl, None] * (u - ln_w2[sl, None]))
            f = np.exp(2.0 * u + modulus.log_loss(u, idx) + lns)
            out[sl] += np.where(width[sl] > 0, hstep * np.einsum("pk,pk->p", f, wts), 0.0)
    return out


OUTPUTS = ("lambda_min", "gap_distance", "penetration_depth", "t", "t_s", "contact_area_ratio",
           "shear_strength", "mu_hys", "mu_adh", "mu", "eq13_residual", "flags")


def friction_kernel(points: Points, modulus: Modulus, gw, options=None, *, frequency_range=(0.0, np.inf),
                    spectrum=None):
    """DIK friction at P points (flat arrays), THEORY.md §4.6 steps 1-8, §5, §6, §7.

    Parameters
    ----------
    points : Points
        The independent inputs by name, flat arrays of one length P (SI).
    modulus : Modulus
        ln|E*| and ln E'' tables with the row and ln a_T of each point.
    gw : GaussianGW or EmpiricalAdapter
        Greenwood-Williamson functions.
    options : SimulateOptions, optional
        Model choices and numerics (defaults of :mod:`fricxr.friction.options`).  ``engine`` =
        'numba' runs the Eq. (11) solve and the Eq. (9) quadrature in compiled per-point loops
        with per-point node counts; 'numpy' uses the array versions of this module; 'auto'
        chooses by the number of points (:func:`~fricxr.friction.options.resolved_engine`).
    frequency_range : (float, float)
        Frequency range of the master curve's data [Hz] (flag ``master_curve_extrapolated``).
    spectrum : (ndarray (K,), ndarray (P, K)), optional
        Wavenumbers [1/m] and areal PSD [m^4] of each point for ``closure='persson'`` (default:
        the bifractal PSD of the descriptors).

    Returns
    -------
    dict
        Flat arrays named as :data:`OUTPUTS`.
    """
    import dataclasses

    from .options import SimulateOptions
    from ..options import resolved_engine

    options = SimulateOptions() if options is None else options
    options = dataclasses.replace(options, engine=resolved_engine(options.engine, points.velocity.size))
    contact = _contact(points, modulus, gw, options, spectrum)
    u_min, flags = _cutoff(points, modulus, contact, options)
    out = _friction(points, modulus, gw, contact, u_min, options)
    flags["no_contact_solution"] = contact["no_contact"]
    with np.errstate(invalid="ignore"):
        # set for the gap laws of A28 only: the chapter's results keep their flags (reproduction)
        flags["gap_below_summits"] = (gw(0, contact["t_sh"]) >= SUMMITS_ALL_ABOVE) & (options.closure != "chapter")
    flags.update(_output_flags(points, out, u_min, frequency_range, options))
    mask = np.zeros(points.velocity.shape, dtype=np.int32)
    for name, bit in FLAG_BITS.items():
        if name in flags:           # material_deviates is set by simulate from the material alone
            mask |= np.where(flags[name], bit, 0).astype(np.int32)
    out["flags"] = mask
    return out


def _contact(pt, modulus, gw, options, spectrum=None):
    """Steps 1-4 of THEORY.md §4.6: the load balance (A10, A28) and the GW functions at the gap."""
    a_exp, b_exp = options.s_exponents
    ln_xi = np.log(pt.xi_par)
    ln_wfac = np.log(2.0 * np.pi * pt.velocity)
    ln_E_xi = modulus.log_abs(ln_wfac - ln_xi)
    r = pt.xi_perp / pt.xi_par
    ln_s = np.log(pt.s)
    sigma_shd = pt.sigma_hd / pt.s
    shift = (pt.s - 1.0) * pt.zmax_hat  # F^(s)_n(t_s) = F_n(t_s - shift), THEORY.md §2.9
    if options.closure == "chapter":
        # sigma0 = K_L s^((2a-b)/3) r E_xi F_3/2(t_s)   (§4.5, A10)
        log_target = (np.log(pt.pressure) - np.log(geo.K_L) - (2 * a_exp - b_exp) / 3.0 * ln_s - np.log(r)
                      - ln_E_xi)
        t_sh, no_contact = solve_load_balance(log_target, gw)
    else:
        t_sh, no_contact = _closed_gap(pt, ln_E_xi, sigma_shd, shift, gw, options, spectrum)
    t_s = t_sh + shift

    d = t_s * sigma_shd
    t = d / pt.sigma_hd
    return {"ln_xi": ln_xi, "ln_wfac": ln_wfac, "ln_E_xi": ln_E_xi, "r": r, "ln_s": ln_s, "sigma_shd": sigma_shd,
            "t_sh": t_sh, "t_s": t_s, "d": d, "t": t, "no_contact": no_contact,
            "F0": np.maximum(gw(0, t), 1e-300), "F32": np.maximum(gw(1.5, t_sh), 1e-300),
            "n_s": geo.summit_density(pt.D2)}


def _closed_gap(pt, ln_E_xi, sigma_shd, shift, gw, options, spectrum=None):
    """Steps 2-3 with a given gap law: 'persson' (ū of THEORY.md §16.6) or the user's callable; t_s - shift, flag."""
    if options.closure == "persson" and spectrum is not None:
        from ..contact.separation import closure_gap_spectrum

        d = closure_gap_spectrum(spectrum[0], spectrum[1], np.exp(ln_E_xi), pt.pressure)
    elif options.closure == "persson":
        from ..contact.separation import closure_gap

        d = closure_gap(pt.D1, pt.D2, pt.xi_perp, pt.xi_par, pt.lambda2, np.exp(ln_E_xi), pt.pressure,
                        q_max=2.0 * np.pi / options.resolution)
    else:
        surf = {"D1": pt.D1, "D2": pt.D2, "xi_perp": pt.xi_perp, "xi_par": pt.xi_par, "lambda2": pt.lambda2,
                "s": pt.s, "sigma_hd": pt.sigma_hd}
        d = np.broadcast_to(np.asarray(options.closure(pt.pressure, np.exp(ln_E_xi), surf), dtype=float),
                            pt.pressure.shape)
    t_raw = d / sigma_shd - shift
    no_contact = ~np.isfinite(t_raw) | (t_raw < gw.t_low) | (t_raw > gw.t_high)
    return np.clip(np.nan_to_num(t_raw, nan=gw.t_high), gw.t_low, gw.t_high), no_contact


def _cutoff(pt, modulus, c, options):
    """Step 5: lambda_min from Eq. (11); returns ln lambda_min and the solver's flags."""
    log_B0 = (np.log(geo.C11 * c["r"] * c["n_s"]) + np.log(c["F0"]) - options.s_exponents[0] * c["ln_s"]
              - np.log(c["F32"]))
    ln_floor = np.full_like(c["ln_xi"], np.log(options.lambda_floor))
    if options.engine == "numba":
        from .. import _numba

        with _numba.LOCK:
            u_min, code = _numba.solve_cutoff_nb(log_B0, c["ln_wfac"], c["ln_xi"], np.log(pt.lambda2), pt.D1,
                                                 pt.D2, ln_floor, modulus.rows, modulus.ln_aT, modulus.ln_abs,
                                                 modulus.x0, modulus.h, options.scan_per_decade, CUTOFF_TOL)
        names = ("lambda_min_at_xi_par", "lambda_min_at_floor", "multiple_roots")
        return u_min, {name: (code & FLAG_BITS[name]) > 0 for name in names}
    return solve_cutoff(log_B0, modulus, c["ln_wfac"], c["ln_xi"], np.log(pt.lambda2), pt.D1, pt.D2, ln_floor,
                        per_decade=options.scan_per_decade)


def _friction(pt, modulus, gw, c, u_min, options):
    """Steps 6-8: Eq. (14) and the Eq. (13) check, Eq. (9) hysteresis, Eq. (16) adhesion."""
    from .adhesion import shear_strength

    lam = np.exp(u_min)
    ln_wmin = c["ln_wfac"] - c["ln_xi"]
    ln_wmax = c["ln_wfac"] - u_min
    ln_Em = modulus.log_abs(ln_wmax)
    ln_area = (-np.log(c["r"]) + 2 * np.log(c["n_s"]) + 2 * np.log(c["F0"]) + np.log(c["F32"]) + c["ln_E_xi"]
               - np.log(geo.C14) - options.s_exponents[1] * c["ln_s"] - ln_Em) / 3.0
    area = np.exp(ln_area)
    cz = geo.hdc_model(lam, pt.xi_perp, pt.xi_par, pt.lambda2, pt.D1, pt.D2)
    resid = np.expm1(np.log(pt.pressure) + 2 * u_min - ln_Em - np.log(cz) - ln_area)
    zp = penetration_depth(options.penetration, c["t"], c["t_sh"], pt.sigma_hd, c["sigma_shd"], gw)
    ln_w2 = c["ln_wfac"] - np.log(pt.lambda2)
    ln_S0 = np.log((3.0 - pt.D1) * pt.xi_perp**2 / (2.0 * np.pi * pt.velocity * pt.xi_par))
    beta1, beta2 = 7.0 - 2.0 * pt.D1, 7.0 - 2.0 * pt.D2
    if options.engine == "numba":
        from .. import _numba

        with _numba.LOCK:
            integral = _numba.hysteresis_integral_nb(ln_wmin, ln_w2, ln_wmax, ln_S0, beta1, beta2, modulus.rows,
                                                     modulus.ln_aT, modulus.ln_loss, modulus.x0, modulus.h,
                                                     options.hysteresis_per_decade)
    else:
        integral = hysteresis_integral(ln_wmin, ln_w2, ln_wmax, ln_S0, beta1, beta2, modulus,
                                       per_decade=options.hysteresis_per_decade)
    mu_hys = pt.b * zp * integral / (2.0 * pt.pressure * pt.velocity)
    tau_s = shear_strength(pt.velocity, pt.tau0, pt.vc, pt.modulus_ratio, pt.n)
    mu_adh = tau_s * area / pt.pressure
    return {"lambda_min": lam, "gap_distance": c["d"], "penetration_depth": zp, "t": c["t"], "t_s": c["t_s"],
            "contact_area_ratio": area, "shear_strength": tau_s, "mu_hys": mu_hys, "mu_adh": mu_adh,
            "mu": mu_hys + mu_adh, "eq13_residual": resid}


def _output_flags(pt, out, u_min, frequency_range, options):
    """Flags of the outputs: extrapolated master curve, resolution, and the physical bounds (issue 12)."""
    ln_wfac = np.log(2.0 * np.pi * pt.velocity)
    f_lo = np.exp(ln_wfac - np.log(pt.xi_par) + pt.ln_aT) / (2 * np.pi)
    f_hi = np.exp(ln_wfac - u_min + pt.ln_aT) / (2 * np.pi)
    fmin, fmax = frequency_range
    finite = np.ones(pt.velocity.shape, dtype=bool)
    for name in OUTPUTS[:-1]:
        finite &= np.isfinite(out[name])
    given = np.ones(pt.velocity.shape, dtype=bool)
    for arr in pt:
        given &= np.isfinite(arr)
    with np.errstate(invalid="ignore"):
        return {"master_curve_extrapolated": (f_lo < fmin * (1 - 1e-9)) | (f_hi > fmax * (1 + 1e-9)),
                "lambda_min_below_resolution": out["lambda_min"] < options.resolution,
                "contact_area_above_one": (out["contact_area_ratio"] > 1.0)
                                          | (~np.isfinite(out["contact_area_ratio"]) & given),
                "mu_above_bound": (out["mu"] > MU_BOUND) | (~np.isfinite(out["mu"]) & given),
                "non_finite_output": ~finite & given,
                "parameter_missing": ~given,
                "parameter_implausible": _implausible(pt)}


def _outside(name, values):
    low, high = _ranges.PLAUSIBLE_RANGES[name]
    return np.isfinite(values) & ((values < low) | (values > high))


def _implausible(pt):
    """b, and tau0 and v_c where adhesion is on (tau0 > 0), outside their plausible ranges."""
    adhesion = pt.tau0 > 0
    return _outside("b", pt.b) | (adhesion & (_outside("tau0", pt.tau0) | _outside("vc", pt.vc)))
