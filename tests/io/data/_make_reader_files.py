"""Writes the synthetic instrument files of tests/io/test_names_units.py and test_dma_files.py (run once by hand).

Every number is computed from the closed forms below, so the tests can check the reading against
them: a twelve-element generalized Maxwell solid (MPa, s) shifted by WLF (C1 = 8.86, C2 = 101.6 K,
Tref = 0 degC), and simple line profiles / PSDs / friction tables.
"""

import math
from pathlib import Path

HERE = Path(__file__).parent
E_INF = 3.0                                                           # MPa
ELEMENTS = tuple((10.0 * 10 ** (-0.25 * k), 10.0 ** k) for k in range(-9, 3))   # (MPa, s)
C1, C2, TREF = 8.86, 101.6, 0.0


def log_at(t):
    return -C1 * (t - TREF) / (C2 + t - TREF)


def moduli(f, t):
    """E', E'' [MPa] at frequency f [Hz] and temperature t [degC]."""
    w = 2 * math.pi * f * 10 ** log_at(t)
    e1 = E_INF + sum(e * (w * tau) ** 2 / (1 + (w * tau) ** 2) for e, tau in ELEMENTS)
    e2 = sum(e * w * tau / (1 + (w * tau) ** 2) for e, tau in ELEMENTS)
    return e1, e2


FREQS = [0.1 * 10 ** (k / 3) for k in range(10)]          # 0.1 ... 100 Hz


def gabo(path, t_set, offset=0.0, freqs=FREQS):
    """A GABO/Eplexor-style ASCII export of one isotherm (tab separated, Latin-1, units row, footer)."""
    lines = ["Eplexor ASCII export", f"Sample:\tJAL03-01", f"Program:\tfrequency sweep {t_set:g} °C",
             "\t".join(["Index", "Ts", "t", "f", "F", "x", "Phase", "Tr", "E'", 'E"', "E*", "tan_delta"]),
             "\t".join(["", "[°C]", "[s]", "[Hz]", "[N]", "[mm]", "[°]", "[°C]", "[MPa]", "[MPa]", "[MPa]", "[-]"])]
    for i, f in enumerate(freqs):
        e1, e2 = moduli(f, t_set)
        tr = t_set + offset + 0.1 * ((-1) ** i)
        lines.append("\t".join([str(i + 1), f"{t_set:.1f}", f"{60.0 * i + 12.5:.1f}", f"{f:.6g}", "2.5", "0.0123",
                                f"{math.degrees(math.atan2(e2, e1)):.5f}", f"{tr:.2f}", f"{e1:.8g}", f"{e2:.8g}",
                                f"{math.hypot(e1, e2):.8g}", f"{e2 / e1:.8g}"]))
    lines.append(f"]5[JAL03-01_Freq0.1-100_")
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("latin-1"))


def main():
    for t in (-20.0, -10.0, 0.0, 10.0, 20.0):
        freqs = FREQS if t != 10.0 else FREQS[:-1]          # one isotherm misses 100 Hz: a ragged grid
        gabo(HERE / "gabo" / f"T{int(t):+d}.txt", t, freqs=freqs)
    gabo(HERE / "gabo_offset_T40.txt", 40.0, offset=19.0)
    # Anton Paar RheoCompass-like single interval: UTF-16 LE without BOM, tab separated, decimal commas
    rows = ["Project:\tcompound A", "Test:\tfrequency sweep 0 °C", "Result:\tinterval 1", "",
            "Point No.\tInterval Time\tTemperature\tAngular Frequency\tStorage Modulus\tLoss Modulus",
            "\t[s]\t[°C]\t[rad/s]\t[Pa]\t[Pa]"]
    for i, f in enumerate(FREQS[:6]):
        e1, e2 = moduli(f, 0.0)
        rows.append("\t".join([str(i + 1), f"{10.0 * i:.1f}", "0,02", f"{2 * math.pi * f:.8g}", f"{e1 * 1e6:.9g}",
                               f"{e2 * 1e6:.9g}"]).replace(".", ","))
    (HERE / "rheocompass_T0.txt").write_bytes(("\r\n".join(rows) + "\r\n").encode("utf-16-le"))
    # RepTate-style .osc (G' G" in Pa, rad/s, a parameter line)
    rows = ["T=10;Mw=94.9;label=A", "Freq\tG'\tG\"\tTemp\tStrain", "rad/s\tPa\tPa\t°C\t%"]
    for f in FREQS[:5]:
        e1, e2 = moduli(f, 10.0)
        rows.append(f"{2 * math.pi * f:.8g}\t{e1 * 1e6 / 3:.9g}\t{e2 * 1e6 / 3:.9g}\t10.02\t0.97")
    (HERE / "reptate_T10.osc").write_text("\n".join(rows) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
