"""The single-stage CLI commands: user files in, netCDF, PNG and one printed line per input out.

Every runner checks all its outputs before computing anything (no silent
overwrite; ``overwrite=True`` replaces), writes through
:mod:`fricxr.pipeline.output` (temporary file, then rename) and gives
several inputs distinct output names (``A/road.csv`` and ``B/road.csv``
become ``A_road_*`` and ``B_road_*``).  Reader options are passed on only
when given, so each reader keeps its own defaults.
"""

from __future__ import annotations

import inspect
import warnings
from pathlib import Path

import numpy as np

from ..errors import DataQualityWarning, FricxrError, ReadError
from . import figures as figs
from .output import check_free, write_archive, write_netcdf
from .stages import dma_stage, fit_stage, friction_stage, nearest_isotherm, surface_stage


def output_stems(paths) -> list[str]:
    """Distinct output name stems for input files: the file stem, prefixed by parent folders where stems repeat."""
    paths = [Path(p) for p in paths]
    stems = [p.stem for p in paths]
    depth = 0
    while len(set(stems)) < len(stems) and depth < 8:
        depth += 1
        counts = {s: stems.count(s) for s in stems}
        stems = ["_".join([*p.resolve().parent.parts[-depth:], p.stem]).lstrip("_/") if counts[s] > 1 else s
                 for p, s in zip(paths, stems)]
    if len(set(stems)) < len(stems):
        stems = [f"{s}_{i}" for i, s in enumerate(stems)]
    return [s.replace("/", "_").replace("\\", "_") for s in stems]


def call_reader(reader, path, **options):
    """``reader(path, **options)`` with the options that were given (not None).

    An option the installed reader does not take is a :class:`FricxrError`
    naming it (instead of a TypeError).
    """
    given = {k: v for k, v in options.items() if v is not None}
    params = inspect.signature(reader).parameters
    unknown = [k for k in given if k not in params and not any(p.kind == p.VAR_KEYWORD for p in params.values())]
    if unknown:
        flags = ", ".join("--" + k.replace("_", "-") for k in unknown)
        raise FricxrError(f"{flags}: not supported by fricxr.io.{reader.__name__} in this fricxr version; "
                          "leave the option out or update fricxr.")
    path = Path(path)
    if not path.exists():
        raise ReadError(f"{str(path)!r} does not exist; check the path.")
    if path.is_dir():
        raise ReadError(f"{str(path)!r} is a folder; give a file.")
    return reader(path, **given)


def _outputs(out: Path, stems, suffixes) -> list[Path]:
    return [out / f"{stem}{suffix}" for stem in stems for suffix in suffixes]


MASTERCURVE_OUTPUTS = ("_mastercurve.nc", "_prony.nc", "_master_curves.png", "_shift_factors.png")


def run_mastercurve(files, out, *, reference_temperature=None, vertical=False, overwrite=False, **read_options):
    """``fricxr mastercurve``: DMA files → shifts, laws, master curve, Prony, spectrum (netCDF + PNG).

    ``read_options`` (encoding, columns, units …) go to :func:`fricxr.io.read_dma`.
    """
    from ..io import read_dma

    out, stems = Path(out), output_stems(files)
    check_free(_outputs(out, stems, MASTERCURVE_OUTPUTS), overwrite)
    for path, stem in zip(files, stems):
        sweeps = call_reader(read_dma, path, **read_options)
        tref = nearest_isotherm(sweeps) if reference_temperature is None else reference_temperature
        res = dma_stage(sweeps[["storage_modulus", "loss_modulus"]], tref, vertical=vertical)
        write_archive(res, out / f"{stem}_mastercurve.nc", overwrite=overwrite)
        write_netcdf(res["prony"], out / f"{stem}_prony.nc", overwrite=overwrite)
        specs = [s for s in figs.dma_figures(sweeps, res, prefix=f"{stem}_")
                 if s[0].endswith(("_master_curves.png", "_shift_factors.png"))]
        figs.render(specs, out, overwrite=overwrite)
        w = res["wlf"]
        m = res["material_parameters"]["m"]
        print(f"{path}: {sweeps.sizes['temperature']} isotherms, Tref = {tref:g} degC, WLF C1 = {float(w['C1']):.4g}, "
              f"C2 = {float(w['C2']):.4g} K; m = {float(m.mean()):.3f}; wrote {out}/{stem}_*")


