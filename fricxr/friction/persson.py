"""Persson's viscoelastic rubber friction beside the DIK model (THEORY.md §16).

:func:`persson` evaluates Persson's contact theory (area ratio P(q) from the
diffusion-like G(q)) and his hysteresis friction μ over every broadcast
dimension of the material (``filler``), the surface PSD (``substrate``),
velocity, pressure and temperature.  The numerics live in
:mod:`fricxr.friction.persson_kernel`.  :func:`compare_theories` puts a DIK
simulation and a Persson result side by side at a few velocities.

Flash temperature (Persson 2006) is not included: the compound is at the test
temperature everywhere.  The place for it is the shift ln a_T, which enters
only through ω = q v a_T in the lookup of the angular tables, so a
temperature field T(q, v) needs nothing but ``ln_aT`` over (``wavenumber``,
``velocity``).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from .. import schema
from ..errors import ExtrapolationWarning, FricxrTypeError, ModelError, SchemaError
from ..flags import Flags
from . import persson_kernel as _pk
from .inputs import as_pressure, as_velocity, resolve_material
from .material import modulus_table
from .options import PERSSON_DEFAULT_OPTIONS as _PD
from .options import PerssonOptions, resolve_options

__all__ = ["persson", "compare_theories", "PERSSON_FLAGS", "PERSSON_DEFAULTS"]

#: Flag table of :func:`persson` (bit i = 1 << i).
PERSSON_FLAGS = Flags("flags", "Persson model flags", [
    "psd_extrapolated",            # q0 or q1 beyond the PSD's wavenumbers (power-law continuation)
    "master_curve_extrapolated",   # q v a_T outside the material's measured (reduced) frequencies
    "contact_area_tiny",           # P(q1) < 1e-4: result hinges on the large-q spectrum and q1
    "rms_slope_large",             # h'_rms(q1) > 1.3: beyond the small-slope theory
    "temperature_assumed",         # no temperature given: material's reference temperature used
])

#: Numerical defaults (THEORY.md §16.4; held in :class:`~fricxr.friction.options.PerssonOptions`);
#: changing them by 2x moves mu by < 1e-6 relative.
PERSSON_DEFAULTS = _PD.numerics()

TINY_CONTACT = 1e-4
LARGE_SLOPE = 1.3


def _labelled(da, name):
    """Give a 1-D DataArray over ``name`` without a coordinate its (SI) values as coordinate."""
    if da.dims == (name,) and name not in da.coords:
        da = da.assign_coords({name: (name, da.values, {"units": schema.VARIABLES[name][0]})})
    return da


def _areal_psd(psd):
    from ..surface.psd_convert import psd_of, psd_2d

    if isinstance(psd, xr.Dataset) and "height" in psd and "psd" not in psd:
        from ..surface import level
        from ..surface.psd import psd as profile_psd

        one = profile_psd(level(psd), bins=10)
        c = psd_2d(one, method="abel")["psd"]
        return c, "profile levelled, PSD binned (10 per decade) and converted with psd_2d(method='abel')"
    c, dim = psd_of(psd, what="persson")
    note = "areal PSD as given"
    if dim == 1:
        c = psd_2d(psd if isinstance(psd, xr.Dataset) else c.to_dataset(), method="abel")["psd"]
        note = "profile PSD converted with psd_2d(method='abel') (isotropic surface)"
    return c, note


def _psd_on_grid(c, lq):
    """q^4 C(q) on the ln q grid (log-log interpolation, power-law continuation) and extrapolation flags."""
    from ..surface.psd_convert import tail_slope

    q = c["wavenumber"].values

    def one(v):
        ok = np.isfinite(v) & (v > 0)
        if ok.sum() < 3:
            raise ModelError("persson: a PSD case has fewer than 3 positive values.")
        qv, lv = np.log(q[ok]), np.log(v[ok])
        slope = tail_slope(q[ok], v[ok])
        out = np.interp(lq, qv, lv)
        hi = lq > qv[-1]
        out[hi] = lv[-1] + slope * (lq[hi] - qv[-1])
        extrap = bool(lq[0] < qv[0] - 1e-9 or lq[-1] > qv[-1] + 1e-9)
        return np.exp(out + 4.0 * lq), extrap

    qc4, ext = xr.apply_ufunc(one, c, input_core_dims=[["wavenumber"]], output_core_dims=[["qnode"], []],
                              vectorize=True)
    return qc4, ext


def _lookup(values, s0, hs, shift, lq, rows):
    """exp of the angular table ``values`` at s = ln q + ln v + ln a_T over the broadcast dims (qnode last)."""
    s = shift + xr.DataArray(lq, dims="qnode")
    rows_b, s_b = xr.broadcast(rows, s)
    s_b = s_b.transpose(..., "qnode")
    rows_b = rows_b.transpose(*s_b.dims)
    flat_rows = np.ascontiguousarray(rows_b.values[..., 0]).reshape(-1).astype(np.intp)
    vals = _pk.lookup(values, flat_rows, s_b.values.reshape(-1, lq.size), s0, hs)
    return xr.DataArray(vals.reshape(s_b.shape), dims=s_b.dims, coords=s_b.coords)


def _angular_tables(prony, s_lo, s_hi, nu, numerics):
    """Modulus table over the frequencies needed, the Φ_μ, Φ_G tables per compound and the row index DataArray."""
    rng = (math.floor((s_lo + math.log(_pk.X_MIN)) / math.log(10)) - 1.0, math.ceil(s_hi / math.log(10)) + 1.0)
    table = modulus_table(prony, log10_range=rng, per_decade=numerics["modulus_per_decade"])
    shear = prony.attrs["deformation"] == "shear"
    ln_factor = math.log(2.0 * (1.0 + nu) / table.attrs["deformation_factor"]) if shear else 0.0
    mdims = [d for d in table["ln_abs_modulus"].dims if d != "omega_node"]
    shape = [table.sizes[d] for d in mdims]
    R = int(np.prod(shape, dtype=np.int64)) if mdims else 1
    ln_abs = table["ln_abs_modulus"].transpose(*mdims, "omega_node").values.reshape(R, -1)
    ln_loss = table["ln_loss_modulus"].transpose(*mdims, "omega_node").values.reshape(R, -1)
    tabs = _pk.phi_tables(ln_abs, ln_loss, table.attrs["ln_omega0"], table.attrs["ln_omega_step"], s_lo, s_hi,
                          per_decade=numerics["table_per_decade"], n_angle=numerics["angle_nodes"],
                          angle_per_decade=numerics["angle_per_decade"], ln_factor=ln_factor)
    rows = xr.DataArray(np.arange(R).reshape(shape), dims=mdims,
                        coords={k: table[k] for k in table["ln_abs_modulus"].coords if k != "omega_node"
                                and set(table[k].dims) <= set(mdims)})
    return table, tabs, rows


def persson(material, psd, velocity, pressure, *, temperature=None, shifts=None, q0=None, q1=None, detail=False,
            options=None, **overrides) -> xr.Dataset:
    """Persson's viscoelastic friction μ and contact area P(q1) (THEORY.md §16.2, §16.3).

    μ = ½ ∫_{q0}^{q1} q³ C(q) P(q) ∫_0^{2π} cos φ Im E(q v cos φ) dφ / ((1 − ν²) σ0) dq,
    P(q) = erf(1/(2√G(q))),
    G(q) = ⅛ ∫_{q0}^{q} q'³ C(q') ∫_0^{2π} |E(q' v cos φ)/((1 − ν²) σ0)|² dφ dq'.

    Parameters
    ----------
    material : xarray.Dataset
        Prony Dataset or tabulated master curve, as for :func:`fricxr.friction.simulate`
        (extra dims such as ``filler`` broadcast).  Shear moduli are converted to
        Young's moduli with E = 2(1 + ν) G (= 3G for ν = 0.5).
    psd : xarray.Dataset
        Isotropic areal PSD C(q) [m^4] (``psd_dimension = 2``, e.g. from
        :func:`fricxr.surface.bifractal_psd` or :func:`fricxr.io.read_psd`); a
        profile PSD (``psd_dimension = 1``) is converted with
        :func:`fricxr.surface.psd_2d` (``method='abel'``); a profile (``height``
        over ``x``) is levelled, its PSD binned (10 per decade) and converted the
        same way.  Dims such as ``substrate`` broadcast.
    velocity : array_like or DataArray
        Sliding velocity v [m/s] (> 0); a plain 1-D array becomes the ``velocity`` dim.
    pressure : float or DataArray
        Nominal pressure σ0 [Pa] (> 0).
    temperature : float or DataArray, optional
        Test temperature [degC]; None uses the material's reference temperature
        (with a DataQualityWarning and ``flag_temperature_assumed``).  Other
        temperatures are shifted by ``shifts`` (a shift table), else by WLF with
        ``wlf=(C1, C2)`` (Ferry constants, default the chapter's) — the rules of
        :func:`fricxr.friction.simulate` (:func:`fricxr.friction.inputs.resolve_material`).
    q0, q1 : float, optional
        Smallest and largest wavenumber of the integrals [1/m] (default: the
        PSD's first and last with a positive value; beyond them the PSD is continued flat below and
        as the power law of its last decade above, flagged).  q1 controls the
        result when the surface is rough at small scales: report it.
    detail : bool
        Also return P(q) (``contact_area_ratio_q``), G(q) (``persson_G``) and the
        running μ(q) (``mu_visc_q``) over ``wavenumber``.
    options : PerssonOptions or dict, optional
        Model choices and numerics (:class:`~fricxr.friction.options.PerssonOptions`, its
        defaults when None).
    **overrides
        Any field of :class:`~fricxr.friction.options.PerssonOptions` as a keyword, replacing
        the value in ``options`` (an unknown keyword is a ModelError listing the fields):
    gamma : float, optional
        Switch on the literature's correction factor S(q) = γ + (1 − γ) P(q)² in μ
        (γ ≈ 0.5; default None: S = 1, Persson's basic theory).
    poisson : float
        Poisson ratio ν in [0, 0.5] (rubber: 0.5).
    wlf : (float, float)
        Ferry WLF constants (C1, C2 [K]) for a temperature without ``shifts``.
    q_per_decade, angle_nodes, angle_per_decade, table_per_decade, modulus_per_decade : int
        Numerics (THEORY.md §16.4, :mod:`fricxr.friction.persson_kernel`).

    Returns
    -------
    xarray.Dataset
        ``mu_visc`` [1], ``contact_area_ratio`` P(q1) [1], ``rms_slope`` h'_rms up to
        q1 [1], ``flags`` with ``flag_<name>`` booleans (:data:`PERSSON_FLAGS`),
        over the broadcast dims; options and conventions in attrs.

    Examples
    --------
    >>> import numpy as np, fricxr
    >>> mat = fricxr.dma.synthetic_compound(300.0, 0.45, deformation="shear")
    >>> road = fricxr.surface.bifractal_psd(fricxr.datasets.load("busse2010_surfaces"), np.logspace(2, 6, 81))
    >>> res = fricxr.friction.persson(mat, road, [1e-3, 1e-2], 0.3e6, temperature=20.0)
    >>> res.mu_visc.dims
    ('substrate', 'velocity')
    >>> bool((res.mu_visc > 0).all() and (res.contact_area_ratio < 1).all())
    True
    """
    options = resolve_options(PerssonOptions, options, overrides, what="persson")
    numerics = options.numerics()
    nu, gam = options.poisson, options.gamma
    prony = resolve_material(material, temperature, shifts, wlf=options.wlf, what="persson")
    ln_aT = prony["log_aT"].drop_attrs() * math.log(10.0)
    prony = prony.drop_vars("log_aT")
    t_info = {k: prony.attrs[k] for k in ("test_temperature_source", "shift_source", "wlf_C1", "wlf_C2")
              if k in prony.attrs}
    v = _labelled(as_velocity(velocity, what="persson"), "velocity")
    p = _labelled(as_pressure(pressure, what="persson"), "pressure")
    c, psd_note = _areal_psd(psd)
    c, v, p = c.compute(), v.compute(), p.compute()      # small inputs: dask-chunked ones are loaded here

    qd = c["wavenumber"].values
    valid = np.asarray((np.isfinite(c) & (c > 0)).any([d for d in c.dims if d != "wavenumber"]).values)
    if valid.sum() < 3:
        raise ModelError("persson: the PSD has fewer than 3 positive values.")
    lo = float(qd[valid][0]) if q0 is None else float(schema.check_parameter("wavenumber", q0, what="persson q0"))
    hi = float(qd[valid][-1]) if q1 is None else float(schema.check_parameter("wavenumber", q1, what="persson q1"))
    if not hi > lo:
        raise ModelError(f"persson: q1 = {hi:g} must exceed q0 = {lo:g} [1/m].")
    edges, lq, half = _pk.q_grid(np.log(qd), math.log(lo), math.log(hi), numerics["q_per_decade"])
    qc4, psd_ext = _psd_on_grid(c, lq)

    lv = np.log(np.asarray(v.values, float))
    la = np.asarray(ln_aT.values, float)
    s_lo, s_hi = lq[0] + lv.min() + la.min(), lq[-1] + lv.max() + la.max()
    table, (s0, hs, tab_mu, tab_g), rows = _angular_tables(prony, s_lo, s_hi, nu, numerics)
    shear = prony.attrs["deformation"] == "shear"
    shift = np.log(v) + ln_aT
    phi_mu = _lookup(tab_mu, s0, hs, shift, lq, rows)
    phi_g = _lookup(tab_g, s0, hs, shift, lq, rows)
    e_s = (1.0 - nu * nu) * p

    def kernel(qc4_, pg, pm, es):
        lead = np.broadcast_shapes(qc4_.shape[:-1], pg.shape[:-1], pm.shape[:-1], np.shape(es))
        qc4_, pg, pm = (np.broadcast_to(a, lead + a.shape[-1:]) for a in (qc4_, pg, pm))
        es = np.broadcast_to(es, lead)
        return _pk.persson_integrals(qc4_, pg, pm, half, es, gamma=gam)

    G, P, mu_q, mu = xr.apply_ufunc(kernel, qc4, phi_g, phi_mu, e_s, input_core_dims=[["qnode"]] * 3 + [[]],
                                    output_core_dims=[["qedge"], ["qedge"], ["qedge"], []])
    slope = np.sqrt(2 * np.pi * xr.apply_ufunc(lambda f: _pk.cumulative_gl(f, half, nodes=False)[1][..., -1], qc4,
                                                input_core_dims=[["qnode"]]))
    ds = xr.Dataset({"mu_visc": schema.set_attrs(mu, "mu_visc"),
                     "contact_area_ratio": schema.set_attrs(P.isel(qedge=-1), "contact_area_ratio",
                                                            note="P(q1) of Persson's contact theory"),
                     "rms_slope": slope.assign_attrs(units="1", long_name="rms slope of the surface up to q1")})
    ds = _attach_flags(ds, psd_ext, edges, v, ln_aT, table, temperature is None)
    if detail:
        qcoord = {"wavenumber": ("wavenumber", np.exp(edges), {"units": "1/m", "long_name": "wavenumber"})}
        for name, da, lname in (("contact_area_ratio_q", P, "P(q): contact area ratio at magnification q"),
                                ("persson_G", G, "G(q) of Persson's contact theory"),
                                ("mu_visc_q", mu_q, "mu_visc from the wavenumbers up to q")):
            ds[name] = da.rename(qedge="wavenumber").assign_coords(qcoord).assign_attrs(units="1", long_name=lname)
    order = [d for d in ("filler", "substrate", "temperature", "pressure", "velocity") if d in ds.dims]
    ds = schema.annotate(ds.transpose(*order, ...))
    ds.attrs.update({
        "model": "Persson viscoelastic friction (Persson 2001, 2006), THEORY.md section 16",
        "modulus_conversion": f"E = 2(1 + nu) G = {2 * (1 + nu):g} G" if shear else "tensile (E) as given",
        "poisson": nu, "q0": lo, "q1": hi, "psd": psd_note,
        "area_correction": "none (S = 1)" if gam is None else f"S(q) = {gam:g} + {1 - gam:g} P(q)^2",
        "reference_temperature": float(prony.attrs.get("reference_temperature", np.nan)),
        **t_info, "flash_temperature": "not included (isothermal)",
        "contact_area_ratio_note": "P(q1) = A(q1)/A0, Persson's contact theory (THEORY.md 16.2)",
    })
    return schema.add_provenance(ds, "friction.persson", parameters={**options.record(), "q0": lo, "q1": hi, **t_info})


def _attach_flags(ds, psd_ext, edges, v, ln_aT, table, assumed):
    fmin = float(table.attrs.get("frequency_min", 0.0) or 0.0)
    fmax = float(table.attrs.get("frequency_max", np.inf))
    lw = np.log(v) + ln_aT
    mc = (np.exp(edges[0] + lw) < 2 * np.pi * fmin * (1 - 1e-9)) | (np.exp(edges[-1] + lw) > 2 * np.pi * fmax * (1 + 1e-9))
    bits = {"psd_extrapolated": psd_ext, "master_curve_extrapolated": mc,
            "contact_area_tiny": ds["contact_area_ratio"] < TINY_CONTACT,
            "rms_slope_large": ds["rms_slope"] > LARGE_SLOPE}
    dims = ds["mu_visc"].dims
    total = np.zeros(ds["mu_visc"].shape, dtype=np.int32)
    for name, cond in bits.items():
        own = [d for d in dims if d in cond.dims]
        arr = np.asarray(cond.transpose(*own).values).reshape(
            [ds.sizes[d] if d in own else 1 for d in dims])
        total |= np.where(arr, np.int32(PERSSON_FLAGS.bit(name)), np.int32(0))
    if assumed:
        total |= PERSSON_FLAGS.bit("temperature_assumed")
    ds = PERSSON_FLAGS.attach(ds, xr.DataArray(total, dims=dims, coords=ds["mu_visc"].coords))
    if bool(np.any(np.asarray(mc.values))):
        warnings.warn("persson: the master curve is used outside the frequencies of its data "
                      "(flag_master_curve_extrapolated).", ExtrapolationWarning, stacklevel=3)
    if bool(np.any(np.asarray(psd_ext.values))):
        warnings.warn("persson: q0/q1 reach beyond the PSD's wavenumbers; it is continued flat below and as the power "
                      "law of its last decade above (flag_psd_extrapolated).", ExtrapolationWarning, stacklevel=3)
    return ds


def compare_theories(dik_result, persson_result, velocities=(1e-5, 1e-3, 3e-2)) -> xr.Dataset:
    """DIK and Persson side by side at a few velocities (for the demo table).

    Parameters
    ----------
    dik_result : xarray.Dataset
        :func:`fricxr.friction.simulate` output (``mu_hys``, ``contact_area_ratio``).
    persson_result : xarray.Dataset
        :func:`persson` output (``mu_visc``, ``contact_area_ratio``).
    velocities : sequence of float
        Velocities [m/s]; both results are interpolated in log v (within their ranges).

    Returns
    -------
    xarray.Dataset
        ``mu_ratio`` = μ_Hys(DIK)/μ_visc(Persson), ``mu_dik``, ``mu_persson``,
        ``contact_area_dik``, ``contact_area_persson`` over the common case dims and ``velocity``.
    """
    for name, ds, need in (("dik_result", dik_result, ("mu_hys", "contact_area_ratio")),
                           ("persson_result", persson_result, ("mu_visc", "contact_area_ratio"))):
        if not isinstance(ds, xr.Dataset):
            raise FricxrTypeError(f"compare_theories: {name} must be a Dataset, got {type(ds).__name__}.")
        for k in need:
            if k not in ds:
                raise SchemaError(f"compare_theories: {name} lacks {k!r}.")
        if "velocity" not in ds.dims:
            raise SchemaError(f"compare_theories: {name} has no 'velocity' dimension.")
    vel = np.asarray(velocities, float)
    schema.check_parameter("velocity", vel, what="compare_theories")

    def at(da):
        lv = np.log(da["velocity"])
        lo, hi = float(lv.min()), float(lv.max())
        if np.any((np.log(vel) < lo - 1e-9) | (np.log(vel) > hi + 1e-9)):
            raise ModelError(f"compare_theories: velocities {vel} leave the result's range "
                             f"[{math.exp(lo):.3g}, {math.exp(hi):.3g}] m/s.")
        out = da.assign_coords(log_v=("velocity", lv.values)).swap_dims(velocity="log_v").drop_vars("velocity")
        out = out.interp(log_v=np.log(vel)).rename(log_v="velocity")
        return out.assign_coords(velocity=("velocity", vel, {"units": "m/s", "long_name": "sliding velocity"}))

    def clean(da):
        return da.drop_vars([k for k in da.coords if k not in da.dims and k not in ("sample",)])

    mu_d, mu_p = clean(at(dik_result["mu_hys"])), clean(at(persson_result["mu_visc"]))
    a_d, a_p = clean(at(dik_result["contact_area_ratio"])), clean(at(persson_result["contact_area_ratio"]))
    out = xr.Dataset({
        "mu_dik": mu_d.assign_attrs(units="1", long_name="DIK hysteresis friction mu_hys"),
        "mu_persson": mu_p.assign_attrs(units="1", long_name="Persson viscoelastic friction mu_visc"),
        "mu_ratio": (mu_d / mu_p).assign_attrs(units="1", long_name="mu_hys (DIK) / mu_visc (Persson)"),
        "contact_area_dik": a_d.assign_attrs(units="1", long_name="DIK real contact area ratio A_c/A_0"),
        "contact_area_persson": a_p.assign_attrs(units="1", long_name="Persson contact area ratio P(q1)"),
    })
    return schema.add_provenance(out, "friction.compare_theories", parameters={"velocities": vel.tolist()})
