"""Fuzzing the readers and the archive with random files and random attributes (hypothesis).

Every input must end in one of: a valid Dataset (possibly with a fricxr warning), or a
:class:`~fricxr.FricxrError` with a message; never a raw exception, never code from a
file.  The default run tries a few dozen inputs per target (a few seconds); the
``slow`` run (``pytest -m slow tests/io/test_fuzz.py -s``) tries many more and prints
the table of outcomes by category.
"""

import collections
import json
import math
import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fricxr import fitresult
from fricxr.errors import FricxrError, FricxrWarning
from fricxr.io import open_dataset, read_dma, read_friction, read_master_curve, read_profile, read_shift_table
from fricxr.io import to_netcdf

OUTCOMES: collections.Counter = collections.Counter()
FAST, SLOW = 20, 300
READERS = {"read_profile": read_profile, "read_dma": read_dma, "read_master_curve": read_master_curve,
           "read_shift_table": read_shift_table, "read_friction": read_friction}

NAMES = ["x", "z", "height (µm)", "freq (Hz)", "f", "E' (Pa)", "E'' (MPa)", "G'", "G''", "T (°C)", "temperature",
         "log_aT", "aT", "log10 aT", "velocity (mm/s)", "v", "mu", "log10 v (m/s)", "line", "filler", "sample",
         "condition", "substrate", "높이 (μm)", "Set", "log(f)", "??", ""]
UNITS = ["mm", "um", "µm", "Pa", "MPa", "Hz", "rad/s", "cycles/min", "degC", "°C", "K", "1", "", "m/s", "mm/s",
         "phr", "xx", "-"]
PREAMBLE = ["name: A", "N = 10", "dx, 0.1 mm", "unit: um", "Tref: 40 °C", "reference temperature = 313.15 K",
            "# comment", "[Step]", "*****DATA*****", "Scan Data", "Variables\tFrequency", ""]
CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64).map(lambda v: f"{v:.6g}"),
    st.integers(-1000, 1000).map(str),
    st.floats(1e-3, 1e3).map(lambda v: f"{v:.4f}"),
    st.sampled_from(["", "NaN", "nan", "--", "1,5", "x", "1e999", "-0", '"3"', "S4K", "dry", "wet"]),
)


@st.composite
def table_files(draw):
    ncols = draw(st.integers(1, 5))
    nrows = draw(st.integers(0, 25))
    delim = draw(st.sampled_from([",", "\t", ";", " ", "  ", "|"]))
    lines = draw(st.lists(st.sampled_from(PREAMBLE), max_size=4))
    if draw(st.booleans()):
        prefix = draw(st.sampled_from(["", "# ", "#"]))
        lines.append(prefix + delim.join(draw(st.lists(st.sampled_from(NAMES), min_size=ncols, max_size=ncols))))
        if draw(st.booleans()):
            lines.append(delim.join(draw(st.lists(st.sampled_from(UNITS), min_size=ncols, max_size=ncols))))
    for _ in range(nrows):
        lines.append(delim.join(draw(st.lists(CELLS, min_size=ncols, max_size=ncols))))
    text = draw(st.sampled_from(["\n", "\r\n", "\r"])).join(lines) + draw(st.sampled_from(["\n", ""]))
    cut = draw(st.integers(0, 6))
    if cut and len(text) > cut:
        text = text[:-cut]
    enc = draw(st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "latin-1", "cp949", "cp1252"]))
    data = text.encode(enc, errors="replace")
    if draw(st.integers(0, 9)) == 0:
        data += draw(st.binary(max_size=8))
    return data


