"""The labelled DIK friction model: :func:`simulate` (MODEL.md §4-7).

Broadcasts material (e.g. ``filler``), surface (e.g. ``substrate``), pressure,
velocity and the fit parameters (b, tau0, vc) against each other and applies
the vectorised kernel of :mod:`fricxr.friction.kernel` with
``xr.apply_ufunc(dask="parallelized")``.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import ExtrapolationWarning, FricxrTypeError, ModelError, SchemaError
from . import kernel as _k
from .gw import EmpiricalGW
from .material import as_prony, modulus_table

__all__ = ["simulate", "DEFAULT_OPTIONS", "flag_names", "WLF_CHAPTER"]

#: chapter's WLF constants in Ferry's convention (C1 > 0, C2 [K]), T_ref = 20 degC (MODEL.md §3.2, A11)
WLF_CHAPTER = (3.85, 91.2)

DEFAULT_OPTIONS = {
    "closure": "chapter",            # A10/A28: implied load balance of MODEL.md §4.5
    "s_exponents": (1.5, 1.5),       # A10: s^a in Eq. (11), s^b in Eq. (14) (denominators)
    "penetration": "nominal",        # A9: 'nominal' | 'conditional' | 'summit'
    "z_max": "mode",                 # A5: 'mode' or z_max/sigma_HD as a number
    "modulus_ratio_source": "tsweep",  # A12 (when taken from a materials table)
    "lambda_floor": 1e-9,            # numerical floor of lambda_min [m] (§4.6)
    "resolution": 1e-6,              # profile resolution lambda_c [m] (flag only)
    "scan_per_decade": 20,
    "hysteresis_per_decade": 64,
    "table_per_decade": 128,
    "engine": "numba",
}

_UNITS = {"lambda_min": "m", "gap_distance": "m", "penetration_depth": "m", "t": "1", "t_s": "1",
          "contact_area_ratio": "1", "shear_strength": "Pa", "mu_hys": "1", "mu_adh": "1", "mu": "1",
          "eq13_residual": "1", "flags": "1"}


def flag_names(flag: int) -> list[str]:
    """Names of the bits set in a ``flags`` value of :func:`simulate`."""
    return [name for name, bit in _k.FLAG_BITS.items() if int(flag) & bit]


def _as_da(value, name, dim=None):
    if value is None:
        return None
    if isinstance(value, xr.Dataset):
        raise FricxrTypeError(f"{name}: expected a number, array or DataArray, got a Dataset.")
    if isinstance(value, xr.DataArray):
        unit = value.attrs.get("units")
        canon = schema.VARIABLES.get(name, ("1",))[0]
        if unit is not None and name in schema.VARIABLES:
            from .. import units as _units
            if not _units.same_unit(unit, canon):
                value = value.copy(data=_units.to_canonical(value.values, unit, canon, what=name))
        return value.astype(float)
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return xr.DataArray(arr)
    if dim is None or arr.ndim != 1:
        raise ModelError(f"{name}: give an array as a DataArray with named dims (only velocity may be a plain 1-D array).")
    return xr.DataArray(arr, dims=(dim,), coords={dim: (dim, arr, {"units": schema.VARIABLES[dim][0]})})


def _check(cond, message):
    if np.any(cond):
        raise ModelError(message)


def _finite_values(da):
    v = np.asarray(da.values, dtype=float)
    return v[np.isfinite(v)]


def _surface_inputs(surface):
    if not isinstance(surface, xr.Dataset):
        raise FricxrTypeError(f"surface: expected a descriptors Dataset (D1, D2, xi_perp, xi_par, lambda2, s), got {type(surface).__name__}.")
    schema.validate(surface, "descriptors")
    if "s" not in surface:
        raise SchemaError("surface: the affine summit parameter 's' is missing (Table 1: 1.25).")
    out = {k: surface[k].astype(float) for k in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
    for key in ("D1", "D2"):
        v = _finite_values(out[key])
        _check((v <= 2) | (v >= 3), f"surface: {key} = {v[(v <= 2) | (v >= 3)][:3]} lies outside (2, 3); "
                                    "a self-affine surface needs 2 < D < 3 (MODEL.md §2.4).")
    for key in ("xi_perp", "xi_par", "lambda2"):
        _check(_finite_values(out[key]) <= 0, f"surface: {key} must be positive [m].")
    _check(_finite_values(out["s"]) <= 0, "surface: s must be positive (Table 1: 1.25).")
    bad = (out["lambda2"] >= out["xi_par"]).values
    _check(bad, "surface: lambda2 >= xi_par; the cross-over length must lie below the lateral cut-off "
                "(lambda2 < xi_par, MODEL.md §2.5). Check the order of the descriptors.")
    if "sigma_hd" in surface:
        out["sigma_hd"] = surface["sigma_hd"].astype(float)
    else:
        out["sigma_hd"] = out["xi_perp"] / np.sqrt(2.0)  # A3
    out["z_max"] = surface["z_max"].astype(float) if "z_max" in surface else None
    return out


def _log_aT(temperature, reference, wlf, shifts):
    if temperature is None:
        return xr.DataArray(0.0), {"temperature": None}
    T = _as_da(temperature, "temperature")
    if shifts is not None:
        schema.validate(shifts, "shifts")
        if abs(float(shifts.attrs["reference_temperature"]) - reference) > 1e-9:
            raise ModelError(f"shifts: reference_temperature {shifts.attrs['reference_temperature']} differs from the "
                             f"material's {reference} degC; re-reference the shift table.")
        tt = shifts["temperature"].values
        _check((_finite_values(T) < tt.min()) | (_finite_values(T) > tt.max()),
               f"temperature: outside the shift table range [{tt.min()}, {tt.max()}] degC.")
        log_aT = shifts["log_aT"].interp(temperature=T) if "temperature" in T.dims else \
            xr.DataArray(np.interp(float(T), tt, shifts["log_aT"].values))
        info = {"temperature": "shift table"}
    else:
        try:
            from ..dma.laws import wlf_log_aT
        except ImportError:  # fallback: Ferry's WLF form, MODEL.md §3.2
            def wlf_log_aT(temperature, C1, C2, reference_temperature):
                dt = np.asarray(temperature, dtype=float) - reference_temperature
                return np.where(C2 + dt > 0, -C1 * dt / (C2 + dt), np.nan)
        C1, C2 = wlf
        log_aT = xr.apply_ufunc(wlf_log_aT, T, C1, C2, reference)
        info = {"temperature": "WLF", "wlf_C1": C1, "wlf_C2": C2}
    _check(~np.isfinite(np.asarray(log_aT.values, dtype=float)),
           "temperature: the shift factor is undefined (below the WLF singularity T - T_ref <= -C2); "
           "use a tabulated shift table (shifts=...).")
    return log_aT * np.log(10.0), info


def _heights_gw(heights):
    if heights is None:
        return None
    if isinstance(heights, xr.Dataset):
        if "height" not in heights:
            raise SchemaError("heights: a Dataset must hold 'height' (a levelled profile).")
        heights = heights["height"]
    if isinstance(heights, xr.DataArray) and "substrate" in heights.dims:
        return {sub: EmpiricalGW(heights.sel(substrate=sub).values) for sub in heights["substrate"].values}
    vals = heights.values if isinstance(heights, xr.DataArray) else np.asarray(heights, dtype=float)
    return EmpiricalGW(vals)


def _mode_hat(emp):
    """Mode of the standardised height distribution (histogram with Gaussian smoothing), A5."""
    x = emp.x
    edges = np.linspace(x[0], x[-1], 201)
    hist, _ = np.histogram(x, edges)
    kern = np.exp(-0.5 * (np.arange(-10, 11) / 4.0) ** 2)
    smooth = np.convolve(hist, kern / kern.sum(), mode="same")
    i = int(np.argmax(smooth))
    return 0.5 * (edges[i] + edges[i + 1])


def _run_kernel(velocity, pressure, D1, D2, xi_perp, xi_par, lambda2, s, sigma_hd, zmax_hat, b, tau0, vc, R, n,
                ln_aT, ln_abs, ln_loss, *, gw, x0, step, options, frequency_range, closure):
    lead = np.broadcast_shapes(*(np.shape(a) for a in (velocity, pressure, D1, D2, xi_perp, xi_par, lambda2, s,
                                                          sigma_hd, zmax_hat, b, tau0, vc, R, n, ln_aT)),
                               ln_abs.shape[:-1])
    flat = [np.broadcast_to(np.asarray(a, dtype=float), lead).ravel() for a in
            (velocity, pressure, D1, D2, xi_perp, xi_par, lambda2, s, sigma_hd, zmax_hat, b, tau0, vc, R, n, ln_aT)]
    tlead = ln_abs.shape[:-1]
    K = ln_abs.shape[-1]
    rows = np.broadcast_to(np.arange(int(np.prod(tlead, dtype=np.int64))).reshape(tlead), lead).ravel()
    mod = _k.Modulus(np.ascontiguousarray(ln_abs).reshape(-1, K), np.ascontiguousarray(ln_loss).reshape(-1, K),
                     rows, x0, step, flat[-1])
    res = _k.friction_kernel(*flat[:-1], flat[-1], mod, gw,
                             s_exponents=options["s_exponents"], penetration=options["penetration"],
                             lambda_floor=options["lambda_floor"], resolution=options["resolution"],
                             scan_per_decade=options["scan_per_decade"],
                             hysteresis_per_decade=options["hysteresis_per_decade"],
                             frequency_range=frequency_range, engine=options["engine"],
                             closure=None if closure == "chapter" else closure)
    return tuple(res[name].reshape(lead) for name in _k.OUTPUTS)


def _material_parameter(value, material, name, source="tsweep"):
    """A material parameter from the argument, a materials table (Dataset) or the material itself."""
    if isinstance(value, xr.Dataset):
        key = f"{name}_{source}" if f"{name}_{source}" in value else name
        if key not in value:
            raise SchemaError(f"{name}: the table given has no {key!r} (e.g. fricxr.datasets.load('busse2010_materials')).")
        return value[key].astype(float), f"table {key}"
    if value is not None:
        return _as_da(value, name), "argument"
    if name in material:
        return material[name].astype(float), f"material {name}"
    return None, None


def simulate(material, surface, velocity, pressure, b=1.0, tau0=None, vc=None, modulus_ratio=None, n=None,
             temperature=None, *, heights=None, shifts=None, wlf=WLF_CHAPTER, closure="chapter",
             s_exponents=(1.5, 1.5), penetration="nominal", z_max="mode", lambda_floor=1e-9,
             resolution=1e-6, scan_per_decade=20, hysteresis_per_decade=64, table_per_decade=128,
             engine="numba", modulus_ratio_source="tsweep") -> xr.Dataset:
    """Simulate DIK rubber friction (MODEL.md §4-7) over all broadcast dimensions.

    Parameters
    ----------
    material : xarray.Dataset
        Prony Dataset (CONTRACT.md; e.g. :func:`fricxr.dma.synthetic.synthetic_compound`) or a
        tabulated master curve (converted with ``fricxr.dma.fit_prony``).  Shear moduli are
        converted with E = 3G (A26).  Extra dims (``filler``) broadcast.  Variables
        ``modulus_ratio``, ``m``/``n`` in it serve as defaults for Eq. (16).
    surface : xarray.Dataset
        Descriptors D1, D2 [1], xi_perp, xi_par, lambda2 [m], s [1], optional sigma_hd, z_max [m]
        (scalars or over ``substrate``).  sigma_hd defaults to xi_perp/sqrt(2) (A3).
    velocity : array_like or DataArray
        Sliding velocity [m/s] (> 0); a plain 1-D array becomes the ``velocity`` dim.
    pressure : float or DataArray
        Nominal pressure sigma_0 [Pa] (> 0).
    b : float or DataArray
        Excitation-depth factor, Eq. (10) [1].
    tau0, vc : float or DataArray, optional
        Adhesion parameters of Eq. (16) [Pa], [m/s]; without them mu_adh = 0 (wet friction).
    modulus_ratio, n : float, DataArray or materials Dataset, optional
        E_inf/E_0 and the adhesion exponent (default: from ``material``; n from Eq. 17 of m).
        A materials table such as ``fricxr.datasets.load("busse2010_materials")`` as
        ``modulus_ratio`` gives ``modulus_ratio_<modulus_ratio_source>`` (A12) and its printed n (A13).
    temperature : float or DataArray, optional
        Test temperature [degC]; other than the material's reference it shifts the frequencies
        by a_T (``shifts`` table, else WLF with ``wlf`` = (C1, C2) Ferry constants).
    heights : array_like, DataArray or profile Dataset, optional
        Measured heights: the empirical Greenwood-Williamson functions (MODEL.md §2.9) replace
        the Gaussian ones and sigma_hd becomes their std (unless ``surface`` gives it).
    closure : 'chapter' or callable
        Closure for the gap distance (A10/A28).  'chapter': the implied load balance of §4.5
        (Eq. 13 then holds to machine precision).  A callable
        ``closure(pressure, modulus, surface) -> d [m]`` (numpy, broadcasting; ``modulus`` =
        |E*(2 pi v/xi_par)| [Pa], ``surface`` a dict of D1, D2, xi_perp, xi_par, lambda2, s,
        sigma_hd arrays) supplies another load-gap relation, e.g. an exact-elastic mean
        separation (MODEL.md §15); steps 5-8 of §4.6 are unchanged and ``eq13_residual``
        reports how far Eq. (13) is then violated.  The built-in 'elastic' closure of A28 is
        not implemented.
    s_exponents : (float, float)
        Exponents a, b of s in the denominators of Eqs. (11) and (14) (A10; (1.5, 1.5) as printed,
        (-1.5, 1.5) is the GW alternative with s^{3/2} in the numerator of Eq. 11).
    penetration : {'nominal', 'conditional', 'summit'}
        Mean penetration depth (A9): sigma_HD F_1(t), sigma_HD F_1/F_0, sigma_SHD F_1^(s)(t_s).
    z_max : 'mode' or float
        Fixed point of Eq. (7) (A5): the mode of the height distribution, or z_max/sigma_HD.
    lambda_floor, resolution : float
        Numerical floor of lambda_min and the profile resolution lambda_c [m] (flags).
    scan_per_decade, hysteresis_per_decade, table_per_decade : int
        Numerics: Eq. (11) scan, Simpson nodes of Eq. (9), modulus table.
    engine : {'numba', 'numpy'}
        Compiled per-point loops (default) or pure numpy arrays for Eq. (11) and Eq. (9).
    modulus_ratio_source : {'tsweep', 'fsweep'}
        Which E_inf/E_0 of a materials table to use (A12; the chapter does not say, T-sweep default).

    Returns
    -------
    xarray.Dataset
        lambda_min, gap_distance, penetration_depth [m], t, t_s, contact_area_ratio [1],
        shear_strength [Pa], mu_hys, mu_adh, mu [1], eq13_residual [1], ``flags`` (bit mask,
        CF flag_masks/flag_meanings) and one boolean ``flag_<name>`` per flag; options in attrs.
    """
    options = dict(DEFAULT_OPTIONS, closure=closure if isinstance(closure, str) else "user",
                   s_exponents=tuple(float(x) for x in s_exponents),
                   penetration=penetration, z_max=z_max, lambda_floor=float(lambda_floor),
                   resolution=float(resolution), scan_per_decade=int(scan_per_decade),
                   hysteresis_per_decade=int(hysteresis_per_decade), table_per_decade=int(table_per_decade),
                   engine=engine, modulus_ratio_source=modulus_ratio_source)
    if engine not in ("numba", "numpy"):
        raise ModelError(f"engine={engine!r}: use 'numba' or 'numpy'.")
    if not (closure == "chapter" or callable(closure)):
        raise ModelError(f"closure={closure!r}: use 'chapter' (the implied load balance, MODEL.md §4.5) or a callable "
                         "closure(pressure, modulus, surface) -> gap distance [m]; a built-in 'elastic' closure (A28) "
                         "is not implemented.")
    if penetration not in ("nominal", "conditional", "summit"):
        raise ModelError(f"penetration={penetration!r}: use 'nominal' (default, A9), 'conditional' or 'summit'.")
    if not lambda_floor > 0:
        raise ModelError(f"lambda_floor={lambda_floor}: the numerical floor of lambda_min must be positive [m].")
    prony = as_prony(material)
    surf = _surface_inputs(surface)
    v = _as_da(velocity, "velocity", dim="velocity")
    _check(~(np.asarray(v.values, dtype=float) > 0) | ~np.isfinite(np.asarray(v.values, dtype=float)),
           "velocity: sliding velocities must be positive and finite [m/s]; zero or negative values have no "
           "excitation frequency (omega = 2 pi v/lambda).")
    p = _as_da(pressure, "pressure")
    _check(~(np.asarray(p.values, dtype=float) > 0), "pressure: the nominal pressure must be positive [Pa].")
    b_da = _as_da(b, "b")
    _check(_finite_values(b_da) < 0, "b: the excitation-depth factor must be >= 0 (Eq. 10).")
    if modulus_ratio_source not in ("tsweep", "fsweep"):
        raise ModelError(f"modulus_ratio_source={modulus_ratio_source!r}: use 'tsweep' (A12 default) or 'fsweep'.")
    R, r_src = _material_parameter(modulus_ratio, prony, "modulus_ratio", modulus_ratio_source)
    if n is None and isinstance(modulus_ratio, xr.Dataset) and "n" in modulus_ratio:
        n = modulus_ratio["n"]  # the printed n of Table 3 (A13)
    n_da, n_src = _material_parameter(n, prony, "n")
    if n_da is None and "m" in prony:
        n_da, n_src = (1.0 - prony["m"]) / (2.0 - prony["m"]), "Eq. (17) from material m"
    adhesion = tau0 is not None
    if adhesion:
        if vc is None or R is None or n_da is None:
            raise ModelError("simulate: adhesion (tau0 given) also needs vc, modulus_ratio and n "
                             "(or a material carrying modulus_ratio and m).")
        tau0_da, vc_da = _as_da(tau0, "tau0"), _as_da(vc, "vc")
        _check(_finite_values(tau0_da) < 0, "tau0: the interfacial shear strength must be >= 0 [Pa].")
        _check(_finite_values(vc_da) <= 0, "vc: the critical velocity must be positive [m/s].")
    else:
        tau0_da, vc_da = xr.DataArray(0.0), xr.DataArray(1.0)
        R = xr.DataArray(0.0) if R is None else R
        n_da = xr.DataArray(0.0) if n_da is None else n_da
    reference = float(prony.attrs.get("reference_temperature", np.nan))
    if temperature is not None and not np.isfinite(reference):
        raise ModelError("material: attrs['reference_temperature'] is missing; it is needed to shift to temperature.")
    ln_aT, t_info = _log_aT(temperature, reference, wlf, shifts)
    gw_obj = _heights_gw(heights)
    sigma_hd = surf["sigma_hd"]
    if z_max == "mode":
        zmax_hat = surf["z_max"] / sigma_hd if surf["z_max"] is not None else xr.DataArray(0.0)
    else:
        zmax_hat = xr.DataArray(float(z_max))
    if gw_obj is not None:
        # measured heights: their std is sigma_HD (A3) and their mode z_max (A5) unless the surface gives them
        h_da = heights["height"] if isinstance(heights, xr.Dataset) else heights
        if isinstance(gw_obj, dict):
            subs = list(gw_obj)
            std = [float(np.nanstd(h_da.sel(substrate=k).values)) for k in subs]
            mode = [_mode_hat(gw_obj[k]) for k in subs]
            coord = {"substrate": h_da["substrate"].values}
            std_da = xr.DataArray(std, dims="substrate", coords=coord)
            mode_da = xr.DataArray(mode, dims="substrate", coords=coord)
        else:
            std_da = xr.DataArray(float(np.nanstd(np.asarray(getattr(h_da, "values", h_da), dtype=float))))
            mode_da = xr.DataArray(_mode_hat(gw_obj))
        if "sigma_hd" not in surface:
            sigma_hd = std_da
        if z_max == "mode" and surf["z_max"] is None:
            zmax_hat = mode_da
    # modulus table over the frequency range actually needed
    wmin = 2 * np.pi * _finite_values(v).min() * float(np.exp(_finite_values(ln_aT).min())) / _finite_values(surf["xi_par"]).max()
    wmax = 2 * np.pi * _finite_values(v).max() * float(np.exp(_finite_values(ln_aT).max())) / lambda_floor
    rng = (np.floor(np.log10(wmin)) - 1.0, np.ceil(np.log10(wmax)) + 1.0)
    table = modulus_table(prony, log10_range=rng, per_decade=options["table_per_decade"])
    fr = (table.attrs["frequency_min"], table.attrs["frequency_max"])
    args = [v, p, surf["D1"], surf["D2"], surf["xi_perp"], surf["xi_par"], surf["lambda2"], surf["s"], sigma_hd,
            zmax_hat, b_da, tau0_da, vc_da, R, n_da, ln_aT, table["ln_abs_modulus"], table["ln_loss_modulus"]]
    core = [[]] * 16 + [["omega_node"], ["omega_node"]]

    def run(gw, subset=None):
        a = args if subset is None else [x.sel(substrate=subset) if "substrate" in x.dims else x for x in args]
        return xr.apply_ufunc(
            _run_kernel, *a, input_core_dims=core, output_core_dims=[[]] * len(_k.OUTPUTS),
            kwargs=dict(gw=gw, x0=table.attrs["ln_omega0"], step=table.attrs["ln_omega_step"], options=options,
                        frequency_range=fr, closure=closure),
            dask="parallelized", output_dtypes=[float] * (len(_k.OUTPUTS) - 1) + [np.int32], vectorize=False)

    if isinstance(gw_obj, dict):
        parts = [run(_k.EmpiricalAdapter(g), sub) for sub, g in gw_obj.items()]
        outs = [xr.concat([pt[i] for pt in parts], dim="substrate") for i in range(len(_k.OUTPUTS))]
    elif gw_obj is not None:
        outs = run(_k.EmpiricalAdapter(gw_obj))
    else:
        outs = run(_k.GaussianGW())
    ds = xr.Dataset({name: out for name, out in zip(_k.OUTPUTS, outs)})
    for name in _k.OUTPUTS:
        if name in schema.VARIABLES:
            ds[name] = schema.set_attrs(ds[name], name)
        else:
            ds[name].attrs = {"units": _UNITS[name]}
    ds["eq13_residual"].attrs["long_name"] = "relative residual of Eq. (13) against Eq. (14)"
    ds["flags"].attrs.update(long_name="DIK model flags", flag_masks=list(_k.FLAG_BITS.values()),
                             flag_meanings=" ".join(_k.FLAG_BITS))
    for name, bit in _k.FLAG_BITS.items():
        ds[f"flag_{name}"] = (ds["flags"] & bit) > 0
        ds[f"flag_{name}"].attrs = {"units": "1", "long_name": name.replace("_", " ")}
    if not adhesion:
        ds["mu_adh"].attrs["note"] = "no adhesion parameters given (wet friction: mu = mu_hys)"
    ds = schema.annotate(ds.transpose(*[d for d in ("filler", "substrate", "pressure", "velocity") if d in ds.dims],
                                      ...))
    attrs = {
        "model": "DIK/Klueppel rubber friction (Busse, Le Gal, Klueppel 2010), MODEL.md sections 4-7",
        "closure": closure if isinstance(closure, str) else f"user: {getattr(closure, '__name__', repr(closure))}",
        "s_exponent_eq11": options["s_exponents"][0], "s_exponent_eq14": options["s_exponents"][1],
        "penetration_depth_definition": penetration, "z_max": str(z_max),
        "height_distribution": "empirical" if gw_obj is not None else "gaussian",
        "modulus_conversion": "E = 3G (A26)" if prony.attrs["deformation"] == "shear" else "tensile (E) as given",
        "reference_temperature": reference, "lambda_floor": options["lambda_floor"],
        "modulus_ratio_source": str(r_src) if adhesion else "none (no adhesion)",
        "adhesion_exponent_source": str(n_src) if adhesion else "none (no adhesion)",
        "resolution": options["resolution"],
        **({"pressure": float(p.values)} if p.ndim == 0 else {}),
        "gap_distance_note": "d is the model's gap from the implied load balance (MODEL.md 4.5, 15), not an exact elastic mean separation",
    }
    ds.attrs.update(attrs)
    ds = schema.add_provenance(ds, "simulate", parameters={k: (list(v) if isinstance(v, tuple) else v)
                                                           for k, v in options.items()} | t_info)
    _warn_flags(ds)
    return ds


def _warn_flags(ds):
    try:
        flags = np.asarray(ds["flags"].values)
    except Exception:  # pragma: no cover - dask without compute
        return
    if np.any(flags & _k.FLAG_BITS["master_curve_extrapolated"]):
        warnings.warn("simulate: the master curve is evaluated outside the frequency range of its data "
                      "(flag_master_curve_extrapolated); results there rest on the Prony extrapolation.",
                      ExtrapolationWarning, stacklevel=3)
