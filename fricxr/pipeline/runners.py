"""The single-stage CLI commands: user files in, netCDF, PNG and one printed line per input out.

Every runner checks all its outputs before computing anything (no silent
overwrite; ``overwrite=True`` replaces), writes through
:mod:`fricxr.pipeline.output` (temporary file, then rename) and gives
several inputs distinct output names (``A/road.csv`` and ``B/road.csv``
become ``A_road_*`` and ``B_road_*``).  Reader options are passed on only
when given, so each reader keeps its own defaults.  Figures are drawn after
the archives are written; ``--no-figures`` (:func:`fricxr.pipeline.figures.drawing`)
draws none and does not load matplotlib.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..errors import DataQualityWarning, FricxrError, ReadError
from ..plot._common import conditions_text
from . import figures as figs
from .inputs import (call_reader, open_material, open_product, open_psd, open_shifts,  # noqa: F401 - open_spectrum
                     open_spectrum, read_surface_file)                            # is part of this module's API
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


def _outputs(out: Path, stems, suffixes) -> list[Path]:
    return [out / f"{stem}{suffix}" for stem in stems for suffix in suffixes]


MASTERCURVE_OUTPUTS = ("_mastercurve.nc", "_prony.nc", "_master_curves.png", "_shift_factors.png")


def run_mastercurve(files, out, *, reference_temperature=None, vertical=False, combine=None, options=None,
                    readers=None, overwrite=False):
    """``fricxr mastercurve``: DMA files → shifts, laws, master curve, Prony, spectrum (netCDF + PNG).

    ``options`` (a :class:`~fricxr.dma.ShiftOptions` or dict) go to :func:`fricxr.dma.shift_factors`;
    ``readers`` = ``{"dma": {...}}`` holds the options of :func:`fricxr.io.read_dma` (encoding,
    columns, units …).  ``combine``: True reads all files as one study (one file per isotherm,
    combined on temperature, one master curve); False gives one master curve per file; None
    (default) combines when there are several files and each holds one isotherm.
    """
    from ..io import read_dma

    read_options = dict((readers or {}).get("dma") or {})
    files = _expand_patterns(files)
    if combine is None and len(files) > 1:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DataQualityWarning)   # the reading below warns once
            counts = [call_reader(read_dma, path, **read_options).sizes["temperature"] for path in files]
        combine = all(n == 1 for n in counts)
    if combine and len(files) > 1:
        studies = [(files, _combined_stem(files))]
    else:
        studies = [([path], stem) for path, stem in zip(files, output_stems(files))]
    out = Path(out)
    check_free(_outputs(out, [stem for _, stem in studies], MASTERCURVE_OUTPUTS), overwrite)
    for paths, stem in studies:
        if len(paths) == 1:
            sweeps = call_reader(read_dma, paths[0], **read_options)
        else:
            given = {k: v for k, v in read_options.items() if v is not None}
            sweeps = read_dma(paths, **given)
        if sweeps.sizes["temperature"] < 3:
            raise FricxrError(f"{', '.join(map(str, paths))}: {sweeps.sizes['temperature']} isotherm(s); a master "
                              "curve needs at least 3. Give all the files of the study in one call "
                              "(fricxr mastercurve T*.txt), one file per isotherm, and --combine when some of "
                              "them hold several isotherms.")
        tref = nearest_isotherm(sweeps) if reference_temperature is None else reference_temperature
        res = dma_stage(sweeps[["storage_modulus", "loss_modulus"]], tref, vertical=vertical, shift_options=options)
        write_archive(res, out / f"{stem}_mastercurve.nc", overwrite=overwrite)
        write_netcdf(res["prony"], out / f"{stem}_prony.nc", overwrite=overwrite)
        specs = [s for s in figs.dma_figures(sweeps, res, prefix=f"{stem}_")
                 if s[0].endswith(("_master_curves.png", "_shift_factors.png"))]
        figs.render(specs, out, overwrite=overwrite)
        w = res["wlf"]
        m = res["material_parameters"]["m"]
        what = str(paths[0]) if len(paths) == 1 else f"{len(paths)} files ({paths[0].name} … {paths[-1].name})"
        print(f"{what}: {sweeps.sizes['temperature']} isotherms, Tref = {tref:g} degC, WLF C1 = {float(w['C1']):.4g}, "
              f"C2 = {float(w['C2']):.4g} K; m = {float(m.mean()):.3f}; wrote {out}/{stem}_*")


def _expand_patterns(files):
    """The files, with a glob pattern the shell did not expand (``'T*.txt'`` quoted, or on Windows) expanded."""
    out = []
    for f in files:
        path = Path(f).expanduser()
        if not path.exists() and any(c in str(f) for c in "*?["):
            found = sorted(q for q in path.parent.glob(path.name) if q.is_file())
            if not found:
                raise ReadError(f"{str(f)!r}: no file matches this pattern; check the folder and the pattern.")
            out += found
        else:
            out.append(path)
    return out


def _combined_stem(files):
    """Output stem of files read as one study: their common name prefix, else their folder's name."""
    import os

    prefix = os.path.commonprefix([p.stem for p in files]).rstrip("_-+ .")
    if len(prefix) < 3:
        prefix = files[0].resolve().parent.name or "study"
    return prefix.replace("/", "_").replace("\\", "_")


