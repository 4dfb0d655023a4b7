"""The command line: help, clear errors for bad files, single-stage runs."""

from __future__ import annotations

import subprocess
import sys

import pytest

from fricxr import cli


def test_help_lists_the_subcommands(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    for command in ("demo", "mastercurve", "roughness", "simulate", "fit"):
        assert command in text


@pytest.mark.parametrize("command", ["demo", "mastercurve", "roughness", "simulate", "fit"])
def test_every_subcommand_has_help(command, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main([command, "--help"])
    assert exc.value.code == 0
    assert "usage: fricxr " + command in capsys.readouterr().out


def test_missing_file_is_a_one_line_error(tmp_path, capsys):
    code = cli.main(["roughness", str(tmp_path / "nope.dat"), "--out", str(tmp_path / "o")])
    assert code == 2
    err = capsys.readouterr().err
    assert "nope.dat" in err and "Traceback" not in err


def test_directory_instead_of_file(tmp_path, capsys):
    code = cli.main(["mastercurve", str(tmp_path), "--out", str(tmp_path / "o")])
    assert code == 2
    assert str(tmp_path) in capsys.readouterr().err


def test_console_script_module_entry_point():
    out = subprocess.run([sys.executable, "-m", "fricxr.cli", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("fricxr ")
