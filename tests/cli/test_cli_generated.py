"""Options all the way down (issue 25): the CLI's option flags are generated from the options dataclasses.

Each command's flags are compared with the fields of its options class (computed here from
``dataclasses.fields``, independently of the generator), ``--show-options`` output read back
through ``--options`` gives the same options object, flags override the file field by field,
an unknown key is refused listing the known ones, and ``fricxr simulate --closure persson``
equals the API.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import warnings

import numpy as np
import pytest

import fricxr
from fricxr import cli
from fricxr.dma import ShiftOptions
from fricxr.friction import FitOptions, PerssonOptions, SimulateOptions

#: command -> its options class and a command line that parses (no file is opened before the options)
COMMANDS = {
    "simulate": (SimulateOptions, ["simulate", "--material", "m.nc", "--surface", "s.nc"]),
    "fit": (FitOptions, ["fit", "mu.csv", "--material", "m.nc", "--surface", "s.nc"]),
    "persson": (PerssonOptions, ["persson", "m.nc", "psd.txt", "--pressure", "1e4"]),
    "mastercurve": (ShiftOptions, ["mastercurve", "sweep.txt"]),
}


def _fields(cls) -> set:
    """Every field name of ``cls``, nested options classes flattened (the API's keyword overrides)."""
    out = set()
    for f in dataclasses.fields(cls):
        out |= _fields(type(f.default)) if dataclasses.is_dataclass(f.default) else {f.name}
    return out


def _sub(command):
    parser = cli._parser(command)
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[command]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_options_field_is_a_flag_and_every_field_flag_a_field(command):
    cls, _ = COMMANDS[command]
    sub = _sub(command)
    generated = {a.dest.split(":", 1)[1]: a for a in sub._actions if a.dest.startswith("option:")}
    assert set(generated) == _fields(cls)
    for name, action in generated.items():
        assert "--" + name.replace("_", "-") in action.option_strings
        assert action.help and "default:" in action.help            # help from the class's docstring
    if command == "simulate":
        assert "--closure" in sub._option_string_actions


@pytest.mark.parametrize("command", COMMANDS)
def test_the_flags_read_from_the_source_equal_those_of_the_imported_class(command):
    """The parser is built from the options module's source (no theory imported); it equals the class's flags."""
    from fricxr import _cli_fields as gen

    cls, _ = COMMANDS[command]
    target = f"{cls.__module__}:{cls.__name__}"
    from_source, from_class = gen.source_flags(target), gen.field_flags(cls)

    def plain(f):
        kw = {k: v for k, v in f.kwargs.items() if k != "type"}
        return f.name, f.flag, f.is_file, repr(kw), type(f.kwargs.get("type")).__name__

    assert [plain(f) for f in from_source] == [plain(f) for f in from_class]


def test_building_a_command_imports_no_theory():
    import subprocess
    import sys

    code = ("import sys; from fricxr import cli; cli._parser('simulate'); cli._parser('fit'); "
            "cli._parser('persson'); cli._parser('mastercurve'); "
            "print(*[int(m in sys.modules) for m in ('fricxr.friction', 'fricxr.dma', 'scipy', 'numba', 'lmfit')])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["0", "0", "0", "0", "0"]


def test_the_flag_types_follow_the_field_types():
    sub = _sub("persson")
    ns = sub.parse_args(["m.nc", "p.txt", "--pressure", "1e4", "--flash-temperature", "--q-per-decade", "30",
                         "--wlf", "4", "100", "--gamma", "0.5"])
    assert vars(ns)["option:flash_temperature"] is True and vars(ns)["option:q_per_decade"] == 30
    assert vars(ns)["option:wlf"] == [4.0, 100.0] and vars(ns)["option:gamma"] == 0.5
    with pytest.raises(SystemExit):
        sub.parse_args(["m.nc", "p.txt", "--pressure", "1e4", "--gamma", "2"])   # gamma's physical range
    assert vars(_sub("mastercurve").parse_args(["f.txt", "--quantities", "storage", "loss"]))["option:quantities"] \
        == ["storage", "loss"]


def _show(argv, capsys) -> str:
    assert cli.main(argv) == 0
    return capsys.readouterr().out


@pytest.mark.parametrize("fmt", ["json", "toml"])
@pytest.mark.parametrize("command, flags, expected", [
    ("simulate", ["--closure", "persson", "--penetration", "summit", "--wlf", "4", "100", "--n", "0.3"],
     SimulateOptions(closure="persson", penetration="summit", wlf=(4.0, 100.0), n=0.3)),
    ("fit", ["--residual", "linear", "--b-range", "2", "40", "--condition", "dry", "--engine", "numpy"],
     FitOptions(residual="linear", b_range=(2.0, 40.0), condition=("dry",), model=SimulateOptions(engine="numpy"))),
    ("persson", ["--gamma", "0.45", "--flash-temperature", "--q1-slope", "1.0"],
     PerssonOptions(gamma=0.45, flash_temperature=True, q1_from_slope=1.0)),
    ("mastercurve", ["--quantities", "storage", "--pinned", '{"50": -1.5}', "--refine"],
     ShiftOptions(quantities=("storage",), pinned={50.0: -1.5}, refine=True)),
])
def test_show_options_round_trips_through_options(command, flags, expected, fmt, tmp_path, capsys):
    cls, base = COMMANDS[command]
    text = _show(base + flags + ["--show-options", fmt], capsys)
    path = tmp_path / f"opts.{fmt}"
    path.write_text(text)
    assert _show(base + ["--options", str(path), "--show-options", fmt], capsys) == text   # read back: the same
    if fmt == "json":
        doc = json.loads(text)
        assert set(doc) == {f.name for f in dataclasses.fields(cls)}
        assert fricxr._options.resolve_options(cls, fricxr._options._numbers(doc), what="test") == expected
    # the show needs no input file (the positional files and --material are not required for it)
    assert _show([command, "--options", str(path), "--show-options", fmt], capsys) == text


def test_flags_override_the_file_field_by_field(tmp_path, capsys):
    path = tmp_path / "o.json"
    path.write_text(json.dumps({"penetration": "summit", "engine": "numpy"}))
    doc = json.loads(_show(["simulate", "--options", str(path), "--engine", "numba", "--show-options"], capsys))
    assert (doc["penetration"], doc["engine"], doc["closure"]) == ("summit", "numba", "chapter")


def test_a_nested_model_table_and_its_flags_in_fit(tmp_path, capsys):
    path = tmp_path / "o.toml"
    path.write_text('residual = "linear"\n[model]\npenetration = "summit"\n')
    doc = json.loads(_show(["fit", "--options", str(path), "--closure", "persson", "--show-options"], capsys))
    assert doc["residual"] == "linear" and doc["model"]["penetration"] == "summit"
    assert doc["model"]["closure"] == "persson"


@pytest.mark.parametrize("content, suffix, needle", [
    ('{"penetraton": "summit"}', ".json", "unknown options field 'penetraton'; the options are allow, closure"),
    ('{"penetration": "deep"}', ".json", "--penetration deep: use 'nominal'"),
    ('[1, 2]', ".json", "the top level must be a table"),
    ('{"closure": ', ".json", "not valid JSON"),
    ('closure = ', ".toml", "not valid TOML"),
    ('closure: persson', ".yaml", "give a .json or .toml file"),
])
def test_a_bad_options_file_is_one_clear_error(content, suffix, needle, tmp_path, capsys):
    path = tmp_path / f"o{suffix}"
    path.write_text(content)
    assert cli.main(["simulate", "--material", "m.nc", "--surface", "s.nc", "--options", str(path),
                     "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("fricxr: error: simulate:") and "\n" not in err and needle in err, err
    assert not (tmp_path / "out").exists()


def test_a_renamed_shift_keyword_names_its_new_name():
    sweeps = fricxr.datasets.load("virtual_lab_dma").isel(filler=0)[["storage_modulus", "loss_modulus"]]
    with pytest.raises(fricxr.SchemaError, match="'overrides' is now 'pinned'.*the options are bounds"):
        fricxr.dma.shift_factors(sweeps, 20.0, overrides={50.0: -1.0})


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    from fricxr.datasets import virtual_lab

    folder = tmp_path_factory.mktemp("generated")
    material = virtual_lab.materials().isel(filler=0, drop=True)
    surface = virtual_lab.surfaces().sel(substrate="granite", drop=True)
    paths = {"material": folder / "material.nc", "surface": folder / "surface.nc"}
    fricxr.io.to_netcdf(material, paths["material"])
    fricxr.io.to_netcdf(surface, paths["surface"])
    return paths, material, surface


def test_simulate_closure_persson_equals_the_api(files, tmp_path):
    paths, material, surface = files
    options = tmp_path / "o.json"
    options.write_text(json.dumps({"closure": "persson", "resolution": 2e-6}))
    assert cli.main(["simulate", "--material", str(paths["material"]), "--surface", str(paths["surface"]),
                     "--b", "5", "--tau0", "2e4", "--n", "0.3", "--temperature", "20", "--options", str(options),
                     "--penetration", "summit", "--out", str(tmp_path / "out")]) == 0
    sim = fricxr.open_dataset(tmp_path / "out" / "simulation.nc")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fricxr.FricxrWarning)
        api = fricxr.friction.simulate(material, surface, sim["velocity"].values, 12.3e3, b=5.0, tau0=2e4, vc=1e-3,
                                       temperature=20.0, n=0.3, closure="persson", resolution=2e-6,
                                       penetration="summit")
    assert sim.attrs["closure"] == "persson"
    for name in ("mu", "mu_hys", "mu_adh", "gap_distance", "contact_area_ratio"):
        np.testing.assert_allclose(sim[name].values, api[name].values, rtol=1e-12, atol=0)
    chapter = fricxr.friction.simulate(material, surface, sim["velocity"].values, 12.3e3, b=5.0, temperature=20.0)
    assert not np.allclose(sim["gap_distance"].values, chapter["gap_distance"].values, rtol=1e-3)   # it mattered