ROUGHNESS_OUTPUTS = ("_roughness.nc", "_descriptors.nc", "_surface.png")


def run_roughness(files, out, *, overwrite=False, lag_min=None, lag_max=None, **read_options):
    """``fricxr roughness``: profile or map files → HDC, PSD, descriptors (netCDF + PNG).

    ``read_options`` (x_unit, height_unit, encoding, columns …) go to :func:`fricxr.io.read_profile`,
    or to :func:`fricxr.io.read_topography` for binary instrument files (:func:`read_surface_file`);
    ``lag_min``, ``lag_max`` [m] bound the bifractal fit (:func:`fricxr.surface.fit_bifractal`).
    """
    out, stems = Path(out), output_stems(files)
    check_free(_outputs(out, stems, ROUGHNESS_OUTPUTS), overwrite)
    fit_options = {k: v for k, v in (("lag_min", lag_min), ("lag_max", lag_max)) if v is not None}
    for path, stem in zip(files, stems):
        profile = read_surface_file(path, **read_options)
        res = surface_stage(profile[["height"]], **({"fit_options": fit_options} if fit_options else {}))
        write_archive(res, out / f"{stem}_roughness.nc", overwrite=overwrite)
        write_netcdf(res["descriptors"], out / f"{stem}_descriptors.nc", overwrite=overwrite)
        figs.render(figs.surface_figures(res, name=f"{stem}_surface", source=Path(path).name), out, overwrite=overwrite)
        d = res["descriptors"]
        print(f"{path}: " + ", ".join(f"{k} = {float(d[k].mean()):.4g}" for k in ("D1", "D2", "xi_perp", "xi_par",
                                                                                 "lambda2", "s"))
              + f"; wrote {out}/{stem}_*")


SIMULATE_OUTPUTS = ("simulation.nc", "friction_mu.png", "friction_contact.png")


