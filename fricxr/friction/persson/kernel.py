"""Numerical kernels of Persson's viscoelastic friction (THEORY.md §16.2-16.4).

Plain numpy, SI, no labels.  The two angular integrals of the theory depend on
q and v only through ω = q v a_T, so they are tabulated once per compound as
functions of s = ln ω on a uniform grid,

    Φ_μ(s) = ∫_0^{2π} cos φ Im E(e^s cos φ) dφ = 4 ∫_0^{π/2} cos φ E''(e^s cos φ) dφ,
    Φ_G(s) = ∫_0^{2π} |E(e^s cos φ)|² dφ      = 4 ∫_0^{π/2} |E(e^s cos φ)|² dφ

(Im E is odd in ω, so the full-circle integrand is even about φ = π/2).  The
angle integral is split at x = cos φ = ½: Gauss–Legendre in φ on [0, π/3], and
on x < ½ Gauss–Legendre per decade of x in y = −ln x (weight x/√(1 − x²)), down
to x = 1e-10, so the whole low-frequency flank near φ = π/2 is resolved.  The
modulus comes from the cubic ln|E|, ln E'' table of
:mod:`fricxr.friction.material.tables`; ln Φ is then interpolated (cubic) at
ln(q v a_T).

The q integrals run in ln q (dq = q d ln q) with 3-point Gauss–Legendre rules on
sub-intervals that end at every PSD wavenumber (the log-log interpolated PSD
has corners there) and span at most 1/``per_decade`` decade:

    G(q)  = 1/(8 E_s²) ∫_{q0}^{q} q'^4 C(q') Φ_G d ln q',   E_s = (1 − ν²) σ0,
    P(q)  = erf(1 / (2 √G(q))),
    μ     = 1/(2 E_s) ∫_{q0}^{q1} q^4 C(q) P(q) Φ_μ d ln q,

G is accumulated over the sub-intervals and, inside one, integrated with the
quadratic through its nodes; P(q) at the nodes then enters μ.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.special
from ..material.lookup import interp_uniform


__all__ = ["angle_rule", "phi_tables", "lookup", "q_grid", "cumulative_gl", "persson_integrals",
           "X_MIN"]

#: a PSD with more wavenumbers per decade than this is not cut at every one of them (bounded cost)
MAX_CUTS_PER_DECADE = 100

#: from this many table look-ups on, :func:`lookup` runs compiled once numba runs in the process; below,
#: numpy arrays give the same values to a few ulp ...
COMPILED_LOOKUPS = 50_000
#: ... and from this many while numba's start (~0.7 s once per process) is still to be paid: measured, a
#: persson call of 5 x 2 x 200 points makes 4 look-ups of 3.0e6 values in all, 0.30 s by numpy and 0.145 s
#: compiled (5e-8 s per value saved), so a one-off call pays the compiler from ~3e6 values per look-up on
COMPILED_LOOKUPS_COLD = 3_000_000

#: smallest cos φ of the angular rule (the rest of the circle weighs < 1e-10 of Φ_G)
X_MIN = 1e-10


def angle_rule(n_angle: int = 24, per_decade: int = 8, x_min: float = X_MIN):
    """Nodes x = cos φ and weights w with ∫_0^{π/2} f(cos φ) dφ ≈ Σ w f(x) (module docstring)."""
    ga, wa = np.polynomial.legendre.leggauss(int(n_angle))
    phi = (ga + 1.0) * (math.pi / 6.0)
    xs, ws = [np.cos(phi)], [wa * (math.pi / 6.0)]
    gb, wb = np.polynomial.legendre.leggauss(int(per_decade))
    edges = np.r_[math.log(2.0), math.log(10.0) * np.arange(1, int(math.ceil(-math.log10(x_min))) + 1)]
    for a, b in zip(edges[:-1], edges[1:]):
        y = a + (gb + 1.0) * (b - a) / 2.0
        x = np.exp(-y)
        xs.append(x)
        ws.append(wb * (b - a) / 2.0 * x / np.sqrt(1.0 - x * x))
    return np.concatenate(xs), np.concatenate(ws)


def phi_tables(ln_abs, ln_loss, x0, h, s_lo, s_hi, *, per_decade=64, n_angle=24, angle_per_decade=8,
               ln_factor=0.0, split=False):
    """ln Φ_μ and ln Φ_G [ln Pa, ln Pa²] on a uniform s = ln ω grid (module docstring).

    Parameters
    ----------
    ln_abs, ln_loss : ndarray, shape (R, K)
        ln|E*| and ln E'' tables on ln ω = x0 + k h (rows: compounds).
    s_lo, s_hi : float
        Range of ln ω to tabulate; the modulus table must reach ``s_lo + ln X_MIN``.
    ln_factor : float or ndarray (R,)
        ln of a factor applied to the moduli (deformation conversion).
    split : bool
        Also return ln Φ_S = ln 4 ∫ E'² dφ and ln Φ_L = ln 4 ∫ E''² dφ (Φ_G = Φ_S + Φ_L), for the
        strain-softened |E|² = f² E'² + g² E''² (THEORY.md §16.8).

    Returns
    -------
    s0, hs : float
        Grid start and step of the Φ tables.
    ln_phi_mu, ln_phi_g : ndarray, shape (R, S)
    """
    xs, ws = angle_rule(n_angle, angle_per_decade)
    hs = math.log(10.0) / per_decade
    ns = int(math.ceil((s_hi - s_lo) / hs)) + 4
    s0 = s_lo - 2 * hs
    s = s0 + hs * np.arange(ns)
    lnw = (s[:, None] + np.log(xs)[None, :]).ravel()
    R = ln_abs.shape[0]
    lf = np.broadcast_to(np.asarray(ln_factor, float), (R,))
    rows = np.arange(R)
    grid = np.broadcast_to(lnw, (R, lnw.size))
    absm = lookup(ln_abs, rows, grid, x0, h).reshape(R, ns, xs.size)
    loss = lookup(ln_loss, rows, grid, x0, h).reshape(R, ns, xs.size)
    f = np.exp(lf)[:, None]
    out_mu = np.log(4.0 * f * (loss @ (xs * ws)))
    out_g = np.log(4.0 * f * f * ((absm * absm) @ ws))
    if not split:
        return s0, hs, out_mu, out_g
    lsq = loss * loss
    out_l = np.log(4.0 * f * f * (lsq @ ws))
    out_s = np.log(np.maximum(4.0 * f * f * ((absm * absm - lsq) @ ws), 1e-300))
    return s0, hs, out_mu, out_g, out_s, out_l


def lookup(table, rows, s, s0, hs):
    """exp of the 4-point Lagrange interpolation of ``table[rows[p]]`` at ``s[p, :]`` (shape (P, N)).

    The rule of :func:`fricxr.friction.material.lookup.interp_uniform`: by numpy arrays up to
    :data:`COMPILED_LOOKUPS` values, beyond by a compiled loop (no temporaries).
    """
    return lookup_many([table], rows, s, s0, hs)[0]


def lookup_many(tables, rows, s, s0, hs, *, repeats=1):
    """:func:`lookup` of several tables on the same grid at the same points, sharing the weights.

    One pass for all of them (the cell and its weights are found once); ``repeats`` is how often the
    caller will look up this many values (an iteration), counted in the compiled-or-numpy choice.
    Returns a list of (P, N) arrays, one per table.
    """
    s = np.ascontiguousarray(s, dtype=float)
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    stack = np.ascontiguousarray(np.stack([np.asarray(t, dtype=float) for t in tables]))
    from ..options import compiled_pays

    if not compiled_pays(s.size * len(tables) * repeats, COMPILED_LOOKUPS, COMPILED_LOOKUPS_COLD):
        return list(np.exp(_interp_stack(stack, rows, s, float(s0), float(hs))))
    from .._numba import lookup_exp_stack_nb

    out = np.empty((len(tables),) + s.shape)
    lookup_exp_stack_nb(stack, rows, s, float(s0), float(hs), out)
    return list(out)


#: values interpolated per block by :func:`_interp_stack` (its temporaries stay in cache: no large fresh
#: allocations, whose page faults made a first call 2-3x its repeat)
BLOCK_VALUES = 1 << 15


def _interp_stack(stack, rows, x, x0, h):
    """:func:`~fricxr.friction.material.lookup.interp_uniform` of every table of ``stack`` (T, R, K): the cell
    (a flat index) and the four weights are computed once per block of rows, then four gathers per table."""
    T, R, K = stack.shape
    flats = [stack[t].ravel() for t in range(T)]
    out = np.empty((T,) + x.shape)
    step = max(1, BLOCK_VALUES // max(x.shape[1], 1))
    for a in range(0, x.shape[0], step):
        b = min(a + step, x.shape[0])
        u = (x[a:b] - x0) / h
        i = np.clip(np.floor(u).astype(np.intp), 1, K - 3)
        w = u - i
        wm1, w1, w2 = w + 1.0, w - 1.0, w - 2.0
        c = (-w * w1 * w2 / 6.0, wm1 * w1 * w2 / 2.0, -(wm1 * w * w2 / 2.0), wm1 * w * w1 / 6.0)
        at = rows[a:b, None] * K + i
        for t, flat in enumerate(flats):
            out[t, a:b] = c[0] * flat[at - 1] + c[1] * flat[at] + c[2] * flat[at + 1] + c[3] * flat[at + 2]
    return out


_GL_T, _GL_W = np.polynomial.legendre.leggauss(3)


def _partial_matrix(t):
    """A[k, j] = ∫_{-1}^{t_k} L_j(τ) dτ for the Lagrange basis L_j of the nodes t."""
    A = np.empty((t.size, t.size))
    for j in range(t.size):
        others = np.delete(t, j)
        poly = np.polynomial.Polynomial.fromroots(others) / np.prod(t[j] - others)
        integ = poly.integ(lbnd=-1.0)
        A[:, j] = integ(t)
    return A


_GL_A = _partial_matrix(_GL_T)


def q_grid(ln_q_psd, ln_q0, ln_q1, per_decade):
    """Sub-intervals in ln q and their 3-point Gauss–Legendre nodes.

    The interval [ln q0, ln q1] is cut at every PSD wavenumber inside it (so the
    log-log interpolated PSD is a pure power law on each piece; not for a PSD
    denser than ``MAX_CUTS_PER_DECADE``, e.g. a raw periodogram) and each piece
    into equal sub-intervals of at most 1/``per_decade`` decade.

    Returns
    -------
    edges : ndarray (M + 1,)
        ln q of the sub-interval ends.
    nodes : ndarray (3 M,)
        ln q of the Gauss–Legendre nodes.
    half : ndarray (M,)
        Half-widths of the sub-intervals.
    """
    inner = ln_q_psd[(ln_q_psd > ln_q0 + 1e-12) & (ln_q_psd < ln_q1 - 1e-12)]
    decades = (ln_q1 - ln_q0) / math.log(10.0)
    if inner.size > MAX_CUTS_PER_DECADE * max(decades, 1e-9):
        inner = inner[:0]      # a dense (raw) PSD: uniform sub-intervals, its many small corners unresolved
    cuts = np.r_[ln_q0, inner, ln_q1]
    hmax = math.log(10.0) / per_decade
    pieces = [np.linspace(a, b, max(1, int(math.ceil((b - a) / hmax - 1e-9))) + 1)[:-1]
              for a, b in zip(cuts[:-1], cuts[1:])]
    edges = np.r_[np.concatenate(pieces), ln_q1]
    half = np.diff(edges) / 2.0
    mid = (edges[:-1] + edges[1:]) / 2.0
    nodes = (mid[:, None] + half[:, None] * _GL_T[None, :]).ravel()
    return edges, nodes, half


def cumulative_gl(f, half, nodes=True):
    """Integral of f (at the Gauss–Legendre nodes, last axis 3 M) up to every node and every edge.

    Returns (at_nodes (..., 3M) or None when ``nodes`` is False, at_edges (..., M + 1));
    exact for quintics per sub-interval at the edges, for quadratics within a sub-interval.
    """
    M = half.size
    fm = f.reshape(f.shape[:-1] + (M, 3))
    full = (fm @ _GL_W) * half
    edges = np.zeros(f.shape[:-1] + (M + 1,))
    np.cumsum(full, axis=-1, out=edges[..., 1:])
    if not nodes:
        return None, edges
    within = (fm @ _GL_A.T) * half[:, None]
    within += edges[..., :-1, None]
    return within.reshape(f.shape), edges


def persson_integrals(qc4, phi_g, phi_mu, half, e_s, gamma=None):
    """G, P at the sub-interval ends and μ for stacked cases (module docstring).

    Parameters
    ----------
    qc4 : ndarray, shape (..., 3M)
        q^4 C(q) at the Gauss–Legendre nodes of :func:`q_grid`.
    phi_g, phi_mu : ndarray, broadcastable to qc4
        Φ_G [Pa²] and Φ_μ [Pa] at ω = q v a_T.
    half : ndarray (M,)
        Half-widths of the sub-intervals in ln q.
    e_s : ndarray, broadcastable to qc4[..., 0]
        (1 − ν²) σ0 [Pa].
    gamma : float, optional
        If given, μ uses S(q) P(q) with S = γ + (1 − γ) P² (a refinement of the
        literature; default: S = 1).

    Returns
    -------
    G, P, mu_q : ndarray (..., M + 1) at the edges (mu_q: running μ); mu : ndarray (...)
    """
    e_s = np.asarray(e_s, float)[..., None]
    g_nodes, g_edges = cumulative_gl(qc4 * phi_g, half)
    scale = 1.0 / (8.0 * e_s * e_s)
    with np.errstate(divide="ignore"):
        p_nodes = scipy.special.erf(0.5 / np.sqrt(g_nodes * scale))
        p_edges = scipy.special.erf(0.5 / np.sqrt(g_edges * scale))
    p_edges[..., 0] = 1.0
    weight = p_nodes if gamma is None else p_nodes * (gamma + (1.0 - gamma) * p_nodes * p_nodes)
    _, mu_edges = cumulative_gl(qc4 * weight * phi_mu, half, nodes=False)
    mu_edges = mu_edges / (2.0 * e_s)
    return g_edges * scale, p_edges, mu_edges, mu_edges[..., -1]
