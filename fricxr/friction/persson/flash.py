"""Flash temperature of Persson's friction: the self-consistent T(q, v) (THEORY.md §16.7).

Plain numpy on flattened cases (rows P, wavenumber nodes N).  The frictional
power of the band d ln q, σ0 v dμ/d ln q [W/m²], is released in the contact
patches seen at magnification q (area fraction P(q)).  Subtracting its mean
(the uniform part heats the bulk: the background temperature T0), the
patches carry the excess flux (1/P − 1) σ0 v dμ/d ln q.  A surface flux mode
of wavenumber k moving at v over a half-space of conductivity κ and
diffusivity D = κ/(ρ c) raises the surface temperature by the flux times

    R(k, v) = ρ(v/(D k)) / (κ k),  ρ(Pe) = (2/π) ∫_0^{π/2} (1 + Pe² cos² φ)^(-1/4) dφ,

the magnitude of the steady response of the heat equation averaged over the
direction of the mode (ρ → 1 for slow sliding, ρ → 1.669 Pe^(-1/2) for fast).
The rubber at magnification q is heated by every coarser scale:

    T(q) = T0 + ∫_{q0}^{q} σ0 v (dμ/d ln q') (1/P(q') − 1) R(q', v) d ln q'

(the structure of Persson 2006, J. Phys.: Condens. Matter 18, 7789, in which
the temperature at a scale sums the heat of the larger scales).  μ and P
depend on T(q) through ω = q v a_T(T(q)), so T is iterated to a fixed point
(under-relaxed; cases leave the iteration once their largest change is below
the tolerance).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.special

from . import kernel as _pk

__all__ = ["spreading", "thermal_response", "flash_solve", "FAST_LIMIT"]

#: stated defaults for a carbon-black filled SBR tread (thermal conductivity [W/(m K)], density [kg/m³],

#: ρ(Pe) Pe^(1/2) for Pe → ∞: (2/π) ∫_0^{π/2} cos^(-1/2) φ dφ = B(1/2, 1/4)/π
FAST_LIMIT = scipy.special.beta(0.5, 0.25) / math.pi

def _spreading_exact(pe):
    """ρ(Pe) = ₂F₁(1/4, 1/2; 1; −Pe²), evaluated by Pfaff's transformation on z = Pe²/(1 + Pe²) ∈ [0, 1)."""
    pe2 = np.asarray(pe, float) ** 2
    return (1.0 + pe2) ** -0.25 * scipy.special.hyp2f1(0.25, 0.5, 1.0, pe2 / (1.0 + pe2))


_LOG_PE = np.linspace(-6.0, 12.0, 18 * 32 + 1) * math.log(10.0)
_LOG_RHO = np.log(_spreading_exact(np.exp(_LOG_PE)))


def spreading(pe):
    """ρ(Pe) of the module docstring (closed form ₂F₁(1/4, 1/2; 1; −Pe²), tabulated in ln Pe, 32 per decade).

    Examples
    --------
    >>> round(float(spreading(1e-9)), 6), round(float(spreading(1e14) * 1e7), 4)   # slow limit 1, fast FAST_LIMIT
    (1.0, 1.6693)
    """
    lp = np.log(np.asarray(pe, float))
    out = np.interp(lp, _LOG_PE, _LOG_RHO)
    out = np.where(lp > _LOG_PE[-1], math.log(FAST_LIMIT) - 0.5 * lp, out)
    return np.exp(out)


def thermal_response(q, velocity, conductivity, diffusivity):
    """R(q, v) [K m²/W]: surface temperature per unit flux of a mode of wavenumber q [1/m] moving at v [m/s].

    Examples
    --------
    >>> r_slow = thermal_response(1e4, 1e-9, 0.25, 1.36e-7)      # static: 1/(kappa q)
    >>> r_fast = thermal_response(1e4, 10.0, 0.25, 1.36e-7)      # penetration depth sqrt(D/(q v))
    >>> round(float(r_slow * 0.25 * 1e4), 6), bool(r_fast < r_slow / 10)
    (1.0, True)
    """
    q = np.asarray(q, float)
    return spreading(velocity / (diffusivity * q)) / (conductivity * q)


