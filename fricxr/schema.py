"""The fricxr data model: canonical names, dimensions, units and checks.

Every labelled object fricxr reads, makes or writes follows this module.
Quantities are SI (m, s, Pa, m/s, Hz), temperatures degC, filler contents phr;
the unit is the string ``attrs["units"]`` of each variable and coordinate.

Kinds of dataset (``kind`` argument of :func:`validate`)
--------------------------------------------------------
``"dma_sweep"``
    ``storage_modulus``, ``loss_modulus`` [Pa] over ``temperature`` [degC] and
    ``frequency`` [Hz]; ``attrs["deformation"]`` is ``"shear"`` or ``"tensile"``.
``"master_curve"``
    the same moduli over reduced ``frequency`` [Hz] with
    ``attrs["reference_temperature"]`` [degC].
``"shifts"``
    ``log_aT`` [decades] over ``temperature``; reduced frequency = a_T · f.
``"profile"``
    ``height`` [m] over ``x`` [m]; optionally a ``line`` dim (several scans)
    or ``y`` and ``x`` (areal scan).
``"hdc"``
    ``hdc`` [m^2] over ``lag`` [m].
``"descriptors"``
    surface descriptors ``D1``, ``D2``, ``xi_perp``, ``xi_par``, ``lambda2``
    (and ``s``) as scalars or over ``substrate``.
``"friction"``
    ``mu`` over ``velocity`` [m/s], optionally with ``filler`` [phr]
    (label coordinate ``sample``), ``substrate`` and ``condition``.
``"prony"``
    the material currency of the friction models: ``relaxation_strength`` [Pa]
    over ``relaxation_time`` [s] and ``equilibrium_modulus`` [Pa], with
    ``attrs["reference_temperature"]`` [degC] and ``attrs["deformation"]``.
``"psd"``
    ``psd`` over ``wavenumber`` [1/m] with ``attrs["psd_dimension"]``: 1 for a
    one-sided profile PSD [m^3], 2 for an isotropic areal PSD [m^4].

Entry points call :func:`conform`, which converts what they are given to the
canonical units and then validates; :func:`check_parameter` checks scalar
model and fit parameters against one table of physical ranges.
"""

from __future__ import annotations


import numpy as np
import xarray as xr

from . import units as _units
from .errors import FricxrTypeError, SchemaError, UnitError

# --------------------------------------------------------------------------
# canonical names
# --------------------------------------------------------------------------

