"""The installed package holds every subpackage and data folder (a non-editable install ships only what pyproject lists)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _listed_packages():
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    block = re.search(r"^packages = \[(.*?)^\]", text, re.S | re.M).group(1)
    return set(re.findall(r'"([\w.]+)"', block))


def test_every_subpackage_of_fricxr_is_listed_for_installation():
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "fricxr").rglob("__init__.py")
             if "bundled" not in p.parts}
    assert found and found <= _listed_packages(), sorted(found - _listed_packages())


def test_every_bundled_data_folder_is_listed_for_installation():
    folders = {f"fricxr.bundled.{p.name}" for p in (ROOT / "datasets").iterdir()
               if p.is_dir() and not p.name.startswith((".", "_"))}
    assert folders and folders <= _listed_packages(), sorted(folders - _listed_packages())
