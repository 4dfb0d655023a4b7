"""Material input of the friction model: modulus tables from Prony Datasets or tabulated master curves.

The contact mechanics (THEORY.md §4) needs |E*(omega)| and the hysteresis
integral (§5) E''(omega) at many frequencies per velocity.  Both are tabulated
once per compound on a uniform ln(omega) grid from the exact Prony sums (E = 3G
for shear data, A26) and interpolated with 4-point Lagrange cubics in
(ln omega, ln E) — relative interpolation error ~1e-9 at 128 points per decade.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ...errors import FricxrTypeError, ModelError, SchemaError
from ...dma.prony import prony_moduli

__all__ = ["TABLE_LOG10_RANGE", "TABLE_PER_DECADE", "as_prony", "modulus_table"]

TABLE_LOG10_RANGE = (-16.0, 20.0)
TABLE_PER_DECADE = 128
#: from this many (material x Prony term) pairs on, the table is summed by the compiled one-pass loop once
#: numba runs in the process; below (and for a one-off table, below COMPILED_TABLE_TERMS_COLD) by numpy,
#: term after term, with the same operations in the same order (the same bits: the choice never changes a
#: result).  Measured on 5 x 481 terms x 2561 frequencies: 0.028 s by numpy, 0.020 s compiled, so a table
#: pays numba's start (~0.7 s once per process) only from ~200 000 terms on.
COMPILED_TABLE_TERMS = 2000
COMPILED_TABLE_TERMS_COLD = 200_000


def as_prony(material):
    """Return ``material`` as a Prony Dataset (THEORY.md §11.1); tabulated master curves go through fit_prony."""
    if not isinstance(material, xr.Dataset):
        raise FricxrTypeError(f"material: expected an xarray Dataset (Prony representation or master curve), got {type(material).__name__}.")
    if material.attrs.get("representation") == "prony" or "relaxation_strength" in material:
        for name in ("relaxation_strength", "equilibrium_modulus"):
            if name not in material:
                raise SchemaError(f"material: Prony Dataset lacks {name!r}; build it with fricxr.dma.synthetic_compound or fricxr.dma.fit_prony.")
        if "relaxation_time" not in material.coords:
            raise SchemaError("material: Prony Dataset lacks the 'relaxation_time' coordinate [s].")
        if material.attrs.get("deformation") not in ("shear", "tensile"):
            raise SchemaError("material: attrs['deformation'] must be 'shear' (G) or 'tensile' (E).")
        return material
    if "storage_modulus" in material and "frequency" in material.dims:
        from ...dma import fit_prony

        return fit_prony(material)
    raise SchemaError("material: neither a Prony Dataset (relaxation_strength over relaxation_time) nor a master curve "
                      "(storage_modulus, loss_modulus over frequency).")


def _table_kernel(tau, g, ge, factor, log10_range, per_decade):
    lw = _grid(log10_range, per_decade)
    lead = np.broadcast_shapes(g.shape[:-1], ge.shape)
    if tau.ndim == 1:
        from ..options import compiled_pays

        g2 = np.ascontiguousarray(np.broadcast_to(g, lead + g.shape[-1:]).reshape(-1, g.shape[-1]), dtype=float)
        ge2 = np.ascontiguousarray(np.broadcast_to(ge, lead).reshape(-1), dtype=float)
        omega, tau1 = np.exp(lw), np.ascontiguousarray(tau, dtype=float)
        if compiled_pays(g2.size, COMPILED_TABLE_TERMS, COMPILED_TABLE_TERMS_COLD):
            from .._numba import prony_table_nb

            st, lo = prony_table_nb(omega, tau1, g2, ge2)
        else:
            st, lo = _table_by_terms(omega, tau1, g2, ge2)
        storage, loss = st.reshape(lead + lw.shape), lo.reshape(lead + lw.shape)
    else:
        storage, loss = prony_moduli(np.exp(lw), tau, g, ge)
    ln_abs = np.log(factor) + 0.5 * np.log(storage**2 + loss**2)
    ln_loss = np.log(factor) + np.log(np.maximum(loss, 1e-300))
    return ln_abs, ln_loss


def _table_by_terms(omega, tau, g, ge):
    """:func:`~fricxr.friction._numba.prony_table_nb` by numpy, term after term: the same operations in the
    same order (so the same bits), one (materials x frequencies) array per term and no compiler."""
    acc_s = np.zeros((g.shape[0], omega.size))
    acc_l = np.zeros_like(acc_s)
    for i in range(tau.size):
        x = omega * tau[i]
        den = 1.0 / (1.0 + x * x)
        acc_s += g[:, i:i + 1] * (x * x * den)
        acc_l += g[:, i:i + 1] * (x * den)
    return ge[:, None] + acc_s, acc_l


def _grid(log10_range, per_decade):
    lo, hi = log10_range
    k = int(round((hi - lo) * per_decade)) + 1
    return np.linspace(lo, hi, k) * np.log(10.0)


def modulus_table(material: xr.Dataset, *, log10_range=TABLE_LOG10_RANGE, per_decade=TABLE_PER_DECADE,
                  smoothing=None) -> xr.Dataset:
    """Tabulate ln|E*| and ln E'' of a material on a uniform ln(omega) grid.

    Parameters
    ----------
    material : xarray.Dataset
        Prony Dataset (THEORY.md §11.1), or a tabulated master curve in SI, used as given by
        monotone log-log interpolation (:func:`fricxr.friction.material.tabulated.tabulated_table`,
        THEORY.md §16.6); shear moduli are converted E = 3G (A26).
    smoothing : float, optional
        Tabulated master curves only: width of the robust smoothing [decades] (None: as given).
    log10_range : (float, float)
        log10 of the angular-frequency range [rad/s].
    per_decade : int
        Table nodes per decade.

    Returns
    -------
    xarray.Dataset
        ``ln_abs_modulus``, ``ln_loss_modulus`` over (..., ``omega_node``);
        attrs ``ln_omega0``, ``ln_omega_step`` (grid), ``deformation_factor``.
    """
    from .tabulated import is_tabulated, tabulated_table

    if is_tabulated(material):
        return tabulated_table(material, log10_range=log10_range, per_decade=per_decade, smoothing=smoothing)
    material = as_prony(material)
    factor = 3.0 if material.attrs["deformation"] == "shear" else 1.0
    g = material["relaxation_strength"]
    if np.any(g.values < 0) or np.any(~np.isfinite(g.values)):
        raise ModelError("material: relaxation_strength has negative or non-finite values; refit the Prony series.")
    ln_abs, ln_loss = xr.apply_ufunc(
        _table_kernel, material["relaxation_time"], g, material["equilibrium_modulus"],
        kwargs=dict(factor=factor, log10_range=log10_range, per_decade=per_decade),
        input_core_dims=[["relaxation_time"], ["relaxation_time"], []],
        output_core_dims=[["omega_node"], ["omega_node"]],
    )
    lw = _grid(log10_range, per_decade)
    out = xr.Dataset({"ln_abs_modulus": ln_abs, "ln_loss_modulus": ln_loss})
    out.attrs.update(ln_omega0=float(lw[0]), ln_omega_step=float(lw[1] - lw[0]), deformation_factor=factor,
                     deformation=material.attrs["deformation"],
                     frequency_min=float(material.attrs.get("frequency_min", 0.0)),
                     frequency_max=float(material.attrs.get("frequency_max", np.inf)),
                     reference_temperature=float(material.attrs.get("reference_temperature", np.nan)),
                     representation="prony")
    return out