#: name -> (canonical unit, long_name)
VARIABLES: dict[str, tuple[str, str]] = {
    # coordinates
    "temperature": ("degC", "temperature"),
    "frequency": ("Hz", "frequency"),
    "omega": ("rad/s", "angular frequency"),
    "x": ("m", "position along the profile"),
    "y": ("m", "position across the profile"),
    "line": ("1", "profile line index"),
    "lag": ("m", "lateral lag"),
    "velocity": ("m/s", "sliding velocity"),
    "filler": ("phr", "filler content"),
    "substrate": ("1", "substrate"),
    "condition": ("1", "test condition (wet or dry)"),
    "sample": ("1", "sample label"),
    "relaxation_time": ("s", "relaxation time"),
    # DMA
    "storage_modulus": ("Pa", "storage modulus"),
    "loss_modulus": ("Pa", "loss modulus"),
    "complex_modulus": ("Pa", "magnitude of the complex modulus"),
    "tan_delta": ("1", "loss factor tan delta"),
    "measured_temperature": ("degC", "measured temperature"),
    "log_aT": ("1", "horizontal shift factor log10 a_T (reduced frequency = a_T f)"),
    "log_bT_storage": ("1", "vertical shift factor log10 b_T of the storage modulus"),
    "log_bT_loss": ("1", "vertical shift factor log10 b_T of the loss modulus"),
    "relaxation_strength": ("Pa", "Prony relaxation strength"),
    "equilibrium_modulus": ("Pa", "equilibrium modulus"),
    "relaxation_spectrum": ("Pa", "relaxation spectrum H(tau) per d ln tau"),
    "m": ("1", "negative slope of the relaxation spectrum"),
    "n": ("1", "adhesion exponent n = (1 - m)/(2 - m)"),
    "modulus_ratio": ("1", "modulus step E_inf/E_0"),
    # surface
    "height": ("m", "height"),
    "hdc": ("m^2", "height-difference correlation"),
    "pair_count": ("1", "number of valid pairs"),
    "psd": ("m^3", "one-sided power spectral density of height"),
    "wavenumber": ("1/m", "wavenumber"),
    "D1": ("1", "fractal dimension of the mesoscopic range"),
    "D2": ("1", "fractal dimension of the microscopic range"),
    "xi_perp": ("m", "vertical cut-off length"),
    "xi_par": ("m", "lateral cut-off length"),
    "lambda2": ("m", "cross-over length between the two scaling ranges"),
    "s": ("1", "affine summit parameter"),
    "sigma_hd": ("m", "standard deviation of the height distribution"),
    "z_max": ("m", "fixed point of the summit map"),
    # friction
    "mu": ("1", "friction coefficient"),
    "mu_hys": ("1", "hysteresis friction coefficient"),
    "mu_adh": ("1", "adhesion friction coefficient"),
    "mu_simulated": ("1", "simulated friction coefficient"),
    "residual": ("1", "measured minus simulated friction coefficient"),
    "pressure": ("Pa", "nominal pressure"),
    "lambda_min": ("m", "cut-off length"),
    "gap_distance": ("m", "gap distance"),
    "penetration_depth": ("m", "mean penetration depth"),
    "excitation_depth": ("m", "excitation depth b <z_p> (Eq. 10)"),
    "asperities_above_gap": ("1", "expected number of macro-asperities above the gap in the nominal area"),
    "t": ("1", "gap distance over sigma of the height distribution"),
    "t_s": ("1", "gap distance over sigma of the summit distribution"),
    "contact_area_ratio": ("1", "real over nominal contact area"),
    "shear_strength": ("Pa", "interfacial shear strength"),
    "b": ("1", "excitation-depth factor"),
    "tau0": ("Pa", "interfacial shear strength at low velocity"),
    "vc": ("m/s", "critical velocity of adhesion"),
    # derived quantities of the stages (units set here once, not by hand in each module)
    "log_aT_stderr": ("1", "standard error of log10 a_T"),
    "overlap_residual": ("1", "rms log-log mismatch of an isotherm to its neighbours"),
    "shift_flag": ("1", "shift-factor flags (bit mask)"),
    "source_temperature": ("degC", "temperature of the isotherm a master-curve point comes from"),
    "activation_energy": ("J/mol", "activation energy"),
    "modulus_ratio_tsweep": ("1", "modulus step E_inf/E_0 from the temperature sweep"),
    "modulus_ratio_fsweep": ("1", "modulus step E_inf/E_0 from the frequency sweep"),
    "z": ("m", "height (distribution grid)"),
    "height_pdf": ("1/m", "probability density of the heights"),
    "summit_pdf": ("1/m", "probability density of the summit heights"),
    "height_pdf_transformed": ("1/m", "s-transformed height density (Eq. 7)"),
    "hdc_fit": ("m^2", "fitted height-difference correlation"),
    "velocity_spectrum": ("s", "velocity-frame spectrum S(omega) of z/xi_par"),
    "log10_vc": ("1", "log10 of v_c in m/s"),
    "tau0_vc_correlation": ("1", "correlation of tau0 and v_c estimates"),
    "fit_flag": ("1", "fit flags of the friction fit (bit mask)"),
    "wlf_flag": ("1", "WLF fit flags (bit mask)"),
    "roughness_flag": ("1", "roughness fit flags (bit mask)"),
    "mu_lower": ("1", "lower bound of the friction confidence band"),
    "mu_upper": ("1", "upper bound of the friction confidence band"),
    "eq13_residual": ("1", "relative residual of Eq. (13) against Eq. (14) (DIK contact check)"),
    "flags": ("1", "DIK model flags (bit mask)"),
    "persson_flags": ("1", "Persson model flags (bit mask)"),
    # --- dma additions (names added by the DMA stage)
    "parameter_flag": ("1", "DMA material-parameter flags (bit mask)"),
    "no_glassy_plateau": ("1", "no glassy plateau in the data (modulus ratio is a lower bound)"),
    "outside_range": ("1", "parameter outside its model range"),
    # --- surface additions (levelling, HDC, summits, roughness fits)
    "summit_height": ("m", "summit height"),
    "summit_x": ("m", "summit position"),
    "summit_line": ("1", "flat index of the line of a summit"),
    "rms_height": ("m", "root-mean-square height"),
    "rms_slope": ("1", "root-mean-square slope"),
    # --- psd and persson additions (power spectra, Persson's theory)
    "mu_visc": ("1", "viscoelastic (hysteresis) friction coefficient of Persson's theory"),
    "mu_visc_q": ("1", "Persson's mu_visc from the wavenumbers up to q"),
    "contact_area_ratio_q": ("1", "P(q): contact area ratio at magnification q (Persson)"),
    "persson_G": ("1", "G(q) of Persson's contact theory"),
    "count": ("1", "number of periodogram values averaged in a wavenumber bin"),
    "roll_off_wavenumber": ("1/m", "roll-off wavenumber q0 of a bifractal PSD"),
    "crossover_wavenumber": ("1/m", "cross-over wavenumber q2 of a bifractal PSD"),
    "hurst1": ("1", "Hurst exponent of the mesoscopic range (3 - D1)"),
    "hurst2": ("1", "Hurst exponent of the microscopic range (3 - D2)"),
    "mu_dik": ("1", "DIK hysteresis friction coefficient mu_hys"),
    "mu_persson": ("1", "Persson viscoelastic friction coefficient mu_visc"),
    "mu_ratio": ("1", "mu_hys (DIK) over mu_visc (Persson)"),
    "contact_area_dik": ("1", "DIK real contact area ratio A_c/A_0"),
    "contact_area_persson": ("1", "Persson contact area ratio P(q1)"),
    "mean_separation": ("m", "mean interfacial separation (Persson)"),
    "contact_stiffness": ("Pa/m", "normal contact stiffness -d sigma0/d u_bar per nominal area"),
    "separation_decay_length": ("m", "u0 of sigma0 ~ exp(-u_bar/u0) at small load (Persson)"),
    # --- io additions (readers and archives)
    # --- friction model additions (simulate)
    # --- fit additions (friction fits)
    "b_grid": ("1", "grid of the excitation-depth factor b of the profile"),
    "b_profile_chisqr": ("1", "profile of b: chi-square with tau0 and v_c re-optimised at each b"),
    "b_profile_lower": ("1", "lower limit of the profile-likelihood interval of b"),
    "b_profile_upper": ("1", "upper limit of the profile-likelihood interval of b"),
    "measured_velocity": ("m/s", "sliding velocity at which a friction master-curve point was measured"),
    "chisqr": ("1", "chi-square of the fit"),
    "redchi": ("1", "reduced chi-square"),
    "rmse": ("1", "root-mean-square residual"),
    "aic": ("1", "Akaike information criterion"),
    "bic": ("1", "Bayesian information criterion"),
    "velocity_min": ("m/s", "lowest velocity used in the fit"),
    "velocity_max": ("m/s", "highest velocity used in the fit"),
    "ndata": ("1", "number of points used"),
    "nvarys": ("1", "number of fitted parameters"),
    "fit_success": ("1", "lmfit success flag"),
    "fit_message": ("1", "what went wrong and what to do ('' for a clean fit)"),
    "fit_mask": ("1", "1 where the point was used in the fit"),
    # --- pipeline additions (demo, report)
}