@st.composite
def plausible_files(draw):
    """A file of one reader's format, made plausible and then perturbed: (reader, bytes, kwargs)."""
    kind = draw(st.sampled_from(list(READERS)))
    n = draw(st.integers(2, 40))
    num = st.one_of(st.floats(0.01, 1e3), st.floats(0.01, 1e3), st.floats(-1e3, 1e3)).map(lambda v: f"{v:.5g}")
    sep = draw(st.sampled_from([",", "\t", " ", ";"]))
    kwargs = {}
    if kind == "read_profile":
        head = draw(st.sampled_from(["x,z\nmm,um", "# x (mm)  height (um)", "x (mm),height (µm)", "",
                                     "name: A\nunit: mm\nx,h"]))
        if head == "":
            kwargs = {"x_unit": "mm", "height_unit": "um"}
        n = draw(st.integers(12, 60))  # at least 16 points are needed: a few short files stay
        xs = 0.1 * np.arange(n)
        fault = draw(st.sampled_from(["none", "none", "none", "repeat", "step back", "reversed"]))
        k = draw(st.integers(1, n - 1))
        if fault == "repeat":
            xs[k] = xs[k - 1]
        elif fault == "step back":
            xs[k] = xs[k - 1] - 0.05
        elif fault == "reversed":
            xs = xs[::-1]
        rows = [f"{x:.3f}{sep}{draw(st.one_of(num, st.just('NaN')))}" for x in xs]
    elif kind in ("read_dma", "read_master_curve"):
        temps = draw(st.lists(st.sampled_from([-20, 0, 20, 40]), min_size=1, max_size=3, unique=True))
        freqs = draw(st.lists(st.sampled_from([0.1, 1, 10, 100]), min_size=2, max_size=4, unique=True))
        if kind == "read_dma":
            head = draw(st.sampled_from(["T,f,G',G''\ndegC,Hz,MPa,MPa", "# T (°C)  f (Hz)  G' (Pa)  G'' (Pa)",
                                         "temperature,frequency,storage_modulus,loss_modulus\nK,rad/s,kPa,kPa"]))
            rows = [sep.join([str(t), str(f), draw(num), draw(num)]) for t in temps for f in freqs]
            kwargs = {"deformation": "shear"}
        else:
            head = draw(st.sampled_from(["# Tref: 40 °C\n# freq (Hz)  E' (Pa)  E'' (Pa)", "f,E',E''\nHz,MPa,MPa",
                                         "log10 f (Hz),E' (Pa),E'' (Pa)"]))
            rows = [sep.join([str(f), draw(num), draw(num)]) for f in freqs]
            kwargs = {} if "Tref" in head else {"reference_temperature": 20.0}
    elif kind == "read_shift_table":
        head = draw(st.sampled_from(["T,log_aT\ndegC,1", "# T (°C)  aT", "T (K),log10 aT", "Tref = 20 C\nT,log_aT"]))
        temps = sorted(draw(st.lists(st.integers(-30, 90), min_size=2, max_size=8, unique=True)))
        rows = [f"{t}{sep}{draw(num)}" for t in temps]
    else:
        head = draw(st.sampled_from(["velocity,mu\nmm/s,1", "# log10 v (m/s)  mu", "v (m/s),mu,condition"]))
        vs = draw(st.lists(st.floats(1e-4, 30), min_size=2, max_size=12, unique=True))
        rows = [sep.join([f"{v:.6g}" if "log" not in head else f"{np.log10(v):.5f}", draw(num)]
                         + (["dry"] if "condition" in head else [])) for v in vs]
    if sep != ",":
        head = head.replace(",", sep)
    text = (head + "\n" if head else "") + "\n".join(rows) + draw(st.sampled_from(["\n", ""]))
    cut = draw(st.sampled_from([0, 0, 0, 1, 2, 3]))
    if cut:
        text = text[:-cut]
    enc = draw(st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "latin-1", "cp1252"]))
    return kind, text.encode(enc, errors="replace"), kwargs