ROUGHNESS_OUTPUTS = ("_roughness.nc", "_descriptors.nc", "_surface.png")


def run_roughness(files, out, *, overwrite=False, **read_options):
    """``fricxr roughness``: profile files → HDC, PSD, descriptors (netCDF + PNG).

    ``read_options`` (x_unit, height_unit, encoding, columns …) go to :func:`fricxr.io.read_profile`.
    """
    from ..io import read_profile

    out, stems = Path(out), output_stems(files)
    check_free(_outputs(out, stems, ROUGHNESS_OUTPUTS), overwrite)
    for path, stem in zip(files, stems):
        profile = call_reader(read_profile, path, **read_options)
        res = surface_stage(profile[["height"]])
        write_archive(res, out / f"{stem}_roughness.nc", overwrite=overwrite)
        write_netcdf(res["descriptors"], out / f"{stem}_descriptors.nc", overwrite=overwrite)
        figs.render(figs.surface_figures(res, name=f"{stem}_surface"), out, overwrite=overwrite)
        d = res["descriptors"]
        print(f"{path}: " + ", ".join(f"{k} = {float(d[k].mean()):.4g}" for k in ("D1", "D2", "xi_perp", "xi_par",
                                                                                 "lambda2", "s"))
              + f"; wrote {out}/{stem}_*")


def open_product(path, what, groups=()):
    """A netCDF file written by fricxr, with a clear error when it is missing or not a file.

    For a grouped archive whose root is empty (``*_roughness.nc``, ``fricxr-demo.nc``),
    the first group whose name is one of ``groups`` is opened instead (e.g. ``"psd"``
    finds ``/psd`` or ``/surface/psd``).
    """
    from ..io import open_dataset
    from ..io.netcdf import list_groups

    path = Path(path)
    if not path.is_file():
        raise ReadError(f"{what} file {str(path)!r} does not exist or is not a file; give a netCDF file written by fricxr.")
    if groups:
        available = list_groups(path) or []
        for name in groups:
            match = next((g for g in available if g.rsplit("/", 1)[-1] == name), None)
            if match is not None and _root_is_empty(path):
                return open_dataset(path, group=match)
    return open_dataset(path)


def _root_is_empty(path) -> bool:
    import netCDF4

    with netCDF4.Dataset(str(path)) as nc:
        return not nc.variables


def open_material(path):
    """A Prony representation, or a master curve converted to one with :func:`fricxr.dma.fit_prony`."""
    ds = open_product(path, "material", groups=("prony", "master"))
    if ds.attrs.get("representation") == "prony" or "relaxation_strength" in ds:
        return ds
    from ..dma import fit_prony

    return fit_prony(ds)


def open_shifts(path, **read_options):
    """A shift table: a fricxr netCDF file, or any file :func:`fricxr.io.read_shift_table` reads."""
    if Path(path).suffix.lower() in (".nc", ".nc4", ".netcdf"):
        return open_product(path, "shift table", groups=("shifts",))
    from ..io import read_shift_table

    return call_reader(read_shift_table, path, **read_options)


def open_spectrum(path, **read_options):
    """A surface's PSD: a fricxr netCDF file holding ``psd`` (from :func:`fricxr.surface.psd`), or a
    profile (netCDF or any file :func:`fricxr.io.read_profile` reads) levelled and transformed here.

    For commands whose theory works on the spectrum (Persson's) rather than the bifractal descriptors.
    """
    from .. import surface

    if Path(path).suffix.lower() in (".nc", ".nc4", ".netcdf"):
        ds = open_product(path, "surface", groups=("psd", "levelled"))
        if "psd" in ds:
            return ds
        if "height" not in ds:
            raise ReadError(f"{str(path)!r} holds neither a PSD ('psd') nor a profile ('height'); give the output of "
                            "'fricxr roughness' (*_roughness.nc, group psd) or a profile.")
        profile = ds
    else:
        from ..io import read_profile

        profile = call_reader(read_profile, path, **read_options)
    return surface.psd(surface.level(profile[["height"]]))