#: Required variables and dims of each kind.
KINDS: dict[str, dict] = {
    "dma_sweep": {"vars": ("storage_modulus", "loss_modulus"), "dims": ("temperature", "frequency"), "positive": ("frequency",)},
    "master_curve": {"vars": ("storage_modulus", "loss_modulus"), "dims": ("frequency",), "positive": ("frequency",), "attrs": ("reference_temperature",)},
    "shifts": {"vars": ("log_aT",), "dims": ("temperature",), "attrs": ("reference_temperature",)},
    "profile": {"vars": ("height",), "dims": ("x",), "min_points": 16},
    "hdc": {"vars": ("hdc",), "dims": ("lag",), "positive": ("lag",)},
    "descriptors": {"vars": ("D1", "D2", "xi_perp", "xi_par", "lambda2"), "dims": ()},
    "friction": {"vars": ("mu",), "dims": ("velocity",), "positive": ("velocity",)},
    "prony": {"vars": ("relaxation_strength", "equilibrium_modulus"), "dims": ("relaxation_time",),
              "positive": ("relaxation_time",), "attrs": ("reference_temperature",)},
    "psd": {"vars": ("psd",), "dims": ("wavenumber",), "positive": ("wavenumber",), "attrs": ("psd_dimension",)},
}

#: Canonical unit of ``psd`` by ``attrs["psd_dimension"]``: a profile (1-D) PSD in m^3,
#: an isotropic areal (2-D) PSD in m^4.
PSD_UNITS = {1: "m^3", 2: "m^4"}

