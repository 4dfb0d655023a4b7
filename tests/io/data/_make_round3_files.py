"""Writes the instrument-like files of tests/io/test_front_door.py (issue 28; run once by hand).

Each file recreates one case of the issue byte for byte as it is described: the encoding (CP949
with the Greek small mu U+03BC, Latin-1 with the micro sign U+00B5, UTF-8), the quoting, blank
cells, fill values (-25400 µm = -1 inch), line ends.  The heights come from one seeded random
profile generator so the tests can recompute what the instrument's own software reports (Rq of the
defined points about their least-squares line) straight from the numbers in the file.

Run: ``python tests/io/data/_make_round3_files.py``; the files go to ``tests/io/data/round3/``.
"""

import io
import math
import struct
import zipfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent / "round3"


def rough(n, rms, seed, corr=12):
    """A zero-mean random profile of ``n`` points with rms ``rms`` (smoothed white noise)."""
    rng = np.random.default_rng(seed)
    z = np.convolve(rng.standard_normal(n + 4 * corr), np.hanning(2 * corr + 1), mode="same")[2 * corr: 2 * corr + n]
    z -= z.mean()
    return z * rms / z.std()


def stylus_nodata():
    """A stylus profile (x mm, z µm, tab separated, CRLF) whose lost-contact points read -25400 µm (-1 inch)."""
    n = 4000
    z = rough(n, 93.0, 1)
    bad = np.zeros(n, bool)
    for a, b in ((0, 650), (1500, 2350), (3000, 3420), (3800, 4000)):    # runs where the stylus lost contact
        bad[a:b] = True
    bad[[1000, 1001, 2700]] = True
    assert abs(bad.mean() - 0.53) < 0.005
    z = np.where(bad, -25400.0, z)
    lines = ["Stylus profilometer export", "Evaluation length: 8.000 mm", "Points: 4000", "",
             "X (mm)\tZ (um)"]
    lines += [f"{i * 0.002:.4f}\t{v:.3f}" for i, v in enumerate(z)]
    (HERE / "stylus_nodata_inch.txt").write_bytes(("\r\n".join(lines) + "\r\n").encode("ascii"))


def length_n_values():
    """First line the evaluation length in mm, second the number of points, then one height per line (µm)."""
    n = 8000
    z = rough(n, 1.85, 2, corr=6) + 0.4          # an offset the mean line removes
    text = "4.000\n8000\n" + "".join(f"{v:.4f}\n" for v in z)
    (HERE / "stylus_length_n.txt").write_bytes(text.encode("ascii"))


def xml_profile():
    """An XML profile stating its units, spacing and number of points beside the data points."""
    n = 2000
    z = rough(n, 0.42, 3, corr=8)
    head = ('<?xml version="1.0" encoding="UTF-8"?>\n<PROFILE>\n  <HEADER>\n    <NAME>bead 7, track 2</NAME>\n'
            "    <UNITS>um</UNITS>\n    <SPACING>0.25</SPACING>\n    <POINTS>2000</POINTS>\n  </HEADER>\n"
            "  <DATA>\n")
    body = "".join(f"    <P>{v:.5f}</P>\n" for v in z)
    (HERE / "profile_units_spacing.xml").write_bytes((head + body + "  </DATA>\n</PROFILE>\n").encode("utf-8"))


def units_line_count():
    """A units line 'µm µm' (U+00B5, Latin-1) instead of a header, a point count, then x z rows."""
    n = 1500
    z = rough(n, 0.8, 4)
    lines = ["µm µm", str(n)] + [f"{i * 0.5:.1f} {v:.4f}" for i, v in enumerate(z)]
    (HERE / "units_line_count.txt").write_bytes(("\n".join(lines) + "\n").encode("latin-1"))
    lines = ["X Z", "µm µm", str(n)] + [f"{i * 0.5:.1f} {v:.4f}" for i, v in enumerate(z)]
    (HERE / "header_units_count.txt").write_bytes(("\n".join(lines) + "\n").encode("latin-1"))


def cp949_greek_mu():
    """CP949, header "X(μm)","Z(μm)" with the Greek small mu U+03BC, the first Z cells empty."""
    n = 1200
    z = rough(n, 2.4, 5)
    rows = ['"X(\u03bcm)","Z(\u03bcm)"']
    for i, v in enumerate(z):
        rows.append(f"{i * 0.05:.2f}," + ("" if i < 6 else f"{v:.4f}"))
    (HERE / "profile_cp949_greek_mu.csv").write_bytes(("\r\n".join(rows) + "\r\n").encode("cp949"))