SIMULATE_OUTPUTS = ("simulation.nc", "friction_mu.png", "friction_contact.png")


def run_simulate(material, surface, out, *, pressure, vmin, vmax, b, tau0, vc, modulus_ratio=None, n=None,
                 temperature=None, shifts=None, overwrite=False, shift_options=None, velocities=60, options=None):
    """``fricxr simulate``: material + descriptors → μ(v) at ``temperature`` (netCDF + PNG).

    ``shifts`` is a shift-table file (its a_T take the material to ``temperature``);
    ``shift_options`` go to :func:`fricxr.io.read_shift_table`; ``options`` (a
    :class:`~fricxr.friction.SimulateOptions` or dict) to :func:`fricxr.friction.simulate`.
    """
    out = Path(out)
    check_free([out / name for name in SIMULATE_OUTPUTS], overwrite)
    if not (0 < vmin < vmax):
        raise FricxrError(f"--vmin {vmin:g} and --vmax {vmax:g}: give 0 < vmin < vmax [m/s].")
    mat, sur = open_material(material), open_product(surface, "surface", groups=("descriptors",))
    velocity = np.logspace(np.log10(vmin), np.log10(vmax), velocities)
    kwargs = {"b": b, "options": options}
    if tau0 > 0:
        kwargs.update(tau0=tau0, vc=vc, modulus_ratio=modulus_ratio, n=n)
    if temperature is not None:
        kwargs["temperature"] = temperature
    if shifts is not None:
        kwargs["shifts"] = open_shifts(shifts, **(shift_options or {}))
    res = friction_stage(mat, sur, velocity, pressure, **kwargs)["simulation"]
    write_netcdf(res, out / "simulation.nc", overwrite=overwrite)
    figs.render(figs.friction_figures(res), out, overwrite=overwrite)
    at = f" at {temperature:g} degC" if temperature is not None else ""
    print(f"simulated {velocity.size} velocities {vmin:g}-{vmax:g} m/s at {pressure:g} Pa{at}; wrote {out}/simulation.nc")


FIT_OUTPUTS = ("fit.nc", "fit_overview.png")


def run_fit(friction, material, surface, out, *, pressure=None, temperature=None, modulus_ratio=None, n=None,
            b=None, b_range=None, condition=None, overwrite=False, options=None, **read_options):
    """``fricxr fit``: measured friction file → b, τ0, v_c (netCDF + PNG).

    ``pressure`` [Pa] and ``temperature`` [degC] default to what the file's
    preamble states (see :func:`fricxr.io.read_friction`); without either, the
    study's 12.3 kPa is used with a warning (and :func:`fricxr.friction.fit`
    warns about the missing temperature).  ``b`` fixes b, ``b_range`` bounds its
    search, ``condition`` ('wet' or 'dry') labels a file without a condition
    column; they are passed to :func:`fricxr.friction.fit` only when given,
    as overrides of ``options`` (a :class:`~fricxr.friction.FitOptions`,
    :class:`~fricxr.friction.SimulateOptions` or dict).  ``read_options`` go to
    :func:`fricxr.io.read_friction`.
    """
    from ..io import read_friction

    out = Path(out)
    check_free([out / name for name in FIT_OUTPUTS], overwrite)
    measured = call_reader(read_friction, friction, **read_options)
    kwargs = {"modulus_ratio": modulus_ratio, "n": n, "options": options}
    given = {"b": b, "b_range": None if b_range is None else tuple(b_range), "condition": condition}
    kwargs.update({k: v for k, v in given.items() if v is not None})
    if pressure is None and "pressure" not in measured.coords:
        warnings.warn(f"fit: {friction}: no --pressure given and the file states none: the reference study's 12.3 kPa "
                      "is used; pass --pressure [Pa].", DataQualityWarning, stacklevel=2)
    if temperature is not None:
        kwargs["simulate_kwargs"] = {"temperature": temperature}
    res = fit_stage(measured, open_material(material), open_product(surface, "surface", groups=("descriptors",)),
                    pressure, **kwargs)["fit"]
    write_netcdf(res, out / "fit.nc", overwrite=overwrite)
    figs.render(figs.fit_figures(res), out, overwrite=overwrite)
    for name in ("b", "tau0", "vc"):
        if name in res:
            print(f"{name} = {np.round(res[name].values, 6).tolist()}")
    print(f"wrote {out}/fit.nc")