#: Variables that must not be negative where finite.
NON_NEGATIVE = {"storage_modulus", "hdc", "pair_count", "xi_perp", "xi_par", "lambda2", "mu", "velocity", "lag",
                "relaxation_strength", "equilibrium_modulus", "psd", "pressure"}

DEFORMATIONS = ("shear", "tensile")

#: Largest |height| a profile may have [m]: beyond it the unit is wrong (and squares overflow).
MAX_PROFILE_HEIGHT = 1e3


def canonical_unit(name: str) -> str:
    """Canonical unit string of a canonical variable or coordinate name."""
    try:
        return VARIABLES[name][0]
    except KeyError:
        raise SchemaError(f"{name!r} is not a canonical fricxr name; known names: {sorted(VARIABLES)}") from None


def set_attrs(da: xr.DataArray, name: str | None = None, **extra) -> xr.DataArray:
    """Return ``da`` with the canonical ``units`` and ``long_name`` of ``name`` attached."""
    name = name or da.name
    unit, long_name = VARIABLES[name]
    da = da.copy(deep=False)
    da.attrs = {**da.attrs, "units": unit, "long_name": long_name, **extra}
    return da


def annotate(ds: xr.Dataset | xr.DataArray):
    """Attach canonical units/long_names to every canonical variable and coordinate lacking them."""
    out = ds.copy(deep=False)
    items = list(out.coords.items()) + (list(out.data_vars.items()) if isinstance(out, xr.Dataset) else [])
    for key, var in items:
        if key in VARIABLES and "units" not in var.attrs:
            unit, long_name = VARIABLES[key]
            var.attrs.update(units=unit, long_name=var.attrs.get("long_name", long_name))
    if isinstance(out, xr.DataArray) and out.name in VARIABLES and "units" not in out.attrs:
        out.attrs.update(units=VARIABLES[out.name][0], long_name=VARIABLES[out.name][1])
    return out


# --------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------

#: canonical coordinates that are labels: text allowed (every other canonical name holds numbers)
LABELS = frozenset({"substrate", "condition", "sample", "line"})

#: values per block of the O(n) scans below (a block stays in the CPU cache; no full-size temporaries)
_BLOCK = 1 << 16


def _strictly(compare, values):
    """True if ``compare(values[i+1], values[i])`` holds for every i (blocks of one reused buffer; NaN fails)."""
    out = np.empty(min(_BLOCK, values.size - 1), dtype=bool)
    for i in range(0, values.size - 1, _BLOCK):
        later = values[i + 1:i + 1 + _BLOCK]
        part = out[:later.size]
        if not compare(later, values[i:i + later.size], out=part).all():
            return False
    return True


def _extremes(values):
    """(min, max) of the finite-or-infinite values of an array, NaN ignored; (nan, nan) if all NaN.

    Two passes without temporaries (``np.fmin``/``np.fmax`` skip NaN but not inf).
    """
    flat = np.ravel(values)
    if flat.size == 0:
        return np.nan, np.nan
    return float(np.fmin.reduce(flat)), float(np.fmax.reduce(flat))


def _coordinate_problem(values, dim, kind):
    """The SchemaError of a coordinate that failed the fast monotonicity scan (slow path, errors only)."""
    if not np.all(np.isfinite(values)):
        return SchemaError(f"{kind}: coordinate {dim!r} has NaN or inf values; drop or fix those entries.")
    ordered = np.sort(values)
    dup = ordered[1:][np.diff(ordered) == 0]
    if dup.size:
        return SchemaError(f"{kind}: coordinate {dim!r} has duplicated values {np.unique(dup)[:5]}; average or drop "
                           f"duplicates (e.g. ds.groupby('{dim}').mean()).")
    return SchemaError(f"{kind}: coordinate {dim!r} is not monotonic; sort it with ds.sortby('{dim}').")


