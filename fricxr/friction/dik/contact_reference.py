"""Exact elastic contact as a reference for the DIK gap closures (THEORY.md §15).

* :func:`synthetic_areal_heights` — an isotropic, periodic, Gaussian areal surface whose
  expected PSD is the bifractal PSD of the descriptors (:func:`fricxr.surface.bifractal_psd`,
  ``roll_off="variance"``) on the box's wavenumbers (random phases, Gaussian amplitudes).
* :func:`exact_contact` — frictionless, non-adhesive contact of an elastic half-space with
  that rigid surface under a nominal pressure, solved by the periodic FFT boundary-element
  half-space of ContactMechanics (MIT licence; the SurfaceTopography group's package, Pastewka
  et al., https://github.com/ContactEngineering/ContactMechanics) with its Polonsky–Keer
  constrained conjugate gradient (Polonsky & Keer 1999, Wear 231, 206).
  ContactMechanics is an optional dependency (extra ``check``).
* :func:`dik_elastic` — the DIK contact quantities (§4.6 steps 1-8) for a purely elastic
  rubber (constant modulus), under either built-in closure and every A9 variant.
"""

from __future__ import annotations

import math

import numpy as np

from .geometry import sigma_from_xi_perp

__all__ = ["synthetic_areal_heights", "exact_contact", "dik_elastic", "exact_solver_available", "DESCRIPTOR_KEYS"]

DESCRIPTOR_KEYS = ("D1", "D2", "xi_perp", "xi_par", "lambda2")


def exact_solver_available() -> bool:
    """True if the exact contact solver (ContactMechanics, extra ``check``) can be imported.

    Examples
    --------
    >>> isinstance(exact_solver_available(), bool)
    True
    """
    try:
        import ContactMechanics  # noqa: F401
        import SurfaceTopography  # noqa: F401
    except ImportError:
        return False
    return True


def synthetic_areal_heights(D1, D2, xi_perp, xi_par, lambda2, *, n, length, seed=0):
    """Heights (n, n) [m] of a periodic isotropic surface with the bifractal PSD on the box's wavenumbers.

    Each Fourier coefficient is complex Gaussian with variance C(|q|) Δq² (Δq = 2π/length), so
    the expected variance is Σ C Δq² = 2π ∫ q C dq over the box's wavenumbers; the mean is 0.

    Examples
    --------
    >>> h = synthetic_areal_heights(2.37, 2.14, 0.31e-3, 2.49e-3, 93e-6, n=64, length=0.047, seed=1)
    >>> h.shape, bool(abs(h.mean()) < 1e-12)
    ((64, 64), True)
    """
    from ...surface.psd_convert import bifractal_psd_arrays

    qx = 2.0 * math.pi * np.fft.fftfreq(n, d=length / n)
    qq = np.hypot(*np.meshgrid(qx, qx, indexing="ij"))
    c = bifractal_psd_arrays(np.where(qq > 0, qq, 1.0), D1, D2, xi_perp, xi_par, lambda2)[0]
    c = np.where(qq > 0, c, 0.0)
    dq = 2.0 * math.pi / length
    rng = np.random.default_rng(seed)
    noise = rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n))
    # the real part of a non-Hermitian field keeps half the variance: amplitude sqrt(2 C dq^2) / sqrt(2) per part
    return np.fft.ifft2(np.sqrt(c) * dq * n * n * noise).real


