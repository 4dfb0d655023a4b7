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
    # only the measured temperature (Tr) exported: the isotherm is the file's one sweep
    rows = (HERE / "gabo" / "T-10.txt").read_bytes().decode("latin-1").split("\r\n")
    rows = ["\t".join(c for j, c in enumerate(r.split("\t")) if j != 1) if 3 <= i < len(rows) - 2 else r
            for i, r in enumerate(rows)]
    (HERE / "gabo_tr_only_T-10.txt").write_bytes("\r\n".join(rows).encode("latin-1"))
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


# ---------------------------------------------------------------- units in names, encodings, friction, PSD
X = [i * 0.5 for i in range(40)]                            # positions in the file's unit
Z = [round(((i * 7) % 11 - 5) * 0.1, 3) for i in range(40)]  # heights in the file's unit


def profile_rows(sep=","):
    return "".join(f"{x:g}{sep}{z:g}\n" for x, z in zip(X, Z))


def names_files():
    d = HERE / "names"
    d.mkdir(exist_ok=True)
    (d / "distance_m_profile_mm.csv").write_text("Distance_m,Profile_mm\n" + profile_rows())
    (d / "x_in_um.txt").write_text("x in µm\tz in µm\n" + profile_rows("\t"), encoding="utf-8")
    (d / "units_line.txt").write_text("x z\nµm µm\n" + profile_rows(" "), encoding="utf-8")
    (d / "xz_cp949.csv").write_bytes(('"X(μm)","Z(μm)"\n' + profile_rows()).encode("cp949"))
    # one file per encoding, with µ, ° and (where the encoding has it) ² in the header and preamble
    header = "# sample area 25 mm², measured at 20 °C\nx (µm),z (µm)\n"
    for enc, name in (("cp949", "enc_cp949.csv"), ("euc_kr", "enc_euckr.csv"), ("cp1252", "enc_cp1252.csv"),
                      ("latin-1", "enc_latin1.csv"), ("utf-16-le", "enc_utf16le_nobom.csv"),
                      ("utf-16-be", "enc_utf16be_nobom.csv")):
        (d / name).write_bytes((header.replace("µ", "μ") if enc.startswith(("cp949", "euc")) else header
                                ).encode(enc) + profile_rows().encode(enc))
    # Shift-JIS has no superscript two: the area is written mm^2 there
    (d / "enc_shiftjis.csv").write_bytes(("# 試料 25 mm^2, 20 °C で測定\nx (μm),z (μm)\n" + profile_rows()).encode("shift_jis"))
    (d / "enc_cp1252_dash.csv").write_bytes(("# sample – 25 mm², 20 °C\nx (µm),z (µm)\n" + profile_rows()).encode("cp1252"))
    # DMA long CSV with units in long names, quoted names with a quote inside, and a log10 frequency
    rows = []
    for t in (-10.0, 0.0, 10.0):
        for f in FREQS[:4]:
            e1, e2 = moduli(f, t)
            rows.append(f"{t:g},{math.log10(f):.10f},{e1:.10g},{e2 * 1e6:.10g}")
    (d / "dma_long_names.csv").write_text(
        "Temperature (°C),log10(f/Hz),E' Storage Modulus (MPa),E'' Loss Modulus (Pa)\n" + "\n".join(rows) + "\n",
        encoding="utf-8")
    quoted = []
    for t in (-10.0, 0.0, 10.0):
        for f in FREQS[:4]:
            e1, e2 = moduli(f, t)
            quoted.append(f'{t:g},{f:.10g},{e1:.10g},{e2:.10g}')
    (d / "dma_quoted.csv").write_text('"T [°C]","f [Hz]","E\' [MPa]","E"" [MPa]"\n' + "\n".join(quoted) + "\n",
                                      encoding="latin-1")
    # Ts varying and Tr constant: the two columns swapped by the exporting program
    lines = ["Index\tTs\tt\tf\tTr\tE'\tE\"", "\t[°C]\t[s]\t[Hz]\t[°C]\t[MPa]\t[MPa]"]
    for i, f in enumerate(FREQS[:8]):
        e1, e2 = moduli(f, 0.0)
        lines.append(f"{i + 1}\t{0.03 * i - 0.1:.2f}\t{10.0 * i:.1f}\t{f:.6g}\t0.0\t{e1:.8g}\t{e2:.8g}")
    (d / "gabo_swapped.txt").write_text("\n".join(lines) + "\n", encoding="latin-1")


def friction_files():
    d = HERE / "names"
    v = [1e-4, 1e-3, 1e-2, 1e-1]
    mu = [1.10, 1.35, 1.52, 1.41]
    body = "".join(f"{math.log10(a):g},{b}\n" for a, b in zip(v, mu))
    (d / "friction_dry_log10.csv").write_text("# lab dry friction, 20 °C, 12.3 kPa\nlog10(v_m/s),mu_dry\n" + body)
    (d / "friction_pressure_first.csv").write_text("# 12.3 kPa, 20 ℃, replica R1\nlog10(v_m/s),mu_dry\n" + body)
    (d / "friction_decimal_comma.txt").write_text(
        "# Prüfbedingungen: 12,3 kPa; 20 °C\nv [mm/s];μ wet;μ dry\n"
        + "".join(f"{a * 1e3:g};{str(b * 0.5).replace('.', ',')};{str(b).replace('.', ',')}\n" for a, b in zip(v, mu)),
        encoding="utf-8")
    (d / "friction_not_understood.csv").write_text("# T = 20, pressure: 12.3\nv (m/s),mu\n"
                                                    + "".join(f"{a},{b}\n" for a, b in zip(v, mu)))


