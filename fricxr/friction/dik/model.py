"""The labelled DIK friction model: :func:`simulate` (THEORY.md §4-7).

Four steps: input resolution (:mod:`fricxr.friction.material.inputs`,
:mod:`fricxr.friction.dik.descriptors`) → a modulus table over the frequencies
needed (:func:`fricxr.friction.material.tables.modulus_table`) → the vectorised
kernel (:func:`fricxr.friction.dik.kernel.friction_kernel`), called with its
inputs by name through ``xr.apply_ufunc(dask="parallelized")`` → annotation
(units from ``fricxr.schema.VARIABLES``, flags through :class:`fricxr.flags.Flags`,
options and provenance in attrs).
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import xarray as xr

from ... import schema
from ...dma.spectrum import exponent_from_slope
from ...errors import DataQualityWarning, ExtrapolationWarning, ModelError, SchemaError
from . import kernel as _k
from . import levels as _levels
from .descriptors import resolve_surface
from ..material.inputs import (as_parameter, as_pressure, as_velocity, check_aligned, material_parameter,
                               resolve_material)
from ..material.tables import modulus_table
from .options import DEFAULT_OPTIONS, DEFAULT_RESOLUTION, SimulateOptions
from ..options import WLF_CHAPTER, resolve_options, resolved_engine

__all__ = ["simulate", "DEFAULT_OPTIONS", "SimulateOptions", "flag_names", "FLAGS", "WLF_CHAPTER"]

#: the flag table of :func:`simulate` (variable ``flags``)
FLAGS = _k.FLAGS

def flag_names(flag: int) -> list[str]:
    """Names of the bits set in a ``flags`` value of :func:`simulate`.

    Examples
    --------
    >>> flag_names(0)
    []
    >>> flag_names(FLAGS.bit("mu_above_bound") | FLAGS.bit("master_curve_extrapolated"))
    ['master_curve_extrapolated', 'mu_above_bound']
    """
    return FLAGS.names_of(flag)


# --------------------------------------------------------------------------
# step 1: input resolution
# --------------------------------------------------------------------------

def _adhesion(prony, tau0, vc, modulus_ratio, n, options, allow):
    """tau0, vc, E_inf/E_0 and n of Eq. (16) with their sources (A12, A13), range-checked."""
    R, r_src = material_parameter(modulus_ratio, prony, "modulus_ratio", options.modulus_ratio_source)
    if n is None and isinstance(modulus_ratio, xr.Dataset) and "n" in modulus_ratio:
        n = modulus_ratio["n"]  # the printed n of Table 3 (A13)
    n_da, n_src = material_parameter(n, prony, "n")
    if n_da is None and "m" in prony:
        n_da, n_src = xr.apply_ufunc(exponent_from_slope, prony["m"]), "Eq. (17) from material m"
    if tau0 is None:
        if vc is not None:
            raise ModelError("simulate: vc is given without tau0; adhesion (Eq. 16) needs both (or neither for wet "
                             "friction).")
        return {"tau0": xr.DataArray(0.0), "vc": xr.DataArray(1.0), "modulus_ratio": xr.DataArray(0.0),
                "n": xr.DataArray(0.0)}, None
    if vc is None or R is None or n_da is None:
        raise ModelError("simulate: adhesion (tau0 given) also needs vc, modulus_ratio and n "
                         "(or a material carrying modulus_ratio and m).")
    out = {"tau0": as_parameter("tau0", tau0, allow=allow.get("tau0"), mask=True),
           "vc": as_parameter("vc", vc, allow=allow.get("vc"), mask=True),
           "modulus_ratio": as_parameter("modulus_ratio", R, allow=allow.get("modulus_ratio"), mask=True),
           "n": as_parameter("n", n_da, allow=allow.get("n"), mask=True)}
    return out, (r_src, n_src)


def _points(material, surface, *, velocity, pressure, b, tau0, vc, modulus_ratio, n, temperature, heights, shifts,
            options):
    """Every kernel input as a named DataArray (SI), the resolved material and surface."""
    allow = options.allow or {}
    prony = resolve_material(material, temperature, shifts, wlf=options.wlf, stacklevel=4,
                             representation=options.material_representation)
    surf = resolve_surface(surface, heights, options.z_max)
    if np.any(surf.descriptors["xi_par"].values <= options.lambda_floor):
        raise ModelError(f"simulate: lambda_floor = {options.lambda_floor:g} m is not below xi_par; the numerical floor "
                         "of lambda_min must be far below the lateral cut-off (default 1e-9 m).")
    adhesion, sources = _adhesion(prony, tau0, vc, modulus_ratio, n, options, allow)
    points = {"velocity": as_velocity(velocity), "pressure": as_pressure(pressure), **surf.descriptors,
              "sigma_hd": surf.sigma_hd, "zmax_hat": surf.zmax_hat, "b": as_parameter("b", b, allow=allow.get("b"), mask=True),
              **adhesion, "ln_aT": prony["log_aT"] * np.log(10.0)}
    check_aligned(points)
    return points, prony, surf, sources


# --------------------------------------------------------------------------
# step 2: the modulus table over the frequencies needed
# --------------------------------------------------------------------------

def _finite(da):
    v = np.asarray(da.values, dtype=float)
    return v[np.isfinite(v)]


def _table(prony, points, options):
    """ln|E*|, ln E'' on a uniform ln(omega) grid from the slowest xi_par to the fastest floor (THEORY.md §4.6)."""
    v, ln_aT = _finite(points["velocity"]), _finite(points["ln_aT"])
    wmin = 2 * np.pi * v.min() * float(np.exp(ln_aT.min())) / _finite(points["xi_par"]).max()
    wmax = 2 * np.pi * v.max() * float(np.exp(ln_aT.max())) / options.lambda_floor
    rng = (np.floor(np.log10(wmin)) - 1.0, np.ceil(np.log10(wmax)) + 1.0)
    if not (np.all(np.isfinite(rng)) and 0 < rng[1] - rng[0] <= 200):
        raise ModelError(f"simulate: the frequencies needed span log10 omega = {rng} rad/s, beyond any master curve; "
                         "check the units of velocity, temperature and the descriptors.")
    table = modulus_table(prony.drop_vars("log_aT"), log10_range=rng, per_decade=options.table_per_decade,
                          smoothing=options.material_smoothing)
    table.attrs["omega_sampled"] = (float(wmin), float(wmax))
    if options.modulus == "shear":   # G = E/3 in place of E (incompressible, as A26): a reproduction setting
        for name in ("ln_abs_modulus", "ln_loss_modulus"):
            table[name] = table[name] - np.log(3.0)
    return table


def _material_deviation(prony, table):
    """Largest deviation of the material representation from its data over the frequencies sampled (§16.6)."""
    from ..material.tabulated import is_tabulated, representation_deviation

    data = prony if is_tabulated(prony) else None
    if data is None and "measured_storage_modulus" in prony:
        data = xr.Dataset({"storage_modulus": prony["measured_storage_modulus"],
                           "loss_modulus": prony["measured_loss_modulus"]})
    if data is None:
        return None
    return representation_deviation(table, data, table.attrs["omega_sampled"])


# --------------------------------------------------------------------------
# step 3: the kernel, called by name
# --------------------------------------------------------------------------

def _run_kernel(*arrays, names, ln_abs_index, x0, step, options, frequency_range, gw, spectrum_q=None):
    """numpy side of ``apply_ufunc``: broadcast the named point arrays, flatten, run the kernel, reshape."""
    fields = dict(zip(names, arrays))
    ln_abs, ln_loss = arrays[ln_abs_index], arrays[ln_abs_index + 1]
    psd = arrays[ln_abs_index + 2] if spectrum_q is not None else None
    shapes = [np.shape(fields[k]) for k in _k.Points._fields] + [ln_abs.shape[:-1]]
    lead = np.broadcast_shapes(*shapes, *([] if psd is None else [psd.shape[:-1]]))
    flat = {k: np.broadcast_to(np.asarray(fields[k], dtype=float), lead).ravel() for k in _k.Points._fields}
    K = ln_abs.shape[-1]
    tlead = ln_abs.shape[:-1]
    rows = np.broadcast_to(np.arange(int(np.prod(tlead, dtype=np.int64))).reshape(tlead), lead).ravel()
    mod = _k.Modulus(np.ascontiguousarray(ln_abs).reshape(-1, K), np.ascontiguousarray(ln_loss).reshape(-1, K),
                     rows, x0, step, flat["ln_aT"])
    spectrum = None if psd is None else (spectrum_q, np.broadcast_to(psd, lead + psd.shape[-1:]).reshape(-1, psd.shape[-1]))
    res = _k.friction_kernel(_k.Points(**flat), mod, gw, options, frequency_range=frequency_range, spectrum=spectrum)
    return tuple(res[name].reshape(lead) for name in _k.OUTPUTS)


def _apply(points, table, gw, options, spectrum=None):
    names = list(points)
    args = list(points.values()) + [table["ln_abs_modulus"], table["ln_loss_modulus"]]
    core = [[]] * len(names) + [["omega_node"], ["omega_node"]]
    kwargs = dict(names=names, ln_abs_index=len(names), x0=table.attrs["ln_omega0"], step=table.attrs["ln_omega_step"],
                  options=options, frequency_range=(table.attrs["frequency_min"], table.attrs["frequency_max"]), gw=gw)
    if spectrum is not None:
        args.append(spectrum)
        core.append(["psd_wavenumber"])
        kwargs["spectrum_q"] = spectrum["psd_wavenumber"].values
    outs = xr.apply_ufunc(_run_kernel, *args, input_core_dims=core, output_core_dims=[[]] * len(_k.OUTPUTS),
                          kwargs=kwargs, dask="parallelized", vectorize=False,
                          output_dtypes=[float] * (len(_k.OUTPUTS) - 1) + [np.int32])
    return dict(zip(_k.OUTPUTS, outs))


def _run(points, table, surf, options, spectrum=None):
    """The kernel over all points; one call per substrate when each has its own measured heights."""
    if surf.gw is None:
        return _apply(points, table, _k.GaussianGW(), options, spectrum)
    if not isinstance(surf.gw, dict):
        return _apply(points, table, _k.EmpiricalAdapter(surf.gw), options, spectrum)
    parts = []
    for sub, emp in surf.gw.items():
        sel = {k: (x.sel(substrate=sub) if "substrate" in x.dims else x) for k, x in points.items()}
        spec = spectrum.sel(substrate=sub) if spectrum is not None and "substrate" in spectrum.dims else spectrum
        parts.append(_apply(sel, table, _k.EmpiricalAdapter(emp), options, spec))
    return {name: xr.concat([p[name] for p in parts], dim="substrate") for name in _k.OUTPUTS}


def _closure_spectrum(psd, options):
    """The measured areal PSD of ``closure='persson'`` over ``psd_wavenumber`` (positive part), or None."""
    if psd is None:
        return None
    if options.closure != "persson":
        raise ModelError(f"simulate: psd is used only by closure='persson' (got closure={options.closure_label!r}); "
                         "drop psd or set closure='persson'.")
    from ..contact.psd import areal_psd_of as _areal_psd

    c, _ = _areal_psd(psd)
    c = c.astype(float).transpose(..., "wavenumber")
    positive = np.all(np.asarray(c.values) > 0, axis=tuple(range(c.ndim - 1)))
    if positive.sum() < 3 or not np.all(np.isfinite(c.values)):
        raise ModelError("simulate: psd must be finite with at least 3 positive values at common wavenumbers.")
    first = int(np.argmax(positive))       # an Abel-inverted profile PSD may have zeros at its lowest wavenumbers
    if not np.all(positive[first:]):
        raise ModelError("simulate: psd has zero or negative values above its lowest wavenumbers; bin or smooth it.")
    c = c.isel(wavenumber=slice(first, None))
    c = c.drop_vars([k for k in c.coords if "wavenumber" in c[k].dims and k != "wavenumber"])
    return c.rename(wavenumber="psd_wavenumber")


def _aligned_spectrum(spectrum, points):
    """The closure's PSD aligned with the surface along every label dim (the one alignment rule, fricxr.rules).

    Same labels in another order are put in the surface's order; other labels, or a PSD over a dim the
    surface lacks (a two-substrate PSD with a one-substrate surface), are a SchemaError naming both.
    """
    if spectrum is None:
        return None
    from ...rules import align_labels as _aligned

    for dim in [d for d in spectrum.dims if d != "psd_wavenumber"]:
        holder = next(((k, v) for k, v in points.items() if dim in v.dims), None)
        if holder is not None:
            spectrum = _aligned(holder[1], spectrum, dim, names=(f"the {holder[0]} of the surface", "psd"),
                                what="simulate")
            continue
        labels = [str(v) for v in spectrum[dim].values] if dim in spectrum.coords else list(range(spectrum.sizes[dim]))
        scalar = next((str(v[dim].values) for v in points.values() if dim in v.coords and v[dim].ndim == 0), None)
        if scalar is not None and scalar in labels:
            spectrum = spectrum.isel({dim: labels.index(scalar)})
            continue
        raise SchemaError(f"simulate: psd is over {dim} {labels} but the surface is not (it is "
                          f"{'one ' + dim + ' ' + repr(scalar) if scalar else 'one surface'}); give the PSD of that "
                          f"surface (psd.sel({dim}=...)) or a surface over the same {dim} labels.")
    return spectrum


# --------------------------------------------------------------------------
# step 4: annotation
# --------------------------------------------------------------------------

def _annotate(outs, prony, surf, points, options, sources):
    flags = FLAGS.attach(xr.Dataset(), outs["flags"])  # the flag variables on their own: one merge below
    ds = xr.Dataset({**{name: schema.set_attrs(outs[name], name) for name in _k.OUTPUTS if name != "flags"},
                     **flags.data_vars})
    if sources is None:
        ds["mu_adh"].attrs["note"] = "no adhesion parameters given (wet friction: mu = mu_hys)"
    order = [d for d in ("filler", "substrate", "pressure", "velocity") if d in ds.dims]
    ds = schema.annotate(ds.transpose(*order, ...))
    p = points["pressure"]
    ds.attrs.update({
        "model": "DIK/Klueppel rubber friction (Busse, Le Gal, Klueppel 2010), THEORY.md sections 4-7",
        "closure": options.closure_label,
        "s_exponent_eq11": options.s_exponents[0], "s_exponent_eq14": options.s_exponents[1],
        "penetration_depth_definition": options.penetration, "z_max": str(options.z_max),
        "height_distribution": surf.height_distribution,
        "modulus_conversion": _conversion(prony.attrs["deformation"], options.modulus),
        "sample_thickness": options.sample_thickness,
        "reference_temperature": float(prony.attrs["reference_temperature"]),
        "lambda_floor": options.lambda_floor,
        "modulus_ratio_source": str(sources[0]) if sources else "none (no adhesion)",
        "adhesion_exponent_source": str(sources[1]) if sources else "none (no adhesion)",
        "resolution": options.resolution,
        **({"pressure": float(p.values)} if p.ndim == 0 else {}),
        "gap_distance_note": _GAP_NOTES.get(options.closure_label, "d from the user's closure (A28)"),
        "mu_bound": _k.MU_BOUND,
    })
    for key in ("test_temperature_source", "shift_source", "temperature_note", "shift_law", "flag_default_shift_law",
                "shift_law_note"):
        if key in prony.attrs:
            ds.attrs[key] = prony.attrs[key]
    source = prony.attrs.get("shift_source")
    t_info = {"temperature": None if source == "none" else source}
    if source == "WLF":
        t_info.update(wlf_C1=prony.attrs["wlf_C1"], wlf_C2=prony.attrs["wlf_C2"])
    return schema.add_provenance(ds, "friction.simulate", parameters=options.record() | t_info)


def _conversion(deformation, modulus):
    """The attrs' note on which modulus entered the model (A26, ``modulus=``)."""
    if modulus == "shear":
        return ("G in place of E (modulus='shear', a reproduction setting): G as measured" if deformation == "shear"
                else "G in place of E (modulus='shear', a reproduction setting): G = E/3 (nu = 1/2)")
    return "E = 3G (A26)" if deformation == "shear" else "tensile (E) as given"