def _check_coordinate(ds, dim, kind, positive):
    """Finite, strictly monotonic (hence unique) and, where required, positive: O(n), no sort."""
    if dim not in ds.coords:
        raise SchemaError(f"{kind}: dimension {dim!r} has no coordinate; assign one with .assign_coords({dim}=...).")
    coord = ds[dim]
    if dim not in LABELS:
        from .quantity import check_dtype

        check_dtype(coord.dtype, f"coordinate {dim!r}", kind)
    if coord.dtype.kind not in "fiu":
        return
    values = np.asarray(coord.values)
    if values.dtype.kind != "f":
        values = values.astype(float)
    if values.size == 0:
        return
    # strictly monotonic with finite end points means finite everywhere (and unique); NaN fails the comparison
    monotonic = values.size == 1 or _strictly(np.greater, values) or _strictly(np.less, values)
    if not (monotonic and np.isfinite(values[0]) and np.isfinite(values[-1])):
        raise _coordinate_problem(values, dim, kind)
    if dim in positive and min(values[0], values[-1]) <= 0:
        raise SchemaError(f"{kind}: coordinate {dim!r} must be positive; found {values[values <= 0][:5]}.")


def canonical_unit_in(ds, name: str) -> str | None:
    """Canonical unit of variable ``name`` in the context of ``ds`` (None if not canonical).

    Only ``psd`` depends on its dataset: m^3 for a profile PSD, m^4 for an areal one
    (``attrs["psd_dimension"]`` of the variable or of the dataset).
    """
    if name not in VARIABLES:
        return None
    if name == "psd":
        dim = ds[name].attrs.get("psd_dimension", getattr(ds, "attrs", {}).get("psd_dimension", 1))
        try:
            return PSD_UNITS[int(dim)]
        except (KeyError, TypeError, ValueError):
            raise SchemaError(f"psd: attrs['psd_dimension'] is {dim!r}; set 1 (profile PSD, m^3) "
                              "or 2 (isotropic areal PSD, m^4).") from None
    return VARIABLES[name][0]


def _check_units(var, name, kind, canon=None):
    canon = canon if canon is not None else VARIABLES.get(name, (None,))[0]
    if canon is None:
        return
    unit = var.attrs.get("units")
    if unit is None:
        if canon == "1":
            return
        raise UnitError(f"{kind}: {name!r} has no attrs['units']; set it (canonical: {canon!r}).")
    _units.check_convertible(unit, canon, what=f"{kind}: {name!r}")
    if not _units.same_unit(unit, canon):
        raise UnitError(
            f"{kind}: {name!r} is in {unit!r}; fricxr works in {canon!r}. "
            f"Convert at the edge with fricxr.to_canonical_units(ds)."
        )