def _flash_rise(p, dmu, half, power_scale, resp):
    """Temperature rise [K] at the nodes and the edges from P(q), dμ/d ln q, σ0 v (P,) and R(q, v) (P, N)."""
    heat = power_scale[:, None] * dmu
    with np.errstate(divide="ignore", invalid="ignore"):
        excess = np.where(p > 0, 1.0 / p - 1.0, 0.0)
    return _pk.cumulative_gl(heat * excess * resp, half)


def _pass(qc4, phi_g, phi_mu, half, e_s, gamma, power_scale, resp, T0, max_rise):
    """One evaluation at given moduli: what the residual needs (node rise) and what the results need later."""
    g_nodes, g_edges = _pk.cumulative_gl(qc4 * phi_g, half)
    scale = 1.0 / (8.0 * e_s[:, None] ** 2)
    with np.errstate(divide="ignore"):
        p = scipy.special.erf(0.5 / np.sqrt(g_nodes * scale))
    weight = p if gamma is None else p * (gamma + (1.0 - gamma) * p * p)
    dmu = qc4 * weight * phi_mu / (2.0 * e_s[:, None])
    rise, rise_edges = _flash_rise(p, dmu, half, power_scale, resp)
    T_nodes = T0[:, None] + np.minimum(rise, max_rise)
    state = {"g_edges": g_edges, "scale": scale, "dmu": dmu, "rise_edges": rise_edges, "T_nodes": T_nodes}
    return state, T_nodes, (rise > max_rise).any(axis=1)


def _finish(state, sel, half, T0, max_rise):
    """G, P, running μ, edge temperature and ∫T dμ at the edges for the rows ``sel`` of a pass."""
    g, scale, dmu = state["g_edges"][sel], state["scale"][sel], state["dmu"][sel]
    with np.errstate(divide="ignore"):
        p_edges = scipy.special.erf(0.5 / np.sqrt(g * scale))
    p_edges[:, 0] = 1.0
    _, mu_edges = _pk.cumulative_gl(dmu, half, nodes=False)
    _, weighted = _pk.cumulative_gl(state["T_nodes"][sel] * dmu, half, nodes=False)
    return {"G": g * scale, "P": p_edges, "mu_q": mu_edges, "weighted": weighted,
            "T_edges": T0[:, None] + np.minimum(state["rise_edges"][sel], max_rise)}


def _anderson(xs, rs, relax):
    """Anderson-mixed next iterate per case from the histories xs, rs (lists of (P, N), newest last)."""
    x, r = xs[-1], rs[-1]
    if len(xs) == 1:
        return x + relax * r
    dX = np.stack([xs[k + 1] - xs[k] for k in range(len(xs) - 1)], axis=1)     # (P, m, N)
    dR = np.stack([rs[k + 1] - rs[k] for k in range(len(rs) - 1)], axis=1)
    A = np.einsum("pin,pjn->pij", dR, dR)
    b = np.einsum("pin,pn->pi", dR, r)
    m = A.shape[1]
    A = A + 1e-12 * np.trace(A, axis1=1, axis2=2)[:, None, None] * np.eye(m) + 1e-300 * np.eye(m)
    gam = np.linalg.solve(A, b[..., None])[..., 0]
    return x + relax * r - np.einsum("pi,pin->pn", gam, dX + relax * dR)