def exact_contact(heights, length, modulus, pressure, *, poisson=0.5, tol=1e-6):
    """Exact elastic contact of a half-space (E, ν) on a rigid periodic surface under ``pressure`` [Pa].

    ``heights`` (n, n) [m] on a square periodic box of side ``length`` [m]; the half-space has the
    contact modulus E* = E/(1 − ν²). ``tol``: convergence of the Polonsky–Keer iteration, as the
    largest penetration relative to the rms height and the largest tensile force relative to the
    mean force per grid point.

    Returns a dict: ``mean_separation`` ū = ⟨gap⟩ [m] (mean of the gap field, i.e. from the surface's
    mean plane to the deformed rubber's), ``contact_area_ratio`` [1] (share of grid points carrying
    pressure), ``z_low`` [m] (lowest point of the deformed rubber surface, heights' frame),
    ``mean_indentation`` ū − z_low [m].

    Examples
    --------
    >>> h = synthetic_areal_heights(2.37, 2.14, 0.31e-3, 2.49e-3, 93e-6, n=32, length=0.047, seed=1)
    >>> r = exact_contact(h, 0.047, 10e6, 12.3e3) if exact_solver_available() else {"mean_separation": 1.0}
    >>> r["mean_separation"] > 0
    True
    """
    from ContactMechanics import PeriodicFFTElasticHalfSpace
    from ContactMechanics.Systems import NonSmoothContactSystem
    from SurfaceTopography import Topography

    h = np.array(heights, dtype=float)
    h -= h.mean()
    n = h.shape
    box = (float(length), float(length))
    contact_modulus = float(modulus) / (1.0 - float(poisson) ** 2)
    substrate = PeriodicFFTElasticHalfSpace(n, contact_modulus, box)       # young = E* when ν is not given
    system = NonSmoothContactSystem(substrate, Topography(h, box, periodic=True))
    force = float(pressure) * box[0] * box[1]
    result = system.minimize_proxy(external_force=force, pentol=tol * float(np.std(h)),
                                   forcetol=tol * force / h.size)
    if not result.success:
        raise RuntimeError(f"exact contact did not converge: {result.message}")
    # the solver's convention: gap = displacement − (heights + offset) ≥ 0, so the deformed rubber
    # surface in the heights' frame is displacement − offset
    rubber = result.x - result.offset
    ubar = float(np.mean(rubber - h))
    z_low = float(rubber.min())
    return {"mean_separation": ubar, "contact_area_ratio": float(system.compute_relative_contact_area()),
            "z_low": z_low, "mean_indentation": ubar - z_low}


def dik_elastic(D1, D2, xi_perp, xi_par, lambda2, s, modulus, pressure, *, closure="chapter", resolution=1e-6):
    """DIK contact (THEORY.md §4.6) for an elastic rubber of tensile modulus E [Pa] (e = 1), one point.

    Returns a dict with ``gap_distance`` d [m], ``t``, ``contact_area_ratio`` (Eq. 14 at λ_min of
    Eq. 11), ``lambda_min`` [m] and the A9 penetration depths ``penetration_<nominal|conditional|summit>`` [m].

    Examples
    --------
    >>> r = dik_elastic(2.37, 2.14, 0.31e-3, 2.49e-3, 93e-6, 1.251, 3e6, 50e3)     # granite, 3 MPa, 50 kPa
    >>> round(r["t"], 2)                                                         # the chapter's gap: below the mean
    -0.29
    """
    from . import kernel as _k
    from .options import SimulateOptions

    sigma = float(sigma_from_xi_perp(xi_perp))
    gw = _k.GaussianGW()
    ln_e = math.log(float(modulus))
    table = np.full((1, 64), ln_e)
    mod = _k.Modulus(table, table + math.log(1e-6), np.zeros(1, dtype=np.intp), -20.0, 1.0, np.zeros(1))
    zmax_hat = 0.0                      # z_max/σ_HD at the mode of Gaussian heights (A5 default)
    pt = _k.Points(*(np.array([float(v)]) for v in (1e-3, pressure, D1, D2, xi_perp, xi_par, lambda2, s, sigma,
                                                      zmax_hat, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0)))
    options = SimulateOptions(closure=closure, resolution=resolution, engine="numpy")
    out = _k.friction_kernel(pt, mod, gw, options)
    t, t_s = out["t"], out["t_s"]
    shift = (s - 1.0) * zmax_hat
    result = {"gap_distance": float(out["gap_distance"][0]), "t": float(t[0]),
              "contact_area_ratio": float(out["contact_area_ratio"][0]), "lambda_min": float(out["lambda_min"][0]),
              "flags": int(out["flags"][0])}
    for kind in ("nominal", "conditional", "summit"):
        zp = _k.penetration_depth(kind, t, t_s - shift, sigma, sigma / s, gw)
        result[f"penetration_{kind}"] = float(zp[0])
    return result


#: the 18 elastic cases of THEORY.md §15
PRESSURES = (3e3, 12.3e3, 50e3)
MODULI = (3e6, 10e6, 100e6)