def psd_files():
    d = HERE / "names"
    q = [10 ** (3 + 0.5 * k) for k in range(7)]
    c2 = [1e-18 * (a / 1e3) ** -3.6 for a in q]     # m^4
    c1 = [2e-12 * (a / 1e3) ** -2.6 for a in q]     # m^3
    (d / "psd_log_q_only.csv").write_text("log10 q, C [m^4]\n" + "".join(f"{math.log10(a):.6f}, {b:.10g}\n"
                                                                        for a, b in zip(q, c2)))
    (d / "psd_spatial_frequency_1d.csv").write_text(
        "f = 1/λ [1/m], C [m^3]\n" + "".join(f"{a / (2 * math.pi):.12g}, {b * 2 * math.pi:.12g}\n"
                                           for a, b in zip(q, c1)))
    (d / "psd_spatial_frequency_2d.csv").write_text(
        "# psd_dimension: 2D\nf (1/um)\tC (um^4)\n" + "".join(
            f"{a / (2 * math.pi) * 1e-6:.12g}\t{b * (2 * math.pi) ** 2 * 1e24:.12g}\n" for a, b in zip(q, c2)))
    (d / "psd_dimension_2d.txt").write_text("# psd_dimension: 2D\nq [1/m]  C\n" + "".join(
        f"{a:.10g}  {b:.10g}\n" for a, b in zip(q, c2)))


def stepped_files():
    """Temperature-step frequency sweeps with a measured temperature per row: TA Universal Analysis and
    NETZSCH Proteus ASCII layouts as their public descriptions give them."""
    d = HERE / "names"
    rows = []
    for k, t in enumerate((-10.0, 0.0, 10.0)):
        for i, f in enumerate(FREQS[:5]):
            e1, e2 = moduli(f, t)
            rows.append((2.0 * k + 0.1 * i, t + 0.15 * ((-1) ** i), f, e1, e2))
    ua = ["Filename\tC:\\TA\\Data\\DMA\\compound_A.001", "Instrument\tDMA Q800 V21.3", "Sample\tcompound A",
          "Nsig\t5", "Sig1\tTime (min)", "Sig2\tTemperature (°C)", "Sig3\tFrequency (Hz)",
          "Sig4\tStorage Modulus (MPa)", "Sig5\tLoss Modulus (MPa)", "StartOfData"]
    ua += [f"{a:.4f}\t{b:.3f}\t{c:.6g}\t{e:.8g}\t{g:.8g}" for a, b, c, e, g in rows]
    (d / "ta_universal_analysis.txt").write_bytes(("\r\n".join(ua) + "\r\n").encode("cp1252"))
    nz = ["#EXPORTTYPE:;DATA ALL", "#FORMAT:;NETZSCH5", "#FTYPE:;ANSI", "#DECIMAL:;COMMA", "#SEPARATOR:;SEMICOLON",
          "#MTYPE:;DMA", "#INSTRUMENT:;NETZSCH DMA 242 E", "#SAMPLE:;compound A", "##Temp./°C;Time/min;Freq./Hz;"
          "E'/MPa;E''/MPa;tan delta"]
    nz += [f"{b:.3f};{a:.4f};{c:.6g};{e:.8g};{g:.8g};{g / e:.6g}".replace(".", ",") for a, b, c, e, g in rows]
    (d / "netzsch_proteus_dma.txt").write_bytes(("\r\n".join(nz) + "\r\n").encode("cp1252"))


def master_curve_file():
    """A tread compound's master curve as a Persson-theory program's user holds it: log10 of ω and of Re/Im E."""
    d = HERE / "names"
    lines = ["# master curve, compound T1", "# Reference temperature: 0 °C",
             "log10 ω (rad/s)\tlog10 Re(E) (Pa)\tlog10 Im(E) (Pa)"]
    for k in range(25):
        f = 10 ** (-4 + 0.5 * k)
        e1, e2 = moduli(f, TREF)
        lines.append(f"{math.log10(2 * math.pi * f):.10f}\t{math.log10(e1 * 1e6):.10f}\t{math.log10(e2 * 1e6):.10f}")
    (d / "master_log_omega_re_im.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")


def malvern_file():
    """A Malvern rSpace-style CSV: ';' columns, decimal commas, units glued to long names."""
    d = HERE / "names"
    lines = ["Action Name;Time (action)(s);Temperature(°C);Frequency(Hz);Shear modulus (elastic component)(Pa);"
             "Shear modulus (viscous component)(Pa)"]
    for t in (20.0, 40.0):
        for i, f in enumerate(FREQS[:4]):
            e1, e2 = moduli(f, t)
            lines.append(f"Frequency sweep {t:g} C;{5.0 * i:.1f};{t:.1f};{f:.6g};{e1 * 1e6 / 3:.8g};{e2 * 1e6 / 3:.8g}"
                         .replace(".", ","))
    (d / "malvern_rspace.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")


if __name__ == "__main__":
    malvern_file()
    master_curve_file()
    stepped_files()
    names_files()
    friction_files()
    psd_files()