def validate(obj, kind: str):
    """Check that ``obj`` is a valid fricxr object of the given ``kind``.

    Checks dims, unique monotonic coordinates, units present and canonical,
    finite values (NaN allowed as a mask, inf never) and physical signs.
    Returns ``obj`` unchanged so that it can be used inline.

    Raises
    ------
    SchemaError, UnitError
        With a message naming the variable, the problem and the fix.

    Examples
    --------
    >>> import numpy as np, xarray as xr, fricxr
    >>> good = fricxr.constructors.profile_dataset(np.zeros(32), dx=1e-6)
    >>> fricxr.validate(good, "profile") is good
    True
    >>> bad = good.assign(height=good["height"].assign_attrs(units="furlong"))
    >>> try:
    ...     fricxr.validate(bad, "profile")
    ... except fricxr.FricxrError as exc:
    ...     print(type(exc).__name__)
    UnitError
    """
    if kind not in KINDS:
        raise SchemaError(f"unknown kind {kind!r}; use one of {sorted(KINDS)}.")
    if isinstance(obj, xr.DataArray):
        if obj.name is None:
            raise SchemaError(f"{kind}: the DataArray has no name; name it, e.g. da.rename('{KINDS[kind]['vars'][0]}').")
        obj_ds = obj.to_dataset()
    elif isinstance(obj, xr.Dataset):
        obj_ds = obj
    else:
        raise FricxrTypeError(f"{kind}: expected an xarray Dataset or DataArray, got {type(obj).__name__}.")
    spec = KINDS[kind]
    known = {}  # (min, max) of variables already scanned
    for name in spec["vars"]:
        if name not in obj_ds.data_vars and name not in obj_ds.coords:
            raise SchemaError(f"{kind}: variable {name!r} is missing; present are {list(obj_ds.data_vars)}.")
    for dim in spec["dims"]:
        if dim not in obj_ds.dims:
            raise SchemaError(f"{kind}: dimension {dim!r} is missing; dims are {tuple(obj_ds.dims)}.")
        _check_coordinate(obj_ds, dim, kind, spec.get("positive", ()))
    for attr in spec.get("attrs", ()):
        if attr not in obj_ds.attrs:
            hint = "1 or 2" if attr == "psd_dimension" else "degC"
            raise SchemaError(f"{kind}: attrs[{attr!r}] is missing; set it ({hint}).")
    if kind == "prony" and obj_ds.attrs.get("deformation", "shear") not in DEFORMATIONS:
        raise SchemaError(f"prony: attrs['deformation'] is {obj_ds.attrs['deformation']!r}; set 'shear' (G) or 'tensile' (E).")
    if kind in ("dma_sweep", "master_curve"):
        deformation = obj_ds.attrs.get("deformation")
        if deformation not in DEFORMATIONS:
            raise SchemaError(f"{kind}: attrs['deformation'] is {deformation!r}; set 'shear' (G) or 'tensile' (E).")
    if kind == "profile":
        n = obj_ds.sizes["x"]
        if n < spec["min_points"]:
            raise SchemaError(f"profile: only {n} points along x; at least {spec['min_points']} are needed.")
        heights = obj_ds["height"].values
        lo, hi = known["height"] = _extremes(heights) if heights.dtype.kind == "f" else _extremes(heights.astype(float))
        if lo != lo:
            raise SchemaError("profile: 'height' is all NaN; nothing to analyse (check the reader's trimming and dropouts).")
        peak = max(abs(lo), abs(hi))
        if np.isinf(peak):
            raise SchemaError("profile: 'height' contains inf values; replace them with NaN to mask or fix the source.")
        if peak > MAX_PROFILE_HEIGHT:
            raise SchemaError(f"profile: heights reach {peak:.3g} m; no surface profile is that rough "
                              f"(limit {MAX_PROFILE_HEIGHT:g} m) — check attrs['units'] of 'height'.")
    for name in list(obj_ds.data_vars) + list(obj_ds.coords):
        var = obj_ds[name]
        if name in VARIABLES:
            if name not in LABELS:
                from .quantity import check_dtype

                check_dtype(var.dtype, repr(name), kind)
            _check_units(var, name, kind, canonical_unit_in(obj_ds, name))
        if var.dtype.kind == "f" and name not in spec["dims"]:  # dims were checked finite above
            lo, hi = known[name] if name in known else _extremes(var.values)
            if np.isinf(lo) or np.isinf(hi):
                raise SchemaError(f"{kind}: {name!r} contains inf values; replace them with NaN to mask or fix the source.")
            if name in NON_NEGATIVE and lo < 0:
                raise SchemaError(f"{kind}: {name!r} has negative values; it must be >= 0 (mask bad points with NaN).")
    return obj


def _converted(var: xr.DataArray, name: str, canon: str, kind: str) -> xr.DataArray:
    unit = var.attrs["units"]
    if not isinstance(unit, str):
        raise UnitError(f"{kind}: {name!r} has a non-text attrs['units'] ({unit!r}); set a unit string such as {canon!r}.")
    if _units.same_unit(unit, canon):
        return var
    factor, offset = _units.affine_map(unit, canon, what=f"{kind}: {name!r}")
    if var.dtype.kind not in "fiu":
        raise UnitError(f"{kind}: {name!r} has units {unit!r} but holds {var.dtype} values; give numbers.")
    out = var.astype(float) * factor + offset if offset else var.astype(float) * factor
    out.attrs = {**var.attrs, "units": canon}
    if unit != canon:
        out.attrs.setdefault("original_units", unit)
    return out