def run_simulate(material, surface, out, *, conditions, parameters=None, options=None, readers=None, band=None,
                 overwrite=False):
    """``fricxr simulate``: material + descriptors → μ(v) at the test temperature (netCDF + PNG).

    Parameters
    ----------
    material, surface : path
        A fricxr netCDF file or a text master curve; netCDF surface descriptors.
    out : path
        Output folder.
    conditions : dict
        ``pressure`` [Pa], ``velocity`` [m/s] (array), and optionally ``temperature`` [degC] and
        ``shifts``, a shift-table file whose a_T take the material to that temperature.
    parameters : dict, optional
        The model parameters of :func:`fricxr.friction.simulate` (``b``, ``tau0``, ``vc``);
        ``tau0`` without ``vc`` takes vc = 1e-3 m/s; no ``tau0`` is wet friction (hysteresis only).
    options : SimulateOptions or dict, optional
        The model's options, passed to :func:`fricxr.friction.simulate` as given.
    readers : dict, optional
        Reader options per file: ``{"material": {...}, "shifts": {...}}`` for
        :func:`fricxr.io.read_master_curve` and :func:`fricxr.io.read_shift_table`.
    band : dict, optional
        ``{"draws": N, "seed": S}``: add ``mu_quantile``, ``mu_std`` from the stored uncertainties
        (:func:`fricxr.uncertainty.propagate`, THEORY.md §17).
    overwrite : bool
        Replace existing outputs.
    """
    out, readers, parameters = Path(out), readers or {}, dict(parameters or {})
    shifts = conditions.get("shifts")
    check_free([out / name for name in SIMULATE_OUTPUTS], overwrite)
    velocity, pressure, temperature = (np.asarray(conditions["velocity"], dtype=float), conditions["pressure"],
                                       conditions.get("temperature"))
    _check_velocities(float(velocity.min()), float(velocity.max()))
    table = None if shifts is None else open_shifts(shifts, **(readers.get("shifts") or {}))
    mat = open_material(material, shifts=table, **(readers.get("material") or {}))
    sur = open_product(surface, "surface", groups=("descriptors",))
    if parameters.get("tau0") is not None:
        parameters.setdefault("vc", 1e-3)
    else:
        parameters = {k: v for k, v in parameters.items() if k not in ("tau0", "vc", "modulus_ratio", "n")}
    kwargs = {**parameters, "options": options}
    kwargs.update({k: v for k, v in (("temperature", temperature), ("shifts", table)) if v is not None})
    res = friction_stage(mat, sur, velocity, pressure, **kwargs)["simulation"]
    if band is not None:
        res = with_band(res, mat, sur, velocity, pressure, kwargs, band["draws"], band.get("seed", 0))
    write_netcdf(res, out / "simulation.nc", overwrite=overwrite)
    state = conditions_text(pressure, _temperature_text(temperature, mat), b=parameters.get("b", 1.0),
                            tau0=parameters.get("tau0"))
    figs.render(figs.friction_figures(res, conditions=state), out, overwrite=overwrite)
    at = f" at {temperature:g} degC" if temperature is not None else ""
    print(f"simulated {velocity.size} velocities {velocity.min():g}-{velocity.max():g} m/s at {pressure:g} Pa{at}; "
          f"wrote {out}/simulation.nc")


def with_band(res, material, surface, velocity, pressure, kwargs, draws, seed, theory="dik"):
    """``res`` with the quantiles of its μ from :func:`fricxr.uncertainty.propagate` (``--draws``)."""
    from ..uncertainty import propagate

    kw = dict(kwargs)
    params = {k: kw.pop(k) for k in ("b", "tau0", "vc") if k in kw} if theory == "dik" else None
    kw = {k: v for k, v in kw.items() if v is not None and k != "detail"}
    band = propagate(material, surface, velocity, pressure, params, theory=theory, draws=draws, seed=seed, **kw)
    name = "mu" if theory == "dik" else "mu_visc"
    out = res.assign({f"{name}_quantile": band[f"{name}_quantile"], f"{name}_std": band[f"{name}_std"]})
    out.attrs.update({k: v for k, v in band.attrs.items() if k.startswith("uncertainty")})
    return out


def _temperature_text(temperature, material):
    """The test temperature for a title: the given one, else the material's reference temperature (said so)."""
    if temperature is not None:
        return float(temperature)
    tref = material.attrs.get("reference_temperature")
    return None if tref is None else f"{float(tref):g} °C (reference)"


def _one_pressure(fitted):
    if "pressure" not in fitted:
        return None
    values = np.unique(np.asarray(fitted["pressure"].values, dtype=float))
    return float(values[0]) if values.size == 1 and np.isfinite(values[0]) else None


def _check_velocities(vmin, vmax):
    if not (0 < vmin < vmax):
        raise FricxrError(f"--vmin {vmin:g} and --vmax {vmax:g}: give 0 < vmin < vmax [m/s].")