def closure_table(surfaces, *, n=512, box_roll_offs=4.0, seed=0, pressures=PRESSURES, moduli=MODULI, cases=None):
    """Both closures and Persson's area against exact contact on synthetic surfaces (THEORY.md §15).

    For each substrate of ``surfaces`` (Table 1 descriptors), one periodic surface of
    ``box_roll_offs`` roll-off wavelengths and n × n points; for every pressure and modulus the
    exact ū, area and mean indentation, the DIK d, area and A9 depths under both closures, and
    Persson's P(q1) on the box's wavenumbers, and the persson closure's mean-field check with A0 = the
    box (``persson_asperities``, ``persson_gap_mean_field_limit``; THEORY.md §15) (run by
    ``benchmarks/bench_closure.py``, ``benchmarks/bench_gap_limit.py`` and the slow tests).
    ``cases``: optional (substrate, E, p) triples to run
    (default: all).  Returns a list of dicts (σ = σ_HD = ξ⊥/√2).
    """
    from ...surface.psd_convert import bifractal_psd_arrays
    from ..contact.separation import mean_separation_arrays

    rows = []
    for sub in surfaces["substrate"].values:
        d = surfaces.sel(substrate=sub)
        desc = [float(d[k]) for k in DESCRIPTOR_KEYS]
        s_par = float(d["s"])
        q_roll = float(bifractal_psd_arrays(np.array([1.0]), *desc)[1])
        length = box_roll_offs * 2.0 * math.pi / q_roll
        heights = synthetic_areal_heights(*desc, n=n, length=length, seed=seed)
        q_box = np.geomspace(2 * math.pi / length, math.pi * n / length, 200)
        c_box = bifractal_psd_arrays(q_box, *desc)[0]
        sigma = float(sigma_from_xi_perp(desc[2]))
        for E in moduli:
            for p in pressures:
                if cases is not None and (str(sub), E, p) not in cases:
                    continue
                exact = exact_contact(heights, length, E, p)
                area_persson = float(mean_separation_arrays(q_box, c_box, E / 0.75, p)[2])
                row = {"substrate": str(sub), "modulus": E, "pressure": p, "sigma": sigma, "length": length,
                       "n": n, "exact_ubar": exact["mean_separation"] / sigma,
                       "exact_area": exact["contact_area_ratio"], "exact_indentation": exact["mean_indentation"],
                       "persson_area": area_persson, "surface_rms": float(np.std(heights)) / sigma}
                for closure in ("chapter", "persson"):
                    dik = dik_elastic(*desc, s_par, E, p, closure=closure)
                    row[f"{closure}_d"] = dik["gap_distance"] / sigma
                    row[f"{closure}_area" if closure == "chapter" else "persson_closure_area"] = dik["contact_area_ratio"]
                    for kind in ("nominal", "conditional", "summit"):
                        row[f"{closure}_{kind}"] = dik[f"penetration_{kind}"]
                row.update(_mean_field_check(row["persson_d"], desc[3], length))
                rows.append(row)
    return rows


def _mean_field_check(t, xi_par, length):
    """The flag ``gap_mean_field_limit`` of the persson closure's gap t = d/σ_HD with A0 = the box (THEORY.md §15)."""
    import xarray as xr

    from .levels import FULL_CONTACT_GAP, MEAN_FIELD_MIN_ASPERITIES, asperities_above_gap

    count = float(asperities_above_gap(xr.DataArray(float(t)), float(xi_par), float(length) ** 2))
    return {"persson_asperities": count,
            "persson_gap_mean_field_limit": bool(count < MEAN_FIELD_MIN_ASPERITIES or t < FULL_CONTACT_GAP)}


def penetration_tracking(rows, closure, substrate):
    """Per A9 variant: mean ratio ⟨z_p⟩/(ū − z_low)_exact and the scatter (std of its log) over the cases."""
    out = {}
    for kind in ("nominal", "conditional", "summit"):
        r = np.array([row[f"{closure}_{kind}"] / row["exact_indentation"] for row in rows
                      if row["substrate"] == substrate])
        out[kind] = (float(np.exp(np.mean(np.log(r)))), float(np.std(np.log(r))))
    return out