def conform(obj, kind: str):
    """Return ``obj`` converted to canonical units and validated as ``kind``.

    Every canonical variable and coordinate with a ``units`` attribute is
    converted to its canonical SI unit (lazily for dask arrays; the original
    unit is kept in ``attrs["original_units"]``), then :func:`validate` runs.
    The caller's object is never modified.

    Raises
    ------
    UnitError
        Naming the variable whose unit is unknown or of the wrong kind.
    SchemaError
        As :func:`validate`.

    Examples
    --------
    >>> import xarray as xr
    >>> mu = xr.Dataset({"mu": ("velocity", [0.5, 0.7])},
    ...                 coords={"velocity": ("velocity", [1.0, 10.0], {"units": "mm/s"})})
    >>> conform(mu, "friction").velocity.values.tolist()
    [0.001, 0.01]
    """
    if kind not in KINDS:
        raise SchemaError(f"unknown kind {kind!r}; use one of {sorted(KINDS)}.")
    if isinstance(obj, xr.DataArray):
        if obj.name is None:
            raise SchemaError(f"{kind}: the DataArray has no name; name it, e.g. da.rename('{KINDS[kind]['vars'][0]}').")
        return conform(obj.to_dataset(), kind)[obj.name]
    if not isinstance(obj, xr.Dataset):
        raise FricxrTypeError(f"{kind}: expected an xarray Dataset or DataArray, got {type(obj).__name__}.")
    return validate(_in_canonical_units(obj, kind), kind)


def _in_canonical_units(ds: xr.Dataset, what: str) -> xr.Dataset:
    """A shallow copy of ``ds`` with every canonical variable and coordinate that has units converted."""
    out = ds.copy(deep=False)
    new_coords, new_vars = {}, {}
    for name in list(out.variables):
        var = out[name]
        canon = canonical_unit_in(out, name)
        if canon is None or "units" not in var.attrs:
            continue
        converted = _converted(var, name, canon, what)
        if converted is not var:
            (new_coords if name in out.coords else new_vars)[name] = converted
    for name, var in new_vars.items():
        out[name] = var.variable
    if new_coords:
        out = out.assign_coords({k: (v.dims, v.data, v.attrs) for k, v in new_coords.items()})
    return out


def to_canonical_units(ds):
    """Return a copy of ``ds`` with every canonical variable and coordinate in its canonical unit.

    Like :func:`conform` without the validation (lazy for dask arrays).

    Examples
    --------
    >>> import numpy as np, xarray as xr, fricxr
    >>> mm = xr.Dataset({"height": ("x", np.ones(4), {"units": "um"})}, coords={"x": ("x", np.arange(4.0), {"units": "mm"})})
    >>> si = fricxr.to_canonical_units(mm)
    >>> float(si["height"][0]), si["x"].values.tolist(), si["x"].attrs["units"]
    (1e-06, [0.0, 0.001, 0.002, 0.003], 'm')
    """
    is_da = isinstance(ds, xr.DataArray)
    out = _in_canonical_units(ds.to_dataset(name=ds.name or "_value") if is_da else ds, "to_canonical_units")
    return out[ds.name or "_value"] if is_da else out


# --------------------------------------------------------------------------
# parameter ranges and provenance live in their own leaf modules (re-exported here; they import
# nothing of fricxr but errors); the constructors are built on this registry in fricxr.constructors
# --------------------------------------------------------------------------

from .provenance import add_provenance, file_sha256  # noqa: E402
from .ranges import PHYSICAL_RANGES, check_parameter  # noqa: E402

#: the constructors' old names here -> their names in :mod:`fricxr.constructors` (deprecated aliases)
_RENAMED = {name: f"{name}_dataset" for name in ("dma_sweep", "master_curve", "profile", "areal_profile", "friction")}


def __getattr__(name):
    """``schema.profile(...)`` and the other old constructor names: a DeprecationWarning, then the constructor."""
    if name in _RENAMED:
        import warnings

        from . import constructors

        warnings.warn(f"fricxr.schema.{name} is deprecated; use fricxr.constructors.{_RENAMED[name]} (it does not "
                      f"shadow fricxr.dma.master_curve or the fricxr.friction package).", DeprecationWarning,
                      stacklevel=2)
        return getattr(constructors, _RENAMED[name])
    raise AttributeError(f"module 'fricxr.schema' has no attribute {name!r}")


__all__ = [
    "VARIABLES", "KINDS", "DEFORMATIONS", "canonical_unit", "set_attrs", "annotate",
    "validate", "conform", "to_canonical_units", "add_provenance", "file_sha256",
    "PHYSICAL_RANGES", "check_parameter", "canonical_unit_in", "PSD_UNITS",
]