_GAP_NOTES = {
    "chapter": "d is the model's gap from the implied load balance (THEORY.md §4.5, §15), not an exact elastic mean "
               "separation",
    "persson": "d is Persson's mean interfacial separation u_bar(sigma0) with gamma = 0.45 on the bifractal PSD of "
               "the descriptors (q from a quarter of the roll-off to 2 pi/resolution) and |E*(2 pi v/xi_par)|/(1 - "
               "nu^2); Eq. (13) no longer holds by construction, see eq13_residual (THEORY.md §15)",
}

_WARNED = {
    "master_curve_extrapolated": (ExtrapolationWarning, "the master curve is evaluated outside the frequency range "
                                  "of its data (flag_master_curve_extrapolated); results there rest on the Prony "
                                  "extrapolation"),
    "contact_area_above_one": (ExtrapolationWarning, "A_c/A0 > 1 at {count} point(s) (flag_contact_area_above_one): "
                               "full contact, outside the partial-contact model (THEORY.md §4.5); lower the pressure "
                               "or check the descriptors"),
    "mu_above_bound": (ExtrapolationWarning, "mu > {bound:g} (or not finite) at {count} point(s) (flag_mu_above_bound): "
                       "beyond a physical friction coefficient; check tau0/pressure and b"),
    "non_finite_output": (ExtrapolationWarning, "NaN or inf outputs at {count} point(s) with finite inputs "
                          "(flag_non_finite_output)"),
    "parameter_implausible": (ExtrapolationWarning, "b, tau0 or vc lie outside their plausible ranges "
                              "(fricxr.ranges.PLAUSIBLE_RANGES) at {count} point(s) (flag_parameter_implausible): "
                              "possible in the model but not for rubber on a road or track; check the values and "
                              "their units"),
    "parameter_missing": (DataQualityWarning, "{count} point(s) have NaN (masked) parameters b, tau0, vc, "
                          "modulus_ratio or n; their outputs are NaN (flag_parameter_missing)"),
    "excitation_depth": (DataQualityWarning, "the excitation depth b<z_p> exceeds the sample thickness or xi_par at "
                         "{count} point(s) (flag_excitation_depth; see excitation_depth): a dissipating layer thicker "
                         "than the rubber or than the largest roughness scale; check b, the closure and the penetration "
                         "depth (THEORY.md §5)"),
    "gap_mean_field_limit": (DataQualityWarning, "fewer than {asperities:.0f} macro-asperities are expected above the "
                             "physical gap in the nominal area at {count} point(s) (flag_gap_mean_field_limit; see "
                             "asperities_above_gap): the mean-field gap may be more than 30 % off there (THEORY.md §15)"),
    "material_deviates": (DataQualityWarning, "the material representation departs by more than 5 % from the "
                          "master curve's data at the frequencies sampled at {count} point(s) "
                          "(flag_material_deviates; see material_deviation)"),
}


