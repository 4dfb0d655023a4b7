"""Helpers for the DMA tests: synthetic sweeps of a known material and shift laws."""

from __future__ import annotations

import numpy as np

from fricxr import constructors, schema
from fricxr.dma.laws import arrhenius_log, wlf_log_aT
from fricxr.dma.prony import prony_moduli
from fricxr.dma.synthetic import synthetic_compound



def material(modulus_ratio=300.0, m=0.6, ge=1e6):
    """SBR-like Prony material of THEORY.md §11.2 at 20 degC."""
    return synthetic_compound(modulus_ratio, m, ge, per_decade=10)


def synthetic_sweeps(temperature, *, C1=3.85, C2=91.2, tref=20.0, arrhenius=(0.0, 0.0), noise=0.01, seed=0,
                     frequency=None, rep=None):
    """Isotherms of a generalized-Maxwell material shifted by a known WLF (and Arrhenius vertical) law.

    G_meas(f, T) = b_T G_ref(a_T f), log b_T = A (1/T - 1/Tr) for storage and loss separately.
    """
    temperature = np.asarray(temperature, dtype=float)
    frequency = np.logspace(-1, 2, 16) if frequency is None else np.asarray(frequency, float)
    rep = material() if rep is None else rep
    la = wlf_log_aT(temperature, C1, C2, tref)
    red = frequency[None, :] * 10.0 ** la[:, None]
    s, l = prony_moduli(2 * np.pi * red, rep.relaxation_time.values, rep.relaxation_strength.values,
                        float(rep.equilibrium_modulus))
    s = s * 10.0 ** arrhenius_log(temperature, arrhenius[0], tref)[:, None]
    l = l * 10.0 ** arrhenius_log(temperature, arrhenius[1], tref)[:, None]
    rng = np.random.default_rng(seed)
    s = s * (1 + noise * rng.standard_normal(s.shape))
    l = l * (1 + noise * rng.standard_normal(l.shape))
    return constructors.dma_sweep_dataset(temperature, frequency, s, l), la
