"""Persson's viscoelastic rubber friction beside the DIK model (THEORY.md §16).

:func:`persson` evaluates Persson's contact theory (area ratio P(q) from the
diffusion-like G(q)) and his hysteresis friction μ over every broadcast
dimension of the material (``filler``), the surface PSD (``substrate``),
velocity, pressure and temperature.  The numerics live in
:mod:`fricxr.friction.persson.kernel`; the surface side (PSD on the grid, q1
from an rms slope) in :mod:`fricxr.friction.contact.psd`.  :func:`~fricxr.friction.compare_theories`
puts a DIK simulation and a Persson result side by side at a few velocities.

The material enters as given (a tabulated master curve by monotone log-log
interpolation, :mod:`fricxr.friction.material.tabulated`) or as a Prony series.  The
shift ln a_T enters only through ω = q v a_T in the lookup of the angular
tables, so the flash temperature T(q, v) of :mod:`fricxr.friction.persson.flash`
is an ln a_T over (case, ``wavenumber``); strain softening
(:mod:`fricxr.friction.persson.strain_softening`) scales E′ and E″ per wavenumber.
All cases are evaluated flattened, rows × wavenumber nodes.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from ... import schema
from ...errors import ModelError
from . import flash as _pf
from . import kernel as _pk
from ..material.inputs import as_parameter, as_pressure, as_velocity, check_aligned, resolve_material
from ..material.tables import modulus_table
from .options import PerssonOptions
from ..options import resolve_options
from .flags import PERSSON_FLAGS, _attach_flags, _flag_conditions, _material_deviation
from ..contact.psd import areal_psd_of, psd_on_grid, q1_for_slope

__all__ = ["persson", "PERSSON_FLAGS"]

#: Numerical defaults (THEORY.md §16.4; held in :class:`~fricxr.friction.persson.options.PerssonOptions`);

#: passes of the flash-temperature fixed point a call typically makes (measured 5-12 over 1e-5 ... 30 m/s):
#: its look-ups count this many times when choosing the compiled loop
FLASH_PASSES = 8


def _labelled(da, name):
    """Give a 1-D DataArray over ``name`` without a coordinate its (SI) values as coordinate."""
    if da.dims == (name,) and name not in da.coords:
        da = da.assign_coords({name: (name, da.values, {"units": schema.VARIABLES[name][0]})})
    return da


def _angular_tables(material, s_lo, s_hi, nu, options, split):
    """Modulus table over the frequencies needed, the Φ tables per compound and the row index DataArray."""
    numerics = options.numerics()
    rng = (math.floor((s_lo + math.log(_pk.X_MIN)) / math.log(10)) - 1.0, math.ceil(s_hi / math.log(10)) + 1.0)
    table = modulus_table(material, log10_range=rng, per_decade=numerics["modulus_per_decade"],
                          smoothing=options.material_smoothing)
    shear = material.attrs.get("deformation", "shear") == "shear"
    ln_factor = math.log(2.0 * (1.0 + nu) / table.attrs["deformation_factor"]) if shear else 0.0
    mdims = [d for d in table["ln_abs_modulus"].dims if d != "omega_node"]
    shape = [table.sizes[d] for d in mdims]
    R = int(np.prod(shape, dtype=np.int64)) if mdims else 1
    ln_abs = table["ln_abs_modulus"].transpose(*mdims, "omega_node").values.reshape(R, -1)
    ln_loss = table["ln_loss_modulus"].transpose(*mdims, "omega_node").values.reshape(R, -1)
    tabs = _pk.phi_tables(ln_abs, ln_loss, table.attrs["ln_omega0"], table.attrs["ln_omega_step"], s_lo, s_hi,
                          per_decade=numerics["table_per_decade"], n_angle=numerics["angle_nodes"],
                          angle_per_decade=numerics["angle_per_decade"], ln_factor=ln_factor, split=split)
    rows = xr.DataArray(np.arange(R).reshape(shape), dims=mdims,
                        coords={k: table[k] for k in table["ln_abs_modulus"].coords if k != "omega_node"
                                and set(table[k].dims) <= set(mdims)})
    return table, tabs, rows


def _shift_function(material, shifts, options):
    """ln a_T(T) [T in degC] for the flash temperature: the shift table (linear beyond it) or WLF."""
    reference = float(material.attrs.get("reference_temperature", np.nan))
    if not np.isfinite(reference):
        raise ModelError("persson: flash_temperature needs the material's reference temperature "
                         "(attrs['reference_temperature'] [degC]) to shift the moduli to the heated temperature.")
    if material.attrs.get("shift_source") == "shift table":
        from ..material.inputs import _shift_table

        ds = shifts if isinstance(shifts, xr.Dataset) else shifts.to_dataset(name=shifts.name or "log_aT")
        tt = np.asarray(schema.conform(ds, "shifts")["temperature"].values, float)
        grid = np.linspace(np.nanmin(tt), np.nanmax(tt), 401)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            la, _ = _shift_table(shifts, xr.DataArray(grid, dims="t"), reference, "persson", 2)
        la = np.asarray(la.values, float) * math.log(10.0)
        lo_slope, hi_slope = (la[1] - la[0]) / (grid[1] - grid[0]), (la[-1] - la[-2]) / (grid[-1] - grid[-2])

        def table_shift(T):
            out = np.interp(T, grid, la)
            out = np.where(T > grid[-1], la[-1] + hi_slope * (T - grid[-1]), out)
            return np.where(T < grid[0], la[0] + lo_slope * (T - grid[0]), out)

        table_shift.temperature_range = (float(grid[0]), float(grid[-1]))   # beyond it: flagged (persson_flags)
        return table_shift, "shift table (linear in T beyond it)"
    from ...dma.laws import wlf_log_aT

    C1 = float(material.attrs.get("wlf_C1", options.wlf[0]))
    C2 = float(material.attrs.get("wlf_C2", options.wlf[1]))
    return (lambda T: math.log(10.0) * wlf_log_aT(T, C1, C2, reference)), f"WLF (C1 = {C1:g}, C2 = {C2:g} K)"


def _softening(table, qc4, half):
    """Scale strain ε(q) = ½ h'_rms(q) and f, g of E', E'' over (PSD dims, qnode); whether ε leaves the data."""
    from .strain_softening import scale_strain, softening_factors

    eps = xr.apply_ufunc(scale_strain, qc4, kwargs=dict(half=half), input_core_dims=[["qnode"]],
                         output_core_dims=[["qnode"]])
    f, g = softening_factors(table, eps.values)
    beyond = eps.max("qnode") > float(table["strain"].values[-1])
    return eps.copy(data=f), eps.copy(data=g), beyond


class _Cases:
    """Every input broadcast over the case dims and flattened to rows (P) × wavenumber nodes (N)."""

    def __init__(self, qc4, rows, v, ln_aT, p, T0, extra):
        parts = xr.broadcast(qc4.isel(qnode=0, drop=True), rows, v, ln_aT, p, T0, *extra)
        self.template = parts[0]
        self.dims, self.shape = parts[0].dims, parts[0].shape
        self.P = int(np.prod(self.shape, dtype=np.int64))

    def flat(self, da):
        """(P,) values of a DataArray without ``qnode``, (P, N) with it (numpy broadcasting)."""
        own = [d for d in self.dims if d in da.dims]
        core = ["qnode"] if "qnode" in da.dims else []
        arr = np.asarray(da.transpose(*own, *core).values)
        lead = [self.shape[i] if d in own else 1 for i, d in enumerate(self.dims)]
        arr = np.broadcast_to(arr.reshape(lead + list(arr.shape[len(own):])), self.shape + arr.shape[len(own):])
        return np.ascontiguousarray(arr.reshape((self.P, -1) if core else (self.P,)))

    def wrap(self, arr, core=None):
        """A DataArray over the case dims (and ``core``) of (P,) or (P, K) values."""
        dims = self.dims + ((core,) if core else ())
        shape = self.shape + ((arr.shape[-1],) if core else ())
        return xr.DataArray(arr.reshape(shape), dims=dims, coords=self.template.coords)


def _velocity_groups(cases):
    """(P,) group id of the flattened cases: the same for rows that differ only in ``velocity`` (None without it)."""
    if "velocity" not in cases.dims:
        return None
    index = np.indices(cases.shape)
    index[cases.dims.index("velocity")] = 0
    return np.ravel_multi_index(tuple(index), cases.shape).ravel()


def _evaluate(cases, qc4, rows, lq, half, lv, la0, T0, e_s, sigma0, tabs, soft, options, gamma, ln_aT_of):
    """G, P, running μ at the edges, the node shift ln a_T and the flash diagnostics (flattened)."""
    s0, hs = tabs[0], tabs[1]

    # the flash temperature looks the moduli up once per pass: counted in the compiled-or-numpy choice
    repeats = FLASH_PASSES if options.flash_temperature else 1

    def moduli(sel, s):
        r = rows[sel]
        if soft is None:
            return tuple(_pk.lookup_many([tabs[3], tabs[2]], r, s, s0, hs, repeats=repeats))
        f, g = soft[0][sel], soft[1][sel]
        t4, t5, t2 = _pk.lookup_many([tabs[4], tabs[5], tabs[2]], r, s, s0, hs, repeats=repeats)
        return f * f * t4 + g * g * t5, g * t2

    if options.flash_temperature:
        flash = _pf.flash_solve(
            qc4=qc4, lq=lq, half=half, ln_v=lv, T0=T0, e_s=e_s, sigma0=sigma0, moduli=moduli, ln_aT_of=ln_aT_of,
            conductivity=options.thermal_conductivity, diffusivity=options.diffusivity, gamma=gamma,
            tol=options.flash_tolerance, max_iter=options.flash_max_iterations, max_rise=options.flash_max_rise,
            groups=_velocity_groups(cases))
        s = lq[None, :] + lv[:, None] + ln_aT_of(flash["T_nodes"])
        flash["shift_range"] = getattr(ln_aT_of, "temperature_range", None)
        return flash["G"], flash["P"], flash["mu_q"], s, flash
    s = lq[None, :] + lv[:, None] + la0[:, None]
    phi_g, phi_mu = moduli(np.arange(cases.P), s)
    G, P, mu_q, _ = _pk.persson_integrals(qc4, phi_g, phi_mu, half, e_s, gamma=gamma)
    return G, P, mu_q, s, {}


def persson(material, psd, velocity, pressure, *, temperature=None, shifts=None, q0=None, q1=None, detail=False,
            options=None, **overrides) -> xr.Dataset:
    """Persson's viscoelastic friction μ and contact area P(q1) (THEORY.md §16.2, §16.3).

    μ = ½ ∫_{q0}^{q1} q³ C(q) P(q) ∫_0^{2π} cos φ Im E(q v cos φ) dφ / ((1 − ν²) σ0) dq,
    P(q) = erf(1/(2√G(q))),
    G(q) = ⅛ ∫_{q0}^{q} q'³ C(q') ∫_0^{2π} |E(q' v cos φ)/((1 − ν²) σ0)|² dφ dq'.

    Parameters
    ----------
    material : xarray.Dataset
        Tabulated master curve (``storage_modulus``, ``loss_modulus`` over ``frequency``), used
        as given (THEORY.md §16.6), or a Prony Dataset, used as it is (extra dims such as
        ``filler`` broadcast).  Shear moduli are converted to Young's moduli with
        E = 2(1 + ν) G (= 3G for ν = 0.5).  Only the moduli, the reference temperature and
        the deformation are used (DIK parameters such as ``m`` are not checked).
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
        Test (background) temperature [degC]; None uses the material's reference temperature
        (with a DataQualityWarning and ``flag_temperature_assumed``).  Other
        temperatures are shifted by ``shifts`` (a shift table), else by WLF with
        ``wlf=(C1, C2)`` (Ferry constants, default the chapter's) — the rules of
        :func:`fricxr.friction.simulate` (:func:`fricxr.friction.material.inputs.resolve_material`).
    q0, q1 : float, DataArray or str, optional
        Smallest and largest wavenumber of the integrals [1/m]; units attrs and
        strings such as ``"1/mm"`` are converted (default: the
        PSD's first and last with a positive value; beyond them the PSD is continued flat below and
        as the power law of its last decade above, flagged).  q1 controls the
        result when the surface is rough at small scales: report it.
    detail : bool
        Also return P(q) (``contact_area_ratio_q``), G(q) (``persson_G``), the
        running μ(q) (``mu_visc_q``) and, with the flash temperature, T(q)
        (``flash_temperature_q``) over ``wavenumber``.
    options : PerssonOptions or dict, optional
        Model choices and numerics (:class:`~fricxr.friction.persson.options.PerssonOptions`, its
        defaults when None).
    **overrides
        Any field of :class:`~fricxr.friction.persson.options.PerssonOptions` as a keyword, replacing
        the value in ``options`` (an unknown keyword is a ModelError listing the fields):
    gamma : float, optional
        Switch on the literature's correction factor S(q) = γ + (1 − γ) P(q)² in μ
        (γ ≈ 0.5; default None: S = 1, Persson's basic theory).
    poisson : float
        Poisson ratio ν in [0, 0.5] (rubber: 0.5).
    wlf : (float, float)
        Ferry WLF constants (C1, C2 [K]) for a temperature without ``shifts``.
    q_per_decade, angle_nodes, angle_per_decade, table_per_decade, modulus_per_decade : int
        Numerics (THEORY.md §16.4, :mod:`fricxr.friction.persson.kernel`).
    material_representation : {None, 'tabulated', 'prony'}
        None (default): a master curve as given (monotone log-log interpolation), a Prony
        Dataset as it is; 'prony': refit a master curve with ``fricxr.dma.fit_prony``.  The
        result records the representation and its largest deviation from the data at the
        frequencies sampled (``material_deviation``; > 5 %: warning and flag).
    material_smoothing : float, optional
        Robust smoothing width of a tabulated curve [decades] (THEORY.md §16.6; default none).
    q1_from_slope : float, optional
        Target rms slope h'_rms(q1) [1] (e.g. 1.0): q1 is solved per surface on the PSD
        (ModelError if the PSD cannot reach it; not together with ``q1``).
    flash_temperature : bool
        Self-consistent flash temperature T(q, v) (THEORY.md §16.7; default False).
    thermal_conductivity, density, heat_capacity : float
        κ [W/(m K)], ρ [kg/m^3], c [J/(kg K)] of the rubber (defaults for filled SBR: 0.25, 1150, 1600).
    flash_tolerance, flash_max_iterations, flash_max_rise : float, int, float
        Fixed-point tolerance [K], iteration cap, cap of the rise [K].
    strain_softening : xarray.Dataset, optional
        f(ε), g(ε) over ``strain`` (THEORY.md §16.8; e.g.
        :func:`fricxr.friction.persson.strain_softening.kraus_softening`); default None: off.

    Returns
    -------
    xarray.Dataset
        ``mu_visc`` [1], ``contact_area_ratio`` P(q1) [1], ``rms_slope`` h'_rms up to
        q1 [1], ``material_deviation`` [1], ``persson_flags`` (bit mask, :data:`PERSSON_FLAGS`) with ``flag_<name>`` booleans
        (:data:`PERSSON_FLAGS`), over the broadcast dims; with the flash temperature also
        ``flash_temperature`` T(q1) and ``flash_temperature_mean`` (dissipation-weighted) [degC]
        and ``frictional_power`` σ0 v μ [W/m^2]; with ``q1_from_slope`` the ``q1`` per surface;
        options and conventions in attrs.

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
    mat = resolve_material(material, temperature, shifts, wlf=options.wlf, what="persson",
                           representation=options.material_representation, check_dik=False)
    ln_aT = mat["log_aT"].drop_attrs() * math.log(10.0)
    mat = mat.drop_vars("log_aT")
    t_info = {k: mat.attrs[k] for k in ("test_temperature_source", "shift_source", "wlf_C1", "wlf_C2", "shift_law",
                                        "flag_default_shift_law", "shift_law_note") if k in mat.attrs}
    v = _labelled(as_velocity(velocity, what="persson"), "velocity")
    p = _labelled(as_pressure(pressure, what="persson"), "pressure")
    c, psd_note = areal_psd_of(psd)
    c, v, p = c.compute(), v.compute(), p.compute()      # small inputs: dask-chunked ones are loaded here
    check_aligned({"psd": c, "velocity": v, "pressure": p, "log_aT": ln_aT}, what="persson")

    qd = c["wavenumber"].values
    valid = np.asarray((np.isfinite(c) & (c > 0)).any([d for d in c.dims if d != "wavenumber"]).values)
    if valid.sum() < 3:
        raise ModelError("persson: the PSD has fewer than 3 positive values.")
    lo = float(qd[valid][0]) if q0 is None else schema.check_parameter("wavenumber", q0, what="persson q0", scalar=True)
    q1_case = None
    if options.q1_from_slope is not None:
        if q1 is not None:
            raise ModelError("persson: give q1 or q1_from_slope, not both.")
        q1_case = q1_for_slope(c, lo, options.q1_from_slope)
        hi = float(q1_case.max())
    else:
        hi = float(qd[valid][-1]) if q1 is None else schema.check_parameter("wavenumber", q1, what="persson q1",
                                                                            scalar=True)
    if not hi > lo:
        raise ModelError(f"persson: q1 = {hi:g} must exceed q0 = {lo:g} [1/m].")
    cuts = np.log(qd) if q1_case is None else np.r_[np.log(qd), np.log(np.ravel(q1_case.values))]
    edges, lq, half = _pk.q_grid(np.unique(cuts), math.log(lo), math.log(hi), numerics["q_per_decade"],
                                 _pf.PSD_NODES_MIN_PER_DECADE if options.flash_temperature else None)
    qc4, psd_ext = psd_on_grid(c, lq)
    if q1_case is not None:     # q1 per surface: the edge at which each case ends
        q1_edge = xr.apply_ufunc(lambda x: np.abs(edges - np.log(x)).argmin(), q1_case, vectorize=True)
        psd_ext = psd_ext | (q1_case > qd[valid][-1] * (1 + 1e-9))

    if options.flash_temperature:
        ln_aT_of, flash_shift = _shift_function(mat, shifts, options)
    T0 = (xr.DataArray(float(mat.attrs.get("reference_temperature", np.nan))) if temperature is None
          else as_parameter("temperature", temperature, what="persson"))
    lv = np.log(np.asarray(v.values, float))
    la = np.asarray(ln_aT.values, float)
    la_min = la.min()
    if options.flash_temperature:
        la_min = min(la_min, float(np.min(ln_aT_of(np.asarray(T0.values, float) + options.flash_max_rise))))
    s_lo, s_hi = lq[0] + lv.min() + la_min, lq[-1] + lv.max() + la.max()
    soft = options.strain_softening
    table, tabs, rows = _angular_tables(mat, s_lo, s_hi, nu, options, split=soft is not None)
    extra = []
    if soft is not None:
        f_soft, g_soft, strain_beyond = _softening(soft, qc4, half)
        extra = [strain_beyond]
    cases = _Cases(qc4, rows, v, ln_aT, p, T0, extra)
    fq = cases.flat(qc4)
    sigma0 = cases.flat(p)
    lvf = np.log(cases.flat(v))
    soft_flat = None if soft is None else (cases.flat(f_soft), cases.flat(g_soft))
    G, P, mu_q, s_nodes, flash = _evaluate(
        cases, fq, cases.flat(rows).astype(np.intp), lq, half, lvf, cases.flat(ln_aT), cases.flat(T0).astype(float),
        (1.0 - nu * nu) * sigma0, sigma0, tabs, soft_flat, options, gam,
        ln_aT_of if options.flash_temperature else None)
    slope_edges = np.sqrt(2 * np.pi * xr.apply_ufunc(lambda f: _pk.cumulative_gl(f, half, nodes=False)[1], qc4,
                                                      input_core_dims=[["qnode"]], output_core_dims=[["qedge"]]))
    slope = slope_edges.isel(qedge=-1) if q1_case is None else slope_edges.isel(qedge=q1_edge)
    if q1_case is None:
        idx = np.full(cases.P, edges.size - 1)
    else:
        idx = cases.flat(q1_edge).astype(np.intp)
    at = np.arange(cases.P)
    outs = {"mu_visc": mu_q[at, idx], "contact_area_ratio": P[at, idx]}
    beyond_q1 = edges[None, :] > edges[idx][:, None] + 1e-12
    for arr in (G, P, mu_q):
        arr[beyond_q1] = np.nan
    ds = xr.Dataset({
        "mu_visc": schema.set_attrs(cases.wrap(outs["mu_visc"]), "mu_visc"),
        "contact_area_ratio": schema.set_attrs(cases.wrap(outs["contact_area_ratio"]), "contact_area_ratio",
                                               note="P(q1) of Persson's contact theory"),
        "rms_slope": slope.assign_attrs(units="1", long_name="rms slope of the surface up to q1")})
    qcoord = {"wavenumber": ("wavenumber", np.exp(edges), {"units": "1/m", "long_name": "wavenumber"})}
    if flash:
        t_q1 = flash["T_edges"][at, idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            t_mean = np.where(outs["mu_visc"] > 0, flash["weighted"][at, idx] / outs["mu_visc"], t_q1)
        ds["flash_temperature"] = cases.wrap(t_q1).assign_attrs(
            units="degC", long_name="flash temperature T(q1) of the smallest contact spots")
        ds["flash_temperature_mean"] = cases.wrap(t_mean).assign_attrs(
            units="degC", long_name="temperature of the rubber weighted by the dissipation dmu(q)")
        ds["frictional_power"] = cases.wrap(sigma0 * np.exp(lvf) * outs["mu_visc"]).assign_attrs(
            units="W/m^2", long_name="frictional power per nominal area sigma0 v mu_visc")
        if detail:
            T_e = flash["T_edges"].copy()
            T_e[beyond_q1] = np.nan
            ds["flash_temperature_q"] = cases.wrap(T_e, "wavenumber").assign_coords(qcoord).assign_attrs(
                units="degC", long_name="T(q): temperature of the contact spots at magnification q")
    if q1_case is not None:
        ds["q1"] = q1_case.assign_attrs(units="1/m", long_name=f"q1 at which h'_rms = {options.q1_from_slope:g}")
    deviation = _material_deviation(mat, table, s_nodes, lq, edges, idx)
    ds["material_deviation"] = deviation
    bits = _flag_conditions(ds, psd_ext, s_nodes, lq, edges, idx, table, cases, flash,
                            strain_beyond if soft is not None else None, deviation)
    ds = _attach_flags(ds, bits, temperature is None, mat.attrs.get("material_representation"))
    if detail:
        for name, arr, lname in (("contact_area_ratio_q", P, "P(q): contact area ratio at magnification q"),
                                 ("persson_G", G, "G(q) of Persson's contact theory"),
                                 ("mu_visc_q", mu_q, "mu_visc from the wavenumbers up to q")):
            ds[name] = cases.wrap(arr, "wavenumber").assign_coords(qcoord).assign_attrs(units="1", long_name=lname)
    order = [d for d in ("filler", "substrate", "temperature", "pressure", "velocity") if d in ds.dims]
    ds = schema.annotate(ds.transpose(*order, ...))
    shear = mat.attrs.get("deformation", "shear") == "shear"
    ds.attrs.update({
        "model": "Persson viscoelastic friction (Persson 2001, 2006), THEORY.md section 16",
        "modulus_conversion": f"E = 2(1 + nu) G = {2 * (1 + nu):g} G" if shear else "tensile (E) as given",
        "poisson": nu, "q0": lo, "q1": hi if q1_case is None else "per surface (variable q1)", "psd": psd_note,
        "area_correction": "none (S = 1)" if gam is None else f"S(q) = {gam:g} + {1 - gam:g} P(q)^2",
        "reference_temperature": float(mat.attrs.get("reference_temperature", np.nan)),
        **t_info,
        "material_representation": _representation_label(mat, options),
        "material_deviation_max": float(np.nanmax(deviation.values)) if np.isfinite(deviation.values).any()
        else "not known (a Prony Dataset without its data)",
        "flash_temperature": "not included (isothermal)" if not flash else
        f"self-consistent T(q, v) (THEORY.md 16.7), shift {flash_shift}, kappa = {options.thermal_conductivity:g} "
        f"W/(m K), rho = {options.density:g} kg/m^3, c = {options.heat_capacity:g} J/(kg K), "
        f"{flash['iterations']} iteration(s)",
        "strain_softening": "off" if soft is None else "E' f(eps), E'' g(eps) with eps(q) = h'_rms(q)/2 "
        "(THEORY.md 16.8)",
        "contact_area_ratio_note": "P(q1) = A(q1)/A0, Persson's contact theory (THEORY.md 16.2)",
    })
    return schema.add_provenance(ds, "friction.persson", parameters={**options.record(), "q0": lo, "q1": hi, **t_info})



def _representation_label(mat, options):
    label = mat.attrs.get("material_representation", "prony (as given)")
    if label == "tabulated":
        smooth = options.material_smoothing
        label = ("tabulated: PCHIP of ln E', ln E'' over ln omega, power-law continuation of the end decades "
                 "(THEORY.md 16.6); " + ("no smoothing" if smooth is None else f"robust smoothing {smooth:g} decades"))
    return label
