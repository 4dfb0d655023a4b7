"""Bundled datasets, loaded by name.

``load("busse2010_surfaces")``, ``load("busse2010_materials")`` and
``load("busse2010_friction_parameters")`` give the parameter tables of the reference
study (Busse, Le Gal, Klüppel 2010; THEORY.md §0.1, Tables 1, 3, 4) as labelled
Datasets in SI units.  The other names give real instrument files (with their licenses
in the package) parsed by the :mod:`fricxr.io` readers.  :func:`available` lists them.

The files live in the top-level ``datasets/`` folder of the source tree, installed as
the package data ``fricxr.bundled``.
"""

from __future__ import annotations

import contextlib
import importlib.resources
from pathlib import Path

import numpy as np
import xarray as xr

from .. import schema
from .. import units as _units
from ..errors import ReadError

CITATION = ("L. Busse, A. Le Gal, M. Klüppel: Modelling of Dry and Wet Friction of Silica Filled Elastomers on "
            "Self-Affine Road Surfaces. In: D. Besdo et al. (eds.), Elastomere Friction, Lecture Notes in Applied "
            "and Computational Mechanics 51, Springer, Berlin (2010) 1-26.")

_TABLES = {
    "busse2010_surfaces": ("busse2010_surfaces.csv", "Table 1: surface descriptors of granite and asphalt"),
    "busse2010_materials": ("busse2010_materials.csv", "Table 3: material parameters of S-SBR with 0-80 phr silica"),
    "busse2010_friction_parameters": ("busse2010_friction_parameters.csv",
                                      "Table 4: fitted excitation-depth and adhesion parameters"),
}

#: name -> (relative file, reader, keyword arguments, description)
_FILES = {
    "ares_3m468mp": ("ares_3m468mp/test_frequency_sweep_tts_ARES.txt", "read_dma", {},
                     "TA ARES-G2 shear sweeps of 3M 468MP, 20 T x 17 f (MIT, hermes-rheo)"),
    "eplexor_raw": ("eplexor_raw/freq_Eplexor_raw.xls", "read_dma", {},
                    "Eplexor tensile sweeps, EMS-CA, 21 T x 10 f (BSD-3-Clause, pyvisco)"),
    "eplexor_master": ("eplexor_master/freq_Eplexor_master.xls", "read_master_curve", {},
                       "Eplexor tensile master curve at 25 degC (BSD-3-Clause, pyvisco)"),
    "eplexor_master_shifts": ("eplexor_master/freq_Eplexor_master.xls", "read_shift_table", {},
                              "Eplexor shift list with WLF C1, C2 (BSD-3-Clause, pyvisco)"),
    "captif_station0": ("captif_station0/20211011_aylesbury_dec_station_0.dat", "read_profile", {},
                        "CAPTIF laser road-texture profile, plates trimmed (MIT, captif-slp)"),
    "dektak": ("dektak/dektak-1.csv", "read_profile", {},
               "Dektak stylus line scan, non-uniform x (MIT, SurfaceTopography)"),
    # SYNTHETIC replica of the reference study (datasets/virtual_lab/SOURCE.md)
    "virtual_lab_dma": ("virtual_lab/dma_sweeps.nc", "open_dataset", {},
                        "SYNTHETIC shear sweeps of S0K-S8K, filler x 23 T x 13 f (virtual lab)"),
    "virtual_lab_profiles": ("virtual_lab/profiles.nc", "open_dataset", {},
                             "SYNTHETIC granite/asphalt profiles with the Table 1 descriptors (virtual lab)"),
    "virtual_lab_friction": ("virtual_lab/friction.nc", "open_dataset", {},
                             "SYNTHETIC wet/dry friction, condition x filler x substrate x velocity (virtual lab)"),
    # SYNTHETIC lab exports, raw text as labs write them (datasets/lab_example/SOURCE.md)
    "lab_master_curve": ("lab_example/tread_master_curve.txt", "read_master_curve", {},
                         "SYNTHETIC tensile tread master curve at 40 degC, CP1252, '#' header (lab example)"),
    "lab_shifts": ("lab_example/tread_shifts.txt", "read_shift_table", {},
                   "SYNTHETIC shift table with linear aT, aT = 1 at 40 degC (lab example)"),
    "lab_profile": ("lab_example/replica_road_profile.txt", "read_profile", {},
                    "SYNTHETIC replica road profile in um with a metadata preamble and dropouts (lab example)"),
    "lab_dry_friction": ("lab_example/dry_friction_20C.txt", "read_friction", {},
                         "SYNTHETIC dry friction at 20 degC, 12.3 kPa, log10 v and mu (lab example)"),
}

