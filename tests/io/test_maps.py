"""Topography maps as their instruments mean them (issue 18 item 1): undefined pixels are NaN
dropouts (never their fill values), counted in attrs, through the readers and every surface
function; areal x, y, z text exports read as maps.  Reference: SurfaceTopography's own reading."""

import warnings

import numpy as np
import pytest

import fricxr.surface as S
from fricxr.errors import ReadError, UnitError
from fricxr.io import read_profile, read_topography

st = pytest.importorskip("SurfaceTopography")

from _map_writers import rough_map, write_opd, write_sur, write_xyz  # noqa: E402

UNDEFINED = [(3, 4), (50, 60), (51, 60), (95, 79)]      # (x index, y index); 4 of 7680 pixels = 0.05 %


@pytest.fixture(scope="module")
def heights():
    return rough_map(undefined=UNDEFINED)


def _st_writer(kind):
    def write(path, h, mask):
        topo = st.Topography(np.ma.masked_array(h, mask=mask), (0.192, 0.2), unit="mm")   # heights in mm here
        getattr(topo, f"to_{kind}")(str(path))
    return write


def _mm_heights(write):
    def w(path, h, mask):
        write(path, h * 1e-3, mask)     # the ST writers take heights in the topography's unit (mm)
    return w


WRITERS = {"x3p": _mm_heights(_st_writer("x3p")), "gwy": _mm_heights(_st_writer("gwy")),
           "nc": _mm_heights(_st_writer("netcdf")), "sur": write_sur, "opd": write_opd}


@pytest.mark.parametrize("ext", sorted(WRITERS))
def test_undefined_pixels_are_nan_and_counted(tmp_path, heights, ext):
    h, mask = heights
    path = tmp_path / f"map.{ext}"
    WRITERS[ext](path, h, mask)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # scipy's netcdf mmap note
        warnings.simplefilter("ignore", DeprecationWarning)  # inside SurfaceTopography's rms
        ds = read_topography(path)
        topo = st.open_topography(str(path)).topography()
        st_rms = float(topo.rms_height_from_area())            # SurfaceTopography on its masked array
    z = ds["height"].values                                   # (y, x) [m]
    assert ds.attrs["undefined_count"] == len(UNDEFINED)
    assert ds.attrs["dropout_fraction"] == pytest.approx(len(UNDEFINED) / h.size)
    assert np.array_equal(np.isnan(z), mask.T)                # the same pixels, in (y, x) order
    to_m = {"mm": 1e-3, "µm": 1e-6, "m": 1.0}[str(topo.unit)]
    assert np.nanmax(np.abs(z)) < 1.01 * np.abs(h[~mask]).max() * 1e-6   # no fill value read as a height
    st_rms *= to_m
    assert float(np.nanstd(z)) == pytest.approx(st_rms, rel=0.01)
    assert float(np.nanstd(z)) == pytest.approx(h[~mask].std() * 1e-6, rel=1e-3)   # the written heights


@pytest.mark.parametrize("drop", [False, True])
def test_areal_xyz_text_is_a_map(tmp_path, heights, drop):
    h, mask = heights
    path = tmp_path / "map_xyz.txt"
    write_xyz(path, h, mask, drop_undefined=drop)               # x, y in mm, z in µm; NaN or rows left out
    for ds in (read_profile(path), read_topography(path)):
        assert ds["height"].dims == ("y", "x") and ds["height"].shape == (h.shape[1], h.shape[0])
        assert float(ds["x"][1]) == pytest.approx(1e-5) and float(ds["y"][-1]) == pytest.approx(79 * 1e-5)
        assert ds.attrs["undefined_count"] == len(UNDEFINED)
        assert np.array_equal(np.isnan(ds["height"].values), mask.T)
        assert np.nanstd(ds["height"].values) == pytest.approx(h[~mask].std() * 1e-6, rel=1e-5)


def test_areal_xyz_units_per_axis_and_headerless(tmp_path, heights):
    h, mask = heights
    path = tmp_path / "plain.txt"
    write_xyz(path, h, mask, header=None)
    with pytest.raises(UnitError, match=r"x column has no unit.*x_unit="):   # the grid says: a map (issue 28)
        read_profile(path)
    ds = read_profile(path, columns=["x", "y", "z"], x_unit="mm", height_unit="um")
    assert float(ds["y"][1]) == pytest.approx(1e-5)                          # y takes x's unit
    ds2 = read_profile(path, columns=["x", "y", "z"], x_unit="mm", y_unit="um", height_unit="um")
    assert float(ds2["y"][1]) == pytest.approx(1e-8)
    assert np.nanstd(ds["height"].values) == pytest.approx(h[~mask].std() * 1e-6, rel=1e-5)
    two = tmp_path / "units_row.txt"
    text = path.read_text().splitlines()
    two.write_text("x\ty\tz\nmm\tmm\tnm\n" + "\n".join(text) + "\n")
    ds3 = read_profile(two)                                                  # a units row under the header
    assert np.nanstd(ds3["height"].values) == pytest.approx(h[~mask].std() * 1e-9, rel=1e-5)