FIT_OUTPUTS = ("fit.nc", "fit_overview.png")


def run_fit(friction, material, surface, out, *, conditions=None, parameters=None, options=None, readers=None,
            band=None, overwrite=False):
    """``fricxr fit``: measured friction file → b, τ0, v_c (netCDF + PNG).

    Parameters
    ----------
    friction, material, surface : path
        The measured friction file (:func:`fricxr.io.read_friction`), the material (netCDF or a text
        master curve) and the netCDF surface descriptors.
    out : path
        Output folder.
    conditions : dict, optional
        ``pressure`` [Pa] and ``temperature`` [degC]; each defaults to what the file's preamble states;
        without a pressure, the study's 12.3 kPa is used with a warning (and
        :func:`fricxr.friction.fit` warns about a missing temperature).  ``shifts``: a shift-table
        file for the simulations of the fit.
    parameters : dict, optional
        Keyword parameters of :func:`fricxr.friction.fit` that are not options: ``b`` (fixes b),
        ``modulus_ratio``, ``n``.
    options : FitOptions or dict, optional
        How to fit, with the SimulateOptions of the model (``b_range``, ``condition``, ``resolution``
        ...), passed to :func:`fricxr.friction.fit` as given.
    readers : dict, optional
        Reader options per file: ``{"friction": {...}, "material": {...}, "shifts": {...}}``.
    band : dict, optional
        ``{"draws": N, "seed": S}``: add ``mu_simulated_quantile`` from the fit's standard errors and
        correlations and the inputs' uncertainties (:func:`fricxr.uncertainty.fit_band`).
    overwrite : bool
        Replace existing outputs.
    """
    from ..io import read_friction

    out, readers, conditions = Path(out), readers or {}, conditions or {}
    pressure, temperature, shifts = conditions.get("pressure"), conditions.get("temperature"), conditions.get("shifts")
    check_free([out / name for name in FIT_OUTPUTS], overwrite)
    measured = call_reader(read_friction, friction, **(readers.get("friction") or {}))
    kwargs = {**{k: v for k, v in (parameters or {}).items() if v is not None}, "options": options}
    if pressure is None and "pressure" not in measured.coords:
        warnings.warn(f"fit: {friction}: no --pressure given and the file states none: the reference study's 12.3 kPa "
                      "is used; pass --pressure [Pa].", DataQualityWarning, stacklevel=2)
    if shifts is not None and temperature is None and "temperature" not in measured.coords:
        raise FricxrError(f"--shifts takes the material to a test temperature: {friction} states none; give "
                          "--temperature too.")
    table = None if shifts is None else open_shifts(shifts, **(readers.get("shifts") or {}))
    if table is not None:
        kwargs["shifts"] = table
    if temperature is not None and "temperature" not in measured.dims:
        import xarray as xr

        # the test temperature of the fit's simulations: --temperature wins over the file's preamble
        measured = measured.assign_coords(temperature=xr.DataArray(float(temperature), attrs={"units": "degC"}))
    mat = open_material(material, shifts=table, **(readers.get("material") or {}))
    sur = open_product(surface, "surface", groups=("descriptors",))
    res = fit_stage(measured, mat, sur, pressure, **kwargs)["fit"]
    if band is not None:
        res = _fit_band(res, mat, sur, pressure, band, {"temperature": temperature, "shifts": table})
    write_netcdf(res, out / "fit.nc", overwrite=overwrite)
    if temperature is None and "temperature" in measured.coords and measured["temperature"].size == 1:
        temperature = float(measured["temperature"])
    state = conditions_text(pressure if pressure is not None else _one_pressure(res),
                            _temperature_text(temperature, mat))
    figs.render(figs.fit_figures(res, state=state), out, overwrite=overwrite)
    for name in ("b", "tau0", "vc"):
        if name in res:
            print(f"{name} = {np.round(res[name].values, 6).tolist()}")
    print(f"wrote {out}/fit.nc")