def available() -> list[str]:
    """Names accepted by :func:`load`.

    Examples
    --------
    >>> "busse2010_surfaces" in available() and "ares_3m468mp" in available()
    True
    """
    return sorted(_TABLES) + sorted(_FILES)


def describe() -> dict[str, str]:
    """One-line description of every bundled dataset.

    Examples
    --------
    >>> describe()["busse2010_surfaces"]
    'Table 1: surface descriptors of granite and asphalt'
    """
    out = {name: desc for name, (_, desc) in _TABLES.items()}
    out.update({name: spec[3] for name, spec in _FILES.items()})
    return out


def _root():
    try:
        return importlib.resources.files("fricxr.bundled")
    except ModuleNotFoundError:
        # running from a source checkout that is not installed as a regular package
        return Path(__file__).resolve().parents[2] / "datasets"


def _resource(relative: str):
    res = _root()
    for part in relative.split("/"):  # one level at a time (MultiplexedPath takes one argument)
        res = res.joinpath(part)
    return res


@contextlib.contextmanager
def _file(relative: str):
    res = _resource(relative)
    if not res.is_file():
        raise ReadError(f"bundled file {relative!r} is missing from the installation ({_root()}); "
                        "reinstall fricxr (pip install --force-reinstall fricxr).")
    with importlib.resources.as_file(res) as p:
        yield Path(p)


def path(name: str) -> Path:
    """Filesystem path of a bundled real-data file (for passing to a reader yourself).

    Examples
    --------
    >>> path("dektak").name
    'dektak-1.csv'
    """
    if not isinstance(name, str) or name not in _FILES:
        raise ReadError(f"{str(name)[:40]!r} is not a bundled file; files are {sorted(_FILES)}.")
    with _file(_FILES[name][0]) as p:
        return p


def load(name: str) -> xr.Dataset:
    """Load a bundled dataset by name (see :func:`available`).

    Returns
    -------
    xarray.Dataset
        ``busse2010_surfaces``: D1, D2 [1], xi_perp, xi_par, lambda2 [m], s [1] over
        ``substrate``.  ``busse2010_materials``: modulus_ratio_tsweep,
        modulus_ratio_fsweep, m, n [1] over ``filler`` [phr] with label coordinate
        ``sample``.  ``busse2010_friction_parameters``: b [1], tau0 [Pa], vc [m/s] over
        ``filler`` x ``substrate`` (NaN where the chapter has no value).  Real-file
        names: the reader's Dataset (with its warnings, e.g. masked points).

    Examples
    --------
    >>> surfaces = load("busse2010_surfaces")
    >>> surfaces["substrate"].values.tolist(), surfaces["xi_par"].attrs["units"]
    (['granite', 'asphalt'], 'm')
    """
    if not isinstance(name, str):
        raise ReadError(f"load: {str(name)[:40]!r} is not a dataset name; see fricxr.datasets.available().")
    if name in _TABLES:
        return _load_table(name)
    if name in _FILES:
        rel, reader, kwargs, desc = _FILES[name]
        from .. import io as _io

        with _file(rel) as p:
            ds = getattr(_io, reader)(p, **kwargs)
        ds.attrs.update(dataset_name=name, dataset_description=desc,
                        dataset_license_file=f"fricxr.bundled/{rel.split('/')[0]}/LICENSE")
        return ds
    raise ReadError(f"unknown dataset {name!r}; available: {available()}.")