PERSSON_OUTPUTS = ("persson.nc", "persson_mu.png", "persson_contact.png")


def run_persson(material, spectrum, out, *, pressure, temperature=None, shifts=None, vmin=1e-5, vmax=3e-2,
                q1=None, overwrite=False, velocities=60, shift_options=None, options=None, **read_options):
    """``fricxr persson``: material + PSD (or profile) → Persson's μ_visc(v) and P(q1) (netCDF + PNG).

    ``spectrum`` is a PSD file (netCDF ``psd`` or any file :func:`fricxr.io.read_psd`
    reads) or a profile (levelled, then its PSD); a profile PSD is made areal with
    :func:`fricxr.surface.psd_2d` (isotropic surface).  ``options`` (a
    :class:`~fricxr.friction.PerssonOptions` or dict) go to :func:`fricxr.friction.persson`.
    """
    from .. import surface
    from ..friction import persson
    from ..plot import persson as pper

    out = Path(out)
    check_free([out / name for name in PERSSON_OUTPUTS], overwrite)
    if not (0 < vmin < vmax):
        raise FricxrError(f"--vmin {vmin:g} and --vmax {vmax:g}: give 0 < vmin < vmax [m/s].")
    mat = open_material(material)
    psd = _open_psd(spectrum, **read_options)
    if int(psd.attrs.get("psd_dimension", psd["psd"].attrs.get("psd_dimension", 1))) == 1:
        if "bins_per_decade" not in psd.attrs and psd.sizes["wavenumber"] > 200:
            from ..surface.psd import bin_psd

            psd = bin_psd(psd, 10)            # a raw periodogram is too noisy for the inverse Abel transform
        psd = surface.psd_2d(psd)
    velocity = np.logspace(np.log10(vmin), np.log10(vmax), velocities)
    kwargs = {"q1": q1} if q1 is not None else {}
    if temperature is not None:
        kwargs["temperature"] = temperature
    if shifts is not None:
        kwargs["shifts"] = open_shifts(shifts, **(shift_options or {}))
    res = persson(mat, psd, velocity, pressure, detail=True, options=options, **kwargs)
    write_netcdf(res, out / "persson.nc", overwrite=overwrite)
    figs.render([("persson_mu.png", lambda: pper.theories(res)), ("persson_contact.png", lambda: pper.contact(res))],
                out, overwrite=overwrite)
    at = f" at {temperature:g} degC" if temperature is not None else ""
    print(f"Persson: {velocity.size} velocities {vmin:g}-{vmax:g} m/s at {pressure:g} Pa{at}; "
          f"mu_visc {float(res.mu_visc.min()):.3g}-{float(res.mu_visc.max()):.3g}; wrote {out}/persson.nc")


def _open_psd(path, **read_options):
    """A PSD from a fricxr netCDF file or a two-column PSD text file, else the PSD of a profile file."""
    from ..io import read_psd

    path = Path(path)
    if path.suffix.lower() in (".nc", ".nc4", ".netcdf"):
        return open_spectrum(path, **read_options)
    try:
        return call_reader(read_psd, path, **{k: v for k, v in read_options.items() if k in ("encoding", "psd_dimension")})
    except ReadError as psd_error:
        try:
            return open_spectrum(path, **{k: v for k, v in read_options.items() if k != "psd_dimension"})
        except FricxrError as profile_error:
            raise ReadError(f"{str(path)!r} is neither a PSD file ({psd_error}) nor a profile ({profile_error}).") from None