def test_irregular_xyz_positions_are_refused(tmp_path):
    from fricxr.errors import SchemaError

    rng = np.random.default_rng(0)
    rows = "\n".join(f"{a:.5f} {b:.5f} {c:.4f}" for a, b, c in rng.uniform(0, 1, (400, 3)))
    (tmp_path / "scatter.txt").write_text("x (mm) y (mm) z (um)\n" + rows + "\n")
    with pytest.raises(SchemaError, match="regular grid"):
        read_profile(tmp_path / "scatter.txt")


def test_a_stray_position_between_grid_lines_is_refused(tmp_path):
    # one pixel at x = 0.55 mm on a 0.1 mm grid used to halve the step: a map of 49 % holes, no word said
    from fricxr.errors import SchemaError

    rows = [f"{x:.6g},{y:.6g},{x + 10 * y:.6g}" for y in np.arange(17) * 0.2 for x in np.arange(20) * 0.1]
    path = tmp_path / "stray.csv"
    path.write_text("x (mm),y (mm),z (µm)\n" + "\n".join(rows) + "\n0.55,0.2,99\n")
    with pytest.raises(SchemaError, match=r"x positions are not on a regular grid.*21 distinct positions.*resample=True"):
        read_profile(path)
    path.write_text("x (mm),y (mm),z (µm)\n" + "\n".join(rows) + "\n")
    ds = read_profile(path)                                 # the same map without it reads exactly
    assert ds["height"].shape == (17, 20) and ds.attrs["undefined_count"] == 0
    assert float(ds["height"].sel(x=1.9e-3, y=3.2e-3, method="nearest")) == pytest.approx((1.9 + 32) * 1e-6)


@pytest.fixture(scope="module")
def masked_map(tmp_path_factory, heights):
    h, mask = heights
    path = tmp_path_factory.mktemp("maps") / "map.sur"
    write_sur(path, h, mask)
    return read_topography(path)


def test_every_surface_function_skips_the_undefined_pixels(masked_map):
    n = len(UNDEFINED)
    flat = S.level(masked_map)
    assert np.array_equal(np.isnan(flat["height"].values), np.isnan(masked_map["height"].values))
    z = flat["height"].values
    assert abs(np.nanmean(z)) < 1e-18
    dist = S.height_distribution(flat)
    assert dist.attrs["undefined_count"] == n and dist.attrs["n_samples"] == z.size - n
    assert float(dist["sigma_hd"]) == pytest.approx(np.nanstd(z), rel=1e-12)
    sm = S.summits(flat)
    assert sm.attrs["undefined_count"] == n and np.isfinite(sm["summit_height"].values).all()
    h = S.hdc(flat)
    assert h.attrs["undefined_count"] == n and np.isfinite(h["hdc"].values).all()
    assert int(h["pair_count"].values[0]) == int(np.sum(np.isfinite(z[:, 1:] - z[:, :-1])))   # lag dx
    c1 = S.psd(flat, bins=10)
    assert c1.attrs["undefined_count"] == n and np.isfinite(c1["psd"].values).all()
    c2 = S.areal_psd(flat)
    assert c2.attrs["undefined_count"] == n and np.isfinite(c2["psd"].values).all()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = S.fit_bifractal(h)
        s = S.fit_s_parameter(flat)
    assert fit.attrs["undefined_count"] == n and np.isfinite(float(fit["D1"]))
    assert s.attrs["undefined_count"] == n and np.isfinite(float(s["s"]))


def test_areal_psd_of_a_masked_map_matches_the_complete_map(heights, tmp_path):
    """The rule (undefined pixels set to the mean, left out of U): 0.05 % undefined pixels change
    the areal PSD by less than 2 % in every bin."""
    h, mask = heights
    write_sur(tmp_path / "full.sur", h, np.zeros_like(mask))
    write_sur(tmp_path / "masked.sur", h, mask)
    full = S.areal_psd(S.level(read_topography(tmp_path / "full.sur")))
    part = S.areal_psd(S.level(read_topography(tmp_path / "masked.sur")))
    assert np.allclose(part["psd"].values, full["psd"].values, rtol=0.02)
