"""Writers of small instrument topography files, our own, from the published layouts
(Digital Surf SUR and Wyko OPD as documented by Gwyddion's surffile.c / opdfile.c and read by
SurfaceTopography), and a synthetic height map with undefined pixels to fill them with."""

import struct

import numpy as np


def rough_map(nx=96, ny=80, *, undefined=(), seed=0):
    """Heights [µm] (nx, ny), x index first as SurfaceTopography holds them, and the undefined mask."""
    rng = np.random.default_rng(seed)
    k = np.hypot(np.fft.fftfreq(nx)[:, None], np.fft.fftfreq(ny)[None, :])
    shape = np.where(k > 0, np.maximum(k, 0.02) ** -1.8, 0.0)
    h = np.fft.ifft2(shape * (rng.standard_normal((nx, ny)) + 1j * rng.standard_normal((nx, ny)))).real
    h = 0.8 * h / h.std() + 0.05        # µm, with an offset
    mask = np.zeros((nx, ny), bool)
    for i, j in undefined:
        mask[i, j] = True
    return h, mask


def write_sur(path, h_um, mask, dx_mm=0.002, dy_mm=0.0025):
    """Digital Surf .sur: 512-byte header, int32 heights, non-measured points at zmin - 2."""
    nx, ny = h_um.shape
    scale = 1e-4                                     # µm per count
    counts = np.rint(h_um / scale).astype(np.int64)
    zmin, zmax = int(counts[~mask].min()), int(counts[~mask].max())
    counts[mask] = zmin - 2
    fields = [("12s", b"DIGITAL SURF"), ("H", 0), ("H", 1), ("H", 1), ("H", 2), ("30s", b"fricxr test map"),
              ("30s", b"hand-written"), ("H", 0), ("H", 0), ("H", 0), ("H", 1), ("H", 1), ("I", 0), ("I", 0),
              ("H", 32), ("i", zmin), ("i", zmax), ("i", nx), ("i", ny), ("I", nx * ny), ("f", dx_mm),
              ("f", dy_mm), ("f", scale), ("16s", b"X"), ("16s", b"Y"), ("16s", b"Z"), ("16s", b"mm"),
              ("16s", b"mm"), ("16s", b"\xe6m"), ("16s", b"mm"), ("16s", b"mm"), ("16s", b"\xe6m"),
              ("f", 1.0), ("f", 1.0), ("f", 1.0), ("H", 0), ("H", 0), ("H", 0), ("I", 0), ("I", 0), ("I", 0)]
    fields += [("H", v) for v in (0, 0, 12, 1, 6, 2024, 0)] + [("f", 1.0), ("I", 0), ("I", 0), ("H", 0),
                                                                ("H", 0), ("H", 0), ("128s", b""), ("f", 0.0),
                                                                ("f", 0.0), ("f", 0.0), ("34s", b"")]
    fmt = "<" + "".join(f for f, _ in fields)
    header = struct.pack(fmt, *[v for _, v in fields])
    assert len(header) == 512
    with open(path, "wb") as f:
        f.write(header)
        f.write(counts.T.astype("<i4").tobytes())    # stored (ny, nx), row y


def write_opd(path, h_um, mask, pixel_mm=0.0015, wavelength_nm=632.8):
    """Wyko .opd: a block directory, then RAW_DATA (float32 in waves, x first, y flipped),
    Wavelength, Mult and Pixel_size blocks; undefined points above 1e38."""
    nx, ny = h_um.shape
    waves = (h_um * 1e3 / wavelength_nm).astype("<f4")
    waves[mask] = np.float32(3.0e38)
    raw = struct.pack("<HHH", nx, ny, 4) + np.flip(waves, 1).astype("<f4").tobytes()
    blocks = [(b"RAW_DATA", 3, raw), (b"Wavelength", 7, struct.pack("<f", wavelength_nm)),
              (b"Mult", 6, struct.pack("<h", 1)), (b"Pixel_size", 7, struct.pack("<f", pixel_mm))]
    entry = "<16shlH"
    out = b"\x01\x00" + struct.pack(entry, b"Directory", 0, 24 * (len(blocks) + 1), 0)
    out += b"".join(struct.pack(entry, name, kind, len(data), 0) for name, kind, data in blocks)
    out += b"".join(data for _, _, data in blocks)
    with open(path, "wb") as f:
        f.write(out)


def write_xyz(path, h_um, mask, dx_mm=0.01, *, header="x (mm)\ty (mm)\tz (µm)", drop_undefined=False):
    """Areal x, y, z text export (one pixel per row; undefined pixels as NaN or left out)."""
    nx, ny = h_um.shape
    rows = [header] if header else []
    for j in range(ny):
        for i in range(nx):
            if mask[i, j] and drop_undefined:
                continue
            z = "NaN" if mask[i, j] else f"{h_um[i, j]:.6f}"
            rows.append(f"{i * dx_mm:.4f}\t{j * dx_mm:.4f}\t{z}")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(rows) + "\n")