def map_mm_um():
    """An x, y, z map (x and y in mm, z in µm), headerless, one pixel per row."""
    nx, ny = 48, 40
    z = rough(nx * ny, 3.0, 6, corr=3).reshape(ny, nx)
    rows = [f"{i * 0.01:.3f} {j * 0.01:.3f} {z[j, i]:.4f}" for j in range(ny) for i in range(nx)]
    (HERE / "map_xyz_mm_mm_um.xyz").write_bytes(("\n".join(rows) + "\n").encode("ascii"))


def map_rounded():
    """An x, y, z map (µm) whose positions were rounded to 0.01 µm: the step 1000/64 µm is no multiple of it
    (the rounding moves a position by at most 3.2e-4 of a step; the smallest spacing is 15.62, the mean 15.625)."""
    n = 64
    step = 1000.0 / n
    z = rough(n * n, 0.05, 7, corr=3).reshape(n, n)
    rows = ["X [um]\tY [um]\tZ [um]"]
    rows += [f"{i * step:.2f}\t{j * step:.2f}\t{z[j, i]:.5f}" for j in range(n) for i in range(n)]
    (HERE / "map_rounded_positions.txt").write_bytes(("\n".join(rows) + "\n").encode("ascii"))


def map_irregular():
    """An x, y, z map (µm) on scattered positions (no grid): only resample can read it."""
    rng = np.random.default_rng(8)
    x, y = rng.uniform(0, 20, 2500), rng.uniform(0, 20, 2500)
    z = 0.3 * np.sin(x / 3) + 0.2 * np.cos(y / 2.5)
    rows = ["x (um),y (um),z (um)"] + [f"{a:.4f},{b:.4f},{c:.5f}" for a, b, c in zip(x, y, z)]
    (HERE / "map_scattered.csv").write_bytes(("\n".join(rows) + "\n").encode("ascii"))


def agilent_mi():
    """An Agilent (Molecular Imaging) .mi map: a long text header (no NUL in the first 4 KiB), then int16 data."""
    nx = ny = 64
    z = rough(nx * ny, 0.02, 9, corr=3).reshape(ny, nx)             # µm
    rng_um = 0.5
    counts = np.round(z / rng_um * 32768).astype("<i2")
    keys = [("fileType", "Image"), ("dateAcquired", "2019-04-02 10:12:44"), ("mode", "AC"), ("xSensitivity", "1")]
    keys += [(f"comment{k:02d}", "scan log entry " + "." * 40) for k in range(70)]  # what the software logs
    keys += [("xPixels", str(nx)), ("yPixels", str(ny)), ("xLength", "5e-06"), ("yLength", "5e-06"),
             ("bufferLabel", "Topography"), ("bufferUnit", "um"), ("bufferRange", f"{rng_um}"),
             ("data", "BINARY")]
    header = "".join(f"{k:<14}{v}\n" for k, v in keys).encode("utf-8")
    assert len(header) > 4096
    (HERE / "agilent_topography.mi").write_bytes(header + counts.tobytes())