def flash_solve(*, qc4, lq, half, ln_v, T0, e_s, sigma0, moduli, ln_aT_of, conductivity, diffusivity,
                gamma=None, tol=0.02, max_iter=60, relax=1.0, max_rise=500.0, depth=1, groups=None):
    """Self-consistent node temperatures and the results at them (module docstring).

    Parameters
    ----------
    qc4 : ndarray (P, N)
        q⁴ C(q) at the nodes ``lq`` (ln q) of :func:`fricxr.friction.persson.kernel.q_grid`.
    ln_v, T0, e_s, sigma0 : ndarray (P,)
        ln v, background temperature [degC], (1 − ν²) σ0 and σ0 [Pa].
    moduli : callable
        ``moduli(sel, s) -> (phi_g, phi_mu)`` at s = ln(q v a_T) for the rows ``sel`` (P', N).
    ln_aT_of : callable
        ln a_T of a temperature array [degC].
    conductivity, diffusivity : float
        κ [W/(m K)], D [m²/s].
    tol, max_iter, relax : float, int, float
        Stop a case when none of its node temperatures changes by more than ``tol`` [K]; iteration cap;
        relaxation of the update (accelerated by Anderson mixing of depth 1 per case).
    max_rise : float
        Temperature rises are capped here [K] (flagged).

    depth : int
        Residuals remembered by the Anderson mixing.
    groups : ndarray (P,) of int, optional
        Rows that differ only in velocity share a group id.  Then every :data:`WARM_STEP`-th velocity
        of a group (and its fastest) is solved first from T0, and the others start from the rise
        interpolated in ln v between those converged neighbours (a warm start along velocity: fewer
        passes; every row still iterates to ``tol``).

    Examples
    --------
    A modulus that does not depend on temperature: the second pass confirms the first.

    >>> from fricxr.friction.persson.kernel import q_grid
    >>> edges, lq, half = q_grid(np.log([1e3, 1e5]), np.log(1e3), np.log(1e5), 4)
    >>> moduli = lambda sel, s: (np.full(s.shape, 4e12), np.full(s.shape, 1e7))   # Phi_G [Pa^2], Phi_mu [Pa]
    >>> out = flash_solve(qc4=np.full((1, lq.size), 1e-3), lq=lq, half=half, ln_v=np.log([10.0]), T0=np.array([20.0]),
    ...                   e_s=np.array([0.75e5]), sigma0=np.array([1e5]), moduli=moduli, ln_aT_of=lambda T: 0 * T,
    ...                   conductivity=0.25, diffusivity=1.4e-7)
    >>> out["iterations"], bool(out["converged"][0]), bool(out["T_edges"][0, -1] > out["T_edges"][0, 0] == 20.0)
    (2, True, True)

    Returns
    -------
    dict
        ``G``, ``P``, ``mu_q`` (running μ), ``T_edges`` [degC], ``weighted`` (∫ T dμ) over (P, M + 1),
        ``T_nodes`` (P, N) — all at the temperatures T_nodes used — ``converged``, ``capped`` (P,) and
        ``iterations``.
    """
    P = qc4.shape[0]
    resp = thermal_response(np.exp(lq)[None, :], np.exp(ln_v)[:, None], conductivity, diffusivity)
    power_scale = sigma0 * np.exp(ln_v)
    T0 = np.asarray(T0, float)
    T = np.repeat(T0[:, None], lq.size, axis=1)
    result = {}
    converged = np.zeros(P, bool)
    capped = np.zeros(P, bool)
    args = (qc4, lq, half, ln_v, T0, e_s, moduli, ln_aT_of, gamma, tol, max_iter, relax, max_rise, depth, resp,
            power_scale)
    first, rest = _warm_start_split(groups, ln_v)
    it = _iterate(first, T, result, converged, capped, *args)
    if rest.size:
        T[rest] = _interpolated_start(groups, ln_v, T, T0, first, rest)
        it = max(it, _iterate(rest, T, result, converged, capped, *args))
    result.update(T_nodes=T, converged=converged, capped=capped, iterations=it)
    return result


#: rows per group solved first from the background temperature (every WARM_STEP-th velocity and the last);
#: the others start from the rise interpolated (in ln v) between their converged neighbours
WARM_STEP = 4


