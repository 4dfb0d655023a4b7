"""Flags, warnings and the material-deviation record of :func:`fricxr.friction.persson` (THEORY.md §16.3, §16.6)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from ...errors import DataQualityWarning, ExtrapolationWarning
from ...flags import Flags
from ...ranges import MU_BOUND
from ..material.tabulated import DEVIATION_LIMIT, is_tabulated, representation_deviation

__all__ = ["PERSSON_FLAGS", "TINY_CONTACT", "LARGE_SLOPE"]

#: Flag table of :func:`persson` (bit i = 1 << i).
PERSSON_FLAGS = Flags("persson_flags", "Persson model flags", [
    "psd_extrapolated",            # q0 or q1 beyond the PSD's wavenumbers (power-law continuation)
    "master_curve_extrapolated",   # q v a_T outside the material's measured (reduced) frequencies
    "contact_area_tiny",           # P(q1) < 1e-4: result hinges on the large-q spectrum and q1
    "rms_slope_large",             # h'_rms(q1) > 1.3: beyond the small-slope theory
    "temperature_assumed",         # no temperature given: material's reference temperature used
    "material_deviates",           # the material representation departs > 5 % from the data it sampled
    "flash_not_converged",         # the flash-temperature iteration hit its cap
    "flash_rise_capped",           # a flash-temperature rise reached flash_max_rise
    "strain_beyond_softening",     # the scale strain exceeds the strains of the softening input
    "mu_above_bound",              # mu_visc > ranges.MU_BOUND or not finite: beyond a friction coefficient
    "contact_area_above_one",      # P(q1) > 1 or not finite: outside the contact theory
    "flash_beyond_shift_table",    # heated contact spots leave the temperatures of the shift table (a_T continued)
])

TINY_CONTACT = 1e-4
LARGE_SLOPE = 1.3


def _material_deviation(mat, table, s_nodes, lq, edges, idx):
    """Largest deviation of the representation from the data at the frequencies the model sampled."""
    valid = lq[None, :] <= edges[idx][:, None] + 1e-12
    s_min, s_max = float(np.min(np.where(valid, s_nodes, np.inf))), float(np.max(np.where(valid, s_nodes, -np.inf)))
    omega = (math.exp(s_min) * 0.1, math.exp(s_max))     # cos(phi) down to 0.1 carries the angular weight
    data = None
    if is_tabulated(mat):
        data = mat
    elif "measured_storage_modulus" in mat:
        data = xr.Dataset({"storage_modulus": mat["measured_storage_modulus"],
                           "loss_modulus": mat["measured_loss_modulus"]})
    if data is None:
        mdims = [d for d in table["ln_abs_modulus"].dims if d != "omega_node"]
        dev = xr.full_like(table["ln_abs_modulus"].isel(omega_node=0, drop=True), np.nan)
        dev = dev.drop_vars([k for k in dev.coords if k not in mdims])
    else:
        dev = representation_deviation(table, data, omega)
    return dev.assign_attrs(units="1", long_name="largest relative deviation of E' or E'' of the material "
                            "representation from the data at the frequencies sampled",
                            frequency_range_sampled=[omega[0] / (2 * math.pi), omega[1] / (2 * math.pi)])


def _flag_conditions(ds, psd_ext, s_nodes, lq, edges, idx, table, cases, flash, strain_beyond, deviation):
    fmin = float(table.attrs.get("frequency_min", 0.0) or 0.0)
    fmax = float(table.attrs.get("frequency_max", np.inf))
    valid = lq[None, :] <= edges[idx][:, None] + 1e-12
    lo_w = np.min(np.where(valid, s_nodes, np.inf), axis=1)
    hi_w = np.max(np.where(valid, s_nodes, -np.inf), axis=1)
    # the integration edges lie 1/2 panel beyond the outer nodes: extend by that half panel
    lo_w, hi_w = lo_w - (lq[0] - edges[0]), hi_w + (edges[idx] - lq[np.minimum(3 * idx - 1, lq.size - 1)])
    mc = (np.exp(lo_w) < 2 * np.pi * fmin * (1 - 1e-9)) | (np.exp(hi_w) > 2 * np.pi * fmax * (1 + 1e-9))
    bits = {"psd_extrapolated": psd_ext, "master_curve_extrapolated": cases.wrap(mc),
            "contact_area_tiny": ds["contact_area_ratio"] < TINY_CONTACT,
            "rms_slope_large": ds["rms_slope"] > LARGE_SLOPE,
            "material_deviates": deviation.fillna(0.0) > DEVIATION_LIMIT,
            "mu_above_bound": (ds["mu_visc"] > MU_BOUND) | ~np.isfinite(ds["mu_visc"]),
            "contact_area_above_one": (ds["contact_area_ratio"] > 1.0) | ~np.isfinite(ds["contact_area_ratio"])}
    if flash:
        bits["flash_not_converged"] = cases.wrap(~flash["converged"])
        if flash.get("shift_range") is not None:
            lo, hi = flash["shift_range"]
            t = np.where(np.isfinite(flash["T_nodes"]), flash["T_nodes"], 0.5 * (lo + hi))   # the temperatures shifted to
            bits["flash_beyond_shift_table"] = cases.wrap(np.any((t > hi + 1e-9) | (t < lo - 1e-9), axis=1))
        bits["flash_rise_capped"] = cases.wrap(flash["capped"])
    if strain_beyond is not None:
        bits["strain_beyond_softening"] = strain_beyond
    return bits


_WARNINGS = {
    "master_curve_extrapolated": ("the master curve is used outside the frequencies of its data "
                                  "(flag_master_curve_extrapolated)", ExtrapolationWarning),
    "psd_extrapolated": ("q0/q1 reach beyond the PSD's wavenumbers; it is continued flat below and as the power "
                         "law of its last decade above (flag_psd_extrapolated)", ExtrapolationWarning),
    "material_deviates": (f"the material representation departs by more than {DEVIATION_LIMIT:.0%} from the "
                          "master curve's data at the frequencies sampled (flag_material_deviates; see "
                          "material_deviation); use material_representation='tabulated'", DataQualityWarning),
    "flash_not_converged": ("the flash-temperature iteration did not converge (flag_flash_not_converged); raise "
                            "flash_max_iterations", DataQualityWarning),
    "flash_rise_capped": ("flash-temperature rises reached flash_max_rise (flag_flash_rise_capped): far outside "
                          "the data of any master curve", ExtrapolationWarning),
    "flash_beyond_shift_table": ("the flash temperature of the contact spots leaves the temperatures of the shift "
                                 "table, where a_T is continued linearly (flag_flash_beyond_shift_table); an "
                                 "isothermal call there is refused: give a table reaching those temperatures, or "
                                 "WLF constants", ExtrapolationWarning),
    "strain_beyond_softening": ("the strain of the scales exceeds the strains of the softening input; its last "
                                "factors are held (flag_strain_beyond_softening)", ExtrapolationWarning),
    "mu_above_bound": (f"mu_visc > {MU_BOUND:g} (or not finite) (flag_mu_above_bound): beyond a physical result; "
                       "check the PSD's units and range (q1), the pressure and the material", ExtrapolationWarning),
    "contact_area_above_one": ("P(q1) > 1 (or not finite) (flag_contact_area_above_one): beyond a physical result; "
                               "check the PSD's units and range (q1), the pressure and the material",
                               ExtrapolationWarning),
}


#: the advice of material_deviates when the tabulated curve is already in use (never advise what is in use)
TABULATED_ADVICE = ("the tabulated curve is in use: lower or drop material_smoothing, or check the scatter between "
                    "the master curve's segments")


def _attach_flags(ds, bits, assumed, representation=None):
    dims = ds["mu_visc"].dims
    total = np.zeros(ds["mu_visc"].shape, dtype=np.int32)
    for name, cond in bits.items():
        own = [d for d in dims if d in cond.dims]
        arr = np.asarray(cond.transpose(*own).values).reshape([ds.sizes[d] if d in own else 1 for d in dims])
        total |= np.where(arr, np.int32(PERSSON_FLAGS.bit(name)), np.int32(0))
    if assumed:
        total |= PERSSON_FLAGS.bit("temperature_assumed")
    ds = PERSSON_FLAGS.attach(ds, xr.DataArray(total, dims=dims, coords=ds["mu_visc"].coords))
    for name, (text, category) in _WARNINGS.items():
        if name == "material_deviates" and representation == "tabulated":
            text = text.replace("use material_representation='tabulated'", TABULATED_ADVICE)
        if name in bits and bool(np.any(np.asarray(bits[name].values))):
            warnings.warn(f"persson: {text}.", category, stacklevel=3)
    return ds
