"""Write ``polyisoprene_ragged.csv``: 11 isotherms of a polyisoprene-like compound, one frequency grid each.

Truth (see SOURCE.md): the generalized-Maxwell material ``synthetic_compound(modulus_ratio=500, m=0.55,
equilibrium_modulus=0.6 MPa, per_decade=10)`` at 0 degC, shifted by WLF C1 = 6.0, C2 = 120 K (Ferry sign,
Tref = 0 degC) and Arrhenius vertical laws log b_T = A (1/T - 1/Tr) with A = 250 K (storage), 400 K (loss);
1 % multiplicative noise (seed 2026).  Run from the repository root:
``PYTHONPATH=$PWD python tests/dma/data/make_ragged.py``.
"""

from pathlib import Path

import numpy as np

from fricxr.dma.laws import arrhenius_log, wlf_log_aT
from fricxr.dma.prony import prony_moduli
from fricxr.dma.synthetic import synthetic_compound

TRUTH = {"C1": 6.0, "C2": 120.0, "reference_temperature": 0.0, "arrhenius_storage": 250.0,
         "arrhenius_loss": 400.0, "modulus_ratio": 500.0, "m": 0.55, "equilibrium_modulus": 0.6e6}
TEMPERATURES = np.arange(-50.0, 51.0, 10.0)


def frequency_grid(rng):
    """A per-isotherm log grid: 8-14 points from 10^-1.3..10^-0.7 to 10^1.5..10^2.0 Hz, random phase."""
    lo, hi = rng.uniform(-1.3, -0.7), rng.uniform(1.5, 2.0)
    return np.logspace(lo, hi, int(rng.integers(8, 15)))


def main(path=Path(__file__).with_name("polyisoprene_ragged.csv")):
    rng = np.random.default_rng(2026)
    t = TRUTH
    rep = synthetic_compound(t["modulus_ratio"], t["m"], t["equilibrium_modulus"], per_decade=10,
                             reference_temperature=t["reference_temperature"])
    rows = ["# polyisoprene-like compound, frequency sweeps at 11 temperatures (synthetic, fricxr test data)",
            "Temperature (°C),Angular frequency (rad/s),G' (MPa),G'' (MPa)"]
    for T in TEMPERATURES:
        f = frequency_grid(rng)
        red = f * 10.0 ** wlf_log_aT(T, t["C1"], t["C2"], t["reference_temperature"])
        s, l = prony_moduli(2 * np.pi * red, rep.relaxation_time.values, rep.relaxation_strength.values,
                            float(rep.equilibrium_modulus))
        s = s * 10.0 ** arrhenius_log(T, t["arrhenius_storage"], t["reference_temperature"])
        l = l * 10.0 ** arrhenius_log(T, t["arrhenius_loss"], t["reference_temperature"])
        s = s * (1 + 0.01 * rng.standard_normal(s.size))
        l = l * (1 + 0.01 * rng.standard_normal(l.size))
        rows += [f"{T:.1f},{2 * np.pi * a:.6g},{b / 1e6:.6g},{c / 1e6:.6g}" for a, b, c in zip(f, s, l)]
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