def x3p_in_folder():
    """An x3p whose members sit in a folder inside the zip (as a zipped export folder is)."""
    nx, ny = 96, 64
    z = rough(nx * ny, 1.5e-7, 10, corr=3).reshape(ny, nx)         # m
    xml = f"""<?xml version="1.0" encoding="UTF-8"?>
<p:ISO5436_2 xmlns:p="http://www.opengps.eu/2008/ISO5436_2">
<Record1><Revision>ISO5436 - 2000</Revision><FeatureType>SUR</FeatureType>
<Axes>
<CX><AxisType>I</AxisType><DataType>D</DataType><Increment>5e-07</Increment><Offset>0</Offset></CX>
<CY><AxisType>I</AxisType><DataType>D</DataType><Increment>5e-07</Increment><Offset>0</Offset></CY>
<CZ><AxisType>A</AxisType><DataType>D</DataType><Increment>1</Increment><Offset>0</Offset></CZ>
</Axes></Record1>
<Record2><Date>2020-01-01T00:00:00</Date><Instrument><Manufacturer>x</Manufacturer><Model>x</Model>
<Serial>x</Serial><Version>x</Version></Instrument><CalibrationDate>2020-01-01T00:00:00</CalibrationDate>
<ProbingSystem><Type>NonContacting</Type><Identification>x</Identification></ProbingSystem>
<Comment>zipped export folder</Comment></Record2>
<Record3><MatrixDimension><SizeX>{nx}</SizeX><SizeY>{ny}</SizeY><SizeZ>1</SizeZ></MatrixDimension>
<DataLink><PointDataLink>bindata/data.bin</PointDataLink></DataLink></Record3>
<Record4><ChecksumFile>md5checksum.hex</ChecksumFile></Record4>
</p:ISO5436_2>
"""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("scan_0412/main.xml", xml)
        zf.writestr("scan_0412/bindata/data.bin", z.astype("<f8").tobytes())   # x fastest
        zf.writestr("scan_0412/md5checksum.hex", "0" * 32 + " *main.xml\n")
    (HERE / "zipped_folder.x3p").write_bytes(buf.getvalue())
    # the same scan as a proper x3p, zipped with its export folder (a .zip holding folder/scan.x3p)
    flat = io.BytesIO()
    with zipfile.ZipFile(buf) as src, zipfile.ZipFile(flat, "w", zipfile.ZIP_DEFLATED) as dst:
        for name in src.namelist():
            dst.writestr(name.split("/", 1)[1], src.read(name))
    with zipfile.ZipFile(HERE / "export_folder.zip", "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("export_2020-01-01/readme.txt", "scan of sample 4\n")
        zf.writestr("export_2020-01-01/scan_0412.x3p", flat.getvalue())


# --- DMA / friction: the twelve-element Maxwell solid of _make_reader_files.py ------------------

E_INF = 3.0
ELEMENTS = tuple((10.0 * 10 ** (-0.25 * k), 10.0 ** k) for k in range(-9, 3))   # (MPa, s)
C1, C2, TREF = 8.86, 101.6, 0.0


def moduli(f, t):
    w = 2 * math.pi * f * 10 ** (-C1 * (t - TREF) / (C2 + t - TREF))
    e1 = E_INF + sum(e * (w * tau) ** 2 / (1 + (w * tau) ** 2) for e, tau in ELEMENTS)
    e2 = sum(e * w * tau / (1 + (w * tau) ** 2) for e, tau in ELEMENTS)
    return e1, e2


FREQS = [0.1 * 10 ** (k / 3) for k in range(10)]
WIDE_T = (-20.0, 0.0, 20.0, 40.0)


def rheometer_wide():
    """One G'/G'' column pair per temperature, the temperatures in a row above the column names (shear, Pa)."""
    rows = ["Frequency sweep;compound A;", ";" + ";".join(f"{t:g} °C;" for t in WIDE_T)]
    rows.append("Frequency [Hz];" + ";".join("G' [Pa];G'' [Pa]" for _ in WIDE_T))
    for f in FREQS:
        cells = [f"{f:.6g}"]
        for t in WIDE_T:
            e1, e2 = moduli(f, t)
            cells += [f"{e1 / 3 * 1e6:.6g}", f"{e2 / 3 * 1e6:.6g}"]
        rows.append(";".join(cells))
    (HERE / "rheometer_wide.csv").write_bytes(("\r\n".join(rows) + "\r\n").encode("cp1252"))


def workbooks():
    """OOXML workbooks (openpyxl): a DMA sweep, a master curve and a friction table."""
    import openpyxl

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "Info"
    ws.append(["Exported by", "DMA software"])
    ws = wb.create_sheet("Sweep")
    ws.append(["Temperature", "Frequency", "E'", "E''"])
    ws.append(["°C", "Hz", "MPa", "MPa"])
    for t in (-20.0, 0.0, 20.0):
        for f in FREQS:
            e1, e2 = moduli(f, t)
            ws.append([t, f, e1, e2])
    wb.save(HERE / "dma_sweep.xlsx")

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "Master curve"
    ws.append(["Reference temperature", "0 °C"])
    ws.append([])
    ws.append(["Frequency (Hz)", "E' (MPa)", "E'' (MPa)"])
    for k in range(41):
        f = 10 ** (-6 + 0.3 * k)
        ws.append([f, *moduli(f, TREF)])
    wb.save(HERE / "master_curve.xlsx")

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "mu(v)"
    ws.append(["velocity (m/s)", "mu", "condition"])
    for k in range(12):
        v = 10 ** (-5 + 0.35 * k)
        ws.append([v, round(0.6 + 0.25 * math.exp(-(math.log10(v) + 2.5) ** 2), 4), "wet"])
    wb.save(HERE / "friction.xlsx")


def main():
    HERE.mkdir(exist_ok=True)
    for make in (stylus_nodata, length_n_values, xml_profile, units_line_count, cp949_greek_mu, map_mm_um,
                 map_rounded, map_irregular, agilent_mi, x3p_in_folder, rheometer_wide, workbooks):
        make()


if __name__ == "__main__":
    main()