def _warm_start_split(groups, ln_v):
    """(rows solved from T0, rows started from their neighbours) — all rows first without ``groups``."""
    P = ln_v.size
    if groups is None:
        return np.arange(P), np.arange(0)
    first = np.zeros(P, bool)
    for g in np.unique(groups):
        members = np.flatnonzero(groups == g)
        members = members[np.argsort(ln_v[members], kind="stable")]
        first[members[::WARM_STEP]] = True
        first[members[-1]] = True
    return np.flatnonzero(first), np.flatnonzero(~first)


def _interpolated_start(groups, ln_v, T, T0, first, rest):
    """Start temperatures of the ``rest`` rows: the converged rise of the ``first`` rows of their group,
    interpolated in ln v node by node (linearly in ln rise where both neighbours rise)."""
    start = np.empty((rest.size, T.shape[1]))
    solved = np.zeros(ln_v.size, bool)
    solved[first] = True
    for g in np.unique(groups[rest]):
        mine = rest[groups[rest] == g]
        known = np.flatnonzero((groups == g) & solved)
        known = known[np.argsort(ln_v[known], kind="stable")]
        rise = T[known] - T0[known, None]
        x = ln_v[known]
        j = np.clip(np.searchsorted(x, ln_v[mine]), 1, max(x.size - 1, 1))
        if x.size == 1:
            r = np.repeat(rise, mine.size, axis=0)
        else:
            w = ((ln_v[mine] - x[j - 1]) / (x[j] - x[j - 1]))[:, None]
            lo, hi = rise[j - 1], rise[j]
            with np.errstate(divide="ignore", invalid="ignore"):      # a rise grows like a power of v:
                power = np.exp((1.0 - w) * np.log(lo) + w * np.log(hi))   # linear in ln rise where both > 0
            r = np.where((lo > 0) & (hi > 0), power, (1.0 - w) * lo + w * hi)
        start[np.searchsorted(rest, mine)] = T0[mine, None] + np.maximum(r, 0.0)
    return start


def _iterate(rows, T, result, converged, capped, qc4, lq, half, ln_v, T0, e_s, moduli, ln_aT_of, gamma, tol,
             max_iter, relax, max_rise, depth, resp, power_scale):
    """The fixed point for ``rows`` (global indices) from their temperatures in ``T``; fills the outputs."""
    P = qc4.shape[0]
    hist_x, hist_r = [], []            # Anderson history of the active cases (compacted with them)
    active = rows
    it = 0
    for it in range(1, max_iter + 1):
        Ta = T[active]
        phi_g, phi_mu = moduli(active, lq[None, :] + ln_v[active, None] + ln_aT_of(Ta))
        state, new, cap = _pass(qc4[active], phi_g, phi_mu, half, e_s[active], gamma, power_scale[active],
                                resp[active], T0[active], max_rise)
        r = new - Ta
        done = np.abs(r).max(axis=1) < tol
        if it == max_iter:
            done[:] = True          # the last pass: its results are kept, flagged not converged
        if done.any():
            out = _finish(state, done, half, T0[active[done]], max_rise)
            for k, v in out.items():
                if k not in result:
                    result[k] = np.empty((P,) + v.shape[1:])
                result[k][active[done]] = v
        converged[active[done]] = np.abs(r[done]).max(axis=1) < tol
        capped[active] = cap
        hist_x.append(Ta)
        hist_r.append(r)
        hist_x, hist_r = hist_x[-(depth + 1):], hist_r[-(depth + 1):]
        nxt = _anderson(hist_x, hist_r, relax)
        keep = active[~done]
        T[keep] = np.clip(nxt[~done], T0[keep, None], T0[keep, None] + max_rise)
        hist_x, hist_r = [h[~done] for h in hist_x], [h[~done] for h in hist_r]
        active = keep
        if active.size == 0:
            break
    return it