def _read_csv(relative):
    with _file(relative) as p:
        lines = [ln.split(",") for ln in p.read_text(encoding="utf-8").strip().splitlines()]
    names, units, rows = lines[0], lines[1], lines[2:]
    cols = {n: [r[j] for r in rows] for j, n in enumerate(names)}
    return cols, dict(zip(names, units))


def _numeric(cols, units, name):
    canon = schema.canonical_unit(name)
    values = np.array([float(v) for v in cols[name]])
    return _units.to_canonical(values, units[name], canon, what=f"{name}"), canon


def _var(dims, values, name, canon):
    long_name = schema.VARIABLES[name][1]
    return (dims, values, {"units": canon, "long_name": long_name})


def _column(dims, cols, units, name):
    values, canon = _numeric(cols, units, name)
    return _var(dims, values, name, canon)


def _attrs(name, relative):
    return {"title": _TABLES[name][1], "citation": CITATION, "source": f"{_TABLES[name][1].split(':')[0]} of the chapter",
            "source_file": relative, "transcribed_in": "fricxr datasets/SOURCE.md, THEORY.md §0.1"}


def _load_table(name):
    rel = _TABLES[name][0]
    cols, units = _read_csv(rel)
    if name == "busse2010_surfaces":
        data = {v: _column(("substrate",), cols, units, v) for v in ("D1", "D2", "xi_perp", "xi_par", "lambda2", "s")}
        ds = xr.Dataset(data, coords={"substrate": ("substrate", np.array(cols["substrate"]),
                                                    {"long_name": schema.VARIABLES["substrate"][1]})},
                        attrs={**_attrs(name, rel), "note": "printed xi_par/xi_perp 7.96 (granite) is not stored; "
                               "2490/310 = 8.03 (THEORY.md §10, A19)"})
        return schema.validate(ds, "descriptors")
    filler, _ = _numeric(cols, units, "filler")
    if name == "busse2010_materials":
        data = {v: _column(("filler",), cols, units, v) for v in ("modulus_ratio_tsweep", "modulus_ratio_fsweep", "m", "n")}
        ds = xr.Dataset(data, coords=_filler_coords(filler, cols["sample"]),
                        attrs={**_attrs(name, rel), "note": "n as printed; differs from (1 - m)/(2 - m) by up to "
                               "0.013 (THEORY.md §10, A13)"})
        return ds
    # friction parameters: long table -> filler x substrate
    levels_f, idx_f = np.unique(filler, return_index=True)
    samples = [cols["sample"][i] for i in idx_f]
    subs = list(dict.fromkeys(cols["substrate"]))
    data = {}
    for v in ("b", "tau0", "vc"):
        values, canon = _numeric(cols, units, v)
        grid = np.full((levels_f.size, len(subs)), np.nan)
        for f, s, x in zip(filler, cols["substrate"], values):
            grid[np.searchsorted(levels_f, f), subs.index(s)] = x
        data[v] = _var(("filler", "substrate"), grid, v, canon)
    coords = _filler_coords(levels_f, samples)
    coords["substrate"] = ("substrate", np.array(subs), {"long_name": schema.VARIABLES["substrate"][1]})
    return xr.Dataset(data, coords=coords, attrs={**_attrs(name, rel), "note": "NaN: no value in the chapter "
                                                   "(S0K on asphalt); b from wet, tau0 and vc from dry friction fits"})


def _filler_coords(filler, samples):
    return {"filler": ("filler", np.asarray(filler, float), {"units": "phr", "long_name": schema.VARIABLES["filler"][1]}),
            "sample": ("filler", np.array(samples), {"long_name": schema.VARIABLES["sample"][1]})}


__all__ = ["load", "available", "describe", "path", "CITATION"]