def _fit_band(res, material, surface, pressure, band, simulate_kwargs):
    """``res`` with ``mu_simulated_quantile``/``_std`` from :func:`fricxr.uncertainty.fit_band` (``--draws``)."""
    from ..uncertainty import fit_band

    kw = {k: v for k, v in simulate_kwargs.items() if v is not None}
    q = fit_band(res, material, surface, pressure=pressure, draws=band["draws"], seed=band.get("seed", 0), **kw)
    res = res.assign(mu_simulated_quantile=q["mu_simulated_quantile"], mu_simulated_std=q["mu_simulated_std"])
    res.attrs.update({k: v for k, v in q.attrs.items() if k.startswith("uncertainty")})
    return res


PERSSON_OUTPUTS = ("persson.nc", "persson_mu.png", "persson_contact.png")


def open_softening(path):
    """A strain-softening input: a fricxr/xarray netCDF over ``strain`` or a text file of columns strain, f, g.

    Header lines (``#`` comments or column names) before the numbers are read for the strain's unit:
    ``# strain [%], f, g`` or ``strain (%)`` makes the strains percent; without one they are fractions [1].
    """
    path = Path(path)
    if not path.is_file():
        raise ReadError(f"strain-softening file {str(path)!r} does not exist or is not a file.")
    if path.suffix.lower() in (".nc", ".nc4", ".netcdf"):
        return open_product(path, "strain-softening")
    import xarray as xr

    rows, unit = _softening_rows(path)
    if rows.shape[1] != 3:
        raise ReadError(f"strain-softening file {str(path)!r} has {rows.shape[1]} columns; give strain, f, g.")
    return xr.Dataset({"storage_factor": ("strain", rows[:, 1]), "loss_factor": ("strain", rows[:, 2])},
                      coords={"strain": ("strain", rows[:, 0], {"units": unit})})


#: largest strain-softening text file read [bytes] (a table of f, g is a few kB; no whole-disk reads)
SOFTENING_MAX_BYTES = 16 * 1024 * 1024


def _softening_rows(path):
    """(rows, strain unit) of a strain-softening text file; the unit from a header naming the strain column."""
    from ..io._columns import unit_from_name

    with open(path, "rb") as handle:
        raw = handle.read(SOFTENING_MAX_BYTES + 1)
    if len(raw) > SOFTENING_MAX_BYTES:
        raise ReadError(f"strain-softening file {str(path)!r} is larger than {SOFTENING_MAX_BYTES >> 20} MB; a "
                        "table of strain, f, g is a few kB: check the file.")
    text = raw.decode("utf-8-sig", errors="replace")
    lines = text.splitlines()
    unit, body = "1", []
    for line in lines:
        cells = line.replace(",", " ").replace(";", " ").split()
        if not cells:
            continue
        if not line.lstrip().startswith("#"):
            try:
                body.append([float(c) for c in cells])
                continue
            except ValueError:
                pass
        if "strain" in line.lower():
            named = unit_from_name(line[line.lower().index("strain"):])
            if named is not None:
                unit = "%" if named.strip().lower() in ("%", "percent") else named.strip() or "1"
        if body and not line.lstrip().startswith("#"):
            raise ReadError(f"strain-softening file {str(path)!r}: the line {line[:60]!r} among the numbers is not "
                            "three numbers strain, f, g.")
    if unit not in ("1", "%", "-", ""):
        raise ReadError(f"strain-softening file {str(path)!r}: the strain column is in {unit!r}; give it as a fraction "
                        "[1] or in percent [%].")
    widths = {len(r) for r in body}
    if not body or len(widths) != 1:
        raise ReadError(f"strain-softening file {str(path)!r}: give three numeric columns strain [1], "
                        "f = E'(strain)/E'(0), g = E''(strain)/E''(0) (rows of unequal length or no numbers).")
    return np.asarray(body, dtype=float), "1" if unit in ("-", "") else unit


