"""The labelled fit: measured friction Dataset in, fitted parameters beside the data out (THEORY.md §8)."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from ... import schema
from ...errors import DataQualityWarning, FitError, FitWarning, ModelError
from .bands import PARAMETERS, confidence_band
from ..options import resolve_options
from .cases import METHODS, Case, fit_case
from .settings import CaseOptions
from .dry import VC_BOUNDS
from ...ranges import MU_BOUND, PLAUSIBLE_RANGES
from .flags import FATAL_FLAGS, FIT_FLAGS, FLAG_CONTACT_AREA_ABOVE_ONE, FLAG_MU_ABOVE_BOUND, \
    FLAG_PARAMETER_IMPLAUSIBLE
from .inputs import SHARED_DIMS, align_basis, as_fit_parameter, as_measured, check_weights, \
    pressure_of, resolve_dma, shared_material_dims, simulate_basis, source_detail
from .options import FitOptions
from .profile import b_grid

#: keywords of fit before issue 25 -> what replaces them (named in the error for the old keyword)
_RENAMED = {"simulate_kwargs": "shifts= (and the test temperature as the measurement's temperature coordinate)"}
#: the fitted parameters (units and long names from ``schema.VARIABLES``)
_FITTED = ("b", "tau0", "log10_vc", "vc")
#: variables that carry a long name but no unit (labels, masks, strings)
_UNITLESS = ("fit_success", "fit_message", "fit_mask")


def fit(measured, material=None, surface=None, pressure=None, *, b=None, weights=None, basis=None, shifts=None,
        options=None, **overrides):
    """Fit b, tau0 and v_c of the DIK model to measured friction (THEORY.md §8, parameter identification).

    b comes from wet friction (closed form + lmfit); tau0 and v_c from dry
    friction with b fixed (tau0 profiled over log10 v_c, lmfit).  Dry data
    alone give all three by profiling b (tau0 and v_c solved inside); the
    profile of b is returned and a flat one is flagged.

    Parameters
    ----------
    measured : xarray.Dataset or DataArray
        ``mu`` over ``velocity`` [m/s] with a ``condition`` coordinate
        ('wet', 'dry' or both; or give ``condition=``) and any case dims
        (``filler``, ``substrate``, ``temperature``, ...; schema kind
        ``"friction"``; units attrs such as mm/s are converted).  A
        ``pressure`` dim holds series at several pressures fitted together.
        NaN marks missing points.
    material : xarray.Dataset, optional
        Master curve or Prony representation passed to
        :func:`fricxr.friction.simulate`; may carry ``modulus_ratio``, ``n``
        or ``m`` variables (with ``attrs['source']``).
    surface : xarray.Dataset, optional
        Surface descriptors (dims such as ``substrate``).
    pressure : float or xarray.DataArray, optional
        Nominal pressure sigma0 [Pa] (``units`` attrs converted); over
        ``condition`` for wet and dry at different pressures.  Default: the
        measurement's ``pressure`` coordinate.
    b : float or xarray.DataArray, optional
        Fixed excitation-depth factor (then only tau0, v_c are fitted).
    weights : xarray.DataArray, optional
        Finite weights >= 0 multiplying each residual, broadcast against
        ``measured.mu`` (for example 1/sigma); 0 drops a point.
    basis : xarray.Dataset, optional
        Precomputed ``mu_hys`` (with b = 1) and ``contact_area_ratio`` on the
        measured velocities (see :func:`simulate_basis`); skips the simulation.
    shifts : xarray.Dataset, optional
        Shift table of the simulations behind the basis (with the measured ``temperature`` coordinate;
        a measurement without one gets it with ``measured.assign_coords(temperature=...)``).
    options : FitOptions, SimulateOptions or dict, optional
        How to fit (:class:`~fricxr.friction.fitting.FitOptions`; a
        :class:`~fricxr.friction.dik.options.SimulateOptions` sets its ``model``,
        the options of the simulation behind the basis).
    **overrides
        Any field of :class:`~fricxr.friction.fitting.FitOptions` (``residual``,
        ``velocity_range``, ``joint``, ``vc_bounds``, ``b_range``, ``condition``,
        ``grid_per_decade``, ``min_signal``, ``propagate_b``, ``band``, ``errors``;
        documented there) or of :class:`~fricxr.friction.dik.options.SimulateOptions`
        (``penetration``, ``closure``, ``engine`` ...) as a keyword; an unknown keyword
        is a ModelError listing the fields.
    modulus_ratio, n : float or xarray.DataArray, optional (fields of SimulateOptions)
        E_inf/E0 and the adhesion exponent (not fitted, THEORY.md §8.4).
        Default: the material's variables, then for n Eq. 17 of the
        material's m, then the ``busse2010_materials`` table (by filler).
        The source is recorded in ``attrs['modulus_ratio_source']`` and
        ``attrs['n_source']``.

    Returns
    -------
    xarray.Dataset
        Over the case dims: ``b``, ``tau0`` [Pa], ``vc`` [m/s],
        ``log10_vc``, each with ``_stderr``; ``tau0_vc_correlation`` and
        ``correlation`` over (parameter, parameter_2); over (``condition``,
        case dims): ``chisqr``, ``redchi``, ``rmse``, ``ndata``,
        ``velocity_min``, ``velocity_max``, ``fit_flag`` (CF flag table),
        ``fit_message``, ``lmfit_params``; over (``condition``, case dims,
        [``pressure``,] ``velocity``): the measured ``mu`` beside
        ``mu_simulated``, ``mu_hys``, ``mu_adh``, ``residual`` (measured
        minus simulated), ``fit_mask`` and ``contact_area_ratio``.  Dry-only
        fits add ``b_profile_chisqr`` over ``b_grid`` and the profile
        interval ``b_profile_lower``/``b_profile_upper``.

    Notes
    -----
    ``fit_flag`` bits (CF ``flag_masks``/``flag_meanings``; each with a
    FitWarning): too_few_points, no_adhesion_signal, at_bound,
    no_data (values NaN), not_converged, poorly_determined, no_stderr,
    b_not_identifiable (flat or open profile of b), b_below_one (b < 1 has no
    meaning in the DIK model), not_moved (optimiser stuck at its start),
    nonpositive_data (mu <= 0 left out of log residuals), parameter_implausible
    (a best value outside ``fricxr.ranges.PLAUSIBLE_RANGES``), mu_above_bound
    (simulated mu above ``fricxr.ranges.MU_BOUND`` at fitted points),
    contact_area_above_one (A_c/A0 > 1 in the basis).  The method is
    THEORY.md §8 (parameter identification); ``attrs['b_method']`` says how b
    was found ('sequential', 'joint', 'dry profile', 'fixed', 'wet').

    Examples
    --------
    Dry friction alone, on a stand-in basis (mu_hys with b = 1 and A_c/A0):

    >>> import numpy as np, xarray as xr
    >>> from fricxr import constructors
    >>> from fricxr.friction.fitting import fit, friction_model
    >>> v = np.logspace(-6, 0, 25)
    >>> mu1, ac = 0.1 * (v / 1e-3) ** 0.15, 2e-3 * (v / 1e-3) ** -0.1
    >>> mu = friction_model(v, mu1, ac, 7.0, 15e3, 2e-3, 400.0, 0.3, 12.3e3)[0]
    >>> meas = constructors.friction_dataset(v, mu[None], dims=("condition", "velocity"), coords={"condition": ["dry"]})
    >>> basis = xr.Dataset({"mu_hys": ("velocity", mu1), "contact_area_ratio": ("velocity", ac)},
    ...                    coords={"velocity": v})
    >>> out = fit(meas, pressure=12.3e3, basis=basis, modulus_ratio=400.0, n=0.3)
    >>> print(f"b = {float(out.b):.2f}, tau0 = {float(out.tau0):.0f} Pa, vc = {float(out.vc):.1e} m/s")
    b = 7.00, tau0 = 15000 Pa, vc = 2.0e-03 m/s
    >>> out.attrs["b_method"]
    'dry profile'
    """
    # options and inputs are validated explicitly at the door (FricxrErrors naming the argument); anything
    # else that escapes is a bug of fricxr and passes through unchanged
    opts = resolve_options(FitOptions, options, overrides, what="fit", renamed=_RENAMED)
    return _fit(measured, material, surface, pressure, b=b, weights=weights, basis=basis, shifts=shifts, opts=opts)


def _fit(measured, material, surface, pressure, *, b, weights, basis, shifts, opts):
    ds = _with_condition(as_measured(_label_condition(measured, opts.condition)), opts.condition)
    pressure_da = pressure_of(pressure, ds)
    vc_bounds = _vc_bounds(opts.vc_bounds, ds)
    conds = [str(c) for c in ds["condition"].values]
    b_da = as_fit_parameter("b", b)
    method = _method(conds, b_da is not None, opts.joint)
    basis, basis_attrs, shared_dims = _basis(basis, material, surface, ds, pressure_da, opts.model, shifts)
    dma = _dma_constants(conds, material, ds, opts.model.modulus_ratio, opts.model.n)
    case_opts = CaseOptions(method=method, residual=opts.residual, velocity_range=opts.velocity_range,
                            vc_bounds=vc_bounds, b_range=opts.b_range, grid_per_decade=int(opts.grid_per_decade),
                            min_signal=float(opts.min_signal), propagate_b=opts.propagate_b)
    inputs = _inputs(ds, basis, pressure_da, check_weights(weights, ds["mu"]), dma, b_da)
    out, issues = _fit_all(inputs, ds, case_opts, conds)
    out = _annotate(out, ds, inputs, case_opts, dma, basis_attrs, opts.joint)
    out = _with_excitation_depth(out, basis, basis_attrs)
    out, found = _output_bounds(out)
    issues += found
    if shared_dims:
        out.attrs["basis_shared_over"] = " ".join(shared_dims)
    out = schema.add_provenance(out, "friction.fit", parameters={**opts.record(), "vc_bounds": vc_bounds,
                                                                 "shifts": "given" if shifts is not None else None})
    if opts.band is not None:
        out = confidence_band(out, level=opts.band)
    _report(issues, opts.errors)
    return out


def _with_excitation_depth(out, basis, basis_attrs):
    """The fitted b's excitation depth b⟨z_p⟩ [m] over the measured velocities (THEORY.md §5), and the closure
    b was fitted under (``b.attrs['fitted_closure']``, which :func:`simulate` checks)."""
    closure = basis_attrs.get("closure")
    if closure is not None:
        out["b"].attrs["fitted_closure"] = str(closure)
    if "penetration_depth" not in basis:
        return out
    depth = (out["b"] * basis["penetration_depth"]).rename("excitation_depth")
    out["excitation_depth"] = schema.set_attrs(depth.drop_attrs() if hasattr(depth, "drop_attrs") else depth,
                                               "excitation_depth", note="b (fitted or fixed) times the basis' "
                                               "penetration depth")
    return out


def _basis(basis, material, surface, ds, pressure_da, model, shifts):
    """The simulation basis on the measured coordinates, its attrs, and the compound dims it is shared over."""
    if basis is not None and not isinstance(basis, xr.Dataset):
        raise FitError(f"fit: basis must be a Dataset with mu_hys and contact_area_ratio over velocity "
                       f"(see simulate_basis), got {type(basis).__name__}.")
    if basis is None:
        if material is None or surface is None:
            raise FitError("fit: give material and surface (to simulate mu_hys and A_c/A0) or a precomputed basis.")
        kw = {} if shifts is None else {"shifts": shifts}
        if "temperature" in ds.coords:  # the measured test temperature(s)
            kw["temperature"] = ds["temperature"]
        basis = simulate_basis(material, surface, ds["velocity"], pressure_da, options=model, **kw)
    attrs = dict(basis.attrs)
    basis = align_basis(basis, ds)
    shared = shared_material_dims(basis, ds)
    for dim in shared:
        warnings.warn(f"fit: the measurement has {ds.sizes[dim]} {dim} values but the material/surface (simulation "
                      f"basis) has no {dim} dim: every {dim} is fitted with the same mu_hys and A_c/A0; give one "
                      f"material or surface per {dim} if they differ.", DataQualityWarning, stacklevel=4)
    return basis, attrs, shared


def _dma_constants(conds, material, ds, modulus_ratio, n):
    """E_inf/E0 and n (checked) with their sources; NaN and 'unused' without dry data."""
    dma = {}
    for name, value in (("modulus_ratio", modulus_ratio), ("n", n)):
        if "dry" not in conds:
            dma[name], dma[f"{name}_source"] = xr.DataArray(np.nan), "unused"
            continue
        dma[name], dma[f"{name}_source"] = resolve_dma(name, value, material, ds)
        try:
            as_fit_parameter(name, dma[name])  # physical range, finite
        except ModelError as exc:
            raise ModelError(f"{exc} (source: {dma[name + '_source']}); pass {name}=... to fit with another "
                             "value.") from None
    return dma


def _outside(name, da):
    low, high = PLAUSIBLE_RANGES[name]
    return np.isfinite(da) & ((da < low) | (da > high))


def _output_bounds(out):
    """Flag (and describe for a FitWarning) implausible best values, mu beyond the bound and A_c/A0 > 1.

    The same bounds as :func:`fricxr.friction.simulate` and :func:`fricxr.friction.persson`:
    :data:`fricxr.ranges.PLAUSIBLE_RANGES` for b (every condition), tau0 and v_c (dry),
    :data:`fricxr.ranges.MU_BOUND` for the simulated mu of each condition at the fitted points.
    """
    flag = out["fit_flag"]
    conds = [str(c) for c in out["condition"].values]
    dry = xr.DataArray([c == "dry" for c in conds], dims="condition", coords={"condition": out["condition"]})
    used = out["fit_mask"] > 0 if "fit_mask" in out else True
    over = [d for d in out["mu_simulated"].dims if d not in flag.dims]
    mu = out["mu_simulated"].where(used)
    checks = {
        FLAG_PARAMETER_IMPLAUSIBLE: (_outside("b", out["b"]) | (dry & (_outside("tau0", out["tau0"])
                                                                     | _outside("vc", out["vc"]))),
                                     "a best value lies outside its plausible range (b in [{:g}, {:g}], tau0 in "
                                     "[{:g}, {:g}] Pa, vc in [{:g}, {:g}] m/s; fricxr.ranges.PLAUSIBLE_RANGES): check "
                                     "the units of mu (a percent column?) and of the basis".format(
                                         *PLAUSIBLE_RANGES["b"], *PLAUSIBLE_RANGES["tau0"], *PLAUSIBLE_RANGES["vc"])),
        FLAG_MU_ABOVE_BOUND: (((mu > MU_BOUND) | (used & ~np.isfinite(out["mu_simulated"]))).any(over),
                              f"the simulated mu exceeds {MU_BOUND:g} (or is not finite) at fitted points: beyond a "
                              "physical friction coefficient; check the units of mu"),
    }
    if "contact_area_ratio" in out:
        ac = out["contact_area_ratio"]
        checks[FLAG_CONTACT_AREA_ABOVE_ONE] = ((ac > 1).any([d for d in ac.dims if d not in flag.dims]),
                                               "A_c/A0 > 1 in the simulation basis: full contact, outside the DIK "
                                               "model; lower the pressure or check the descriptors")
    total = np.asarray(flag.values).copy()
    messages = np.asarray(out["fit_message"].values).astype(object).copy()
    issues = []
    for bit, (bad, text) in checks.items():
        mask = np.asarray(xr.broadcast(bad, flag)[0].transpose(*flag.dims).values, dtype=bool)
        total[mask] |= bit
        for index in zip(*np.nonzero(mask)):
            where = ", ".join(f"{d}={out[d].values[i]!s}" for d, i in zip(flag.dims, index) if d in out.coords)
            if bit == FLAG_PARAMETER_IMPLAUSIBLE:
                values = {k: float(xr.broadcast(out[k], flag)[0].transpose(*flag.dims).values[index])
                          for k in ("b", "tau0", "vc")}
                text = ", ".join(f"{k} = {x:.4g}" for k, x in values.items() if np.isfinite(x)) + ": " + checks[bit][1]
            messages[index] = f"{messages[index]}; {text}".lstrip("; ")
            issues.append((bit, f"fit ({where}): {text} (fit_flag {FIT_FLAGS.names_of(bit)[0]})."))
    out = out.copy()
    out["fit_flag"] = flag.copy(data=total.astype(flag.dtype))
    out["fit_message"] = out["fit_message"].copy(data=messages.astype(str))
    return out, issues


def _report(issues, errors):
    """FitError for the first undeterminable case (errors='raise'), else one FitWarning per flagged case."""
    if errors == "raise":
        for fl, msg in issues:
            if fl & FATAL_FLAGS:
                raise FitError(msg)
    for _, msg in issues:
        warnings.warn(msg, FitWarning, stacklevel=4)


def _conditions(condition):
    """``condition=`` as a list of condition names (FitError unless a string or a sequence of strings)."""
    conds = [condition] if isinstance(condition, str) else condition
    if not isinstance(conds, (list, tuple)) or not all(isinstance(c, str) for c in conds):
        raise FitError(f"fit: condition={condition!r}: give 'wet', 'dry' or a list of them.")
    return list(conds)


def _label_condition(measured, condition):
    """Attach ``condition`` to a measurement that has no condition coordinate."""
    if condition is not None:
        _conditions(condition)
    if condition is None or not isinstance(measured, (xr.Dataset, xr.DataArray)) or "condition" in measured.coords:
        return measured
    conds = [condition] if isinstance(condition, str) else list(condition)
    if len(conds) != 1:
        raise FitError(f"fit: condition={condition!r} for a measurement without a condition coordinate: give one "
                       "condition, 'wet' or 'dry'.")
    return measured.expand_dims(condition=conds)


def _with_condition(ds, condition):
    if condition is None:
        return ds
    conds = [condition] if isinstance(condition, str) else list(condition)
    have = [str(c) for c in ds["condition"].values]
    missing = [c for c in conds if c not in have]
    if missing:
        raise FitError(f"fit: condition={condition!r}: the measurement has conditions {have}, not {missing}.")
    return ds.sel(condition=conds)


def _vc_bounds(vc_bounds, ds):
    if vc_bounds is None:
        vmin = float(np.nanmin(ds["velocity"].values))
        return (min(VC_BOUNDS[0], 1e-4 * vmin), VC_BOUNDS[1])
    return vc_bounds                       # checked and converted to m/s by FitOptions


def _method(conds, b_given, joint):
    if b_given:
        return "fixed"
    if "wet" in conds and "dry" in conds:
        return "joint" if joint else "sequential"
    if "dry" in conds:
        return "dry profile"
    if joint:
        raise FitError("fit: joint=True needs dry data (b, tau0, v_c are fitted to the dry curve, with or without wet).")
    return "wet"


def _inputs(ds, basis, pressure_da, weights, dma, b_da):
    """All inputs broadcast to (case dims..., condition, shared dims..., velocity) in one Dataset."""
    p = pressure_da.drop_vars("pressure", errors="ignore") if "pressure" not in pressure_da.dims else pressure_da
    parts = {"mu": ds["mu"], "weights": weights, "mu1": basis["mu_hys"], "ac": basis["contact_area_ratio"],
             "p": p, "modulus_ratio": dma["modulus_ratio"], "n": dma["n"]}
    if b_da is not None:
        parts["b"] = b_da
    bc = xr.broadcast(*parts.values())
    return xr.Dataset(dict(zip(parts, bc)))


def _fit_all(inputs, ds, opts, conds):
    """Fit every case; the per-case results are stacked along ``case`` and unstacked to the case dims."""
    shared = [d for d in SHARED_DIMS if d in inputs.dims]
    cdims = [d for d in inputs["mu"].dims if d not in ("condition", "velocity", *shared)]
    order = ["condition", *shared, "velocity"]
    stacked = inputs.stack(case=cdims) if cdims else inputs.expand_dims(case=[0])
    arr = {k: np.asarray(stacked[k].transpose("case", *order).values, dtype=float) for k in ("mu", "weights", "mu1", "ac", "p")}
    nser = int(np.prod([inputs.sizes[d] for d in shared])) if shared else 1
    arr = {k: a.reshape(a.shape[:2] + (nser, a.shape[-1])) for k, a in arr.items()}
    scal = {k: np.asarray(stacked[k].isel({d: 0 for d in order}).transpose("case").values, dtype=float)
            for k in ("modulus_ratio", "n", "b") if k in stacked}
    index = stacked.indexes["case"] if cdims else None
    v = ds["velocity"].values
    parts, issues = [], []
    for i in range(stacked.sizes["case"]):
        label = _label(cdims, index, i)
        case = Case(label=label, conditions=conds, velocity=v, mu=arr["mu"][i], weights=arr["weights"][i],
                    mu1=arr["mu1"][i], ac=arr["ac"][i], pressure=arr["p"][i], modulus_ratio=float(scal["modulus_ratio"][i]),
                    n=float(scal["n"][i]), b=float(scal["b"][i]) if "b" in scal else None)
        part, found = fit_case(case, opts)
        parts.append(part)
        issues += found
    out = stack_cases(parts)
    if shared:
        out = _unseries(out, shared, inputs)
    else:
        out = out.isel(series=0, drop=True)
    if cdims:
        out = out.assign_coords(xr.Coordinates.from_pandas_multiindex(index, "case")).unstack("case")
    else:
        out = out.isel(case=0, drop=True)
    return out, issues


def stack_cases(parts):
    """One Dataset of the per-case results (``{name: (dims, values)}`` of one layout) along a new ``case`` dim."""
    return xr.Dataset({k: (("case",) + dims, np.stack([p[k][1] for p in parts])) for k, (dims, _) in parts[0].items()})


def _unseries(out, shared, inputs):
    """Turn the flat ``series`` dim back into the shared dims (pressure)."""
    d = shared[0]
    return out.rename(series=d).assign_coords({d: inputs[d].values})


def _label(cdims, index, i):
    if not cdims:
        return "single case"
    key = index[i] if len(cdims) > 1 else (index[i],)
    return ", ".join(f"{d}={k!s}" for d, k in zip(cdims, key))


def _annotate(out, ds, inputs, opts, dma, basis_attrs, joint):
    """Coordinates, units, flag table, the measurement and attrs of a fit result."""
    shared = [d for d in SHARED_DIMS if d in inputs.dims]
    cdims = [d for d in inputs["mu"].dims if d not in ("condition", "velocity", *shared)]
    coords = {"condition": ("condition", np.array(ds["condition"].values, dtype=object), ds["condition"].attrs),
              "velocity": ds["velocity"], "parameter": list(PARAMETERS), "parameter_2": list(PARAMETERS)}
    for name, c in ds.coords.items():  # case coords (units kept) and label coords such as sample
        if set(c.dims) <= set(cdims + shared) and (c.dims or name in cdims):
            coords[name] = c
    if opts.method == "dry profile":
        coords["b_grid"] = ("b_grid", b_grid(opts.b_range), {"units": "1", "long_name": "grid of b of the profile"})
    out = out.assign_coords(coords).transpose("condition", *cdims, *shared, ...)
    new = {}
    for k, src in (("mu_hys", "mu1"), ("contact_area_ratio", "ac")):  # condition dim only where the basis has one
        if not _varies(inputs, src, "condition"):
            new[k] = out.variables[k][{"condition": 0}]
    if "pressure" not in shared:
        p = out.variables["pressure_value"]
        new["pressure"] = p if _varies(inputs, "p", "condition") else p[{"condition": 0}]
    new["tau0_vc_correlation"] = out.variables["correlation"][{"parameter": 1, "parameter_2": 2}]
    mu = ds["mu"].transpose(*[d for d in out["mu_simulated"].dims if d in ds["mu"].dims])
    new["mu"] = mu.variable
    for k in ("lmfit_params", "fit_message"):
        new[k] = out.variables[k].astype(str)
    out = out.drop_vars(["pressure_value"] + [k for k in new if k in out.data_vars]).assign(new)
    out.variables["fit_flag"].attrs = FIT_FLAGS.cf_attrs()
    _variable_attrs(out)
    out.attrs.update({
        "residual": opts.residual, "joint": int(bool(joint)), "vc_bounds": [float(x) for x in opts.vc_bounds],
        "b_range": [float(x) for x in opts.b_range], "b_method": opts.method, "method": METHODS[opts.method],
        "modulus_ratio_source": dma["modulus_ratio_source"], "n_source": dma["n_source"],
        "modulus_ratio_source_detail": source_detail(dma["modulus_ratio"]), "n_source_detail": source_detail(dma["n"]),
        "propagate_b": int(opts.propagate_b), "min_signal": opts.min_signal, "b_fixed": int(opts.method == "fixed"),
        "reference": "THEORY.md §8 (parameter identification)",
    })
    for key, val in basis_attrs.items():  # the model options of the simulation behind mu_hys and A_c/A0
        if key not in ("history", "fricxr_version") and not key.endswith("_parameters") and isinstance(val, (str, int, float)):
            out.attrs[f"simulate_{key}"] = val
    return out


def _varies(inputs, name, dim):
    da = inputs[name]
    if dim not in da.dims or da.sizes[dim] < 2:
        return False
    a = np.moveaxis(np.asarray(da.values, dtype=float), da.dims.index(dim), 0)
    return not bool(np.all((a == a[:1]) | (np.isnan(a) & np.isnan(a[:1]))))


def _variable_attrs(out):
    """Units and long names (from ``schema.VARIABLES``), set in place on the variables of ``out``."""
    table = schema.VARIABLES
    attrs = {k: {"units": unit, "long_name": long_name} for k, (unit, long_name) in table.items()
             if k in out.data_vars and k not in _UNITLESS and k != "fit_flag"}   # fit_flag: its CF flag table
    attrs.update({k: {"long_name": table[k][1]} for k in _UNITLESS})
    attrs.update({f"{k}_stderr": {"units": table[k][0], "long_name": f"standard error of {k}"} for k in _FITTED})
    attrs["vc_stderr"]["comment"] = "delta method vc ln(10) se(log10_vc); build intervals for vc in log10 space"
    attrs["tau0_vc_correlation"] = {"units": "1", "long_name": "correlation of tau0 and log10 vc"}
    attrs["correlation"] = {"units": "1", "long_name": "parameter correlation",
                            "comment": "NaN between parameters of separate fits (b from wet, tau0 and vc from dry)"}
    attrs["lmfit_params"] = {"long_name": "lmfit Parameters (plain JSON) of the fit",
                             "comment": "restore with fricxr.friction.fitting.fit_parameters"}
    for k, a in attrs.items():
        if k in out.data_vars:
            out.variables[k].attrs = {**out.variables[k].attrs, **a}
    if "units" not in out["mu"].attrs:
        out.variables["mu"].attrs = {**out["mu"].attrs, "units": "1", "long_name": table["mu"][1]}


__all__ = ["fit"]