def _run(category, fn, *args, **kwargs):
    """Call fn; record and return the outcome; raise on a raw (non-fricxr) exception."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = fn(*args, **kwargs)
        except FricxrError as exc:
            assert str(exc).strip(), f"{category}: empty message from {type(exc).__name__}"
            outcome = f"FricxrError: {type(exc).__name__}"
            result = None
        except Exception as exc:  # noqa: BLE001 - exactly what the fuzzing looks for
            OUTCOMES[(category, f"RAW {type(exc).__name__}")] += 1
            raise AssertionError(f"{category}: raw {type(exc).__name__}: {exc}") from exc
        else:
            outcome = "result"
    if result is not None and any(issubclass(w.category, FricxrWarning) for w in caught):
        outcome = "result + fricxr warning"
    OUTCOMES[(category, outcome)] += 1
    return result


def _readers(data, tmp_path, n, what="text table"):
    path = tmp_path / f"f{n}.txt"
    path.write_bytes(data)
    for name, reader in READERS.items():
        kwargs = {"reference_temperature": 20.0} if name == "read_master_curve" else {}
        if name == "read_dma":
            kwargs = {"deformation": "shear"}
        ds = _run(f"{what} -> {name}", reader, path, **kwargs)
        if ds is not None:
            assert isinstance(ds, xr.Dataset) and ds.sizes


_counter = iter(range(10 ** 9))


def _fuzz_readers_tables(data, tmp_path_factory):
    _readers(data, tmp_path_factory.mktemp("fz"), next(_counter))


def _fuzz_readers_plausible(case, tmp_path_factory):
    kind, data, kwargs = case
    path = tmp_path_factory.mktemp("fp") / "lab.txt"
    path.write_bytes(data)
    ds = _run(f"lab-like file -> {kind}", READERS[kind], path, **kwargs)
    if ds is not None:
        for name, var in ds.data_vars.items():
            assert "units" in var.attrs or var.dtype.kind not in "f" or name.endswith("flag"), name


def _fuzz_readers_random_bytes(data, tmp_path_factory):
    _readers(data, tmp_path_factory.mktemp("fb"), next(_counter), "random bytes")


# -------------------------------------------------------------------- real files, mutated

_ROOT = __import__("pathlib").Path(__file__).parents[2] / "datasets"
REAL = {
    "captif": ("read_profile", _ROOT / "captif_station0" / "20211011_aylesbury_dec_station_0.dat"),
    "dektak": ("read_profile", _ROOT / "dektak" / "dektak-1.csv"),
    "trios": ("read_dma", _ROOT / "ares_3m468mp" / "test_frequency_sweep_tts_ARES.txt"),
    "eplexor": ("read_dma", _ROOT / "eplexor_raw" / "freq_Eplexor_raw.xls"),
    "eplexor master": ("read_master_curve", _ROOT / "eplexor_master" / "freq_Eplexor_master.xls"),
}
_REAL_BYTES: dict = {}


def _real(name):
    if name not in _REAL_BYTES:
        _REAL_BYTES[name] = REAL[name][1].read_bytes()
    return _REAL_BYTES[name]


def _fuzz_mutated_real_files(name, edits, tmp_path_factory):
    raw = bytearray(_real(name))
    for kind, pos, length, byte in edits:
        pos %= len(raw)
        if kind == "flip":
            raw[pos] = byte
        elif kind == "delete":
            del raw[pos:pos + length]
        elif kind == "insert":
            raw[pos:pos] = bytes([byte]) * length
        elif kind == "truncate":
            del raw[max(1, pos):]
        if not raw:
            raw = bytearray(b"x")
    reader, src = REAL[name]
    path = tmp_path_factory.mktemp("fm") / src.name
    path.write_bytes(bytes(raw))
    _run(f"mutated {name} file -> {reader}", READERS[reader], path)


# -------------------------------------------------------------------- archive attributes

_leaf = st.one_of(
    st.none(), st.booleans(), st.integers(-2 ** 80, 2 ** 80), st.floats(allow_nan=False), st.text(max_size=12),
    st.complex_numbers(allow_nan=False, allow_infinity=False, max_magnitude=1e10),
    st.sampled_from([np.float16(1.5), np.int8(-3), np.uint64(2 ** 63 + 1), np.float32(0.1), np.bool_(True),
                     np.str_("ab"), np.datetime64("2021-03-04T05:06"), np.complex64(1 - 2j)]),
    st.lists(st.floats(allow_nan=False), min_size=0, max_size=4).map(np.array),
    st.lists(st.integers(-5, 5), min_size=1, max_size=6).map(lambda v: np.array(v, dtype="i2")),
    st.lists(st.booleans(), min_size=1, max_size=3).map(np.array),
)
_values = st.recursive(_leaf, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.lists(inner, max_size=3).map(tuple),
    st.dictionaries(st.one_of(st.text(max_size=5), st.integers(-3, 3)), inner, max_size=3)), max_leaves=8)
_names = st.text(min_size=1, max_size=10)


def _same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return type(a) is type(b) and a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b)
    if isinstance(a, np.generic) or isinstance(b, np.generic):
        return type(a) is type(b) and (a == b or (a != a and b != b))
    if isinstance(a, dict):
        return type(b) is dict and list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return type(a) is type(b) and a == b


def _roundtrip(attrs, var_attrs, tmp_path, n):
    ds = xr.Dataset({"v": ("x", [1.0, 2.0, np.nan], var_attrs)}, coords={"x": [0, 1, 2]}, attrs=attrs)
    path = tmp_path / f"a{n}.nc"
    written = _run("random attrs -> to_netcdf", to_netcdf, ds, path)
    if written is None:
        assert not path.exists()
        return
    back = _run("random attrs -> open_dataset", open_dataset, path)
    assert back is not None
    for src, got in ((attrs, back.attrs), (var_attrs, back.v.attrs)):
        assert list(got) == list(src)
        for k in src:
            assert _same(src[k], got[k]), (k, src[k], got[k])
    np.testing.assert_array_equal(back.v.values, [1.0, 2.0, np.nan])


def _fuzz_archive_attrs(attrs, var_attrs, tmp_path_factory):
    _roundtrip(attrs, var_attrs, tmp_path_factory.mktemp("fa"), next(_counter))


_arrays = st.one_of(
    st.lists(st.floats(width=16, allow_nan=False), min_size=3, max_size=3).map(lambda v: np.array(v, "f2")),
    st.lists(st.complex_numbers(allow_infinity=False, max_magnitude=1e300), min_size=3, max_size=3).map(np.array),
    st.lists(st.text(max_size=6), min_size=3, max_size=3).map(np.array),
    st.lists(st.one_of(st.none(), st.text(max_size=6)), min_size=3, max_size=3).map(lambda v: np.array(v, object)),
    st.lists(st.booleans(), min_size=3, max_size=3).map(np.array),
    st.lists(st.integers(0, 2 ** 64 - 1), min_size=3, max_size=3).map(lambda v: np.array(v, "u8")),
    st.lists(st.integers(-128, 127), min_size=3, max_size=3).map(lambda v: np.array(v, "i1")),
    st.lists(st.floats(allow_nan=True), min_size=3, max_size=3).map(np.array),
)


def _fuzz_archive_variables(arrays, tmp_path_factory):
    ds = xr.Dataset({f"v{i}": ("x", a) for i, a in enumerate(arrays)}, coords={"x": [0, 1, 2]})
    path = tmp_path_factory.mktemp("fv") / "v.nc"
    if _run("random variables -> to_netcdf", to_netcdf, ds, path) is None:
        return
    back = _run("random variables -> open_dataset", open_dataset, path)
    xr.testing.assert_identical(back, ds)
    for name in ds:
        assert back[name].dtype == ds[name].dtype, name


# -------------------------------------------------------------------- damaged archives

def _valid_file(tmp_path):
    ds = xr.Dataset({"v": ("x", np.arange(50.0), {"units": "m", "ok": True})}, coords={"x": np.arange(50)},
                    attrs={"d": {1: 2}, "flag": False})
    return to_netcdf(ds, tmp_path / "valid.nc").read_bytes()


def _fuzz_damaged_archives(cut, flips, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fd")
    raw = bytearray(_valid_file(tmp))
    for pos, byte in flips:
        raw[pos % len(raw)] = byte
    raw = raw[: max(1, len(raw) - cut)] if cut % 3 == 0 else raw
    path = tmp / "damaged.nc"
    path.write_bytes(bytes(raw))
    _run("damaged archive -> open_dataset", open_dataset, path)


_json = st.recursive(st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=8)),
                     lambda inner: st.one_of(st.lists(inner, max_size=4),
                                             st.dictionaries(st.text(max_size=8), inner, max_size=4)), max_leaves=12)


def _fuzz_encoding_records(record, tmp_path_factory):
    path = tmp_path_factory.mktemp("fe") / "r.nc"
    xr.Dataset({"v": ("x", [1.0, 2.0])}, coords={"x": [0, 1]},
               attrs={"a": "text", "fricxr_encoding": record}).to_netcdf(path, engine="netcdf4")
    _run("crafted fricxr_encoding -> open_dataset", open_dataset, path)


def _fuzz_fit_parameter_text(text):
    ds = xr.Dataset({"correlation": (("parameter", "parameter_2"), [[1.0]])},
                    coords={"parameter": ["a"], "parameter_2": ["a"]}, attrs={"lmfit_params": text})
    ds["a"] = 1.0
    _run("crafted lmfit_params -> fitresult.parameters", fitresult.parameters, ds)


# -------------------------------------------------------------------- fast and slow versions

def _make(body, fast, **strategies):
    opts = dict(deadline=None, suppress_health_check=list(HealthCheck))
    quick = settings(max_examples=fast, **opts)(given(**strategies)(body))
    slow = pytest.mark.slow(settings(max_examples=SLOW, **opts)(given(**strategies)(body)))
    return quick, slow


test_fuzz_readers_tables, test_fuzz_readers_tables_slow = _make(_fuzz_readers_tables, FAST, data=table_files())
test_fuzz_readers_plausible, test_fuzz_readers_plausible_slow = _make(_fuzz_readers_plausible, FAST, case=plausible_files())
test_fuzz_readers_random_bytes, test_fuzz_readers_random_bytes_slow = _make(_fuzz_readers_random_bytes, FAST // 2, data=st.binary(max_size=400))
test_fuzz_mutated_real_files, test_fuzz_mutated_real_files_slow = _make(
    _fuzz_mutated_real_files, FAST // 2, name=st.sampled_from(sorted(REAL)), edits=st.lists(st.tuples(
        st.sampled_from(["flip", "flip", "delete", "insert", "truncate"]), st.integers(0, 10 ** 6),
        st.integers(1, 200), st.integers(0, 255)), min_size=1, max_size=4))
test_fuzz_archive_attrs, test_fuzz_archive_attrs_slow = _make(_fuzz_archive_attrs, FAST, attrs=st.dictionaries(_names, _values, max_size=4), var_attrs=st.dictionaries(
    st.one_of(_names, st.sampled_from(["_FillValue", "scale_factor", "missing_value", "units", "calendar"])),
    _values, max_size=3))
test_fuzz_archive_variables, test_fuzz_archive_variables_slow = _make(
    _fuzz_archive_variables, FAST // 2, arrays=st.lists(_arrays, min_size=1, max_size=4))
test_fuzz_damaged_archives, test_fuzz_damaged_archives_slow = _make(_fuzz_damaged_archives, FAST, cut=st.integers(0, 20000), flips=st.lists(st.tuples(st.integers(0, 20000), st.integers(0, 255)), max_size=6))
test_fuzz_encoding_records, test_fuzz_encoding_records_slow = _make(_fuzz_encoding_records, FAST, record=st.one_of(_json.map(json.dumps), st.text(max_size=30),
                        st.fixed_dictionaries({"variables": st.dictionaries(st.sampled_from(["v", "x"]), _json),
                                               "attrs": st.dictionaries(st.sampled_from(["a", "__renamed__"]),
                                                                        _json)}).map(json.dumps)))
test_fuzz_fit_parameter_text, test_fuzz_fit_parameter_text_slow = _make(_fuzz_fit_parameter_text, FAST // 4, text=st.one_of(_json.map(json.dumps), st.fixed_dictionaries({"params": st.lists(st.one_of(
    st.lists(_json, min_size=6, max_size=11), st.dictionaries(st.sampled_from(
        ["name", "value", "vary", "expr", "min", "max", "stderr", "correl"]), _json))), "unique_symbols": _json}
    ).map(json.dumps)))


def teardown_module(module):
    if OUTCOMES:
        width = max(len(c) for c, _ in OUTCOMES)
        print("\n" + "\n".join(f"{c:<{width}}  {o:<32} {n:6d}" for (c, o), n in sorted(OUTCOMES.items())))