def run_persson(material, spectrum, out, *, conditions, parameters=None, options=None, readers=None, band=None,
                overwrite=False):
    """``fricxr persson``: material + PSD (or profile) → Persson's μ_visc(v) and P(q1) (netCDF + PNG).

    Parameters
    ----------
    material : path
        A fricxr netCDF file or a text master curve.
    spectrum : path
        A PSD file (netCDF ``psd`` or any file :func:`fricxr.io.read_psd` reads) or a profile
        (levelled, then its PSD); a profile PSD is made areal with :func:`fricxr.surface.psd_2d`
        (isotropic surface).
    out : path
        Output folder.
    conditions : dict
        ``pressure`` [Pa], ``velocity`` [m/s] (array), and optionally ``temperature`` [degC] and
        ``shifts`` (a shift-table file).
    parameters : dict, optional
        Keyword parameters of :func:`fricxr.friction.persson` that are not options (``q1`` [1/m]).
    options : PerssonOptions or dict, optional
        Persson's options (gamma, q1_from_slope, flash_temperature, strain_softening,
        material_representation, numerics; THEORY.md §16), passed to :func:`fricxr.friction.persson`
        as given.
    readers : dict, optional
        Reader options per file: ``{"material": {...}, "shifts": {...}, "spectrum": {...}}``.
    band : dict, optional
        ``{"draws": N, "seed": S}``: add ``mu_visc_quantile`` from the master curve's level uncertainty
        (a measured PSD stores none; THEORY.md §17).
    overwrite : bool
        Replace existing outputs.
    """
    from .. import surface
    from ..friction import PerssonOptions, persson
    from ..friction.options import resolve_options
    from ..plot import persson as pper

    out, readers = Path(out), readers or {}
    options = resolve_options(PerssonOptions, options, None, what="persson")
    velocity, pressure, temperature = (np.asarray(conditions["velocity"], dtype=float), conditions["pressure"],
                                       conditions.get("temperature"))
    shifts = conditions.get("shifts")
    check_free([out / name for name in PERSSON_OUTPUTS], overwrite)
    _check_velocities(float(velocity.min()), float(velocity.max()))
    table = None if shifts is None else open_shifts(shifts, **(readers.get("shifts") or {}))
    mat = open_material(material, shifts=table, **(readers.get("material") or {}))
    psd = open_psd(spectrum, **(readers.get("spectrum") or {}))
    if int(psd.attrs.get("psd_dimension", psd["psd"].attrs.get("psd_dimension", 1))) == 1:
        if "bins_per_decade" not in psd.attrs and psd.sizes["wavenumber"] > 200:
            from ..surface.psd import bin_psd

            psd = bin_psd(psd, 10)            # a raw periodogram is too noisy for the inverse Abel transform
        psd = surface.psd_2d(psd)
    kwargs = {k: v for k, v in {**(parameters or {}), "temperature": temperature, "shifts": table}.items()
              if v is not None}
    res = persson(mat, psd, velocity, pressure, detail=True, options=options, **kwargs)
    if band is not None:
        res = with_band(res, mat, psd, velocity, pressure, {**kwargs, "options": options}, band["draws"],
                        band.get("seed", 0), "persson")
    write_netcdf(res, out / "persson.nc", overwrite=overwrite)
    figs.render([("persson_mu.png", lambda: pper.theories(res, pressure=pressure, temperature=temperature)),
                 ("persson_contact.png", lambda: pper.contact(res, pressure=pressure, temperature=temperature))],
                out, overwrite=overwrite)
    at = f" at {temperature:g} degC" if temperature is not None else ""
    extras = ("; flash temperature" if options.flash_temperature else "") + \
        (f"; q1 at h'_rms = {options.q1_from_slope:g}" if options.q1_from_slope is not None else "") + \
        ("; strain softening" if options.strain_softening is not None else "")
    print(f"Persson: {velocity.size} velocities {velocity.min():g}-{velocity.max():g} m/s at {pressure:g} Pa{at}{extras}; "
          f"mu_visc {float(res.mu_visc.min()):.3g}-{float(res.mu_visc.max()):.3g}; wrote {out}/persson.nc")