def _warn_flags(ds):
    if ds["flags"].chunks is not None:  # lazy: flags unknown until computed
        return
    flags = np.asarray(ds["flags"].values)
    for name, (category, text) in _WARNED.items():
        count = int(np.count_nonzero(flags & FLAGS.bit(name)))
        if count:
            warnings.warn("simulate: " + text.format(count=count, bound=_k.MU_BOUND,
                                                     asperities=_levels.MEAN_FIELD_MIN_ASPERITIES) + ".",
                          category, stacklevel=3)


def simulate(material, surface, velocity, pressure, b=1.0, tau0=None, vc=None, temperature=None, *, shifts=None,
             options=None, **overrides) -> xr.Dataset:
    """Simulate DIK rubber friction (THEORY.md §4-7) over all broadcast dimensions.

    Inputs in SI, or labelled DataArrays/Datasets whose ``units`` attrs are converted
    (velocity in mm/s, pressure in kPa, temperature in K, Prony strengths in MPa and
    relaxation times in ms, descriptor lengths in mm or µm ...).  Parameters are checked
    at the door (ModelError with the allowed range); outputs outside the model's validity
    are flagged and warned about.

    Parameters
    ----------
    material : xarray.Dataset
        Prony Dataset (kind ``"prony"``; e.g. :func:`fricxr.dma.synthetic.synthetic_compound`), used as
        it is, or a tabulated master curve, used as given by monotone log-log interpolation
        (THEORY.md §16.6; ``material_representation='prony'`` refits it with ``fricxr.dma.fit_prony``;
        the result then carries ``material_deviation``, flagged above 5 %).  Shear moduli are
        converted with E = 3G (A26).  Extra dims (``filler``, ``sample``) broadcast; zero Prony
        strengths (ragged compounds on a common grid) are allowed; dask chunks are computed.
        Variables ``modulus_ratio``, ``m``/``n`` in it serve as defaults for Eq. (16).
    surface : xarray.Dataset
        Descriptors D1, D2 [1] (2 < D2 < 3, 2 <= D1 < 3), xi_perp, xi_par, lambda2 [m], s [1],
        optional sigma_hd, z_max [m] (scalars or over ``substrate``).  sigma_hd defaults to
        xi_perp/sqrt(2) (A3).
    velocity : array_like or DataArray
        Sliding velocity [m/s] (> 0); a plain 1-D array becomes the ``velocity`` dim.
    pressure : float or DataArray
        Nominal pressure sigma_0 [Pa] (> 0).
    b : float or DataArray
        Excitation-depth factor, Eq. (10) [1] (> 0).
    tau0, vc : float or DataArray, optional
        Adhesion parameters of Eq. (16) [Pa], [m/s] (> 0); without them mu_adh = 0 (wet friction).
    temperature : float or DataArray, optional
        Test temperature [degC] (A27); other than the material's reference it shifts the
        frequencies by a_T (``shifts`` table, else WLF with ``wlf`` = (C1, C2) Ferry constants).
        Without it the material's reference temperature is used, with a DataQualityWarning.
    shifts : xarray.Dataset, optional
        Shift table; its reference temperature must agree with the material's within 0.1 K
        (else re-reference it with ``fricxr.dma.rereference``).
    options : SimulateOptions or dict, optional
        Model choices and numerics (:class:`~fricxr.friction.dik.options.SimulateOptions`, its
        defaults when None).
    **overrides
        Any field of :class:`~fricxr.friction.dik.options.SimulateOptions` as a keyword, replacing
        the value in ``options`` (an unknown keyword is a ModelError listing the fields):
    modulus_ratio, n : float, DataArray or materials Dataset, optional
        E_inf/E_0 (> 0) and the adhesion exponent (0 < n <= 0.5) (default: from ``material``;
        n from Eq. 17 of m).  A materials table such as
        ``fricxr.datasets.load("busse2010_materials")`` as ``modulus_ratio`` gives
        ``modulus_ratio_<modulus_ratio_source>`` (A12) and its printed n (A13).
    heights : array_like, DataArray or profile Dataset, optional
        Measured heights: the empirical Greenwood-Williamson functions (THEORY.md §2.9) replace
        the Gaussian ones and sigma_hd becomes their std (unless ``surface`` gives it).
    psd : xarray.Dataset, optional
        Measured areal PSD (``psd`` over ``wavenumber``, optionally over ``substrate``; a profile PSD
        is converted with ``psd_2d``) for ``closure='persson'`` instead of the descriptors' bifractal
        PSD; its first positive wavenumber is taken as the system size 2π/L.
    closure : 'chapter', 'persson' or callable
        Closure for the gap distance (A10/A28).  'chapter' (default): the implied load balance of §4.5
        (Eq. 13 then holds to machine precision).  'persson': d = Persson's mean interfacial separation
        ū(σ0) (:func:`fricxr.friction.mean_separation`, Yang & Persson's γ = 0.45) on the bifractal PSD
        of the descriptors from a quarter of its roll-off wavenumber to 2π/``resolution``, with the
        contact modulus |E*(2π v/ξ∥)|/(1 − ν²), ν = ½ (THEORY.md §15); flag ``gap_below_summits`` where
        d lies below the lowest summits.  A callable
        ``closure(pressure, modulus, surface) -> d [m]`` (numpy, broadcasting; ``modulus`` =
        |E*(2 pi v/xi_par)| [Pa], ``surface`` a dict of D1, D2, xi_perp, xi_par, lambda2, s,
        sigma_hd arrays) supplies another load-gap relation; ``eq13_residual`` reports how far
        Eq. (13) is then violated.
    s_exponents : (float, float)
        Exponents a, b of s in the denominators of Eqs. (11) and (14) (A10; (1.5, 1.5) as printed,
        (-1.5, 1.5) is the GW alternative with s^{3/2} in the numerator of Eq. 11).
    penetration : {'nominal', 'conditional', 'summit'}
        Mean penetration depth (A9): sigma_HD F_1(t), sigma_HD F_1/F_0, sigma_SHD F_1^(s)(t_s).
    z_max : 'mode' or float
        Fixed point of Eq. (7) (A5): the mode of the height distribution, or z_max/sigma_HD.
    lambda_floor, resolution : float
        Numerical floor of lambda_min and the profile resolution lambda_c [m] (flags); resolution
        None (default): the sampling step of the surface's data when known
        (:func:`fricxr.friction.dik.descriptors.sampling_step_of`), else 1 µm.
    scan_per_decade, hysteresis_per_decade, table_per_decade : int
        Numerics (>= 1): Eq. (11) scan, Simpson nodes of Eq. (9), modulus table.
    engine : {'auto', 'numba', 'numpy'}
        Compiled per-point loops or pure numpy arrays for Eq. (11) and Eq. (9); 'auto'
        (default) takes numba from 1000 points of the whole grid on (same values to 1e-12).
    modulus_ratio_source : {'tsweep', 'fsweep'}
        Which E_inf/E_0 of a materials table to use (A12; the chapter does not say, T-sweep default).
    wlf : (float, float)
        Ferry WLF constants (C1, C2 [K]) for a temperature without ``shifts`` (default the chapter's).
    allow : dict, optional
        Explicitly allowed ranges replacing the physical ones, e.g. ``{"n": (0, 1)}``.
    material_representation : {None, 'tabulated', 'prony'}
        How a tabulated master curve enters (None: tabulated; a Prony Dataset as it is).
    material_smoothing : float, optional
        Robust smoothing width of a tabulated curve [decades] (default: none).

    Returns
    -------
    xarray.Dataset
        lambda_min, gap_distance, penetration_depth [m], t, t_s, contact_area_ratio [1],
        shear_strength [Pa], mu_hys, mu_adh, mu [1], eq13_residual [1], ``flags`` (bit mask,
        CF flag_masks/flag_meanings; :func:`flag_names` decodes it) and one boolean
        ``flag_<name>`` per flag; options in attrs.

    Examples
    --------
    >>> import numpy as np
    >>> from fricxr.datasets import load
    >>> from fricxr.dma.synthetic import synthetic_compound
    >>> material = synthetic_compound(450.0, 0.6, 1.2e6)            # E_inf/E_0, m, E_0 [Pa]
    >>> granite = load("busse2010_surfaces").sel(substrate="granite")
    >>> ds = simulate(material, granite, np.logspace(-4, -2, 3), 12.3e3, b=7.0, temperature=20.0)
    >>> ds.mu.dims, ds.mu.attrs["units"], int(ds.flags.max())
    (('velocity',), '1', 0)
    >>> ds.mu.round(2).values.tolist()                               # wet: hysteresis only
    [0.24, 0.37, 0.83]
    >>> dry = simulate(material, granite, np.logspace(-4, -2, 3), 12.3e3, b=7.0, tau0=2e4, vc=1e-3, n=0.3,
    ...                temperature=20.0)
    >>> (dry.mu - dry.mu_hys).round(2).values.tolist()               # adhesion, Eq. (16)
    [1.93, 2.91, 2.91]
    """
    options = resolve_options(SimulateOptions, options, overrides, what="simulate")
    _levels.warn_closure_of_b(b, options)
    if options.resolution is None:   # the profile's own sampling step when the surface carries it
        from .descriptors import sampling_step_of

        step = sampling_step_of(surface, options.heights)[0]
        options = dataclasses.replace(options, resolution=step or DEFAULT_RESOLUTION)
    points, prony, surf, sources = _points(material, surface, velocity=velocity, pressure=pressure, b=b, tau0=tau0,
                                           vc=vc, modulus_ratio=options.modulus_ratio, n=options.n,
                                           temperature=temperature, heights=options.heights, shifts=shifts,
                                           options=options)
    table = _table(prony, points, options)
    # 'auto' is decided once on the whole grid (not per dask chunk; the material's case dims too, e.g. filler)
    # and recorded as what ran
    sizes = {dim: n for da in [*points.values(), table["ln_abs_modulus"]] for dim, n in da.sizes.items()
             if dim != "omega_node"}
    options = dataclasses.replace(options, engine=resolved_engine(options.engine, int(np.prod(list(sizes.values())))))
    spectrum = _aligned_spectrum(_closure_spectrum(options.psd, options), points)
    outs = _run(points, table, surf, options, spectrum)
    level_bits, level_vars = _levels.level_flags(outs, points, options, FLAGS.bit)
    outs["flags"] = (outs["flags"] | level_bits).astype(np.int32).transpose(*outs["flags"].dims, ...)
    deviation = _material_deviation(prony, table)
    if deviation is not None:
        from ..material.tabulated import DEVIATION_LIMIT

        bad = (deviation > DEVIATION_LIMIT).astype(np.int32) * np.int32(FLAGS.bit("material_deviates"))
        outs["flags"] = (outs["flags"] | bad).astype(np.int32).transpose(*outs["flags"].dims, ...)
    ds = _annotate(outs, prony, surf, points, options, sources)
    for name, da in level_vars.items():
        ds[name] = da.transpose(*[d for d in ds["flags"].dims if d in da.dims], ...)
    if spectrum is not None:
        ds.attrs["closure_psd"] = (f"measured areal PSD, q = {float(spectrum['psd_wavenumber'][0]):.4g} ... "
                                   f"{float(spectrum['psd_wavenumber'][-1]):.4g} 1/m")
    ds.attrs["material_representation"] = prony.attrs.get("material_representation", "prony (as given)")
    if deviation is not None:
        ds["material_deviation"] = deviation
        ds.attrs["material_deviation_max"] = float(deviation.max())
    _warn_flags(ds)
    return ds
